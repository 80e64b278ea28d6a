r"""Adaptive refinement where the pile needs it: ridges (gradient jumps) and reflex corners (cones).

A P1 pile is exact on elements where :math:`k\,d` is linear, i.e. away from the ridges and from
the cones around reflex corners; the error sits where the element gradients jump. The indicator
of element T is the largest jump across its edges, scaled by the edge length,

.. math::

    \eta_T = \max_{E \subset T,\ E = T \cap T'} |E|\,\big|\nabla h|_T - \nabla h|_{T'}\big|,

an estimate of the L-infinity interpolation error of a kink. Elements with
:math:`\eta_T \ge \theta \max \eta` are refined (scikit-fem's red-green-blue refinement of
marked elements, which keeps the mesh conforming), and the pile is solved again.

The marking fraction is small (default 0.05) on purpose: besides the O(h) kinks at ridges, the
schemes' error accumulates along the rays of the cones around reflex corners, where
:math:`\eta_T \sim h_T^2 / r` is much smaller than at a ridge but summed over many elements.
"""

from __future__ import annotations

import numpy as np

from meshes.coerce import as_base
from meshes.errors import InputError

__all__ = ["adapt", "adaptive_vs_uniform", "jump_indicator"]


def jump_indicator(sol) -> np.ndarray:
    """:math:`\\eta_T` for every element of ``sol.mesh``, shape (n_elements,)."""
    mesh = sol.mesh
    f2t = np.asarray(mesh.f2t)
    inner = np.flatnonzero(f2t[1] >= 0)
    t1, t2 = f2t[0, inner], f2t[1, inner]
    p = mesh.p
    length = np.hypot(*(p[:, mesh.facets[0, inner]] - p[:, mesh.facets[1, inner]]))
    jump = length * np.hypot(*(sol.grad[t1] - sol.grad[t2]).T)
    eta = np.zeros(mesh.t.shape[1])
    np.maximum.at(eta, t1, jump)
    np.maximum.at(eta, t2, jump)
    return eta


def adapt(sol, steps: int = 3, theta: float = 0.05, max_elements: int = 2_000_000) -> list:
    """Refine and re-solve ``steps`` times; returns the solutions, ``sol`` first.

    Parameters
    ----------
    sol : FemSolution
        The solve on the initial mesh; its norm, k and method are kept.
    steps : int
    theta : float
        Maximum marking fraction in (0, 1]: refine where :math:`\\eta_T \\ge \\theta \\max \\eta`.
    max_elements : int
        Stop (InputError) rather than build a larger mesh.
    """
    from continuum.solve import solve

    if not 0 < theta <= 1:
        raise InputError(f"marking fraction theta must be in (0, 1], got {theta}")
    if steps < 0:
        raise InputError(f"adaptive steps must be >= 0, got {steps}")
    out = [sol]
    for _ in range(steps):
        eta = jump_indicator(out[-1])
        marked = np.flatnonzero(eta >= theta * eta.max())
        mesh = out[-1].mesh.refined(marked)
        if mesh.t.shape[1] > max_elements:
            raise InputError(f"adaptive refinement would exceed {max_elements:,} elements")
        out.append(solve(mesh, sol.norm, sol.k, sol.method))
    return out


def adaptive_vs_uniform(base, norm: str = "l2", h0: float = 0.1, steps: int = 6, uniform_levels: int = 4,
                        method: str = "hopf-lax", theta: float = 0.05, mesher=None) -> dict:
    """Error against element count for adaptive and uniform refinement of the same initial mesh.

    Returns ``{"uniform": [(elements, linf), ...], "adaptive": [...], "ratio": r}``, where ``r``
    is the number of elements uniform refinement needs for the adaptive run's final L-infinity
    error (interpolated on the uniform run's log-log line) divided by the adaptive count.
    """
    base = as_base(base)
    from continuum.convergence import fit_order
    from continuum.fem_error import fem_errors
    from continuum.solve import solve

    if mesher is None:
        import meshes

        mesher = meshes.mesh
    m0 = mesher(base, h0)
    uni, mesh = [], m0
    for level in range(uniform_levels):
        s = solve(mesh, norm, 1.0, method)
        uni.append((int(mesh.t.shape[1]), fem_errors(s, base)["linf"]))
        mesh = mesh.refined()
    sols = adapt(solve(m0, norm, 1.0, method), steps=steps, theta=theta)
    ada = [(int(s.mesh.t.shape[1]), fem_errors(s, base)["linf"]) for s in sols]
    slope, const = fit_order(*np.array(uni, dtype=float).T)
    needed = float((ada[-1][1] / const) ** (1 / slope))
    return {"uniform": uni, "adaptive": ada, "ratio": needed / ada[-1][0], "uniform_slope": float(slope)}
