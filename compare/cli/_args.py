"""Argument types shared by the subcommands: checked at parse time, so bad input costs nothing."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

__all__ = ["output_dir", "positive_float", "positive_int"]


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


def output_dir(s: str) -> Path:
    """An output folder: refused before any work when the path is an existing file."""
    p = Path(s)
    if p.exists() and not p.is_dir():
        raise argparse.ArgumentTypeError(f"output folder {s!r} is an existing file")
    return p
