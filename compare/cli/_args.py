"""Argument types shared by the subcommands: checked at parse time, so bad input costs nothing."""

from __future__ import annotations

import argparse
import contextlib
import math
import os
from pathlib import Path

__all__ = ["OutOfTime", "add_budget", "add_command", "add_group", "add_out_dir", "add_out_file", "angle_deg", "check_mesh_options", "check_writable", "fraction",
           "nonneg_int", "output_dir", "output_file", "positive_float", "positive_int", "time_budget"]

#: Characters the atomic writers add to an output's name for their temporary sibling
#: (``.NAME.xxxxxxxx.partial``, ``.NAME.<pid>.partial.msh``): a longer name fails only at the end.
_TEMP_NAME_EXTRA = 32


def _parsed(s: str, cast, ok, expected: str):
    """``cast(s)`` if it parses and passes ``ok``, else an argparse error saying what was expected."""
    try:
        v = cast(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {s!r}") from None
    if not ok(v):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {s!r}")
    return v


def positive_int(s: str) -> int:
    """An integer >= 1."""
    return _parsed(s, int, lambda v: v >= 1, "a positive integer")


def positive_float(s: str) -> float:
    """A finite number > 0."""
    return _parsed(s, float, lambda v: math.isfinite(v) and v > 0, "a positive number")


def nonneg_int(s: str) -> int:
    """An integer >= 0."""
    return _parsed(s, int, lambda v: v >= 0, "an integer >= 0")


def fraction(s: str) -> float:
    """A number in [0, 1]."""
    return _parsed(s, float, lambda v: 0 <= v <= 1, "a number in [0, 1]")


def angle_deg(s: str) -> float:
    """An angle in degrees strictly between 0 and 180 (a ridge turn threshold)."""
    return _parsed(s, float, lambda v: 0 < v < 180, "an angle in degrees in (0, 180)")


def check_mesh_options(base, h: float, refine: bool = False, h_min: float | None = None) -> None:
    """Refuse mesh options Gmsh would refuse (h too large, h_min > h, too many triangles) before any
    progress line or work: the same checks as :func:`meshes.mesh`, which costs nothing here."""
    from meshes import gmsh_mesh

    gmsh_mesh._options(base, h, refine=refine, h_min=h_min, radius=None, points=None, curves=None)


def check_writable(out) -> None:
    """Refuse an output path that cannot be written, before any work: every name no longer than
    the file system allows (less room for the temporary sibling), and the nearest existing folder
    one where a folder can be created (probed: ``/proc``, ``/sys`` and read-only mounts refuse).

    Raises
    ------
    InputError
        One line naming the path and the reason.
    """
    import errno
    import os
    import tempfile

    from meshes.errors import InputError

    p = Path(out).absolute()
    parent = next(q for q in p.parents if q.exists())
    if not parent.is_dir():
        raise InputError(f"output {str(out)!r}: {str(parent)!r} is a file, not a folder")
    try:
        limit = os.pathconf(parent, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    for part in p.relative_to(parent).parts:
        if len(os.fsencode(part)) + _TEMP_NAME_EXTRA > limit:
            raise InputError(f"output name {part[:20]!r}... is {len(os.fsencode(part))} bytes long: the limit here "
                             f"is {limit - _TEMP_NAME_EXTRA} ({limit} less room for a temporary name)")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".sandpile-probe.", dir=parent))
    except OSError as exc:
        why = exc.strerror or str(exc)
        if exc.errno == errno.ENOENT:
            why = "no folder can be created there"
        raise InputError(f"output {str(out)!r} cannot be written: {str(parent)!r}: {why}") from None


def _check_parents(p: Path, s: str, what: str) -> None:
    """Refuse a path below an existing file (its folder could never be created)."""
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise argparse.ArgumentTypeError(f"{what} {s!r}: {str(parent)!r} is a file, not a folder")
            return


def _no_os_error(check):
    """``check`` with an operating-system error (a name too long, a folder not searchable) as an
    argparse error on one line."""

    def checked(s: str) -> Path:
        try:
            return check(s)
        except OSError as exc:
            raise argparse.ArgumentTypeError(f"{s[:40]!r}{'...' if len(s) > 40 else ''}: "
                                             f"{exc.strerror or exc}") from None

    checked.__name__ = check.__name__
    return checked


@_no_os_error
def output_dir(s: str) -> Path:
    """An output folder: refused before any work when the path is an existing file, is empty, or
    lies below a file."""
    p = Path(s)
    if not s.strip():
        raise argparse.ArgumentTypeError(f"expected an output folder name, got {s!r}")
    r = p.resolve()
    cwd = Path.cwd().resolve()
    if cwd == r or cwd.is_relative_to(r):  # replacing it would delete the user's work, --overwrite or not
        raise argparse.ArgumentTypeError(f"output folder {s!r} is the working folder or holds it: give a new folder")
    if not p.name or p.name in (".", ".."):
        raise argparse.ArgumentTypeError(f"expected an output folder name, got {s!r}")
    if p.exists() and not p.is_dir():
        raise argparse.ArgumentTypeError(f"output folder {s!r} is an existing file")
    _check_parents(p, s, "output folder")
    return p


def add_group(subparsers, name: str, help: str, description: str, commands) -> argparse._SubParsersAction:
    """The parser of a command with subcommands (``sandpile NAME {a,b}``); returns its subparsers.

    The chosen subcommand lands in ``args.NAME_command``: the main parser names a failing
    command from that (``sandpile NAME a``), so every group must follow the one convention.
    """
    p = subparsers.add_parser(name, help=help, description=description)
    return p.add_subparsers(dest=f"{name}_command", required=True, parser_class=type(p),
                            metavar="{" + ",".join(commands) + "}")


def add_command(sub, name: str, func, help: str, description: str) -> argparse.ArgumentParser:
    """A subcommand's parser, set to run ``func(args)``."""
    p = sub.add_parser(name, help=help, description=description)
    p.set_defaults(func=func)
    return p


def add_out_dir(p, help: str, **kw) -> None:
    """``--out DIR`` (checked by :func:`output_dir`) and ``--overwrite``.

    The CLI's ``main`` refuses an existing folder that is not this command's earlier output
    (``compare.outputs.check_out_dir``) before any work.
    """
    p.add_argument("--out", type=output_dir, metavar="DIR", help=help, **kw)
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing --out that is not an earlier output of this command")
    p.set_defaults(out_kind="dir")


def add_out_file(p, suffix: str, help: str, **kw) -> None:
    """``--out FILE`` ending in ``suffix`` and ``--overwrite`` (an existing file is refused without it)."""
    p.add_argument("--out", type=output_file(suffix), help=help, **kw)
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    p.set_defaults(out_kind="file")


def output_file(suffix: str):
    """An output file ending in ``suffix``: refused when it is a folder or lies below a file."""

    def check(s: str) -> Path:
        p = Path(s)
        if p.suffix.lower() != suffix:
            raise argparse.ArgumentTypeError(f"expected a {suffix} file name, got {s!r}")
        if p.is_dir():
            raise argparse.ArgumentTypeError(f"{s!r} is a folder")
        _check_parents(p, s, "output file")
        return p

    check.__name__ = f"{suffix[1:]}_file"
    return _no_os_error(check)


#: When the budget runs out at an unsafe moment, the check is repeated this much later.
RETRY_SECONDS = 0.02
#: Code an exception must not cut through: an import (it leaves the modules it had loaded
#: half-made) and numba's dispatcher and compiler (a Python exception raised in them comes back
#: as "SystemError: ... returned a result with an exception set").
_UNSAFE = ("<frozen importlib", os.sep + "numba" + os.sep)


def _interruptible(frame) -> bool:
    """True when no frame of the stack runs code in :data:`_UNSAFE`."""
    while frame is not None:
        name = frame.f_code.co_filename
        if name.startswith(_UNSAFE[0]) or _UNSAFE[1] in name:
            return False
        frame = frame.f_back
    return True


class OutOfTime(BaseException):
    """The command's ``--max-seconds`` ran out (a BaseException: no ``except Exception`` swallows it)."""


def add_budget(p, what: str) -> None:
    """``--max-seconds T``: the whole command's wall-clock budget (``args.budget``; see :func:`time_budget`)."""
    p.add_argument("--max-seconds", dest="budget", type=positive_float, default=None, metavar="T",
                   help=f"stop {what} after T seconds of wall-clock time, writing nothing (exit 1; default no limit)")


@contextlib.contextmanager
def time_budget(seconds: float | None):
    """Raise :class:`OutOfTime` in the main thread once ``seconds`` have passed (SIGALRM timer).

    Compiled kernels are not interrupted mid-call: the signal is handled when the current
    call returns (the lattice kernel returns every 2**24 moves, about 0.2 s).
    """
    import signal
    import threading

    if seconds is None or threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        # Never inside an import or numba's machinery (see _UNSAFE): ask again shortly.
        if _interruptible(frame):
            raise OutOfTime(seconds)
        signal.setitimer(signal.ITIMER_REAL, RETRY_SECONDS)

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def method_names(s: str) -> tuple[str, ...]:
    """A comma list of FEM methods (``continuum.solve.METHODS``, the one list; read when parsed)."""
    from continuum.solve import METHODS

    out = tuple(m.strip() for m in s.split(","))
    bad = [m for m in out if m not in METHODS]
    if not out or bad:
        raise argparse.ArgumentTypeError(f"methods must be a comma list of {', '.join(METHODS)}, got {s!r}")
    return out


def method_name(s: str) -> str:
    """One FEM method of ``continuum.solve.METHODS``."""
    from continuum.solve import METHODS

    if s not in METHODS:
        raise argparse.ArgumentTypeError(f"invalid choice: {s!r} (choose from {', '.join(METHODS)})")
    return s
