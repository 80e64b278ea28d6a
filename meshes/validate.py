"""The validating constructor: raw rings in, a normalised, checked :class:`~meshes.base.Base` out.

Validation never changes the shape. The only repairs are the shape-preserving ones (a
clockwise shell or counter-clockwise hole is reversed; repeated and exactly collinear
vertices are merged); they are reported in ``Base.repairs``. Rings may touch at isolated
points (:mod:`meshes.weakly_simple` puts them in OGC normal form); everything else that is
not a valid polygon raises :class:`GeometryError` naming the offending ring and a point.
Float rings are checked after normalising to the unit square, integer rings exactly on
their grid and again, as floats, after the division.
"""

from __future__ import annotations

import re

import numpy as np

from meshes.base import Base, IntegerForm
from meshes.errors import GeometryError, InputError
from meshes.weakly_simple import normal_form

__all__ = ["MAX_VERTICES", "check_vertex_budget", "make_base", "polygon_rings"]

#: Largest vertex count a base may have: beyond it Voronoi, meshing and exact distances
#: become impractical, and a typo in a level (``minkowski:9``) must not eat the machine.
MAX_VERTICES = 250_000

#: Integer coordinates below 2**30 keep edge differences below 2**31, so the cross products of
#: the collinearity test fit in int64 (and shapely, in float64, sees them exactly).
MAX_INTEGER = 2**30


def check_vertex_budget(count: int, what: str) -> None:
    """Raise :class:`InputError` if ``count`` vertices exceed :data:`MAX_VERTICES`."""
    if count > MAX_VERTICES:
        raise InputError(
            f"{what} would have {count:,} vertices, more than the limit of {MAX_VERTICES:,}: use a lower level"
        )


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(c):.10g}" for c in p) + ")"


def _as_ring(ring, label: str) -> np.ndarray:
    try:
        arr = np.asarray(ring)
        if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
            arr = np.asarray(ring, dtype=float)
    except (TypeError, ValueError) as exc:
        raise GeometryError(f"{label}: vertices are not numbers ({exc})") from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise GeometryError(f"{label}: expected an (n, 2) array of vertices, got shape {arr.shape}")
    if np.issubdtype(arr.dtype, np.integer):
        if len(arr) and np.abs(arr).max() >= MAX_INTEGER:
            raise GeometryError(f"{label}: integer coordinates must stay below {MAX_INTEGER} in magnitude")
        return arr.astype(np.int64)
    arr = arr.astype(np.float64)
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise GeometryError(f"{label}: vertex {k} has a NaN or infinite coordinate {tuple(arr[k].tolist())}")
    return arr


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]


def _clean(ring: np.ndarray, label: str, repairs: list[str], fmt=_fmt) -> np.ndarray:
    """Drop a closing vertex, merge repeated and collinear vertices; refuse degenerate rings."""
    if len(ring) >= 2 and np.array_equal(ring[0], ring[-1]):
        ring = ring[:-1]
    keep = np.ones(len(ring), dtype=bool)
    if len(ring):
        keep = np.any(ring != np.roll(ring, 1, axis=0), axis=1)
        if len(ring) and not keep.any():
            keep[0] = True
    if not keep.all():
        k = int((~keep).sum())
        repairs.append(f"{label}: merged {k} repeated {'vertex' if k == 1 else 'vertices'}")
        ring = ring[keep]
    if len(ring) < 3:
        raise GeometryError(f"{label}: needs at least 3 distinct vertices, got {len(ring)}")
    # Exactly collinear vertices carry no shape; a collinear vertex where the boundary turns
    # back (a zero-width spike) is a degenerate polygon, not something to repair.
    a = ring - np.roll(ring, 1, axis=0)
    b = np.roll(ring, -1, axis=0) - ring
    if np.all(_cross(a, b) == 0):
        raise GeometryError(f"{label} has zero area: all {len(ring)} vertices are collinear")
    merged = 0
    while len(ring) >= 3:
        a = ring - np.roll(ring, 1, axis=0)
        b = np.roll(ring, -1, axis=0) - ring
        flat = _cross(a, b) == 0
        if not flat.any():
            break
        back = flat & ((a * b).sum(axis=1) < 0)
        if back.any():
            k = int(np.flatnonzero(back)[0])
            raise GeometryError(f"{label}: the boundary turns back on itself (zero-width spike) at {fmt(ring[k])}")
        merged += int(flat.sum())
        ring = ring[~flat]
    if merged:
        repairs.append(f"{label}: merged {merged} collinear {'vertex' if merged == 1 else 'vertices'}")
    if len(ring) < 3:
        raise GeometryError(f"{label}: has zero area (all vertices collinear)")
    return ring


def _signed_area2(ring: np.ndarray) -> float:
    x, y = ring[:, 0].astype(float), ring[:, 1].astype(float)
    return float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


_POINT = re.compile(r"\[([-+0-9.eE]+) ([-+0-9.eE]+)\]")


class _Where:
    """Formats a point of the raw input, adding its normalised coordinates when they differ."""

    def __init__(self, lo: np.ndarray, side: float, *, shifted: bool = False, normalised: bool = False):
        # The rings being checked are shifted by ``lo`` (integer) or also divided by ``side`` (float).
        self.lo, self.side = lo.astype(float), float(side)
        self.shifted, self.normalised = shifted, normalised

    def __call__(self, p) -> str:
        p = np.asarray(p, dtype=float)
        if self.normalised:
            p, q = self.lo + p * self.side, p
        elif self.shifted:
            p, q = p + self.lo, p / self.side
        else:
            q = (p - self.lo) / self.side
        if np.allclose(p, q, rtol=0, atol=1e-15):
            return _fmt(p)
        return f"{_fmt(p)} (normalised {_fmt(q)})"

    def reason(self, reason: str) -> str:
        m = _POINT.search(reason)
        return self((float(m.group(1)), float(m.group(2)))) if m else "an unknown point"

    def first(self, geom) -> str:
        import shapely

        pts = shapely.get_coordinates(geom)
        return self(pts[0]) if len(pts) else "an unknown point"


def _check_holes(rings: list[np.ndarray], labels: list[str], where: _Where) -> None:
    """Holes must lie inside the shell and not inside or over each other (touching at points is allowed)."""
    import shapely

    outer = shapely.Polygon(rings[0])
    polys = [shapely.Polygon(h) for h in rings[1:]]
    for i, poly in enumerate(polys):
        if not outer.contains(poly):
            raise GeometryError(f"{labels[i + 1]} lies outside the shell (vertex {where(rings[i + 1][0])})")
    if len(polys) > 1:
        tree = shapely.STRtree(polys)
        for i, j in tree.query(polys, predicate="intersects").T:
            if i < j:
                common = shapely.intersection(polys[i], polys[j])
                if common.is_empty or common.area == 0:
                    continue
                for a, b in ((i, j), (j, i)):
                    if polys[a].contains(polys[b]):
                        raise GeometryError(f"{labels[b + 1]} lies inside {labels[a + 1]} "
                                            f"(vertex {where(rings[b + 1][0])})")
                raise GeometryError(f"{labels[i + 1]} and {labels[j + 1]} overlap (near {where.first(common)})")


def _check_geos(rings: list[np.ndarray], where: _Where, what: str = "") -> None:
    """The normal form must be an OGC-valid polygon for GEOS too (shapely, meshing and ridges use it)."""
    import shapely

    poly = shapely.Polygon(rings[0], rings[1:])
    reason = shapely.is_valid_reason(poly)
    if reason == "Valid Geometry":
        return
    at = where.reason(reason)
    if reason.startswith("Interior is disconnected"):
        raise GeometryError(f"the interior falls apart into pieces joined only at points{what}, near {at}")
    raise GeometryError(f"not a valid polygon{what}: {reason.split('[')[0]} at {at}")


def _coordinates(coords) -> np.ndarray:
    a = np.asarray(coords, dtype=float)[:, :2]
    # Integer-valued coordinates keep the exact integer form (make_base keeps it for int arrays):
    # a polygon drawn on a grid is rasterised exactly, like the built-in families.
    if np.all(np.isfinite(a)) and np.all(a == np.round(a)) and np.abs(a).max(initial=0) < 2**52:
        return a.astype(np.int64)
    return a


def polygon_rings(polygon) -> tuple[np.ndarray, list[np.ndarray]]:
    """``(shell, holes)`` coordinate arrays of a shapely Polygon; all-integer coordinates as int64."""
    if polygon.is_empty:
        raise InputError("a base cannot be an empty polygon")
    return _coordinates(polygon.exterior.coords), [_coordinates(r.coords) for r in polygon.interiors]


def make_base(
    shell,
    holes=(),
    *,
    name: str = "polygon",
    similarity_dimension: float | None = None,
    report_repairs: bool = True,
) -> Base:
    """Validate rings, normalise them, and return a :class:`Base`.

    Parameters
    ----------
    shell : array_like, shape (n, 2), or shapely.Polygon
        The outer ring, in any orientation, open or closed (first vertex repeated).
        An integer array keeps an exact :class:`IntegerForm`. A shapely Polygon gives its
        rings (holes included; integer-valued coordinates keep the integer form).
    holes : sequence of array_like
        Inner rings, any orientation; integer only if the shell is integer.
    name : str
        Spec string or label stored in the base.
    similarity_dimension : float, optional
        Stored as given.
    report_repairs : bool
        False for the built-in constructions, whose merged straight vertices and orientation
        are part of the construction rather than repairs of user input.

    Returns
    -------
    Base
        Shell counter-clockwise and holes clockwise, scaled so the bounding box's longer side
        is 1 with its lower-left corner at the origin:

        .. math:: x_\\text{norm} = (x - x_\\min) / \\max(x_\\max - x_\\min,\\ y_\\max - y_\\min).

        Rings may touch themselves and each other at isolated points (vertex on vertex, or
        vertex on edge): the result is then the OGC normal form of
        :func:`meshes.weakly_simple.normal_form` (touched edges split, pockets of the outside
        closed off by the touching become holes) and ``Base.pinches`` lists the touching points.

    Raises
    ------
    GeometryError
        Fewer than 3 distinct vertices, zero area, NaN/inf coordinates, crossing edges, edges
        overlapping along a stretch, a zero-width spike, holes outside the shell or inside or
        over each other, an interior that falls apart into pieces joined only at points, or a
        float form that is no longer valid after scaling to the unit square.
    """
    repairs: list[str] = []
    if hasattr(shell, "exterior") and hasattr(shell, "interiors"):  # a shapely Polygon: its rings
        if len(holes):
            raise InputError("make_base: a shapely Polygon carries its holes; give no holes= beside it")
        shell, holes = polygon_rings(shell)
    rings = [_as_ring(shell, "shell")] + [_as_ring(h, f"hole {i}") for i, h in enumerate(holes)]
    integer = all(np.issubdtype(r.dtype, np.integer) for r in rings)
    labels = ["shell"] + [f"hole {i}" for i in range(len(rings) - 1)]
    rings, lo, side, where = _cleaned(rings, labels, integer, repairs)
    check_vertex_budget(sum(len(r) for r in rings), f"base {name!r}")
    _orient(rings, labels, repairs)
    # Orientation first (a crossing ring is refused below, whatever its signed area said).
    rings, pinches, valid = normal_form(rings, labels, where)
    labels = ["shell"] + [f"hole {i}" for i in range(len(rings) - 1)]
    try:
        if not valid:
            _check_geos(rings, where)
    except GeometryError:
        if len(rings) > 1:  # a message naming the hole, where one applies
            _check_holes(rings, labels, where)
        raise
    int_form, flt, flt_pinches = _forms(rings, pinches, integer, lo, side)
    return Base(
        name=name,
        shell=flt[0],
        holes=tuple(flt[1:]),
        integer=int_form,
        similarity_dimension=similarity_dimension,
        repairs=tuple(repairs) if report_repairs else (),
        pinches=flt_pinches,
    )


def _cleaned(rings, labels, integer, repairs):
    """Clean the rings (:func:`_clean`) and move them to the origin: ``(rings, lo, side, where)``.

    Integer rings are cleaned exactly and only shifted (``side`` becomes the integer form's
    denominator); float rings are also divided by ``side``, the longer side of the bounding box.
    Cleaning keeps the bounding box (it drops repeated and straight vertices only).
    """
    lo = rings[0].min(axis=0) if len(rings[0]) else np.zeros(2, rings[0].dtype)
    span = rings[0].max(axis=0) - lo if len(rings[0]) else np.zeros(2, rings[0].dtype)
    if integer:
        rings = [_clean(r, lab, repairs, _Where(lo, max(int(span.max()), 1))) for r, lab in zip(rings, labels)]
        side = int((rings[0].max(axis=0) - lo).max())
        return [r - lo for r in rings], lo, side, _Where(lo, side, shifted=True)
    # Floats are validated after normalising: dividing by the side may merge vertices one
    # ulp apart (and close a slit, refused then like any spike or overlap), and the
    # normalised polygon is the one every consumer uses.
    rings = [r.astype(np.float64) for r in rings]
    side = float(span.max()) if len(rings[0]) else 0.0
    if side == 0:
        raise GeometryError(f"shell: needs at least 3 distinct vertices, got {min(len(rings[0]), 1)}")
    where = _Where(lo, side, normalised=True)
    return [_clean((r - lo) / side, lab, repairs, where) for r, lab in zip(rings, labels)], lo, side, where


def _orient(rings, labels, repairs) -> None:
    """Shell counter-clockwise, holes clockwise: reverse (in place in ``rings``) and report."""
    for k, (r, lab) in enumerate(zip(rings, labels)):
        want_ccw = k == 0
        if (_signed_area2(r) > 0) != want_ccw:
            rings[k] = r[::-1].copy()
            repairs.append(f"{lab}: reversed to {'counter-clockwise' if want_ccw else 'clockwise'}")


def _forms(rings, pinches, integer, lo, side):
    """``(integer form or None, float rings, float pinches)`` of the normal form, read-only.

    The float form of an integer base is its rings over the denominator, and is what meshing
    and shapely see: it must stay valid after the division, so it is checked again.
    """
    int_form = None
    if integer:
        int_rings = [np.ascontiguousarray(r, dtype=np.int64) for r in rings]
        pinches = np.ascontiguousarray(pinches, dtype=np.int64)
        int_form = IntegerForm(shell=int_rings[0], holes=tuple(int_rings[1:]), denominator=side, pinches=pinches)
        flt = [r.astype(np.float64) / float(side) for r in int_rings]
        flt_pinches = pinches.astype(np.float64) / float(side)
        _check_geos(flt, _Where(lo, side, normalised=True), " after scaling to the unit square")
    else:
        flt = [np.ascontiguousarray(r) for r in rings]
        flt_pinches = np.ascontiguousarray(pinches, dtype=np.float64)
    for r in (int_form.rings + (int_form.pinches,) if int_form else ()) + tuple(flt) + (flt_pinches,):
        r.setflags(write=False)
    return int_form, flt, flt_pinches
