"""Argument types shared by the subcommands: checked at parse time, so bad input costs nothing."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

__all__ = ["angle_deg", "check_mesh_options", "fraction", "nonneg_int", "output_dir", "output_file", "positive_float",
           "positive_int"]


def positive_int(s: str) -> int:
    """An integer >= 1."""
    try:
        v = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {s!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {s!r}")
    return v


def positive_float(s: str) -> float:
    """A finite number > 0."""
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {s!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {s!r}")
    return v


def nonneg_int(s: str) -> int:
    """An integer >= 0."""
    try:
        v = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {s!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {s!r}")
    return v


def fraction(s: str) -> float:
    """A number in [0, 1]."""
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {s!r}") from None
    if not 0 <= v <= 1:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {s!r}")
    return v


def angle_deg(s: str) -> float:
    """An angle in degrees strictly between 0 and 180 (a ridge turn threshold)."""
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an angle in degrees in (0, 180), got {s!r}") from None
    if not 0 < v < 180:
        raise argparse.ArgumentTypeError(f"expected an angle in degrees in (0, 180), got {s!r}")
    return v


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
    if not s.strip() or not p.name or p.name in (".", ".."):
        raise argparse.ArgumentTypeError(f"expected an output folder name, got {s!r}")
    if p.exists() and not p.is_dir():
        raise argparse.ArgumentTypeError(f"output folder {s!r} is an existing file")
    _check_parents(p, s, "output folder")
    return p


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
