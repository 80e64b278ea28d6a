"""Slow, obviously correct twins of ``continuum``: the exact boundary distance and the Hopf-Lax scheme.

Loops over points, segments, nodes and elements; nothing here imports ``continuum``.
"""

from __future__ import annotations

import math

import numpy as np


def seg_dist(p, a, b, norm):
    """Twin of ``continuum._kernels.seg_dist``: the distance from point p to segment [a, b].

    l2 by the clamped projection; l1 and linf over the breakpoint candidates written out
    long-hand (no shared code with the kernels).
    """
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))
    u = b - a
    if norm == "l2":
        L2 = float(u @ u)
        t = 0.0 if L2 == 0 else min(1.0, max(0.0, float((p - a) @ u) / L2))
        return math.dist(p, a + t * u)
    # l1 and linf: the norm of a + t u - p is convex piecewise linear in t, so its minimum is
    # at a breakpoint; enumerate every t where a component vanishes or two components have
    # equal magnitude, and the endpoints.
    w = a - p
    cands = [0.0, 1.0]
    for i in range(2):
        if u[i] != 0:
            cands.append(-w[i] / u[i])
    for sgn in (1.0, -1.0):
        den = u[0] - sgn * u[1]
        if den != 0:
            cands.append((sgn * w[1] - w[0]) / den)
    ord_ = 1 if norm == "l1" else np.inf
    return min(float(np.linalg.norm(w + t * u, ord=ord_)) for t in cands if 0.0 <= t <= 1.0)


def exact_distance(base, points, norm="l2"):
    """Twin of ``continuum.exact_distance``: the minimum over every segment of ``seg_dist``, point
    by point; shape ``points.shape[:-1]``."""
    pts = np.asarray(points, dtype=float)
    flat = pts.reshape(-1, 2)
    segs = base.segments
    out = np.array([min(seg_dist(p, s[0], s[1], norm) for s in segs) for p in flat])
    return out.reshape(pts.shape[:-1])


def edge_min(hj, hl, v, e, norm):
    """Twin of ``continuum._fem_kernels.edge_min``: min over s in [0, 1] of (1-s) hj + s hl + |v + s e| by golden-section search.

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


def hopf_lax(p, tri, boundary, norm, iters=10_000):
    """Twin of ``continuum.hopf_lax.hopf_lax`` (k = 1): Jacobi iteration of the Hopf-Lax update
    from a large constant, every element around a node visited by a search of ``tri``."""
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


def two_level_estimate(p, t, edges, u, uf, norm):
    """Twin of ``continuum._estimate_kernels.two_level_estimate``, by loops and point evaluation.

    The fine mesh is rebuilt here (node n + j the midpoint of edge j, children by corner);
    differences are taken at the element's nodes, edge midpoints and centroid, the fine value
    at the centroid by evaluating u_F on the middle child.
    """
    n, ne = len(u), t.shape[1]
    index = {frozenset(map(int, edges[:, j])): n + j for j in range(edges.shape[1])}

    def deficit(xy, vals):
        a = np.array([xy[1] - xy[0], xy[2] - xy[0]])
        g = np.linalg.solve(a, np.array([vals[1] - vals[0], vals[2] - vals[0]]))
        s = np.abs(g).max() if norm == "l1" else math.hypot(*g)
        return max(0.0, 1.0 - s)

    delta, rho, rho_f = np.empty(ne), np.empty(ne), np.empty(ne)
    for e in range(ne):
        v = [int(i) for i in t[:, e]]
        mids = [index[frozenset((v[(r + 1) % 3], v[(r + 2) % 3]))] for r in range(3)]  # opposite node r
        d = [abs(u[i] - uf[i]) for i in v]
        d += [abs(0.5 * (u[v[(r + 1) % 3]] + u[v[(r + 2) % 3]]) - uf[mids[r]]) for r in range(3)]
        d.append(abs(sum(u[i] for i in v) / 3 - sum(uf[i] for i in mids) / 3))
        delta[e] = max(d)
        xy = p[:, v].T
        h = max(math.dist(xy[r], xy[(r + 1) % 3]) for r in range(3))
        rho[e] = 0.5 * h * deficit(xy, [u[i] for i in v])
        mxy = [0.5 * (xy[(r + 1) % 3] + xy[(r + 2) % 3]) for r in range(3)]
        kids = [[xy[r], mxy[(r + 2) % 3], mxy[(r + 1) % 3]] for r in range(3)] + [mxy]
        kvals = [[uf[v[r]], uf[mids[(r + 2) % 3]], uf[mids[(r + 1) % 3]]] for r in range(3)]
        kvals.append([uf[i] for i in mids])
        rho_f[e] = 0.25 * h * max(deficit(np.array(k), kv) for k, kv in zip(kids, kvals))
    return delta, rho, rho_f


def nearest_distance(points, sources, norm):
    """Twin of ``continuum._fem_kernels.nearest_distance``: every point against every source."""
    out = []
    for x, y in np.asarray(points, dtype=float).T:
        d = [abs(x - a) + abs(y - b) if norm == "l1" else math.sqrt((x - a) ** 2 + (y - b) ** 2)
             for a, b in np.asarray(sources, dtype=float).reshape(-1, 2)]
        out.append(min(d, default=math.inf))
    return np.array(out)


def node_pairs(tri, n_nodes):
    """Twin of ``continuum._fem_kernels.node_pair_csr``: per node, the other two nodes of each
    of its elements in cyclic order, elements in increasing order."""
    tri = np.asarray(tri)
    out = [[] for _ in range(n_nodes)]
    for e in range(tri.shape[1]):
        for m in range(3):
            out[tri[m, e]].append((int(tri[(m + 1) % 3, e]), int(tri[(m + 2) % 3, e])))
    return out


def sorted_finite(h):
    """Twin of ``continuum._queue_kernels.sorted_finite``: finite entries by value, ties by index."""
    return np.array(sorted((v, i) for i, v in enumerate(np.asarray(h, dtype=float)) if v < math.inf),
                    dtype=float).reshape(-1, 2)[:, 1].astype(np.int64)


def p1_geometry(p, tri):
    """Twin of ``continuum._p1_kernels.p1_geometry``: per element, the inverse Jacobian's rows."""
    p, tri = np.asarray(p, dtype=float), np.asarray(tri)
    grads, areas, bad = np.empty((tri.shape[1], 3, 2)), np.empty(tri.shape[1]), -1
    for e in range(tri.shape[1]):
        x0, x1, x2 = (p[:, tri[r, e]] for r in range(3))
        d1, d2 = x1 - x0, x2 - x0
        det = d1[0] * d2[1] - d1[1] * d2[0]
        if bad < 0 and abs(det) <= 1e-13 * max(math.hypot(*d1), math.hypot(*d2)) ** 2:
            bad = e
        g1 = np.array([d2[1], -d2[0]]) / det
        g2 = np.array([-d1[1], d1[0]]) / det
        grads[e] = [-(g1 + g2), g1, g2]
        areas[e] = abs(det) / 2
    return grads, areas, bad


def p1_gradients(h, tri, grads):
    """Twin of ``continuum._p1_kernels.p1_gradients``: per element, the sum over its three hats."""
    return np.array([sum(h[tri[r, e]] * grads[e, r] for r in range(3)) for e in range(tri.shape[1])]).reshape(-1, 2)


def on_segment(x, seg, snap):
    """Twin of ``continuum.l1_kinks._on_segments`` for one point and one segment: within
    ``snap`` (max norm) of its nearest point."""
    a, b = np.asarray(seg, dtype=float)
    s = min(max(float((x - a) @ (b - a)) / float((b - a) @ (b - a)), 0.0), 1.0)
    return float(np.abs(a + s * (b - a) - x).max()) <= snap


def cluster_1d(vals, radius, n_given):
    """Twin of ``continuum.kink_lines._cluster_1d``: chains of sorted values with gaps <= radius;
    each value becomes its chain's smallest given value (index < n_given), else the chain's mean."""
    vals = [float(v) for v in vals]
    order = sorted(range(len(vals)), key=lambda i: (vals[i], i))
    chains, cur = [], [order[0]]
    for a, b in zip(order[:-1], order[1:]):
        if vals[b] - vals[a] > radius:
            chains.append(cur)
            cur = []
        cur.append(b)
    chains.append(cur)
    out = [0.0] * len(vals)
    for ch in chains:
        given = sorted((i for i in ch if i < n_given), key=lambda i: (vals[i], i))
        rep = vals[given[0]] if given else math.fsum(vals[i] for i in ch) / len(ch)
        for i in ch:
            out[i] = rep
    return np.array(out)


def merge_close_junctions(g, p, heights, spur_length):
    """Twin of ``continuum.junction_merge.merge_close_junctions``: after every merge, walk the whole
    graph again from its first junction (``g.nodes`` order, then ``g.neighbors`` order) and
    contract the first junction-to-junction chain shorter than ``spur_length`` into its highest
    node. Quadratic in the number of junctions. Returns the merged chains, in merge order."""

    def chains():
        for j in [n for n in g.nodes if g.degree(n) >= 3]:
            for nb in g.neighbors(j):
                path, prev, cur = [j], j, nb
                while g.degree(cur) == 2:
                    path.append(cur)
                    prev, cur = cur, next(m for m in g.neighbors(cur) if m != prev)
                path.append(cur)
                if g.degree(cur) >= 3:
                    yield path

    merged = []
    while True:
        chain = next((c for c in chains() if c[-1] != c[0] and sum(
            g.edges[u, v]["length"] for u, v in zip(c[:-1], c[1:])) < spur_length), None)
        if chain is None:
            return merged
        merged.append(chain)
        keep = max(chain, key=lambda n: heights[n])
        for drop in chain:
            if drop == keep:
                continue
            for nb in list(g.neighbors(drop)):
                if nb != keep and nb not in chain and not g.has_edge(keep, nb):
                    length = float(np.hypot(*(p[:, keep] - p[:, nb])))
                    g.add_edge(keep, nb, turn=g.edges[drop, nb]["turn"], length=length)
            g.remove_node(drop)
