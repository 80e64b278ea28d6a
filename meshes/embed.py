"""Polylines to embed in a surface mesh as edges: checked, noded at their crossings, snapped back.

Gmsh embeds a curve in a surface only if the curve touches the boundary and the other
embedded curves at geometry points, so the requested polylines are first *noded*: split at
every point where they cross, touch or overlap one another (shapely's unary union of the
lines), the base's vertices that lie on them becoming nodes too. Gmsh places a node inside
an embedded segment by interpolating its ends in floats, off an oblique segment by round-off: such
nodes are projected onto it (:func:`snap_to_segments`; exactly for an axis-parallel one).
"""

from __future__ import annotations

import numpy as np

from meshes.base import Base
from meshes.errors import GeometryError, InputError

__all__ = ["MERGE", "SNAP", "VERTEX_SNAP", "embedded_segments", "merge_points", "snap_to_segments"]

#: Segment endpoints closer than this are one point (crossings computed in floats miss the
#: given points by ulps); far below any mesh size the size guard lets through.
MERGE = 1e-10

#: Polyline points this close to a polygon vertex are put on it. Ridges computed on an integer
#: grid of step 2**-28 (:func:`continuum.exact_ridges`) end up to 2**-29 off in each
#: coordinate, sqrt(2) * 2**-29 = 2.6e-9 in distance; 4e-9 leaves a margin of 1.5 and is
#: far below any mesh size: the size guard (``MAX_ELEMENTS`` = 5e6 triangles) needs
#: h >= sqrt(2 area / (0.87 * 5e6)) = 6.8e-4 sqrt(area), 1.7e5 sqrt(area) times more.
VERTEX_SNAP = 4e-9

#: Nodes this close to an embedded segment are moved onto it: a few ulps of coordinates of
#: size O(1), far below any mesh size.
SNAP = 1e-13


def embedded_segments(base: Base, polylines) -> np.ndarray:
    """The polylines as noded segments, shape (m, 2, 2), in a canonical order.

    Parameters
    ----------
    base : Base
    polylines : sequence of array_like (n >= 2, 2)
        Each in the closed base (touching the boundary is allowed: a valley starts at a
        reflex corner; running along the boundary or leaving the base is not). Points within
        :data:`VERTEX_SNAP` of a polygon vertex are put on it first.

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
    verts = np.vstack(base.rings)
    lines = _snap_to_vertices(verts, lines)
    geoms = shapely.linestrings(np.vstack(lines), indices=np.repeat(np.arange(len(lines)), [len(c) for c in lines]))
    _check_inside(base, geoms)
    union = shapely.get_parts(shapely.unary_union(geoms))  # noded at every crossing
    xy, part = shapely.get_coordinates(union, return_index=True)
    same = (part[:-1] == part[1:]) & (xy[:-1] != xy[1:]).any(axis=1)
    a, b = xy[:-1][same], xy[1:][same]
    return _merge(_split_at_vertices(verts, a, b), [verts, *lines])


def _snap_to_vertices(verts: np.ndarray, lines: list[np.ndarray]) -> list[np.ndarray]:
    # Ends computed in floats or on a grid (a ridge reaching a corner) miss the vertex: snap them.
    from scipy.spatial import cKDTree

    pts = np.vstack(lines)
    d, i = cKDTree(verts).query(pts, distance_upper_bound=VERTEX_SNAP)
    hit = np.isfinite(d)
    pts[hit] = verts[i[hit]]
    return np.split(pts, np.cumsum([len(c) for c in lines])[:-1])


def _check_inside(base: Base, geoms: np.ndarray) -> None:
    """Refuse the first line (in input order) that leaves the base or runs along its boundary."""
    import shapely

    poly = base.to_shapely()
    boundary = poly.boundary
    covered = shapely.covers(poly, geoms)
    touch = np.flatnonzero(covered & shapely.intersects(boundary, geoms))  # the others meet no boundary
    along = np.zeros(len(geoms), dtype=bool)
    along[touch] = shapely.length(shapely.intersection(geoms[touch], boundary)) > 0
    bad = np.flatnonzero(~covered | along)
    if bad.size:
        k = int(bad[0])
        what = "leaves the base" if not covered[k] else "runs along the boundary of"
        raise GeometryError(f"mesh: embedded line {k} {what} {base.name!r}")


def _split_at_vertices(verts: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Segments (a, b) split at the polygon vertices on them (Gmsh needs a shared geometry
    point there), each piece's ends in lexicographic order, in input order."""
    import shapely
    from scipy.spatial import cKDTree

    # Candidates: vertices within half the length of a segment's midpoint (plus a margin far
    # above round-off); then GEOS's exact zero-distance test, as for every pair.
    near = cKDTree(verts).query_ball_point(0.5 * (a + b), 0.5 * np.hypot(*(b - a).T) + 1e-9)
    si = np.repeat(np.arange(len(a)), [len(v) for v in near])
    vi = np.concatenate([np.asarray(v, dtype=np.int64) for v in near]) if len(si) else np.zeros(0, np.int64)
    order = np.lexsort((vi, si))
    si, vi = si[order], vi[order]
    dist = shapely.distance(shapely.linestrings(np.stack([a[si], b[si]], axis=1)), shapely.points(verts[vi]))
    on = (dist == 0.0) & (verts[vi] != a[si]).any(axis=1) & (verts[vi] != b[si]).any(axis=1)
    pieces = np.stack([a, b], axis=1)
    swap = _lex_greater(pieces[:, 0], pieces[:, 1])
    pieces[swap] = pieces[swap, ::-1]
    if not on.any():
        return pieces
    out, start = [], 0
    for i in np.unique(si[on]):
        inner = list(verts[vi[on & (si == i)]])
        chain = [a[i], *sorted(inner, key=lambda v: float((v - a[i]) @ (b[i] - a[i]))), b[i]]
        out += [pieces[start:i], np.array([sorted([tuple(u), tuple(w)]) for u, w in zip(chain[:-1], chain[1:])])]
        start = i + 1
    return np.concatenate([*out, pieces[start:]]).reshape(-1, 2, 2)


def merge_points(pts: np.ndarray, given: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points closer than ``radius`` (in chains) as one: ``(label, rep, is_given)``.

    ``label[k]`` is point k's cluster; ``rep[c]`` the cluster's point, a ``given`` point within
    ``radius`` of one of its members if any (``is_given[c]``), else its first member.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pairs = cKDTree(pts).query_pairs(radius, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(pts), len(pts)))
    n, label = connected_components(graph, directed=False)
    rep = np.full((n, 2), np.nan)
    d, i = cKDTree(given).query(pts, distance_upper_bound=radius)
    hit = np.isfinite(d)
    rep[label[hit]] = given[i[hit]]
    is_given = ~np.isnan(rep[:, 0])
    first = np.unique(label, return_index=True)[1]
    rep[~is_given] = pts[first[~is_given]]
    return label, rep, is_given


def _merge(segs: np.ndarray, given) -> np.ndarray:
    # Crossings computed in floats can miss a given point (or each other) by an ulp: merge
    # endpoints within MERGE, keeping a given point (input vertex or polygon vertex) if any.
    label, rep, _ = merge_points(segs.reshape(-1, 2), np.vstack(given), MERGE)
    q = rep[label].reshape(-1, 2, 2)
    q = q[(q[:, 0] != q[:, 1]).any(axis=1)]
    swap = _lex_greater(q[:, 0], q[:, 1])
    q[swap] = q[swap, ::-1]
    return np.unique(q.reshape(-1, 4), axis=0).reshape(-1, 2, 2)


def _lex_greater(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[:, 0] > b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] > b[:, 1]))


def snap_to_segments(p: np.ndarray, nodes: np.ndarray, which: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Project the points ``p[nodes]`` (shape (n, 2)) onto the segments ``segments[which]``
    (exactly, for axis-parallel segments); ends within :data:`SNAP` snap onto the ends, and a
    point farther than :data:`SNAP` from its segment stays. Returns a new ``p``.

    ``which`` comes from the mesh (the embedded curve a node is classified on), so a node is
    tested against its own segment only.
    """
    p = p.copy()
    if len(nodes) == 0:
        return p
    a, b, q = segments[which, 0], segments[which, 1], p[nodes]
    d = b - a
    t = np.clip(((q - a) * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
    proj = a + t[:, None] * d
    for axis in (0, 1):  # axis-parallel: the fixed coordinate exactly
        fixed = d[:, axis] == 0.0
        proj[fixed, axis] = a[fixed, axis]
    for end in (a, b):  # an endpoint within SNAP is the endpoint itself
        at = np.hypot(*(q - end).T) <= SNAP
        proj[at] = end[at]
    ok = np.hypot(*(q - proj).T) <= SNAP
    p[nodes[ok]] = proj[ok]
    return p
