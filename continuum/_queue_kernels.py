"""numba kernels of the priority queues of the Hopf-Lax ordered pass and correction.

ndarrays and scalars in, no validation; the callers are ``continuum/_fem_kernels.py``. A binary
heap with lazy deletion (a node is pushed again when it drops; stale entries are skipped on
popping), and a stable linear sort of the starting heights, which are merged in without
entering the heap.
"""

import numpy as np

from meshes._jit import njit


@njit
def heap_push(hv, hi, size, v, i):
    """Push ``(v, i)`` onto the binary min-heap ``hv`` (values), ``hi`` (nodes) of ``size``; the new size."""
    k = size
    hv[k] = v
    hi[k] = i
    while k > 0:
        parent = (k - 1) // 2
        if hv[parent] <= hv[k]:
            break
        hv[parent], hv[k] = hv[k], hv[parent]
        hi[parent], hi[k] = hi[k], hi[parent]
        k = parent
    return size + 1


@njit
def heap_pop(hv, hi, size):
    """Pop the least ``(v, i)``; returns ``v, i`` and the new size."""
    v, i = hv[0], hi[0]
    size -= 1
    hv[0], hi[0] = hv[size], hi[size]
    k = 0
    while True:
        c = 2 * k + 1
        if c >= size:
            break
        if c + 1 < size and hv[c + 1] < hv[c]:
            c += 1
        if hv[k] <= hv[c]:
            break
        hv[k], hv[c] = hv[c], hv[k]
        hi[k], hi[c] = hi[c], hi[k]
        k = c
    return v, i, size


@njit
def sorted_finite(h):
    """Indices of the finite entries of ``h`` (non-negative), by increasing value, ties by index.

    A stable bucket sort: about one bucket per entry, by ``floor(h / max * n)``, which is
    monotone in h; each bucket is sorted by insertion (a merge sort if it is large). Linear for
    the smooth distributions of heights, where numba's quicksort argsort cost n log n (a sixth
    of the ordered pass).
    """
    n = h.shape[0]
    m = 0
    top = 0.0
    for i in range(n):
        if h[i] < np.inf:
            m += 1
            if h[i] > top:
                top = h[i]
    nb = max(m, 1)
    scale = nb / top if top > 0.0 else 0.0
    key = np.empty(n, dtype=np.int64)
    start = np.zeros(nb + 1, dtype=np.int64)
    for i in range(n):
        if h[i] < np.inf:
            key[i] = min(int(h[i] * scale), nb - 1)
            start[key[i] + 1] += 1
    for b in range(nb):
        start[b + 1] += start[b]
    fill = start[:-1].copy()
    out = np.empty(m, dtype=np.int64)
    for i in range(n):
        if h[i] < np.inf:
            out[fill[key[i]]] = i
            fill[key[i]] += 1
    for b in range(nb):
        lo, hi = start[b], start[b + 1]
        if hi - lo > 64:
            seg = out[lo:hi].copy()
            vals = np.empty(hi - lo)
            for q in range(hi - lo):
                vals[q] = h[seg[q]]
            out[lo:hi] = seg[np.argsort(vals, kind="mergesort")]
            continue
        for q in range(lo + 1, hi):
            i = out[q]
            v = h[i]
            r = q - 1
            while r >= lo and h[out[r]] > v:
                out[r + 1] = out[r]
                r -= 1
            out[r + 1] = i
    return out
