"""``sandpile reproduce``: every figure and table of the report, on a tiny configuration."""

import json

import pytest
from tolerances import RIDGE_HALF_DIAGONAL

from compare.cli import main
from compare.reproduce import QUICK, Config, reproduce

TINY = Config(fig1_size=32, fractal_size=81, ridge_sizes={"lshape": (16, 32)}, height_sizes=(16, 32, 48, 64),
              outflow_sizes={"square": (16,), "lshape": (16,), "vicsek:2": (27,), "disk": (32,)}, screening_size=52, screening_grains=(1, 4), binary_size=27, binary_seeds=(0, 1),
              binary_grains_per_site=5.0, convergence=(("square", "l2", 2),))

FILES = ("report.md", "summary.json", "fig1_bases.png", "fig5_fractal_ridges.png", "fig6_binary.png",
         "fig6_binary_minkowski.png", "screening.png", "outflow.png", "heights_vicsek.png", "heights_disk.png",
         "convergence.png", "convergence.csv")


def test_reproduce_tiny_writes_every_figure_and_number(tmp_path):
    s = reproduce(tmp_path, config=TINY, progress=False)
    for f in FILES:
        assert (tmp_path / f).stat().st_size > 0, f
    report = (tmp_path / "report.md").read_text()
    for f in FILES[2:-1]:
        assert f in report, f
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["mode"] == "full" and len(summary["ridge_convergence"]) == 2
    # lshape is lattice-aligned at 16 and 32: the ridge tolerance of tests/test_compare_ridges.py.
    assert all(r["ridge_hausdorff"] <= RIDGE_HALF_DIAGONAL for r in s["ridge_convergence"])
    assert s["fig5"]["rain_is_full_pile"]


@pytest.mark.slow
def test_reproduce_quick_cli(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "--quick"]) == 0
    assert (tmp_path / "out" / "reproduce" / "report.md").exists()
    assert QUICK.fig1_size < 128
