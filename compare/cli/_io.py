"""Output folders that appear only when complete, so nothing half-written is left behind."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from meshes.errors import InputError

__all__ = ["atomic_dir", "write_json"]


@contextlib.contextmanager
def atomic_dir(out: str | os.PathLike):
    """Yield a temporary folder beside ``out``; rename it to ``out`` only on success.

    An existing ``out`` folder is replaced. ``out`` naming an existing file is bad input.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"output folder {str(out)!r} is an existing file")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=out.parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if out.exists():
        shutil.rmtree(out)
    os.replace(tmp, out)


def _default(o):
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_json(path: str | os.PathLike, data: dict) -> None:
    """Write ``data`` as indented JSON (numpy scalars and arrays allowed)."""
    Path(path).write_text(json.dumps(data, indent=2, default=_default) + "\n")
