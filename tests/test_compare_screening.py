"""Point source and screening; segregation of the binary pile."""

import numpy as np
import pytest

import lattice
import meshes
from compare.screening import cone_comparison, inscribed_cone, screening_study
from compare.segregation import segregation_regions, segregation_study, species_fractions


def test_inscribed_cone_touches_the_nearest_sink():
    mask = lattice.rasterise(meshes.parse_base("square"), 21)
    cone = inscribed_cone(mask, 3, (10, 10))
    # Taxicab distance 11 to the ring of sinks: apex 3 * 11, one grain-step z per site outwards,
    # and the cone reaches height z on the sites next to the sinks straight out from the apex.
    assert cone[10, 10] == 33 and cone[0, 10] == 3 and cone[0, 0] == 0
    assert np.all(cone <= lattice.full_pile(mask, 3))


@pytest.mark.parametrize("spec,L", [("square", 41), ("disk", 48)])
@pytest.mark.parametrize("z_c", [1, 3])
def test_down_rule_pile_at_first_contact_is_the_cone(spec, L, z_c):
    c = cone_comparison(meshes.parse_base(spec), L, z_c, move="down")
    # With `down` moves a grain stops as soon as it is stable, so the pile grows as the l1 cone
    # layer by layer: the cone whose apex is at the sinks' distance is complete when the first
    # grain is lost, and the next layer (one grain per site at most) is under way.
    d = c["height"] - c["cone"]
    assert d.min() == 0 and d.max() <= 1
    assert c["cone_linf"] <= 1


def test_screening_grows_with_grains_and_shrinks_with_zc():
    s = screening_study(meshes.parse_base("minkowski:2"), 52, zcs=(1, 4), grains_per_site=(2, 16))
    a = s["active_fraction"]
    assert np.all(np.diff(a, axis=1) >= 0)  # more grains never make fewer sinks active (same seed)
    assert a[0, 0] > a[1, 0]  # the steeper pile reaches less of the perimeter for the same sand
    assert np.all((0 <= a) & (a <= 1))


def test_segregation_regions_and_fractions(rng):
    base = meshes.parse_base("vicsek:2")
    mask = lattice.rasterise(base, 27)
    valley, ridge = segregation_regions(base, mask, 27)
    assert valley.any() and ridge.any() and not (valley & ridge).any()
    top = rng.integers(1, 3, size=mask.shape)
    h = np.where(mask, 1, 0)
    f = species_fractions(np.where(valley, 1, top), h, valley, ridge)
    assert f["valley"] == 1.0 and 0 < f["ridge"] < 1


def test_segregation_study_runs_and_reports_spread():
    s = segregation_study(meshes.parse_base("vicsek:2"), 27, seeds=(0, 1), grains_per_site=5)
    assert len(s["per_seed"]) == 2
    assert 0 <= s["valley_mean"] <= 1 and s["valley_std"] >= 0
    assert s["example"]["section"].shape[0] == 27
