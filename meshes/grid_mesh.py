r"""Lattice-aligned triangle meshes: the grid's square cells inside a base, cut by both diagonals.

For a base with an integer form (vertices :math:`V/D`) whose edges are all axis-parallel, and
``n`` a multiple of :math:`D`, every polygon edge runs along lines of the grid of spacing
:math:`1/n`, so each square cell :math:`[i, i+1] \times [j, j+1] / n` lies inside the base or
outside it, and the inside cells tile the base exactly. Each cell becomes four triangles around
a centre node (the cell cut by both of its diagonals).

Why this mesh: the :math:`\ell^1` pile :math:`k\,d_1(x, \partial\Omega)` of such a base is
piecewise affine. Its valleys (convex kinks continuing the sides at reflex corners) are grid
lines; its crests between two perpendicular sides are grid diagonals, and between two parallel
sides an even number of cells apart grid lines. All of these are mesh edges, so there the pile is
P1 and the FEM schemes reproduce it to round-off (square, vicsek:L from ``n = 2 * denominator``).
Other crests cut the cells and leave a first-order error in a band along them: midlines of arms
an odd number of cells wide (through the cell centres) and the slope-1/2 crests between a reflex
corner's wedge and a far side (``lshape``, ``minkowski:L``), which no mesh of grid lines and
diagonals has as edges.

Inside test: exact, in integers. With the grid lines :math:`X = 0 \dots n`, every vertical
polygon edge at :math:`X` from row :math:`j_0` to :math:`j_1` adds its orientation (+1 upwards)
to the rows it spans; the winding number of cell :math:`(i, j)` is the sum over the lines
:math:`X > i` (a reverse cumulative sum), 1 inside (counter-clockwise shell, clockwise holes).
"""

from __future__ import annotations

import numpy as np

from meshes.base import Base
from meshes.coerce import as_base
from meshes.errors import GeometryError, InputError

__all__ = ["grid_aligned", "grid_mesh"]

#: Refuse grids with more triangles than this (the same limit as :data:`meshes.gmsh_mesh.MAX_ELEMENTS`).
MAX_ELEMENTS = 5_000_000


def grid_aligned(base) -> bool:
    """Whether ``base`` has an integer form with axis-parallel edges only (so :func:`grid_mesh` applies)."""
    ig = getattr(base, "integer", None)
    if ig is None:
        return False
    for r in ig.rings:
        e = np.roll(r, -1, axis=0) - r
        if ((e[:, 0] != 0) & (e[:, 1] != 0)).any():
            return False
    return True


def _check(base, n) -> int:
    if not isinstance(base, Base):
        raise InputError(f"grid_mesh: expected a meshes.Base, got {type(base).__name__}")
    if base.integer is None:
        raise InputError(f"grid_mesh: base {base.name!r} has no integer form (vertices not on a rational grid)")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InputError(f"grid_mesh: n must be a positive integer, got {n!r}")
    d = int(base.integer.denominator)
    n = int(n)
    if n % d:
        lo, hi = max(d, n // d * d), (n // d + 1) * d
        would = f"n = {lo} or {hi}" if lo != hi and lo < n else f"n = {hi}"
        raise InputError(f"grid_mesh: n = {n} is not a multiple of the denominator {d} of {base.name!r}; "
                         f"{would} would do")
    for k, r in enumerate(base.integer.rings):
        e = np.roll(r, -1, axis=0) - r
        bad = np.flatnonzero((e[:, 0] != 0) & (e[:, 1] != 0))
        if bad.size:
            a, b = r[bad[0]] / d, r[(bad[0] + 1) % len(r)] / d
            raise GeometryError(f"grid_mesh: base {base.name!r} has an oblique edge (ring {k}, from "
                                f"({a[0]:.6g}, {a[1]:.6g}) to ({b[0]:.6g}, {b[1]:.6g})); grid cells cannot tile it")
    est = 4 * base.area * n * n
    if est > MAX_ELEMENTS:
        raise InputError(f"grid_mesh: n = {n} gives about {est:.3g} triangles (limit {MAX_ELEMENTS:.0e})")
    return n


def _inside(rings, n: int) -> np.ndarray:
    """``(n, n)`` bool: cell ``(i, j)`` inside (winding number 1), rings in grid units."""
    wind = np.zeros((n + 1, n + 1), np.int64)  # [X, row]: difference array along rows
    for r in rings:
        a, b = r, np.roll(r, -1, axis=0)
        v = a[:, 0] == b[:, 0]
        x, y0, y1 = a[v, 0], a[v, 1], b[v, 1]
        s = np.sign(y1 - y0)
        np.add.at(wind, (x, np.minimum(y0, y1)), s)
        np.add.at(wind, (x, np.maximum(y0, y1)), -s)
    wind = np.cumsum(wind, axis=1)  # orientation of the line X at each row
    right = np.cumsum(wind[::-1], axis=0)[::-1]  # sum over lines X' >= X
    return right[1:, :n] == 1  # cell i: lines X > i


def _ring_edges(r) -> np.ndarray:
    """Twice the midpoints of the unit edges along a ring in grid units, shape (m, 2)."""
    a, b = r, np.roll(r, -1, axis=0)
    ln = np.abs(b - a).sum(axis=1)
    seg = np.repeat(np.arange(len(r)), ln)
    t = np.arange(ln.sum()) - np.repeat(np.cumsum(ln) - ln, ln)  # unit step along its segment
    return 2 * a[seg] + (2 * t[:, None] + 1) * np.sign(b - a)[seg]


def _topology(i, j, n: int, idx):
    """``t``, facets, ``t2f``, ``f2t`` (skfem's layout, int32) of the cut cells, from the grid directly.

    Triangle ``r`` of cell ``c`` (element ``r * ncell + c``) has corners r and r + 1 (counter-
    clockwise from the lower left) and the centre; its facets are the cell side r and the
    half-diagonals at its two corners. Half-diagonal at corner r: facet ``r * ncell + c``; the
    sides follow, horizontal then vertical. Node order within a triangle is skfem's sorted one
    (lower corner, higher corner, centre; corners numbered in (X, Y) order, centres last), so
    skfem's sorting of ``t`` changes nothing and the topology needs no sorting at all.
    """
    i32 = np.int32
    nc = i.size
    hid = np.zeros((n, n + 1), i32)  # side (X, Y)-(X+1, Y)
    vid = np.zeros((n + 1, n), i32)  # side (X, Y)-(X, Y+1)
    sides = ((hid, i, j), (vid, i + 1, j), (hid, i, j + 1), (vid, i, j))  # side r of each cell
    for arr, a, b in sides:
        arr[a, b] = 1
    hx, hy = np.nonzero(hid)
    vx, vy = np.nonzero(vid)
    hid[hx, hy] = np.arange(4 * nc, 4 * nc + hx.size, dtype=i32)
    vid[vx, vy] = np.arange(4 * nc + hx.size, 4 * nc + hx.size + vx.size, dtype=i32)
    corner = (idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1])
    centre = np.arange(idx.max() + 1, idx.max() + 1 + nc, dtype=i32)
    cell = np.arange(nc, dtype=i32)
    nf = 4 * nc + hx.size + vx.size
    t = np.empty((3, 4 * nc), i32)
    t2f = np.empty((3, 4 * nc), i32)
    facets = np.empty((2, nf), i32)
    f2t = np.full((2, nf), -1, i32)
    for r, (lo, hi) in enumerate(((0, 1), (1, 2), (3, 2), (0, 3))):
        e = slice(r * nc, (r + 1) * nc)
        t[0, e], t[1, e], t[2, e] = corner[lo], corner[hi], centre
        arr, a, b = sides[r]
        t2f[0, e], t2f[1, e], t2f[2, e] = arr[a, b], hi * nc + cell, lo * nc + cell
        facets[0, e], facets[1, e] = corner[r], centre  # half-diagonal at corner r
        f2t[0, e], f2t[1, e] = ((r - 1) % 4) * nc + cell, r * nc + cell  # triangles r - 1 and r
    h = slice(4 * nc, 4 * nc + hx.size)
    facets[0, h], facets[1, h] = idx[hx, hy], idx[hx + 1, hy]
    v = slice(4 * nc + hx.size, nf)
    facets[0, v], facets[1, v] = idx[vx, vy], idx[vx, vy + 1]
    # Sides: bottom/left (r = 0, 3) take slot 0; top/right (r = 2, 1) the slot still free.
    for r in (0, 3, 2, 1):
        f = t2f[0, r * nc:(r + 1) * nc]
        slot = (f2t[0, f] >= 0).astype(np.intp)
        f2t[slot, f] = r * nc + cell
    mid2 = np.concatenate([np.stack([2 * hx + 1, 2 * hy]), np.stack([2 * vx, 2 * vy + 1])], axis=1)
    return t, facets, t2f, f2t, mid2


def grid_mesh(base: Base, n: int):
    """The cells of side ``1/n`` inside ``base``, each cut by both diagonals, as a ``skfem.MeshTri``.

    Parameters
    ----------
    base : meshes.Base, spec str or shapely.Polygon (see :func:`meshes.as_base`)
        A base with an integer form (``base.integer``) and axis-parallel edges only.
    n : int
        Cells per unit length; a multiple of ``base.integer.denominator`` (for the lattice of
        size ``L``, ``n = L`` puts one cell on every lattice site).

    Returns
    -------
    skfem.MeshTri
        Nodes: the cells' corners (exact multiples of ``1/n``, so boundary nodes lie on the
        polygon exactly) and centres; four triangles per cell. Boundaries
        ``"boundary"``, ``"shell"`` and ``"hole<k>"`` as in :func:`meshes.mesh`.

    Raises
    ------
    InputError
        Not a base, no integer form, ``n`` not a positive multiple of the denominator (the
        message names the multiples that would do), or too many elements.
    GeometryError
        An edge that is not axis-parallel.
    """
    base = as_base(base)
    import skfem

    n = _check(base, n)
    f = n // int(base.integer.denominator)
    rings = [np.asarray(r, dtype=np.int64) * f for r in base.integer.rings]
    inside = _inside(rings, n)
    i, j = np.nonzero(inside)
    if i.size == 0:  # cannot happen for a valid base; kept as a guard
        raise GeometryError(f"grid_mesh: no cell of side 1/{n} lies inside {base.name!r}")
    # Corner numbering: the grid points used by an inside cell, in (X, Y) order.
    used = np.zeros((n + 1, n + 1), bool)
    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
        used[i + di, j + dj] = True
    cx, cy = np.nonzero(used)
    idx = np.full((n + 1, n + 1), -1, np.int32)
    idx[cx, cy] = np.arange(cx.size, dtype=np.int32)
    t, facets, t2f, f2t, mid2 = _topology(i, j, n, idx)
    p = np.empty((2, cx.size + i.size))
    p[0, :cx.size], p[1, :cx.size] = cx / n, cy / n
    p[0, cx.size:], p[1, cx.size:] = (2 * i + 1) / (2 * n), (2 * j + 1) / (2 * n)
    # Boundary facets (one element; all are sides) and their rings, from twice the midpoints.
    bf = np.flatnonzero(f2t[1] < 0).astype(np.int32)
    m = mid2[:, bf - 4 * i.size]
    key = m[0] * (2 * n + 1) + m[1]
    bounds = {"boundary": bf}
    for k, r in enumerate(rings):
        e = _ring_edges(r)
        bounds["shell" if k == 0 else f"hole{k - 1}"] = bf[np.isin(key, e[:, 0] * (2 * n + 1) + e[:, 1])]
    mt = skfem.MeshTri(p, t, _boundaries=bounds, sort_t=False)
    # skfem would find these by sorting all the facets (seconds for 1e6 cells); the grid knows them.
    mt._facets, mt._t2f, mt._f2t = facets, t2f, f2t
    return mt
