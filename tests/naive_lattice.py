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
