"""Rasterisation and the exact full pile against their naive twins and closed forms."""

import numpy as np
import pytest

import lattice
import meshes
import naive

BASES = [naive.square, naive.lshape, naive.annulus, naive.diamond, naive.triangle, lambda: naive.vicsek(2)]


@pytest.mark.parametrize("make", BASES)
@pytest.mark.parametrize("L", [9, 18, 27])
def test_rasterise_matches_exact_twin(make, L):
    base = make()
    got = lattice.rasterise(base, L, check=False)
    assert got.shape == (L, L) and got.dtype == bool
    np.testing.assert_array_equal(got, naive.rasterise(base, L))


@pytest.mark.parametrize("make", BASES)
def test_float_path_agrees_off_the_boundary(make):
    # Without the integer form the float scanline must agree with the exact raster of the
    # integer form on every centre, here even those on an edge (lshape's x = 1/2 at L = 31, exact
    # in float) or within round-off of one (triangle): deterministic, though the float path promises
    # agreement only beyond round-off (see test_fuzz_pipeline's dyadic case).
    base = make()
    fbase = meshes.Base(base.name, base.shell, base.holes)
    L = 31
    np.testing.assert_array_equal(lattice.rasterise(fbase, L, check=False), naive.rasterise(base, L))


def test_boundary_centres_are_off_the_base():
    # Square [0,1/2]^2 at L = 3: centres with x = 1/2 or y = 1/2 ((2i+1)/6 for i = 1) lie on
    # the boundary, so they are sinks; only site (0, 0) is on the base.
    base = naive.integer_base("half", [[0, 0], [1, 0], [1, 1], [0, 1]], 2)
    m = lattice.rasterise(base, 3, check=False)
    assert m.sum() == 1 and m[0, 0]


def test_neck_narrower_than_a_site_is_reported():
    # Two squares joined by a corridor 1/20 wide: whole at L = 20, split at L = 10.
    base = naive.dumbbell()
    np.testing.assert_array_equal(lattice.rasterise(base, 20), naive.rasterise(base, 20))
    with pytest.raises(meshes.InputError, match=r"neck narrower than a site near \(0\.5, 0\.1"):
        lattice.rasterise(base, 10)
    # An arm narrower than a site that no centre hits: the raster is whole but misses it.
    np.testing.assert_array_equal(lattice.rasterise(naive.spike(), 40), naive.rasterise(naive.spike(), 40))
    with pytest.raises(meshes.InputError, match=r"part of the base near \(0\.[6-9]\d*, 0\.21\d*\) holds no site"):
        lattice.rasterise(naive.spike(), 20)
    with pytest.raises(meshes.InputError, match="no site centre"):
        lattice.rasterise(naive.integer_base("tiny", [[0, 0], [9, 0], [9, 1], [0, 1]], 9), 4)


@pytest.mark.parametrize("make", BASES)
@pytest.mark.parametrize("neighbours", [4, 8])
@pytest.mark.parametrize("z_c", [1, 2, 3, 5])
def test_full_pile_matches_dijkstra(make, neighbours, z_c):
    mask = lattice.rasterise(make(), 27, check=False)
    got = lattice.full_pile(mask, z_c, neighbours)
    assert got.dtype == np.int32 and got.flags.c_contiguous  # unpadded in place, still C order
    np.testing.assert_array_equal(got, naive.full_pile(mask, z_c, neighbours))


@pytest.mark.parametrize("shape", [(1, 1), (1, 9), (9, 1), (4, 7), (31, 30)])
def test_full_pile_of_any_shape_matches_dijkstra(rng, shape):
    # The in-place unpadding of the chamfer grid, on non-square shapes and single rows/columns.
    mask = rng.random(shape) < 0.8
    for neighbours in (4, 8):
        got = lattice.full_pile(mask, 2, neighbours)
        assert got.shape == shape and got.flags.c_contiguous
        np.testing.assert_array_equal(got, naive.full_pile(mask, 2, neighbours))


def test_full_pile_square_closed_form():
    # Square of L sites: F = z_c * (1 + min(i, j, L-1-i, L-1-j)).
    L, z = 12, 3
    i, j = np.meshgrid(np.arange(L), np.arange(L), indexing="ij")
    expect = z * (1 + np.minimum.reduce([i, j, L - 1 - i, L - 1 - j]))
    np.testing.assert_array_equal(lattice.full_pile(np.ones((L, L), bool), z), expect)


@pytest.mark.parametrize("bad", [0, -1, 1.5, "2", True])
def test_full_pile_rejects_bad_zc(bad):
    with pytest.raises(meshes.InputError, match="z_c"):
        lattice.full_pile(np.ones((3, 3), bool), bad)


def test_diagonal_threshold_is_floor_zc_sqrt2():
    for z in range(1, 200):
        d = lattice.diagonal_threshold(z)
        assert d * d <= 2 * z * z < (d + 1) * (d + 1)


def test_large_integer_coordinates_stay_exact():
    # The triangle (1,0), (1e6,0), (0,1e6), (0,1) at L = 1000: (2L+1) D is about 2**31, past
    # int64-safe products; the 1000 centres on the hypotenuse x + y = 1 ((i + j + 1) = L) are
    # boundary points and must be off. The sites strictly inside are those with i + j < 999.
    import shapely

    base = meshes.make_base(np.array([[1, 0], [10**6, 0], [0, 10**6], [0, 1]]))
    L = 1000
    mask = lattice.rasterise(base, L, check=False)
    i = np.arange(L)
    assert not mask[i, L - 1 - i].any()
    I, J = np.meshgrid(i, i, indexing="ij")
    np.testing.assert_array_equal(mask, I + J < L - 1)
    # GEOS on the scaled integer polygon (integer doubles below 2**53: exact predicates) agrees.
    ig = base.integer
    poly = shapely.Polygon(2 * L * ig.shell)
    c = ((2 * i + 1) * ig.denominator).astype(float)
    X, Y = np.meshgrid(c, c, indexing="ij")
    np.testing.assert_array_equal(mask, shapely.contains_xy(poly, X, Y))


@pytest.mark.parametrize("L", [5, 9, 16])
def test_wide_kernel_matches_exact_twin(L):
    # Same rings as the int64 kernel's tests, scaled up so that only the wide kernel applies.
    from lattice import _kernels

    for make in BASES:
        base = make()
        ig = base.integer
        big = 2**26 // ig.denominator
        rings = [r * big for r in ig.rings]
        a = np.concatenate(rings) * 2 * L
        b = np.concatenate([np.roll(r, -1, axis=0) for r in rings]) * 2 * L
        out = np.zeros((L, L), np.uint8)
        edge = np.zeros((L, L), np.uint8)
        _kernels.raster_rows_wide(a[:, 0], a[:, 1], b[:, 0], b[:, 1], L, ig.denominator * big, out, edge)
        np.testing.assert_array_equal((out == 1) & (edge == 0), naive.rasterise(base, L))


def _crossing_effect(q, exact, L):
    # What the row loop does with a crossing: columns 0 .. k-1 toggled, and the centre hit.
    col = (q - 1) // 2 if exact and q % 2 == 1 and 0 <= (q - 1) // 2 < L else -1
    return min(max(q // 2, 0), L), col


@pytest.mark.parametrize("big", [1, 2**20])
def test_wide_crossing_matches_int_crossing(big):
    # The two exact crossing rules of the shared row loop give the same toggles and centre hits
    # (the wide one may clamp a crossing far outside the row). Coordinates on a coarse grid of
    # multiples of D so that many crossings land exactly on centres; ``big`` scales everything
    # (Y and D too) past the int64 rule's range for the wide rule alone, where the effect must
    # not change.
    from fractions import Fraction

    from lattice import _kernels as K

    rng = np.random.default_rng(12)
    L, D = 6, 3
    hits = 0
    for _ in range(3000):
        x0, y0, x1, y1 = (int(v) for v in rng.integers(-4 * L, 4 * L, 4) * D)
        j = int(rng.integers(0, L))
        Y = (2 * j + 1) * D
        if y0 == y1 or not min(y0, y1) <= Y <= max(y0, y1):
            continue
        # The truth in exact rationals: q = ceil(xc / D), exact when xc / D is an integer.
        xq = (Fraction(x0) + Fraction((Y - y0) * (x1 - x0), y1 - y0)) / D
        want = _crossing_effect(-((-xq.numerator) // xq.denominator), xq.denominator == 1, L)
        hits += want[1] >= 0
        assert _crossing_effect(*K._crossing_int(x0, y0, x1, y1, Y, D), L) == want
        s = big
        assert _crossing_effect(*K._crossing_wide(x0 * s, y0 * s, x1 * s, y1 * s, Y * s, D * s, L), L) == want
    assert hits > 20  # the exact-centre branch was exercised
