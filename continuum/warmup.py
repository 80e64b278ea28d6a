"""Compile the numba kernels of a route before a timed solve, so timings exclude compilation."""

from __future__ import annotations

__all__ = ["warm_up"]

_DONE: set = set()


def warm_up(method: str, norm: str = "l2") -> None:
    """Solve once, untimed, on a tiny mesh of the unit square (32 elements): numba compiles the
    route's kernels (or loads them from its disk cache) here instead of inside the first timed solve.

    Measured: the first hopf-lax solve of the 743-node square took 0.167 s against 0.004 s for
    the next, larger mesh, so the error-against-time curve ran backwards without this.
    """
    if (method, norm) in _DONE:
        return
    import skfem

    from continuum.solve import solve

    solve(skfem.MeshTri().refined(2), norm, 1.0, method)
    _DONE.add((method, norm))
