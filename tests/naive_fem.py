"""Slow, obviously correct twins of the finite-element kernels (``continuum/_fem_kernels.py``)."""

import numpy as np


def edge_min(hj, hl, v, e, norm):
    """min over s in [0, 1] of (1-s) hj + s hl + |v + s e| by golden-section search.

    The function is convex (kinks included for l1), so the bracket always keeps the minimum;
    100 steps shrink it to 0.618**100 ~ 1e-21.
    """
    def f(s):
        w = np.asarray(v) + s * np.asarray(e)
        return (1 - s) * hj + s * hl + (np.hypot(*w) if norm == "l2" else abs(w[0]) + abs(w[1]))

    a, b = 0.0, 1.0
    g = (np.sqrt(5) - 1) / 2
    for _ in range(100):
        c, d = b - g * (b - a), a + g * (b - a)
        if f(c) <= f(d):
            b = d
        else:
            a = c
    return min(f(0.0), f(1.0), f(0.5 * (a + b)))


def hopf_lax_jacobi(p, tri, boundary, norm, iters=10_000):
    """Jacobi iteration of the Hopf-Lax update from a large constant, every element visited per node."""
    n = p.shape[1]
    h = np.where(boundary, 0.0, 10.0)
    for _ in range(iters):
        new = h.copy()
        for i in np.flatnonzero(~boundary):
            best = h[i]
            for e in np.flatnonzero((tri == i).any(axis=0)):
                m = int(np.flatnonzero(tri[:, e] == i)[0])
                j, k = tri[(m + 1) % 3, e], tri[(m + 2) % 3, e]
                best = min(best, edge_min(h[j], h[k], p[:, j] - p[:, i], p[:, k] - p[:, j], norm))
            new[i] = best
        if np.array_equal(new, h):
            break
        h = new
    return h


def l1_distance_to_segments(segments, points):
    """l1 distance from points (n, 2) to the union of segments (m, 2, 2), by candidate parameters.

    Along a segment the l1 distance is convex piecewise linear in the parameter, so its
    minimum sits at an end or where one coordinate difference vanishes.
    """
    pts = np.asarray(points, dtype=float)
    best = np.full(len(pts), np.inf)
    for a, b in np.asarray(segments, dtype=float):
        e = b - a
        cands = [np.zeros(len(pts)), np.ones(len(pts))]
        for c in range(2):
            if e[c] != 0:
                cands.append(np.clip((pts[:, c] - a[c]) / e[c], 0, 1))
        for s in cands:
            best = np.minimum(best, np.abs(pts - (a + s[:, None] * e)).sum(axis=1))
    return best


def l2_distance_to_boundary(base, points):
    """Euclidean distance to the boundary rings through shapely."""
    import shapely

    poly = base.to_shapely()
    return shapely.distance(poly.boundary, shapely.points(np.asarray(points, dtype=float)))
