"""``sandpile mesh SPEC --h H [--refine] --out mesh.msh``."""

import pytest

from compare.cli import main
from meshes import read_msh


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SANDPILE_CACHE", str(tmp_path / "cache"))


def test_mesh_command_writes_msh_and_reports(tmp_path, capsys):
    out = tmp_path / "m" / "lshape.msh"
    assert main(["mesh", "lshape", "--h", "0.1", "--refine", "--out", str(out)]) == 0
    cap = capsys.readouterr()
    m = read_msh(out)
    assert f"elements   {m.t.shape[1]}\n" in cap.out
    assert "min angle  " in cap.out and "meshing lshape" in cap.err
    assert out.read_text().startswith("$MeshFormat\n4.1 ")


@pytest.mark.parametrize(
    "argv, message",
    [
        (["mesh", "square", "--h", "0.1", "--out", "x.vtk"], "expected a .msh file name"),
        (["mesh", "square", "--h", "-1", "--out", "x.msh"], "expected a positive number, got '-1'"),
        (["mesh", "square", "--h", "1e-6", "--out", "x.msh"], "triangles requested, more than"),
        (["mesh", "vicsek:x", "--h", "0.1", "--out", "x.msh"], "L must be an integer"),
    ],
)
def test_mesh_command_bad_input(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse rejects option values itself
        code = exc.code
    assert code == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]  # after the progress line, one error line
    assert message in last
    assert not (tmp_path / "x.msh").exists()


def test_mesh_prints_area_and_pinch_nodes(tmp_path, capsys, koch_quadratic2):
    from compare.cli import main

    base = koch_quadratic2
    assert main(["mesh", "koch-quadratic:2", "--h", "0.05", "--out", str(tmp_path / "k.msh")]) == 0
    out = capsys.readouterr().out
    n = len(base.pinches)
    assert n > 0 and f"pinches    {n} of {n} are one mesh node shared by both sides" in out
    rel = float(out.split("relative difference ")[1].split(")")[0])
    assert rel < 1e-12  # the mesh tiles the polygon (corner nodes snapped to the exact vertices)
