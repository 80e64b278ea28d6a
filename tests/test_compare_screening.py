"""Point source and screening; segregation of the binary pile."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import lattice
from compare import Lattice
from compare.claims import CONE_DOWN_EXCESS
from compare.screening import cone_comparison, inscribed_cone, screening_study
from compare.segregation import segregation_regions, segregation_study, species_fractions


def test_inscribed_cone_touches_the_nearest_sink():
    lat = Lattice("square", 21)
    mask = lat.mask
    cone = inscribed_cone(lat, 3, (10, 10))
    # Taxicab distance 11 to the ring of sinks: apex 3 * 11, one grain-step z per site outwards,
    # and the cone reaches height z on the sites next to the sinks straight out from the apex.
    i, j = np.indices(mask.shape)
    np.testing.assert_array_equal(cone, np.maximum(0, 3 * (11 - np.abs(i - 10) - np.abs(j - 10))))
    assert np.all(cone <= lattice.full_pile(mask, 3))


@pytest.mark.parametrize("spec,L", [("square", 41), ("disk", 48)])
@pytest.mark.parametrize("z_c", [1, 3])
def test_down_rule_pile_at_first_contact_is_the_cone(spec, L, z_c):
    c = cone_comparison(Lattice(spec, L), z_c, move="down")
    # With `down` moves a grain stops as soon as it is stable, so the pile grows as the l1 cone
    # layer by layer: the cone whose apex is at the sinks' distance is complete when the first
    # grain is lost, and the next layer (one grain per site at most) is under way.
    d = c["height"] - c["cone"]
    assert d.min() == 0 and d.max() <= CONE_DOWN_EXCESS
    assert c["cone_linf"] <= 1


def test_screening_grows_with_grains_and_shrinks_with_zc():
    lat = Lattice("minkowski:2", 52)
    s = screening_study(lat, zcs=(1, 4), grains_per_site=(2, 16), seeds=(0, 1))
    a = s["per_seed"][..., 0]  # (seed, z_c, G)
    assert np.all(np.diff(a, axis=2) >= 0)  # more grains never make fewer sinks active (same seed)
    assert np.all(a[:, 0, 0] > a[:, 1, 0])  # the steeper pile reaches less of the perimeter for the same sand
    assert np.all((0 <= a) & (a <= 1))
    assert_allclose(s["active_fraction"], a.mean(axis=0), rtol=0, atol=1e-15)
    assert_allclose(s["active_fraction_std"], a.std(axis=0, ddof=1), rtol=0, atol=1e-15)
    # Each G read off one run per (z_c, seed) is the state of a run stopped there.
    for b, g in enumerate((2, 16)):
        r = lattice.run(lat.mask, 4, source="centre", stop=f"grains={round(g * lat.n_sites)}", seed=1)
        assert s["per_seed"][1, 1, b, 0] == r.active_perimeter_fraction
        assert s["per_seed"][1, 1, b, 1] == r.footprint / lat.n_sites


def test_segregation_regions_and_fractions(rng):
    lat = Lattice("vicsek:2", 27)
    mask = lat.mask
    valley, ridge = segregation_regions(lat)
    assert valley.any() and ridge.any() and not (valley & ridge).any()
    top = rng.integers(1, 3, size=mask.shape)
    h = np.where(mask, 1, 0)
    f = species_fractions(np.where(valley, 1, top), h, valley, ridge)
    assert f["valley"] == 1.0 and 0 < f["ridge"] < 1


def test_segregation_study_runs_and_reports_spread(vicsek2):
    base = vicsek2
    lat = Lattice(base, 27)
    seeds = (0, 1, 2)
    s = segregation_study(lat, seeds=seeds, grains_per_site=5)
    assert len(s["per_seed"]) == 3
    assert s["example"]["section"].shape[0] == 27
    # Recomputed from the runs directly: the fraction of covered region sites topped by species 1.
    mask = lattice.rasterise(base, 27)
    valley, ridge = segregation_regions(lat)
    G = round(5 * mask.sum())
    v, g = [], []
    for seed in seeds:
        r = lattice.run_binary(base, (5, 4, 3, 3), 0.5, size=27, stop=f"grains={G}", seed=seed)
        cov = r.height > 0
        v.append(np.count_nonzero((r.top_species == 1) & valley & cov) / np.count_nonzero(valley & cov))
        g.append(np.count_nonzero((r.top_species == 1) & ridge & cov) / np.count_nonzero(ridge & cov))
    v, g = np.array(v), np.array(g)
    # Means and sample standard deviations (ddof = 1) of a few numbers in [0, 1]: round-off only.
    for key, x in (("valley", v), ("ridge", g), ("contrast", v - g)):
        assert s[f"{key}_n"] == 3
        assert_allclose(s[f"{key}_mean"], x.mean(), rtol=0, atol=1e-15)
        assert_allclose(s[f"{key}_std"], x.std(ddof=1), rtol=0, atol=1e-15)
    assert s["valley_std"] > 0  # the seeds differ: a spread of zero would mean one run counted thrice
    one = segregation_study(lat, seeds=(0,), grains_per_site=5)
    assert np.isnan(one["valley_std"]) and one["valley_mean"] == v[0]  # one seed: no spread to report


def test_sign_test_against_scipy_and_enumeration():
    from scipy import stats

    from compare.segregation import sign_test

    x = np.array([0.12, 0.2, 0.05, 0.17, 0.09, 0.15])
    r = sign_test(x)
    ref = stats.ttest_1samp(x, 0.0)
    assert_allclose([r["t"], r["p_t"]], [ref.statistic, ref.pvalue], rtol=1e-12)
    # All six positive: only the all-plus and all-minus flips reach |mean|: p = 2/64.
    assert r["p_flip"] == 2 / 64 and r["n"] == 6
    assert sign_test([1.0, -1.0])["p_flip"] == 1.0
    assert np.isnan(sign_test([0.3])["t"])
