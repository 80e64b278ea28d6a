"""Property tests of the validating constructor on random integer polygons."""

import numpy as np
import shapely
import shapely.affinity
from hypothesis import given, settings
from hypothesis import strategies as st

import meshes

coords = st.integers(min_value=-20, max_value=20)
point_lists = st.lists(st.tuples(coords, coords), min_size=0, max_size=12)


@settings(max_examples=300, deadline=None)
@given(point_lists)
def test_any_ring_is_a_valid_base_or_a_geometry_error(points):
    try:
        base = meshes.make_base(np.array(points, dtype=np.int64).reshape(-1, 2))
    except meshes.GeometryError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    poly = base.to_shapely()
    assert poly.is_valid and shapely.LinearRing(base.shell).is_ccw
    # The repairs never change the shape: same point set as the input polygon.
    ref = shapely.Polygon(points)
    side = max(np.ptp(np.array(points), axis=0))
    np.testing.assert_allclose(base.area, abs(ref.area) / side**2, rtol=1e-12)
    # Exact comparison in integers: the integer form is the input translated, up to repairs. A
    # ring that touches itself at a point becomes a shell and holes (the OGC normal form, which
    # GEOS's make_valid builds too), so holes count.
    lo = np.array(points).min(axis=0)
    got = shapely.Polygon(base.integer.shell, list(base.integer.holes))
    assert got.is_valid and shapely.equals(got, shapely.make_valid(shapely.affinity.translate(ref, *-lo)))


@st.composite
def star_polygons(draw):
    n = draw(st.integers(3, 24))
    angles = draw(st.lists(st.integers(0, 359), min_size=n, max_size=n, unique=True))
    radii = draw(st.lists(st.integers(5, 40), min_size=n, max_size=n))
    t = np.radians(sorted(angles))
    return np.rint(np.stack([np.cos(t), np.sin(t)], axis=1) * np.array(radii)[:, None] * 10).astype(np.int64)


@settings(max_examples=200, deadline=None)
@given(star_polygons(), st.integers(0, 3), st.booleans())
def test_validation_is_invariant_under_lattice_symmetries(ring, quarter_turns, mirror):
    rot = np.array([[0, -1], [1, 0]], dtype=np.int64)
    other = ring @ np.linalg.matrix_power(rot, quarter_turns).T
    if mirror:
        other = other * np.array([-1, 1])
    results = []
    for r in (ring, other):
        try:
            b = meshes.make_base(r)
            results.append((b.n_vertices, round(2 * b.area * b.integer.denominator**2)))  # 2 A is an integer
        except meshes.GeometryError as exc:
            results.append(type(exc))
    assert results[0] == results[1]


def _weakly_simple_by_geos(ring) -> bool:
    """The acceptance rule, decided by GEOS alone: the ring's repair (make_valid) is one polygon
    with the ring's own signed area (no crossing: every winding number is 0 or 1) and the
    ring's own length (no spike, no stretch traversed twice)."""
    if len(ring) < 3:
        return False
    raw = shapely.Polygon(ring)
    fixed = shapely.make_valid(raw)
    if fixed.geom_type != "Polygon" or fixed.area == 0:
        return False
    closed = np.vstack([ring, ring[:1]]).astype(float)
    length = np.hypot(*np.diff(closed, axis=0).T).sum()
    return abs(abs(raw.area) - fixed.area) <= 1e-9 * fixed.area and abs(length - fixed.length) <= 1e-9 * length


@settings(max_examples=400, deadline=None)
@given(point_lists)
def test_accepted_exactly_when_geos_finds_a_weakly_simple_polygon(points):
    # The validator must not refuse good rings either: accept iff GEOS, an independent
    # implementation, repairs the ring into one valid polygon without changing its area or
    # its boundary; and then our normal form is GEOS-valid and the same point set.
    try:
        base = meshes.make_base(np.array(points, dtype=np.int64).reshape(-1, 2))
        accepted = True
    except meshes.GeometryError:
        accepted = False
    ring = [p for i, p in enumerate(points) if i == 0 or p != points[i - 1]]
    if len(ring) > 1 and ring[0] == ring[-1]:
        ring = ring[:-1]
    good = _weakly_simple_by_geos(np.array(ring, dtype=float).reshape(-1, 2))
    assert accepted == good, (points, accepted, good)
    if accepted:
        poly = shapely.Polygon(base.integer.shell, base.integer.holes)
        assert shapely.is_valid(poly)
        lo = np.array(ring).min(axis=0)
        assert shapely.equals(poly, shapely.affinity.translate(shapely.make_valid(shapely.Polygon(ring)), *-lo))
