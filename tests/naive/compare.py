"""Slow, obviously correct twin of ``compare.ridge_sites``: crests of an integer height field by loops."""

from __future__ import annotations

import numpy as np


def ridge_sites(h, mask):
    """Twin of ``compare.ridge_sites(h, mask, min_size=1)`` (no pruning of small pieces).

    Strong crests (axis/diagonal maxima, axis two-site tops), then weak ones where no strong
    site is adjacent (knight-move maxima, diagonal two-site tops); by loops.
    """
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
