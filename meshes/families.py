"""The named families of bases: simple shapes and the fractal islands of the paper.

Every builder returns a validated, normalised :class:`~meshes.base.Base`; the fractal ones
are built on their integer grid (3^L or 4^L) and only then scaled, so they are exactly
simple. Spec strings (``"vicsek:3"``) are parsed by :mod:`meshes.spec`.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from meshes.base import Base
from meshes.errors import GeometryError, InputError
from meshes.generator import koch_base
from meshes.validate import check_vertex_budget, make_base

__all__ = [
    "KOCH_GENERATOR",
    "MINKOWSKI_GENERATOR",
    "convex",
    "disk",
    "koch",
    "koch_quadratic",
    "koch_quadratic_generator",
    "lshape",
    "minkowski",
    "rect",
    "square",
    "vicsek",
    "vicsek_vertex_count",
]

#: Unit-segment generator of the quadratic Koch ("Minkowski sausage") curve, 8 segments of
#: length 1/4, :math:`D = \ln 8 / \ln 4 = 3/2`; positive y is outward.
MINKOWSKI_GENERATOR = tuple(
    (Fraction(x, 4), Fraction(y, 4)) for x, y in [(0, 0), (1, 0), (1, 1), (2, 1), (2, 0), (2, -1), (3, -1), (3, 0), (4, 0)]
)

#: Unit-segment generator of the triangular Koch snowflake, 4 segments of length 1/3,
#: :math:`D = \ln 4 / \ln 3`; the bump points outward.
KOCH_GENERATOR = ((0.0, 0.0), (1 / 3, 0.0), (0.5, math.sqrt(3) / 6), (2 / 3, 0.0), (1.0, 0.0))

_UNIT_SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.int64)


def _level(level, family: str) -> int:
    if isinstance(level, bool) or not isinstance(level, (int, np.integer)) or level < 0:
        raise InputError(f"{family}: level must be an integer >= 0, got {level!r}")
    return int(level)


def square() -> Base:
    """The unit square (integer form with denominator 1)."""
    return make_base(_UNIT_SQUARE, name="square")


def rect(width, height) -> Base:
    """A ``width`` x ``height`` rectangle, scaled so the longer side is 1.

    Integer sides keep an integer form.
    """
    for v, what in ((width, "width"), (height, "height")):
        if not (isinstance(v, (int, float, np.integer, np.floating)) and math.isfinite(v) and v > 0):
            raise InputError(f"rect: {what} must be a positive finite number, got {v!r}")
    name = f"rect:{width:g}:{height:g}"
    if float(width).is_integer() and float(height).is_integer():
        w, h = int(width), int(height)
        return make_base(np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=np.int64), name=name)
    w, h = float(width), float(height)
    return make_base(np.array([[0, 0], [w, 0], [w, h], [0, h]]), name=name)


def disk(n: int = 128) -> Base:
    """The regular ``n``-gon inscribed in a circle (vertex 0 on the positive x axis).

    The default 128 sides keep the polygon within :math:`1 - \\cos(\\pi/128) \\approx 3\\times 10^{-4}`
    of the circle while staying cheap to mesh (every polygon edge becomes a mesh edge).
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
        raise InputError(f"disk: the number of sides must be an integer >= 3, got {n!r}")
    check_vertex_budget(int(n), f"disk:{n}")
    t = 2 * np.pi * np.arange(n) / n
    return make_base(np.stack([np.cos(t), np.sin(t)], axis=1), name=f"disk:{n}")


def lshape() -> Base:
    """The L-shaped domain: the 2 x 2 square minus its upper-right quarter (one reflex corner)."""
    ring = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=np.int64)
    return make_base(ring, name="lshape")


def convex(n: int, seed: int) -> Base:
    """A random convex ``n``-gon, reproducible from ``seed``.

    Vertices are ``n`` points on the unit circle at sorted uniform random angles (points on a
    circle are always in convex position, so the polygon is strictly convex).
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
        raise InputError(f"convex: the number of vertices must be an integer >= 3, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"convex: SEED must be an integer >= 0, got {seed!r}")
    check_vertex_budget(int(n), f"convex:{n}:{seed}")
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 2 * np.pi, n))
    if np.any(np.diff(t) == 0):
        raise InputError(f"convex:{n}:{seed}: two random angles coincide; choose another seed")
    return make_base(np.stack([np.cos(t), np.sin(t)], axis=1), name=f"convex:{n}:{seed}")


def vicsek_vertex_count(level: int) -> int:
    """Vertex count of ``vicsek:level`` (straight vertices merged).

    Each level replaces every convex arm end by a cross, :math:`V_L = 5 V_{L-1} - 16` for
    :math:`L \\ge 2`, so

    .. math:: V_0 = 4, \\qquad V_L = 8 \\cdot 5^{L-1} + 4 \\quad (L \\ge 1).
    """
    return 4 if level == 0 else 8 * 5 ** (level - 1) + 4


def _vicsek_cells(level: int) -> np.ndarray:
    cells = np.zeros((1, 2), dtype=np.int64)
    offsets = np.array([[1, 1], [0, 1], [2, 1], [1, 0], [1, 2]], dtype=np.int64)
    for _ in range(level):
        cells = (3 * cells[:, None, :] + offsets[None, :, :]).reshape(-1, 2)
    return cells


def vicsek(level: int) -> Base:
    """The Vicsek cross: the square of side :math:`3^L` keeping, recursively, the centre and the
    four edge-adjacent sub-squares.

    Area :math:`(5/9)^L` of the bounding square, perimeter dimension :math:`\\ln 5 / \\ln 3`;
    integer form on the :math:`3^L` grid. Simple at every level.
    """
    import shapely

    level = _level(level, "vicsek")
    check_vertex_budget(vicsek_vertex_count(level), f"vicsek:{level}")
    cells = _vicsek_cells(level).astype(float)
    boxes = shapely.box(cells[:, 0], cells[:, 1], cells[:, 0] + 1, cells[:, 1] + 1)
    # Integer-valued doubles: the union of edge-adjacent unit boxes is exact.
    union = shapely.coverage_union_all(boxes) if len(boxes) > 1 else boxes[0]
    if union.geom_type != "Polygon" or len(union.interiors):
        raise GeometryError(f"vicsek:{level}: union of sub-squares is a {union.geom_type} (internal error)")
    ring = np.asarray(union.exterior.coords[:-1])
    return make_base(
        np.rint(ring).astype(np.int64),
        name=f"vicsek:{level}",
        similarity_dimension=math.log(5) / math.log(3),
        report_repairs=False,
    )


def minkowski(level: int) -> Base:
    """The quadratic Koch island with the 8-segment generator (Minkowski sausage), :math:`D = 3/2`.

    Unit-square initiator (integer corners), so level L is exact on the :math:`4^L` grid;
    :math:`4 \\cdot 8^L` vertices; the area stays that of the initiator (each generator adds
    and removes the same area).
    """
    level = _level(level, "minkowski")
    return koch_base(_UNIT_SQUARE, MINKOWSKI_GENERATOR, level, name=f"minkowski:{level}")


def koch(level: int) -> Base:
    """The triangular Koch snowflake on an equilateral initiator, :math:`D = \\ln 4/\\ln 3`.

    :math:`3 \\cdot 4^L` vertices; area :math:`\\tfrac{8}{5} - \\tfrac{3}{5}(4/9)^L` times the
    initiator's. No integer form (the geometry needs :math:`\\sqrt 3`).
    """
    level = _level(level, "koch")
    tri = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, math.sqrt(3) / 2]])
    return koch_base(tri, KOCH_GENERATOR, level, name=f"koch:{level}")


def koch_quadratic_generator(bump) -> tuple:
    """The 5-segment quadratic Koch generator: the middle third raised by ``bump`` (outward if positive)."""
    b = Fraction(bump) if not isinstance(bump, float) else Fraction(bump).limit_denominator(10**6)
    if isinstance(bump, float) and float(b) != bump:
        b = bump
    t = Fraction(1, 3)
    return ((0, 0), (t, 0), (t, b), (2 * t, b), (2 * t, 0), (1, 0))


def koch_quadratic(level: int, bump="1/3") -> Base:
    """The quadratic Koch island with the 5-segment generator on a unit-square initiator.

    The middle third of every edge is raised by ``bump``: outward for a positive bump,
    inward for a negative one. A rational bump builds exactly on its grid. ``bump = 1/3``
    gives :math:`D = \\ln 5 / \\ln 3`; at level 3 it is the base of the paper's Figure 1d.

    With ``bump = 1/3`` the island touches itself from level 2 on, at isolated points only:
    the base is then the OGC normal form, one shell plus the pockets of the outside closed
    off by touching bumps as holes (8 at level 2, 72 at level 3, 464 at level 4), and
    ``base.pinches`` lists the touching points. Inward bumps build at every level for
    :math:`|\\mathrm{bump}| < 1/3` (e.g. ``-1/4``); at ``-1/3`` the corner squares hang on
    to the rest by single points from level 1 on, so the interior falls apart and the base
    is refused naming that point.

    Raises
    ------
    InputError
        A bump that is not a number in (-1, 1) other than 0.
    GeometryError
        If the island crosses or overlaps itself (large bumps), naming a point.
    """
    level = _level(level, "koch-quadratic")
    try:
        b = Fraction(bump) if isinstance(bump, (str, int, Fraction)) else float(bump)
    except (ValueError, ZeroDivisionError):
        raise InputError(f"koch-quadratic: BUMP must be a number like 0.25 or -1/4, got {bump!r}") from None
    if not (-1 < float(b) < 1) or b == 0:
        raise InputError(f"koch-quadratic: BUMP must lie strictly between -1 and 1 and not be 0, got {bump!r}")
    name = f"koch-quadratic:{level}" + ("" if b == Fraction(1, 3) else f":{bump}")
    try:
        return koch_base(_UNIT_SQUARE, koch_quadratic_generator(b), level, name=name)
    except GeometryError as exc:
        raise GeometryError(f"{name} is not a valid base: {exc}; use a smaller BUMP") from None
