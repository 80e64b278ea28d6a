"""Fuzzing the pipeline with random polygons: every stage against an independent twin.

Generators: simple polygons (star, rectilinear, holed, sliver, dyadic), weakly simple ones
(touching themselves at a vertex) and near-degenerate ones (spikes, 1e-7 edges, collinear
runs). Properties: validation agrees with GEOS; the raster matches an exact rational inside
test; ``full_pile`` matches a Dijkstra twin; the distance matches brute force; every l2 ridge
point is equidistant to two boundary features; the mesh tiles the polygon; the FEM error is at
most ``C h``; and nothing raises but the project's own errors.

Two budgets, the same properties: the default suite runs each with a few derandomised examples
(deterministic, under 30 s in all); ``SANDPILE_FUZZ=long`` (or ``-m slow`` for the ``_long``
twins) runs many more. ``pytest --hypothesis-show-statistics`` reports the case counts.
"""

import math
import os

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import lattice
import meshes
from continuum.exact_distance import exact_distance
from meshes.errors import InputError
import naive
from test_hard_cases import C_L1, C_L2

LONG = os.environ.get("SANDPILE_FUZZ") == "long"


def fuzz(short: int, long: int, *, slow: bool = False):
    """Hypothesis settings: ``short`` examples in the default suite, ``long`` in the long profile."""
    n = long if (LONG or slow) else short
    return settings(max_examples=n, deadline=None, derandomize=True, database=None, print_blob=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _twice(prop, short, long, *strategies):
    """The property with the short budget, and a ``slow``-marked twin with the long one."""
    fast = fuzz(short, long)(given(*strategies)(prop))
    slow = pytest.mark.slow(fuzz(short, long, slow=True)(given(*strategies)(prop)))
    return fast, slow


# -- generators ---------------------------------------------------------------------------------

@st.composite
def star(draw, lo=5, hi=40, scale=10):
    """An integer star-shaped polygon: sorted distinct angles, integer radii (simple by construction
    unless rounding folds it: validation decides)."""
    n = draw(st.integers(3, 16))
    angles = draw(st.lists(st.integers(0, 359), min_size=n, max_size=n, unique=True))
    radii = draw(st.lists(st.integers(lo, hi), min_size=n, max_size=n))
    t = np.radians(sorted(angles))
    return np.rint(np.stack([np.cos(t), np.sin(t)], 1) * np.array(radii)[:, None] * scale).astype(np.int64), []


def _rings_of(poly):
    return (np.array(poly.exterior.coords[:-1]), [np.array(h.coords[:-1]) for h in poly.interiors])


@st.composite
def rectilinear(draw):
    """A union of grid cells: an orthogonal polygon, holes allowed, pinches filtered out."""
    k = draw(st.integers(2, 6))
    cells = draw(st.lists(st.tuples(st.integers(0, k - 1), st.integers(0, k - 1)), min_size=1, max_size=k * k,
                          unique=True))
    u = shapely.unary_union([shapely.box(i, j, i + 1, j + 1) for i, j in cells])
    assume(u.geom_type == "Polygon")
    rings = [u.exterior, *u.interiors]
    # simple: no ring touches itself or another ring (a corner-to-corner pinch is weakly simple)
    assume(all(shapely.LinearRing(r).is_simple for r in rings))
    assume(all(not a.intersects(b) for n, a in enumerate(rings) for b in rings[n + 1:]))
    shell, holes = _rings_of(shapely.Polygon(u.exterior, u.interiors))
    return shell.astype(np.int64), [h.astype(np.int64) for h in holes]


@st.composite
def holed(draw):
    """An integer star shell (radii 300-400, angular gaps < 90 degrees, so it holds the disk of
    radius 212) around an axis-aligned rectangular hole inside [-100, 100]^2."""
    n = draw(st.integers(6, 14))
    angles = sorted(draw(st.lists(st.integers(0, 359), min_size=n, max_size=n, unique=True)))
    assume(max(np.diff(angles + [angles[0] + 360])) < 90)
    radii = np.array(draw(st.lists(st.integers(300, 400), min_size=n, max_size=n)))
    t = np.radians(angles)
    shell = np.rint(np.stack([np.cos(t), np.sin(t)], 1) * radii[:, None]).astype(np.int64)
    x0, y0 = draw(st.integers(-100, 80)), draw(st.integers(-100, 80))
    w, h = draw(st.integers(1, 100 - x0)), draw(st.integers(1, 100 - y0))
    hole = np.array([[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]], np.int64)
    return shell, [hole]


@st.composite
def sliver(draw):
    """A quadrilateral 10^6 long and 1 to 30 thick (aspect ratio 1e-6 to 3e-5), integer."""
    a, b = draw(st.integers(1, 30)), draw(st.integers(1, 30))
    skew = draw(st.integers(-1000, 1000))
    return np.array([[0, 0], [10**6, skew], [10**6, skew + a], [0, b]], np.int64), []


@st.composite
def dyadic(draw):
    """A star polygon with coordinates k / 2^m as floats (exact in binary), and its integer twin."""
    shell, _ = draw(star())
    m = draw(st.integers(1, 20))
    return shell.astype(float) / 2.0**m, shell


SIMPLE = st.one_of(star(), rectilinear(), holed(), sliver())


@st.composite
def weakly_simple(draw):
    """A square of side n whose boundary touches itself at points: 1-3 diamond pockets hang by a
    vertex from the bottom edge (one ring passing each pinch twice), and optionally a diamond hole
    given as its own ring hangs by a vertex from the top edge (a hole touching the shell).

    Returns ``(rings, pockets)``: the rings as make_base takes them, and each pocket's
    ``(pinch, half-width)`` in integer coordinates."""
    n = draw(st.integers(8, 40))
    k = draw(st.integers(1, 3))
    ws = draw(st.lists(st.integers(1, 3), min_size=k, max_size=k))
    assume(sum(2 * w + 1 for w in ws) < n - 1 and 2 * max(ws) < n - 2)
    ring, x, pockets = [(0, 0)], 1, []
    for w in ws:  # left to right along the bottom edge, each pocket clockwise, apart from the next
        c = x + w
        ring += [(c, 0), (c - w, w), (c, 2 * w), (c + w, w), (c, 0)]
        pockets.append(((c, 0), w))
        x = c + w + 1
    ring += [(n, 0), (n, n), (0, n)]
    holes = []
    if draw(st.booleans()):
        w = draw(st.integers(1, max(1, n // 4)))
        c = draw(st.integers(w + 1, n - w - 1))
        assume(n - 2 * w > 2 * max(ws) + 1)  # clear of the bottom pockets
        holes.append(np.array([(c, n), (c + w, n - w), (c, n - 2 * w), (c - w, n - w)]))
        pockets.append(((c, n), w))
    return (np.array(ring), holes), pockets


@st.composite
def near_degenerate(draw):
    """A float star polygon (coordinates ~1) with a spike, a 1e-7 edge or a run of collinear points."""
    shell, _ = draw(star())
    p = shell.astype(float) / 400.0
    kind = draw(st.sampled_from(["spike", "spike-thin", "tiny-edge", "collinear"]))
    i = draw(st.integers(0, len(p) - 1))
    a, b = p[i], p[(i + 1) % len(p)]
    mid = (a + b) / 2
    normal = np.array([-(b - a)[1], (b - a)[0]]) / max(np.hypot(*(b - a)), 1e-300)
    if kind == "spike":  # out to a point and back along the same line: zero width
        tip = mid + draw(st.floats(-0.5, 0.5).filter(lambda v: abs(v) > 1e-3)) * normal
        ins = [mid, tip, mid]
    elif kind == "spike-thin":  # a needle 1e-7 wide
        e = (b - a) / max(np.hypot(*(b - a)), 1e-300) * 1e-7
        tip = mid + 0.3 * normal
        ins = [mid - e, tip, mid + e]
    elif kind == "tiny-edge":
        ins = [a + draw(st.sampled_from([1e-7, -1e-7, 3e-8])) * np.array([1.0, draw(st.sampled_from([0.0, 1.0]))])]
    else:
        ins = [a + (b - a) * t for t in np.linspace(0, 1, draw(st.integers(3, 40)))[1:-1]]
    return np.vstack([p[: i + 1], *[np.atleast_2d(q) for q in ins], p[i + 1:]]), []


def _base(rings):
    shell, holes = rings
    try:
        return meshes.make_base(shell, holes)
    except meshes.GeometryError:
        assume(False)


# -- properties ---------------------------------------------------------------------------------

def _validation_agrees_with_geos(rings):
    shell, holes = rings
    poly = shapely.Polygon(shell, holes)
    try:
        base = meshes.make_base(shell, holes)
    except meshes.GeometryError as exc:
        assert "\n" not in str(exc)
        # refused: GEOS must find it invalid too (or of no area once repaired)
        assert not poly.is_valid or poly.area == 0, (shell.tolist(), str(exc))
        return
    out = base.to_shapely()
    assert out.is_valid, explain(out)
    side = max(np.ptp(np.vstack([shell, *holes]), axis=0))
    # accepted: the same point set, normalised (area to round-off of the shoelace sum)
    assert math.isclose(out.area, abs(shapely.make_valid(poly).area) / side**2, rel_tol=1e-12)


def explain(g):
    return shapely.is_valid_reason(g)


test_validation_agrees_with_geos, test_validation_agrees_with_geos_long = _twice(
    _validation_agrees_with_geos, 40, 2000, st.one_of(SIMPLE, weakly_simple().map(lambda c: c[0]), near_degenerate()))


def _raster_is_exact(rings, L):
    base = _base(rings)
    assume(base.integer is not None)
    try:
        mask = lattice.rasterise(base, L, check=False)
    except InputError:
        assume(False)
    np.testing.assert_array_equal(mask, naive.rasterise(base, L))


test_raster_matches_exact_rationals, test_raster_matches_exact_rationals_long = _twice(
    _raster_is_exact, 15, 600, st.one_of(star(), rectilinear(), holed(), sliver()), st.integers(2, 24))


def _as_rational(base):
    """``base`` with an exact integer form of its own float64 vertices (each is k / 2^e): what the
    exact naive raster needs. The float raster must agree with it exactly."""
    from fractions import Fraction
    from types import SimpleNamespace

    fr = [[(Fraction(float(x)), Fraction(float(y))) for x, y in r] for r in base.rings]
    den = max(max(v.denominator for q in r for v in q) for r in fr)
    rings = [np.array([[int(x * den), int(y * den)] for x, y in r], dtype=object) for r in fr]
    return SimpleNamespace(integer=SimpleNamespace(denominator=den, rings=rings))


def _dyadic_as_integer(pair, L):
    floats, ints = pair
    try:
        fb, ib = meshes.make_base(floats), meshes.make_base(ints)
    except meshes.GeometryError:
        assume(False)
    mask = lattice.rasterise(fb, L, check=False)
    # A float base has no integer form: its raster runs in float64, so a centre within round-off of
    # an edge may fall either way. Found by the long profile: the triangle (25, 0), (25, 1), (-3, 25)
    # at L = 2 has site (1, 0) off although its centre is inside the float polygon by ~1e-17 (exact
    # rational test on base.shell). Normalising k / 2^m coordinates by a side that is no power of
    # two also moves an edge by an ulp: a centre exactly on the integer twin's edge (L = 2, 1.6e-17).
    # TODO(geom): an exact raster of float bases (their vertices are rationals k / 2^e); then
    # assert equality with both twins.
    for twin, ref in ((_as_rational(fb), fb), (ib, ib)):
        diff = mask != naive.rasterise(twin, L)
        if diff.any():
            i, j = np.nonzero(diff)
            centres = np.stack([(i + 0.5) / L, (j + 0.5) / L], 1)
            assert exact_distance(ref, centres, "l2").max() <= 1e-15, (i, j)


test_dyadic_floats_rasterise_as_their_integer_twin, test_dyadic_floats_rasterise_as_their_integer_twin_long = \
    _twice(_dyadic_as_integer, 10, 300, dyadic(), st.integers(2, 24))


def _full_pile_of_mask(L, M, z, nb, data):
    mask = np.array(data.draw(st.lists(st.booleans(), min_size=L * M, max_size=L * M)), bool).reshape(L, M)
    np.testing.assert_array_equal(lattice.full_pile(mask, z, nb), naive.full_pile(mask, z, nb))


test_full_pile_matches_the_dijkstra_twin, test_full_pile_matches_the_dijkstra_twin_long = _twice(
    _full_pile_of_mask, 30, 1000, st.integers(1, 9), st.integers(1, 9), st.integers(1, 4), st.sampled_from([4, 8]),
    st.data())


def _full_pile_of_raster(rings, L, nb):
    mask = lattice.rasterise(_base(rings), L, check=False)
    np.testing.assert_array_equal(lattice.full_pile(mask, 2, nb), naive.full_pile(mask, 2, nb))


test_full_pile_of_a_raster_matches_the_dijkstra_twin, test_full_pile_of_a_raster_matches_the_dijkstra_twin_long = \
    _twice(_full_pile_of_raster, 10, 300, SIMPLE, st.integers(4, 20), st.sampled_from([4, 8]))


#: Exact distance against the brute-force twin: both the closed form per segment, evaluated in a
#: different order: round-off of a few operations on coordinates of size 1. Measured at most
#: 1.1e-16 (l2, l1, linf, 90 random bases x 40 points); 1e-14 is about 50 ulps.
DIST_TOL = 1e-14


def _distance_is_brute_force(rings, norm, seed):
    base = _base(rings)
    pts = np.random.default_rng(seed).uniform(-0.1, 1.1, (40, 2))
    np.testing.assert_allclose(exact_distance(base, pts, norm), naive.exact_distance(base, pts, norm), rtol=0,
                               atol=DIST_TOL)


test_distance_matches_brute_force, test_distance_matches_brute_force_long = _twice(
    _distance_is_brute_force, 15, 500, st.one_of(SIMPLE, near_degenerate()), st.sampled_from(["l2", "l1", "linf"]),
    st.integers(0, 2**32 - 1))


#: An l2 ridge point is computed from the integer Voronoi diagram: vertices exact, parabolic arcs
#: sampled on the exact parabola and rounded to float64 (a few ulps of coordinates of size 1):
#: the largest gap between the two nearest features measured on these generators is 5.3e-16
#: (147 cases, median 2.4e-16); 1e-14 is 20 ulps. (Float-only bases, rounded to the 2**-28 grid of
#: ridges_l2.FLOAT_GRID, would need 2e-9: none is generated here.)
RIDGE_TOL = 1e-14


def _ridges_are_equidistant(rings):
    from continuum.exact_ridges import exact_ridges

    base = _base(rings)
    segs = base.segments
    a, u = segs[:, 0], segs[:, 1] - segs[:, 0]
    for r in exact_ridges(base, "l2"):
        for p, d_r in zip(r.points, r.distance):
            t = np.clip(((p - a) * u).sum(1) / (u * u).sum(1), 0, 1)
            near = a + t[:, None] * u
            d = np.hypot(*(near - p).T)
            dmin = d.min()
            assert abs(d_r - dmin) <= RIDGE_TOL, (p, d_r, dmin)
            if dmin < 1e-6:  # an end on the boundary (a convex corner): one feature only
                continue
            # the features at the minimum distance: segment interiors and vertices (a vertex is the
            # end of two segments: it counts once)
            feats = set()
            for k in np.flatnonzero(d <= dmin + RIDGE_TOL):
                q = near[k]
                if np.hypot(*(q - segs[k, 0])) < 1e-12:
                    feats.add(("v", tuple(segs[k, 0])))
                elif np.hypot(*(q - segs[k, 1])) < 1e-12:
                    feats.add(("v", tuple(segs[k, 1])))
                else:
                    feats.add(("s", k))
            assert len(feats) >= 2, (p.tolist(), dmin, feats)


# Slivers (aspect 1e-6..3e-5) are in: the Voronoi edges are clipped to the base before any
# parabola is sampled, so they no longer ask for gigabytes (issue 10, item 4).
test_l2_ridge_points_are_equidistant_to_two_features, test_l2_ridge_points_are_equidistant_to_two_features_long = \
    _twice(_ridges_are_equidistant, 10, 300, st.one_of(star(), rectilinear(), holed(), sliver()))


def _mesh_tiles_the_polygon(rings, h):
    base = _base(rings)
    try:
        m = meshes.mesh(base, h, cache=False)
    except InputError:  # refused up front (too many triangles for a sliver at small h)
        assume(False)
    p, t = m.p, m.t
    e1, e2 = p[:, t[1]] - p[:, t[0]], p[:, t[2]] - p[:, t[0]]
    area = 0.5 * np.abs(e1[0] * e2[1] - e2[0] * e1[1]).sum()
    # Round-off, not relative to the area (a sliver's triangles are long and flat): each cross
    # product errs by a few ulps of |e1| |e2|, the polygon's shoelace sum by a few ulps of its
    # |x_i y_j| terms, and a boundary node Gmsh wrote with 16 digits sits up to an ulp off its edge.
    eps = np.finfo(float).eps
    r = np.vstack(base.rings)
    tol = 4 * eps * (np.hypot(*e1) * np.hypot(*e2)).sum() + 4 * eps * np.abs(r[:, 0] * r[:, 1]).sum() * 2
    assert abs(area - base.area) <= tol, (area, base.area, tol)


test_mesh_area_equals_polygon_area, test_mesh_area_equals_polygon_area_long = _twice(
    _mesh_tiles_the_polygon, 6, 150, SIMPLE, st.sampled_from([0.25, 0.1]))


def _fem_error_is_first_order(rings, h, norm):
    from continuum.fem_error import fem_errors
    from continuum.solve import solve

    base = _base(rings)
    assume(base.area > 0.05)  # a sliver has no interior node at these h: nothing to measure
    try:
        sol = solve(meshes.mesh(base, h, cache=False), norm, 1.0, "hopf-lax")
    except InputError:  # a thin base whose mesh has no interior node: refused, rightly
        assume(False)
    err = fem_errors(sol, base)["linf"]
    # C from the measured hard cases (tests/test_hard_cases.py: the largest linf/h x 1.3); on these
    # generators linf/h measured at most 0.54 (l2, 14 cases) and 0.72 (l1, 15 cases)
    assert err <= (C_L1 if norm == "l1" else C_L2) * h, (err, h, norm)


test_fem_error_is_at_most_c_h, test_fem_error_is_at_most_c_h_long = _twice(
    _fem_error_is_first_order, 4, 100, st.one_of(star(), rectilinear(), holed()), st.sampled_from([0.1, 0.05]),
    st.sampled_from(["l2", "l1"]))


def _only_project_errors(rings):
    """Every stage either works or raises InputError / GeometryError, never anything else."""
    shell, holes = rings
    try:
        base = meshes.make_base(shell, holes)
        lattice.rasterise(base, 16, check=False)
        lattice.full_pile(lattice.rasterise(base, 16, check=False), 2)
        exact_distance(base, np.random.default_rng(0).uniform(0, 1, (50, 2)), "l2")
        meshes.mesh(base, 0.25, cache=False)
    except InputError:  # GeometryError included
        pass


test_no_exception_but_the_projects_own, test_no_exception_but_the_projects_own_long = _twice(
    _only_project_errors, 15, 500, st.one_of(near_degenerate(), sliver(), weakly_simple().map(lambda c: c[0])))


def _weakly_simple_base(case):
    (shell, holes), pockets = case
    base = meshes.make_base(shell, holes)
    assert base.to_shapely().is_valid, explain(base.to_shapely())
    n = int(shell.max())
    # the pockets are holes of the normal form: the area is the square less the diamonds
    assert math.isclose(base.area * n**2, n**2 - sum(2 * w * w for _, w in pockets), rel_tol=1e-14)  # round-off
    assert len(base.holes) == len(pockets)
    assert sorted(map(tuple, (base.integer.pinches * n // base.integer.denominator).tolist())) == sorted(
        p for p, _ in pockets)
    mask = lattice.rasterise(base, 2 * n, check=False)  # 2n: no centre on a pinch (the grid is n)
    np.testing.assert_array_equal(mask, naive.rasterise(base, 2 * n))


test_weakly_simple_polygons_are_pinched_bases, test_weakly_simple_polygons_are_pinched_bases_long = _twice(
    _weakly_simple_base, 10, 300, weakly_simple())
