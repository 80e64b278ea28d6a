"""Numba kernels of the lattice area: arrays and scalars in, no validation, no Python objects.

The public wrappers (``lattice.raster``, ``lattice.full``, ``lattice.automaton``) validate,
pad, allocate and call these. Grids are padded by one sink ring and addressed by flat index
``k = (i + 1) * W + (j + 1)`` with ``W = L + 2`` (``i`` the x index, ``j`` the y index).
"""

import numpy as np

from meshes._jit import njit

# ---------------------------------------------------------------------------- rasterisation


@njit
def raster_rows_int(ax, ay, bx, by, L, D, out, edge):
    """Exact scanline rasterisation of integer segments (already scaled by ``2L``).

    Site (i, j) has scaled centre ``((2i+1)D, (2j+1)D)``. ``out[i, j]`` gets 1 when the centre
    is strictly inside (crossing parity, half-open rule), ``edge[i, j]`` 1 when it lies on a
    segment. All arithmetic is int64 and exact while scaled coordinates stay below 2**30.
    """
    m = ax.shape[0]
    par = np.zeros(L + 1, np.uint8)
    for j in range(L):
        Y = (2 * j + 1) * D
        par[:] = 0
        for s in range(m):
            x0, y0, x1, y1 = ax[s], ay[s], bx[s], by[s]
            lo = min(y0, y1)
            hi = max(y0, y1)
            if Y < lo or Y > hi:
                continue
            if y0 == y1:
                # Horizontal segment on the row: every centre on it is a boundary point.
                a = min(x0, x1)
                b = max(x0, x1)
                for i in range(L):
                    X = (2 * i + 1) * D
                    if a <= X <= b:
                        edge[i, j] = 1
                continue
            dy = y1 - y0
            num = x0 * dy + (Y - y0) * (x1 - x0)  # crossing x = num / dy
            den = dy
            if den < 0:
                num = -num
                den = -den
            dd = D * den
            if num % dd == 0:
                q = num // dd
                if q % 2 == 1 and 0 <= (q - 1) // 2 < L:
                    edge[(q - 1) // 2, j] = 1
            if (y0 > Y) != (y1 > Y):
                # Columns with (2i+1) D den < num are left of the crossing: i < ceil(num/dd) // 2.
                q = -((-num) // dd)
                k = q // 2
                if k > L:
                    k = L
                if k > 0:
                    par[0] ^= 1
                    par[k] ^= 1
        acc = 0
        for i in range(L):
            acc ^= par[i]
            out[i, j] = acc


@njit
def raster_rows_float(ax, ay, bx, by, L, out, edge):
    """Float twin of :func:`raster_rows_int` for bases without an integer form (unit coordinates)."""
    m = ax.shape[0]
    par = np.zeros(L + 1, np.uint8)
    for j in range(L):
        Y = (j + 0.5) / L
        par[:] = 0
        for s in range(m):
            x0, y0, x1, y1 = ax[s], ay[s], bx[s], by[s]
            if Y < min(y0, y1) or Y > max(y0, y1):
                continue
            if y0 == y1:
                a = min(x0, x1)
                b = max(x0, x1)
                for i in range(L):
                    X = (i + 0.5) / L
                    if a <= X <= b:
                        edge[i, j] = 1
                continue
            xc = x0 + (Y - y0) * (x1 - x0) / (y1 - y0)
            t = xc * L - 0.5
            if t == np.floor(t) and 0 <= t < L:
                edge[int(t), j] = 1
            if (y0 > Y) != (y1 > Y):
                k = int(np.ceil(t)) if t > 0 else 0
                if k > L:
                    k = L
                if k > 0:
                    par[0] ^= 1
                    par[k] ^= 1
        acc = 0
        for i in range(L):
            acc ^= par[i]
            out[i, j] = acc


# ---------------------------------------------------------------------------- full pile


@njit
def chamfer(sink, a, b, out):
    """Two-pass chamfer distance to the nearest sink, orthogonal step ``a``, diagonal ``b``.

    ``sink`` is a padded (n, m) uint8 grid whose border ring is all sinks. With ``a <= b <= 2a``
    the two raster passes give the exact weighted 8-neighbour path length (a path to the nearest
    sink can always be chosen monotone within one octant); ``b = 2a`` is the 4-neighbour metric.
    """
    n, m = sink.shape
    big = np.int64(1) << 50
    for i in range(n):
        for j in range(m):
            out[i, j] = 0 if sink[i, j] else big
    for i in range(1, n - 1):
        for j in range(1, m - 1):
            v = out[i, j]
            if v == 0:
                continue
            v = min(v, out[i - 1, j] + a, out[i, j - 1] + a, out[i - 1, j - 1] + b, out[i - 1, j + 1] + b)
            out[i, j] = v
    for i in range(n - 2, 0, -1):
        for j in range(m - 2, 0, -1):
            v = out[i, j]
            if v == 0:
                continue
            v = min(v, out[i + 1, j] + a, out[i, j + 1] + a, out[i + 1, j + 1] + b, out[i + 1, j - 1] + b)
            out[i, j] = v
