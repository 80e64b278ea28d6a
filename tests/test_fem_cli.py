"""``sandpile continuum solve`` and ``sandpile continuum convergence``: files, columns, exit codes."""

import csv
import json

import numpy as np
import pytest

from compare.cli import main


def test_solve_writes_vtu_geojson_metrics(tmp_path):
    out = tmp_path / "solve"
    assert main(["continuum", "solve", "lshape", "--h", "0.05", "--norm", "l1", "--k", "0.5", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    for key in ("linf", "linf_nodes", "l2", "ridge_hausdorff", "nodes", "solve_seconds", "seconds", "method", "k",
                "norm", "max_slope_over_k", "p99_slope_over_k"):
        assert key in m
    # The command's seconds hold the solve's; linf samples more points than linf_nodes.
    assert m["seconds"] > m["solve_seconds"] + m["mesh_seconds"] and m["linf"] >= m["linf_nodes"]
    assert m["p99_slope_over_k"] <= m["max_slope_over_k"]
    assert m["method"] == "hopf-lax" and m["norm"] == "l1" and m["k"] == 0.5
    # First order: C k h with C = 0.536 measured at h = 0.05 (0.0134 at k = 0.5, 0.0268 at k = 1;
    # Gmsh's mesh is deterministic), bounded by 0.6 k h: an error doubled, or k dropped from the
    # solve or the reference, fails.
    assert 0 < m["linf"] < 0.6 * 0.5 * 0.05
    from continuum.io import read_solution_vtu

    p, t, h, g = read_solution_vtu(out / "solution.vtu")
    assert h.shape == (m["nodes"],) and np.all(np.isfinite(h)) and h.max() > 0
    doc = json.loads((out / "ridges.geojson").read_text())
    assert doc["type"] == "FeatureCollection" and any(f["geometry"]["type"] == "LineString" for f in doc["features"])


def test_solve_refined_and_adapted(tmp_path):
    out = tmp_path / "ad"
    assert main(["continuum", "solve", "lshape", "--h", "0.1", "--refine", "--adapt", "2", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    base = json.loads((tmp_path / "ad" / "metrics.json").read_text())
    assert m["adapt_steps"] == 2 and m["refine"] is True
    # Two refinement steps of the marked elements: more elements, error below the h = 0.1 mesh's.
    assert main(["continuum", "solve", "lshape", "--h", "0.1", "--out", str(tmp_path / "plain")]) == 0
    plain = json.loads((tmp_path / "plain" / "metrics.json").read_text())
    assert base["elements"] > plain["elements"] and base["linf"] < plain["linf"]


def test_convergence_csv_columns_and_table(tmp_path):
    out = tmp_path / "conv"
    rc = main(["continuum", "convergence", "square", "--norm", "l2", "--method", "hopf-lax,lp",
               "--levels", "3", "--h0", "0.1", "--out", str(out)])
    assert rc == 0
    with open(out / "convergence.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0].keys()) == ["method", "norm", "h", "nodes", "linf", "linf_nodes", "l2", "ridge_hausdorff",
                                 "solve_seconds"]
    assert len(rows) == 6 and {r["method"] for r in rows} == {"hopf-lax", "lp"}
    md = (out / "convergence.md").read_text()
    assert "Fitted orders" in md and "| hopf-lax |" in md
    assert (out / "error_vs_time.png").stat().st_size > 1000
    orders = json.loads((out / "orders.json").read_text())
    # Three levels on Gmsh meshes: L-infinity order 1 within 0.3 (few points, unstructured meshes).
    assert abs(orders["hopf-lax"]["linf"] - 1.0) < 0.3


@pytest.mark.parametrize("argv, message", [
    (["continuum", "solve", "nosuchbase", "--h", "0.1"], "nosuchbase"),
    (["continuum", "convergence", "square", "--norm", "l1", "--method", "heat"], "l2 pile only"),
])
def test_bad_input_exits_2(tmp_path, capsys, argv, message):
    assert main([*argv, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert message in err[-1]
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("option", [["--method", "fmm"], ["--levels", "0"], ["--levels", "9"]])
def test_bad_option_is_an_argparse_error(tmp_path, capsys, option):
    with pytest.raises(SystemExit) as e:
        main(["continuum", "convergence", "square", *option, "--out", str(tmp_path / "x")])
    assert e.value.code == 2
    assert option[0] in capsys.readouterr().err
