"""The work-list merge of close junctions against its full-restart twin (``tests/naive``): the
same merges in the same order, the same graph (nodes, neighbour order, edge data), the same
ridges, on seeded random graphs and on FEM ridge graphs."""

import copy
import importlib

import networkx as nx
import numpy as np
import pytest

import meshes
from continuum.solve import solve
from naive import merge_close_junctions as naive_merge

fr = importlib.import_module("continuum.fem_ridges")  # the module, not the function continuum exports
jm = importlib.import_module("continuum.junction_merge")


def _same_graph(a, b) -> bool:
    """Equal as graphs (networkx) and in node order, neighbour order and edge data, which the
    steps after the merge (cycle basis, polylines) depend on."""
    return (nx.utils.graphs_equal(a, b) and list(a.nodes) == list(b.nodes)
            and all(list(a.adj[n].items()) == list(b.adj[n].items()) for n in a))


def _random_graph(rng):
    """A random multigraph-free graph: junctions of degree 3 and more (and some end points),
    its edges subdivided into chains of 0-3 nodes, labels and insertion order shuffled, lengths
    unrelated to the positions (so a merge, which measures its new edges from the positions, can
    make a long chain short) and sometimes on a grid of quarters (sums landing on the cut)."""
    base = nx.gnm_random_graph(int(rng.integers(6, 40)), int(rng.integers(10, 80)), seed=int(rng.integers(2**31)))
    edges, n = [], base.number_of_nodes()
    for u, v in base.edges:
        k = int(rng.choice(4, p=[0.4, 0.3, 0.2, 0.1]))
        chain, n = [u, *range(n, n + k), v], n + k
        edges += list(zip(chain[:-1], chain[1:]))
    label = rng.permutation(n)
    quarters = rng.random() < 0.3
    g = nx.Graph()
    for k in rng.permutation(len(edges)):
        u, v = (int(label[x]) for x in edges[k])
        length = 0.25 * rng.integers(1, 5) if quarters else rng.uniform(0.0, 1.0)
        g.add_edge(u, v, turn=float(rng.uniform(0, 90)), length=float(length))
    p = rng.uniform(0, 1, (2, n))
    heights = rng.integers(0, 4, n).astype(float) if rng.random() < 0.5 else rng.uniform(0, 1, n)  # ties, or none
    return g, p, heights


def _short_chains(g, spur_length):
    """The chains a merge could take in ``g`` as it is, either way round."""
    out = set()
    for j in [n for n in g.nodes if g.degree(n) >= 3]:
        for nb in g.neighbors(j):
            c = jm._chain(g, j, nb)
            if c[-1] != j and g.degree(c[-1]) >= 3 and sum(
                    g.edges[u, v]["length"] for u, v in zip(c[:-1], c[1:])) < spur_length:
                out |= {tuple(c), tuple(c[::-1])}
    return out


def test_random_graphs_merge_as_the_full_restart(rng):
    later, back, merges = 0, 0, 0
    for _ in range(300):
        g, p, heights = _random_graph(rng)
        spur_length = float(rng.choice([0.5, 1.0, 1.5]))
        initial = _short_chains(g, spur_length)
        a, b = copy.deepcopy(g), copy.deepcopy(g)  # Graph.copy reorders neighbours
        want = naive_merge(a, p, heights, spur_length)
        got = jm.merge_close_junctions(b, p, heights, spur_length)
        assert got == want
        assert _same_graph(a, b)
        merges += len(want)
        later += sum(tuple(c) not in initial for c in want)
        first = {n: i for i, n in enumerate(g.nodes)}
        back += sum(first[c[0]] < first[d[0]] for d, c in zip(want, want[1:]))
    # The cases a resumed walk or a too-small work list would get wrong were drawn: chains that
    # are short only after a merge, and merges at a junction before the previous merge's.
    assert merges > 300 and later > 30 and back > 30


def _bases():
    fast = [("koch-quadratic:3", 0.01, "l2"), ("vicsek:3", 0.01, "l2"), ("vicsek:3", 0.01, "l1"),
            ("minkowski:2", 0.01, "l2"), ("square", 0.02, "l2"), ("lshape", 0.02, "l2"), ("lshape", 0.01, "l2")]
    slow = [("koch-quadratic:3", 0.005, "l2"), ("vicsek:3", 0.005, "l2")]
    return [pytest.param(*c, id=f"{c[0]}-{c[1]}-{c[2]}") for c in fast] + [
        pytest.param(*c, id=f"{c[0]}-{c[1]}-{c[2]}", marks=pytest.mark.slow) for c in slow]


@pytest.mark.parametrize("spec,h,norm", _bases())
def test_fem_ridge_graphs_merge_as_the_full_restart(spec, h, norm, monkeypatch):
    sol = solve(meshes.mesh(meshes.parse_base(spec), h), norm)
    seen = {}

    def twin(g, p, heights, spur_length):
        seen["input"], seen["args"] = copy.deepcopy(g), (p, heights, spur_length)
        seen["merges"] = naive_merge(g, p, heights, spur_length)
        seen["output"] = copy.deepcopy(g)

    with monkeypatch.context() as m:
        m.setattr(fr, "merge_close_junctions", twin)
        want = fr.fem_ridges(sol)
    g = seen["input"]
    assert jm.merge_close_junctions(g, *seen["args"]) == seen["merges"]
    assert _same_graph(g, seen["output"])
    got = fr.fem_ridges(sol)
    assert _same_graph(got.graph, want.graph)
    assert len(got.ridges) == len(want.ridges) and got.pruned_edges == want.pruned_edges
    for x, y in zip(got.ridges, want.ridges):
        assert np.array_equal(x.points, y.points) and np.array_equal(x.heights, y.heights)
    assert np.array_equal(got.junctions, want.junctions) and np.array_equal(got.endpoints, want.endpoints)
