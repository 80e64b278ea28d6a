"""FEM ridges: the square's diagonals, the rectangle's network, no valleys, pruning, GeoJSON."""

import json

import numpy as np
import pytest
import skfem
from numpy.testing import assert_allclose

from continuum.fem_ridges import fem_ridges
from continuum.polylines import hausdorff
from continuum.io import read_solution_vtu, write_ridges_geojson, write_solution_vtu
from continuum.solve import solve


def test_square_diagonals_one_junction_four_corners():
    m = skfem.MeshTri.init_sqsymmetric().refined(4)  # h = 1/16, diagonals are mesh edges
    sol = solve(m, "l2", k=0.8)
    r = fem_ridges(sol)
    assert len(r.ridges) == 4
    assert_allclose(r.junctions, [[0.5, 0.5]], atol=1e-14)
    assert_allclose(np.sort(r.endpoints, axis=0), [[0, 0], [0, 0], [1, 1], [1, 1]], atol=1e-14)
    diag = [np.array([[0, 0], [1, 1.0]]), np.array([[0, 1], [1, 0.0]])]
    # Both sides sampled every 1e-3: the sampled distance is exact to half a step.
    assert hausdorff([x.points for x in r.ridges], diag, 1e-3) <= 0.5e-3 + 1e-12
    # Height rises along a diagonal with slope k sin(pi/4) = k / sqrt(2) (the paper: ridges are
    # less steep than theta); the pile is exact on this mesh, so only round-off differs.
    for x in r.ridges:
        s = np.hypot(*(x.points - x.points[0]).T)
        slope = np.polyfit(s, x.heights, 1)[0]
        assert_allclose(abs(slope), 0.8 / np.sqrt(2), rtol=1e-12)


def test_oblique_ridges_are_bridged_and_thinned():
    # Tensor mesh: one diagonal is against the mesh; it is found as one polyline per arm.
    x = np.linspace(0, 1, 33)
    sol = solve(skfem.MeshTri.init_tensor(x, x), "l2")
    r = fem_ridges(sol)
    assert len(r.ridges) == 4 and len(r.junctions) == 1 and len(r.endpoints) == 4
    diag = [np.array([[0, 0], [1, 1.0]]), np.array([[0, 1], [1, 0.0]])]
    # The corner elements' ridge is missed by at most one cell diagonal.
    assert hausdorff([x.points for x in r.ridges], diag, 1e-3) <= np.sqrt(2) / 32 + 0.5e-3


def test_rectangle_network_and_no_valley_at_reflex_corner(lshape):
    import meshes

    b = meshes.parse_base("rect:1:0.5")
    sol = solve(meshes.mesh(b, 0.02), "l2")
    r = fem_ridges(sol)
    assert len(r.junctions) == 2 and len(r.endpoints) == 4 and len(r.ridges) == 5
    assert_allclose(np.sort(r.junctions[:, 0]), [0.25, 0.75], atol=0.03)  # within ~1.5 h
    lsh = lshape
    sol = solve(meshes.mesh(lsh, 0.02), "l2")
    pts = fem_ridges(sol).points()
    # The reflex corner is a valley (convex kink): no crest edge within 2 h of it.
    assert np.hypot(*(pts - lsh.reflex_vertices[0]).T).min() > 0.04


def test_pruning_removes_branches_of_small_boundary_wiggles():
    import meshes

    # A square whose bottom side carries 10 teeth 0.1 wide and 0.03 high. The exact medial
    # axis has a branch at every tooth tip and a bisector above every valley (between two
    # tips): boundary detail of size ~0.1.
    n = 10
    xs = np.linspace(0, 1, 2 * n + 1)
    bottom = np.column_stack([xs, np.where(np.arange(2 * n + 1) % 2 == 1, 0.03, 0.0)])
    b = meshes.make_base(np.vstack([bottom, [[1, 1], [0, 1]]]), name="sawtooth")
    sol = solve(meshes.mesh(b, 0.01), "l2")
    raw = fem_ridges(sol, min_branch=0.0)
    default = fem_ridges(sol)
    coarse = fem_ridges(sol, min_branch=0.25)
    # Unpruned: the tooth branches end on the bottom side, many end points.
    assert np.sum(raw.endpoints[:, 1] < 0.05) >= n
    assert len(default.endpoints) < len(raw.endpoints)
    # Coarse-grained past the teeth's size, what is left is the square's network: one junction
    # near the centre and the four corners' ends (within ~1.5 h of the corners).
    assert len(coarse.junctions) == 1 and len(coarse.ridges) == 4
    assert_allclose(coarse.junctions[0], [0.5, 0.5], atol=0.03)
    corners = np.array([[0, 0.03], [1, 0.03], [0, 1], [1, 1]])
    dist = np.hypot(*(coarse.endpoints[:, None] - corners[None]).transpose(2, 0, 1)).min(axis=1)
    assert dist.max() < 0.035
    assert coarse.pruned_edges > default.pruned_edges > 0


def test_vtu_and_geojson_round_trip(tmp_path):
    m = skfem.MeshTri.init_sqsymmetric().refined(2)
    sol = solve(m, "l1", k=2.0)
    write_solution_vtu(tmp_path / "s.vtu", sol)
    p, t, h, g = read_solution_vtu(tmp_path / "s.vtu")
    assert_allclose(p, m.p.T, rtol=0, atol=0)
    assert_allclose(h, sol.h, rtol=0, atol=0)
    assert_allclose(g, sol.grad, rtol=0, atol=0)
    np.testing.assert_array_equal(t, m.t.T)
    r = fem_ridges(sol)
    write_ridges_geojson(tmp_path / "r.geojson", r, {"norm": "l1"})
    doc = json.loads((tmp_path / "r.geojson").read_text())
    lines = [f for f in doc["features"] if f["geometry"]["type"] == "LineString"]
    assert len(lines) == len(r.ridges) == 4
    assert doc["properties"]["norm"] == "l1"


def test_bad_angle():
    from meshes.errors import InputError

    sol = solve(skfem.MeshTri.init_sqsymmetric(), "l2")
    with pytest.raises(InputError, match="angle"):
        fem_ridges(sol, angle=0.0)


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_vicsek_ridges_end_at_convex_corners(norm, vicsek3):
    import meshes
    from scipy.spatial import cKDTree

    # Every ridge of a polygon's pile ends at a convex vertex. vicsek:3 has 104 of them.
    b = vicsek3
    sol = solve(meshes.mesh(b, 0.00625), norm)
    r = fem_ridges(sol)
    tol = 2 * sol.p1.h_max  # the last marked edge stops within an element or two of the corner
    cv = b.convex_vertices
    # Each corner is reached (measured: all of them) ...
    assert np.all(cKDTree(r.endpoints).query(cv)[0] < tol)
    # ... and nearly every end point is at a corner (measured 97 %, the rest are band spurs).
    assert np.mean(cKDTree(cv).query(r.endpoints)[0] < tol) > 0.9


def test_smeared_crest_is_seen_across_its_band():
    import meshes
    from scipy.spatial import cKDTree

    from continuum.exact_ridges import exact_ridges
    from continuum.fem_ridges import ridge_edges
    from continuum.polylines import sample_polylines
    from tests.tolerances import FEM_RIDGE_BAND

    # koch-quadratic:3: the crest along y = 1/2 for x in [0.38, 0.45] (the bisector of two reflex
    # vertices) turns by 45 to 65 degrees, but hopf-lax spreads the kink over two element rows:
    # no single facet turns by 30 there, the band across them does.
    b = meshes.parse_base("koch-quadratic:3")
    sol = solve(meshes.mesh(b, 0.005), "l2", method="hopf-lax")
    crest = [r for r in exact_ridges(b, "l2", max_step=1e-3) if np.ptp(r.points[:, 1]) == 0
             and r.points[0, 1] == 0.5 and r.points[:, 0].min() < 0.38 < 0.45 < r.points[:, 0].max()]
    assert len(crest) == 1 and np.degrees(crest[0].angle.min()) > 30
    pts = sample_polylines([crest[0].points], 1e-3)[0]
    pts = pts[(pts[:, 0] > 0.38) & (pts[:, 0] < 0.45)]
    tol = FEM_RIDGE_BAND * sol.p1.h_max
    near = lambda facets: cKDTree(sol.mesh.p[:, sol.mesh.facets[:, facets].ravel()].T).query(pts)[0] < tol  # noqa: E731
    assert near(ridge_edges(sol, 30, reach=1)[0]).all()
    assert near(ridge_edges(sol, 30, reach=0)[0]).mean() < 0.5
