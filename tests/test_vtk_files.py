"""VTK files read back by a reader written from the VTK file-format spec ("VTK File Formats", XML
formats: ImageData extents, cell data x-fastest, base64 "binary" arrays behind a header of
header_type giving the byte count), not from the writer's code; and the .pvd collections."""

import base64
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from compare.cli import main

# VTK XML type names (spec, "DataArray" section) -> numpy.
SPEC_TYPES = {"Int8": "i1", "UInt8": "u1", "Int16": "i2", "UInt16": "u2", "Int32": "i4", "UInt32": "u4",
              "Int64": "i8", "UInt64": "u8", "Float32": "f4", "Float64": "f8"}


def read_vti(path):
    """Cell arrays ``[i, j]`` of a 2-D ImageData file, and its origin and spacing."""
    root = ET.parse(path).getroot()
    assert root.get("type") == "ImageData"
    end = "<" if root.get("byte_order") == "LittleEndian" else ">"
    header = np.dtype(end + SPEC_TYPES[root.get("header_type", "UInt32")])
    img = root.find("ImageData")
    x0, x1, y0, y1, z0, z1 = map(int, img.get("WholeExtent").split())
    nx, ny = x1 - x0, y1 - y0  # extents count points; cells are one fewer per axis
    assert z0 == z1 == 0
    out = {}
    for da in img.find("Piece").find("CellData").findall("DataArray"):
        assert da.get("format") == "binary"
        raw = base64.b64decode(da.text.strip())
        nbytes = int(np.frombuffer(raw[: header.itemsize], header)[0])
        vals = np.frombuffer(raw[header.itemsize : header.itemsize + nbytes], np.dtype(end + SPEC_TYPES[da.get("type")]))
        out[da.get("Name")] = vals.reshape(ny, nx).T  # x varies fastest
    origin = [float(v) for v in img.get("Origin").split()]
    spacing = [float(v) for v in img.get("Spacing").split()]
    return out, origin, spacing


@pytest.mark.parametrize("species", [1, 2])
def test_lattice_run_writes_fields_vti_that_a_spec_reader_reads_back(tmp_path, species):
    out = tmp_path / "run"
    extra = ["--zc", "2"] if species == 1 else ["--species", "2"]
    assert main(["lattice", "run", "vicsek:2", "--size", "27", "--stop", "grains=3000", "--quiet", *extra,
                 "--out", str(out)]) == 0
    cells, origin, spacing = read_vti(out / "fields.vti")
    f = np.load(out / "fields.npz")
    assert_array_equal(cells["height"][1:-1, 1:-1], f["height"])
    assert_array_equal(cells["mask"][1:-1, 1:-1], f["mask"].astype(np.uint8))
    assert_array_equal(cells["outflow"], f["outflow"])  # padded in both
    assert cells["height"][0].sum() == cells["mask"][:, 0].sum() == 0  # the padding ring is sinks
    assert origin == [-1 / 27, -1 / 27, 0] and spacing[:2] == [1 / 27, 1 / 27]
    if species == 2:
        assert_array_equal(cells["top_species"][1:-1, 1:-1], f["top_species"])
        assert set(np.unique(cells["top_species"])) <= {0, 1, 2}
    else:
        assert "top_species" not in cells
    # Site (i, j) is the cell over [i a, (i+1) a] x [j a, (j+1) a]: its centre is (i + 1/2) a.
    i, j = np.argwhere(f["height"] == f["height"].max())[0]
    assert origin[0] + (i + 1 + 0.5) * spacing[0] == pytest.approx((i + 0.5) / 27, abs=1e-15)


def test_lattice_full_writes_fields_vti(tmp_path):
    assert main(["lattice", "full", "lshape", "--size", "16", "--zc", "3", "--out", str(tmp_path / "f")]) == 0
    cells, _, _ = read_vti(tmp_path / "f" / "fields.vti")
    assert_array_equal(cells["height"][1:-1, 1:-1], np.load(tmp_path / "f" / "fields.npz")["height"])
    assert set(cells) == {"height", "mask"}


def _pvd_files(path):
    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("part"), d.get("file")) for d in root.find("Collection")]


def test_convergence_and_adapt_write_pvd_series(tmp_path, lshape):
    import meshio

    out = tmp_path / "conv"
    assert main(["continuum", "convergence", "square", "--method", "hopf-lax", "--levels", "2", "--out", str(out)]) == 0
    series = _pvd_files(out / "levels.pvd")
    assert [s[0] for s in series] == [0, 1]
    sizes = [meshio.read(out / f).points.shape[0] for _, _, f in series]
    assert sizes[1] > 2 * sizes[0]  # h halved: about 4x the nodes
    out = tmp_path / "ad"
    assert main(["continuum", "solve", "lshape", "--h", "0.1", "--adapt", "2", "--out", str(out)]) == 0
    series = _pvd_files(out / "adapt.pvd")
    assert [s[0] for s in series] == [0, 1, 2]
    n = [meshio.read(out / f).cells_dict["triangle"].shape[0] for _, _, f in series]
    assert n[0] < n[1] < n[2]
    # The GeoJSON says what its coordinates are (a GIS would take them for longitude/latitude).
    import json

    import continuum

    for doc in (json.loads((out / "ridges.geojson").read_text()),
                continuum.ridges_to_geojson(continuum.exact_ridges(lshape, "l2"))):
        assert "not WGS84" in doc["properties"]["units"] and doc["properties"]["crs"] is None


@pytest.mark.parametrize("chunk", [3, 15, 3 * 2**18])
def test_streamed_arrays_read_back_whatever_the_chunk(tmp_path, rng, monkeypatch, chunk):
    # The writer streams base64 in pieces of `chunk` bytes (a multiple of 3, so the pieces join
    # into one encoding); every dtype must read back exactly, pieces ending mid-column included.
    import lattice.vtk as vtk

    monkeypatch.setattr(vtk, "_CHUNK", chunk)
    cells = {"i4": rng.integers(-9, 9, (37, 23)).astype(np.int32), "b": rng.random((37, 23)) < 0.5,
             "f8": rng.normal(size=(37, 23)), "u8": rng.integers(0, 255, (37, 23)).astype(np.uint8)}
    vtk.write_vti(tmp_path / "a.vti", cells, 0.5, (-0.5, -0.5))
    back, origin, spacing = read_vti(tmp_path / "a.vti")
    for name, a in cells.items():
        assert_array_equal(back[name], a.astype(np.uint8) if a.dtype == bool else a)
    assert origin[:2] == [-0.5, -0.5] and spacing[0] == 0.5
