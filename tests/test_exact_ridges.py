"""Exact ridge networks: closed forms (square, rectangle, regular polygon, L-shape), the
bisector slope k sin(phi/2), soundness (every ridge point is equidistant from its two
features) and completeness (every concave kink of d found on a grid lies on a ridge)."""

import numpy as np
import pytest
import shapely
from numpy.testing import assert_allclose

import naive
from continuum.exact_distance import exact_distance
from continuum.exact_ridges import Feature, exact_ridges
from meshes import Base, InputError, parse_base
from tolerances import FLOAT_GRID_RIDGE_DISTANCE, ROUNDOFF

ORD = {"l2": 2, "l1": 1}
RIDGE_NORMS = ["l2", "l1"]


def _feature_distance(base, f, x, norm):
    seg = base.segments
    if f.kind == "vertex":
        return np.linalg.norm(x - seg[f.index, 0], ord=ORD[norm], axis=1)
    a, b = seg[f.index]
    return np.array([naive.seg_dist(p, a, b, norm) for p in x])


def _ridge_lines(ridges):
    return shapely.MultiLineString([r.points for r in ridges])


def _segments_of(ridges):
    return sorted(tuple(sorted(map(tuple, np.round(r.points[[0, -1]], 12).tolist()))) for r in ridges)


@pytest.mark.parametrize("norm", RIDGE_NORMS)
def test_square_ridges_are_the_diagonals_with_slope_k_over_sqrt2(norm):
    ridges = exact_ridges(naive.square(), norm)
    lines = _ridge_lines(ridges)
    diagonals = shapely.MultiLineString([[(0, 0), (1, 1)], [(0, 1), (1, 0)]])
    assert shapely.hausdorff_distance(lines, diagonals) < ROUNDOFF
    k = 0.7  # any k: h = k d, so the slope along the ridge scales with k
    for r in ridges:
        h = r.height(k)
        assert_allclose(r.heights * k, h, rtol=ROUNDOFF)
        slope = abs(h[-1] - h[0]) / r.length
        assert_allclose(slope, k / np.sqrt(2), rtol=ROUNDOFF)
        assert_allclose(r.angle, np.pi / 2, rtol=ROUNDOFF)


@pytest.mark.parametrize("norm", RIDGE_NORMS)
def test_rectangle_medial_axis(norm):
    # rect 5 x 2 scaled to 1 x 0.4: four corner bisectors meeting the mid-line at x = 0.2, 0.8.
    ridges = exact_ridges(naive.rect(5, 2), norm)
    want = shapely.MultiLineString([
        [(0, 0), (0.2, 0.2)], [(0, 0.4), (0.2, 0.2)], [(1, 0), (0.8, 0.2)], [(1, 0.4), (0.8, 0.2)],
        [(0.2, 0.2), (0.8, 0.2)],
    ])
    assert shapely.hausdorff_distance(_ridge_lines(ridges), want) < ROUNDOFF


@pytest.mark.parametrize("n", [3, 5, 6, 9])
def test_regular_polygon_spokes_rise_with_slope_k_sin_half_angle(n):
    # Interior angle phi = pi (n - 2) / n; along the bisector of a corner d = s sin(phi / 2).
    # The polygon is a float base rounded to the 2**-28 grid, so vertices move by 2**-29.
    base = naive.regular_polygon(n)
    ridges = exact_ridges(base, "l2")
    grid_tol = 8 * 2.0**-29  # a few vertex displacements, propagated through a bisector
    centre = np.array([0.5, 0.5])
    spokes = [r for r in ridges if r.length > 1e-6]
    assert len(spokes) == n
    phi = np.pi * (n - 2) / n
    for r in spokes:
        corner, mid = (r.points[0], r.points[-1]) if r.distance[0] < r.distance[-1] else (r.points[-1], r.points[0])
        assert np.min(np.linalg.norm(base.shell - corner, axis=1)) < grid_tol
        assert np.linalg.norm(mid - centre) < grid_tol
        assert_allclose(abs(r.distance[-1] - r.distance[0]) / r.length, np.sin(phi / 2), rtol=0, atol=grid_tol * 4)
        assert_allclose(r.angle, np.pi - phi, atol=1e-7)


def test_lshape_l2_network():
    # Reflex vertex (1/2, 1/2): two parabolic arcs from (1/2, 1/4) and (1/4, 1/2) to the
    # junction on the diagonal where x = |(x, x) - (1/2, 1/2)|, i.e. x = 1 - 1/sqrt(2).
    ridges = exact_ridges(naive.lshape(), "l2")
    arcs = [r for r in ridges if any(f.kind == "vertex" for f in r.features)]
    assert len(arcs) == 2
    j = 1 - 1 / np.sqrt(2)
    for r in arcs:
        assert Feature("vertex", 3) in r.features
        ends = r.points[[0, -1]]
        assert np.any(np.all(np.abs(ends - j) < ROUNDOFF, axis=1))
        # On the arc: distance to the vertex == distance to the side == d.
        assert_allclose(np.hypot(*(r.points - 0.5).T), r.distance, rtol=0, atol=ROUNDOFF)
        assert np.hypot(*np.diff(r.points, axis=0).T).max() <= 1e-3  # max_step, along the arc
    assert len(ridges) == 9


def test_lshape_l1_network():
    # In the reflex corner's quadrant the l1 distance to the corner (1/2, 1/2) is
    # 1 - x - y; it meets d = y on x + 2 y = 1 and d = x on 2 x + y = 1, both ending at the
    # junction (1/3, 1/3) on the diagonal (l2: 1 - 1/sqrt(2)) and at (1/2, 1/4), (1/4, 1/2).
    ridges = exact_ridges(naive.lshape(), "l1")
    want = shapely.MultiLineString([
        [(0, 0), (1 / 3, 1 / 3)], [(1 / 3, 1 / 3), (0.5, 0.25)], [(1 / 3, 1 / 3), (0.25, 0.5)],
        [(0.5, 0.25), (0.75, 0.25)], [(0.75, 0.25), (1, 0)], [(0.75, 0.25), (1, 0.5)],
        [(0.25, 0.5), (0.25, 0.75)], [(0.25, 0.75), (0, 1)], [(0.25, 0.75), (0.5, 1)],
    ])
    # The ends are snapped to the exact corners / triple points of the affine pieces.
    assert shapely.hausdorff_distance(_ridge_lines(ridges), want) < ROUNDOFF
    assert len(ridges) == 9
    wedge = [r for r in ridges if Feature("vertex", 3) in r.features]
    assert len(wedge) == 2


@pytest.mark.parametrize("norm", RIDGE_NORMS)
@pytest.mark.parametrize("make", [naive.lshape, naive.square_with_hole, lambda: naive.minkowski(2), lambda: naive.regular_polygon(7),
                                  naive.bow, lambda: parse_base("koch-quadratic:2")])
def test_ridges_are_sound(norm, make):
    # Every ridge point is at the boundary distance from both of its features, and the
    # features' gradients differ there (a turning angle > 0).
    base = make()
    ridges = exact_ridges(base, norm)
    assert ridges
    tol = ROUNDOFF if base.integer is not None else 8 * 2.0**-29
    dtol = ROUNDOFF if base.integer is not None or norm != "l2" else FLOAT_GRID_RIDGE_DISTANCE
    for r in ridges:
        assert_allclose(r.distance, exact_distance(base, r.points, norm), rtol=0, atol=dtol)
        sub = np.unique(np.linspace(0, len(r.points) - 1, 9).astype(int))  # the naive twin is slow
        for f in r.features:
            assert_allclose(_feature_distance(base, f, r.points[sub], norm), r.distance[sub], rtol=0, atol=tol)
        assert r.angle.max() > 1e-6
        n = len(r.points)
        assert base.contains(0.5 * (r.points[(n - 1) // 2] + r.points[n // 2]))


@pytest.mark.parametrize("norm", RIDGE_NORMS)
@pytest.mark.parametrize("make", [naive.lshape, naive.square_with_hole, lambda: naive.minkowski(2), lambda: naive.regular_polygon(7),
                                  naive.bow, lambda: parse_base("koch-quadratic:2")])
def test_ridges_are_complete(norm, make):
    # Along a grid edge p-q, d is a minimum of convex pieces (affine, or cones at vertices),
    # so d(mid) > (d(p) + d(q)) / 2 only if a concave kink -- a ridge -- crosses p-q. Every
    # such edge must lie within one grid step of the network.
    base = make()
    n = 301  # not a divisor of the construction grid, so samples fall elsewhere
    h = 1.0 / n
    c = (np.arange(n) + 0.5) * h
    X, Y = np.meshgrid(c, c, indexing="ij")
    p = np.column_stack([X.ravel(), Y.ravel()])
    lines = _ridge_lines(exact_ridges(base, norm))
    for step in ([h, 0.0], [0.0, h]):
        q = p + step
        ok = base.contains(p) & base.contains(q)
        pp, qq = p[ok], q[ok]
        dp, dq, dm = (exact_distance(base, z, norm) for z in (pp, qq, 0.5 * (pp + qq)))
        kink = dm > 0.5 * (dp + dq) + 1e-9
        assert kink.any()
        mids = shapely.points(0.5 * (pp[kink] + qq[kink]))
        gap = shapely.distance(mids, lines)
        assert gap.max() <= h, f"{kink.sum()} kinks, worst {gap.max():.3g} from a ridge"


def test_min_angle_prunes_polygonised_circle_spokes():
    base = naive.regular_polygon(256)
    all_ = exact_ridges(base, "l2")
    # Float base: vertices rounded to the 2**-28 grid (moved by 2**-29), ends within a few moves.
    grid_tol = 8 * 2.0**-29

    def spokes_at_each_vertex(ridges):
        ends = np.array([[r.points[0], r.points[-1]] for r in ridges]).reshape(-1, 2)
        return np.array([(np.hypot(*(ends - v).T) <= grid_tol).sum() for v in base.shell])

    # One spoke (a bisector of two adjacent sides) ends at every vertex.
    np.testing.assert_array_equal(spokes_at_each_vertex(all_), 1)
    # The spokes turn grad d by the exterior angle 2 pi / 256 only; what is left after the
    # pruning are the short bisectors of non-adjacent sides near the centre.
    kept = exact_ridges(base, "l2", min_angle=2 * np.pi / 256 + 1e-6)
    assert kept and not spokes_at_each_vertex(kept).any()
    assert all(np.abs(r.points - 0.5).max() < 1e-3 for r in kept)


@pytest.mark.parametrize("norm", ["l1", "l2"])
def test_network_is_built_once_per_base_and_sampling(norm, monkeypatch):
    import continuum.ridges_l1
    import continuum.ridges_l2

    base = naive.lshape()
    first = exact_ridges(base, norm)
    mod = continuum.ridges_l1 if norm == "l1" else continuum.ridges_l2
    monkeypatch.setattr(mod, f"ridges_{norm}", lambda *a: pytest.fail("the network was built again"))
    again = exact_ridges(base, norm)
    assert again is not first and [r.points.tolist() for r in again] == [r.points.tolist() for r in first]
    again.clear()  # a caller's list is its own
    assert len(exact_ridges(base, norm)) == len(first)
    angle = 0.5 * max(float(r.angle.max()) for r in first)
    kept = exact_ridges(base, norm, min_angle=angle)
    assert 0 < len(kept) < len(first)  # the filter from the kept network keeps some, drops others
    assert kept == [r for r in first if r.angle.max() > angle]


def test_bad_input():
    with pytest.raises(InputError, match="norm"):
        exact_ridges(naive.square(), "l3")
    with pytest.raises(InputError, match="Base"):
        exact_ridges(3.5)  # a spec string is a base now (meshes.as_base); a number is not
    with pytest.raises(InputError, match="max_step"):
        exact_ridges(naive.square(), max_step=0.0)
    clash = Base("clash", np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1e-12], [1.0, 1.0], [0.0, 1.0]]))
    with pytest.raises(InputError, match="coincide"):
        exact_ridges(clash)


@pytest.mark.parametrize("norm", RIDGE_NORMS)
@pytest.mark.parametrize("spec", ["vicsek:2", "disk:48", "koch:2"])
def test_parsed_families_ridges_are_sound(norm, spec):
    # Float bases (disk, koch) take the rounded-to-2**-28 path for l2.
    import meshes

    base = meshes.parse_base(spec)
    ridges = exact_ridges(base, norm)
    tol = ROUNDOFF if base.integer is not None else 8 * 2.0**-29
    dtol = ROUNDOFF if base.integer is not None or norm != "l2" else FLOAT_GRID_RIDGE_DISTANCE
    pts = np.concatenate([r.points[[0, -1]] for r in ridges])
    assert_allclose(np.concatenate([r.distance[[0, -1]] for r in ridges]), exact_distance(base, pts, norm),
                    rtol=0, atol=dtol)
    for r in ridges[:: max(1, len(ridges) // 25)]:
        for f in r.features:
            assert_allclose(_feature_distance(base, f, r.points[[0, -1]], norm), r.distance[[0, -1]], rtol=0, atol=tol)


@pytest.mark.parametrize("spec", ["minkowski:1", "koch:2", "disk:48"])
def test_l1_network_does_not_depend_on_the_sample_grid(spec):
    # The sample grid only finds the ridges; their lines are solved exactly and their ends
    # bisected, so two grids that both cross every ridge give the same network.
    import meshes

    base = meshes.parse_base(spec)
    coarse, fine = (exact_ridges(base, "l1", grid=n) for n in (128, 512))
    assert len(coarse) == len(fine)
    a, b = _ridge_lines(coarse), _ridge_lines(fine)
    assert shapely.hausdorff_distance(a, b) < ROUNDOFF
    assert_allclose(a.length, b.length, rtol=ROUNDOFF)


def test_thin_sliver_ridges_are_clipped_before_sampling():
    # A fuzzed sliver (aspect about 3e-5): its far Voronoi edges outside the base once made
    # the parabola sampler ask for 193 GiB. Clipping to the base first bounds the work by the
    # base's size and max_step (tracemalloc sees numpy's allocations).
    import tracemalloc

    import meshes

    base = meshes.make_base(np.array([[668580, 30], [22633, 1], [0, 0], [684990, 3], [1000000, 11], [861050, 14]]))
    tracemalloc.start()
    try:
        ridges = exact_ridges(base, "l2")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert ridges and peak < 32 * 2**20
    for r in ridges:
        assert_allclose(r.distance, exact_distance(base, r.points, "l2"), rtol=0, atol=ROUNDOFF)
    # A max_step too small for the network is refused with the estimate, before sampling.
    with pytest.raises(InputError, match=r"samples at max_step = 1e-09, more than the limit"):
        exact_ridges(naive.lshape(), "l2", max_step=1e-9)
