"""meshes.grid_mesh: the integer grid's cells inside a base, cut by both diagonals."""

import numpy as np
import pytest
import skfem

import meshes
import naive
from meshes import GeometryError, InputError, grid_mesh
from meshes.grid_mesh import grid_aligned
from tolerances import ROUNDOFF

SPECS = ["square", "rect:3:2", "lshape", "vicsek:2", "minkowski:2", "vicsek:3"]


def holed():
    # A 6 x 6 square with two square holes (integer form, denominator 6).
    shell = np.array([[0, 0], [6, 0], [6, 6], [0, 6]])
    holes = [np.array([[1, 1], [1, 3], [3, 3], [3, 1]]), np.array([[4, 4], [4, 5], [5, 5], [5, 4]])]
    return meshes.make_base(shell, holes, name="holed")


def triangle_areas(m):
    a, b, c = (m.p[:, m.t[k]] for k in range(3))
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


@pytest.mark.parametrize("spec", SPECS + ["holed"])
@pytest.mark.parametrize("mult", [1, 2])
def test_cells_tile_the_base_exactly(spec, mult):
    base = holed() if spec == "holed" else meshes.parse_base(spec)
    d = base.integer.denominator
    n = mult * d
    m = grid_mesh(base, n)
    # Exact: 4 triangles per cell, and the cells' count is the integer area times (n/d)^2.
    assert m.t.shape[1] % 4 == 0
    assert 2 * (m.t.shape[1] // 4) == 2 * naive.area(base.integer.rings) * mult**2
    area = np.abs(triangle_areas(m))
    # Every triangle is a quarter cell, 1/(4 n^2), up to the round-off of coordinates k/n.
    assert np.allclose(area, 0.25 / n**2, rtol=ROUNDOFF * n, atol=0)
    # Sum of N positive terms, each to a few ulps: relative error below N * eps (naive bound).
    assert area.sum() == pytest.approx(base.area, rel=area.size * np.finfo(float).eps + ROUNDOFF)


@pytest.mark.parametrize("spec", SPECS + ["holed"])
def test_boundary_nodes_and_tags(spec):
    import shapely

    base = holed() if spec == "holed" else meshes.parse_base(spec)
    n = 2 * base.integer.denominator
    m = grid_mesh(base, n)
    bf = m.boundaries["boundary"]
    nodes = np.unique(m.facets[:, bf])
    # Boundary nodes are grid points k/n: exactly on the polygon (shapely's distance, round-off).
    d = shapely.distance(base.to_shapely().boundary, shapely.points(m.p[:, nodes].T))
    assert d.max() <= ROUNDOFF
    assert np.array_equal(m.p[:, nodes], np.rint(m.p[:, nodes] * n) / n)
    # Every unit edge of the perimeter is one boundary facet; the rings partition them.
    per = sum(int(np.abs(np.roll(r, -1, 0) - r).sum()) for r in base.integer.rings) * (n // base.integer.denominator)
    assert bf.size == per
    names = ["shell"] + [f"hole{k}" for k in range(len(base.holes))]
    assert sorted(m.boundaries) == sorted(["boundary", *names])
    parts = np.concatenate([m.boundaries[k] for k in names])
    assert np.array_equal(np.sort(parts), np.sort(bf))
    for k, ring in zip(names, base.rings):
        mid = m.p[:, m.facets[:, m.boundaries[k]]].mean(axis=1).T
        ring_line = shapely.LinearRing(ring)
        assert shapely.distance(ring_line, shapely.points(mid)).max() <= ROUNDOFF, k


@pytest.mark.parametrize("spec", ["lshape", "vicsek:2", "holed"])
def test_topology_equals_skfems_own(spec):
    # The facets, t2f and f2t built from the grid are what skfem finds by sorting.
    base = holed() if spec == "holed" else meshes.parse_base(spec)
    m = grid_mesh(base, 2 * base.integer.denominator)
    ref = skfem.MeshTri(m.p, m.t)
    assert np.array_equal(ref.t, m.t)
    assert (m.facets[0] < m.facets[1]).all()
    col = {tuple(f): k for k, f in enumerate(m.facets.T)}
    assert len(col) == m.facets.shape[1] == ref.facets.shape[1]
    perm = np.array([col[tuple(f)] for f in ref.facets.T])
    assert np.array_equal(perm[ref.t2f], m.t2f)
    assert np.array_equal(np.sort(ref.f2t, axis=0), np.sort(m.f2t[:, perm], axis=0))
    assert np.array_equal(np.sort(perm[ref.boundary_facets()]), np.sort(m.boundary_facets()))


def test_l1_pile_exact_on_the_grid(vicsek3):
    # Every kink of vicsek:3's l1 pile is a grid line or diagonal at n = 2D (arms are odd
    # multiples of 1/D wide, so their midlines are grid lines from n = 2D on): P1-exact.
    from continuum import solve
    from continuum.fem_error import fem_errors

    base = vicsek3
    err = fem_errors(solve(grid_mesh(base, 2 * base.integer.denominator), "l1"), base)
    assert err["linf"] <= ROUNDOFF


def test_refusals(vicsek3, square, minkowski2):
    with pytest.raises(InputError, match="n = 54 or 81 would do"):
        grid_mesh(vicsek3, 60)
    with pytest.raises(InputError, match="n = 27 would do"):
        grid_mesh(vicsek3, 10)
    with pytest.raises(InputError, match="no integer form"):
        grid_mesh(meshes.parse_base("disk:16"), 16)
    with pytest.raises(InputError, match="positive integer"):
        grid_mesh(square, 2.0)
    with pytest.raises(InputError, match="positive integer"):
        grid_mesh(square, 0)
    with pytest.raises(InputError, match="triangles"):
        grid_mesh(square, 4096)
    with pytest.raises(InputError, match="meshes.Base"):
        grid_mesh(4, 4)  # a spec string is a base (meshes.as_base); a number is not
    assert grid_mesh("square", 4).t.shape == grid_mesh(square, 4).t.shape
    tri = meshes.make_base(np.array([[0, 0], [4, 0], [0, 4]]), name="tri")
    with pytest.raises(GeometryError, match="oblique edge"):
        grid_mesh(tri, 4)
    assert not grid_aligned(tri) and not grid_aligned(meshes.parse_base("disk:16"))
    assert grid_aligned(minkowski2) and grid_aligned(holed())
