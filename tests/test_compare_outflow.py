"""Outflow under rain: the continuum drainage prediction and its agreement with the lattice."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import meshes
from compare.outflow import continuum_outflow, outflow_comparison, perimeter_bins, perimeter_coordinate, steady_outflow


def test_square_prediction_is_the_ray_length_triangle():
    base = meshes.parse_base("square")
    edges = np.linspace(0, 4, 41)
    q = continuum_outflow(base, edges, oversample=4, size=64)
    # Ray from edge point u to the diagonal ridge: length min(u, 1-u); integrate per bin.
    u = np.linspace(0, 4, 40001)
    dens = np.minimum(u % 1, 1 - u % 1)
    exact = np.array([np.trapezoid(dens[(u >= a) & (u <= b)], u[(u >= a) & (u <= b)]) for a, b in zip(edges[:-1], edges[1:])])
    # Each grid cell (side 1/256) is assigned whole to one bin: at most a cell's worth of
    # mass per bin border, i.e. 2 * (1/256) * (ray length <= 1/2) per bin.
    assert_allclose(q, exact, atol=2 * 0.5 / 256)


def test_reflex_corner_collects_an_atom():
    base = meshes.parse_base("lshape")
    s_corner = perimeter_coordinate(base, base.reflex_vertices)
    edges = perimeter_bins(base, 64, bin_sites=2)
    q = continuum_outflow(base, edges, oversample=4, size=64)
    b = np.searchsorted(edges, s_corner[0])
    # The corner may sit on a bin edge: its atom (the wedge, a finite area) lands in the bins on
    # either side, which together outweigh the ~ray length * bin width of ordinary bins.
    assert q[b - 1] + q[b] > 5 * np.median(q)
    assert_allclose(q.sum(), 1.0, rtol=1e-12)


@pytest.mark.parametrize("spec,L,bound", [("square", 32, 0.95), ("vicsek:2", 54, 0.8)])
def test_lattice_outflow_correlates_with_prediction(spec, L, bound):
    base = meshes.parse_base(spec)
    out, res = steady_outflow(base, 2, L, seed=3, grains_per_site=20)
    assert out.sum() == int(np.ceil(20 * res.mask.sum()))  # every extra grain left the full pile
    o = outflow_comparison(base, out, L, bin_sites=8)
    # Bounds: measured 0.998 (square) and 0.90 (vicsek:2) on other seeds; the margin covers the
    # counting noise (~400 grains per 8-site bin: 5 %) and the few-site spreading of corner atoms.
    assert o["outflow_correlation"] > bound
    assert o["outflow_ks"] < 0.05


def test_outflow_distance_shrinks_with_L():
    # Bins fixed in base units (1/16): the lattice's spreading of the drainage (a random walk of
    # O(sqrt(L)) sites) vanishes in base units, so the distance must drop; measured 0.119 -> 0.083
    # from L = 32 to 64 (seed 0), asserted with a margin for counting noise (~5 % per bin).
    base = meshes.parse_base("square")
    d = []
    for L in (32, 64):
        flow, _ = steady_outflow(base, 2, L, seed=0)
        d.append(outflow_comparison(base, flow, L, bin_sites=L / 16)["outflow_l1"])
    assert d[1] < 0.9 * d[0]
