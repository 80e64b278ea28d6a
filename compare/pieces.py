"""One lattice run taken in pieces: the states after G_1 < G_2 < ... grains, rolling each grain once.

``lattice.run`` resumes from its checkpoint file when the parameters match, and a finished
run's checkpoint records its stop rule. To go on past a stop, the checkpoint is re-labelled
with the next stop rule (its ``params`` fingerprint, the sorted-key JSON that
``lattice.checkpoint`` writes, gets the new ``stop`` and ``window``; its ``reason`` is cleared)
and the run is called again with that rule. The random stream, counters and arrays come back
from the file, so piece k is bit for bit the state a single run would reach after G_k grains
(``tests/test_compare_pieces.py`` checks this against direct runs). The kernel is untouched.

Used for: the steady outflow (rain to the steady state, then more grains, without replaying the
first part), the screening study (one run per z_c, read at every G), and the growth animation
(frames every N grains).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from meshes.errors import InputError

__all__ = ["run_in_pieces", "scratch_dir"]


def scratch_dir() -> str | None:
    """A memory-backed folder for the checkpoints where there is one (each piece writes and fsyncs
    one; on a disk the fsyncs, not the runs, set the pace), else the default temporary folder."""
    d = "/dev/shm"
    return d if os.path.isdir(d) and os.access(d, os.W_OK) else None


def _relabel(path: Path, stop: str) -> None:
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    params = json.loads(str(arrays["params"]))
    params["stop"], params["window"] = stop, None
    arrays["params"] = np.array(json.dumps(params, sort_keys=True))
    arrays["reason"] = np.array("")
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        np.savez(f, **arrays)
    tmp.replace(path)


def run_in_pieces(mask, stops, *, binary: bool = False, z=2, mix: float = 0.5, **kw):
    """Yield the :class:`lattice.LatticeResult` after each stop rule of ``stops``, in one random stream.

    Parameters
    ----------
    mask : ndarray of bool
        The lattice (``Lattice.mask``).
    stops : iterable of str or callable
        The first may be any stop rule of ``lattice.run``; every later one must be ``grains=G``
        with G above the grains dropped so far (a piece that would roll nothing is refused).
        A callable is called with the previous piece's result and returns the rule.
    binary : bool
        ``lattice.run_binary`` (``z`` the 4 thresholds, ``mix``) instead of ``lattice.run`` (``z`` = z_c).
    **kw
        Passed to the run (``source``, ``seed``, ``move``, ``series_every``, ...); not ``stop``,
        ``checkpoint``.

    Yields
    ------
    lattice.LatticeResult
        Each piece's result; its ``outflow`` and ``series`` are cumulative from the start.
    """
    import lattice

    if "checkpoint" in kw or "stop" in kw:
        raise InputError("run_in_pieces takes its stops as an argument and keeps its own checkpoint")
    fn = lattice.run_binary if binary else lattice.run
    args = (mask, z, mix) if binary else (mask, z)
    with tempfile.TemporaryDirectory(prefix="sandpile-pieces-", dir=scratch_dir()) as d:
        ckpt = Path(d) / "run.npz"
        dropped = None
        res = None
        for stop in stops:
            if callable(stop):
                stop = stop(res)
            if dropped is not None:
                g = int(stop[7:]) if isinstance(stop, str) and stop.startswith("grains=") else None
                if g is None or g <= dropped:
                    raise InputError(f"piece stop {stop!r}: expected grains=G with G > {dropped} (grains so far)")
                _relabel(ckpt, stop)
            # checkpoint_every: only the end of each piece is written (a piece is one call).
            res = fn(*args, stop=stop, checkpoint=ckpt, checkpoint_every=float("inf"), **kw)
            dropped = res.grains_dropped
            yield res
