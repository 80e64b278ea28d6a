"""A run taken in pieces (compare.pieces) is the run, bit for bit; the Lattice value builds once."""

import numpy as np
import pytest

import lattice
from compare import Lattice, run_in_pieces
from compare.outflow import steady_outflow
from meshes.errors import InputError


@pytest.fixture(scope="module")
def mink():
    return Lattice("minkowski:2", 52)


def _same(a, b):
    assert np.array_equal(a.height, b.height) and np.array_equal(a.outflow, b.outflow)
    assert (a.grains_dropped, a.grains_lost, a.moves, a.first_contact) == (
        b.grains_dropped, b.grains_lost, b.moves, b.first_contact)


def test_pieces_equal_direct_runs(mink):
    n = mink.n_sites
    pieces = list(run_in_pieces(mink.mask, [f"grains={n}", f"grains={4 * n}"], z=2, source="centre", seed=3))
    for G, p in zip((n, 4 * n), pieces):
        _same(p, lattice.run(mink.mask, 2, source="centre", stop=f"grains={G}", seed=3))


def test_binary_pieces_equal_the_direct_run(mink):
    n = mink.n_sites
    *_, last = run_in_pieces(mink.mask, [f"grains={n}", f"grains={3 * n}"], binary=True, z=(5, 4, 3, 3),
                             source="centre", seed=1)
    d = lattice.run_binary(mink.mask, (5, 4, 3, 3), 0.5, source="centre", stop=f"grains={3 * n}", seed=1)
    _same(last, d)
    assert np.array_equal(last.top_species, d.top_species) and np.array_equal(last.stack, d.stack)


def test_steady_outflow_continues_its_first_run(mink):
    # The replay it replaces: a second run from scratch to the same grain count, same seed.
    flow, res, steady = steady_outflow(mink, 2, seed=0, grains_per_site=5)
    first = lattice.run(mink.mask, 2, source="rain", stop="steady", seed=0)
    _same(steady, first)
    replay = lattice.run(mink.mask, 2, source="rain", stop=f"grains={res.grains_dropped}", seed=0)
    _same(res, replay)
    assert np.array_equal(flow, replay.outflow - first.outflow)


def test_pieces_refuse_a_stop_that_rolls_nothing(mink):
    with pytest.raises(InputError, match="grains so far"):
        list(run_in_pieces(mink.mask, ["grains=100", "grains=100"], z=2))
    with pytest.raises(InputError, match="stops"):
        list(run_in_pieces(mink.mask, ["grains=100"], z=2, stop="steady"))


def test_lattice_value_is_built_once_and_read_only(monkeypatch):
    calls = {"rasterise": 0, "full_pile": 0}
    real_r, real_f = lattice.rasterise, lattice.full_pile

    def r(*a, **k):
        calls["rasterise"] += 1
        return real_r(*a, **k)

    def f(*a, **k):
        calls["full_pile"] += 1
        return real_f(*a, **k)

    monkeypatch.setattr(lattice, "rasterise", r)
    monkeypatch.setattr(lattice, "full_pile", f)
    lat = Lattice("lshape", 16)
    for _ in range(3):
        lat.mask, lat.full_pile(2), lat.full_pile(2), lat.base_centres, lat.distance_l1
    lat.full_pile(3)
    assert calls == {"rasterise": 1, "full_pile": 2}
    assert np.array_equal(lat.full_pile(2), real_f(real_r(lat.base, 16), 2))
    assert lat.base_centres.shape == (lat.n_sites, 2)
    with pytest.raises(ValueError):
        lat.mask[0, 0] = True  # shared by every comparison: not writable
    with pytest.raises(InputError):
        Lattice("lshape", 0)
