"""Sweeps bound their plan before expanding it, key file bases on content, and leave no lock behind."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from compare.cli import main
from compare.sweep import parse_plan, run_sweep
from compare.sweep import runner
from compare.sweep.builtin import KINDS
from compare.sweep.plan import MAX_TASKS, plan_size
from meshes.errors import InputError

CLI = [sys.executable, "-c", "import sys; from compare.cli import main; sys.exit(main(sys.argv[1:]))"]


@pytest.mark.parametrize("group, n", [
    ({"base": "square", "size": 8, "z_c": 1, "seeds": 1_000_000}, 1_000_000),
    ({"base": "square", "size": list(range(8, 1008)), "z_c": 1, "seeds": 20_000}, 20_000_000),
    ({"base": "square", "size": 8, "z_c": 1, "seeds": 10**18}, 10**18),
])
def test_a_huge_plan_is_refused_from_its_axis_lengths(group, n):
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=f"{n:,} tasks.*limit {MAX_TASKS:,}"):
        parse_plan({"lattice": group}, KINDS)
    assert time.perf_counter() - t0 < 1.0  # counted, not expanded (20 M tasks took minutes)


def test_the_task_list_size_is_estimated_before_expansion(tmp_path):
    data = {"seed": 3, "lattice": [{"base": ["square", "vicsek:1"], "size": [8, 9], "z_c": 1, "seeds": 30}]}
    n, est = plan_size(data, KINDS, root=3)
    plan = parse_plan(data, KINDS)
    assert n == len(plan) == 120
    actual = len(json.dumps({"tasks": [t.record() for t in plan.tasks]}, indent=2))
    assert abs(est - actual) <= 0.01 * actual  # records differ only in replicate digits and hashes


def test_an_edited_file_base_is_a_new_task(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "b.csv").write_text("0 0\n1 0\n1 1\n0 1\n")
    data = {"pile": [{"base": "file:b.csv", "size": 8, "z_c": 1}]}
    first = parse_plan(data, KINDS).tasks[0]
    assert parse_plan(data, KINDS).tasks[0].id == first.id  # same content, same task
    (tmp_path / "b.csv").write_text("0 0\n1 0\n1 1\n0 0.5\n")
    edited = parse_plan(data, KINDS).tasks[0]
    assert edited.id != first.id and edited.params == first.params
    # and a sweep over the edited file runs it instead of skipping it as finished
    out = tmp_path / "o"
    (tmp_path / "plan.toml").write_text('[[pile]]\nbase = "file:b.csv"\nsize = 8\nz_c = 1\n')
    assert main(["sweep", "plan.toml", "--out", "o", "--workers", "1", "--quiet"]) == 0
    (tmp_path / "b.csv").write_text("0 0\n1 0\n1 1\n0 1\n")
    assert main(["sweep", "plan.toml", "--out", "o", "--workers", "1", "--quiet"]) == 0
    assert len([p for p in (out / "tasks").iterdir()]) == 2
    assert not (out / runner.LOCK).exists()  # gone once the sweep ends


class _Boom:
    """A client whose first submit is interrupted (as Ctrl-C in the middle of a sweep)."""

    def submit(self, *a, **k):
        raise KeyboardInterrupt


def test_the_lock_file_goes_with_the_sweep_on_success_and_on_interrupt(tmp_path):
    plan = parse_plan({"pile": [{"base": "square", "size": 8, "z_c": 1}]}, KINDS)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(plan, tmp_path / "a", client=_Boom(), progress=False)
    assert (tmp_path / "a" / "sweep.json").exists() and not (tmp_path / "a" / runner.LOCK).exists()


def test_a_second_sweep_is_refused_while_the_first_holds_the_lock(tmp_path):
    tmp_path.joinpath("o").mkdir()
    f = runner._lock(tmp_path / "o")
    with pytest.raises(InputError, match="in use"):
        runner._lock(tmp_path / "o")
    runner._unlock(tmp_path / "o", f)
    assert not (tmp_path / "o" / runner.LOCK).exists()
    runner._unlock(tmp_path / "o", runner._lock(tmp_path / "o"))  # free again


def test_sigint_in_a_subprocess_leaves_no_lock_and_says_interrupted(tmp_path):
    # 6 lattice tasks of about a second each: the interrupt lands mid-sweep.
    (tmp_path / "plan.toml").write_text('[[lattice]]\nbase = "square"\nsize = 56\nz_c = 2\nseeds = 6\n')
    proc = subprocess.Popen(CLI + ["sweep", "plan.toml", "--out", "o", "--workers", "1"], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    t0 = time.monotonic()
    while not (tmp_path / "o" / runner.LOCK).exists():
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() - t0 < 60
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGINT)
    try:
        rc = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    err = proc.stderr.read().decode()
    assert rc == 130, err
    assert "Traceback" not in err and err.strip().splitlines()[-1] == "sandpile sweep: interrupted", err
    assert not (tmp_path / "o" / runner.LOCK).exists()


def test_workers_beyond_the_cores_are_capped_with_a_note(tmp_path, monkeypatch, capsys):
    from compare.cli import sweep as cli_sweep

    monkeypatch.chdir(tmp_path)
    (tmp_path / "plan.toml").write_text('[[pile]]\nbase = "square"\nsize = 8\nz_c = 1\n')
    seen = {}

    def fake(plan, out, **kw):
        seen.update(kw)
        raise runner.ClusterError("the local dask cluster of 2 workers did not start: OSError: no")

    monkeypatch.setattr(runner, "run_sweep", fake)
    assert main(["sweep", "plan.toml", "--out", "o", "--workers", "64"]) == 1  # a failed cluster is a failure
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0] == f"sandpile sweep: note: --workers 64 capped to {cli_sweep.cores()}, the cores of this machine"
    assert err[1].startswith("sandpile sweep: error: the local dask cluster") and len(err) == 2
    assert seen["workers"] == cli_sweep.cores()


def test_a_local_cluster_leaves_no_scratch_folder(tmp_path, monkeypatch):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    with runner.connect(workers=1) as client:
        assert client.submit(sum, [1, 2]).result() == 3
        assert [p.name[:13] for p in tmp_path.iterdir()] == ["sandpile-dask"]
    assert list(tmp_path.iterdir()) == []  # dask's own default, dask-scratch-space, would stay


@pytest.mark.parametrize("key, value, words", [
    ("stop", "grains=0", ["lattice[0].stop", "grains=G"]),
    ("stop", "steady ", ["lattice[0].stop", "unknown stop rule"]),
    ("source", "point:0.5,nan", ["lattice[0].source", "finite"]),
    ("source", "centre,rain", ["lattice[0].source", "unknown source"]),
])
def test_plans_check_stops_and_sources_by_the_lattice_rules(key, value, words):
    # A plan is checked with lattice.parse_stop / lattice.sources.source_point, the rules the run
    # itself applies, before anything runs; what both accept, a plan accepts.
    with pytest.raises(InputError) as exc:
        parse_plan({"lattice": {"base": "square", "size": 8, "z_c": 1, key: value}}, KINDS)
    for w in words:
        assert w in str(exc.value), str(exc.value)
    for ok in (["steady", "first-contact", "budget", "grains=7"] if key == "stop"
               else ["centre", "center", "rain", "point:0.5,0.5"]):
        assert parse_plan({"lattice": {"base": "square", "size": 8, "z_c": 1, key: ok}}, KINDS).tasks
