"""The kinks of the l1 pile to mesh along: its valley lines (convex kinks) and axis-parallel crests.

At a reflex corner :math:`c` the pile is the cone :math:`k\\,|x - c|_1` where :math:`c` is
the l1-nearest boundary point (the l1 wedge of :func:`continuum.valleys`) and :math:`k` times
the distance to a side beyond. The cone kinks convexly on every axis ray from :math:`c`, and
across the ray where a side takes over the side's gradient :math:`n / (n \\cdot e)` (inward
normal :math:`n`, axis :math:`e`) differs from the cone's: so the valleys are the axis rays
:math:`c + t\\,e` into the base along which :math:`c` is the l1-nearest point of both sides
(for an axis-aligned corner the two continuations of the sides; a 45-degree side, whose
normal rounds to neither axis, lets both axes around its normal in: one of them carries no
kink, the other does). Along such a ray :math:`d_1(c + t u) \\le t` with
equality while the corner is the nearest feature, and :math:`t - d_1(c + t u)` is
non-decreasing (:math:`d_1` is 1-Lipschitz in l1): the kink runs over :math:`0 < t < T`,
:math:`T` the end of the equality, found by bisection with
:func:`continuum.exact_distance` to within :data:`END_TOL`. It ends inside the base (on the
boundary :math:`d_1 = 0 < t`), where a crest takes over.

The valleys are not the only kinks the l1 pile carries along its characteristics: a crest
on an axis line (e.g. between two corners' cones, :math:`|x - c_1|_1 = |x - c_2|_1`) rises
along itself at the full slope, so it is an l1 geodesic too, and a mesh that cuts it smears it
like a valley (measured on vicsek:2). :func:`axis_crests` picks those from
:func:`continuum.exact_ridges`, and adds the crests that its sampling grid steps over: the
mid-line of a strip narrower than a grid step between two parallel valleys from corners
facing each other (the neck of a dumbbell: two corners c1, c2 on one line across an axis e,
:math:`d_1(m + t e) = t + |c_1 - c_2|_1 / 2` on the mid-line from :math:`m = (c_1 + c_2)/2`
while both corners are the nearest features; cut by the mesh, that 5e-4 tent of a 1e-3
neck was carried 0.22 along the strip, an error no refinement short of the neck width
reduces, so u_M and u_F shared it).

Ends of different valleys that meet (collinear valleys from facing corners, a valley ending
on another) are found in floats up to a few ulps apart; coordinates within :data:`SNAP` of
a polygon vertex coordinate, a valley's own line or another end are made equal, so that the
segments meet exactly (what a mesh embedding them needs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.exact_distance import exact_distance
from continuum.valleys import valleys
from meshes.base import Base
from meshes.coerce import as_base
from meshes.errors import GeometryError

__all__ = ["END_TOL", "SNAP", "ValleyLine", "axis_crests", "l1_valleys"]

#: Accuracy of the valley ends T (base units, size 1): 64 halvings of a bracket of 4 reach
#: the ulp of T; what is left is the tie tolerance over the rate at which t - d1 grows past
#: T (2 against an axis-parallel side facing the ray: 5e-15).
END_TOL = 1e-12
#: A valley end this close to a vertex coordinate, a valley line or another end is put on it;
#: far below any mesh size, far above the bisection's error.
SNAP = 1e-9
# The corner is the nearest feature while t - d(c + t u) <= _TIE: a few ulps of the l1
# distance of coordinates of size 1 (computed as a difference of coordinates).
_TIE = 1e-14
_AXES = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])


@dataclass(frozen=True, eq=False)
class ValleyLine:
    """One l1 valley: an axis-parallel segment from a reflex corner into the base.

    Attributes
    ----------
    corner : ndarray, shape (2,)
        The reflex corner (``points[0]``).
    vertex : int
        Its index among the base's vertices (as :attr:`continuum.Valley.vertex`).
    direction : ndarray, shape (2,)
        Unit axis direction from the corner.
    length : float
        :math:`T`: the kink runs over ``corner + t * direction``, ``0 < t < T``.
    points : ndarray, shape (2, 2)
        ``[corner, end]``.
    """

    corner: np.ndarray
    vertex: int
    direction: np.ndarray
    length: float
    points: np.ndarray


def _valley_axes(corner: np.ndarray, prev: np.ndarray, nxt: np.ndarray) -> list[np.ndarray]:
    # Axis directions e into the base along which the corner is the l1-nearest point of both
    # sides: on the side c + s t (s >= 0, t unit, away from c) the l1 length |t_ray e - s t|_1
    # grows from s = 0 iff t.e <= |t.e_perp|. A 45-degree side ties (equality): both axes
    # around its normal qualify, as they must (e.g. a notch with a 45-degree side valleys
    # along the axis the normal does not round to); the tied ray itself carries no kink.
    ts = [(p - corner) / np.hypot(*(p - corner)) for p in (prev, nxt)]
    ext = np.array(ts).T  # the exterior cone at a reflex corner: {a t0 + b t1, a, b > 0}
    out = []
    for e in _AXES:
        perp = np.array([-e[1], e[0]])
        if not all(t @ e <= abs(t @ perp) + 1e-12 for t in ts):
            continue
        a, b = np.linalg.solve(ext, e)
        if a >= -1e-12 and b >= -1e-12:  # outside the base, or along a side
            continue
        out.append(e)
    return out


def _ends(base: Base, corners: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """T per ray, by simultaneous bisection on g(t) = t - d1(c + t u) > _TIE."""
    lo = np.zeros(len(corners))
    hi = np.full(len(corners), 4.0)  # the base has size 1: 4 is outside, where g > 0
    g = hi - exact_distance(base, corners + hi[:, None] * dirs, "l1")
    if not (g > _TIE).all():  # pragma: no cover - d1 <= 2 + |c|_1 - ... on a unit base
        raise GeometryError("l1_valleys: a valley ray does not leave the base within 4 units")
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        tie = mid - exact_distance(base, corners + mid[:, None] * dirs, "l1") <= _TIE
        lo = np.where(tie, mid, lo)
        hi = np.where(tie, hi, mid)
    return lo


def _snap(values: np.ndarray, exact: np.ndarray) -> np.ndarray:
    # Each value onto an exact coordinate within SNAP, else onto the first of its cluster.
    out = values.copy()
    ex = np.sort(exact)
    for i, v in enumerate(values):
        j = np.searchsorted(ex, v)
        near = [ex[k] for k in (j - 1, j) if 0 <= k < len(ex) and abs(ex[k] - v) <= SNAP]
        if near:
            out[i] = min(near, key=lambda x: abs(x - v))
            continue
        earlier = np.flatnonzero(np.abs(out[:i] - v) <= SNAP)
        if earlier.size:
            out[i] = out[earlier[0]]
    return out


def l1_valleys(base: Base) -> list[ValleyLine]:
    """The l1 pile's valley segments: the axis rays from each reflex corner, as far as it is
    the l1-nearest boundary feature.

    Parameters
    ----------
    base : meshes.Base, spec str or shapely.Polygon (see :func:`meshes.as_base`)

    Returns
    -------
    list of ValleyLine
        In vertex order, then counter-clockwise within each wedge; segments of length 0 (a
        corner tied with another feature from the start) are left out.

    Examples
    --------
    >>> import meshes
    >>> [(v.direction.tolist(), round(v.length, 12)) for v in l1_valleys(meshes.parse_base("lshape"))]
    [([-1.0, 0.0], 0.25), ([0.0, -1.0], 0.25)]
    """
    base = as_base(base)
    ring_of = [(r, p, i) for r, p in zip(base.rings, base.wedge_prev) for i in range(len(r))]
    rays = []
    for v in valleys(base, "l1"):
        r, prev, i = ring_of[v.vertex]
        rays += [(v, e) for e in _valley_axes(r[i], prev[i], r[(i + 1) % len(r)])]
    if not rays:
        return []
    corners = np.array([v.point for v, _ in rays])
    dirs = np.array([e for _, e in rays])
    ends = corners + _ends(base, corners, dirs)[:, None] * dirs
    verts = np.vstack(base.rings)
    vertical = dirs[:, 0] == 0.0
    # The moving coordinate of each end: snapped to vertex coordinates and to the lines of the
    # valleys running the other way, then to the other ends.
    ends[vertical, 1] = _snap(ends[vertical, 1], np.concatenate([verts[:, 1], corners[~vertical, 1]]))
    ends[~vertical, 0] = _snap(ends[~vertical, 0], np.concatenate([verts[:, 0], corners[vertical, 0]]))
    out = []
    for (v, e), c, end in zip(rays, corners, ends):
        length = float(np.abs(end - c).sum())
        if length > SNAP:
            out.append(ValleyLine(c.copy(), v.vertex, e.copy(), length, np.array([c, end])))
    return out


def axis_crests(base: Base, tol: float = 1e-12, *, valleys: list[ValleyLine] | None = None) -> list[np.ndarray]:
    """The pieces of the exact l1 ridges (:func:`continuum.exact_ridges`) that run along an
    axis and rise along it at the full slope (l1 characteristics; flat axis crests, such as the
    mid-line of a rectangle's arm, are left out).

    Parameters
    ----------
    base : meshes.Base, spec str or shapely.Polygon (see :func:`meshes.as_base`)
    tol : float
        A ridge segment is axis-parallel when one coordinate differs by at most ``tol``
        between its ends, and rises at the full slope when its distance changes by its length
        within ``tol`` (the l1 ridges are exact to round-off); the fixed coordinate is then
        set to the mean of the two.
    valleys : list of ValleyLine, optional
        ``l1_valleys(base)``, when the caller has them already (the strip crests need them).

    Returns
    -------
    list of ndarray, shape (2, 2)
        One segment each, exactly axis-parallel.
    """
    base = as_base(base)
    from continuum.exact_ridges import exact_ridges

    out = []
    for r in exact_ridges(base, "l1"):
        for a, b, da, db in zip(r.points[:-1], r.points[1:], r.distance[:-1], r.distance[1:]):
            length = abs(a - b).max()
            # On an axis line at the full slope: |d(b) - d(a)| = |b - a| (to round-off).
            if length <= tol or abs(abs(db - da) - length) > tol:
                continue
            for axis in (0, 1):
                if abs(a[axis] - b[axis]) <= tol:
                    seg = np.array([a, b], dtype=float)
                    seg[:, axis] = 0.5 * (a[axis] + b[axis])
                    out.append(seg)
    return out + _strip_crests(base, l1_valleys(base) if valleys is None else valleys, out)


def _strip_crests(base: Base, lines: list[ValleyLine], known: list[np.ndarray]) -> list[np.ndarray]:
    r"""Mid-lines of strips between facing parallel valleys, as far as both corners are nearest.

    Valleys of one direction whose corners share the coordinate along it, sorted across it:
    each neighbouring pair c1, c2 gives the ray :math:`m + t e`, a crest over
    :math:`0 < t < T` where :math:`t + w/2 - d_1 \le` the tie (w the corners' l1 distance;
    that difference is non-decreasing, :math:`d_1` being 1-Lipschitz), found by bisection as
    the valleys' ends. Pairs with no crest (a side between them) have T = 0; crests lying on
    one the ridge network already holds are not repeated.
    """
    groups: dict = {}
    for v in lines:
        e = v.direction
        key = (tuple(e), round(float(v.corner @ e) / SNAP))
        groups.setdefault(key, []).append(v)
    starts, dirs, half = [], [], []
    for (e, _), vs in groups.items():
        e = np.array(e)
        perp = np.array([-e[1], e[0]])
        vs = sorted(vs, key=lambda v: float(v.corner @ perp))
        for a, b in zip(vs[:-1], vs[1:]):
            starts.append(0.5 * (a.corner + b.corner))
            dirs.append(e)
            half.append(0.5 * float(np.abs(a.corner - b.corner).sum()))
    if not starts:
        return []
    starts, dirs, half = np.array(starts), np.array(dirs), np.array(half)
    lo, hi = np.zeros(len(starts)), np.full(len(starts), 4.0)
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        tie = mid + half - exact_distance(base, starts + mid[:, None] * dirs, "l1") <= _TIE
        lo = np.where(tie, mid, lo)
        hi = np.where(tie, hi, mid)
    keep = (lo > SNAP) & base.contains(starts + 0.5 * lo[:, None] * dirs)
    segs = np.stack([starts, starts + lo[:, None] * dirs], axis=1)[keep]
    if known:
        k = np.asarray(known, dtype=float)
        segs = segs[~(_on_segments(segs[:, 0], k) & _on_segments(segs[:, 1], k)).any(axis=1)]
    return list(segs)


def _on_segments(x: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """``[i, k]``: point ``x[i]`` within :data:`SNAP` (max norm) of segment ``segs[k]``."""
    a, d = segs[None, :, 0], (segs[:, 1] - segs[:, 0])[None]
    s = np.clip(((x[:, None] - a) * d).sum(axis=-1) / (d * d).sum(axis=-1), 0.0, 1.0)
    return np.abs(a + s[..., None] * d - x[:, None]).max(axis=-1) <= SNAP
