"""Contracting short junction-to-junction chains of a ridge graph, in near-linear time.

A FEM ridge network seen on a mesh that does not resolve a junction shows it twice, joined by
a short chain (the square's centre on a mesh without its diagonals); :func:`fem_ridges
<continuum.fem_ridges.fem_ridges>` contracts every such chain into its highest node. The
graph is a networkx graph whose edges carry ``turn`` and ``length``.
"""

from __future__ import annotations

import heapq

import numpy as np

__all__ = ["edge_length", "merge_close_junctions"]


def edge_length(p, u, v) -> float:
    """Euclidean length of the edge between nodes ``u`` and ``v`` of ``p`` (2, n)."""
    return float(np.hypot(*(p[:, u] - p[:, v])))


def _chain(g, j, nb) -> list:
    """The walk from ``j`` through its neighbour ``nb`` and on along nodes of degree 2, to the first
    node of another degree, both ends included; or back to ``j``, where :func:`_readers` starts at
    a node of degree 2 on a cycle without junctions."""
    path, prev, cur = [j], j, nb
    while g.degree(cur) == 2 and cur != j:
        path.append(cur)
        prev, cur = cur, next(m for m in g.neighbors(cur) if m != prev)
    path.append(cur)
    return path


def _short_chain(g, j, spur_length: float):
    """The first chain from junction ``j``, in ``g.neighbors`` order, that ends at another junction
    and is shorter than ``spur_length``; None if there is none."""
    for nb in g.neighbors(j):
        c = _chain(g, j, nb)
        if c[-1] != j and g.degree(c[-1]) >= 3 and sum(
                g.edges[u, v]["length"] for u, v in zip(c[:-1], c[1:])) < spur_length:
            return c
    return None


def _readers(g, nodes) -> set:
    """The junctions whose chains (:func:`_chain`) visit one of ``nodes``: those among ``nodes``
    and the junctions at the ends of the walks from each of ``nodes`` through each neighbour (a
    chain from ``j`` that visits ``m != j``, followed back from ``m``, is such a walk, to ``j``)."""
    out = {m for m in nodes if g.degree(m) >= 3}
    for m in nodes:
        out.update(e for e in (_chain(g, m, nb)[-1] for nb in g.neighbors(m)) if g.degree(e) >= 3)
    return out


def _contract(g, p, chain, keep) -> None:
    """Contract ``chain`` into its node ``keep``, which takes over the chain's other edges."""
    for drop in chain:
        if drop == keep:
            continue
        for nb in list(g.neighbors(drop)):
            if nb != keep and nb not in chain and not g.has_edge(keep, nb):
                g.add_edge(keep, nb, turn=g.edges[drop, nb]["turn"], length=edge_length(p, keep, nb))
        g.remove_node(drop)


def merge_close_junctions(g, p, heights, spur_length: float) -> list[list[int]]:
    """Contract junction-to-junction chains shorter than ``spur_length`` into their highest node:
    one junction seen twice (the square's centre on a mesh without its diagonals). Returns the
    merged chains in merge order.

    A merge changes the graph, so the order matters: each merge takes the first short chain of
    the current graph (the first junction in ``g.nodes`` order, then its neighbours in
    ``g.neighbors`` order; ``tests/naive`` walks the whole graph again after every merge). This
    is the same chain, found in near-linear time from a work list of junctions, kept by rank in
    the initial ``g.nodes`` order (nodes are only removed, so that is the current order), under
    the invariant: *a junction not in the list has no short chain*. It holds at the start (all
    junctions listed). The list's first junction ``j`` is then the graph's first junction with
    a short chain, if it has one (the junctions before it have none, being unlisted), and
    :func:`_short_chain` returns the chain the full walk would take at ``j``; if it has none,
    unlisting it keeps the invariant. A merge changes the adjacency (neighbours, their order,
    edge data) only of the set ``touched`` of chain nodes and neighbours of the dropped nodes,
    and the degree only of those, rising only at ``keep``. A junction's short chain depends on
    nothing but the degrees, adjacency and edge lengths of the nodes its chains visit, so the
    junctions whose chains visit no touched node (by :func:`_readers`, taken before the merge)
    keep theirs (none, if unlisted); the others, and ``keep``, are listed again.
    """
    rank = {n: i for i, n in enumerate(g.nodes)}
    order = list(g.nodes)
    work = [rank[n] for n in g.nodes if g.degree(n) >= 3]  # increasing: already a heap
    listed = set(work)
    merged = []
    while work:
        i = heapq.heappop(work)
        listed.discard(i)
        j = order[i]
        if j not in g or g.degree(j) < 3:
            continue
        chain = _short_chain(g, j, spur_length)
        if chain is None:
            continue
        merged.append(chain)
        keep = max(chain, key=lambda n: heights[n])  # the highest node
        touched = set(chain).union(*(g.neighbors(n) for n in chain if n != keep))
        stale = _readers(g, touched) | {keep}
        _contract(g, p, chain, keep)
        for n in stale:
            if rank[n] not in listed:
                listed.add(rank[n])
                heapq.heappush(work, rank[n])
    return merged
