"""Outflow under rain: the continuum drainage prediction and its agreement with the lattice."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import meshes
from compare import Lattice
from compare.claims import OUTFLOW_CORRELATION, OUTFLOW_KS
from compare.outflow import continuum_outflow, outflow_comparison, perimeter_bins, perimeter_coordinate, steady_outflow


def test_square_prediction_is_the_ray_length_triangle(square):
    base = square
    edges = np.linspace(0, 4, 41)
    q = continuum_outflow(base, edges, oversample=4, size=64)
    # Ray from edge point u to the diagonal ridge: length min(u, 1-u); integrate per bin.
    # Bins are centred at edges[b] (half a bin cyclic shift), so integrate over [e - w/2, e + w/2].
    w = edges[1] - edges[0]
    u = np.linspace(-w / 2, 4 - w / 2, 40001)
    dens = np.minimum(u % 1, 1 - u % 1)
    exact = np.array([np.trapezoid(dens[(u >= a) & (u <= b)], u[(u >= a) & (u <= b)])
                      for a, b in zip(edges[:-1] - w / 2, edges[1:] - w / 2)])
    # Each grid cell (side 1/256) is assigned whole to one bin: at most a cell's worth of
    # mass per bin border, i.e. 2 * (1/256) * (ray length <= 1/2) per bin.
    assert_allclose(q, exact, atol=2 * 0.5 / 256)


def test_reflex_corner_collects_an_atom(lshape):
    base = lshape
    s_corner = perimeter_coordinate(base, base.reflex_vertices)
    edges = perimeter_bins(base, 64, bin_sites=2)
    q = continuum_outflow(base, edges, oversample=4, size=64)
    b = int(np.argmin(np.abs(edges[:-1] - s_corner[0])))
    # Bins are centred on multiples of their length, so the corner's atom (the wedge, a finite
    # area) falls whole in one bin and outweighs the ~ray length * bin width of ordinary bins.
    assert abs(edges[b] - s_corner[0]) < 1e-12
    assert q[b] > 5 * np.median(q)
    assert_allclose(q.sum(), 1.0, rtol=1e-12)


@pytest.mark.parametrize("spec,per_unit,L", sorted(OUTFLOW_CORRELATION))
def test_lattice_outflow_correlates_with_prediction(spec, per_unit, L):
    bound = OUTFLOW_CORRELATION[(spec, per_unit, L)]
    base = meshes.parse_base(spec)
    lat = Lattice(base, L)
    out, res, steady = steady_outflow(lat, 2, seed=3, grains_per_site=20)
    assert out.sum() == int(np.ceil(20 * res.mask.sum()))  # every extra grain left the full pile
    assert steady.stop_reason == "steady" and res.grains_dropped == steady.grains_dropped + out.sum()
    # Bins of 1/per_unit base units, centred on the vertex grid (corners mid-bin).
    o = outflow_comparison(lat, out, bin_sites=L / per_unit)
    # Bounds: measured over seeds 0, 3, 5: square 0.985-0.989, lshape 0.938-0.954, vicsek:2
    # 0.987-0.991, KS <= 0.023; the margin covers the counting noise (~5 % per bin at ~400 grains)
    # and the lattice's few-site spreading of the corner atoms.
    assert o["outflow_correlation"] > bound
    assert o["outflow_ks"] < OUTFLOW_KS


def test_outflow_distance_shrinks_with_L(square):
    # Bins fixed in base units (1/16): the lattice's spreading of the drainage (a random walk of
    # O(sqrt(L)) sites) vanishes in base units, so the distance must drop; measured 0.119 -> 0.083
    # from L = 32 to 64 (seed 0), asserted with a margin for counting noise (~5 % per bin).
    base = square
    d = []
    for L in (32, 64):
        lat = Lattice(base, L)
        flow, _, _ = steady_outflow(lat, 2, seed=0)
        d.append(outflow_comparison(lat, flow, bin_sites=L / 16)["outflow_l1"])
    assert d[1] < 0.9 * d[0]
