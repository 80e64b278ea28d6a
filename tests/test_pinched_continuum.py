"""The continuum on bases with pinch points: exact distance, l2 and l1 ridges and valleys at a
bow's waist (two holes touching at a corner) and on the paper's base koch-quadratic."""

import numpy as np
import pytest
import shapely
from numpy.testing import assert_allclose

import naive
from continuum.exact_distance import exact_distance
from continuum.exact_ridges import exact_ridges
from continuum.l1_kinks import l1_valleys
from continuum.valleys import valleys
from meshes import parse_base
from tolerances import EXACT_VS_SHAPELY, ROUNDOFF

PINCHED = {"bow": naive.bow, "koch-quadratic:2": lambda: parse_base("koch-quadratic:2")}


@pytest.mark.parametrize("level", [2, 3])
def test_exact_distance_matches_shapely_on_the_ogc_polygon(level):
    base = parse_base(f"koch-quadratic:{level}")
    poly = base.to_shapely()
    assert poly.is_valid and len(poly.interiors) == len(base.holes) > 0
    rng = np.random.default_rng(level)
    # Random points over the box, and points right next to the pinches (all wedges around them).
    p = np.vstack([rng.uniform(-0.05, 1.05, (20000, 2)),
                   (base.pinches[:, None, :] + rng.uniform(-1e-3, 1e-3, (len(base.pinches), 20, 2))).reshape(-1, 2)])
    want = shapely.distance(poly.boundary, shapely.points(p))
    assert_allclose(exact_distance(base, p, "l2"), want, rtol=0, atol=EXACT_VS_SHAPELY)


@pytest.mark.parametrize("norm", ["l2", "l1"])
@pytest.mark.parametrize("name", PINCHED)
def test_ridges_of_the_two_wedges_end_at_the_pinch(name, norm):
    # Four edges meet at a pinch, leaving two convex 90-degree interior wedges: their two
    # bisectors end at the pinch, and no ridge runs through it.
    base = PINCHED[name]()
    ridges = exact_ridges(base, norm)
    assert len(base.pinches)
    for P in base.pinches:
        ends = 0
        for r in ridges:
            d = np.hypot(*(r.points - P).T)
            if d.min() > ROUNDOFF:
                continue
            assert d[0] <= ROUNDOFF or d[-1] <= ROUNDOFF, f"a ridge runs through the pinch {P}"
            assert d[1:-1].min(initial=np.inf) > ROUNDOFF
            ends += 1
            # The ridge leaves the pinch along a wedge's bisector, a diagonal of the grid.
            far = r.points[-1] if d[0] <= ROUNDOFF else r.points[0]
            u = (far - P) / np.hypot(*(far - P))
            assert_allclose(np.abs(u), [2**-0.5, 2**-0.5], rtol=0, atol=ROUNDOFF)
            assert base.contains(P + 1e-6 * u)
        assert ends == 2, (P, ends)


def _nearest_boundary_points(poly, p):
    lines = shapely.shortest_line(poly.boundary, shapely.points(p))
    return shapely.get_coordinates(lines).reshape(-1, 2, 2)[:, 0]


@pytest.mark.parametrize("name", PINCHED)
def test_nearest_point_map_jumps_across_every_l2_ridge_and_nowhere_else(name):
    # Independent of the ridge code: GEOS's nearest boundary point moves continuously (by at
    # most the step) inside one feature's region, and jumps where two regions with different
    # nearest points meet, i.e. across the medial axis.
    base = PINCHED[name]()
    poly = base.to_shapely()
    lines = shapely.MultiLineString([r.points for r in exact_ridges(base, "l2")])
    n = 397  # prime: samples stay off the 4- and 17-grids
    h = 1.0 / n
    c = (np.arange(n) + 0.5) * h
    X, Y = np.meshgrid(c, c, indexing="ij")
    p = np.column_stack([X.ravel(), Y.ravel()])
    near = _nearest_boundary_points(poly, p).reshape(n, n, 2)
    inside = base.contains(p).reshape(n, n)
    P = p.reshape(n, n, 2)
    jumps = 0
    for axis in (0, 1):
        a = [slice(None)] * 2
        b = [slice(None)] * 2
        a[axis], b[axis] = slice(0, -1), slice(1, None)
        a, b = tuple(a), tuple(b)
        both = inside[a] & inside[b]
        jump = np.hypot(*(near[a] - near[b]).transpose(2, 0, 1)) > 1.5 * h
        mids = shapely.points(0.5 * (P[a] + P[b])[both & jump])
        # nowhere else: every jump lies across a reported ridge (within one step)
        assert shapely.distance(mids, lines).max() <= h
        jumps += int((both & jump).sum())
    assert jumps > n  # the test sees the network
    # across every ridge: at each ridge point farther than 4 steps from the boundary, the
    # nearest points on either side (1.5 steps along the normal) are apart by more than a step
    for r in exact_ridges(base, "l2"):
        t = np.diff(r.points, axis=0)
        t = np.vstack([t, t[-1:]])
        nrm = np.column_stack([-t[:, 1], t[:, 0]]) / np.hypot(*t.T)[:, None]
        far = r.distance > 4 * h
        if not far.any():
            continue
        x, m = r.points[far], nrm[far]
        left, right = _nearest_boundary_points(poly, x + 1.5 * h * m), _nearest_boundary_points(poly, x - 1.5 * h * m)
        assert (np.hypot(*(left - right).T) > h).all()


@pytest.mark.parametrize("name", PINCHED)
def test_no_valley_at_a_convex_pinch(name):
    # Each ring's corner at the waist is reflex on its own, but the interior wedges there are
    # convex: the pile rises into the pinch, so it is no valley (l2 or l1).
    base = PINCHED[name]()
    pinch = {tuple(p) for p in base.pinches.tolist()}
    for norm in ("l2", "l1"):
        vs = valleys(base, norm)
        assert vs and not any(tuple(v.point.tolist()) in pinch for v in vs)
    assert not any(tuple(v.corner.tolist()) in pinch for v in l1_valleys(base))
    # Every valley is a true reflex corner: inside its wedge, close to it, the distance is the
    # distance to the corner.
    rng = np.random.default_rng(0)
    for v in valleys(base, "l2"):
        ang = np.arctan2(*v.wedge[0][::-1]) + rng.uniform(0.05, 0.95, 10) * v.opening
        r = rng.uniform(1e-4, 1e-3, 10)
        p = v.point + r[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
        assert_allclose(exact_distance(base, p, "l2"), np.hypot(*(p - v.point).T), rtol=0, atol=ROUNDOFF)


@pytest.mark.parametrize("name", PINCHED)
def test_l1_valleys_are_convex_kinks_on_pinched_bases(name):
    base = PINCHED[name]()
    vs = l1_valleys(base)
    assert vs
    for v in vs:
        u, c, T = v.direction, v.corner, v.length
        t = T * np.array([0.2, 0.5, 0.8])
        assert_allclose(exact_distance(base, c + t[:, None] * u, "l1"), t, rtol=0, atol=ROUNDOFF)
