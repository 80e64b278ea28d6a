"""Exact boundary distance: kernels against slow twins, the bucket search against brute force,
l2 against shapely, and all norms against closed forms."""

import numpy as np
import pytest
import shapely
from numpy.testing import assert_allclose, assert_array_equal

import meshes
import naive
from continuum import _kernels
from continuum.exact_distance import SegmentIndex, exact_distance, nearest_segment
from meshes import Base, InputError
from tolerances import EXACT_VS_SHAPELY, ROUNDOFF

NORMS = ("l2", "l1", "linf")


def _brute(base, pts, norm):
    pts = np.ascontiguousarray(pts, dtype=float)
    out = np.empty(len(pts))
    arg = np.empty(len(pts), dtype=np.int64)
    segs = np.ascontiguousarray(base.segments.reshape(-1, 4))
    _kernels.brute_force(_kernels.NORM_CODES[norm], pts, segs, out, arg)
    return out, arg


@pytest.mark.parametrize("norm", NORMS)
def test_segment_kernel_matches_naive(rng, norm):
    # Random segments, with axis-aligned, diagonal and zero-length ones mixed in, since those
    # are the degenerate branches of the breakpoint formulas.
    segs = rng.uniform(-1, 2, size=(300, 2, 2))
    segs[::5, 1, 1] = segs[::5, 0, 1]  # horizontal
    segs[1::5, 1, 0] = segs[1::5, 0, 0]  # vertical
    segs[2::5, 1] = segs[2::5, 0] + rng.uniform(-1, 1, size=(60, 1))  # slope +1
    segs[3::7, 1] = segs[3::7, 0]  # a point
    pts = rng.uniform(-1, 2, size=(300, 2))
    code = _kernels.NORM_CODES[norm]
    got = [_kernels.seg_dist(code, *p, *s.ravel()) for p, s in zip(pts, segs)]
    want = [naive.seg_dist(p, s[0], s[1], norm) for p, s in zip(pts, segs)]
    assert_allclose(got, want, rtol=0, atol=ROUNDOFF)


@pytest.mark.parametrize("norm", NORMS)
@pytest.mark.parametrize("make", [lambda: naive.minkowski(2), naive.lshape, naive.square_with_hole, lambda: naive.regular_polygon(7)])
def test_bucket_search_equals_brute_force(rng, norm, make):
    base = make()
    # Inside, outside, far outside, and on the cell grid's own lines (x = 0, y = 1/2).
    pts = np.concatenate([
        rng.random((4000, 2)),
        rng.uniform(-3, 4, size=(500, 2)),
        rng.uniform(-1e3, 1e3, size=(50, 2)),
        rng.uniform(-1e15, 1e15, size=(5, 2)),  # beyond the grid's reach: brute force
        np.column_stack([np.zeros(50), rng.random(50)]),
        np.column_stack([rng.random(50), np.full(50, 0.5)]),
    ])
    d, arg = nearest_segment(base, pts, norm)
    d0, arg0 = _brute(base, pts, norm)
    # Same closed form, same minimum: bit-identical, and the same (lowest) segment on ties.
    assert_array_equal(d, d0)
    assert_array_equal(arg, arg0)
    assert_allclose(d[:200], naive.exact_distance(base, pts[:200], norm), rtol=0, atol=ROUNDOFF)


@pytest.mark.parametrize("norm", NORMS)
@pytest.mark.parametrize("make", [lambda: naive.minkowski(2), naive.lshape, naive.square_with_hole, lambda: naive.regular_polygon(7)])
def test_candidate_lists_equal_brute_force(rng, norm, make):
    # The candidate-list path (taken for large point sets): a padded grid of cell centres,
    # scattered points, points on the list grid's own cell borders and corners (filed in one
    # cell, a rounding step from the next), ties on symmetry lines, and points off the grid.
    base = make()
    idx = SegmentIndex(base.segments)
    gx0, gy0, h, n, start, items = idx.candidates(_kernels.NORM_CODES[norm])
    assert n >= 64 and len(items) / n**2 < 8  # the lists are short, or this tests nothing
    c = (np.arange(-8, 264) + 0.5) / 256
    grid = np.stack(np.meshgrid(c, c, indexing="ij"), axis=-1).reshape(-1, 2)
    k = rng.integers(0, n + 1, size=(3000, 2))
    border = np.column_stack([gx0 + k[:, 0] * h, gy0 + k[:, 1] * h])
    border[1000:2000, 1] = rng.uniform(gy0, gy0 + n * h, 1000)
    pts = np.concatenate([
        grid, rng.uniform(-0.1, 1.1, size=(20000, 2)), border, np.nextafter(border, np.inf),
        np.column_stack([np.full(200, 0.5), rng.random(200)]), np.repeat(rng.random((200, 1)), 2, axis=1),
        rng.uniform(-3, 4, size=(500, 2)), rng.uniform(-1e15, 1e15, size=(5, 2)),
    ])
    d, arg = idx.query(pts, norm)
    d0, arg0 = _brute(base, pts, norm)
    assert_array_equal(d, d0)
    assert_array_equal(arg, arg0)
    some = rng.choice(len(pts) - 5, 300, replace=False)  # and the naive twin (no shared code)
    assert_allclose(d[some], naive.exact_distance(base, pts[some], norm), rtol=0, atol=ROUNDOFF)
    # The query goes by batches of points: shuffled (off-grid points inside batches, a last
    # batch cut short), each point gets the same answer.
    perm = rng.permutation(len(pts))[:-7]
    d1, arg1 = idx.query(pts[perm], norm)
    assert_array_equal(d1, d[perm])
    assert_array_equal(arg1, arg[perm])


@pytest.mark.parametrize("norm", NORMS)
@pytest.mark.parametrize("spec", ["minkowski:3", "vicsek:3"])
def test_candidate_lists_on_level_3_fractals(rng, norm, spec):
    # The bases of benchmarks/bench_exact.py (their lists hold several candidates a cell, the
    # first one tested in a pass of its own): a padded grid of cell centres, in order, and
    # scattered points, bit-identical to brute force and close to the naive twin.
    base = meshes.parse_base(spec)
    c = (np.arange(-4, 132) + 0.5) / 128
    grid = np.stack(np.meshgrid(c, c, indexing="ij"), axis=-1).reshape(-1, 2)
    pts = np.concatenate([grid, rng.uniform(c[0], c[-1], size=(20000, 2))])
    d, arg = SegmentIndex(base.segments).query(pts, norm)
    d0, arg0 = _brute(base, pts, norm)
    assert_array_equal(d, d0)
    assert_array_equal(arg, arg0)
    some = rng.choice(len(pts), 20, replace=False)
    assert_allclose(d[some], naive.exact_distance(base, pts[some], norm), rtol=0, atol=ROUNDOFF)


def test_merge_lists_keeps_what_a_child_lists(rng):
    # Parent lists (sorted subsets of 40 segments) on a 3 x 3 grid, each child's list a sorted
    # subset of its parent's: the merge keeps, in order, the entries some child lists.
    n, m = 3, 6
    parents = [sorted(rng.choice(40, rng.integers(0, 9), replace=False)) for _ in range(n * n)]
    children = [[] for _ in range(m * m)]
    for pp, lst in enumerate(parents):
        for k in range(4):
            keep = rng.random(len(lst)) < 0.3
            children[(2 * (pp // n) + k // 2) * m + 2 * (pp % n) + k % 2] = [s for s, c in zip(lst, keep) if c]

    def csr(lists):
        start = np.concatenate([[0], np.cumsum([len(x) for x in lists])]).astype(np.int32)
        return start, np.array([s for x in lists for s in x], dtype=np.int32)

    start, items = _kernels.merge_lists(n, *csr(parents), *csr(children))
    for pp, lst in enumerate(parents):
        kids = set().union(*(children[(2 * (pp // n) + k // 2) * m + 2 * (pp % n) + k % 2] for k in range(4)))
        assert list(items[start[pp]:start[pp + 1]]) == [s for s in lst if s in kids]


def test_l2_lists_cut_to_their_childrens(monkeypatch):
    # The cut (one level of look-ahead) keeps a subset of every cell's list, and drops some.
    import importlib

    ed = importlib.import_module("continuum.exact_distance")
    segs = naive.minkowski(2).segments
    cut = SegmentIndex(segs).candidates(0)
    monkeypatch.setattr(ed, "_LOOKAHEAD", 0)
    full = SegmentIndex(segs).candidates(0)
    assert cut[:4] == full[:4] and len(cut[5]) < len(full[5])
    for g in range(cut[3] ** 2):
        assert set(cut[5][cut[4][g]:cut[4][g + 1]]) <= set(full[5][full[4][g]:full[4][g + 1]])


@pytest.mark.parametrize("make", [lambda: naive.minkowski(2), naive.lshape, naive.square_with_hole, lambda: naive.regular_polygon(11)])
def test_l2_agrees_with_shapely(rng, make):
    base = make()
    pts = rng.uniform(-0.2, 1.2, size=(20000, 2))
    want = shapely.distance(shapely.points(pts), base.to_shapely().boundary)
    assert_allclose(exact_distance(base, pts, "l2"), want, rtol=0, atol=EXACT_VS_SHAPELY)


@pytest.mark.parametrize("norm", NORMS)
def test_square_and_rectangle_closed_form(rng, norm):
    # Inside an axis-aligned rectangle the nearest boundary point in any of the three norms
    # is the foot of the perpendicular on the nearest side.
    for base, (w, h) in [(naive.square(), (1.0, 1.0)), (naive.rect(5, 2), (1.0, 0.4))]:
        p = rng.random((5000, 2)) * [w, h]
        x, y = p.T
        want = np.minimum.reduce([x, w - x, y, h - y])
        assert_allclose(exact_distance(base, p, norm), want, rtol=0, atol=ROUNDOFF)


@pytest.mark.parametrize("norm", NORMS)
def test_lshape_closed_form(rng, norm):
    # [0,1]^2 minus (1/2,1]^2: in the lower-left quarter the reflex corner (1/2, 1/2) is the
    # nearest point of the two inner sides; elsewhere the nearest side is perpendicular.
    p = rng.random((20000, 2))
    x, y = p.T
    p = p[(x <= 0.5) | (y <= 0.5)]
    x, y = p.T
    ord_ = {"l2": 2, "l1": 1, "linf": np.inf}[norm]
    corner = np.linalg.norm(0.5 - p, ord=ord_, axis=1)
    want = np.where(
        x >= 0.5,
        np.minimum.reduce([y, 0.5 - y, 1 - x]),
        np.where(y >= 0.5, np.minimum.reduce([x, 0.5 - x, 1 - y]), np.minimum.reduce([x, y, corner])),
    )
    assert_allclose(exact_distance(naive.lshape(), p, norm), want, rtol=0, atol=ROUNDOFF)


@pytest.mark.parametrize("norm", NORMS)
@pytest.mark.parametrize("n", [3, 5, 8, 13])
def test_regular_polygon_closed_form(rng, norm, n):
    # Inside a convex polygon the distance to the boundary is the distance to the nearest
    # side's line; a line of unit normal nu is at (apothem - nu.(p - c)) / ||nu||_* in a
    # norm whose dual norm is ||.||_* (l1 <-> linf, l2 <-> l2).
    base = naive.regular_polygon(n)
    seg = base.segments
    mid = seg.mean(axis=1) - 0.5
    apothem = np.linalg.norm(mid, axis=1)
    nu = mid / apothem[:, None]
    p = 0.5 + (rng.random((5000, 2)) - 0.5) * 0.9
    p = p[base.contains(p)]
    dual = {"l2": 2, "l1": np.inf, "linf": 1}[norm]
    scale = np.linalg.norm(nu, ord=dual, axis=1)
    want = ((apothem[None, :] - (p - 0.5) @ nu.T) / scale[None, :]).min(axis=1)
    assert_allclose(exact_distance(base, p, norm), want, rtol=0, atol=ROUNDOFF)


def test_norm_ordering(rng):
    # ||v||_inf <= ||v||_2 <= ||v||_1 <= sqrt(2) ||v||_2 for every vector, hence for the
    # minimum over the boundary (equality, up to round-off, at perpendicular feet on
    # axis-aligned sides, which is most points here).
    base = naive.minkowski(2)
    p = rng.random((5000, 2))
    d1, d2, di = (exact_distance(base, p, n) for n in ("l1", "l2", "linf"))
    assert np.all(di <= d2 + ROUNDOFF)
    assert np.all(d2 <= d1 + ROUNDOFF)
    assert np.all(d1 <= np.sqrt(2) * d2 + ROUNDOFF)
    assert np.any(d1 > d2 + 0.01)  # the reflex-corner wedges, where the norms differ


def test_shapes_and_empty():
    base = naive.square()
    assert exact_distance(base, np.zeros((0, 2))).shape == (0,)
    assert exact_distance(base, np.full((3, 4, 2), 0.25)).shape == (3, 4)
    assert exact_distance(base, [0.5, 0.5]).shape == ()


def test_bad_input():
    base = naive.square()
    with pytest.raises(InputError, match="norm"):
        exact_distance(base, [0.5, 0.5], norm="l3")
    with pytest.raises(InputError, match="shape"):
        exact_distance(base, np.zeros((4, 3)))
    with pytest.raises(InputError, match="NaN"):
        exact_distance(base, [np.nan, 0.5])
    with pytest.raises(InputError, match="Base"):
        exact_distance(base.shell, [0.5, 0.5])
    with pytest.raises(InputError, match="segments"):
        SegmentIndex(np.zeros((0, 2, 2)))


def test_degenerate_extent():
    # A single horizontal segment has a zero-height bounding box; the grid must still work.
    idx = SegmentIndex([[[0.0, 0.0], [1.0, 0.0]]])
    d, arg = idx.query([[0.5, 2.0], [-1.0, 0.0]], "l1")
    assert_allclose(d, [2.0, 1.0], rtol=0, atol=ROUNDOFF)
    assert_array_equal(arg, [0, 0])
    base = Base("sliver", np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1e-9], [0.0, 1e-9]]))
    assert_allclose(exact_distance(base, [0.5, 5e-10]), 5e-10, rtol=1e-6)


@pytest.mark.parametrize("spec", ["vicsek:3", "minkowski:3", "disk", "koch:3", "convex:9:4"])
def test_parsed_families_agree_with_shapely(rng, spec):
    # The real families (integer and float forms) through the spec parser.
    import meshes

    base = meshes.parse_base(spec)
    pts = rng.uniform(-0.1, 1.1, size=(20000, 2))
    want = shapely.distance(shapely.points(pts), base.to_shapely().boundary)
    assert_allclose(exact_distance(base, pts, "l2"), want, rtol=0, atol=EXACT_VS_SHAPELY)
    d, arg = nearest_segment(base, pts[:2000], "l1")
    assert_array_equal(d, _brute(base, pts[:2000], "l1")[0])


@pytest.mark.parametrize("norm", NORMS)
@pytest.mark.parametrize("spec", ["convex:5:1", "convex:8:2", "convex:13:3"])
def test_random_convex_polygon_closed_form(rng, norm, spec):
    # As for the regular polygon: inside a convex polygon d = min over sides of the distance
    # to the side's line, (nu . (p - a)) / ||nu||_dual with nu the unit inward normal.
    import meshes

    base = meshes.parse_base(spec)
    seg = base.segments
    u = seg[:, 1] - seg[:, 0]
    nu = np.column_stack([-u[:, 1], u[:, 0]]) / np.hypot(u[:, 0], u[:, 1])[:, None]
    p = rng.random((20000, 2))
    p = p[base.contains(p)]
    dual = {"l2": 2, "l1": np.inf, "linf": 1}[norm]
    lines = np.einsum("pk,sk->ps", p, nu) - np.einsum("sk,sk->s", seg[:, 0], nu)[None, :]
    want = (lines / np.linalg.norm(nu, ord=dual, axis=1)[None, :]).min(axis=1)
    assert_allclose(exact_distance(base, p, norm), want, rtol=0, atol=ROUNDOFF)


def test_l1_piece_is_the_local_affine_piece(rng):
    # The l1 distance to one segment is piecewise affine, so around a point off its kinks a
    # step eps along e changes it by exactly eps * g . e with g = l1_piece's gradient: checked
    # up to the round-off of O(1) distances (ROUNDOFF) over the step. Random points lie within
    # eps of a kink with probability of order eps. All three candidates must win somewhere
    # (start vertex, end vertex, and the crossings of the horizontal and vertical lines).
    n = 400
    segs = rng.uniform(-1, 2, size=(n, 4))
    pts = rng.uniform(-1, 2, size=(n, 2))
    g = np.empty((n, 2))
    kind = np.empty(n, dtype=np.int64)
    _kernels.l1_piece(pts, segs, np.arange(n), g, kind)
    eps = 1e-6
    for e in (np.array([1.0, 0.0]), np.array([0.0, 1.0]), np.array([0.6, -0.8])):
        d0 = np.array([_kernels.seg_dist_l1(*p, *s) for p, s in zip(pts, segs)])
        d1 = np.array([_kernels.seg_dist_l1(*(p + eps * e), *s) for p, s in zip(pts, segs)])
        assert_allclose((d1 - d0) / eps, g @ e, rtol=0, atol=ROUNDOFF / eps)
    assert set(kind.tolist()) == {0, 1, 2}
    # Both crossing lines: a horizontal-line win has |g_x| = 1, a vertical-line win |g_y| = 1.
    cross = kind == 0
    assert (np.abs(g[cross, 0]) == 1).any() and (np.abs(g[cross, 1]) == 1).any()
