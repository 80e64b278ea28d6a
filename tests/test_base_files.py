"""Base files are read exactly or refused: every reader on careless and hostile input.

Each case either yields the intended polygon (the unit square, area 1) or exits 2 with one line
through the CLI; none is read as another polygon (a BOM or a typo once turned the square into a
triangle of area 0.5).
"""

import json

import pytest

import meshes
from compare.cli import main

SQUARE = "0,0\n1,0\n1,1\n0,1\n"
GEO_SQUARE = {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]]}

READ_AS_SQUARE = [
    ("plain.csv", SQUARE.encode()),
    ("bom.csv", "\ufeff".encode() + SQUARE.encode()),  # a UTF-8 byte-order mark before the first row
    ("bom-header.csv", "\ufeffx,y\n".encode() + SQUARE.encode()),
    ("header.csv", ("x;y\n" + SQUARE).encode()),
    ("comments.csv", ("# my square\n\n" + SQUARE + "# end\n").encode()),
    ("bom.wkt", "\ufeffPOLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))".encode()),
    ("bom.geojson", "\ufeff".encode() + json.dumps(GEO_SQUARE).encode()),
    ("fc.geojson", json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": GEO_SQUARE, "properties": {}}]}).encode()),
]

REFUSED = [
    ("typo-first.csv", "0,0x\n1,0\n1,1\n0,1\n", "line 1: not a number in '0,0x'"),
    ("typo-first-x.csv", "0x,0\n1,0\n1,1\n0,1\n", "line 1: not a number in '0x,0'"),
    ("typo-later.csv", "0,0\n1,0\n1,1x\n0,1\n", "line 3: not a number in '1,1x'"),
    ("header-twice.csv", "x,y\nx,y\n0,0\n1,0\n1,1\n", "line 2: not a number"),
    ("one-column.csv", "0,0\n1\n1,1\n", "line 2: expected two columns x, y, got 1"),
    ("huge.csv", "0,0\n1e200,0\n1e200,1e200\n", "coordinate 1e+200 is too large"),
    ("list.geojson", "[1, 2]", "expected a GeoJSON object, got list"),
    ("null.geojson", "null", "expected a GeoJSON object, got null"),
    ("number.geojson", "3", "expected a GeoJSON object, got int"),
    ("fc-number.geojson", json.dumps({"type": "FeatureCollection", "features": [3]}), "feature 1: expected a GeoJSON object"),
    ("fc-nolist.geojson", json.dumps({"type": "FeatureCollection", "features": 3}), "expected one feature"),
    ("feature-null.geojson", json.dumps({"type": "Feature", "geometry": None}), "geometry: expected a GeoJSON object, got null"),
]


@pytest.mark.parametrize("name,data", READ_AS_SQUARE, ids=[c[0] for c in READ_AS_SQUARE])
def test_reader_yields_the_intended_polygon(tmp_path, name, data):
    path = tmp_path / name
    path.write_bytes(data)
    base = meshes.parse_base(f"file:{path}")
    assert base.area == 1.0 and base.n_vertices == 4
    assert {tuple(v) for v in base.shell.tolist()} == {(0, 0), (1, 0), (1, 1), (0, 1)}


@pytest.mark.parametrize("name,text,message", REFUSED, ids=[c[0] for c in REFUSED])
def test_reader_refuses_with_the_line(tmp_path, name, text, message, capsys):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(meshes.InputError) as err:
        meshes.parse_base(f"file:{path}")
    assert message in str(err.value)
    assert main(["bases", "show", f"file:{path}"]) == 2
    out = capsys.readouterr()
    assert out.out == "" and len(out.err.strip().splitlines()) == 1 and message in out.err


def test_header_rule_is_exactly_no_numeric_field(tmp_path):
    # a first row with any number in it is data: a lone header-looking value next to a number is a typo
    for first, ok in [("x,y", True), ("lon lat", True), ("1,y", False), ("x,1", False)]:
        path = tmp_path / "f.csv"
        path.write_text(first + "\n0,0\n2,0\n2,2\n0,2\n")
        if ok:
            assert meshes.parse_base(f"file:{path}").area == 1.0
        else:
            with pytest.raises(meshes.InputError, match="line 1: not a number"):
                meshes.parse_base(f"file:{path}")
