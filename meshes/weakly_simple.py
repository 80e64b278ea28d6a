"""Weakly simple polygons: rings that may touch themselves or each other at isolated points.

A base's rings (shell counter-clockwise, holes clockwise, so the interior is on the left of
every edge) are accepted when their edges meet only at isolated points where a vertex meets
a vertex or a vertex meets an edge, and the interior stays one piece. The normal form is an
OGC-valid polygon: every edge touched at an inner point is split there, and every ring that
passes a point twice is cut into simple loops; loops of the shell that turn clockwise are the
pockets of the outside that the touching closes off, and become holes. The touching points
are the *pinches*.

Refused, naming a point: two edges crossing (inside both, or through a shared vertex with
out-going and in-coming edges not alternating around it), two edges overlapping along a stretch, and an interior that
falls apart into pieces joined only at points (two counter-clockwise loops, an island inside
a hole, or holes whose touching cuts the interior, as GEOS finds on the normal form).

The predicates are exact: int64 for integer rings (coordinates below 2**30, so every
orientation determinant fits), and for float rings a float64 determinant with Shewchuk's
static error bound, redone in rational arithmetic where the bound cannot decide the sign.
"""

from __future__ import annotations

from fractions import Fraction
from functools import cmp_to_key

import numpy as np

from meshes.errors import GeometryError

__all__ = ["normal_form", "wedge_predecessors"]

#: Shewchuk's ``ccwerrboundA`` = (3 + 16 eps) eps for float64: a float determinant larger than
#: this times the sum of the magnitudes of its two products has the sign of the exact one.
_ERRBOUND = (3.0 + 16.0 * 2.0**-53) * 2.0**-53


def _exact(v):
    return int(v) if isinstance(v, (int, np.integer)) else Fraction(float(v))


def _orient(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Exact sign (-1, 0, 1) of the cross product ``(q - p) x (r - p)`` for arrays of points (k, 2)."""
    if np.issubdtype(p.dtype, np.integer):
        det = (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])
        return np.sign(det).astype(np.int64)
    left = (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1])
    right = (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])
    det = left - right
    out = np.sign(det).astype(np.int64)
    bound = _ERRBOUND * (np.abs(left) + np.abs(right))
    exact_zero = (left == 0) & (right == 0) & (det == 0)
    for k in np.flatnonzero((np.abs(det) <= bound) & ~exact_zero):
        px, py, qx, qy, rx, ry = map(_exact, (p[k, 0], p[k, 1], q[k, 0], q[k, 1], r[k, 0], r[k, 1]))
        d = (qx - px) * (ry - py) - (qy - py) * (rx - px)
        out[k] = (d > 0) - (d < 0)
    return out


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(c):.10g}" for c in p) + ")"


def _pair_label(labels, ri: int, rj: int, verb: str) -> str:
    if ri == rj:
        return f"{labels[ri]} {verb}s itself"
    a, b = sorted((ri, rj))
    return f"{labels[a]} and {labels[b]} {verb}"


def _candidates(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pairs (i < j) of segments whose bounding boxes meet (exact on the float coordinates)."""
    import shapely

    lines = shapely.linestrings(np.stack([a, b], axis=1).astype(np.float64))
    tree = shapely.STRtree(lines)
    ij = tree.query(lines)
    return ij[:, ij[0] < ij[1]]


def _touches(rings, labels, where):
    """Classify every meeting of two edges; return ``{segment: [split points]}`` and the touch count.

    Raises on crossings and on overlaps along a stretch.
    """
    n = [len(r) for r in rings]
    a = np.concatenate(rings)
    b = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    ring_of = np.repeat(np.arange(len(rings)), n)
    local = np.concatenate([np.arange(k) for k in n])
    ij = _candidates(a, b)
    i, j = ij
    # Consecutive edges of one ring share a vertex and nothing else (a turn-back is a spike,
    # refused when the ring was cleaned).
    same = ring_of[i] == ring_of[j]
    dl = local[j] - local[i]
    adjacent = same & ((dl == 1) | (dl == np.array(n)[ring_of[i]] - 1))
    i, j = i[~adjacent], j[~adjacent]
    A, B, C, Dp = a[i], b[i], a[j], b[j]
    o1, o2 = _orient(A, B, C), _orient(A, B, Dp)
    o3, o4 = _orient(C, Dp, A), _orient(C, Dp, B)
    meet = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    collinear = meet & (o1 == 0) & (o2 == 0)
    cross = meet & (o1 * o2 < 0) & (o3 * o4 < 0)
    if cross.any():
        k = int(np.flatnonzero(cross)[0])
        p, r = A[k].astype(float), B[k].astype(float) - A[k].astype(float)
        q, s = C[k].astype(float), Dp[k].astype(float) - C[k].astype(float)
        t = ((q[0] - p[0]) * s[1] - (q[1] - p[1]) * s[0]) / (r[0] * s[1] - r[1] * s[0])
        what = _pair_label(labels, ring_of[i[k]], ring_of[j[k]], "intersect")
        raise GeometryError(f"{what} at {where(p + t * r)}")
    splits: dict[int, list] = {}
    count = 0
    for k in np.flatnonzero(collinear):
        # Project on the axis along which the (common) line is not constant.
        ax = 0 if A[k, 0] != B[k, 0] else 1
        lo1, hi1 = sorted((A[k, ax], B[k, ax]))
        lo2, hi2 = sorted((C[k, ax], Dp[k, ax]))
        lo, hi = max(lo1, lo2), min(hi1, hi2)
        if lo < hi:
            pts = [P for P in (A[k], B[k], C[k], Dp[k]) if P[ax] == lo]
            what = _pair_label(labels, ring_of[i[k]], ring_of[j[k]], "overlap")
            raise GeometryError(f"{what} along a stretch from {where(pts[0])}")
        if lo == hi:
            count += 1  # two edges end-to-end on one line: a vertex-vertex touch
    for k in np.flatnonzero(meet & ~collinear):
        P = C[k] if o1[k] == 0 else Dp[k] if o2[k] == 0 else A[k] if o3[k] == 0 else B[k]
        count += 1
        for s, (u, v) in ((i[k], (A[k], B[k])), (j[k], (C[k], Dp[k]))):
            if not (np.array_equal(P, u) or np.array_equal(P, v)):
                splits.setdefault(int(s), []).append(P)
    return splits, count


def _split_edges(rings, splits):
    out, start = [], 0
    for r in rings:
        pts = []
        for k in range(len(r)):
            pts.append(r[k])
            extra = splits.get(start + k)
            if extra:
                u, v = r[k], r[(k + 1) % len(r)]
                ax = 0 if u[0] != v[0] else 1
                sign = 1 if v[ax] > u[ax] else -1
                uniq = {tuple(p.tolist()): p for p in extra}
                pts.extend(sorted(uniq.values(), key=lambda p: sign * p[ax]))
        out.append(np.array(pts, dtype=r.dtype))
        start += len(r)
    return out


def _angle_cmp(u, v) -> int:
    hu = 0 if (u[1] > 0 or (u[1] == 0 and u[0] > 0)) else 1
    hv = 0 if (v[1] > 0 or (v[1] == 0 and v[0] > 0)) else 1
    if hu != hv:
        return hu - hv
    c = u[0] * v[1] - u[1] * v[0]
    return -1 if c > 0 else (1 if c < 0 else 0)


def _check_wedges(rings, labels, where, shared) -> None:
    """At each shared point the boundary must touch, not cross: turning counter-clockwise
    around the point, the winding number of the interior rises by one across an out-going
    edge (the interior is on its left) and falls by one across an in-coming edge, so it stays
    in {0, 1} exactly when out-going and in-coming edges alternate."""
    passages: dict[tuple, list] = {}
    for ri, r in enumerate(rings):
        keys = [tuple(p.tolist()) for p in r]
        for k, key in enumerate(keys):
            if key in shared:
                passages.setdefault(key, []).append((ri, r[k - 1], r[(k + 1) % len(r)]))
    for key, ps in passages.items():
        P = tuple(_exact(c) for c in key)
        dirs = []
        for ri, prev, nxt in ps:
            dirs.append(((_exact(nxt[0]) - P[0], _exact(nxt[1]) - P[1]), +1))
            dirs.append(((_exact(prev[0]) - P[0], _exact(prev[1]) - P[1]), -1))
        dirs.sort(key=cmp_to_key(lambda s, t: _angle_cmp(s[0], t[0])))
        if any(dirs[x][1] == dirs[x - 1][1] for x in range(len(dirs))):
            rs = sorted({p[0] for p in ps})
            what = _pair_label(labels, rs[0], rs[-1], "intersect")
            raise GeometryError(f"{what} at {where(key)} (the boundary crosses through a vertex)")


def _loops(ring: np.ndarray) -> list[np.ndarray]:
    """Cut a closed walk into simple closed loops at its repeated vertices."""
    stack: list[int] = []
    pos: dict[tuple, int] = {}
    loops = []
    keys = [tuple(p.tolist()) for p in ring]
    for k, key in enumerate(keys):
        if key in pos:
            at = pos[key]
            loops.append(ring[stack[at:]])
            for idx in stack[at + 1:]:
                del pos[keys[idx]]
            del stack[at + 1:]
        else:
            pos[key] = len(stack)
            stack.append(k)
    loops.append(ring[stack])
    return loops


def _area2_sign(ring: np.ndarray) -> int:
    """Sign of the shoelace sum; exact (the float sum is trusted only beyond its error bound)."""
    if len(ring) <= 64 and np.issubdtype(ring.dtype, np.integer):  # the many small pockets: Python ints
        pts = ring.tolist()
        s = sum(p[0] * q[1] - q[0] * p[1] for p, q in zip(pts, pts[1:] + pts[:1]))
        return (s > 0) - (s < 0)
    x, y = ring[:, 0].astype(np.float64), ring[:, 1].astype(np.float64)
    terms = x * np.roll(y, -1) - np.roll(x, -1) * y
    s = float(terms.sum())
    bound = 4 * len(ring) * 2.0**-53 * float((np.abs(x * np.roll(y, -1)) + np.abs(np.roll(x, -1) * y)).sum())
    if abs(s) <= bound:
        xs, ys = [_exact(v) for v in ring[:, 0]], [_exact(v) for v in ring[:, 1]]
        n = len(xs)
        s = sum(xs[k] * ys[(k + 1) % n] - xs[(k + 1) % n] * ys[k] for k in range(n))
    return (s > 0) - (s < 0)


def _falls_apart(where, loop, shared) -> GeometryError:
    pin = next((p for p in loop if tuple(p.tolist()) in shared), loop[0])
    return GeometryError(f"the interior falls apart into pieces joined only at points, at {where(pin)}")


def normal_form(rings: list[np.ndarray], labels: list[str], where) -> tuple[list[np.ndarray], np.ndarray]:
    """The OGC normal form of weakly simple rings and their pinch points.

    Parameters
    ----------
    rings : list of ndarray, shape (n_i, 2)
        Cleaned rings (no repeated or straight vertices, no spikes), the shell first and
        counter-clockwise, then the holes clockwise; all int64 or all float64.
    labels : list of str
        Names of the rings for messages (``"shell"``, ``"hole 0"``, ...).
    where : callable
        Formats a point of these rings for a message.

    Returns
    -------
    rings : list of ndarray
        Shell then holes, each a simple loop; the rings unchanged when nothing touches.
    pinches : ndarray, shape (k, 2)
        The points where loops touch, sorted, in the rings' dtype.

    Raises
    ------
    GeometryError
        Crossing or overlapping edges, or an interior in several pieces.
    """
    dtype = rings[0].dtype
    splits, touches = _touches(rings, labels, where)
    if touches == 0:
        return rings, np.empty((0, 2), dtype)
    rings = _split_edges(rings, splits)
    counts: dict[tuple, int] = {}
    for r in rings:
        for p in r:
            key = tuple(p.tolist())
            counts[key] = counts.get(key, 0) + 1
    shared = {k for k, c in counts.items() if c > 1}
    _check_wedges(rings, labels, where, shared)
    shell, holes = None, []
    for ri, r in enumerate(rings):
        for loop in _loops(r):
            ccw = _area2_sign(loop) > 0
            if ccw and ri == 0 and shell is None:
                shell = loop
            elif ccw:
                raise _falls_apart(where, loop, shared)
            else:
                holes.append(loop)
    if shell is None:  # unreachable for a counter-clockwise shell ring; kept as a guard
        raise GeometryError("the shell has no counter-clockwise loop")
    pinches = np.array(sorted(shared), dtype=dtype).reshape(-1, 2)
    return [shell, *holes], pinches


def wedge_predecessors(rings, pinches) -> list[np.ndarray]:
    """For every vertex, the previous vertex *of its interior wedge* (shape of each ring).

    Away from pinches that is the ring's own previous vertex. At a pinch several rings pass
    through one point and cut its neighbourhood into interior wedges: turning
    counter-clockwise, each wedge starts at an out-going edge and ends at the next in-coming
    edge, which may belong to another ring. So the wedge of vertex ``i`` runs from its
    out-going edge to the in-coming edge from ``prev[i]``, and the corner is convex exactly
    when :math:`(v_i - \\mathrm{prev}_i) \\times (v_{i+1} - v_i) > 0`. (At a bow's waist, the
    two holes' corners, each reflex in its own ring, are two convex 90° wedges.)

    Parameters
    ----------
    rings : sequence of ndarray, shape (n_i, 2)
        The normal form's rings (int64 or float64).
    pinches : ndarray, shape (k, 2)
        Its pinch points, same dtype.

    Returns
    -------
    list of ndarray, shape (n_i, 2)
    """
    prev = [np.roll(r, 1, axis=0).copy() for r in rings]
    if len(pinches) == 0:
        return prev
    shared = {tuple(p) for p in np.asarray(pinches).tolist()}
    at: dict[tuple, list] = {}
    for ri, r in enumerate(rings):
        for k, p in enumerate(r.tolist()):
            if tuple(p) in shared:
                at.setdefault(tuple(p), []).append((ri, k))
    for key, occ in at.items():
        P = tuple(_exact(c) for c in key)
        dirs = []
        for ri, k in occ:
            r = rings[ri]
            nxt, prv = r[(k + 1) % len(r)], r[k - 1]
            dirs.append(((_exact(nxt[0]) - P[0], _exact(nxt[1]) - P[1]), +1, ri, k, None))
            dirs.append(((_exact(prv[0]) - P[0], _exact(prv[1]) - P[1]), -1, ri, k, prv))
        dirs.sort(key=cmp_to_key(lambda s, t: _angle_cmp(s[0], t[0])))
        for x, (_, kind, ri, k, _p) in enumerate(dirs):
            if kind == +1:
                nxt_in = dirs[(x + 1) % len(dirs)]  # alternation (checked on input): an in-coming edge
                prev[ri][k] = nxt_in[4]
    return prev
