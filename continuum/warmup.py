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

    mesh = skfem.MeshTri().refined(2)
    solve(mesh, norm, 1.0, method)
    if method == "hopf-lax":
        # The tolerance loop's kernels too: ordered pass, two-level estimate, corner distances,
        # refinement (solve(base, tol=T) uses this route).
        import numpy as np

        from continuum import bisection
        from continuum.tolerance import two_level

        p, t = bisection.start(mesh.p, mesh.t)
        lev = two_level(p, t, norm, np.array([[0.5, 0.5]]))
        bisection.refine_marked(p, t, lev["eta_fine"] > np.median(lev["eta_fine"]), lev["b"])
    _DONE.add((method, norm))
