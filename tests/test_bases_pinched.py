"""Weakly simple bases: rings touching at points, from files and from random polyominoes,
against GEOS (an independent implementation) on the OGC normal form."""

import numpy as np
import pytest
import shapely
import shapely.affinity
from hypothesis import given, settings
from hypothesis import strategies as st

import meshes


def _same(base, geom):
    """``base`` is ``geom`` (integer coordinates) translated to the origin: same point set, both
    forms GEOS-valid (compared on the integer form, exact in float64)."""
    lo = np.array(geom.bounds[:2])
    ig = base.integer
    poly = shapely.Polygon(ig.shell + lo, [h + lo for h in ig.holes])
    return poly.is_valid and base.to_shapely().is_valid and shapely.equals(poly, geom)


def _raw_ring(level):
    ring, _ = meshes.iterate_generator(np.array([[0, 0], [1, 0], [1, 1], [0, 1]]),
                                       meshes.families.koch_quadratic_generator("1/3"), level)
    return ring


@pytest.mark.parametrize("fmt", ["csv", "wkt", "geojson", "ogc.wkt"])
def test_file_bases_touching_at_points_are_read_like_the_family(tmp_path, fmt, koch_quadratic2):
    # The raw self-touching ring of koch-quadratic:2 (csv, wkt, geojson), or its OGC form with
    # 8 holes touching the shell (ogc.wkt): the same base as the family builds.
    want = koch_quadratic2
    ring = _raw_ring(2)
    path = tmp_path / f"k2.{fmt}"
    if fmt == "csv":
        path.write_text("\n".join(f"{x},{y}" for x, y in ring) + "\n")
    elif fmt == "wkt":
        path.write_text(shapely.Polygon(ring).wkt)
    elif fmt == "geojson":
        import json

        path.write_text(json.dumps(shapely.geometry.mapping(shapely.Polygon(ring))))
    else:
        path.write_text(shapely.Polygon(want.integer.shell, want.integer.holes).wkt)
    base = meshes.parse_base(f"file:{path}")
    assert base.integer is not None and base.integer.denominator == want.integer.denominator
    assert len(base.holes) == 8
    np.testing.assert_array_equal(base.integer.pinches, want.integer.pinches)
    assert shapely.equals(base.to_shapely(), want.to_shapely())


def test_file_base_refused_when_it_falls_apart(tmp_path):
    path = tmp_path / "eight.wkt"
    path.write_text("POLYGON ((0 0, 2 0, 2 2, 4 2, 4 4, 2 4, 2 2, 0 2, 0 0))")
    with pytest.raises(meshes.GeometryError, match=r"falls apart into pieces joined only at points, at \(2, 2\)"):
        meshes.parse_base(f"file:{path}")


@st.composite
def polyominoes(draw):
    """A 6 x 6 block of cells minus a random set, united by GEOS: removed cells that meet at
    corners make holes touching each other or the shell (pinches), or cut the block into
    parts joined at corners (a MultiPolygon)."""
    n = 6
    gone = set(draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), min_size=0, max_size=14)))
    cells = [(i, j) for i in range(n) for j in range(n) if (i, j) not in gone]
    if not cells:
        cells = [(0, 0)]
    return shapely.union_all([shapely.box(i, j, i + 1, j + 1) for i, j in cells])


def _ring(r, ccw):
    """Integer vertices of a GEOS ring, open, in the asked orientation."""
    xy = np.rint(np.asarray(r.coords[:-1])).astype(np.int64)
    return xy if shapely.LinearRing(xy).is_ccw == ccw else xy[::-1]


def _splice(shell, hole):
    """Join ``hole`` into the ``shell`` ring at a vertex they share, or None."""
    sk = {tuple(p): k for k, p in enumerate(shell.tolist())}
    for m, p in enumerate(hole.tolist()):
        if tuple(p) in sk:
            k = sk[tuple(p)]
            h = np.roll(hole, -m, axis=0)
            return np.vstack([shell[: k + 1], h[1:], h[:1], shell[k + 1:]])
    return None


@settings(max_examples=150, deadline=None)
@given(polyominoes())
def test_random_polyominoes_agree_with_geos(union):
    # GEOS's union is the reference. Given in OGC form (holes may touch), the base must be
    # the same point set, GEOS-valid; splicing a hole that touches the shell into the shell
    # ring (the pocket's "inverted" form) gives the same base. Two parts of a MultiPolygon
    # joined at a corner, read as one ring, fall apart and are refused.
    if union.geom_type != "Polygon":
        parts = [p for p in union.geoms if not p.interiors]
        for i in range(len(parts)):
            for j in range(i + 1, len(parts)):
                ring = _splice(_ring(parts[i].exterior, True), _ring(parts[j].exterior, True))
                if ring is not None:
                    with pytest.raises(meshes.GeometryError, match="falls apart|intersects"):
                        meshes.make_base(ring)
                    return
        return
    shell = _ring(union.exterior, True)
    holes = [_ring(r, False) for r in union.interiors]
    base = meshes.make_base(shell, holes)
    assert _same(base, union)
    # pinches: every point where two rings of GEOS's polygon meet is one
    rings = [shapely.LinearRing(r) for r in [shell, *holes]]
    want = set()
    for i in range(len(rings)):
        for j in range(i + 1, len(rings)):
            want |= {tuple(p) for p in shapely.get_coordinates(shapely.intersection(rings[i], rings[j])).tolist()}
    lo = shell.min(axis=0)
    assert {tuple(p) for p in (base.integer.pinches + lo).tolist()} == want
    for k, hole in enumerate(holes):
        ring = _splice(shell, hole)
        if ring is not None:
            spliced = meshes.make_base(ring, [h for m, h in enumerate(holes) if m != k])
            assert shapely.equals(spliced.to_shapely(), base.to_shapely())
            np.testing.assert_array_equal(spliced.integer.pinches, base.integer.pinches)
            break


@pytest.mark.parametrize("shell, holes, reflex, convex", [
    # a hole's tip on the shell's bottom edge: the edge is split there; both wedges at the tip are convex
    ([(0, 0), (10, 0), (10, 10), (0, 10)], [[(5, 0), (7, 3), (3, 3)]], {(7, 3), (3, 3)}, 6),
    # two holes touching at a corner: each is reflex in its own ring, the two wedges are convex
    ([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (2, 1), (2, 2), (1, 2)], [(2, 2), (3, 2), (3, 3), (2, 3)]],
     {(1, 2), (2, 1), (1, 1), (2, 3), (3, 3), (3, 2)}, 6),
    # a hole on the shell's reflex corner: it splits the 270-degree wedge into two of 90
    ([(0, 0), (10, 0), (10, 5), (5, 5), (5, 10), (0, 10)], [[(3, 3), (5, 3), (5, 5), (3, 5)]],
     {(3, 3), (5, 3), (3, 5)}, 7),
])
def test_corners_are_classified_by_their_interior_wedge(shell, holes, reflex, convex):
    base = meshes.make_base(np.array(shell), [np.array(h) for h in holes])
    den = base.integer.denominator
    assert {tuple(p) for p in np.rint(base.reflex_vertices * den).astype(int).tolist()} == reflex
    assert len(base.reflex_vertices) == len(reflex) and len(base.convex_vertices) == convex
    assert len(base.reflex_vertices) + len(base.convex_vertices) == base.n_vertices


def test_the_papers_base_has_no_reflex_pinch(koch_quadratic3):
    # In the raw self-touching ring each passage through a pinch goes round its own bump's
    # corner, so the raw ring's own turns classify every corner by its true wedge.
    base = koch_quadratic3
    ring = _raw_ring(3)
    a = ring - np.roll(ring, 1, axis=0)
    b = np.roll(ring, -1, axis=0) - ring
    turn = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    assert (len(base.reflex_vertices), len(base.convex_vertices)) == ((turn < 0).sum(), (turn > 0).sum())
    pinch = {tuple(p) for p in base.pinches.tolist()}
    assert not pinch & {tuple(p) for p in base.reflex_vertices.tolist()}
