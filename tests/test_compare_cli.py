"""``sandpile compare``: the metrics file, the report, and bad input."""

import json

import pytest

from compare.claims import RIDGE_HALF_DIAGONAL
from compare.cli import main
from compare.compare_base import METRIC_KEYS

REQUIRED = ("height_linf_l1", "height_linf_l2", "ridge_hausdorff", "ridge_mean_distance", "ridge_precision",
            "ridge_recall", "outflow_correlation")


def test_compare_writes_metrics_and_report(tmp_path):
    out = tmp_path / "cmp"
    assert main(["compare", "lshape", "--size", "32", "--zc", "2", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert set(REQUIRED) <= set(m) and set(METRIC_KEYS) <= set(m)
    # lshape at L = 32 is lattice-aligned: the l1 difference is the offset z_c (reflex wedges),
    # the ridges agree within a half-diagonal (see tests/test_compare_ridges.py).
    assert m["height_linf_l1"] == pytest.approx(2.0, abs=1e-9)
    assert m["ridge_hausdorff"] <= RIDGE_HALF_DIAGONAL
    # Outflow in bins 1/16 base units long (2 sites): measured correlation 0.835 at the default seed
    # 0 (0.827-0.850 over seeds 0-5), KS 0.027-0.030; bounds with room for the counting noise only.
    assert m["outflow_correlation"] > 0.8 and m["outflow_ks"] < 0.035
    for f in ("report.md", "ridges.png", "heights.png", "outflow.png"):
        assert (out / f).stat().st_size > 0
    assert "ridges.png" in (out / "report.md").read_text()


@pytest.mark.parametrize("argv,needle", [
    (["compare", "nosuchbase", "--out", "X"], "nosuchbase"),
    (["compare", "square", "--zc", "0", "--out", "X"], "--zc"),
    (["compare", "square", "--size", "2", "--out", "X"], "--size"),
])
def test_compare_bad_input_exit_2(tmp_path, capsys, argv, needle):
    argv = [a if a != "X" else str(tmp_path / "o") for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and "\n" not in err
    assert not (tmp_path / "o").exists()


def test_compare_on_the_papers_base(tmp_path):
    # koch-quadratic:3 (one shell, 72 holes touching at points) at L = 106, a multiple of its
    # denominator 53: lattice-aligned, so the l1 difference is exactly z_c (reflex wedges).
    from compare import claims

    out = tmp_path / "kq"
    assert main(["compare", "koch-quadratic:3", "--size", "106", "--zc", "2", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["height_linf_l1"] == pytest.approx(2.0, abs=1e-9) and m["rain_reached_full_pile"]
    # The ridge bound of compare.claims for the fractal bases (measured 2.06 spacings, recall 0.97).
    assert m["ridge_hausdorff"] <= claims.RIDGE_KNIGHT and m["ridge_precision"] == 1.0
    assert m["ridge_recall"] >= claims.RIDGE_RECALL_MIN
