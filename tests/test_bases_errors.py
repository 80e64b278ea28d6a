"""The bad-input catalogue: every case raises the right type with a message saying what and where."""

import json

import numpy as np
import pytest

import meshes
from meshes import GeometryError, InputError

SQUARE9 = [(0, 0), (9, 0), (9, 9), (0, 9)]


@pytest.mark.parametrize(
    "shell, holes, message",
    [
        # self-intersection (a bow tie), the crossing point named
        ([(0, 0), (1, 1), (1, 0), (0, 1)], [], "shell intersects itself at (0.5, 0.5)"),
        # crossing through a shared vertex
        ([(0, 0), (1, 1), (2, 2), (2, 0), (1, 1), (0, 2)], [], "shell intersects itself at (1, 1)"),
        # ... lobes of opposite orientation: out-going and in-coming edges do not alternate at (2, 2)
        ([(0, 0), (2, 2), (4, 3), (4, 1), (2, 2), (0, 4)], [],
         "shell intersects itself at (2, 2) (normalised (0.5, 0.5)) (the boundary crosses through a vertex)"),
        # touching that cuts the interior: two squares joined at one corner, traversed as one ring
        ([(0, 0), (2, 0), (2, 2), (4, 2), (4, 4), (2, 4), (2, 2), (0, 2)], [],
         "the interior falls apart into pieces joined only at points, at (2, 2) (normalised (0.5, 0.5))"),
        # ... and a vertex on another edge, cutting off a triangle
        ([(0, 0), (4, 0), (4, 4), (2, 0.0), (0, 4)], [], "falls apart into pieces joined only at points, at (2, 0)"),
        # overlap along a stretch (a slit whose sides run on one line)
        ([(0, 0), (4, 0), (4, 4), (2, 4), (2, 2), (1, 1), (2, 3), (2, 4), (0, 4)], [],
         "shell overlaps itself along a stretch from (2, 3)"),
        ([(0, 0), (1, 1)], [], "shell: needs at least 3 distinct vertices, got 2"),
        ([(0, 0), (0, 0), (1, 1), (1, 1)], [], "shell: needs at least 3 distinct vertices, got 2"),
        ([(0, 0), (1, 0), (3, 0)], [], "shell has zero area: all 3 vertices are collinear"),
        ([(0, 0), (1, 0), (np.nan, 1)], [], "shell: vertex 2 has a NaN or infinite coordinate (nan, 1.0)"),
        ([(0, 0), (1, 0), (1, np.inf)], [], "shell: vertex 2 has a NaN or infinite coordinate (1.0, inf)"),
        ([(0, 0), (-np.inf, 0), (1, 1)], [], "shell: vertex 1 has a NaN or infinite coordinate"),
        ([(0, 0), (4, 0), (4, 4), (0, 4), (2, 4)], [], "zero-width spike) at (0, 4)"),
        ([[0, 0, 0], [1, 1, 1]], [], "shell: expected an (n, 2) array of vertices, got shape (2, 3)"),
        ("abc", [], "shell: vertices are not numbers"),
        # holes
        ([(0, 0), (2, 0), (2, 2), (0, 2)], [[(3, 3), (4, 3), (4, 4)]], "hole 0 lies outside the shell"),
        (SQUARE9, [[(1, 1), (4, 1), (4, 4), (1, 4)], [(3, 3), (6, 3), (6, 6), (3, 6)]],
         "hole 0 and hole 1 intersect at (3, 4)"),
        (SQUARE9, [[(1, 1), (4, 1), (4, 4), (1, 4)], [(2, 1), (3, 1), (3, 2)]],
         "hole 0 and hole 1 overlap along a stretch from (2, 1)"),
        # two holes touching each other and the shell cut the interior in two
        (SQUARE9, [[(0, 1), (4, 1), (4, 4), (1, 4)], [(4, 4), (9, 4), (5, 5)]],
         "the interior falls apart into pieces joined only at points, near ("),
        (SQUARE9, [[(1, 1), (3, 1), (3, 3), (1, 3)], [(3, 3), (5, 3), (5, 5), (3, 5)], [(1, 3), (3, 5), (1, 5)]],
         "the interior falls apart into pieces joined only at points, near ("),
        # a hole crossing the shell
        (SQUARE9, [[(1, 1), (10, 1), (4, 4)]], "shell and hole 0 intersect at (9, "),
        (SQUARE9, [[(1, 1), (4, 1), (4, 4), (1, 4)], [(2, 2), (3, 2), (3, 3), (2, 3)]],
         "hole 1 lies inside hole 0"),
        (SQUARE9, [[(1, 1), (3, 3), (3, 1), (1, 3)]], "hole 0 intersects itself at (2, 2)"),
        (SQUARE9, [[(1, 1), (2, 1)]], "hole 0: needs at least 3 distinct vertices, got 2"),
    ],
)
def test_geometry_errors(shell, holes, message):
    with pytest.raises(GeometryError) as err:
        meshes.make_base(shell, holes)
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_validity_is_checked_on_the_normalised_polygon():
    # A slit one ulp wide at x = a: valid as given, but dividing by the side 3 merges its two
    # sides. The normalised polygon, the one every consumer uses, is what is validated: the
    # slit closes into a zero-width spike and is refused, naming the raw and normalised point.
    import shapely

    a = 1.5081632653061225
    b = np.nextafter(a, 2.0)
    assert b != a and b / 3 == a / 3
    ring = np.array([(0, 0), (3, 0), (3, 3), (b, 3), (b, 1), (a, 1), (a, 3), (0, 3)])
    assert shapely.Polygon(ring).is_valid
    with pytest.raises(GeometryError, match=r"zero-width spike\) at \(1\.508163265, 1\) \(normalised \(0\.50272"):
        meshes.make_base(ring)
    # Every accepted float base is valid as stored.
    ok = meshes.make_base(np.array([(0, 0), (3, 0), (3, 3), (1.6, 3), (1.6, 1), (1.5, 1), (1.5, 3), (0, 3)]))
    assert ok.to_shapely().is_valid


def test_repairs_are_reported_and_shape_preserving():
    cw = meshes.make_base([(0, 0), (0, 1), (1, 1), (1, 0)])
    assert cw.repairs == ("shell: reversed to counter-clockwise",)
    assert cw.area == 1.0
    messy = meshes.make_base([(0, 0), (1, 0), (2, 0), (2, 0), (2, 2), (0, 2), (0, 0)])
    assert messy.repairs == ("shell: merged 1 repeated vertex", "shell: merged 1 collinear vertex")
    assert messy.n_vertices == 4 and messy.area == 1.0
    ccw_hole = meshes.make_base(SQUARE9, [[(1, 1), (4, 1), (4, 4), (1, 4)]])
    assert ccw_hole.repairs == ("hole 0: reversed to clockwise",)
    np.testing.assert_allclose(ccw_hole.area, (81 - 9) / 81, rtol=1e-15)
    # The built-in families never report repairs: their construction is not user input.
    assert meshes.parse_base("vicsek:3").repairs == ()


@pytest.mark.parametrize(
    "spec, message",
    [
        ("vicsek:9", "vicsek:9 would have 3,125,004 vertices, more than the limit of 250,000"),
        ("minkowski:7", "minkowski:7 would have 8,388,608 vertices, more than the limit of 250,000"),
        ("koch:9", "koch:9 would have 786,432 vertices"),
        ("koch-quadratic:8:1/5", "koch-quadratic:8:1/5 would have 1,562,500 vertices"),
        ("disk:1000000", "disk:1000000 would have 1,000,000 vertices"),
        ("foo:1", "base spec 'foo:1': unknown family 'foo'; known: convex:N:SEED"),
        ("", "base spec must be a non-empty string"),
        ("vicsek", "base spec 'vicsek': expected vicsek:L"),
        ("vicsek:1:2", "base spec 'vicsek:1:2': expected vicsek:L"),
        ("vicsek:x", "base spec 'vicsek:x': L must be an integer, got 'x'"),
        ("vicsek:-1", "vicsek: level must be an integer >= 0, got -1"),
        ("square:2", "base spec 'square:2': expected square"),
        ("rect:1", "base spec 'rect:1': expected rect:W:H"),
        ("rect:0:1", "rect: width must be a positive finite number, got 0"),
        ("rect:1:nan", "rect: height must be a positive finite number, got nan"),
        ("rect:a:1", "base spec 'rect:a:1': W must be a number, got 'a'"),
        ("disk:2", "disk: the number of sides must be an integer >= 3, got 2"),
        ("convex:5", "base spec 'convex:5': expected convex:N:SEED"),
        ("convex:5:-3", "convex: SEED must be an integer >= 0, got -3"),
        ("koch-quadratic:2:1", "koch-quadratic: BUMP must lie strictly between -1 and 1 and not be 0, got '1'"),
        ("koch-quadratic:2:0", "koch-quadratic: BUMP must lie strictly between -1 and 1 and not be 0, got '0'"),
        ("koch-quadratic:2:zz", "koch-quadratic: BUMP must be a number like 0.25 or -1/4, got 'zz'"),
        ("file:", "base spec 'file:': expected file:PATH"),
        ("file:/nonexistent/base.wkt", "file '/nonexistent/base.wkt': cannot be read"),
    ],
)
def test_spec_errors(spec, message):
    with pytest.raises(InputError) as err:
        meshes.parse_base(spec)
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_generator_errors():
    init = np.array([[0, 0], [1, 0], [1, 1], [0, 1]])
    with pytest.raises(InputError, match=r"generator: must run from \(0, 0\) to \(1, 0\)"):
        meshes.iterate_generator(init, [(0, 0), (0.5, 0.2), (1, 0.1)], 1)
    with pytest.raises(InputError, match="generator: has a zero-length segment"):
        meshes.iterate_generator(init, [(0, 0), (0.5, 0), (0.5, 0), (1, 0)], 1)
    with pytest.raises(InputError, match="level must be an integer >= 0, got 1.5"):
        meshes.iterate_generator(init, [(0, 0), (1, 0)], 1.5)


@pytest.mark.parametrize(
    "name, text, message",
    [
        ("bad.wkt", "POLYGON ((0 0, 1 0", "invalid WKT"),
        ("two.wkt", "MULTIPOLYGON (((0 0, 1 0, 1 1, 0 0)), ((2 2, 3 2, 3 3, 2 2)))", "expected one Polygon, got a MultiPolygon"),
        ("line.wkt", "LINESTRING (0 0, 1 1)", "expected one Polygon, got a LineString"),
        ("bad.geojson", "{not json", "invalid JSON"),
        ("pt.geojson", json.dumps({"type": "Point", "coordinates": [0, 0]}), "expected one Polygon, got a Point"),
        ("cols.csv", "0 0\n1 0 5\n", "line 2: expected two columns x, y, got 3"),
        ("nan.csv", "x,y\n0,0\n1,a\n", "line 3: not a number"),
        ("empty.csv", "# nothing\n", "no vertices found"),
        ("cross.csv", "0,0\n1,1\n1,0\n0,1\n", "shell intersects itself at (0.5, 0.5)"),
    ],
)
def test_file_errors(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(InputError) as err:
        meshes.parse_base(f"file:{path}")
    assert message in str(err.value)


@pytest.mark.parametrize(
    "name, text",
    [
        ("l.wkt", "POLYGON ((0 0, 2 0, 2 1, 1 1, 1 2, 0 2, 0 0))"),
        ("l.geojson", json.dumps({"type": "Feature", "geometry": {
            "type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2], [0, 0]]]}})),
        ("l.csv", "x,y\n0,0\n2,0\n2,1\n1,1\n1,2\n0,2\n"),
        ("l.txt", "0 0\n0 2\n1 2\n1 1\n2 1\n2 0\n"),  # clockwise: reoriented
    ],
)
def test_file_formats_give_the_lshape(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    base = meshes.parse_base(f"file:{path}")
    ref = meshes.parse_base("lshape")
    assert base.integer is not None and base.integer.denominator == 2
    assert base.area == ref.area and base.n_vertices == 6
    assert {tuple(v) for v in base.shell.tolist()} == {tuple(v) for v in ref.shell.tolist()}
    assert ("shell: reversed to counter-clockwise" in base.repairs) == name.endswith(".txt")


def test_file_with_hole_and_floats(tmp_path):
    path = tmp_path / "holed.wkt"
    path.write_text("POLYGON ((0 0, 3.5 0, 3.5 3.5, 0 3.5, 0 0), (1 1, 1 2, 2 2, 2 1, 1 1))")
    base = meshes.parse_base(f"file:{path}")
    assert base.integer is None and len(base.holes) == 1
    np.testing.assert_allclose(base.area, (3.5**2 - 1) / 3.5**2, rtol=1e-15)
