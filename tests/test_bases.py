"""The named families: validity across levels, vertex counts and areas against closed forms."""

import math
from fractions import Fraction

import numpy as np
import pytest
import shapely
from numpy.testing import assert_allclose

import meshes
import naive
from meshes.families import vicsek_vertex_count
from tolerances import ROUNDOFF

LEVELS = range(5)


def _check_normalised(base):
    """The contract every base satisfies, whatever the family."""
    xmin, ymin, xmax, ymax = base.bounds
    assert (xmin, ymin) == (0.0, 0.0)
    assert max(xmax, ymax) == 1.0
    poly = base.to_shapely()
    assert poly.is_valid and poly.exterior.is_simple
    assert shapely.LinearRing(base.shell).is_ccw
    assert all(not shapely.LinearRing(h).is_ccw for h in base.holes)
    # No repeated or straight vertices survive construction, except where an edge is split
    # at a pinch (the touching vertex of another ring lies on it).
    pinch = {tuple(p) for p in base.pinches.tolist()}
    n_straight = 0
    for r in base.rings:
        a = r - np.roll(r, 1, axis=0)
        b = np.roll(r, -1, axis=0) - r
        straight = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] == 0
        assert all(tuple(p) in pinch for p in r[straight].tolist())
        n_straight += int(straight.sum())
    assert len(base.reflex_vertices) + len(base.convex_vertices) + n_straight == base.n_vertices
    # Every pinch is a vertex of at least two rings of the normal form.
    for p in base.pinches:
        assert sum(bool(np.all(r == p, axis=1).any()) for r in base.rings) >= 2
    if base.integer is not None:
        for ri, rf in zip(base.integer.rings, base.rings):
            assert ri.dtype == np.int64
            np.testing.assert_array_equal(rf, ri / base.integer.denominator)
        assert base.integer.shell.min(axis=0).tolist() == [0, 0]
        assert base.integer.shell.max() == base.integer.denominator


@pytest.mark.parametrize("level", LEVELS)
def test_vicsek_counts_and_area(level):
    base = meshes.parse_base(f"vicsek:{level}")
    _check_normalised(base)
    assert base.integer.denominator == 3**level
    assert base.n_vertices == vicsek_vertex_count(level)
    assert naive.area(base.integer.rings, base.integer.denominator) == Fraction(5, 9) ** level  # exact on the 3^L grid
    assert_allclose(base.area, (5 / 9) ** level, rtol=ROUNDOFF)
    # 4 * 5^L cell edges less the 5^L - 1 shared ones counted twice (A_L = 5 A_{L-1} + 4).
    assert_allclose(base.perimeter, (2 * 5**level + 2) / 3**level, rtol=ROUNDOFF)
    assert base.similarity_dimension == pytest.approx(math.log(5) / math.log(3), rel=1e-15)


@pytest.mark.parametrize("family", ["vicsek", "minkowski"])
@pytest.mark.parametrize("level", [1, 2, 3])
def test_families_are_their_hand_built_twins(family, level):
    # The same point set as the tests' independent construction (union of cells, turtle walk),
    # on the same integer grid.
    base = meshes.parse_base(f"{family}:{level}")
    twin = getattr(naive, family)(level)
    assert base.integer.denominator == twin.integer.denominator
    assert naive.area(base.integer.rings, base.integer.denominator) == naive.area(twin.integer.rings,
                                                                                 twin.integer.denominator)
    assert base.to_shapely().symmetric_difference(twin.to_shapely()).area == 0


def _area_over_perimeter2(area_initiator, perim_initiator, area_growth, perim_factor, level):
    return area_growth(level) * area_initiator / (perim_initiator * perim_factor**level) ** 2


@pytest.mark.parametrize("level", LEVELS)
def test_minkowski_counts_and_area(level):
    base = meshes.parse_base(f"minkowski:{level}")
    _check_normalised(base)
    # 4 * 8^L generator vertices, less the straight one in the middle of every generator
    # of every level: 4 (8^L - 1) / 7 of them.
    assert base.n_vertices == 4 * 8**level - 4 * (8**level - 1) // 7
    # Outward excursion sum_k 4^-k on both sides of the unit initiator.
    bbox = Fraction(1) + 2 * (1 - Fraction(1, 4**level)) / 3
    assert Fraction(base.integer.denominator, 4**level) == bbox
    assert naive.area(base.integer.rings, base.integer.denominator) == 1 / bbox**2  # the generator adds and removes equal areas
    assert_allclose(base.perimeter, 4 * 2**level / float(bbox), rtol=ROUNDOFF)
    assert base.similarity_dimension == pytest.approx(1.5, rel=1e-14)


@pytest.mark.parametrize("level", LEVELS)
def test_koch_snowflake_counts_and_area(level):
    base = meshes.parse_base(f"koch:{level}")
    _check_normalised(base)
    assert base.integer is None
    assert base.n_vertices == 3 * 4**level
    # Scale-free check: area / perimeter^2 against A_L = (sqrt3/4)(8/5 - 3/5 (4/9)^L), P_L = 3 (4/3)^L.
    a = math.sqrt(3) / 4 * (8 / 5 - 3 / 5 * (4 / 9) ** level)
    p = 3 * (4 / 3) ** level
    assert_allclose(base.area / base.perimeter**2, a / p**2, rtol=1e3 * ROUNDOFF)  # float construction: 4^L sums
    assert base.similarity_dimension == pytest.approx(math.log(4) / math.log(3), rel=1e-14)


@pytest.mark.parametrize("bump", ["1/4", "1/5", "0.3"])
@pytest.mark.parametrize("level", LEVELS)
def test_koch_quadratic_small_bump(level, bump):
    base = meshes.parse_base(f"koch-quadratic:{level}:{bump}")
    _check_normalised(base)
    assert base.integer is not None  # rational bump: exact grid
    b = Fraction(bump)
    assert base.n_vertices == 4 * 5**level
    # Level k adds b/3 * (sum of squared edge lengths of level k-1); that sum is multiplied by
    # (3/9 + 2 b^2) per level. Perimeter: 4 (1 + 2b)^L. Both in initiator units.
    s, area = Fraction(4), Fraction(1)
    for _ in range(level):
        area += b / 3 * s
        s *= Fraction(1, 3) + 2 * b * b
    perim = 4 * (1 + 2 * b) ** level
    assert_allclose(base.area / base.perimeter**2, float(area / perim**2), rtol=10 * ROUNDOFF)
    d = base.similarity_dimension
    assert_allclose(3 * (1 / 3) ** d + 2 * float(b) ** d, 1.0, rtol=ROUNDOFF)


def _raw_koch_quadratic(level, bump):
    return meshes.iterate_generator(np.array([[0, 0], [1, 0], [1, 1], [0, 1]]),
                                    meshes.families.koch_quadratic_generator(bump), level)


@pytest.mark.parametrize("level, holes", [(0, 0), (1, 0), (2, 8), (3, 72), (4, 464)])
def test_koch_quadratic_default_bump_builds_with_pinches(level, holes):
    # The paper's base: bump 1/3 touches itself at isolated points from level 2 on. The normal
    # form is checked against an independent construction of the raw self-touching ring.
    base = meshes.parse_base(f"koch-quadratic:{level}")
    _check_normalised(base)
    assert len(base.holes) == holes
    assert len(base.pinches) == holes  # each pocket is closed off at one point
    assert base.integer.pinches.dtype == np.int64
    np.testing.assert_array_equal(base.pinches, base.integer.pinches / base.integer.denominator)
    assert base.similarity_dimension == pytest.approx(math.log(5) / math.log(3), rel=1e-14)
    ring, _ = _raw_koch_quadratic(level, "1/3")
    lo, side = ring.min(axis=0), (ring.max(axis=0) - ring.min(axis=0)).max()
    assert side == base.integer.denominator
    # (1) the shoelace of the raw ring, exact: pockets run clockwise and subtract themselves
    raw_area = naive.area([ring - lo], side)
    ours = naive.area(base.integer.rings, side)
    assert ours == raw_area
    assert_allclose(base.area, float(raw_area), rtol=10 * ROUNDOFF)
    # (2) GEOS's own repair of the raw ring is the same point set
    fixed = shapely.make_valid(shapely.Polygon((ring - lo) / side))
    assert fixed.geom_type == "Polygon" and len(fixed.interiors) == holes
    assert shapely.equals(fixed, base.to_shapely())
    # (3) the closed form of the small-bump test holds for bump 1/3 too (shoelace is additive)
    b, s, area = Fraction(1, 3), Fraction(4), Fraction(1)
    for _ in range(level):
        area += b / 3 * s
        s *= Fraction(1, 3) + 2 * b * b
    assert raw_area == area / Fraction(side, 3**level) ** 2
    # The touching points are exactly where the raw ring meets itself.
    keys, counts = np.unique(ring, axis=0, return_counts=True)
    raw_pinches = keys[counts > 1] - lo
    line = shapely.LinearRing(ring)
    assert {tuple(p) for p in raw_pinches.tolist()} <= {tuple(p) for p in base.integer.pinches.tolist()}
    for p in base.integer.pinches + lo:
        assert line.distance(shapely.Point(*p)) == 0


@pytest.mark.parametrize("bump", ["-1/4", "-1/5", "-0.3"])
@pytest.mark.parametrize("level", LEVELS)
def test_koch_quadratic_inward_bumps(level, bump):
    base = meshes.parse_base(f"koch-quadratic:{level}:{bump}")
    _check_normalised(base)
    assert base.n_vertices == 4 * 5**level
    ring, _ = _raw_koch_quadratic(level, bump)
    lo, side = ring.min(axis=0), (ring.max(axis=0) - ring.min(axis=0)).max()
    assert naive.area(base.integer.rings, side) == naive.area([ring - lo], side)
    d = base.similarity_dimension
    assert_allclose(3 * (1 / 3) ** d + 2 * abs(float(Fraction(bump))) ** d, 1.0, rtol=ROUNDOFF)


@pytest.mark.parametrize("level", [1, 2, 3])
def test_koch_quadratic_inward_third_falls_apart(level):
    # Inward bumps of 1/3 leave the corner squares joined to the rest by single points.
    with pytest.raises(meshes.GeometryError) as err:
        meshes.parse_base(f"koch-quadratic:{level}:-1/3")
    msg = str(err.value)
    assert "falls apart into pieces joined only at points, at (" in msg and "smaller BUMP" in msg
    ring, _ = _raw_koch_quadratic(level, "-1/3")
    x, y = (float(v) for v in msg.split("points, at (")[1].split(")")[0].split(","))
    assert shapely.LinearRing(ring).distance(shapely.Point(x, y)) == 0


@pytest.mark.parametrize(
    "spec, area, n",
    [
        ("square", 1.0, 4),
        ("rect:2:1", 0.5, 4),
        ("rect:1:4", 0.25, 4),
        ("rect:1.5:1", 1 / 1.5, 4),
        ("lshape", 0.75, 6),
        ("disk:6", 3 * math.sqrt(3) / 8, 6),  # hexagon of circumradius 1/2 (width 2R = 1)
    ],
)
def test_simple_shapes(spec, area, n):
    base = meshes.parse_base(spec)
    _check_normalised(base)
    assert base.name == spec
    assert base.n_vertices == n
    assert_allclose(base.area, area, rtol=ROUNDOFF)


def test_square_lshape_integer_rect_have_integer_forms():
    assert meshes.parse_base("square").integer.denominator == 1
    assert meshes.parse_base("lshape").integer.denominator == 2
    assert meshes.parse_base("rect:3:2").integer.denominator == 3
    assert meshes.parse_base("rect:1.5:1").integer is None
    assert len(meshes.parse_base("lshape").reflex_vertices) == 1


def test_disk_default_and_area():
    base = meshes.parse_base("disk")
    _check_normalised(base)
    n = base.n_vertices
    assert n == 128
    # A regular n-gon of circumradius 1/2 (n divisible by 4: the bbox is the circle's).
    assert_allclose(base.area, n / 2 * 0.25 * math.sin(2 * math.pi / n), rtol=ROUNDOFF)


@pytest.mark.parametrize("n", [3, 4, 10, 50])
def test_convex_is_reproducible_and_convex(n):
    a, b = meshes.parse_base(f"convex:{n}:7"), meshes.parse_base(f"convex:{n}:7")
    np.testing.assert_array_equal(a.shell, b.shell)
    _check_normalised(a)
    assert a.n_vertices == n and len(a.reflex_vertices) == 0
    assert not np.array_equal(a.shell, meshes.parse_base(f"convex:{n}:8").shell)


def test_generic_generator_api():
    # A straight generator leaves the square unchanged (D = 1 by definition).
    init = np.array([[0, 0], [1, 0], [1, 1], [0, 1]])
    ring, den = meshes.iterate_generator(init, [(0, 0), ("1/2", 0), (1, 0)], 3)
    assert den == 8 and len(ring) == 32
    lshape = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]])
    base = meshes.koch_base(lshape, meshes.families.koch_quadratic_generator("1/5"), 3)
    _check_normalised(base)
    assert base.integer is not None and base.n_vertices == 6 * 5**3
    assert_allclose(meshes.generator_similarity_dimension(meshes.families.KOCH_GENERATOR),
                    math.log(4) / math.log(3), rtol=1e-14)
