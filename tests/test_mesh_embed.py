"""Embedded polylines (``meshes.mesh(..., embed=...)``): they become unions of mesh edges."""

import numpy as np
import pytest
import shapely
from numpy.testing import assert_allclose

import meshes
from meshes.cache import cache_key
from meshes.embed import embedded_segments
from meshes.quality import mesh_quality
from tolerances import ROUNDOFF

#: Triangle areas / edge lengths summed over up to ~1e4 elements: relative round-off ~ n * eps.
SUM_RTOL = 1e-10


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SANDPILE_CACHE", str(tmp_path / "cache"))


def _edges_on(m, a, b):
    """Mesh edges (all facets) whose both ends lie on the segment [a, b], within ROUNDOFF."""
    seg = shapely.LineString([a, b])
    ends = m.p[:, m.facets].T  # (n_facets, 2 ends, 2)
    d0 = shapely.distance(seg, shapely.points(ends[:, 0]))
    d1 = shapely.distance(seg, shapely.points(ends[:, 1]))
    return ends[(d0 <= ROUNDOFF) & (d1 <= ROUNDOFF)]


def _boundary_lengths(m):
    out = {}
    for name, facets in m.boundaries.items():
        e = m.p[:, m.facets[0, facets]] - m.p[:, m.facets[1, facets]]
        out[name] = np.hypot(*e).sum()
    return out


@pytest.mark.parametrize("spec, lines", [
    ("lshape", [[[0.5, 0.5], [0.5, 0.25]], [[0.5, 0.5], [0.25, 0.5]]]),
    # crossing, oblique, and through a point where another line ends
    ("square", [[[0.1, 0.1], [0.9, 0.7]], [[0.1, 0.7], [0.9, 0.1]], [[0.5, 0.4], [0.5, 0.9]]]),
    ("koch:1", [[[0.3, 0.3], [0.7, 0.35], [0.5, 0.6]]]),
])
def test_embedded_lines_are_unions_of_mesh_edges(spec, lines):
    base = meshes.parse_base(spec)
    lines = [np.array(c, dtype=float) for c in lines]
    plain = meshes.mesh(base, 0.05)
    m = meshes.mesh(base, 0.05, embed=lines)
    assert_allclose(mesh_quality(m)["area"], base.area, rtol=SUM_RTOL)
    # Boundary tags: the same names, covering the same rings (lengths), on the polygon.
    assert m.boundaries.keys() == plain.boundaries.keys()
    for name, length in _boundary_lengths(m).items():
        assert_allclose(length, _boundary_lengths(plain)[name], rtol=SUM_RTOL)
    # Each segment is the union of the mesh edges on it: their lengths add up to its length
    # (no edge crosses it, none is missing), and their nodes are exactly on it.
    for c in lines:
        for a, b in zip(c[:-1], c[1:]):
            e = _edges_on(m, a, b)
            assert_allclose(np.hypot(*(e[:, 0] - e[:, 1]).T).sum(), np.hypot(*(b - a)), rtol=SUM_RTOL)
            if a[0] == b[0]:  # axis-parallel: nodes exactly on the line (Gmsh's 16 digits snapped)
                assert (e[..., 0] == a[0]).all()
    # Without embedding the lines are not mesh edges (the test can fail).
    a, b = lines[0][:2]
    e = _edges_on(plain, a, b)
    assert np.hypot(*(e[:, 0] - e[:, 1]).T).sum() < 0.99 * np.hypot(*(b - a))


def test_embedding_is_in_the_cache_key_and_checked(lshape):
    base = lshape
    opt = {"h": 0.1}
    seg = embedded_segments(base, [np.array([[0.5, 0.5], [0.5, 0.25]])])
    assert cache_key(base, opt) != cache_key(base, {**opt, "embed": seg})
    assert embedded_segments(base, [np.array([[0.5, 0.5], [0.5, 0.25]])]).shape == (1, 2, 2)
    # Two crossing lines: four segments meeting at the crossing.
    cross = embedded_segments(base, [np.array([[0.1, 0.2], [0.3, 0.2]]), np.array([[0.2, 0.1], [0.2, 0.3]])])
    assert cross.shape == (4, 2, 2) and (np.isclose(cross, 0.2).all(axis=-1)).any(axis=-1).all()
    with pytest.raises(meshes.GeometryError, match="leaves the base"):
        meshes.mesh(base, 0.1, embed=[np.array([[0.25, 0.25], [0.75, 0.75]])])
    with pytest.raises(meshes.GeometryError, match="along the boundary"):
        meshes.mesh(base, 0.1, embed=[np.array([[0.5, 0.5], [0.75, 0.5]])])
    with pytest.raises(meshes.InputError, match="embedded line 0"):
        meshes.mesh(base, 0.1, embed=[np.array([[0.5, np.nan], [0.2, 0.2]])])
