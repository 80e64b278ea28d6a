"""Checkpoints: a run killed with SIGKILL and resumed ends bit-identical to an uninterrupted one."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import lattice
import lattice.automaton as automaton
import meshes

GRAINS = 1_000_000
KW = dict(source="center", move="down-side", stop=f"grains={GRAINS}", seed=9, series_every=50_000)


def _mask():
    return np.ones((48, 48), bool)


def _same(a, b):
    np.testing.assert_array_equal(a.height, b.height)
    np.testing.assert_array_equal(a.outflow, b.outflow)
    assert (a.grains_dropped, a.grains_lost, a.moves, a.first_contact) == (
        b.grains_dropped, b.grains_lost, b.moves, b.first_contact)
    for k in a.series:
        np.testing.assert_array_equal(a.series[k], b.series[k])


def test_kernel_chunking_does_not_change_the_run(monkeypatch):
    ref = lattice.run(_mask(), 2, **{**KW, "stop": "grains=20000"})
    monkeypatch.setattr(automaton, "_CHUNK_MOVES", 777)
    _same(ref, lattice.run(_mask(), 2, **{**KW, "stop": "grains=20000"}))


def test_sigkill_then_resume_is_bit_identical(tmp_path):
    ckpt = tmp_path / "run.ckpt.npz"
    script = textwrap.dedent(f"""
        import numpy as np, lattice, lattice.automaton as a
        a._CHUNK_MOVES = 20000  # many small kernel calls, a checkpoint after each
        lattice.run(np.ones((48, 48), bool), 2, checkpoint={str(ckpt)!r}, checkpoint_every=0.0, **{KW!r})
    """)
    proc = subprocess.Popen([sys.executable, "-W", "ignore", "-c", script], stderr=subprocess.PIPE)
    try:
        t0 = time.monotonic()
        while not ckpt.exists():
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() - t0 < 60, "no checkpoint appeared"
            time.sleep(0.01)
        time.sleep(0.3)
        assert proc.poll() is None, "the run finished before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    with np.load(ckpt) as z:
        assert str(z["reason"]) == "" and 0 < z["cnt"][0] < GRAINS, "killed mid-run"
    resumed = lattice.run(_mask(), 2, checkpoint=ckpt, **KW)
    _same(resumed, lattice.run(_mask(), 2, **KW))
    # A finished checkpoint resumes to the same result without rolling again.
    _same(resumed, lattice.run(_mask(), 2, checkpoint=ckpt, **KW))


def test_checkpoint_of_another_run_is_refused(tmp_path):
    ckpt = tmp_path / "c.npz"
    lattice.run(_mask(), 2, checkpoint=ckpt, **{**KW, "stop": "grains=100"})
    with pytest.raises(meshes.InputError, match="another run"):
        lattice.run(_mask(), 3, checkpoint=ckpt, **{**KW, "stop": "grains=100"})


def test_seconds_budget_pieces_continue_to_the_same_end(tmp_path, monkeypatch):
    kw = {**KW, "stop": "grains=30000"}
    ref = lattice.run(_mask(), 2, **kw)
    monkeypatch.setattr(automaton, "_CHUNK_MOVES", 5000)
    ckpt = tmp_path / "c.npz"
    part = lattice.run(_mask(), 2, checkpoint=ckpt, max_seconds=1e-9, **kw)
    assert part.stop_reason == "seconds" and part.grains_dropped < 30000
    _same(ref, lattice.run(_mask(), 2, checkpoint=ckpt, **kw))
