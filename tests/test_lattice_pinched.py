"""The lattice on bases with pinch points: koch-quadratic:3 (the paper's base) and small cases."""

import numpy as np
import pytest
import shapely

import lattice
import meshes
import naive
from test_lattice_automaton import check_invariants, compare_with_twin


@pytest.mark.parametrize("L", [159, 212])
def test_full_pile_on_the_papers_base_is_zc_times_taxicab_distance(koch_quadratic3, L):
    # L = 3 * 53 and 4 * 53: multiples of the denominator 53, so the raster is aligned with
    # the integer grid (every site is wholly on or off the base).
    mask = lattice.rasterise(koch_quadratic3, L)
    np.testing.assert_array_equal(mask, naive.rasterise(koch_quadratic3, L))
    z = 2
    np.testing.assert_array_equal(lattice.full_pile(mask, z), naive.full_pile(mask, z))
    # Aligned raster: the sites cover exactly the base's area.
    assert mask.sum() == round(koch_quadratic3.area * L * L)


def test_no_centre_is_on_the_boundary_of_an_odd_denominator(koch_quadratic3):
    # Centres (2i+1)/(2L) never equal k/53: (2i+1)*53 is odd and 2Lk even, for every L. So the
    # raster of koch-quadratic:3 is the same with boundary centres counted on or off.
    for L in (50, 64, 100, 189):
        mask = lattice.rasterise(koch_quadratic3, L, check=False)
        c = (np.arange(L) + 0.5) / L
        X, Y = np.meshgrid(c, c, indexing="ij")
        poly = koch_quadratic3.to_shapely()
        on_edge = shapely.intersects_xy(poly.boundary, X, Y)
        assert not on_edge.any()
        np.testing.assert_array_equal(mask, naive.rasterise(koch_quadratic3, L))


def test_centre_on_a_pinch_is_off_the_base():
    # Two holes of [0,4]^2 touching at (2, 2) = (1/2, 1/2): at L = 3 the centre of site (1, 1)
    # is the pinch, a boundary point, so the site is a sink; everything else as the exact twin says.
    base = naive.bow()
    np.testing.assert_array_equal(base.integer.pinches, [[2, 2]])
    for L in (3, 4, 5, 8, 12):
        mask = lattice.rasterise(base, L, check=False)
        np.testing.assert_array_equal(mask, naive.rasterise(base, L))
    assert not lattice.rasterise(base, 3, check=False)[1, 1]


@pytest.mark.parametrize("source", ["centre", "point:0.2,0.5", "rain"])
def test_single_species_and_binary_runs_on_the_papers_base(koch_quadratic3, source):
    # Grain for grain as the naive twin, on a raster with sites either side of every pinch.
    mask = lattice.rasterise(koch_quadratic3, 53)
    src = lattice.parse_source(source, mask)
    src = "rain" if src == -1 else src
    res = lattice.run(mask, 2, source=source, stop="grains=4000", seed=3)
    check_invariants(res)
    compare_with_twin(res, naive.run(mask, 2, source=src, n_batches=4000, seed=3))
    res2 = lattice.run_binary(mask, source=source, stop="grains=4000", seed=3)
    check_invariants(res2)
    z = res2.params["z"]
    compare_with_twin(res2, naive.run(mask, [z[:2], z[2:]], mix=res2.params["mix"], source=src, n_batches=4000, seed=3))
    assert set(np.unique(res2.top_species[res2.height > 0])) <= {1, 2}


def _corner_pinches(mask):
    """Pairs of base sites diagonal to each other whose two common axis neighbours are sinks."""
    m = np.pad(mask, 1)
    a = m[:-1, :-1] & m[1:, 1:] & ~m[1:, :-1] & ~m[:-1, 1:]
    b = m[1:, :-1] & m[:-1, 1:] & ~m[:-1, :-1] & ~m[1:, 1:]
    return int(a.sum() + b.sum())


def test_eight_neighbour_grains_do_not_cross_a_corner_pinch():
    # Two 6 x 6 squares touching at one corner: sand dropped on one never reaches the other, nor
    # the sinks only the other touches (a diagonal step needs one of its two axis sites on the base).
    mask = np.zeros((12, 12), bool)
    mask[:6, :6] = mask[6:, 6:] = True
    assert _corner_pinches(mask) == 1
    one = mask.copy()
    one[6:, 6:] = False
    for move in ("down-side", "down"):
        res = lattice.run(mask, 2, source="point:0.2,0.3", move=move, neighbours=8, stop="grains=3000", seed=5)
        check_invariants(res)
        assert res.grains_lost > 0 and np.all(res.height[6:, 6:] == 0)
        assert np.all(naive.perimeter_sinks(one, 8)[res.outflow > 0]), "a grain left through the other square"
        compare_with_twin(res, naive.run(mask, 2, source=(2, 3), move=move, neighbours=8, n_batches=3000, seed=5))


@pytest.mark.parametrize("source", ["centre", "rain"])
def test_eight_neighbour_runs_on_koch_quadratic_2_step_round_its_pinches(source):
    # L = 2 * 17 (the denominator): every pinch is a lattice corner with base sites diagonal across it.
    mask = lattice.rasterise(meshes.parse_base("koch-quadratic:2"), 34)
    assert _corner_pinches(mask) == 8
    # The missing diagonal steps leave the largest stable pile as it was (the chamfer has them all).
    np.testing.assert_array_equal(lattice.full_pile(mask, 3, 8), naive.full_pile(mask, 3, 8))
    src = lattice.parse_source(source, mask)
    res = lattice.run(mask, 2, source=source, neighbours=8, stop="grains=6000", seed=2)
    check_invariants(res)
    assert res.volume > 0.9 * lattice.full_pile(mask, 2, 8).sum()  # filled: the pinch sites are reached
    compare_with_twin(res, naive.run(mask, 2, source="rain" if src == -1 else src, neighbours=8, n_batches=6000,
                                     seed=2))
