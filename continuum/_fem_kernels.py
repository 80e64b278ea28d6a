"""numba kernels of the finite-element routes: ndarrays and scalars in, no validation.

The public wrapper lives in ``continuum/hopf_lax.py``.
"""

import numpy as np

from meshes._jit import njit

#: Norm codes shared with the wrappers: the bound on the gradient is Euclidean (``l2``) or
#: ``max(|h_x|, |h_y|)`` (``l1``); the metric in which lengths are measured is its dual
#: (Euclidean, resp. the l1 length ``|dx| + |dy|``).
NORM_L2 = 0
NORM_L1 = 1


@njit
def edge_min(hj, hl, vx, vy, ex, ey, norm):
    r"""Hopf-Lax update of a node from one element: :math:`\min_{s \in [0,1]} (1-s) h_j + s h_l + \|v + s e\|`.

    ``v`` is node j minus node i, ``e`` node l minus node j; the length is Euclidean for
    ``NORM_L2`` and ``|x| + |y|`` for ``NORM_L1``. Convex in s, so the clamped stationary
    point (l2) or the best breakpoint (l1, piecewise linear) is the minimum.
    """
    delta = hl - hj
    if norm == NORM_L2:
        e2 = ex * ex + ey * ey
        e_len = np.sqrt(e2)
        a = np.hypot(vx, vy) + hj
        b = np.hypot(vx + ex, vy + ey) + hl
        best = a if a < b else b
        if abs(delta) < e_len:
            # Foot of the perpendicular from node i at s_p, distance rho; the optimum leaves
            # the edge line at the angle whose cosine is -delta / |e| (Snell for a linear h).
            s_p = -(vx * ex + vy * ey) / e2
            rho = abs(vx * ey - vy * ex) / e_len
            s = s_p - delta * rho / (e_len * np.sqrt(e2 - delta * delta))
            if 0.0 < s < 1.0:
                c = hj + s * delta + np.hypot(vx + s * ex, vy + s * ey)
                if c < best:
                    best = c
        return best
    best = hj + abs(vx) + abs(vy)
    c = hl + abs(vx + ex) + abs(vy + ey)
    if c < best:
        best = c
    if ex != 0.0:
        s = -vx / ex
        if 0.0 < s < 1.0:
            c = hj + s * delta + abs(vy + s * ey)
            if c < best:
                best = c
    if ey != 0.0:
        s = -vy / ey
        if 0.0 < s < 1.0:
            c = hj + s * delta + abs(vx + s * ex)
            if c < best:
                best = c
    return best


@njit
def hopf_lax_sweeps(h, tri, p, n2e_ptr, n2e_elem, n2e_local, order, fixed, norm, tol, max_sweeps):
    """Gauss-Seidel ``h_i <- min(h_i, min_T edge_min(...))`` over ``order``, forwards then backwards.

    ``h`` must start as a supersolution (e.g. the edge-graph distance); the update is
    monotone, so ``h`` decreases to the scheme's solution. Stops when no node drops by more
    than ``tol`` in a sweep. Returns ``(sweeps, last_drop)``.
    """
    n_order = order.shape[0]
    last = np.inf
    for sweep in range(max_sweeps):
        last = 0.0
        for q in range(n_order):
            i = order[q] if sweep % 2 == 0 else order[n_order - 1 - q]
            if fixed[i]:
                continue
            new = h[i]
            xi = p[0, i]
            yi = p[1, i]
            for s in range(n2e_ptr[i], n2e_ptr[i + 1]):
                e = n2e_elem[s]
                m = n2e_local[s]
                j = tri[(m + 1) % 3, e]
                k = tri[(m + 2) % 3, e]
                v = edge_min(h[j], h[k], p[0, j] - xi, p[1, j] - yi,
                             p[0, k] - p[0, j], p[1, k] - p[1, j], norm)
                if v < new:
                    new = v
            if h[i] - new > last:
                last = h[i] - new
            h[i] = new
        if last <= tol:
            return sweep + 1, last
    return max_sweeps, last
