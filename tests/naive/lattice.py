"""Slow, obviously correct twins of ``lattice``: ``rasterise``, ``full_pile``, ``perimeter_sinks``, ``run``.

Plain loops (or numpy over sites, one edge at a time) in exact integer arithmetic; nothing
here imports ``lattice``.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

ORDER = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]


def passable(mask, i, j, di, dj):
    """Whether the step ``(di, dj)`` from site ``(i, j)`` exists: always for an axis step; a
    diagonal step only when one of the two axis sites it passes, ``(i + di, j)`` or
    ``(i, j + dj)``, is a base site (no corner cutting: no step through a single point)."""
    if di == 0 or dj == 0:
        return True
    L, M = mask.shape
    return any(0 <= a < L and 0 <= b < M and bool(mask[a, b]) for a, b in ((i + di, j), (i, j + dj)))


def rasterise(base, L):
    """Twin of ``lattice.rasterise``: sites whose centre is strictly inside the base.

    Exact: scaled by ``2 L D`` (``D`` the integer form's denominator) the centre of site
    ``(i, j)`` is ``((2i+1) D, (2j+1) D)`` and a vertex ``(x, y) / D`` is ``(2L x, 2L y)``, all
    integers. Per edge, for every centre at once: on the edge (zero cross product within the
    edge's box) makes the site a sink; otherwise the crossing number of a ray towards -x
    decides (the edge straddles the centre's row and the crossing is left of it). Products
    of two coordinate differences stay below 2**62 in int64, else Python integers.
    """
    ig = base.integer
    D = int(ig.denominator)
    rings = [[(2 * L * int(x), 2 * L * int(y)) for x, y in r] for r in ig.rings]
    big = max([abs(v) for r in rings for p in r for v in p] + [(2 * L + 1) * D])
    dtype = np.int64 if big < 2**30 else object
    c = np.array([(2 * i + 1) * D for i in range(L)], dtype=dtype)
    px, py = np.meshgrid(c, c, indexing="ij")
    inside = np.zeros((L, L), bool)
    edge = np.zeros((L, L), bool)
    for r in rings:
        for k in range(len(r)):
            (ax, ay), (bx, by) = r[k], r[(k + 1) % len(r)]
            cross = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
            in_box = (min(ax, bx) <= px) & (px <= max(ax, bx)) & (min(ay, by) <= py) & (py <= max(ay, by))
            edge |= np.asarray((cross == 0) & in_box, bool)
            if ay == by:
                continue  # a horizontal edge never straddles a row
            straddles = (ay > py) != (by > py)
            # px < ax + (py - ay) (bx - ax) / (by - ay), multiplied through by (by - ay):
            left = (cross > 0) if by > ay else (cross < 0)
            inside ^= np.asarray(straddles & left, bool)
    return inside & ~edge


def full_pile(mask, z_c, neighbours=4):
    """Twin of ``lattice.full_pile``: Dijkstra from all sinks over the padded grid, with weights
    ``z_c`` (axis steps) and ``floor(z_c sqrt 2)`` (diagonal steps, ``neighbours=8``; only the
    :func:`passable` ones).

    ``full_pile(mask, 1)`` is the taxicab distance, in sites, from every site to the nearest sink.
    """
    L, M = mask.shape
    wd = math.isqrt(2 * z_c * z_c)
    steps = [(di, dj, z_c) for di, dj in ORDER[:4]]
    if neighbours == 8:
        steps += [(di, dj, wd) for di, dj in ORDER[4:]]
    dist = {}
    heap = []
    for i in range(-1, L + 1):
        for j in range(-1, M + 1):
            if not (0 <= i < L and 0 <= j < M) or not mask[i, j]:
                heap.append((0, i, j))
    heapq.heapify(heap)
    while heap:
        d, i, j = heapq.heappop(heap)
        if (i, j) in dist:
            continue
        dist[i, j] = d
        for di, dj, w in steps:
            a, b = i + di, j + dj
            if 0 <= a < L and 0 <= b < M and (a, b) not in dist and passable(mask, i, j, di, dj):
                heapq.heappush(heap, (d + w, a, b))
    out = np.zeros((L, M), np.int32)
    for i in range(L):
        for j in range(M):
            out[i, j] = dist[i, j]
    return out


def perimeter_sinks(mask, neighbours):
    """Twin of ``lattice.perimeter_sinks``: the padded grid of the sinks one step (4 or 8
    neighbours; a diagonal one only if :func:`passable`) from a base site, by loops."""
    L, M = mask.shape
    out = np.zeros((L + 2, M + 2), bool)
    steps = ORDER[:neighbours]
    for i in range(-1, L + 1):
        for j in range(-1, M + 1):
            if 0 <= i < L and 0 <= j < M and mask[i, j]:
                continue
            out[i + 1, j + 1] = any(0 <= i + di < L and 0 <= j + dj < M and mask[i + di, j + dj]
                                    and passable(mask, i, j, di, dj) for di, dj in steps)
    return out


M64 = (1 << 64) - 1


class SplitMix64:
    """SplitMix64 in Python integers, with the kernel's one buffered 32-bit half."""

    def __init__(self, seed):
        self.s = seed & M64
        self.buf = None

    def next64(self):
        self.s = (self.s + 0x9E3779B97F4A7C15) & M64
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
        return z ^ (z >> 31)

    def next32(self):
        if self.buf is not None:
            r, self.buf = self.buf, None
            return r
        x = self.next64()
        self.buf = x & 0xFFFFFFFF
        return x >> 32


def run(mask, z, *, mix=None, source="centre", move="down-side", neighbours=4, batch=1,
        n_batches=100, seed=0, stop_first=False, window=0):
    """Twin of ``lattice.run`` and ``lattice.run_binary``: the rolling-grain rule, one grain at a
    time, written for clarity.

    ``z`` is ``z_c`` (single species) or a 2x2 nested list (binary, then ``mix`` is the
    species-1 probability). ``source`` is ``(i, j)`` or ``"rain"``. Returns a dict with the
    height (L, M), the species stacks (lists), outflow {(i, j): n} in unpadded coordinates
    (sinks may be at -1 or L), counters, and the invariant checks made after every grain.
    """
    L, M = mask.shape
    binary = mix is not None
    rng = SplitMix64(seed)
    H = [[0] * M for _ in range(L)]
    S = [[[] for _ in range(M)] for _ in range(L)]
    outflow = {}
    dirs = ORDER[:neighbours]
    base_sites = [(i, j) for i in range(L) for j in range(M) if mask[i, j]]
    thr_int = round(mix * 2**32) if binary else 0
    dropped = lost = moves = 0
    first = None
    consec = 0
    stop = None

    def on_base(i, j):
        return 0 <= i < L and 0 <= j < M and bool(mask[i, j])

    def height(i, j):
        return H[i][j] if on_base(i, j) else 0

    def threshold(a, i, j, diagonal):
        b = S[i][j][-1] if S[i][j] else a
        zz = z[a - 1][b - 1] if binary else z
        return math.isqrt(2 * zz * zz) if diagonal else zz

    for _ in range(n_batches):
        if source == "rain":
            x = rng.next64()
            si, sj = base_sites[((x >> 32) * len(base_sites)) >> 32]
        else:
            si, sj = source
        for _g in range(batch):
            a = 1
            if binary:
                a = 1 if (rng.next64() >> 32) < thr_int else 2
            S[si][sj].append(a)
            H[si][sj] += 1
        dropped += batch
        lost_here = 0
        remaining = batch
        while remaining > 0:
            remaining -= 1
            a = S[si][sj].pop()
            H[si][sj] -= 1
            i, j = si, sj
            while True:
                hp = H[i][j]
                down, side = [], []
                for d, (di, dj) in enumerate(dirs):
                    if not passable(mask, i, j, di, dj):
                        continue  # no such neighbour: it takes part neither in the rule nor in the moves
                    hq = height(i + di, j + dj)
                    if hp + 1 - hq > threshold(a, i, j, d >= 4):
                        down.append((di, dj))
                    if hq <= hp:
                        side.append((di, dj))
                if not down:
                    S[i][j].append(a)
                    H[i][j] += 1
                    break
                allowed = side if move == "down-side" else down
                r = rng.next32()
                di, dj = allowed[(r * len(allowed)) >> 32]
                i, j = i + di, j + dj
                moves += 1
                if not on_base(i, j):
                    outflow[i, j] = outflow.get((i, j), 0) + 1
                    lost += 1
                    lost_here += 1
                    if first is None:
                        first = dropped
                    break
            if (i, j) == (si, sj) and on_base(i, j):
                break
        consec = consec + batch if lost_here == batch else 0
        total = sum(map(sum, H))
        assert total == dropped - lost, "conservation"
        if stop_first and lost:
            stop = "first-contact"
            break
        if window and consec >= window:
            stop = "steady"
            break
    return {
        "height": np.array(H, np.int32).reshape(L, M),
        "stacks": S,
        "outflow": outflow,
        "dropped": dropped,
        "lost": lost,
        "moves": moves,
        "first": first,
        "stop": stop,
    }
