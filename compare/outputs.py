"""Output folders and files that never destroy what the project did not write.

Every folder a command writes carries a marker, ``.sandpile-output.json``, naming the command and
listing the files it wrote. An existing ``--out`` is replaced only when it is empty or is a complete
earlier output of the same command holding nothing but what the marker lists; anything else is
refused before any work, unless the caller asks to overwrite it. The working folder, its ancestors,
the home folder and the file-system root are refused always. New content is built in a temporary
folder beside ``out`` and renamed into place only when complete, so nothing half-written is left.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from meshes.errors import InputError

__all__ = ["MARKER", "atomic_dir", "atomic_file", "check_out_dir", "check_out_file", "project_version", "to_jsonable",
           "write_json"]

#: The marker file of every output folder the project writes.
MARKER = ".sandpile-output.json"


def project_version() -> str:
    """The installed version of fractal-sandpiles (``"unknown"`` from a bare checkout)."""
    import importlib.metadata

    try:
        return importlib.metadata.version("fractal-sandpiles")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - running from a bare checkout
        return "unknown"


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old


def _protected(p: Path) -> str | None:
    """Why ``p`` may never be replaced, or None."""
    r = p.resolve()
    cwd = Path.cwd().resolve()
    if r == cwd:
        return "is the working folder"
    if cwd.is_relative_to(r):
        return "holds the working folder"
    if r == Path(r.anchor) or r == Path.home().resolve():
        return "is the home folder" if r != Path(r.anchor) else "is the file-system root"
    return None


def _listing(folder: Path) -> set[str]:
    return {str(f.relative_to(folder)) for f in folder.rglob("*") if not f.is_dir()}


def _ours(folder: Path, command: str) -> bool:
    """True when ``folder`` is a complete output of ``command`` with nothing else in it."""
    try:
        marker = json.loads((folder / MARKER).read_text())
    except (OSError, ValueError):
        return False
    if not isinstance(marker, dict) or marker.get("command") != command:
        return False
    return _listing(folder) <= {MARKER, *marker.get("files", [])}


def check_out_dir(out: str | os.PathLike, command: str, overwrite: bool = False) -> Path:
    """Refuse ``out`` as an output folder of ``command`` unless replacing it loses nothing.

    Parameters
    ----------
    out : path
        The output folder.
    command : str
        The command writing it, e.g. ``"lattice run"``; recorded in the marker.
    overwrite : bool
        Replace an existing folder that is not this command's output (never the working folder,
        its ancestors, the home folder or the root).

    Returns
    -------
    Path
        ``out`` as a path.

    Raises
    ------
    InputError
        With a one-line reason: a file, a protected folder, or a folder holding other files.
    """
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise InputError(f"output folder {str(p)!r} is an existing file")
    why = _protected(p)
    if why:
        raise InputError(f"output folder {str(p)!r} {why}: give a new folder")
    if p.is_dir() and any(p.iterdir()) and not overwrite and not _ours(p, command):
        if (p / MARKER).exists():
            why = "holds files that 'sandpile " + command + "' did not write (or another command's output)"
        else:
            why = "exists and is not an output of 'sandpile " + command + "'"
        raise InputError(f"output folder {str(p)!r} {why}: nothing was touched; "
                         "give a new folder, or --overwrite to replace it")
    return p


def check_out_file(out: str | os.PathLike, overwrite: bool = False) -> Path:
    """Refuse an existing file ``out`` unless ``overwrite`` (a single file carries no marker)."""
    p = Path(out)
    if p.is_dir():
        raise InputError(f"{str(p)!r} is a folder")
    if p.exists() and not overwrite:
        raise InputError(f"{str(p)!r} exists: nothing was touched; give a new name, or --overwrite to replace it")
    return p


@contextlib.contextmanager
def atomic_dir(out: str | os.PathLike, command: str, overwrite: bool = False):
    """Yield a temporary folder beside ``out``; move it to ``out`` only on success.

    ``out`` is checked by :func:`check_out_dir` before and again after the work. On success the
    marker is written (listing every file), permissions follow the umask (``mkdtemp`` makes 0700),
    the old folder is moved aside, the new one renamed into place, and the old one deleted. On any
    exception, interrupts included, the temporary folder is removed and ``out`` is untouched.
    """
    out = check_out_dir(out, command, overwrite)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=out.parent))
    try:
        yield tmp
        check_out_dir(out, command, overwrite)  # nothing of someone else's appeared meanwhile
        files = sorted(_listing(tmp))
        write_json(tmp / MARKER, {"command": command, "version": project_version(), "files": files})
        mode = 0o777 & ~_umask()
        os.chmod(tmp, mode)
        old = None
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
            os.replace(out, old / "x")
        os.replace(tmp, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


@contextlib.contextmanager
def atomic_file(out: str | os.PathLike, overwrite: bool = False):
    """Yield a temporary path beside ``out``; rename it to ``out`` only on success."""
    out = check_out_file(out, overwrite)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.partial{out.suffix}")
    try:
        yield tmp
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)


def to_jsonable(o, *, drop_arrays: bool = False):
    """A strict-JSON copy of ``o``: numpy scalars and arrays become Python numbers and lists, and
    NaN and infinities become None (``null``; JSON has no NaN).

    ``drop_arrays`` leaves out the arrays held in dicts (the bulky fields of a result, written
    to their own files) instead of converting them.
    """
    if isinstance(o, dict):
        return {str(k): to_jsonable(v, drop_arrays=drop_arrays) for k, v in o.items()
                if not (drop_arrays and isinstance(v, np.ndarray))}
    if isinstance(o, (list, tuple)):
        return [to_jsonable(v, drop_arrays=drop_arrays) for v in o]
    if isinstance(o, np.ndarray):
        return to_jsonable(o.tolist())
    if isinstance(o, (bool, np.bool_)):
        return bool(o)
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, (float, np.floating)):
        return float(o) if math.isfinite(o) else None
    if isinstance(o, Path):
        return str(o)
    return o


def write_json(path: str | os.PathLike, data: dict, *, drop_arrays: bool = False) -> None:
    """Write ``data`` as indented strict JSON (see :func:`to_jsonable`)."""
    Path(path).write_text(json.dumps(to_jsonable(data, drop_arrays=drop_arrays), indent=2, allow_nan=False) + "\n")
