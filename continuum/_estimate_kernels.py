"""numba kernel of the two-level estimate: per-element differences and slope deficits, one pass.

ndarrays and scalars in, no validation; the wrapper is ``continuum.tolerance.two_level``.
"""

import numpy as np

from continuum._fem_kernels import NORM_L1
from meshes._jit import njit


@njit(inline="always")
def _deficit(p, a, b, c, ua, ub, uc, norm):
    """``(1 - |grad u|)_+`` of the P1 function with values ua, ub, uc at nodes a, b, c."""
    x0, y0 = p[0, a], p[1, a]
    x1, y1 = p[0, b] - x0, p[1, b] - y0
    x2, y2 = p[0, c] - x0, p[1, c] - y0
    det = x1 * y2 - x2 * y1
    gx = ((ub - ua) * y2 - (uc - ua) * y1) / det
    gy = (x1 * (uc - ua) - x2 * (ub - ua)) / det
    s = max(abs(gx), abs(gy)) if norm == NORM_L1 else np.sqrt(gx * gx + gy * gy)
    return 1.0 - s if s < 1.0 else 0.0


@njit
def two_level_estimate(p, pf, tri, edges, t2e, u, uf, norm):
    r"""Per element of the coarse mesh: ``delta``, ``rho``, ``rho_fine``.

    ``delta`` is the largest :math:`|u_M - u_F|` at the element's nodes, edge midpoints and
    centroid (node n + j of the fine mesh is the midpoint of edge j; the centroid lies in the
    middle child, whose nodes are the three midpoints); ``rho`` is
    :math:`\tfrac12 h_T (1 - |\nabla u_M|)_+` with :math:`h_T` the longest edge, ``rho_fine``
    :math:`\tfrac14 h_T` times the largest deficit of :math:`u_F` on the four children.
    """
    n = u.shape[0]
    ne = tri.shape[1]
    delta = np.empty(ne)
    rho = np.empty(ne)
    rho_f = np.empty(ne)
    for e in range(ne):
        a, b, c = tri[0, e], tri[1, e], tri[2, e]
        ja, jb, jc = t2e[0, e], t2e[1, e], t2e[2, e]  # edge r is opposite node r
        ma, mb, mc = n + ja, n + jb, n + jc
        ua, ub, uc = u[a], u[b], u[c]
        d = max(abs(ua - uf[a]), abs(ub - uf[b]), abs(uc - uf[c]))
        d = max(d, abs(0.5 * (ub + uc) - uf[ma]), abs(0.5 * (uc + ua) - uf[mb]), abs(0.5 * (ua + ub) - uf[mc]))
        delta[e] = max(d, abs((ua + ub + uc) - (uf[ma] + uf[mb] + uf[mc])) / 3.0)
        h = 0.0
        for j in (ja, jb, jc):
            dx = p[0, edges[0, j]] - p[0, edges[1, j]]
            dy = p[1, edges[0, j]] - p[1, edges[1, j]]
            h = max(h, np.sqrt(dx * dx + dy * dy))
        rho[e] = 0.5 * h * _deficit(p, a, b, c, ua, ub, uc, norm)
        # The children of bisection.uniform: (a, mc, mb), (b, ma, mc), (c, mb, ma), (ma, mb, mc).
        f = max(_deficit(pf, a, mc, mb, uf[a], uf[mc], uf[mb], norm),
                _deficit(pf, b, ma, mc, uf[b], uf[ma], uf[mc], norm),
                _deficit(pf, c, mb, ma, uf[c], uf[mb], uf[ma], norm),
                _deficit(pf, ma, mb, mc, uf[ma], uf[mb], uf[mc], norm))
        rho_f[e] = 0.25 * h * f
    return delta, rho, rho_f
