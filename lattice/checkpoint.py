"""Atomic checkpoints of a lattice run: the evolving arrays, the counters and the RNG state."""

from __future__ import annotations

import json
import os
import sys
import zipfile
from pathlib import Path

import numpy as np

from lattice import _kernels as K
from lattice.full import full_pile
from lattice.sources import RAIN
from meshes.errors import InputError

__all__ = ["Interrupted", "State", "load", "save"]

#: The option of ``sandpile lattice run`` behind each parameter of a run (for mismatch messages).
OPTIONS = {"base": "SPEC", "shape": "--size", "z_c": "--zc", "z": "--z", "species": "--species", "mix": "--mix",
           "source": "--source", "move": "--move", "neighbours": "--neighbours", "batch": "--batch",
           "stop": "--stop", "window": "--window", "max_moves": "--max-moves", "seed": "--seed",
           "series_every": "--series-every"}


#: The checkpoint format: 2 since the 8-neighbour corner rule (a diagonal step needs one of its
#: axis sites on the base); files without a ``format`` entry are format 1.
FORMAT = 2


def _upgrade(old: dict) -> tuple[dict, list[str]]:
    """An older checkpoint's parameters in today's spelling, and a note per renamed one: the
    single-species slope ``z`` (before ``z_c``) and the source ``center`` (before ``centre``)."""
    new, notes = dict(old), []
    if "z" in new and "z_c" not in new and new.get("species") == 1:
        new["z_c"] = new.pop("z")
        notes.append("old key 'z' read as 'z_c'")
    if new.get("source") == "center":
        new["source"] = "centre"
        notes.append("source 'center' read as 'centre'")
    return new, notes


class Interrupted(KeyboardInterrupt):
    """A run stopped by SIGINT or SIGTERM between kernel calls, after writing its checkpoint.

    Attributes
    ----------
    signum : int
        The signal received.
    checkpoint : Path
        The checkpoint written; the same call (same parameters) resumes from it.
    grains : int
        Grains dropped when it stopped.
    """

    def __init__(self, signum: int, checkpoint: Path, grains: int):
        super().__init__(f"checkpoint {str(checkpoint)!r} saved at {grains:,} grains")
        self.signum, self.checkpoint, self.grains = signum, checkpoint, grains


class State:
    """Everything that evolves, in the kernel's padded flat layout (and checkpointable)."""

    ARRAYS = ("h", "top", "stack", "outflow", "cnt", "rng", "series")
    #: The series' sampling period in grains, doubled each time the series is thinned.
    series_k = 0

    def __init__(self, mask, zmat, nnb, batch, source, seed):
        L, M = mask.shape
        n = (L + 2) * (M + 2)
        self.h = np.zeros(n, np.int32)
        # Species arrays are read by the kernel only in binary runs: one element otherwise.
        self.top = np.zeros(n if zmat is not None else 1, np.uint8)
        self.outflow = np.zeros(n, np.int64)
        self.cnt = np.zeros(K.N_COUNTERS, np.int64)
        self.cnt[K.FIRST] = -1
        self.rng = np.array([np.uint64(seed), 0, 0], np.uint64)
        self.series = np.zeros((0, 5), np.int64)
        if zmat is not None:
            # The slope invariant bounds every column by the full pile of the largest threshold;
            # a batch adds up to N grains on its column.
            cap = full_pile(mask, int(zmat.max()), nnb).astype(np.int64)
            if source == RAIN:
                cap[mask] += batch
            else:
                cap[source] += batch
            capp = np.zeros((L + 2, M + 2), np.int64)
            capp[1:-1, 1:-1] = cap
            self.start = np.concatenate([[0], np.cumsum(capp.ravel())]).astype(np.int64)
            self.stack = np.zeros(max(1, int(self.start[-1])), np.uint8)
        else:
            self.start = np.zeros(1, np.int64)
            self.stack = np.zeros(1, np.uint8)


def _fingerprint(params):
    return json.dumps(params, sort_keys=True)


def _differences(old: dict, params: dict) -> str:
    """``"--seed 1 there, 2 here; ..."``: the options whose values differ."""
    new = json.loads(_fingerprint(params))
    keys = sorted(set(old) | set(new), key=lambda k: (k not in OPTIONS, k))
    diff = [f"{OPTIONS.get(k, k)} {json.dumps(old.get(k))} there, {json.dumps(new.get(k))} here"
            for k in keys if old.get(k) != new.get(k)]
    return "; ".join(diff) or "its parameters differ"


def save(path: Path, st: State, params: dict, seconds: float, reason: str | None) -> None:
    """Write the state atomically: a temporary file, fsync, then ``os.replace`` onto ``path``.

    ``reason`` is the stop reason of a finished run (None while it may go on).
    """
    tmp = path.with_name(path.name + ".tmp")
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(tmp, "wb") as f:
        np.savez(f, **{k: getattr(st, k) for k in State.ARRAYS}, params=np.array(_fingerprint(params)),
                 seconds=np.array(seconds), reason=np.array(reason or ""), series_k=np.array(st.series_k),
                 format=np.array(FORMAT))
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def load(path: Path, st: State, params: dict) -> tuple[float, str | None]:
    """Fill ``st`` from ``path``; returns ``(seconds, reason)``.

    An older version's checkpoint is read when its run goes on the same (renamed parameters
    mapped, with a note on stderr); another run's, an unreadable, an incomplete, a newer
    version's or an 8-neighbour one from before the corner rule are refused (``InputError``).
    """
    where = f"checkpoint {str(path)!r}"
    fresh = f"delete {str(path)!r} to start afresh"
    try:
        z = np.load(path)
        files = set(z.files)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise InputError(f"{where} cannot be read ({' '.join(str(exc).split())}): {fresh}") from None
    with z:
        missing = [k for k in (*State.ARRAYS, "params", "seconds", "reason") if k not in files]
        if missing:
            raise InputError(f"{where} lacks {', '.join(missing)} (not a lattice run's checkpoint): {fresh}")
        try:
            old, notes = _upgrade(json.loads(str(z["params"])))
        except (ValueError, TypeError, AttributeError):
            raise InputError(f"{where}: its parameters cannot be read: {fresh}") from None
        if _fingerprint(old) != _fingerprint(params):
            raise InputError(f"{where} is another run's: {_differences(old, params)}; "
                             f"give the same options to resume it, or {fresh}")
        fmt = int(z["format"]) if "format" in files else 1
        if fmt > FORMAT:
            raise InputError(f"{where} has format {fmt}, newer than this version's {FORMAT}: resume it with the "
                             f"version that wrote it, or {fresh}")
        if fmt < 2 and params["neighbours"] == 8:
            raise InputError(f"{where} was written before the 8-neighbour corner rule (a diagonal step needs one of "
                             f"its axis sites on the base), so its run cannot go on the same: {fresh}")
        if notes:
            print(f"lattice: {where}: {'; '.join(notes)}", file=sys.stderr, flush=True)
        if "series_k" in files:
            st.series_k = int(z["series_k"])
        for k in State.ARRAYS:
            a = z[k]
            if a.shape != getattr(st, k).shape and k != "series":
                if k in ("top", "stack") and params["species"] == 1:
                    continue  # older versions stored these full size for one species too (unread, all 0)
                raise InputError(f"{where} is corrupt ({k} has shape {a.shape}): {fresh}")
            setattr(st, k, a.astype(getattr(st, k).dtype))
        return float(z["seconds"]), str(z["reason"]) or None
