"""numba kernels of the P1 geometry: hat-function gradients, areas, element gradients of nodal values.

ndarrays and scalars in, no validation; the wrapper is ``continuum.p1.P1Mesh``.
"""

import numpy as np

from meshes._jit import njit


@njit
def p1_geometry(p, tri):
    """Hat-function gradients ``(n_elements, 3, 2)``, areas, and the first degenerate element.

    The arithmetic of :meth:`continuum.p1.P1Mesh.from_mesh`'s former numpy expressions, in one
    pass (they built a dozen (n_elements,) temporaries and three stacks: 0.12 s at 5e5
    elements). Element e is degenerate when ``|det| <= 1e-13 max(|d1|, |d2|)^2``; -1 if none.
    """
    ne = tri.shape[1]
    grads = np.empty((ne, 3, 2))
    areas = np.empty(ne)
    bad = -1
    for e in range(ne):
        a, b, c = tri[0, e], tri[1, e], tri[2, e]
        d1x, d1y = p[0, b] - p[0, a], p[1, b] - p[1, a]
        d2x, d2y = p[0, c] - p[0, a], p[1, c] - p[1, a]
        det = d1x * d2y - d1y * d2x
        scale = max(np.hypot(d1x, d1y), np.hypot(d2x, d2y)) ** 2
        if bad < 0 and abs(det) <= 1e-13 * scale:
            bad = e
        g1x, g1y = d2y / det, -d2x / det
        g2x, g2y = -d1y / det, d1x / det
        grads[e, 0, 0] = -(g1x + g2x)
        grads[e, 0, 1] = -(g1y + g2y)
        grads[e, 1, 0] = g1x
        grads[e, 1, 1] = g1y
        grads[e, 2, 0] = g2x
        grads[e, 2, 1] = g2y
        areas[e] = abs(det) / 2
    return grads, areas, bad


@njit
def p1_gradients(h, tri, grads):
    """Gradient ``(n_elements, 2)`` of the P1 function with nodal values ``h``: hats' gradients weighted.

    Summed in local order 0, 1, 2, as ``einsum("re,erc->ec")`` did (bit-identical on the
    tolerance loop's meshes, without its (3, n_elements) gather).
    """
    ne = tri.shape[1]
    out = np.empty((ne, 2))
    for e in range(ne):
        a, b, c = h[tri[0, e]], h[tri[1, e]], h[tri[2, e]]
        for d in range(2):
            out[e, d] = a * grads[e, 0, d] + b * grads[e, 1, d] + c * grads[e, 2, d]
    return out
