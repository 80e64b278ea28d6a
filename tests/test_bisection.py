"""The tolerance loop's array refinement against scikit-fem's: same edges, boundary and meshes."""

import warnings

import numpy as np
import pytest
import skfem

import meshes
from continuum import bisection
from continuum.p1 import P1Mesh
from tolerances import ROUNDOFF


def _mesh(name="lshape", h=0.1):
    m = meshes.mesh(meshes.parse_base(name), h)
    return m, *bisection.start(m.p, m.t)


def _areas(p, t):
    a, b, c = p[:, t[0]], p[:, t[1]], p[:, t[2]]
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))


def _element_keys(p, t):
    # An element as the sorted tuple of its rounded node coordinates: numbering-free.
    xy = np.round(p.T, 12)
    return sorted(tuple(sorted(map(tuple, xy[t[:, e]]))) for e in range(t.shape[1]))


def test_edges_and_boundary_match_scikit_fem():
    m, p, t = _mesh()
    b = bisection.boundary(p, t)
    assert b["edges"].shape[1] == m.facets.shape[1]
    assert {tuple(e) for e in np.sort(b["edges"], axis=0).T} == {tuple(e) for e in np.sort(m.facets, axis=0).T}
    np.testing.assert_array_equal(b["boundary_nodes"], P1Mesh.from_mesh(m).boundary)
    # t2e: local edge r of element e is the one opposite node r.
    for r in range(3):
        e = b["edges"][:, b["t2e"][r]]
        assert np.all((e != t[r]).all(axis=0))


def test_uniform_is_scikit_fem_refined():
    m, p, t = _mesh()
    pf, tf, fixed = bisection.uniform(p, t, bisection.boundary(p, t))
    ref = m.refined()
    assert _element_keys(pf, tf) == _element_keys(ref.p, ref.t)
    np.testing.assert_array_equal(np.sort(np.round(pf[:, fixed].T, 12), axis=0),
                                  np.sort(np.round(ref.p[:, P1Mesh.from_mesh(ref).boundary].T, 12), axis=0))


@pytest.mark.parametrize("seed", [0, 1])
def test_refine_marked_is_conforming_and_keeps_area_and_orientation(seed):
    m, p, t = _mesh()
    rng = np.random.default_rng(seed)
    for _ in range(3):  # repeated refinement (greens of greens included)
        marked = np.flatnonzero(rng.random(t.shape[1]) < 0.2)
        p2, t2 = bisection.refine_marked(p, t, marked)
        # Given the edges of boundary(p, t), the same mesh.
        q2, u2 = bisection.refine_marked(p, t, marked, bisection.boundary(p, t))
        np.testing.assert_array_equal(q2, p2)
        np.testing.assert_array_equal(u2, t2)
        _, _, count = bisection.K.mesh_edges(t2, p2.shape[1])
        b2 = bisection.boundary(p2, t2)
        # Conforming: every edge has one or two elements, and the one-element edges are the
        # boundary (as long as before: no hanging node on an interior edge).
        assert count.max() == 2
        blen = np.hypot(*(p2[:, b2["edges"][0]] - p2[:, b2["edges"][1]]))[b2["boundary_edges"]].sum()
        b1 = bisection.boundary(p, t)
        blen1 = np.hypot(*(p[:, b1["edges"][0]] - p[:, b1["edges"][1]]))[b1["boundary_edges"]].sum()
        assert abs(blen - blen1) <= ROUNDOFF
        # Gmsh's elements come in both orientations; children keep their parent's, so the
        # signed area is kept as well as the area.
        a1, a2 = _areas(p, t), _areas(p2, t2)
        assert abs(a2.sum() - a1.sum()) <= ROUNDOFF and (a1 < 0).any()
        assert abs(np.abs(a2).sum() - np.abs(a1).sum()) <= ROUNDOFF and np.all(a2 != 0)
        assert t2.shape[1] >= t.shape[1] + 3 * marked.size  # each marked element gave four
        p, t = p2, t2


def test_refine_marked_gives_scikit_fem_meshes():
    # Red-green-blue with the longest edge as refinement edge, as MeshTri.refined(marked); on
    # a mesh without ties between equally long edges the meshes are the same.
    m = meshes.mesh(meshes.parse_base("convex:9:3"), 0.2)
    p, t = bisection.start(m.p, m.t)
    marked = np.arange(0, t.shape[1], 4)
    p2, t2 = bisection.refine_marked(p, t, marked)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = skfem.MeshTri(m.p, m.t).refined(marked)
    assert p2.shape[1] == ref.p.shape[1]
    assert _element_keys(p2, t2) == _element_keys(ref.p, ref.t)
