"""``sandpile bases list|show``."""

import math

import pytest

import meshes
from compare.cli import main


def test_bases_list(capsys):
    assert main(["bases", "list"]) == 0
    out = capsys.readouterr().out
    for fam in meshes.FAMILIES:
        assert fam.syntax in out
        meshes.parse_base(fam.example) if fam.name != "file" else None  # every listed example builds


def test_bases_show_prints_and_draws(tmp_path, capsys):
    png = tmp_path / "sub" / "v3.png"
    assert main(["bases", "show", "vicsek:3", "--out", str(png)]) == 0
    out = capsys.readouterr().out
    b = meshes.parse_base("vicsek:3")
    assert f"vertices        {b.n_vertices} ({len(b.reflex_vertices)} reflex, {len(b.convex_vertices)} convex)" in out
    assert f"similarity dim  {math.log(5) / math.log(3):.6f}" in out
    assert "box-count dim   1.4" in out and "eps = 0.25 .. 0.0625" in out
    assert f"integer form    denominator {b.integer.denominator}" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(png.parent.glob(".*partial*"))


@pytest.mark.parametrize(
    "argv, message",
    [
        (["bases", "show", "koch-quadratic:2:-1/3"],
         "sandpile bases show: error: koch-quadratic:2:-1/3 is not a valid base: the interior falls apart"),
        (["bases", "show", "nope"], "unknown family 'nope'"),
        (["bases", "show", "square", "--out", "x.jpg"], "expected a file name ending in .png, .svg, .pdf"),
    ],
)
def test_bases_show_bad_input(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_bases_show_the_papers_base_prints_holes_and_pinches(capsys):
    assert main(["bases", "show", "koch-quadratic:3"]) == 0
    out = capsys.readouterr().out
    base = meshes.parse_base("koch-quadratic:3")
    assert f"holes           {len(base.holes)}" in out
    assert f"pinches         {len(base.pinches)} (points where the rings touch" in out
    assert f"area            {base.area:.10g}" in out
    assert f"integer form    denominator {base.integer.denominator}" in out
