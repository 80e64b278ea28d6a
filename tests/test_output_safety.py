"""No command deletes or changes what the project did not write (issue: ``--out`` over a user's folder).

Each case checks the exit code, that stderr is one line, and the folder byte for byte afterwards.
"""

import os
import stat

import pytest

from compare.cli import main
from compare.outputs import MARKER

# Every command with an output folder, each cheap enough to run to the refusal (which comes first).
FOLDER_COMMANDS = [
    ["lattice", "full", "square", "--size", "8", "--zc", "2"],
    ["lattice", "run", "square", "--size", "8", "--zc", "2", "--stop", "grains=10"],
    ["continuum", "exact", "square", "--grid", "8"],
    ["continuum", "solve", "square", "--h", "0.5"],
    ["continuum", "convergence", "square", "--levels", "2", "--h0", "0.5"],
    ["compare", "square", "--size", "8", "--zc", "2"],
    ["reproduce", "--quick"],
]


def _snapshot(folder):
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None for p in sorted(folder.rglob("*"))}


def _one_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


@pytest.mark.parametrize("argv", FOLDER_COMMANDS, ids=lambda a: "-".join(a[:2]))
def test_a_users_folder_is_refused_untouched(argv, tmp_path, capsys):
    mine = tmp_path / "mine"
    (mine / "sub").mkdir(parents=True)
    (mine / "notes.txt").write_text("x")
    (mine / "sub" / "data.csv").write_text("1,2\n")
    before = _snapshot(tmp_path)
    assert main([*argv, "--out", str(mine)]) == 2
    line = _one_line(capsys)
    assert "is not an output of" in line and "--overwrite" in line
    assert _snapshot(tmp_path) == before


@pytest.mark.parametrize("argv", FOLDER_COMMANDS, ids=lambda a: "-".join(a[:2]))
def test_the_working_folder_and_its_ancestors_are_refused_even_with_overwrite(argv, tmp_path, monkeypatch, capsys):
    # the reported case: mkdir -p d/inner; echo x > d/notes.txt; cd d/inner; ... --out $PWD/..
    inner = tmp_path / "d" / "inner"
    inner.mkdir(parents=True)
    (tmp_path / "d" / "notes.txt").write_text("x")
    monkeypatch.chdir(inner)
    before = _snapshot(tmp_path)
    for out in (str(inner / ".."), str(inner), str(tmp_path)):
        with pytest.raises(SystemExit) as exc:  # refused at parse time, as argparse errors are
            main([*argv, "--out", out, "--overwrite"])
        assert exc.value.code == 2
        assert "working folder" in _one_line(capsys)
    assert _snapshot(tmp_path) == before


def test_an_earlier_output_of_the_same_command_is_replaced(tmp_path, capsys):
    out = tmp_path / "full"
    argv = ["lattice", "full", "square", "--size", "8", "--zc", "2", "--out", str(out)]
    assert main(argv) == 0
    assert (out / MARKER).is_file()
    assert main(["lattice", "full", "square", "--size", "10", "--zc", "2", "--out", str(out)]) == 0  # same command: replaced
    import json

    assert json.loads((out / "metrics.json").read_text())["params"]["size"] == 10
    capsys.readouterr()
    # a file the user added to it makes it theirs: refused
    (out / "my-notes.txt").write_text("keep me")
    before = _snapshot(tmp_path)
    assert main(argv) == 2
    assert "did not write" in _one_line(capsys)
    assert _snapshot(tmp_path) == before
    # another command's output is not this command's
    (out / "my-notes.txt").unlink()
    assert main(["continuum", "exact", "square", "--grid", "8", "--out", str(out)]) == 2
    assert (out / "fields.npz").exists()


def test_overwrite_replaces_a_users_folder_on_request(tmp_path, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("x")
    assert main(["lattice", "full", "square", "--size", "8", "--zc", "2", "--out", str(mine), "--overwrite"]) == 0
    assert not (mine / "notes.txt").exists() and (mine / "fields.npz").exists()


def test_an_empty_folder_is_used(tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    assert main(["lattice", "full", "square", "--size", "8", "--zc", "2", "--out", str(out)]) == 0
    assert (out / "fields.npz").exists()


def test_output_permissions_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        out = tmp_path / "perm"
        assert main(["lattice", "full", "square", "--size", "8", "--zc", "2", "--out", str(out)]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o755  # mkdtemp's 0700 would hide results from a group


@pytest.mark.parametrize("argv,name", [
    (["mesh", "square", "--h", "0.5"], "m.msh"),
    (["bases", "show", "square"], "b.png"),
])
def test_an_existing_file_is_replaced_only_with_overwrite(argv, name, tmp_path, capsys):
    f = tmp_path / name
    f.write_bytes(b"someone's file")
    assert main([*argv, "--out", str(f)]) == 2
    assert "exists" in _one_line(capsys)
    assert f.read_bytes() == b"someone's file"
    assert main([*argv, "--out", str(f), "--overwrite"]) == 0
    assert f.read_bytes() != b"someone's file"


def test_json_outputs_are_strict(tmp_path):
    # JSON has no NaN or Infinity: they are written as null, numpy values as Python ones, and
    # drop_arrays leaves out a result's bulky arrays.
    import json

    import numpy as np

    from compare.outputs import write_json

    data = {"a": np.float64("nan"), "b": [np.inf, 1.5, np.int64(3)], "c": np.arange(3), "d": np.bool_(True)}
    write_json(tmp_path / "m.json", data)
    text = (tmp_path / "m.json").read_text()
    assert json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict constant {c}")) == {
        "a": None, "b": [None, 1.5, 3], "c": [0, 1, 2], "d": True}
    write_json(tmp_path / "n.json", data, drop_arrays=True)
    assert "c" not in json.loads((tmp_path / "n.json").read_text())
