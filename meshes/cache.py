"""The mesh cache: one ``.msh`` file per (base vertices, meshing options), outside the repository,
with an ``.npz`` beside it holding the mesh exactly as :func:`meshes.mesh` returned it."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from meshes.base import Base

__all__ = ["CACHE_VERSION", "cache_dir", "cache_key"]

#: Bump when the meshing code changes what a given request produces.
CACHE_VERSION = 2  # 2: nodes from the Gmsh API (no 16-digit round trip), the .npz beside the .msh


def cache_dir() -> Path:
    """``$SANDPILE_CACHE`` if set, else ``$XDG_CACHE_HOME/fractal-sandpiles`` (default ``~/.cache``)."""
    env = os.environ.get("SANDPILE_CACHE")
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    root = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return root / "fractal-sandpiles"


def cache_key(base: Base, options: dict) -> str:
    """A SHA-256 of the base's float vertices (every ring, in order) and the JSON of ``options``."""
    import gmsh

    h = hashlib.sha256()
    h.update(f"v{CACHE_VERSION} gmsh {gmsh.__version__}\n".encode())
    for r in base.rings:
        h.update(np.ascontiguousarray(r, dtype="<f8").tobytes())
        h.update(b"|")
    h.update(json.dumps(options, sort_keys=True, default=_jsonable).encode())
    return h.hexdigest()[:32]


def _jsonable(o):
    if isinstance(o, np.ndarray):
        return np.asarray(o, dtype=float).tolist()
    if isinstance(o, (np.integer, np.floating)):
        return o.item()
    raise TypeError(type(o).__name__)
