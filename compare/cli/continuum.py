"""``sandpile continuum solve|convergence|exact SPEC ...``: the continuum critical-slope pile."""

from __future__ import annotations

import importlib.util

__all__ = ["register"]


def register(subparsers) -> None:
    from compare.cli import continuum_convergence, continuum_solve
    from compare.cli._args import add_group

    sub = add_group(subparsers, "continuum", "the continuum pile: FEM solves, convergence studies, exact references",
                    "The critical-slope pile |grad h| = k, h = 0 on the boundary.", ("solve", "convergence", "exact"))

    continuum_solve.register(sub)
    continuum_convergence.register(sub)
    # The exact references' command belongs to another module; add it when it is there.
    if importlib.util.find_spec("compare.cli.continuum_exact") is not None:
        from compare.cli import continuum_exact

        continuum_exact.register(sub)
