"""The validating constructor: raw rings in, a normalised, checked :class:`~meshes.base.Base` out.

Validation never changes the shape. The only repairs are the shape-preserving ones (a
clockwise shell or counter-clockwise hole is reversed; repeated and exactly collinear
vertices are merged); they are reported in ``Base.repairs``. Everything else that is not
a simple polygon with disjoint, strictly interior holes raises :class:`GeometryError`
naming the offending ring and a point.
"""

from __future__ import annotations

import re

import numpy as np

from meshes.base import Base, IntegerForm
from meshes.errors import GeometryError, InputError

__all__ = ["MAX_VERTICES", "check_vertex_budget", "make_base"]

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


def _clean(ring: np.ndarray, label: str, repairs: list[str]) -> np.ndarray:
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
            raise GeometryError(f"{label}: the boundary turns back on itself (zero-width spike) at {_fmt(ring[k])}")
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

    def __init__(self, lo: np.ndarray, side: float):
        self.lo, self.side = lo.astype(float), float(side)

    def __call__(self, p) -> str:
        p = np.asarray(p, dtype=float)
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


def _check_simple(ring: np.ndarray, label: str, where: _Where) -> None:
    import shapely

    reason = shapely.is_valid_reason(shapely.Polygon(ring))
    if reason == "Valid Geometry":
        return
    where = where.reason(reason)
    if reason.startswith("Ring Self-intersection"):
        raise GeometryError(f"{label} touches itself at {where}")
    if reason.startswith("Self-intersection"):
        raise GeometryError(f"{label} intersects itself at {where}")
    raise GeometryError(f"{label} is not a simple polygon: {reason}")


def _check_holes(shell: np.ndarray, holes: list[np.ndarray], where: _Where) -> None:
    import shapely

    outer = shapely.Polygon(shell)
    shell_line = shapely.LinearRing(shell)
    polys = [shapely.Polygon(h) for h in holes]
    lines = [shapely.LinearRing(h) for h in holes]
    for i, (poly, line) in enumerate(zip(polys, lines)):
        touch = shapely.intersection(line, shell_line)
        if not touch.is_empty:
            raise GeometryError(f"hole {i} touches the shell at {where.first(touch)}")
        if not outer.contains(poly):
            raise GeometryError(f"hole {i} lies outside the shell (vertex {where(holes[i][0])})")
    if len(holes) > 1:
        tree = shapely.STRtree(polys)
        for i, j in tree.query(polys, predicate="intersects").T:
            if i < j:
                common = shapely.intersection(polys[i], polys[j])
                if common.is_empty or common.area == 0:
                    raise GeometryError(f"holes {i} and {j} touch at {where.first(common)}")
                for a, b in ((i, j), (j, i)):
                    if polys[a].contains(polys[b]):
                        raise GeometryError(f"hole {b} lies inside hole {a} (vertex {where(holes[b][0])})")
                raise GeometryError(f"holes {i} and {j} overlap (near {where.first(common)})")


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
    shell : array_like, shape (n, 2)
        The outer ring, in any orientation, open or closed (first vertex repeated).
        An integer array keeps an exact :class:`IntegerForm`.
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

    Raises
    ------
    GeometryError
        Fewer than 3 distinct vertices, zero area, NaN/inf coordinates, a ring crossing or
        touching itself, a zero-width spike, holes outside the shell, touching the shell or
        each other, or overlapping.
    """
    repairs: list[str] = []
    rings = [_as_ring(shell, "shell")] + [_as_ring(h, f"hole {i}") for i, h in enumerate(holes)]
    integer = all(np.issubdtype(r.dtype, np.integer) for r in rings)
    if not integer:
        rings = [r.astype(np.float64) for r in rings]
    labels = ["shell"] + [f"hole {i}" for i in range(len(rings) - 1)]
    rings = [_clean(r, lab, repairs) for r, lab in zip(rings, labels)]
    check_vertex_budget(sum(len(r) for r in rings), f"base {name!r}")
    lo = rings[0].min(axis=0)
    side = (rings[0].max(axis=0) - lo).max()
    where = _Where(lo, side)
    # Simplicity first: a crossing ring's signed area says nothing about its orientation.
    for r, lab in zip(rings, labels):
        _check_simple(r, lab, where)
    for k, (r, lab) in enumerate(zip(rings, labels)):
        a2 = _signed_area2(r)
        if a2 == 0:  # unreachable for a simple ring of >= 3 non-collinear vertices; kept as a guard
            raise GeometryError(f"{lab} has zero area")
        want_ccw = k == 0
        if (a2 > 0) != want_ccw:
            rings[k] = r[::-1].copy()
            repairs.append(f"{lab}: reversed to {'counter-clockwise' if want_ccw else 'clockwise'}")
    if len(rings) > 1:
        _check_holes(rings[0], rings[1:], where)
    int_form = None
    if integer:
        int_rings = [np.ascontiguousarray(r - lo, dtype=np.int64) for r in rings]
        int_form = IntegerForm(shell=int_rings[0], holes=tuple(int_rings[1:]), denominator=int(side))
        flt = [r.astype(np.float64) / float(side) for r in int_rings]
    else:
        flt = [np.ascontiguousarray((r - lo) / side) for r in rings]
    for r in (int_form.rings if int_form else ()) + tuple(flt):
        r.setflags(write=False)
    return Base(
        name=name,
        shell=flt[0],
        holes=tuple(flt[1:]),
        integer=int_form,
        similarity_dimension=similarity_dimension,
        repairs=tuple(repairs) if report_repairs else (),
    )
