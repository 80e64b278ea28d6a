"""Polylines to embed in a surface mesh as edges: checked, noded at their crossings, snapped back.

Gmsh embeds a curve in a surface only if the curve touches the boundary and the other
embedded curves at geometry points, so the requested polylines are first *noded*: split at
every point where they cross, touch or overlap one another (shapely's unary union of the
lines), the base's vertices that lie on them becoming nodes too. Gmsh writes coordinates
with 16 significant digits, one short of a float64 round trip, so mesh nodes that come back
within :data:`SNAP` of an embedded segment are projected onto it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from meshes.base import Base
from meshes.errors import GeometryError, InputError

__all__ = ["MERGE", "SNAP", "embedded_segments", "snap_to_segments"]

#: Segment endpoints closer than this are one point (crossings computed in floats miss the
#: given points by ulps); far below any mesh size the size guard lets through.
MERGE = 1e-10

#: Nodes this close to an embedded segment are moved onto it: a few ulps of Gmsh's
#: 16-digit output on coordinates of size O(1), far below any mesh size.
SNAP = 1e-13


def embedded_segments(base: Base, polylines) -> np.ndarray:
    """The polylines as noded segments, shape (m, 2, 2), in a canonical order.

    Parameters
    ----------
    base : Base
    polylines : sequence of array_like (n >= 2, 2)
        Each in the closed base (touching the boundary is allowed: a valley starts at a
        reflex corner; running along the boundary or leaving the base is not).

    Returns
    -------
    ndarray, shape (m, 2, 2)
        Segments that meet only at common endpoints, sorted (each segment's endpoints in
        lexicographic order), zero-length pieces dropped.

    Raises
    ------
    InputError
        A polyline is not a finite (n >= 2, 2) array.
    GeometryError
        A polyline leaves the base or runs along its boundary.
    """
    import shapely

    lines = []
    for k, c in enumerate(polylines):
        c = np.array(c, dtype=float)
        if c.ndim != 2 or c.shape[1] != 2 or len(c) < 2 or not np.isfinite(c).all():
            raise InputError(f"mesh: embedded line {k} must be a finite (n >= 2, 2) polyline")
        lines.append(c)
    if not lines:
        return np.empty((0, 2, 2))
    # Ends computed in floats (a ridge reaching a corner) miss the vertex by ulps: snap them.
    from scipy.spatial import cKDTree

    verts = np.vstack(base.rings)
    tree = cKDTree(verts)
    for c in lines:
        d, i = tree.query(c, distance_upper_bound=MERGE)
        c[np.isfinite(d)] = verts[i[np.isfinite(d)]]
    polylines = lines
    lines = [shapely.LineString(c) for c in lines]
    poly = base.to_shapely()
    boundary = poly.boundary
    for k, line in enumerate(lines):
        if not poly.covers(line):
            raise GeometryError(f"mesh: embedded line {k} leaves the base {base.name!r}")
        along = line.intersection(boundary)
        if along.length > 0:
            raise GeometryError(f"mesh: embedded line {k} runs along the boundary of {base.name!r}")
    segs = []
    for part in shapely.get_parts(shapely.unary_union(lines)):  # noded at every crossing
        xy = np.asarray(part.coords)
        segs += [(a, b) for a, b in zip(xy[:-1], xy[1:]) if (a != b).any()]
    # Base vertices on a segment must become nodes of it (Gmsh needs a shared geometry point).
    vpts = shapely.points(verts)
    out = []
    for a, b in segs:
        seg = shapely.LineString([a, b])
        on = (shapely.distance(seg, vpts) == 0.0) & (verts != a).any(axis=1) & (verts != b).any(axis=1)
        inner = list(verts[on])
        chain = [a, *sorted(inner, key=lambda v: float((v - a) @ (b - a))), b]
        out += [sorted([tuple(u), tuple(w)]) for u, w in zip(chain[:-1], chain[1:])]
    return _merge(np.array(out, dtype=float).reshape(-1, 2, 2), [verts, *polylines])


def _merge(segs: np.ndarray, given) -> np.ndarray:
    # Crossings computed in floats can miss a given point (or each other) by an ulp: merge
    # endpoints within MERGE, keeping a given point (input vertex or polygon vertex) if any.
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pts = segs.reshape(-1, 2)
    given = np.vstack(given)
    tree = cKDTree(pts)
    n, label = connected_components(tree.sparse_distance_matrix(tree, MERGE), directed=False)
    rep = np.full((n, 2), np.nan)
    d, i = cKDTree(given).query(pts, distance_upper_bound=MERGE)
    hit = np.isfinite(d)
    rep[label[hit]] = given[i[hit]]
    free = np.isnan(rep[:, 0])
    first = np.unique(label, return_index=True)[1]
    rep[free] = pts[first[free]]
    q = rep[label].reshape(-1, 2, 2)
    q = q[(q[:, 0] != q[:, 1]).any(axis=1)]
    swap = _lex_greater(q[:, 0], q[:, 1])
    q[swap] = q[swap, ::-1]
    return np.unique(q.reshape(-1, 4), axis=0).reshape(-1, 2, 2)


def _lex_greater(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[:, 0] > b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] > b[:, 1]))


def snap_to_segments(mt, segments: np.ndarray):
    """Project the nodes of ``mt`` within :data:`SNAP` of a segment onto it (exactly, for
    axis-parallel segments); endpoints snap onto the segment's endpoints."""
    if len(segments) == 0:
        return mt
    p = mt.p.T.copy()
    moved = False
    for a, b in segments:
        lo, hi = np.minimum(a, b) - SNAP, np.maximum(a, b) + SNAP
        near = np.flatnonzero(((p >= lo) & (p <= hi)).all(axis=1))
        if near.size == 0:
            continue
        q = p[near]
        d = b - a
        t = np.clip((q - a) @ d / (d @ d), 0.0, 1.0)
        proj = a + t[:, None] * d
        if d[0] == 0.0:  # vertical: set x exactly
            proj[:, 0] = a[0]
        if d[1] == 0.0:
            proj[:, 1] = a[1]
        for end in (a, b):  # an endpoint within SNAP is the endpoint itself
            proj[np.hypot(*(q - end).T) <= SNAP] = end
        ok = np.hypot(*(q - proj).T) <= SNAP
        if ok.any():
            p[near[ok]] = proj[ok]
            moved = True
    return dataclasses.replace(mt, doflocs=np.ascontiguousarray(p.T)) if moved else mt
