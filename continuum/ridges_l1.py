"""The ridge network of the l1 pile (the 4-neighbour lattice's limit), exact line by line.

On a polygon the l1 distance to one segment is convex and piecewise affine (the partial
minimum of a polyhedral function), so :math:`d_1 = \\min_s d_{1,s}` is piecewise affine
with finitely many gradients. Its ridges are the *concave* kinks: lines where two affine
pieces :math:`A(x) = g_A\\cdot x + c_A` and :math:`B` of different gradients are equal and
both minimal. (The convex kinks inside one segment's field, e.g. along the perpendicular
through an axis-aligned reflex corner, are not ridges: both gradients there lie on the same
face of the unit ball :math:`\\max(|p_x|, |p_y|) = 1`.)

Construction: sample the active piece (gradient, offset, feature) at the centres of a
fine grid; on every grid edge whose two ends carry different pieces with a concave jump,
solve :math:`A = B` exactly on the edge and keep the point if :math:`d_1` there equals
:math:`A`; group the points by piece pair, so each group lies on the straight line
:math:`A = B`; split it where consecutive points are more than one grid step apart; and
move each end outward along the line by bisection to where :math:`A = B = d_1` stops
holding. Ridge lines are then exact to round-off and their ends to the bisection
tolerance; a ridge piece that no grid edge crosses (shorter than about one grid step, or
within one grid step of the boundary) is missed.
"""

from __future__ import annotations

import weakref

import numpy as np
import shapely

from continuum import _kernels
from continuum.exact_distance import _index, exact_distance
from continuum.exact_ridges import Feature, Ridge, _turning_angle
from meshes.base import Base
from meshes.errors import InputError

__all__ = ["ridges_l1"]

# Pieces are identified by their feature and their gradient and offset rounded to this
# many digits (the gradients are ratios of integer-coordinate differences, the offsets O(1)).
_KEY_DIGITS = 9
# A gradient jump smaller than this along a unit step is no kink (round-off of g).
_JUMP_TOL = 1e-9
# Equality of d and a piece on a ridge: a few ulps of O(1) values (it also bounds how far a
# bisected ridge end can overshoot, over the slope difference of the two pieces).
_ON_TOL = 1e-14
# Off-centre shift of the sample grid, in grid steps: keeps samples off the lines x, y = j/2^m
# and j/3^m and the diagonals, where the active piece is ambiguous.
_SHIFT = 0.5 + 0.0137

_PREPARED: "weakref.WeakKeyDictionary[Base, shapely.Polygon]" = weakref.WeakKeyDictionary()


def _end_vertex(base: Base) -> np.ndarray:
    out = []
    o = 0
    for r in base.rings:
        n = len(r)
        out.append(o + (np.arange(n) + 1) % n)
        o += n
    return np.concatenate(out)


def _pieces(base, pts):
    d, arg = _index(base).query(pts, "l1")
    g = np.empty((len(pts), 2))
    kind = np.empty(len(pts), dtype=np.int64)
    _kernels.l1_piece(pts, _index(base).segs, arg, g, kind)
    c = d - np.einsum("ij,ij->i", g, pts)
    feat = np.where(kind == 2, _end_vertex(base)[arg], arg)
    return d, g, c, kind, feat, arg


def _prepared(base):
    poly = _PREPARED.get(base)
    if poly is None:
        poly = base.to_shapely()
        shapely.prepare(poly)
        _PREPARED[base] = poly
    return poly


def _feature_distance(base, x, kind, feat, arg):
    """l1 distance from x to the feature of a piece (a vertex, or the whole segment)."""
    out = np.empty(len(x))
    _kernels.dist_to_chosen(1, np.ascontiguousarray(x), _index(base).segs, np.ascontiguousarray(arg), out)
    verts = np.concatenate(base.rings)
    vd = np.abs(x - verts[feat]).sum(axis=1)
    return np.where(kind > 0, vd, out)


def _on_ridge(base, x, pa, pb):
    """x is on the ridge of pieces pa, pb (each ``(g, c, kind, feat, arg)`` arrays): d equals
    both affine pieces there, and each piece is still its own feature's distance (beyond a
    convex kink of one feature's field the affine extension undercuts it)."""
    d = exact_distance(base, x, "l1")
    ok = shapely.contains_xy(_prepared(base), x[:, 0], x[:, 1])
    for g, c, kind, feat, arg in (pa, pb):
        a = np.einsum("ij,ij->i", g, x) + c
        ok &= (np.abs(d - a) <= _ON_TOL) & (np.abs(_feature_distance(base, x, kind, feat, arg) - a) <= _ON_TOL)
    return ok


def ridges_l1(base: Base, grid: int = 512) -> list[Ridge]:
    """Ridges of the l1 distance (concave kinks), one straight segment per piece pair and run.

    Parameters
    ----------
    base : meshes.Base
    grid : int
        Samples along the longer side of the bounding box; sets which short ridges are found
        (see the module docstring), not the accuracy of those found.

    Returns
    -------
    list of Ridge
        ``features`` are the boundary features of the two pieces (``("vertex", k)`` when the
        piece is the l1 distance to a vertex); ``angle`` is the angle between their gradients.
    """
    if not (isinstance(grid, (int, np.integer)) and grid >= 8):
        raise InputError(f"ridges_l1: grid must be an integer >= 8, got {grid!r}")
    x0, y0, x1, y1 = base.bounds
    h = max(x1 - x0, y1 - y0) / grid
    nx, ny = int(np.ceil((x1 - x0) / h)), int(np.ceil((y1 - y0) / h))
    X, Y = np.meshgrid(x0 + (np.arange(nx) + _SHIFT) * h, y0 + (np.arange(ny) + _SHIFT) * h, indexing="ij")
    P = np.column_stack([X.ravel(), Y.ravel()])
    inside = shapely.contains_xy(_prepared(base), P[:, 0], P[:, 1])
    d, g, c, kind, feat, arg = _pieces(base, P)

    def piece(i):
        return g[i], c[i], kind[i], feat[i], arg[i]

    ids = np.arange(nx * ny).reshape(nx, ny)

    hits = []
    for a_ids, b_ids in ((ids[:-1, :], ids[1:, :]), (ids[:, :-1], ids[:, 1:])):
        a, b = a_ids.ravel(), b_ids.ravel()
        e = P[b] - P[a]
        jump = np.einsum("ij,ij->i", g[b] - g[a], e)
        ok = inside[a] & inside[b] & (jump < -_JUMP_TOL * h)
        a, b, e, jump = a[ok], b[ok], e[ok], jump[ok]
        # Along the edge A - B starts <= 0 at a (A is minimal there) and grows like -jump.
        s = (d[a] - (np.einsum("ij,ij->i", g[b], P[a]) + c[b])) / jump
        ok = (s >= 0) & (s <= 1)
        a, b = a[ok], b[ok]
        x = P[a] + s[ok, None] * e[ok]
        on = _on_ridge(base, x, piece(a), piece(b))
        hits.append((a[on], b[on], x[on]))
    a = np.concatenate([t[0] for t in hits])
    b = np.concatenate([t[1] for t in hits])
    x = np.concatenate([t[2] for t in hits])
    if len(a) == 0:
        return []

    # Unordered piece pair -> group id.
    # The feature is part of the key: collinear sides, or vertices on one diagonal, share
    # the same affine piece but bound different ridges.
    ka = np.column_stack([np.round(np.column_stack([g[a], c[a]]), _KEY_DIGITS), kind[a] > 0, feat[a]])
    kb = np.column_stack([np.round(np.column_stack([g[b], c[b]]), _KEY_DIGITS), kind[b] > 0, feat[b]])
    differ = ka != kb
    first = np.argmax(differ, axis=1)
    rows = np.arange(len(ka))
    swap = differ.any(axis=1) & (ka[rows, first] > kb[rows, first])  # lexicographic ka > kb
    lo = np.where(swap, b, a)
    hi = np.where(swap, a, b)
    key = np.column_stack([np.where(swap[:, None], kb, ka), np.where(swap[:, None], ka, kb)])
    _, group = np.unique(key, axis=0, return_inverse=True)
    group = group.ravel()

    runs = []
    by_group = np.argsort(group, kind="stable")
    bounds = np.flatnonzero(np.diff(group[by_group])) + 1
    for sel in np.split(by_group, bounds):
        i, j = lo[sel[0]], hi[sel[0]]
        tdir = np.array([-(g[i, 1] - g[j, 1]), g[i, 0] - g[j, 0]])
        tdir /= np.hypot(*tdir)
        t = x[sel] @ tdir
        order = np.argsort(t)
        t, pts = t[order], x[sel][order]
        cuts = np.flatnonzero(np.diff(t) > 1.5 * h) + 1
        for seg in np.split(np.arange(len(t)), cuts):
            runs.append((i, j, pts[seg[0]], pts[seg[-1]], tdir))
    if not runs:
        return []

    # Bisection outward from both ends of every run, all runs at once.
    I = np.array([r[0] for r in runs])
    J = np.array([r[1] for r in runs])
    T = np.array([r[4] for r in runs])
    ends = []
    for start, sign in ((np.array([r[2] for r in runs]), -1.0), (np.array([r[3] for r in runs]), 1.0)):
        lo_s = np.zeros(len(runs))
        hi_s = np.full(len(runs), 1.5 * h)
        far = start + sign * hi_s[:, None] * T
        good = _on_ridge(base, far, piece(I), piece(J))
        lo_s[good] = hi_s[good]
        for _ in range(60):
            mid = 0.5 * (lo_s + hi_s)
            ok = _on_ridge(base, start + sign * mid[:, None] * T, piece(I), piece(J))
            lo_s = np.where(ok, mid, lo_s)
            hi_s = np.where(ok, hi_s, mid)
        ends.append(start + sign * lo_s[:, None] * T)

    def feature(i):
        return Feature("vertex" if kind[i] else "segment", int(feat[i]))

    dist = exact_distance(base, np.stack(ends, axis=1), "l1")  # (runs, 2), one batched call
    ang = _turning_angle(g[I], g[J])
    out = []
    for n, (r, p0, p1) in enumerate(zip(runs, *ends)):
        if np.hypot(*(p1 - p0)) == 0.0:
            continue
        i, j = r[0], r[1]
        out.append(Ridge(np.array([p0, p1]), (feature(i), feature(j)), dist[n], np.full(2, ang[n]), "l1"))
    return out
