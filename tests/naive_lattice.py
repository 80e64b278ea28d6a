"""Slow, obviously-correct twins of the lattice kernels, and small exact test bases."""

from __future__ import annotations

import heapq
import math
from fractions import Fraction

import numpy as np

import meshes

# ---------------------------------------------------------------------------- test bases


def integer_base(name, shell, denominator, holes=()):
    """A ``meshes.Base`` from integer rings (shell CCW, holes CW), with its exact integer form."""
    shell = np.asarray(shell, dtype=np.int64)
    holes = tuple(np.asarray(h, dtype=np.int64) for h in holes)
    return meshes.Base(
        name,
        shell / denominator,
        tuple(h / denominator for h in holes),
        integer=meshes.IntegerForm(shell, holes, denominator),
    )


def _from_shapely(name, poly, denominator):
    import shapely

    poly = shapely.geometry.polygon.orient(shapely.simplify(poly, 0), 1.0)
    shell = np.array(poly.exterior.coords[:-1])
    holes = [np.array(h.coords[:-1]) for h in poly.interiors]
    return integer_base(name, np.rint(shell), denominator, [np.rint(h) for h in holes])


def vicsek(level):
    """The Vicsek cross (centre + 4 arms of the plus) on the integer 3**level lattice."""
    import shapely

    cells = [(0, 0)]
    for _ in range(level):
        cells = [(3 * x + dx, 3 * y + dy) for x, y in cells for dx, dy in ((1, 1), (0, 1), (2, 1), (1, 0), (1, 2))]
    poly = shapely.union_all([shapely.box(x, y, x + 1, y + 1) for x, y in cells])
    return _from_shapely(f"vicsek-test:{level}", poly, 3**level)


def square():
    return integer_base("square-test", [[0, 0], [1, 0], [1, 1], [0, 1]], 1)


def lshape():
    return integer_base("lshape-test", [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], 2)


def annulus():
    return integer_base("annulus-test", [[0, 0], [5, 0], [5, 5], [0, 5]], 5, holes=[[[2, 2], [2, 3], [3, 3], [3, 2]]])


def diamond():
    """A slanted quadrilateral: every edge crosses rows at non-grid x."""
    return integer_base("diamond-test", [[3, 0], [7, 2], [4, 7], [0, 3]], 7)


def dumbbell():
    """Two squares joined by a corridor 1/20 wide at y in (3/20, 4/20)."""
    shell = [[0, 0], [8, 0], [8, 3], [12, 3], [12, 0], [20, 0], [20, 8], [12, 8], [12, 4], [8, 4], [8, 8], [0, 8]]
    return integer_base("dumbbell-test", shell, 20)


def spike():
    """A square with an arm 1/40 wide along y in (8/40, 9/40) reaching x = 1."""
    shell = [[0, 0], [20, 0], [20, 8], [40, 8], [40, 9], [20, 9], [20, 20], [0, 20]]
    return integer_base("spike-test", shell, 40)


def triangle():
    return integer_base("triangle-test", [[0, 0], [13, 4], [5, 13]], 13)


# ---------------------------------------------------------------------------- raster, full pile


def _on_segment(px, py, ax, ay, bx, by):
    cross = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    return cross == 0 and min(ax, bx) <= px <= max(ax, bx) and min(ay, by) <= py <= max(ay, by)


def naive_rasterise(base, L):
    """Point in polygon with exact fractions, per site; boundary centres are off the base."""
    ig = base.integer
    rings = [[(Fraction(int(x), ig.denominator), Fraction(int(y), ig.denominator)) for x, y in r] for r in ig.rings]
    mask = np.zeros((L, L), bool)
    for i in range(L):
        for j in range(L):
            px, py = Fraction(2 * i + 1, 2 * L), Fraction(2 * j + 1, 2 * L)
            inside, edge = False, False
            for r in rings:
                for k in range(len(r)):
                    (ax, ay), (bx, by) = r[k], r[(k + 1) % len(r)]
                    if _on_segment(px, py, ax, ay, bx, by):
                        edge = True
                    if (ay > py) != (by > py):
                        xc = ax + (py - ay) * (bx - ax) / (by - ay)
                        if px < xc:
                            inside = not inside
            mask[i, j] = inside and not edge
    return mask


def naive_full_pile(mask, z_c, neighbours=4):
    """Dijkstra from all sinks over the padded grid with weights z_c and floor(z_c sqrt 2)."""
    L, M = mask.shape
    wd = math.isqrt(2 * z_c * z_c)
    steps = [(1, 0, z_c), (-1, 0, z_c), (0, 1, z_c), (0, -1, z_c)]
    if neighbours == 8:
        steps += [(1, 1, wd), (1, -1, wd), (-1, 1, wd), (-1, -1, wd)]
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
            if 0 <= a < L and 0 <= b < M and (a, b) not in dist:
                heapq.heappush(heap, (d + w, a, b))
    out = np.zeros((L, M), np.int32)
    for i in range(L):
        for j in range(M):
            out[i, j] = dist[i, j]
    return out


# ---------------------------------------------------------------------------- the rolling grain

M64 = (1 << 64) - 1
ORDER = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]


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


def naive_run(mask, z, *, mix=None, source="centre", move="down-side", neighbours=4, batch=1,
              n_batches=100, seed=0, stop_first=False, window=0):
    """The rolling-grain rule, one grain at a time, written for clarity.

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
