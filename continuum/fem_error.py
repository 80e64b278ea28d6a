r"""Errors of a FEM pile against the exact pile :math:`k\,d(x, \partial\Omega)`.

The project's two L-infinity errors, defined here once and used under these names by
``continuum solve``, ``continuum convergence``, the sweeps and ``compare``:

* ``linf``: the maximum of :math:`|h_h - k d|` over nodes, edge midpoints and centroids (the
  P1 function between nodes counts, which is where a ridge cutting an element is missed);
* ``linf_nodes``: the same maximum over the nodes only (what a nodal solver controls; on the
  square at h = 0.1 it is 0.0047 where ``linf`` is 0.034, and its fitted order differs);
* ``l2``: :math:`\big(\int_\Omega (h_h - k d)^2\big)^{1/2}` by a degree-4 quadrature on every
  element;
* ``ridge_hausdorff``: symmetric Hausdorff distance between the FEM ridges and the stretches
  of the exact ridges whose gradient turn exceeds the same angle threshold.
"""

from __future__ import annotations

import weakref

import numpy as np

__all__ = ["fem_errors", "ridge_hausdorff", "slope_summary"]

#: The high quantile of the element slopes reported beside their maximum.
SLOPE_QUANTILE = 0.99


def fem_errors(sol, base, reference=None) -> dict:
    """``linf``, ``linf_nodes`` and ``l2`` errors of ``sol`` (a FemSolution) against ``k * reference(base, pts, norm)``.

    ``reference`` defaults to :func:`continuum.exact_distance`; see the module docstring for the
    definitions.
    """
    import skfem

    if reference is None:
        from continuum.exact_distance import exact_distance as reference
    mesh, h, k = sol.mesh, sol.h, sol.k
    p, t, f = mesh.p, mesh.t, mesh.facets
    pts = np.concatenate([p, 0.5 * (p[:, f[0]] + p[:, f[1]]), p[:, t].mean(axis=1)], axis=1)
    vals = np.concatenate([h, 0.5 * (h[f[0]] + h[f[1]]), h[t].mean(axis=0)])
    err = np.abs(vals - k * reference(base, pts.T, sol.norm))
    linf, linf_nodes = float(err.max()), float(err[: p.shape[1]].max())
    basis = skfem.Basis(mesh, skfem.ElementTriP1(), intorder=4)
    x = basis.mapping.F(basis.X)  # (2, ne, nq)
    hq = np.asarray(basis.interpolate(h))
    dq = k * reference(base, x.reshape(2, -1).T, sol.norm).reshape(hq.shape)
    l2 = float(np.sqrt(np.sum((hq - dq) ** 2 * basis.dx)))
    return {"linf": linf, "linf_nodes": linf_nodes, "l2": l2}


def slope_summary(sol) -> dict:
    r"""``max_slope_over_k`` and ``p99_slope_over_k``: the largest and the 99th-percentile element slope over k.

    The exact pile has :math:`\|\nabla h\| = k` almost everywhere, but a P1 pile's gradient is
    constant per element, and an element that a ridge (or a kink) cuts interpolates both
    slopes: its gradient can be longer than k. Those elements line the ridges, and their share
    shrinks like h: on the L-shape (hopf-lax, l2, ``sandpile continuum solve lshape --h H``) the
    maximum is 1.17 at h = 0.1 and at h = 0.025, while the 99th percentile falls from 1.08 to
    1.03. So the maximum over k measures the ridge elements; it is not a violated bound.
    """
    s = np.asarray(sol.slope(), dtype=float) / sol.k
    return {"max_slope_over_k": float(s.max()), "p99_slope_over_k": float(np.quantile(s, SLOPE_QUANTILE))}


# The exact ridges of one base per (norm, step, angle): the methods of a convergence level share
# its h, the l1 network does not depend on h, and none depends on the FEM solution (kept as
# long as the base).
_EXACT: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _exact_ridges(base, norm, step, angle):
    from continuum.exact_ridges import exact_ridges

    memo = _EXACT.setdefault(base, {})
    # max_step samples curved (l2) ridges only: l1 ridges are straight, one network for every h.
    key = (norm, float(step) if norm == "l2" else None, float(angle))
    if key not in memo:
        memo[key] = exact_ridges(base, norm, max_step=step, min_angle=np.radians(angle))
    return memo[key]


def ridge_hausdorff(ridges, base, norm: str, angle: float, step: float) -> float:
    """Hausdorff distance between FEM ridges and ``continuum.exact_ridges`` turning by > ``angle`` degrees."""
    from continuum.polylines import hausdorff, strong_parts

    exact = _exact_ridges(base, norm, step, angle)
    # Keep only the stretches that turn by more than the threshold: a ridge kept by
    # min_angle may fade out (e.g. the parabola ending at a reflex corner, where d is C1),
    # and the FEM detector cannot see that part either.
    pieces = strong_parts(exact, np.radians(angle), inclusive=False)
    return hausdorff([r.points for r in ridges.ridges], pieces, step)
