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
KW = dict(source="centre", move="down-side", stop=f"grains={GRAINS}", seed=9, series_every=50_000)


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
    with pytest.raises(meshes.InputError, match="another run") as err:
        lattice.run(_mask(), 3, checkpoint=ckpt, **{**KW, "stop": "grains=100", "seed": 4})
    # the message names each option that differs, with both values, and how to discard the old one
    msg = str(err.value)
    assert "--zc 2 there, 3 here" in msg and "--seed 9 there, 4 here" in msg, msg
    assert "stop" not in msg and f"delete {str(ckpt)!r}" in msg


CLI = [sys.executable, "-c", "import sys; from compare.cli import main; sys.exit(main(sys.argv[1:]))"]


@pytest.mark.parametrize("sig, rc", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupt_saves_a_checkpoint_and_says_how_to_resume(tmp_path, sig, rc):
    """SIGINT or SIGTERM: the checkpoint is written between kernel calls, the message (on a line of its
    own after the \\r progress line) gives the command, and that command resumes to the uninterrupted result."""
    args = ["lattice", "run", "square", "--size", "48", "--zc", "2", "--stop", f"grains={GRAINS}", "--seed", "9",
            "--series-every", "50000", "--out", "o"]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen(CLI + args, cwd=tmp_path, stderr=subprocess.PIPE, env=env)
    try:
        t0 = time.monotonic()
        buf = b""
        while b"grains" not in buf:  # the first progress line: rolling has started
            buf += proc.stderr.read1(4096)
            assert proc.poll() is None, buf.decode()
            assert time.monotonic() - t0 < 60
        proc.send_signal(sig)
        buf += proc.stderr.read()
    finally:
        proc.wait(timeout=60)
    err = buf.decode()
    assert proc.returncode == rc, err
    last = err.splitlines()[-1]
    assert "\nsandpile lattice run: interrupted: checkpoint 'o.checkpoint.npz' saved at " in err, err
    assert last.endswith("; resume with: sandpile " + " ".join(args)), last
    assert "Traceback" not in err and not (tmp_path / "o").exists()
    with np.load(tmp_path / "o.checkpoint.npz") as z:
        assert str(z["reason"]) == "" and 0 < z["cnt"][0] < GRAINS
    again = subprocess.run(CLI + args, cwd=tmp_path, capture_output=True, env=env)
    assert again.returncode == 0, again.stderr.decode()
    assert "lattice run: resumed from 'o.checkpoint.npz'" in again.stderr.decode()
    with np.load(tmp_path / "o" / "fields.npz") as f:
        ref = lattice.run(_mask(), 2, **KW)
        np.testing.assert_array_equal(f["height"], ref.height)
        np.testing.assert_array_equal(f["series_grains"], ref.series["grains"])
    assert not (tmp_path / "o.checkpoint.npz").exists()


def test_the_series_is_thinned_to_a_bounded_length(monkeypatch, tmp_path):
    kw = {**KW, "stop": "grains=3000", "series_every": 10}
    full = lattice.run(_mask(), 2, **kw)  # 300 samples
    monkeypatch.setattr(automaton, "MAX_SERIES", 64)
    thin = lattice.run(_mask(), 2, **kw)
    g = thin.series["grains"]
    assert len(g) <= 65 and thin.params["series_every_used"] == 80  # 10 doubled three times
    assert (np.diff(g[:-1]) == 80).all() and g[-1] == 3000
    keep = np.isin(full.series["grains"], g)
    for k in full.series:  # the kept samples are exactly the unthinned run's at those grains
        np.testing.assert_array_equal(thin.series[k], full.series[k][keep])
    # thinned, interrupted by a budget, resumed: the same as in one go
    monkeypatch.setattr(automaton, "_CHUNK_MOVES", 5000)
    ckpt = tmp_path / "c.npz"
    lattice.run(_mask(), 2, checkpoint=ckpt, max_seconds=1e-9, **kw)
    _same(thin, lattice.run(_mask(), 2, checkpoint=ckpt, **kw))


def test_a_batch_too_large_for_one_kernel_call_is_refused():
    vol = int(lattice.full_pile(np.ones((16, 16), bool), 2).sum())
    with pytest.raises(meshes.InputError, match=f"at least {10**9 - vol:,} moves.*limit {automaton.MAX_BATCH_MOVES:,}"):
        lattice.run(np.ones((16, 16), bool), 2, batch=10**9)


def test_seconds_budget_pieces_continue_to_the_same_end(tmp_path, monkeypatch):
    kw = {**KW, "stop": "grains=30000"}
    ref = lattice.run(_mask(), 2, **kw)
    monkeypatch.setattr(automaton, "_CHUNK_MOVES", 5000)
    ckpt = tmp_path / "c.npz"
    part = lattice.run(_mask(), 2, checkpoint=ckpt, max_seconds=1e-9, **kw)
    assert part.stop_reason == "seconds" and part.grains_dropped < 30000
    _same(ref, lattice.run(_mask(), 2, checkpoint=ckpt, **kw))


def test_an_interrupted_animated_run_resumes_to_the_same_animation(tmp_path):
    """--animate: the resumed run's growth.gif is the uninterrupted run's, byte for byte (its frames
    before the interrupt are kept beside the checkpoint), and no file of the checkpoint remains."""
    from compare.cli import main

    args = ["lattice", "run", "square", "--size", "48", "--zc", "2", "--stop", f"grains={GRAINS}", "--seed", "9",
            "--animate", "50000", "--quiet"]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen(CLI + args + ["--out", "o"], cwd=tmp_path, stderr=subprocess.PIPE, env=env)
    try:
        t0 = time.monotonic()
        while not (tmp_path / "o.checkpoint.frames.npz").exists():  # a frame is stored: rolling is under way
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() - t0 < 60
            time.sleep(0.01)
        proc.send_signal(signal.SIGINT)
        err = proc.stderr.read().decode()
    finally:
        proc.wait(timeout=60)
    assert proc.returncode == 130, err
    with np.load(tmp_path / "o.checkpoint.npz") as z:
        assert str(z["reason"]) == "" and 0 < z["cnt"][0] < GRAINS, "interrupted mid-run"
    again = subprocess.run(CLI + args + ["--out", "o"], cwd=tmp_path, capture_output=True, env=env)
    assert again.returncode == 0, again.stderr.decode()
    assert main(args + ["--out", str(tmp_path / "ref")]) == 0
    assert (tmp_path / "o" / "growth.gif").read_bytes() == (tmp_path / "ref" / "growth.gif").read_bytes()
    assert not list(tmp_path.glob("o.checkpoint*"))


def _rewrite(path, params=None, drop=(), **arrays):
    """The checkpoint at ``path`` as an older version wrote it: ``params`` edited, keys dropped."""
    import json

    with np.load(path) as z:
        a = {k: z[k] for k in z.files if k not in drop}
    if params is not None:
        a["params"] = np.array(json.dumps(params(json.loads(str(a["params"]))), sort_keys=True))
    a.update(arrays)
    np.savez(path, **a)


def _before_the_renames(p):
    """Single-species slope under 'z' (before z_c) and the source spelt 'center' (before centre)."""
    p["z"] = p.pop("z_c")
    p["source"] = "center"
    return p


def test_a_checkpoint_from_before_the_renames_is_read_exactly(tmp_path, capsys):
    from compare.cli import main

    kw = {**KW, "stop": "grains=30000", "series_every": 5000}
    ckpt = tmp_path / "o.checkpoint.npz"
    lattice.run(_mask(), 2, checkpoint=ckpt, max_seconds=1e-9, **kw)
    _rewrite(ckpt, _before_the_renames, drop=("format",))
    with np.load(ckpt) as z:
        assert 0 < z["cnt"][0] < 30000, "stopped mid-run"
    capsys.readouterr()
    resumed = lattice.run(_mask(), 2, checkpoint=ckpt, **kw)
    assert f"checkpoint {str(ckpt)!r}: old key 'z' read as 'z_c'; source 'center' read as 'centre'" in \
        capsys.readouterr().err
    _same(resumed, lattice.run(_mask(), 2, **kw))
    # The same through the command line, which spells the source centre by default.
    ckpt.unlink()
    lattice.run(_mask(), 2, checkpoint=ckpt, max_seconds=1e-9, **{**kw, "series_every": 2304})
    _rewrite(ckpt, lambda p: {**_before_the_renames(p), "base": "square"}, drop=("format",))
    argv = ["lattice", "run", "square", "--size", "48", "--stop", "grains=30000", "--seed", "9", "--quiet",
            "--out", str(tmp_path / "o")]
    assert main(argv) == 0, capsys.readouterr().err
    with np.load(tmp_path / "o" / "fields.npz") as f:
        np.testing.assert_array_equal(f["height"], lattice.run(_mask(), 2, **{**kw, "series_every": 2304}).height)


@pytest.mark.parametrize("edit, match", [
    (dict(drop=("series",)), "lacks series"),
    (dict(params=lambda p: {**p, "neighbours": 8}, drop=("format",)), "before the 8-neighbour corner rule"),
    (dict(format=np.array(99)), "format 99, newer than this version's"),
])
def test_an_unreadable_or_incompatible_checkpoint_is_refused_in_one_line(tmp_path, edit, match):
    ckpt = tmp_path / "o.checkpoint.npz"
    nb = 8 if "corner" in match else 4
    kw = {**KW, "stop": "grains=30000", "series_every": 5000}
    lattice.run(_mask(), 2, checkpoint=ckpt, max_seconds=1e-9, neighbours=nb, **kw)
    edit = dict(edit)
    more = edit.pop("params", lambda p: p)
    _rewrite(ckpt, params=lambda p: {**more(p), "base": "square"}, **edit)  # the CLI's run of a mask named square
    argv = ["lattice", "run", "square", "--size", "48", "--stop", "grains=30000", "--seed", "9", "--neighbours",
            str(nb), "--series-every", "5000", "--quiet", "--out", str(tmp_path / "o")]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    r = subprocess.run(CLI + argv, capture_output=True, text=True, env=env)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert match in r.stderr and str(ckpt) in r.stderr, r.stderr


def test_a_truncated_checkpoint_is_refused_in_one_line(tmp_path):
    ckpt = tmp_path / "c.npz"
    lattice.run(_mask(), 2, checkpoint=ckpt, **{**KW, "stop": "grains=100"})
    ckpt.write_bytes(ckpt.read_bytes()[:200])
    with pytest.raises(meshes.InputError, match=f"checkpoint {str(ckpt)!r} cannot be read"):
        lattice.run(_mask(), 2, checkpoint=ckpt, **{**KW, "stop": "grains=100"})
