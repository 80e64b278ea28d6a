r"""The kinks of the pile known from the polygon alone, as segments to embed in the first mesh.

A P1 pile on a mesh whose edges follow the kinks of :math:`d` interpolates a function that is
affine on every element (l1; l2 away from the reflex corners' cones), so its error there is
only what the scheme adds, not the :math:`O(h)` of a kink cutting an element. The lines:

- **l2**: the straight pieces of the exact medial axis (:func:`continuum.exact_ridges`): the
  bisectors of two sides and of two reflex corners. A corner against a side gives a parabola,
  left to the refinement (its kink cuts elements, which the two-level estimate sees).
- **l1**: the valleys and axis crests of :mod:`continuum.l1_kinks`, every exact l1 ridge
  (:func:`continuum.ridges_l1.ridges_l1`: piecewise affine, straight), and the mid-lines of
  two facing parallel sides (the l2 bisector of two parallel sides is an l1 ridge too, where
  both are nearest; the l1 ridge finder's grid misses strips narrower than its step, such as
  the dumbbell's neck). A line where :math:`d_1` has no kink costs nodes, not accuracy.

The lines are computed on an integer grid (l2: Boost.Polygon) or by bisection (l1 ridge ends),
so ends that should be one junction miss each other by up to 4e-7 (the 64 spokes of disk:64)
and axis-parallel lines that should be one line by an ulp (a valley and a crest overlapping on
minkowski:2); Gmsh then makes zero-area slivers. So ends closer than :data:`JUNCTION_MERGE`
become one point (a polygon vertex if one is that near, :func:`meshes.embed.merge_points`), and then the points of
axis-parallel lines within it of one coordinate share it. The largest distance a
point moved is returned: a kink moved by m adds at most 2 m of error (d is 1-Lipschitz on
both sides), which :mod:`continuum.tolerance` adds to its estimate.
"""

from __future__ import annotations

import numpy as np

from meshes.base import Base
from meshes.embed import merge_points

__all__ = ["JUNCTION_MERGE", "kink_lines"]

#: Points of the lines closer than this (or a quarter of the base's shortest side, so that no
#: two polygon vertices fall into one, e.g. the slit 1e-6 wide) are one point.
JUNCTION_MERGE = 1e-6


def kink_lines(base: Base, norm: str, align: bool = True) -> tuple[list[np.ndarray], float]:
    """The segments to embed, shape (2, 2) each, and the largest distance a point was moved.

    ``align=False``: only the l1 valleys and axis crests (l1), nothing (l2).
    """
    from continuum.exact_ridges import exact_ridges

    if norm == "l2":
        if not align:
            return [], 0.0
        segs = [r.points[[0, -1]] for r in exact_ridges(base, "l2") if r.features[0].kind == r.features[1].kind]
    else:
        from continuum.l1_kinks import axis_crests, l1_valleys

        vs = l1_valleys(base)
        segs = [v.points for v in vs] + axis_crests(base, valleys=vs)
        if align:
            sides = base.segments
            segs += [r.points[[0, -1]] for r in exact_ridges(base, "l1")]
            segs += [r.points[[0, -1]] for r in exact_ridges(base, "l2") if _parallel_sides(r, sides)]
    return _merged(base, np.array(segs, dtype=float).reshape(-1, 2, 2))


def _parallel_sides(ridge, sides) -> bool:
    f, g = ridge.features
    if f.kind != "segment" or g.kind != "segment":
        return False
    a, b = sides[f.index], sides[g.index]
    u, v = a[1] - a[0], b[1] - b[0]
    return abs(u[0] * v[1] - u[1] * v[0]) <= 1e-12 * np.hypot(*u) * np.hypot(*v)


def _merged(base: Base, segs: np.ndarray) -> tuple[list[np.ndarray], float]:
    if not len(segs):
        return [], 0.0
    shortest = min(float(np.hypot(*(r - np.roll(r, -1, axis=0)).T).min()) for r in base.rings)
    radius = min(JUNCTION_MERGE, 0.25 * shortest)
    ends = segs.reshape(-1, 2)
    label, point, is_vertex = merge_points(ends, np.vstack(base.rings), radius)
    ij = label.reshape(-1, 2)
    # Axis-parallel lines: the points on them share one coordinate per chain of close values (a
    # vertex's if one is among them), so that overlapping lines are exactly collinear and get
    # noded; the points are shared, so every line through one sees the same change.
    for axis in (0, 1):
        fixed = np.abs(point[ij[:, 0], axis] - point[ij[:, 1], axis]) <= radius
        on = np.unique(ij[fixed])
        if not len(on):
            continue
        on = on[np.argsort(~is_vertex[on], kind="stable")]  # vertices first: they are "given"
        rep = _cluster_1d(point[on, axis], radius, int(is_vertex[on].sum()))
        keep = ~is_vertex[on]  # a vertex is never moved (two of one chain differ by ulps)
        point[on[keep], axis] = rep[keep]
    out = point[ij]
    moved = float(np.hypot(*(out.reshape(-1, 2) - ends).T).max())
    return [q for q in out if (q[0] != q[1]).any()], moved


def _cluster_1d(vals: np.ndarray, radius: float, n_given: int) -> np.ndarray:
    """Each value replaced by its cluster's (chains of gaps <= radius): the smallest given value
    (index < n_given) in it, else the mean."""
    order = np.argsort(vals, kind="stable")
    s = vals[order]
    cid = np.concatenate([[0], np.cumsum(np.diff(s) > radius)])
    mean = np.bincount(cid, weights=s) / np.bincount(cid)
    rep = mean[cid]
    given = order < n_given
    first = np.full(cid[-1] + 1, -1)
    idx = np.flatnonzero(given)[::-1]
    first[cid[idx]] = idx  # written from the largest down: the smallest given value wins
    has = first[cid] >= 0
    rep[has] = s[first[cid[has]]]
    out = np.empty_like(vals)
    out[order] = rep
    return out
