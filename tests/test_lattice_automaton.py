"""The rolling-grain kernel against its naive twin, the stop rules, sources and invariants."""

import numpy as np
import pytest

import lattice
import meshes
import naive
from tolerances import ROUNDOFF


def masks():
    return {
        "square": lattice.rasterise(naive.square(), 7),
        "lshape": lattice.rasterise(naive.lshape(), 8),
        "annulus": lattice.rasterise(naive.annulus(), 10),
        "vicsek": lattice.rasterise(naive.vicsek(1), 9),
        "diamond": lattice.rasterise(naive.diamond(), 9),
    }


MASKS = masks()


def check_invariants(res):
    """Exact conservation and the slope invariant, on every run the tests make."""
    zmax = max(res.params["z"]) if "z" in res.params else res.params["z_c"]
    assert res.grains_on_pile == res.grains_dropped - res.grains_lost
    assert int(res.outflow.sum()) == res.grains_lost
    assert np.all(res.height >= 0) and np.all(res.height[~res.mask] == 0)
    assert np.all(res.height <= lattice.full_pile(res.mask, zmax, res.params["neighbours"]))
    inner = res.outflow[1:-1, 1:-1]
    assert np.all(inner[res.mask] == 0), "outflow only on sinks"
    # ... and only on sinks one step (of the run's move set) from the base: the perimeter sinks
    # that active_perimeter_fraction counts.
    per = naive.perimeter_sinks(res.mask, res.params["neighbours"])
    assert np.all(per[res.outflow > 0]), "outflow on a sink no grain can step onto"
    s = res.series
    assert np.all(np.diff(s["grains"]) > 0)
    assert s["grains"][-1] == res.grains_dropped and s["volume"][-1] == res.volume
    assert s["footprint"][-1] == res.footprint and s["lost"][-1] == res.grains_lost
    if res.top_species is not None:
        for i, j in zip(*np.nonzero(res.height)):
            assert res.top_species[i, j] == res.column(i, j)[-1]
        assert np.all(res.top_species[res.height == 0] == 0)


@pytest.mark.parametrize("name", sorted(MASKS))
@pytest.mark.parametrize("nb", [4, 8])
def test_perimeter_sinks_match_naive(name, nb):
    np.testing.assert_array_equal(lattice.perimeter_sinks(MASKS[name], nb), naive.perimeter_sinks(MASKS[name], nb))


def compare_with_twin(res, tw):
    np.testing.assert_array_equal(res.height, tw["height"])
    out = np.zeros_like(res.outflow)
    for (i, j), n in tw["outflow"].items():
        out[i + 1, j + 1] = n
    np.testing.assert_array_equal(res.outflow, out)
    assert (res.grains_dropped, res.grains_lost, res.moves) == (tw["dropped"], tw["lost"], tw["moves"])
    assert res.first_contact == tw["first"]
    if res.stack is not None:
        for i, j in zip(*np.nonzero(res.mask)):
            assert res.column(i, j).tolist() == tw["stacks"][i][j]


CASES = [
    # name, source, move, neighbours, batch
    ("square", "centre", "down-side", 4, 1),
    ("square", "centre", "down", 4, 1),
    ("lshape", "rain", "down-side", 4, 1),
    ("annulus", "point:0.1,0.3", "down-side", 8, 1),
    ("vicsek", "centre", "down", 8, 1),
    ("diamond", "rain", "down", 4, 3),
    ("square", "centre", "down-side", 8, 4),
]


@pytest.mark.parametrize("name,source,move,nb,batch", CASES)
@pytest.mark.parametrize("binary", [False, True])
def test_kernel_matches_naive_twin(name, source, move, nb, batch, binary):
    mask = MASKS[name]
    grains = 240
    kw = dict(source=source, move=move, neighbours=nb, batch=batch, stop=f"grains={grains}", seed=7, series_every=50)
    if binary:
        res = lattice.run_binary(mask, (3, 2, 1, 2), 0.4, **kw)
        z, mix = [[3, 2], [1, 2]], 0.4
    else:
        res = lattice.run(mask, 2, **kw)
        z, mix = 2, None
    check_invariants(res)
    src = lattice.parse_source(source, mask)
    tw = naive.run(mask, z, mix=mix, source="rain" if src == -1 else src, move=move, neighbours=nb,
                      batch=batch, n_batches=-(-grains // batch), seed=7)
    compare_with_twin(res, tw)
    assert res.stop_reason == "grains" and res.grains_lost > 0


@pytest.mark.parametrize("binary", [False, True])
def test_first_contact_and_steady_match_twin(binary):
    mask = MASKS["lshape"]
    z, mix = ([[3, 2], [2, 2]], 0.5) if binary else (1, None)
    runner = (lambda **k: lattice.run_binary(mask, (3, 2, 2, 2), 0.5, **k)) if binary else (
        lambda **k: lattice.run(mask, 1, **k))
    r1 = runner(source="centre", stop="first-contact", seed=3)
    check_invariants(r1)
    t1 = naive.run(mask, z, mix=mix, source=lattice.centre_site(mask), n_batches=10**6, seed=3, stop_first=True)
    compare_with_twin(r1, t1)
    assert r1.stop_reason == "first-contact" and r1.grains_lost == 1 and r1.first_contact == r1.grains_dropped
    r2 = runner(source="centre", stop="steady", window=30, seed=3)
    check_invariants(r2)
    t2 = naive.run(mask, z, mix=mix, source=lattice.centre_site(mask), n_batches=10**6, seed=3, window=30)
    compare_with_twin(r2, t2)
    assert r2.stop_reason == "steady" == t2["stop"]
    # The last W grains were all lost, and the window is the stated one.
    assert r2.params["window"] == 30


def test_budgets_stop_between_batches():
    mask = MASKS["annulus"]
    r = lattice.run(mask, 2, stop="budget", max_moves=5000, seed=1)
    check_invariants(r)
    assert r.stop_reason == "moves" and 5000 <= r.moves < 5000 + 200
    r = lattice.run(mask, 2, stop="steady", max_seconds=1e-9, seed=1)
    assert r.stop_reason in ("seconds", "steady")
    check_invariants(r)


@pytest.mark.parametrize("make,L", [(naive.square, 12), (naive.lshape, 12), (naive.annulus, 15), (lambda: naive.vicsek(2), 27),
                                    (naive.diamond, 14), (naive.dumbbell, 20)])
@pytest.mark.parametrize("nb", [4, 8])
def test_rain_reaches_the_full_pile_exactly(make, L, nb):
    mask = lattice.rasterise(make(), L)
    F = lattice.full_pile(mask, 2, nb)
    # Steady with W = 20 x sites: the last deposits near the full pile are rare but not that rare.
    r = lattice.run(mask, 2, source="rain", neighbours=nb, stop="steady", window=20 * int(mask.sum()), seed=11)
    check_invariants(r)
    np.testing.assert_array_equal(r.height, F)
    assert r.active_perimeter_fraction == 1.0


def test_square_rain_pile_ridges_on_the_diagonals():
    L = 16
    mask = np.ones((L, L), bool)
    r = lattice.run(mask, 3, source="rain", stop="steady", window=20 * L * L, seed=5)
    check_invariants(r)
    h = np.pad(r.height, 1)
    higher = np.zeros((L, L), bool)
    for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        higher |= h[1 + di : L + 1 + di, 1 + dj : L + 1 + dj] > r.height
    i, j = np.meshgrid(np.arange(L), np.arange(L), indexing="ij")
    # Ridge sites = sites with no higher neighbour = the two diagonals.
    np.testing.assert_array_equal(~higher, (i == j) | (i + j == L - 1))


def test_center_source_conventions():
    sq = np.ones((8, 8), bool)
    assert lattice.centre_site(sq) == (3, 3)
    assert lattice.centre_site(np.ones((7, 9), bool)) == (3, 4)
    lm = MASKS["lshape"]
    i, j = lattice.centre_site(lm)
    from scipy import ndimage

    d = ndimage.distance_transform_edt(np.pad(lm, 1))[1:-1, 1:-1]
    assert lm[i, j] and d[i, j] == d.max()
    # The first grain on an empty pile stays where it lands.
    r = lattice.run(lm, 2, source="point:0.2,0.8", stop="grains=1")
    assert r.height[1, 6] == 1 and r.volume == 1 and r.moves == 0


def test_same_seed_same_bits_other_seed_differs():
    mask = MASKS["vicsek"]
    a = lattice.run_binary(mask, (5, 4, 3, 3), 0.5, stop="grains=500", seed=42)
    b = lattice.run_binary(mask, (5, 4, 3, 3), 0.5, stop="grains=500", seed=42)
    c = lattice.run_binary(mask, (5, 4, 3, 3), 0.5, stop="grains=500", seed=43)
    np.testing.assert_array_equal(a.stack, b.stack)
    np.testing.assert_array_equal(a.height, b.height)
    assert not np.array_equal(a.stack, c.stack)


def test_mix_extremes_give_one_species():
    mask = MASKS["square"]
    for mix, sp in ((1.0, 1), (0.0, 2)):
        r = lattice.run_binary(mask, (5, 4, 3, 3), mix, stop="grains=200", seed=1)
        check_invariants(r)
        assert set(r.stack_grains().tolist()) == {sp}


def test_binary_observables():
    mask = lattice.rasterise(naive.vicsek(2), 27)
    r = lattice.run_binary(mask, lattice.PAPER_Z, 0.5, source="rain", stop="grains=20000", seed=2)
    check_invariants(r)
    sec = r.section(13)
    assert sec.shape == (27, r.height[:, 13].max())
    np.testing.assert_array_equal((sec > 0).sum(1), r.height[:, 13])
    prof = r.species_profile()
    assert prof["grains"].sum() == r.volume
    m = r.metrics()
    # The profile re-weighted by grains per distance is the overall fraction (a sum of O(1) terms).
    np.testing.assert_allclose(np.nansum(prof["fraction_all"] * prof["grains"]) / r.volume, m["species1_fraction"],
                               rtol=0, atol=ROUNDOFF)
    # Per distance, from the columns one by one and the Dijkstra twin's taxicab distance to a sink
    # (the identity above holds for any binning, so it cannot tell a wrong distance).
    d = naive.full_pile(mask, 1, 4)
    n = int(d.max())
    grains, ones, tops, top1 = (np.zeros(n + 1) for _ in range(4))
    for i, j in zip(*np.nonzero(mask)):
        col = r.column(i, j).tolist()
        grains[d[i, j]] += len(col)
        ones[d[i, j]] += col.count(1)
        if col:
            tops[d[i, j]] += 1
            top1[d[i, j]] += col[-1] == 1
    np.testing.assert_array_equal(prof["d"], np.arange(1, n + 1))
    np.testing.assert_array_equal(prof["grains"], grains[1:])
    with np.errstate(invalid="ignore", divide="ignore"):
        np.testing.assert_allclose(prof["fraction_all"], ones[1:] / grains[1:], rtol=0, atol=ROUNDOFF)
        np.testing.assert_allclose(prof["fraction_top"], top1[1:] / tops[1:], rtol=0, atol=ROUNDOFF)


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda m: lattice.run(m, 0), "z_c"),
        (lambda m: lattice.run(m, -2), "z_c"),
        (lambda m: lattice.run(m, 2.5), "z_c"),
        (lambda m: lattice.run_binary(m, (5, 4, 3)), "4 entries"),
        (lambda m: lattice.run_binary(m, (5, 4, 0, 3)), "z21"),
        (lambda m: lattice.run_binary(m, (5, 4, 3, 3), mix=1.5), "mix"),
        (lambda m: lattice.run_binary(m, (5, 4, 3, 3), mix=-0.1), "mix"),
        (lambda m: lattice.run(m, 2, source="point:0.9,0.9"), "off the base"),
        (lambda m: lattice.run(m, 2, source="point:2,0.5"), "off the base"),
        (lambda m: lattice.run(m, 2, source="volcano"), "unknown source"),
        (lambda m: lattice.run(m, 2, move="up"), "move set"),
        (lambda m: lattice.run(m, 2, neighbours=6), "neighbours"),
        (lambda m: lattice.run(m, 2, stop="grains=0"), "grains=G"),
        (lambda m: lattice.run(m, 2, stop="forever"), "stop rule"),
        (lambda m: lattice.run(m, 2, batch=0), "batch"),
        (lambda m: lattice.run(naive.dumbbell(), 2, size=10), "neck narrower than a site"),
    ],
)
def test_bad_input(call, match):
    with pytest.raises(meshes.InputError, match=match):
        call(MASKS["lshape"])


def test_down_freezes_at_first_contact_down_side_keeps_growing():
    # Measured on this square (seeds 1-3): after first contact, 20000 more grains add ~50
    # grains with `down` (0.25 %) and ~4500 with `down-side` (23 %); the bounds sit a factor
    # 4 and 2 away from them.
    mask = np.ones((40, 40), bool)
    grown = {}
    for move in ("down", "down-side"):
        a = lattice.run(mask, 2, move=move, stop="first-contact", seed=1)
        b = lattice.run(mask, 2, move=move, stop=f"grains={a.grains_dropped + 20000}", seed=1)
        check_invariants(a)
        check_invariants(b)
        assert np.all(b.height >= a.height)  # same seed: b continues a's history
        grown[move] = (b.volume - a.volume) / 20000
    assert grown["down"] < 0.01 and grown["down-side"] > 0.10


def test_center_of_symmetric_fractal_is_its_middle(vicsek3, minkowski2):
    mask = lattice.rasterise(vicsek3, 81)
    assert lattice.centre_site(mask) == (40, 40)
    mask = lattice.rasterise(minkowski2, 160)
    assert lattice.centre_site(mask) == (79, 79)


@pytest.mark.parametrize("case", range(6))
def test_kernel_matches_twin_on_random_masks(rng, case):
    # Random masks (holes, islands, corridors), random thresholds and options: the kernel and
    # the twin must agree grain for grain.
    for _ in range(case + 1):  # a different draw per case from the seeded generator
        mask = rng.random((9, 11)) < 0.75
        binary = bool(rng.integers(2))
        move = ("down", "down-side")[rng.integers(2)]
        nb = (4, 8)[rng.integers(2)]
        batch = int(rng.integers(1, 4))
        seed = int(rng.integers(2**63))
        z = rng.integers(1, 5, size=4).tolist()
        mix = float(rng.random())
    src = "rain"
    kw = dict(source=src, move=move, neighbours=nb, batch=batch, stop="grains=300", seed=seed, series_every=64)
    if binary:
        res = lattice.run_binary(mask, z, mix, **kw)
        tw = naive.run(mask, [z[:2], z[2:]], mix=mix, source=src, move=move, neighbours=nb, batch=batch,
                          n_batches=-(-300 // batch), seed=seed)
    else:
        res = lattice.run(mask, z[0], **kw)
        tw = naive.run(mask, z[0], source=src, move=move, neighbours=nb, batch=batch,
                          n_batches=-(-300 // batch), seed=seed)
    check_invariants(res)
    compare_with_twin(res, tw)


@pytest.mark.slow
def test_anchor_minkowski_centre_down_side_grows_logarithmically(minkowski2):
    # The measured anchor (notes): minkowski:2, L = 160, z_c = 2, centre, down-side: volume
    # 34 % -> 36 % of the full pile between 1e6 and 4e6 grains; rain reaches the full pile.
    mask = lattice.rasterise(minkowski2, 160)
    F = lattice.full_pile(mask, 2).sum()
    r = lattice.run(mask, 2, stop="grains=4000000", seed=1, series_every=1_000_000)
    check_invariants(r)
    v = r.series["volume"] / F
    assert 0.33 < v[0] < 0.36 and 0.35 < v[-1] < 0.37 and np.all(np.diff(v) > 0)
    rain = lattice.run(mask, 2, source="rain", stop="steady", seed=1)
    np.testing.assert_array_equal(rain.height, lattice.full_pile(mask, 2))
