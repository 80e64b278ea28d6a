"""SIGKILL mid-way, then resume: the result is exactly the uninterrupted one, and nothing
half-written is ever taken for a result."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from compare.sweep import parse_plan, read_table
from compare.sweep.table import write_table
from compare.sweep.tasks import read_result, run_task
from stand_in_kinds import KINDS

HERE = Path(__file__).resolve().parent
PLAN = {"seed": 5, "noise": [{"n": [3, 300], "mode": "slow", "seeds": 8}]}  # 16 tasks of 0.2 s

SCRIPT = textwrap.dedent(
    """
    import json, sys
    sys.path.insert(0, sys.argv[1])
    from compare.sweep import parse_plan, run_sweep
    from stand_in_kinds import KINDS
    plan = parse_plan(json.loads(sys.argv[2]), KINDS)
    run_sweep(plan, sys.argv[3], workers=1, kinds=KINDS, progress=False)
    """
)


def _start(out: Path) -> subprocess.Popen:
    # A session of its own, so one killpg takes the client, the nanny and the worker together.
    return subprocess.Popen([sys.executable, "-c", SCRIPT, str(HERE), json.dumps(PLAN), str(out)],
                            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def _finished(out: Path) -> list[Path]:
    tasks = out / "tasks"
    return [p for p in tasks.iterdir() if not p.name.startswith(".")] if tasks.is_dir() else []


def _kill_after(proc: subprocess.Popen, out: Path, n_done: int, timeout: float = 60.0):
    t0 = time.monotonic()
    while len(_finished(out)) < n_done:
        if proc.poll() is not None:
            raise AssertionError(f"the sweep ended before it was killed: {proc.stderr.read().decode()[-2000:]}")
        if time.monotonic() - t0 > timeout:
            os.killpg(proc.pid, signal.SIGKILL)
            raise AssertionError("the sweep made no progress")
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    proc.stderr.close()


def test_sweep_killed_and_resumed_equals_uninterrupted(tmp_path):
    plan = parse_plan(PLAN, KINDS)
    ref_dir = tmp_path / "ref" / "tasks"
    ref_dir.mkdir(parents=True)
    ref = {t.id: run_task(t.record(), ref_dir, KINDS["noise"].run) for t in plan.tasks}  # the naive twin
    write_table(list(ref.values()), tmp_path / "ref" / "results.csv")

    out = tmp_path / "killed"
    _kill_after(_start(out), out, n_done=4)
    # After the kill: no table, and every task folder present is a complete, correct result.
    assert not (out / "results.csv").exists()
    done = _finished(out)
    assert 4 <= len(done) < len(plan)
    for p in done:
        rec = read_result(p)
        assert rec["status"] == "ok" and rec["observables"] == ref[p.name]["observables"]
    first_kill = {p.name: read_result(p)["elapsed_s"] for p in done}

    proc = _start(out)
    assert proc.wait(timeout=120) == 0, proc.stderr.read().decode()[-2000:]
    proc.stderr.close()
    assert (out / "results.csv").read_bytes() == (tmp_path / "ref" / "results.csv").read_bytes()
    assert not list((out / "tasks").glob(".*"))
    rows = read_table(out / "results.csv")
    assert len(rows) == len(plan) and all(r["status"] == "ok" for r in rows)
    # Tasks finished before a kill were not run again: their records are the first run's.
    # (elapsed_s is a wall-clock timing: equal only if the record is the very same one).
    for name, elapsed in first_kill.items():
        assert read_result(out / "tasks" / name)["elapsed_s"] == elapsed


# -- the real automaton: lattice.run with a checkpoint, alone and inside a sweep ----------------

# square, L = 56, z_c = 2 to steady state: ~50 M moves, about 1.3 s, so a kill lands mid-run
# (lattice.run checkpoints between kernel calls of 2**24 moves, here at every call).
LATTICE = {"base": "square", "size": 56, "z_c": 2, "checkpoint_every": 1e-3}

CLI = [sys.executable, "-c", "import sys; from compare.cli import main; sys.exit(main(sys.argv[1:]))"]

def _wait_for(proc, predicate, what, timeout=60.0):
    t0 = time.monotonic()
    while not predicate():
        if proc.poll() is not None:
            raise AssertionError(f"the run ended before {what}: {proc.stderr.read().decode()[-2000:]}")
        if time.monotonic() - t0 > timeout:
            os.killpg(proc.pid, signal.SIGKILL)
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    proc.stderr.close()


def test_lattice_cli_run_killed_and_resumed_equals_uninterrupted(tmp_path):
    """``sandpile lattice run`` killed mid-way: no output folder yet; re-run: the uninterrupted result."""
    args = ["lattice", "run", "square", "--size", "56", "--zc", "2", "--seed", "20261212", "--quiet",
            "--checkpoint-every", "0.001"]
    ref, out = tmp_path / "ref", tmp_path / "out"
    assert subprocess.run(CLI + args + ["--out", str(ref)], capture_output=True).returncode == 0
    ckpt = tmp_path / "out.checkpoint.npz"
    proc = subprocess.Popen(CLI + args + ["--out", str(out)], start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    _wait_for(proc, ckpt.exists, "the first checkpoint")
    assert not out.exists()  # the result folder appears only when complete
    with np.load(ckpt) as z:
        assert str(z["reason"]) == ""  # killed mid-run: the checkpoint is an earlier state
    assert subprocess.run(CLI + args + ["--out", str(out)], capture_output=True).returncode == 0
    with np.load(ref / "fields.npz") as a, np.load(out / "fields.npz") as b:
        assert a.files == b.files and all((a[k] == b[k]).all() for k in a.files)
    ma, mb = (json.loads((d / "metrics.json").read_text()) for d in (ref, out))
    for m in (ma, mb):
        for k in ("seconds", "kernel_seconds", "moves_per_second"):
            m.pop(k)
    assert ma == mb


def test_lattice_sweep_killed_mid_task_and_resumed_equals_uninterrupted(tmp_path, square):
    import lattice

    plan_file = tmp_path / "plan.toml"
    plan_file.write_text("seed = 9\n[[lattice]]\n" + "".join(
        f"{k} = {json.dumps(v)}\n" for k, v in LATTICE.items()))
    out = tmp_path / "out"
    cmd = CLI + ["sweep", str(plan_file), "--out", str(out), "--workers", "1", "--quiet"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _wait_for(proc, lambda: any((out / "tasks").glob(".*.work/checkpoint.npz")), "a task's checkpoint")
    assert not (out / "results.csv").exists() and not _finished(out)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    assert proc.wait(timeout=120) == 0, proc.stderr.read().decode()[-2000:]
    proc.stderr.close()
    rows = read_table(out / "results.csv")
    assert len(rows) == 1
    for row in rows:  # each equals a direct, uninterrupted lattice.run with the task's seed
        ref = lattice.run(square, 2, size=56, seed=row["seed"])
        assert (np.load(out / "tasks" / row["id"] / "height.npy") == ref.height).all()
        m = ref.metrics()
        for k in ("volume", "moves", "grains_dropped", "grains_lost", "active_perimeter_fraction", "first_contact"):
            assert row[k] == m[k], k
    assert not list((out / "tasks").glob(".*"))


# -- temporary mesh folders: gone after success, errors and interrupts ---------------------------

def _mesh_temps(tmp):
    return sorted(p.name for p in Path(tmp).glob("sandpile-mesh-*"))


def test_uncached_meshes_leave_no_temporary_folder(tmp_path, monkeypatch, square):
    import tempfile

    import meshes
    from meshes import gmsh_mesh

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    m = meshes.mesh(square, 0.2, cache=False)
    assert m.t.shape[1] > 0 and _mesh_temps(tmp_path) == []

    paths = []

    def broken(base, opt, path):
        paths.append(path)
        if path is not None:  # meshes.mesh takes the mesh from Gmsh and writes no file
            path.write_text("half a mesh")
        raise meshes.GeometryError("Gmsh failed (deliberately)")

    monkeypatch.setattr(gmsh_mesh, "_gmsh_build", broken)
    for call in (meshes.mesh, gmsh_mesh.mesh_file):
        with pytest.raises(meshes.GeometryError):
            call(square, 0.2, cache=False)
        assert _mesh_temps(tmp_path) == []
    assert paths[0] is None and paths[1].parent.name.startswith("sandpile-mesh-")


def test_sigint_while_meshing_leaves_no_temporary_folder(tmp_path):
    # disk:6000 at h = 0.05 meshes for a few seconds: the interrupt lands inside _gmsh_build.
    # (mesh_file: meshes.mesh with cache=False makes no temporary folder at all)
    script = ("import meshes; meshes.mesh_file(meshes.parse_base('disk:6000'), 0.05, cache=False)")
    env = dict(os.environ, TMPDIR=str(tmp_path), PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, stderr=subprocess.PIPE, start_new_session=True)
    try:
        t0 = time.monotonic()
        while not _mesh_temps(tmp_path):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() - t0 < 60
            time.sleep(0.01)
        time.sleep(0.3)
        assert proc.poll() is None, "meshed before the interrupt"
        os.kill(proc.pid, signal.SIGINT)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode != 0 and b"KeyboardInterrupt" in proc.stderr.read()
    assert _mesh_temps(tmp_path) == []


def test_a_degenerate_mesh_is_reported_with_its_angle():
    import meshes
    from meshes.gmsh_mesh import DegenerateMeshWarning

    sliver = meshes.make_base(np.array([[0, 0], [1, 0], [1, 1e-7], [0.5, 1], [0, 1]]))
    with pytest.warns(DegenerateMeshWarning, match=r"minimum angle [0-9.e-]+ degrees"):
        meshes.mesh(sliver, 0.1, cache=False)
