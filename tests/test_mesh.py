"""Gmsh meshes: they tile the base, their boundary lies on the polygon, refinement acts only where asked."""

import numpy as np
import pytest
import shapely
from numpy.testing import assert_allclose

import meshes
from meshes import gmsh_mesh
from meshes.quality import element_sizes, mesh_quality
from tolerances import ROUNDOFF

#: Triangle areas summed over up to ~1e5 elements: relative round-off ~ n * eps.
AREA_RTOL = 1e-10


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SANDPILE_CACHE", str(tmp_path / "cache"))


def _holed():
    shell = np.array([[0, 0], [10, 0], [10, 10], [0, 10]])
    holes = [np.array([[2, 2], [4, 2], [4, 4], [2, 4]]), np.array([[6, 5], [8, 5], [7, 8]])]
    return meshes.make_base(shell, holes, name="holed")


def _check_tiles_base(base, m):
    q = mesh_quality(m)
    assert_allclose(q["area"], base.area, rtol=AREA_RTOL)
    # Boundary nodes on the polygon boundary (the exact segments), and boundary facets sum
    # to the perimeter: no polygon edge is missing or doubled.
    nodes = np.unique(m.facets[:, m.boundaries["boundary"]])
    bnd = base.to_shapely().boundary
    d = shapely.distance(bnd, shapely.points(m.p[:, nodes].T))
    assert d.max() < ROUNDOFF
    e = m.p[:, m.facets[0, m.boundaries["boundary"]]] - m.p[:, m.facets[1, m.boundaries["boundary"]]]
    assert_allclose(np.hypot(*e).sum(), base.perimeter, rtol=AREA_RTOL)
    # Every polygon vertex is a mesh node.
    verts = np.vstack(base.rings)
    found = {tuple(v) for v in m.p.T.tolist()}
    assert all(tuple(v) in found for v in verts.tolist())  # exactly (snapped after Gmsh's 16 digits)
    return q


@pytest.mark.parametrize("spec, h", [("square", 0.1), ("lshape", 0.05), ("vicsek:3", 0.03), ("koch:3", 0.03),
                                     ("disk:64", 0.05)])
def test_mesh_tiles_base(spec, h):
    base = meshes.parse_base(spec)
    m = meshes.mesh(base, h)
    q = _check_tiles_base(base, m)
    assert q["min_angle"] > 20  # Frontal-Delaunay on these shapes gives > 30 degrees; 20 is the alarm
    # Away from short boundary edges the target size holds: the longest edge is about h.
    assert q["h_max"] <= 1.5 * h


def test_mesh_vicsek4_and_minkowski3():
    for spec in ("vicsek:4", "minkowski:3"):
        base = meshes.parse_base(spec)
        m = meshes.mesh(base, 0.02)
        _check_tiles_base(base, m)
        assert len(m.boundaries["boundary"]) >= base.n_vertices  # every polygon edge is a mesh edge


def test_mesh_with_holes_tags_each_ring():
    base = _holed()
    m = meshes.mesh(base, 0.05)
    _check_tiles_base(base, m)
    assert set(m.boundaries) == {"boundary", "shell", "hole0", "hole1"}
    parts = [m.boundaries[k] for k in ("shell", "hole0", "hole1")]
    assert sum(len(p) for p in parts) == len(m.boundaries["boundary"])
    for ring, facets in zip(base.rings, parts):
        d = shapely.distance(shapely.LinearRing(ring), shapely.points(m.p[:, m.facets[:, facets].ravel()].T))
        assert d.max() < ROUNDOFF
    # No triangle inside a hole.
    centroids = m.p[:, m.t].mean(axis=1)
    for hole in base.holes:
        assert not shapely.contains_xy(shapely.Polygon(hole), *centroids).any()


def _targets_distance(m, pts):
    c = m.p[:, m.t].mean(axis=1).T
    return np.sqrt(((c[:, None, :] - pts[None, :, :]) ** 2).sum(-1)).min(axis=1)


def test_refinement_only_where_asked(lshape):
    base = lshape
    h = 0.05
    plain = meshes.mesh(base, h)
    fine = meshes.mesh(base, h, refine=True)
    _check_tiles_base(base, fine)
    hm, r0 = h / 8, 2 * h / 8
    r1 = r0 + 3 * (h - hm)
    corner = base.reflex_vertices
    d_fine = _targets_distance(fine, corner)
    s_fine = element_sizes(fine)
    # Inside r0 the size is h_min (longest edge of a Delaunay triangle: up to ~1.5 x target).
    assert s_fine[d_fine < r0].max() <= 1.5 * hm
    # Beyond r1 (plus one element) the refined mesh looks like the plain one.
    far_f = s_fine[d_fine > r1 + h]
    far_p = element_sizes(plain)[_targets_distance(plain, corner) > r1 + h]
    assert_allclose(np.median(far_f), np.median(far_p), rtol=0.05)  # same target h, sampling noise ~ 1 %
    assert far_f.min() > 0.5 * h
    # The ramp region holds many more elements: area pi r1^2 / 4 (a 270-degree corner, ~3/4
    # of the disk) at sizes between h_min and h.
    near_f, near_p = (d_fine < r1).sum(), (_targets_distance(plain, corner) < r1).sum()
    assert near_f > 4 * near_p


def test_refinement_extra_points_and_curves(square):
    base = square
    h = 0.1
    curve = np.array([[0.2, 0.5], [0.8, 0.5]])
    m = meshes.mesh(base, h, curves=[curve], h_min=0.01)
    c = m.p[:, m.t].mean(axis=1).T
    s = element_sizes(m)
    d = shapely.distance(shapely.LineString(curve), shapely.points(c))
    assert s[d < 0.02].max() <= 1.5 * 0.01
    assert s[d > 0.02 + 3 * (h - 0.01) + h].min() > 0.5 * h
    m2 = meshes.mesh(base, h, points=[[0.5, 0.5]], h_min=0.01)
    assert m2.t.shape[1] < m.t.shape[1]


def test_cache_reuses_and_keys_on_options(tmp_path, vicsek2):
    base = meshes.parse_base("vicsek:1")
    p1 = gmsh_mesh.mesh_file(base, 0.1)
    assert p1.parent == tmp_path / "cache" and p1.suffix == ".msh"
    mtime = p1.stat().st_mtime_ns
    assert gmsh_mesh.mesh_file(base, 0.1) == p1 and p1.stat().st_mtime_ns == mtime
    assert gmsh_mesh.mesh_file(base, 0.1, refine=True) != p1
    assert gmsh_mesh.mesh_file(base, 0.05) != p1
    assert gmsh_mesh.mesh_file(vicsek2, 0.1) != p1
    assert p1.read_text().startswith("$MeshFormat\n4.1 ")


@pytest.mark.parametrize("name, spec", [("square_h0.1", "square"), ("vicsek2_h0.05", "vicsek:2"),
                                        ("lshape_h0.1_refined", "lshape")])
def test_packaged_meshes(name, spec):
    m = gmsh_mesh.packaged_mesh(name)
    _check_tiles_base(meshes.parse_base(spec), m)


@pytest.mark.parametrize(
    "kwargs, msg",
    [
        ({"h": -1}, "h must be positive and finite, got -1"),
        ({"h": float("nan")}, "h must be positive and finite"),
        ({"h": "a"}, "h must be a number, got 'a'"),
        ({"h": 2.0}, "exceeds the base's size 1"),
        ({"h": 1e-5}, "triangles requested, more than"),
        ({"h": 0.1, "h_min": 0.2, "refine": True}, "h_min = 0.2 must not exceed h = 0.1"),
        ({"h": 0.1, "points": [[0, np.inf]]}, "refinement points must be a finite (k, 2) array"),
        ({"h": 0.1, "curves": [[[0, 0]]]}, "refinement curve 0 must be a finite"),
        ({"h": 0.1, "refine": True, "radius": (0.2, 0.1)}, "refinement radii must increase"),
    ],
)
def test_bad_mesh_requests(kwargs, msg, lshape):
    with pytest.raises(meshes.InputError) as err:
        meshes.mesh(lshape, **kwargs)
    assert msg in str(err.value)


def test_gmsh_failure_becomes_geometry_error(monkeypatch, square):
    import gmsh

    def boom(dim):
        raise Exception("simulated Gmsh failure")

    monkeypatch.setattr(gmsh.model.mesh, "generate", boom)
    with pytest.raises(meshes.GeometryError, match=r"Gmsh failed to mesh 'square': simulated Gmsh failure"):
        meshes.mesh(square, 0.1, cache=False)


def test_unknown_packaged_mesh():
    with pytest.raises(meshes.InputError, match="no packaged mesh 'nope'; known: lshape_h0.1_refined"):
        gmsh_mesh.packaged_mesh("nope")


def test_damaged_cache_entry_is_remeshed(square):
    base = square
    path = gmsh_mesh.mesh_file(base, 0.2)
    path.write_text("$MeshFormat\n4.1 0 8\n$EndMeshFormat\ngarbage\n")
    m = meshes.mesh(base, 0.2)
    _check_tiles_base(base, m)
    assert gmsh_mesh.mesh_file(base, 0.2) == path and "garbage" not in path.read_text()


@pytest.mark.slow
def test_mesh_minkowski3_fine_and_refined():
    base = meshes.parse_base("minkowski:3")
    for refine in (False, True):
        m = meshes.mesh(base, 0.005, refine=refine)
        q = _check_tiles_base(base, m)
        assert q["min_angle"] > 25 and q["h_max"] <= 1.5 * 0.005
