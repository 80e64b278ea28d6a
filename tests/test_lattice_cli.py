"""``sandpile lattice run|full``: files written, and bad input as exit code 2 with one line."""

import json

import numpy as np
import pytest

import lattice
from compare.cli import main


def test_run_writes_fields_metrics_and_png(tmp_path, capsys, square):
    out = tmp_path / "r"
    code = main(["lattice", "run", "square", "--size", "12", "--zc", "2", "--source", "rain", "--stop", "steady",
                 "--seed", "3", "--out", str(out)])
    assert code == 0
    f = np.load(out / "fields.npz")
    m = json.loads((out / "metrics.json").read_text())
    assert (out / "top.png").stat().st_size > 0
    mask = lattice.rasterise(square, 12)
    np.testing.assert_array_equal(f["mask"], mask)
    # Rain to steady on the square reaches the full pile exactly.
    np.testing.assert_array_equal(f["height"], lattice.full_pile(mask, 2))
    assert f["outflow"].shape == (14, 14) and f["outflow"].sum() == m["grains_lost"]
    assert m["grains_on_pile"] == m["grains_dropped"] - m["grains_lost"] == int(f["height"].sum())
    assert m["seed"] == 3 and m["params"]["base"] == "square" and m["stop_reason"] == "steady"
    assert "version" in m and not (tmp_path / "r.checkpoint.npz").exists()
    assert "lattice run" in capsys.readouterr().err


def test_run_binary_writes_species(tmp_path):
    out = tmp_path / "b"
    assert main(["lattice", "run", "lshape", "--size", "16", "--species", "2", "--z", "5,4,3,3", "--mix", "0.3",
                 "--stop", "grains=3000", "--quiet", "--out", str(out)]) == 0
    f = np.load(out / "fields.npz")
    h, top, st, s0 = f["height"], f["top_species"], f["stack"], f["stack_start"]
    i, j = np.unravel_index(np.argmax(h), h.shape)
    assert st[s0[i, j] + h[i, j] - 1] == top[i, j]
    assert f["section_middle_row"].shape[0] == 16 and f["profile_grains"].sum() == h.sum()
    assert json.loads((out / "metrics.json").read_text())["params"]["z"] == [5, 4, 3, 3]


def test_full_writes_the_exact_pile(tmp_path):
    out = tmp_path / "f"
    assert main(["lattice", "full", "vicsek:2", "--size", "27", "--zc", "3", "--neighbours", "8",
                 "--out", str(out)]) == 0
    f = np.load(out / "fields.npz")
    np.testing.assert_array_equal(f["height"], lattice.full_pile(f["mask"], 3, 8))
    assert json.loads((out / "metrics.json").read_text())["volume"] == int(f["height"].sum())


@pytest.mark.parametrize(
    "args,match",
    [
        (["--zc", "0"], "z_c must be a positive integer"),
        (["--zc", "1.5"], "invalid int value"),
        (["--species", "2", "--z", "5,4,3"], "4 entries"),
        (["--species", "2", "--z", "5,4,-3,3"], "z21"),
        (["--species", "2", "--mix", "1.5"], "mix"),
        (["--source", "point:0.05,0.95"], "off the base"),
        (["--stop", "never"], "stop rule"),
        (["--size", "8"], "neck narrower than a site"),
    ],
)
def test_bad_input_exit_code_2(tmp_path, capsys, args, match):
    argv = ["lattice", "run", "vicsek:2", "--size", "27", "--stop", "grains=10", "--out", str(tmp_path / "x")]
    try:
        code = main(argv + args)
    except SystemExit as exc:  # argparse's own errors (our parser exits with 2 and one line)
        code = exc.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and match in err[0]
    assert not (tmp_path / "x").exists()


def test_slope_is_z_c_everywhere_and_seconds_is_the_whole_command(tmp_path):
    # --z-c is an alias of --zc; metrics spell the slope z_c; seconds covers the command, kernel_seconds the kernel
    assert main(["lattice", "full", "square", "--size", "8", "--z-c", "3", "--out", str(tmp_path / "f")]) == 0
    m = json.loads((tmp_path / "f" / "metrics.json").read_text())
    assert m["params"]["z_c"] == 3 and "z" not in m["params"] and m["seconds"] > 0
    assert main(["lattice", "run", "square", "--size", "8", "--z-c", "2", "--quiet", "--out", str(tmp_path / "r")]) == 0
    m = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert m["params"]["z_c"] == 2 and 0 <= m["kernel_seconds"] < m["seconds"]
