"""The pictures: every command that writes one, in PNG, SVG or PDF; legends and perimeters present
(checked in the SVG text, which holds every legend label); timings without compilation."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import compare
import lattice
import meshes
from compare import figures, views
from compare.cli import main

PNG = b"\x89PNG\r\n\x1a\n"


def _svg_text(path):
    # matplotlib's SVG draws text as paths, each preceded by a comment holding the text itself
    return path.read_text()


@pytest.mark.parametrize("suffix, magic", [(".png", PNG), (".svg", b"<?xml"), (".pdf", b"%PDF")])
def test_bases_show_draws_in_every_picture_format(tmp_path, suffix, magic):
    out = tmp_path / f"b{suffix}"
    assert main(["bases", "show", "lshape", "--out", str(out)]) == 0
    assert out.read_bytes()[: len(magic)] == magic
    assert not list(tmp_path.glob(".*partial*"))


@pytest.mark.parametrize("suffix", [".geojson", ".wkt"])
def test_bases_show_exports_the_polygon_and_file_reads_it_back(tmp_path, suffix, vicsek2):
    out = tmp_path / f"v{suffix}"
    assert main(["bases", "show", "vicsek:2", "--out", str(out)]) == 0
    ref = vicsek2
    back = meshes.parse_base(f"file:{out}")
    # Normalised coordinates written at full double precision: read back exactly, vertex for vertex.
    assert_allclose(back.shell, ref.shell, rtol=0, atol=0)
    assert back.area == pytest.approx(ref.area, rel=1e-15)
    if suffix == ".geojson":
        doc = json.loads(out.read_text())
        assert "not WGS84" in doc["properties"]["units"] and doc["properties"]["crs"] is None
        ring = doc["geometry"]["coordinates"][0]
        assert ring[0] == ring[-1]  # RFC 7946: closed rings


def test_binary_top_view_has_a_legend_of_every_colour_and_the_perimeter(tmp_path, vicsek2):
    base = vicsek2
    mask = lattice.rasterise(base, 27)
    top = np.where(mask, 1, 0)
    top[13, 13] = 2
    views.plot_top(tmp_path / "t.svg", base, mask * 3, mask, top, "binary")
    svg = _svg_text(tmp_path / "t.svg")
    for label, _ in views.TOP_COLOURS:
        assert f"<!-- {label} -->" in svg
    assert "<!-- perimeter -->" in svg


def test_height_maps_draw_the_perimeter(tmp_path, vicsek2):
    base = vicsek2
    mask = lattice.rasterise(base, 27)
    h = lattice.full_pile(mask, 2)
    views.plot_top(tmp_path / "h.svg", base, h, mask, None, "heights")
    assert "perimeter" in _svg_text(tmp_path / "h.svg") and "height (grains)" in _svg_text(tmp_path / "h.svg")
    from compare.heights import height_comparison

    figures.plot_height_difference(tmp_path / "d.svg", base, height_comparison(compare.Lattice(base, 27), 2), 27)
    svg = _svg_text(tmp_path / "d.svg")
    assert "perimeter" in svg and "off the base" in svg


def test_binary_figure_and_ridge_panels_have_legends(tmp_path, vicsek2):
    from compare.segregation import segregation_study

    base = vicsek2
    s = segregation_study(compare.Lattice(base, 27), seeds=(0,), grains_per_site=4.0)
    figures.plot_binary(tmp_path / "b.svg", base, s["example"], 27)
    svg = _svg_text(tmp_path / "b.svg")
    for label in ("species 1", "species 2", "bare base", "off the base", "perimeter", "row of the section"):
        assert label in svg
    from compare.ridges import ridge_comparison

    rc = ridge_comparison(compare.Lattice(base, 27), 2)
    figures.plot_ridge_overlay(tmp_path / "r.svg", base, rc["ridge_mask"], 27, rc["ridges_l1_all"],
                               ridges_l2=rc["ridges_l2_all"])
    svg = _svg_text(tmp_path / "r.svg")
    for label in ("lattice ridge sites", "exact l1 ridges", "exact l2 medial axis", "perimeter"):
        assert label in svg


def test_convergence_figure_has_a_panel_per_study(tmp_path):
    rows = [{"base": b, "norm": n, "mesh": m, "method": "hopf-lax", "h": h, "linf": h, "solve_seconds": 1e-3 / h}
            for b, n, m in (("square", "l2", "gmsh"), ("lshape", "l1", "gmsh"), ("lshape", "l1", "grid"))
            for h in (0.1, 0.05)]
    figures.plot_convergence(tmp_path / "c.svg", rows)
    svg = _svg_text(tmp_path / "c.svg")
    for title in ("square l2, gmsh mesh", "lshape l1, gmsh mesh", "lshape l1, grid mesh"):
        assert title in svg
    assert "compilation excluded" in svg


def test_solve_and_exact_write_their_pictures(tmp_path):
    assert main(["continuum", "solve", "lshape", "--h", "0.1", "--out", str(tmp_path / "s")]) == 0
    assert (tmp_path / "s" / "pile.png").read_bytes()[:8] == PNG
    assert main(["continuum", "exact", "lshape", "--grid", "32", "--out", str(tmp_path / "e")]) == 0
    assert (tmp_path / "e" / "distance.png").read_bytes()[:8] == PNG


def test_warm_up_compiles_the_route_before_any_timed_solve():
    from continuum import _fem_kernels as K
    from continuum.warmup import warm_up

    warm_up("hopf-lax", "l1")
    # numba dispatchers list their compiled signatures: the kernel is ready before the timing starts.
    assert K.hopf_lax_sweeps.signatures
    with pytest.raises(meshes.InputError):
        views.save(None, "x.jpg")
