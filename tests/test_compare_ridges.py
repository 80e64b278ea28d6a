"""Ridge extraction from integer heights, and the ridge metrics."""

import functools

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import lattice
import meshes
import naive
from compare import conventions as cv
from compare.lattice_ridges import ridge_sites, skeleton, skeleton_counts
from compare.ridges import polyline_counts, ridge_metrics
from continuum.polylines import sample_polylines
from tolerances import ROUNDOFF

from compare.claims import RIDGE_HALF_DIAGONAL, RIDGE_KNIGHT


@pytest.mark.parametrize("trial", range(6))
def test_ridge_sites_match_naive_twin(rng, trial):
    L, M = rng.integers(3, 14, size=2)
    mask = rng.random((L, M)) < 0.85
    h = rng.integers(0, 6, size=(L, M))
    assert_array_equal(ridge_sites(h, mask, min_size=1), naive.ridge_sites(h, mask))


@pytest.mark.parametrize("L", [10, 11, 32])
def test_square_full_pile_ridges_are_the_diagonals(L, square):
    mask = lattice.rasterise(square, L)
    r = ridge_sites(lattice.full_pile(mask, 2), mask)
    i, j = np.indices((L, L))
    assert_array_equal(r, (i == j) | (i + j == L - 1))
    counts = skeleton_counts(r)
    assert counts["endpoints"] == 4 and counts["junctions"] == 1


@pytest.mark.parametrize("L", [10, 32])
def test_square_metrics_against_exact_diagonals(L, square):
    mask = lattice.rasterise(square, L)
    r = ridge_sites(lattice.full_pile(mask, 1), mask)
    diag = [np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([[0.0, 1.0], [1.0, 0.0]])]
    m = ridge_metrics(cv.site_centres(L)[r], diag, L, tau=1.0)
    # Sites lie on the diagonals; the farthest diagonal point from a site is a corner, half a
    # site diagonal away: sqrt(2)/2 spacings (sampling a/8 apart: exact within 1/16 spacing).
    assert m["directed_lattice_to_continuum"] <= 1 / 16
    assert_allclose(m["hausdorff"], np.sqrt(2) / 2, atol=1 / 16)
    assert m["precision"] == 1.0 and m["recall"] == 1.0


def test_metrics_on_a_shifted_line():
    L = 20
    a = 1 / L
    line = [np.array([[0.1, 0.5], [0.9, 0.5]])]
    x = np.arange(0.3, 0.7 + a / 4, a / 2)  # sites half a spacing apart, 0.3 a off the line
    sites = np.stack([x, np.full_like(x, 0.5 + 0.3 * a)], axis=1)
    m = ridge_metrics(sites, line, L, tau=0.5)
    # The line's ends are farthest: 0.2 along, 0.3 a across. Samples a/8 apart: within 1/16.
    assert_allclose(m["hausdorff"], np.hypot(0.2, 0.3 * a) / a, atol=1 / 16)
    assert_allclose(m["directed_lattice_to_continuum"], 0.3, atol=1 / 16)
    assert m["precision"] == 1.0
    # Covered: the sites' span plus sqrt(0.5^2 - 0.3^2) = 0.4 a at each end; one sample (a/8)
    # of rounding at each end of the covered interval.
    assert_allclose(m["recall"], (0.4 + 0.8 * a) / 0.8, atol=2 * (a / 8) / 0.8)


def test_sample_polylines_weights_sum_to_length():
    p, w = sample_polylines([np.array([[0, 0], [1, 0], [1, 2]])], 0.3)
    assert_allclose(w.sum(), 3.0, rtol=ROUNDOFF)
    assert np.all(np.diff(p[:, 0]) >= 0)


def test_polyline_counts_of_a_cross_and_skeleton_of_a_thick_line():
    cross = [np.array([[0, 0], [0.5, 0.5]]), np.array([[0.5, 0.5], [1, 1]]),
             np.array([[0, 1], [0.5, 0.5]]), np.array([[1, 0], [0.5, 0.5]])]
    assert polyline_counts(cross, 1e-9) == {"junctions": 1, "endpoints": 4}
    thick = np.zeros((12, 12), bool)
    thick[2:10, 5:7] = True  # two sites wide: the ridge of an even-width strip
    sk = skeleton(thick)
    assert sk.sum() >= 6 and (sk & ~thick).sum() == 0
    assert skeleton_counts(thick) == {"junctions": 0, "endpoints": 2, "skeleton_sites": int(sk.sum())}


# Lattice-aligned bases: the pile is z_c L d_1 of the grown polygon at the centres (exact, see
# compare.conventions), whose l1 ridges are those of the base, so every ridge site is within a
# site's half-diagonal of a continuum ridge and vice versa: sqrt(2)/2 spacings, plus 1/16 for the
# a/8 sampling of the polylines. In base units the bound (sqrt2/2 + 1/16)/L shrinks like 1/L.
HALF_DIAGONAL = RIDGE_HALF_DIAGONAL


@functools.lru_cache(maxsize=None)
def _l1_ridges(spec):
    # The exact ridges do not depend on L: one computation per base for both sizes.
    import continuum

    base = meshes.parse_base(spec)
    return base, {"l1": continuum.exact_ridges(base, "l1")}


@pytest.mark.parametrize("spec,L", [("lshape", 32), ("lshape", 64), ("vicsek:2", 54), ("vicsek:2", 108)])
def test_ridges_agree_on_axis_aligned_bases(spec, L):
    from compare.ridges import ridge_comparison

    from compare import Lattice

    base, ref = _l1_ridges(spec)
    r = ridge_comparison(Lattice(base, L), 2, norms=("l1",), continuum_ridges=ref)
    assert r["ridge_hausdorff"] <= HALF_DIAGONAL
    assert r["ridge_precision"] == 1.0 and r["ridge_recall"] == 1.0  # tau = 1 > sqrt2/2
    assert (r["lattice_junctions"], r["lattice_endpoints"]) == (r["continuum_junctions"], r["continuum_endpoints"])


@pytest.mark.parametrize("L", [52, 104])
def test_ridges_agree_on_minkowski(L):
    from compare.ridges import ridge_comparison

    from compare import Lattice

    base, ref = _l1_ridges("minkowski:2")
    r = ridge_comparison(Lattice(base, L), 2, norms=("l1",), continuum_ridges=ref)
    # minkowski:2 has weak crests along knight directions (slope 1/2) between its reflex corners;
    # the integer pile marks them at every other column, so a crest point is at most one knight
    # move, sqrt(5) spacings, from a marked site (+1/16 sampling). Strong crests: as above.
    assert r["ridge_hausdorff"] <= RIDGE_KNIGHT
    assert r["ridge_precision"] >= 1.0 - 1e-12
    # Recall within tau = 1 misses the middle of each knight gap: measured 0.94 (52), 0.97 (104).
    assert r["ridge_recall"] >= 0.9


@pytest.mark.parametrize("L", [32, 64])
def test_lattice_ridges_against_fem_ridges(L, lshape):
    from compare.ridges import fem_ridge_comparison

    base = lshape
    mask = lattice.rasterise(base, L)
    r = ridge_sites(lattice.full_pile(mask, 2), mask)
    from compare import Lattice

    f = fem_ridge_comparison(Lattice(base, L), r, mesh="gmsh")  # the grid mesh: tests/test_fem_grid.py
    # Lattice sites lie within sqrt(2)/2 spacings of the exact l1 ridges (above); the FEM ridge is
    # a chain of mesh edges of length ~h = a crossing the elements the exact ridge crosses, so
    # within one element of it: sqrt(2)/2 + 1 spacings, plus 1/16 for sampling.
    assert f["fem_ridge_hausdorff"] <= np.sqrt(2) / 2 + 1 + 1 / 16
    assert f["fem_ridge_precision"] == 1.0 and f["fem_ridge_recall"] >= 0.95
    assert (f["fem_junctions"], f["fem_endpoints"]) == (3, 5)
