"""Meshes of bases with pinch points: one node per pinch, shared by both sides; area and quality."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.sparse.csgraph import connected_components
from scipy.sparse import coo_matrix

import meshes
import naive
from meshes.quality import element_angles


def _fans(mt, node):
    """Triangles around ``node`` grouped into fans (edge-connected around it): one per interior wedge."""
    tri = np.flatnonzero((mt.t == node).any(axis=0))
    edges = {}
    for k, t in enumerate(tri):
        for v in mt.t[:, t]:
            if v != node:
                edges.setdefault(int(v), []).append(k)
    pairs = [ks for ks in edges.values() if len(ks) == 2]
    if not pairs:
        return len(tri), tri
    i, j = np.array(pairs).T
    g = coo_matrix((np.ones(len(i)), (i, j)), shape=(len(tri), len(tri)))
    return connected_components(g, directed=False)[0], tri


def _check_pinches(base, mt):
    out = []
    for P in base.pinches:
        at = np.flatnonzero(np.hypot(*(mt.p - P[:, None])) <= 1e-12)
        assert len(at) == 1, f"pinch {P} is {len(at)} nodes"
        assert np.array_equal(mt.p[:, at[0]], P)  # snapped exactly
        n_fans, tri = _fans(mt, at[0])
        assert n_fans == 2  # both interior wedges meet the one node
        out.append(element_angles(mt)[:, tri].min())
    return min(out)


@pytest.mark.parametrize("make, h", [(naive.bow, 0.05), (lambda: meshes.parse_base("koch-quadratic:2"), 0.02),
                                     (lambda: meshes.parse_base("koch-quadratic:3"), 0.01)])
def test_gmsh_keeps_each_pinch_one_node_shared_by_both_sides(make, h):
    base = make()
    mt = meshes.mesh(base, h, cache=False)
    q = meshes.mesh_quality(mt)
    # Triangle areas sum the polygon's area up to round-off of O(n_elements) additions.
    assert_allclose(q["area"], base.area, rtol=1e-12)
    # Frontal-Delaunay gives > 30 degrees on these shapes, near the pinches as well.
    assert _check_pinches(base, mt) > 30 and q["min_angle"] > 30
    assert set(mt.boundaries) >= {"boundary", "shell", *(f"hole{k}" for k in range(len(base.holes)))}


def test_refined_gmsh_mesh_of_the_papers_base(koch_quadratic3):
    base = koch_quadratic3
    mt = meshes.mesh(base, 0.04, refine=True, cache=False)
    assert_allclose(meshes.mesh_quality(mt)["area"], base.area, rtol=1e-12)
    assert _check_pinches(base, mt) > 25


@pytest.mark.parametrize("make, n", [(naive.bow, 8), (lambda: meshes.parse_base("koch-quadratic:3"), 106)])
def test_grid_mesh_keeps_each_pinch_one_node(make, n):
    base = make()
    mt = meshes.grid_mesh(base, n)
    assert_allclose(meshes.mesh_quality(mt)["area"], base.area, rtol=1e-12)
    assert _check_pinches(base, mt) == pytest.approx(45)
