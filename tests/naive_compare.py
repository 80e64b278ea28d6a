"""Obviously-correct slow twins for the comparisons: loops over sites and segments."""

from __future__ import annotations

from collections import deque

import numpy as np


def rasterise(base, L):
    """Sites whose centre is strictly inside the base (shapely's predicate, one call)."""
    x = (np.arange(L) + 0.5) / L
    X, Y = np.meshgrid(x, x, indexing="ij")
    return base.contains(np.stack([X, Y], axis=-1))


def taxicab_to_sink(mask):
    """Breadth-first taxicab distance (in sites) from every site to the nearest off-base site.

    The array is padded by a ring of sinks (the lattice outside the array is off the base).
    """
    m = np.pad(np.asarray(mask, bool), 1)
    L, M = m.shape
    dist = np.where(m, -1, 0).astype(np.int64)
    q = deque((i, j) for i in range(L) for j in range(M) if not m[i, j])
    while q:
        i, j = q.popleft()
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            a, b = i + di, j + dj
            if 0 <= a < L and 0 <= b < M and dist[a, b] < 0:
                dist[a, b] = dist[i, j] + 1
                q.append((a, b))
    return dist[1:-1, 1:-1]


def full_pile(mask, z_c):
    return (z_c * taxicab_to_sink(mask)).astype(np.int32) * mask


def _seg_l1(p, a, b):
    # |a + t(b-a) - p|_1 is convex piecewise linear in t: its minimum is at t = 0, 1 or a kink.
    d = b - a
    ts = [0.0, 1.0]
    for k in (0, 1):
        if d[k] != 0:
            t = (p[k] - a[k]) / d[k]
            if 0 < t < 1:
                ts.append(t)
    return min(float(np.abs(a + t * d - p).sum()) for t in ts)


def _seg_l2(p, a, b):
    d = b - a
    t = float(np.clip(np.dot(p - a, d) / np.dot(d, d), 0, 1))
    return float(np.hypot(*(a + t * d - p)))


def distance(base, points, norm):
    f = _seg_l1 if norm == "l1" else _seg_l2
    pts = np.asarray(points, float).reshape(-1, 2)
    segs = base.segments
    out = np.array([min(f(p, s[0], s[1]) for s in segs) for p in pts])
    return out.reshape(np.asarray(points).shape[:-1])


def ridge_sites(h, mask):
    """Strong crests (axis/diagonal maxima, axis two-site tops), then weak ones where no strong
    site is adjacent (knight-move maxima, diagonal two-site tops); by loops, no pruning."""
    L, M = h.shape

    def H(i, j):
        return int(h[i, j]) if 0 <= i < L and 0 <= j < M and mask[i, j] else 0

    strong = np.zeros((L, M), bool)
    weak = np.zeros((L, M), bool)
    for i in range(L):
        for j in range(M):
            if not mask[i, j]:
                continue
            c = H(i, j)
            for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
                lo, hi = H(i - di, j - dj), H(i + di, j + dj)
                if lo < c > hi:
                    strong[i, j] = True
                if di * dj == 0 and lo < c == hi > H(i + 2 * di, j + 2 * dj):
                    strong[i, j] = True
                    if 0 <= i + di < L and 0 <= j + dj < M:
                        strong[i + di, j + dj] = True
                if di * dj != 0 and (lo < c == hi > H(i + 2 * di, j + 2 * dj) or hi < c == lo > H(i - 2 * di, j - 2 * dj)):
                    weak[i, j] = True
            for di, dj in ((2, 1), (1, 2), (2, -1), (1, -2)):
                if H(i - di, j - dj) < c > H(i + di, j + dj):
                    weak[i, j] = True
    strong &= mask
    out = strong.copy()
    for i in range(L):
        for j in range(M):
            if weak[i, j] and not strong[max(0, i - 1):i + 2, max(0, j - 1):j + 2].any():
                out[i, j] = True
    return out
