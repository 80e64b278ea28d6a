"""Argument types shared by the subcommands: checked at parse time, so bad input costs nothing."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

__all__ = ["add_out_dir", "add_out_file", "angle_deg", "check_mesh_options", "fraction", "nonneg_int", "output_dir",
           "output_file", "positive_float", "positive_int"]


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


def _check_parents(p: Path, s: str, what: str) -> None:
    """Refuse a path below an existing file (its folder could never be created)."""
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise argparse.ArgumentTypeError(f"{what} {s!r}: {str(parent)!r} is a file, not a folder")
            return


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
    return check
