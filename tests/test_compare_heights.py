"""Heights: lattice full pile against the continuum l1 and l2 surfaces."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import meshes
from compare import Lattice
from compare.heights import height_comparison, height_convergence
from continuum.convergence import fit_order
from meshes.errors import InputError
from tolerances import ROUNDOFF


@pytest.mark.parametrize("spec,L", [("square", 24), ("lshape", 32), ("vicsek:2", 54)])
def test_l1_difference_is_the_half_site_offset_on_aligned_bases(spec, L):
    z = 2
    r = height_comparison(Lattice(spec, L), z)
    reflex = len(meshes.parse_base(spec).reflex_vertices) > 0
    # Exact: z/2 next to edges, z in reflex wedges (see compare.conventions); round-off of L*d.
    assert_allclose(r["height_linf_l1"], z if reflex else z / 2, atol=L * ROUNDOFF)
    assert_allclose(r["height_linf_l1_offset"], z / 2 if reflex else 0.0, atol=L * ROUNDOFF)


@pytest.mark.parametrize("spec,L", [("lshape", 32), ("vicsek:2", 54), ("minkowski:2", 52)])
def test_l2_excess_lives_in_reflex_wedges_only_on_axis_aligned_bases(spec, L):
    r = height_comparison(Lattice(spec, L), 3)
    # On an axis edge's sites d_1 = d_2 exactly: the excess there is round-off only.
    assert r["l2_excess_max_axis_edge"] <= L * ROUNDOFF
    assert r["sites_oblique_edge"] == 0
    assert r["l2_excess_in_wedges_and_oblique"] == pytest.approx(1.0, abs=1e-9)
    # ...and it is real in the wedges: d_1 - d_2 = (sqrt2 - 1) d_2 on the wedge's diagonal,
    # at least one site deep, so the excess exceeds z (sqrt2 - 1) there.
    assert r["l2_excess_max_reflex_wedge"] > 3 * (np.sqrt(2) - 1)


def test_no_excess_on_the_square_is_not_reported_as_located():
    # Inside the square the nearest side is perpendicular: d_1 = d_2 at every centre, no excess
    # at all, so "the fraction of the excess in the wedges" has no value (it used to read 1).
    r = height_comparison(Lattice("square", 16), 2)
    assert r["l2_excess_max_axis_edge"] <= 16 * ROUNDOFF and r["sites_reflex_wedge"] == 0
    assert np.isnan(r["l2_excess_in_wedges_and_oblique"])


def test_l2_excess_on_oblique_edges_of_a_disk():
    L = 64
    r = height_comparison(Lattice("disk", L), 1)
    assert r["sites_oblique_edge"] > 0.9 * r["mask"].sum()
    # Closed form on the circle (radius R = 1/2): the diamond of radius d_1 around x fits in the
    # disk, d_1 = min_n (R - x.n) / |n|_inf over unit n, while d_2 = R - |x|.
    R = 0.5
    th = np.linspace(0, 2 * np.pi, 2001)
    n = np.stack([np.cos(th), np.sin(th)], 1)
    g = np.linspace(-R, R, 101)
    X = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    X = X[np.hypot(*X.T) < R]
    d1 = ((R - X @ n.T) / np.abs(n).max(1)).min(1)
    peak = L * (d1 - (R - np.hypot(*X.T))).max()
    # The excess is a smooth field of O(L) grains sampled at the sites (and at 101^2 points
    # here); the 128-gon is within R(1 - cos(pi/128)) = 1.5e-4 of the circle (0.01 grain).
    assert_allclose(r["l2_excess_max_oblique_edge"], peak, atol=0.15)


def test_order_one_on_an_aligned_base_exactly():
    c = height_convergence([Lattice("vicsek:2", L) for L in (27, 54, 81, 108)], 2)
    # The grain error is z exactly at every size (reflex wedges), so the order is 1 to round-off.
    assert_allclose(c["order"], 1.0, atol=1e-9)


def test_order_one_on_oblique_bases():
    for spec in ("disk", "convex:7:3"):
        c = height_convergence([Lattice(spec, L) for L in (32, 64, 128, 256)], 2)
        g = np.array(c["linf_l1_grains"])
        # n - L d_1 lies in [0, 1] sites here (measured), so the grain error lies in [0, z]; between
        # the sizes it varies by the factor max(g)/min(g): the fitted order can be off by at most
        # log(max/min) / log(256/32).
        tol = np.log(g.max() / g.min()) / np.log(8)
        assert g.max() <= 2 + 1e-9
        assert abs(c["order"] - 1.0) <= tol + 1e-12


def test_fit_order_recovers_a_power_law():
    # The one order fit (continuum.convergence.fit_order): exact data give p and C to round-off
    # (logs of numbers of size 1e-3..1 carry ~1e-15; the normal equations amplify it ~100-fold).
    h = np.array([0.1, 0.05, 0.025, 0.0125])
    assert_allclose(fit_order(h, 3 * h**1.5), (1.5, 3.0), rtol=ROUNDOFF * 100)
    for h_bad, e_bad in ([[0.1], [1.0]], [[0.1, 0.1], [1.0, 2.0]], [[0.1, 0.05], [1.0, 0.0]]):
        with pytest.raises(InputError, match="order"):
            fit_order(h_bad, e_bad)
