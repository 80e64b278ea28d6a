"""Exact l2 ridges: the interior medial axis from the boundary's segment Voronoi diagram.

Boost.Polygon's segment Voronoi diagram (pyvoronoi) of the base's integer form is exact; its
primary, finite, interior edges are the ridges of :math:`h = k\\,d_2`, parabolic arcs and the
bisectors of two reflex vertices (whose turn varies along them) sampled by arc length. Called
through :func:`continuum.exact_ridges`.
"""

from __future__ import annotations

import numpy as np

from continuum.ridge_types import Feature, Ridge, turning_angle
from meshes.base import Base
from meshes.errors import GeometryError, InputError

__all__ = ["integer_rings", "ridges_l2"]

# Float-only bases are rounded to this integer grid (Boost.Polygon needs 32-bit integers):
# coordinates in [0, 1] become integers up to 2**28, so a vertex moves by at most 2**-29.
FLOAT_GRID = 2**28
_INT32_MAX = 2**31 - 1


def integer_rings(base: Base) -> tuple[list[np.ndarray], int]:
    """The base's rings on an integer grid and the denominator (``float = int / den``).

    ``base.integer`` when present (exact); otherwise the float vertices rounded to the grid
    of step ``1 / FLOAT_GRID`` (vertices move by at most ``2**-29``).
    """
    if base.integer is not None:
        rings = [np.asarray(r, dtype=np.int64) for r in base.integer.rings]
        den = int(base.integer.denominator)
    else:
        scale = FLOAT_GRID / max(1.0, float(np.abs(np.concatenate(base.rings)).max()))
        rings = [np.rint(np.asarray(r) * scale).astype(np.int64) for r in base.rings]
        den = scale
    if max(int(np.abs(r).max()) for r in rings) > _INT32_MAX:
        raise InputError(f"base {base.name!r}: integer coordinates exceed 32 bits; Boost.Polygon cannot take them")
    for r in rings:
        if np.any(np.all(r == np.roll(r, -1, axis=0), axis=1)):
            raise GeometryError(f"base {base.name!r}: two consecutive vertices coincide on the integer grid")
    return rings, den


#: Most samples a ridge network may ask for; beyond it max_step is too small for the base.
MAX_RIDGE_SAMPLES = 5_000_000


def _parabola_frame(focus, a, b):
    # Parabola of points equidistant from the focus and the line through a, b: in the frame
    # (t along the line, u along its left normal) u = ((t - t_f)^2 + u_f^2) / (2 u_f).
    e = (b - a) / np.hypot(*(b - a))
    nrm = np.array([-e[1], e[0]])
    return e, nrm, (focus - a) @ e, (focus - a) @ nrm


def _parabola_point(focus, a, b, p0, p1):
    """The point of the arc halfway in t between its ends (inside the arc, never on the boundary)."""
    e, nrm, tf, uf = _parabola_frame(focus, a, b)
    if abs(uf) <= 1e-12 * np.hypot(*(b - a)):
        return 0.5 * (p0 + p1)
    t = 0.5 * ((p0 - a) @ e + (p1 - a) @ e)
    return a + t * e + ((t - tf) ** 2 + uf**2) / (2 * uf) * nrm


def _parabola_samples(focus, a, b, p0, p1, max_step) -> int:
    """Samples for the arc at spacing <= max_step: its length is at most
    :math:`|t_1 - t_0|` plus the total variation of :math:`u` (the arc is a graph over t)."""
    e, nrm, tf, uf = _parabola_frame(focus, a, b)
    if abs(uf) <= 1e-12 * np.hypot(*(b - a)):
        return 2
    t0, t1 = (p0 - a) @ e, (p1 - a) @ e
    u = lambda t: ((t - tf) ** 2 + uf**2) / (2 * uf)  # noqa: E731
    tv = abs(u(t1) - u(t0)) if (t0 - tf) * (t1 - tf) >= 0 else abs(u(t0) - u(tf)) + abs(u(t1) - u(tf))
    return max(2, int(np.ceil((abs(t1 - t0) + tv) / max_step)) + 1)


def _line_samples(p0, p1, fa, fb, max_step) -> int:
    """Samples for a straight edge: its two ends, unless both features are vertices. Between two
    sides grad d is constant on each side, so is the turn; between two reflex vertices it falls
    from 180 degrees at their midpoint towards the ends, and a threshold may cut the edge inside
    (koch-quadratic:3 has such edges turning by 13 to 180 degrees)."""
    if fa.kind == "segment" or fb.kind == "segment":
        return 2
    return max(2, int(np.ceil(np.hypot(*(p1 - p0)) / max_step)) + 1)


def _sample_parabola(focus, a, b, p0, p1, n):
    e, nrm, tf, uf = _parabola_frame(focus, a, b)
    if n <= 2:
        return np.array([p0, p1])
    t = np.linspace((p0 - a) @ e, (p1 - a) @ e, n)
    u = ((t - tf) ** 2 + uf**2) / (2 * uf)
    pts = a + t[:, None] * e + u[:, None] * nrm
    pts[0], pts[-1] = p0, p1  # keep Boost's exact vertices at the ends
    return pts


def _feature_distance(feature, x, segs):
    """Euclidean distance from points x to one feature (a vertex, or a closed segment)."""
    a, b = segs[feature.index]
    if feature.kind == "vertex":
        return np.hypot(*(x - a).T)
    u = b - a
    t = np.clip((x - a) @ u / (u @ u), 0.0, 1.0)
    return np.hypot(*(x - a - t[:, None] * u).T)


def _direction(feature, x, segs, verts):
    """Unit-free direction of grad d at points x for one feature (segment: its inward normal)."""
    if feature.kind == "segment":
        a, b = segs[feature.index]
        return np.broadcast_to([a[1] - b[1], b[0] - a[0]], x.shape)
    return x - verts[feature.index]


def ridges_l2(base: Base, max_step: float = 1e-3) -> list[Ridge]:
    """Exact l2 ridges: primary, finite, interior edges of the boundary's segment Voronoi diagram.

    Secondary edges (between a segment and its own endpoint: the perpendicular through a
    vertex) are not singular; neither are edges outside the base. Every other interior
    edge separates two features with different gradients of d: the bisector of two sides
    (at a convex corner, of the corner's two sides), or a parabola between a reflex vertex
    and a side.
    """
    import pyvoronoi

    rings, den = integer_rings(base)
    segs_int = np.concatenate([np.stack([r, np.roll(r, -1, axis=0)], axis=1) for r in rings])
    segs = segs_int / den
    verts = segs[:, 0]
    vid: dict[tuple, int] = {}
    for k, p in enumerate(segs_int[:, 0].tolist()):
        vid.setdefault(tuple(p), k)  # a pinch starts a segment of each ring there: the first

    pv = pyvoronoi.Pyvoronoi(1)
    for s in segs_int.tolist():
        pv.AddSegment(s)
    pv.Construct()
    cells, edges, vx = pv.GetCells(), pv.GetEdges(), pv.GetVertices()
    xy = np.array([[v.X, v.Y] for v in vx]).reshape(-1, 2) / den

    def feature(ci):
        c = cells[ci]
        if c.contains_segment:
            return Feature("segment", int(c.site))
        return Feature("vertex", vid[tuple(int(v) for v in pv.RetrievePoint(c))])

    tiny = (4.0 if base.integer is None else 1e-6) / den
    # Clip first: a Voronoi edge inside the base has both ends in its closed bounding box, and
    # on thin bases the edges outside reach thousands of units away (sampling them first asked
    # for 193 GiB on a sliver). Only then is anything sampled.
    x0, y0, x1, y1 = base.bounds
    slack = 1e-9 + 4.0 / den  # Boost's vertices are floats; a float base moved to the grid by 1/(2 den)
    in_box = ((xy[:, 0] >= x0 - slack) & (xy[:, 0] <= x1 + slack) & (xy[:, 1] >= y0 - slack)
              & (xy[:, 1] <= y1 + slack)) if len(xy) else np.zeros(0, bool)
    cand = []
    for i, e in enumerate(edges):
        if i > e.twin or not e.is_primary or e.start < 0 or e.end < 0 or not (in_box[e.start] and in_box[e.end]):
            continue
        fa, fb = feature(e.cell), feature(edges[e.twin].cell)
        p0, p1 = xy[e.start], xy[e.end]
        if e.is_linear or fa.kind == fb.kind:
            arc, mid = None, 0.5 * (p0 + p1)
        else:
            pf, sf = (fa, fb) if fa.kind == "vertex" else (fb, fa)
            arc = (verts[pf.index], *segs[sf.index])
            mid = _parabola_point(*arc, p0, p1)
        # Boost splits a vertex where more than three edges meet into nearly coincident ones;
        # after rounding a float base to the grid the split is a few grid steps long.
        if np.hypot(*(p1 - p0)) <= tiny and arc is None:
            continue
        cand.append((p0, p1, arc, mid, (fa, fb)))
    if not cand:
        return []
    # An edge never crosses the boundary, so one point inside it tells inside from outside.
    keep = base.contains(np.array([c[3] for c in cand]))
    cand = [c for c, k in zip(cand, keep) if k]
    if not cand:
        return []
    return _sampled_ridges(base, cand, segs, verts, max_step)


def _sampled_ridges(base, cand, segs, verts, max_step) -> list[Ridge]:
    """Sample the kept Voronoi edges (``(p0, p1, arc, mid, features)``) and measure them."""
    counts = [_line_samples(p0, p1, fa, fb, max_step) if arc is None else _parabola_samples(*arc, p0, p1, max_step)
              for p0, p1, arc, _, (fa, fb) in cand]
    if sum(counts) > MAX_RIDGE_SAMPLES:
        raise InputError(f"ridges of {base.name!r}: {sum(counts):,} samples at max_step = {max_step:g}, more than "
                         f"the limit of {MAX_RIDGE_SAMPLES:,}; use a larger max_step")
    # The distance at a Voronoi edge point is that to either of its two features, O(1) per point.
    # A nearest-segment search instead costs all N sides where N spokes meet (the centre of
    # disk:N), N^2 in all. Measured against the base's own (unrounded) segments: on a float base
    # rounded to the grid (vertices move by delta <= 1 / (2 den)) this is within 2 delta of d.
    fsegs = base.segments
    out = []
    for (p0, p1, arc, _, (fa, fb)), n in zip(cand, counts):
        pts = np.linspace(p0, p1, n) if arc is None else _sample_parabola(*arc, p0, p1, n)
        pts[0], pts[-1] = p0, p1
        d = np.minimum(_feature_distance(fa, pts, fsegs), _feature_distance(fb, pts, fsegs))
        ang = turning_angle(_direction(fa, pts, segs, verts), _direction(fb, pts, segs, verts))
        out.append(Ridge(pts, (fa, fb), d, ang, "l2"))
    return out
