r"""Ridges of a P1 pile: the interior edges where the pile's surface turns, as a polyline graph.

A P1 function is smooth inside elements; its kinks are mesh edges, but a scheme spreads a crest's
kink over a band of about two element rows, so one edge sees only part of the turn (on
koch-quadratic:3, hopf-lax, too little to pass the threshold along whole crests:
``tests/test_fem_ridges.py::test_smeared_crest_is_seen_across_its_band``). An interior edge
between elements :math:`T_1, T_2` (unit normal :math:`n` from :math:`T_1` to :math:`T_2`) is a
*ridge edge* when

.. math::

    \max_{A \in P_1,\, B \in P_2,\ (\nabla h|_B - \nabla h|_A) \cdot n < -c\,|\nabla h|_B - \nabla h|_A|}
    \angle(\nabla h|_A, \nabla h|_B) > \alpha
    \quad\text{and}\quad (\nabla h|_{T_2} - \nabla h|_{T_1}) \cdot n < 0
    \quad\text{and}\quad \angle(\nabla h|_{T_1}, \nabla h|_{T_2}) \ge \min(s \cdot \text{turn}, \alpha^+),

where :math:`P_i` is :math:`T_i` and its neighbours up to ``reach`` facet steps away (not
through the edge), the turn is the maximum on the left, :math:`c` is ``CREST_COSINE`` and
:math:`s` is ``CREST_SHARE``: the surface turns by more than the threshold :math:`\alpha`
across the band the edge lies in (the turn of the surface, not of one edge), h is concave
across the edge
(a crest; the convex kinks are valleys, which sit at reflex corners), and the edge's own turn
is at least ``CREST_SHARE`` of the band's (the edges beside the band see its whole turn too) or
itself exceeds :math:`\alpha` (an edge that alone carries the kink is always a ridge edge).

Four steps turn the marked edges into polylines (networkx):

0. *bridging* -- a ridge that crosses the mesh obliquely may mark only every other edge it
   crosses; each end point is joined to the nearest marked node of another component within
   its own elements.
1. *thinning* -- the marked edges form a band of one to three edges: edges are visited in
   increasing turn angle and removed while their two ends stay
   joined by at most ``band`` other marked edges. Short cycles (the band) go, long cycles
   (a ridge loop around a hole) stay.
2. *pruning* -- terminal branches (end point to junction) are removed, repeatedly, when
   (a) they end inside (height above :math:`k h_{max}`, more than an element from the
   boundary), are shorter than :math:`5 h_{max}` and end within ``BAND_WIDTH`` longest edges
   of another node: spurs of a thick band (a ridge whose turn fades below the threshold
   inside, e.g. the bisector of two reflex vertices, ends inside too, but reaches away from
   the network); or (b) they are shorter than ``min_branch``. Near a wiggly boundary every
   small convex bump spawns a short branch that does reach the boundary: real medial axis,
   but describing boundary detail below ``min_branch``; (c) components shorter in total than
   ``min_branch`` (the ridges between two bumps, detached from the network) go too. The
   default (the longest edge) only removes what the mesh cannot resolve (twice that already
   cut the real 0.026-long branches at the arm tips of vicsek:3); a larger value
   coarse-grains the boundary.
   Junctions joined by a chain shorter than :math:`5 h_{max}` are then merged (and a triangle
   a merge closes is opened between two of its junctions).
3. *splitting* -- the graph is cut at junctions (degree >= 3) and end points (degree 1) into
   polylines; a cycle without junctions becomes a closed polyline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.junction_merge import edge_length as _edge_length
from continuum.junction_merge import merge_close_junctions
from meshes.errors import InputError

__all__ = ["FemRidge", "FemRidges", "fem_ridges", "ridge_edges"]

#: A spur of a thick band (1 to 2 edges wide) ends within this many longest edges of a node off
#: it; a ridge tip that reaches farther away from the network is kept (see ``_prune``).
BAND_WIDTH = 2.0

#: Facet steps from each side's element within which :func:`ridge_edges` compares gradients: the
#: scheme spreads a crest's kink over about two rows of elements, one step each side spans them;
#: two steps already mark false crests where the gradients turn smoothly (koch-quadratic:3).
REACH = 1

#: A pair of elements counts as a crest across a facet when the gradient jump points against the
#: facet's normal by more than this cosine: a crest's jump is normal to the crest, and the facets
#: of the band it marks lie within 60 degrees of it on a quality mesh (margin to 75.5 degrees).
#: Pairs that are merely concave (cosine just below 0) are scheme noise in a reflex corner's
#: fan, where the gradients turn fast (vicsek:3 at h = 0.0025 had a false crest there).
CREST_COSINE = 0.25

#: A marked facet carries at least this share of the band's turn itself (or alone exceeds the
#: threshold): with ``reach`` 1 the facets one row off a crest see the whole band too, and marking
#: them doubles the band (two parallel tracks in vicsek:3's arms, spurs that thinning and pruning
#: cannot tell from tips). The middle facet of a kink smeared over two rows carries about a third
#: to a half of it; checked by ``tests/test_fem_ridges.py`` (vicsek:3's ends, the sawtooth's
#: network, the oblique diagonal) and ``tests/test_compare_ridges.py`` (lshape's l1 network).
CREST_SHARE = 0.4


@dataclass(frozen=True, eq=False)
class FemRidge:
    """One polyline of the ridge network: ``points (n, 2)`` and the pile's ``heights (n,)`` on them."""

    points: np.ndarray
    heights: np.ndarray

    @property
    def length(self) -> float:
        return float(np.hypot(*np.diff(self.points, axis=0).T).sum())


@dataclass(frozen=True, eq=False)
class FemRidges:
    """The ridge network: polylines, junctions ``(j, 2)``, end points ``(e, 2)``, the networkx graph."""

    ridges: list
    junctions: np.ndarray
    endpoints: np.ndarray
    graph: object
    pruned_edges: int

    def points(self) -> np.ndarray:
        """All polyline vertices, shape (n, 2)."""
        pts = [r.points for r in self.ridges]
        return np.concatenate(pts) if pts else np.empty((0, 2))


def _neighbours(mesh) -> np.ndarray:
    """(3, n_elements): the element across each local facet, -1 on the boundary."""
    t2f, f2t = np.asarray(mesh.t2f), np.asarray(mesh.f2t)
    a, b = f2t[0, t2f], f2t[1, t2f]
    return np.where(a == np.arange(t2f.shape[1]), b, a)


def _side(nb: np.ndarray, t: np.ndarray, other: np.ndarray, reach: int) -> np.ndarray:
    """(m, n): ``t`` and the elements up to ``reach`` facet steps from it that do not step into
    ``other`` (the element across the edge), -1 where there is none. Repeats are harmless."""
    cur, out = t[None], [t[None]]
    for _ in range(reach):
        nxt = np.where(np.repeat(cur >= 0, 3, axis=0), nb[:, cur].reshape(-1, len(t)), -1)
        cur = np.where(nxt == other, -1, nxt)
        out.append(cur)
    return np.concatenate(out)


def ridge_edges(sol, angle: float = 30.0, reach: int = REACH) -> tuple[np.ndarray, np.ndarray]:
    """Interior facets of ``sol.mesh`` that are crests turning by more than ``angle`` degrees.

    The turn of a facet is the largest angle between the gradients of an element on one side
    and an element on the other, among the elements up to ``reach`` facet steps from the
    facet's two elements, over the pairs whose gradient jump is a crest's across the facet
    (see the module docstring); the facet's own two elements must be concave and turn by at
    least ``CREST_SHARE`` of it or by more than ``angle``. Returns the facet
    indices and their turn angles in degrees.
    """
    mesh = sol.mesh
    f2t = np.asarray(mesh.f2t)
    inner = np.flatnonzero(f2t[1] >= 0)
    t1, t2 = f2t[0, inner], f2t[1, inner]
    p = mesh.p
    a, b = p[:, mesh.facets[0, inner]], p[:, mesh.facets[1, inner]]
    normal = np.stack([b[1] - a[1], a[0] - b[0]])
    centre1 = p[:, mesh.t[:, t1]].mean(axis=1)
    # Orient the normal from T1 to T2: T1's centroid must lie behind it.
    normal = normal * np.sign(np.einsum("ij,ij->j", normal, a - centre1))
    g = sol.grad
    gn = np.hypot(*g.T)
    # Flat elements (only on degenerate piles) have no direction: never a ridge.
    flat = gn <= 1e-9 * sol.k
    nb = _neighbours(mesh)
    s1, s2 = _side(nb, t1, t2, reach), _side(nb, t2, t1, reach)
    turn = np.zeros(len(inner))
    for e1 in s1:
        for e2 in s2:
            ok = (e1 >= 0) & (e2 >= 0)
            i1, i2 = np.where(ok, e1, 0), np.where(ok, e2, 0)
            ok &= ~flat[i1] & ~flat[i2]
            g1, g2 = g[i1], g[i2]
            jump = g2 - g1
            concave = np.einsum("ij,ji->i", jump, normal) < -CREST_COSINE * np.hypot(*jump.T) * np.hypot(*normal)
            cos = np.einsum("ij,ij->i", g1, g2) / np.where(ok, gn[i1] * gn[i2], 1.0)
            pair = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
            turn = np.where(ok & concave, np.maximum(turn, pair), turn)
    # The facet itself must be a concave kink carrying its share of the turn: near a reflex
    # corner the gradients fan out (a convex cone) and scheme noise makes some far pair concave;
    # the facets beside a crest's band see the band's turn but carry none of it.
    jump = g[t2] - g[t1]
    concave = np.einsum("ij,ji->i", jump, normal) < 0
    cos = np.einsum("ij,ij->i", g[t1], g[t2]) / np.maximum(gn[t1] * gn[t2], 1e-300)
    own = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    keep = concave & ~flat[t1] & ~flat[t2] & ((own > angle) | ((turn > angle) & (own >= CREST_SHARE * turn)))
    return inner[keep], turn[keep]


def _terminal_branches(g):
    """Paths from each end point to the first node of degree != 2."""
    out = []
    for leaf in [n for n in g.nodes if g.degree(n) == 1]:
        path, prev, cur = [leaf], None, leaf
        while True:
            nxt = [m for m in g.neighbors(cur) if m != prev]
            if len(nxt) != 1:
                break
            prev, cur = cur, nxt[0]
            path.append(cur)
            if g.degree(cur) != 2:
                break
        out.append(path)
    return out


def _bridge(g, sol) -> None:
    """Join each end point to the nearest node of another component that shares an element with
    it: a ridge crossing the mesh obliquely marks edges that touch only every other element."""
    import networkx as nx

    mesh, p = sol.mesh, sol.mesh.p
    comp = {n: c for c, nodes in enumerate(nx.connected_components(g)) for n in nodes}
    ends = [n for n in g.nodes if g.degree(n) == 1]
    if not ends:
        return
    ptr, elem, _ = sol.p1.node_elements
    for u in ends:
        around = np.unique(mesh.t[:, elem[ptr[u]:ptr[u + 1]]])
        cand = [int(v) for v in around if v in comp and comp[v] != comp[u]]
        if cand:
            v = min(cand, key=lambda w: np.hypot(*(p[:, w] - p[:, u])))
            g.add_edge(u, v, turn=0.0, length=_edge_length(p, u, v))
            old, new = comp[v], comp[u]
            for n in [n for n, c in comp.items() if c == old]:
                comp[n] = new


def _thin(g, p, band: int) -> None:
    """Remove edges, weakest first, only while a detour of <= ``band`` edges keeps the ends joined."""
    import networkx as nx

    for u, v, t in sorted(g.edges(data="turn"), key=lambda e: e[2]):
        g.remove_edge(u, v)
        near = nx.single_source_shortest_path_length(g, u, cutoff=band)
        if v not in near:
            g.add_edge(u, v, turn=t, length=_edge_length(p, u, v))
    g.remove_nodes_from([n for n in list(g.nodes) if g.degree(n) == 0])


def _in_band(tree, nodes, p, path, width: float) -> bool:
    """Whether the branch's end point lies within ``width`` of a node off the branch: a spur of
    a thick band, not a ridge reaching away from the network (one that fades out inside).
    ``tree`` is a cKDTree of the graph's ``nodes`` (their coordinates, in that order)."""
    on = set(path)
    return any(int(nodes[i]) not in on for i in tree.query_ball_point(p[:, path[0]], width))


def _prune(g, p, heights, min_branch: float, spur_height: float, spur_length: float, band_width: float) -> int:
    """Cut interior spurs (band artefacts), branches shorter than ``min_branch`` and whole
    components shorter than it (boundary detail that does not join the network); returns the
    number of edges cut."""
    import networkx as nx
    from scipy.spatial import cKDTree

    pruned = 0
    while True:
        cut = []
        nodes = np.fromiter(g.nodes, dtype=np.int64, count=g.number_of_nodes())
        tree = cKDTree(p[:, nodes].T) if len(nodes) else None
        for path in _terminal_branches(g):
            if g.degree(path[-1]) < 3:
                continue  # an isolated path: the whole component, never pruned away
            length = sum(g.edges[a, b]["length"] for a, b in zip(path[:-1], path[1:]))
            spur = (heights[path[0]] > spur_height and length < spur_length
                    and _in_band(tree, nodes, p, path, band_width))
            if length < min_branch or spur:
                cut.append(path)
        if not cut:
            break
        for path in cut:
            for a, b in zip(path[:-1], path[1:]):
                if g.has_edge(a, b):
                    g.remove_edge(a, b)
                    pruned += 1
        g.remove_nodes_from([n for n in list(g.nodes) if g.degree(n) == 0])
    for comp in list(nx.connected_components(g)):
        if sum(d for _, _, d in g.subgraph(comp).edges(data="length")) < min_branch:
            pruned += g.subgraph(comp).number_of_edges()
            g.remove_nodes_from(comp)
    return pruned


def _open_triangles(g) -> None:
    """Open each 3-cycle, which a merge of close junctions can close (the frame's corners, l1):
    remove its weakest edge between two junctions (an edge with an end of degree 2 would leave an
    end point), or, a loop hanging from one junction, its two other nodes."""
    import networkx as nx

    for cyc in [c for c in nx.cycle_basis(g) if len(c) == 3]:
        if not all(g.has_node(n) for n in cyc):
            continue
        edges = [(u, v) for u, v in zip(cyc, cyc[1:] + cyc[:1])
                 if g.has_edge(u, v) and g.degree(u) >= 3 and g.degree(v) >= 3]
        if edges:
            g.remove_edge(*min(edges, key=lambda e: g.edges[e]["turn"]))
        else:
            g.remove_nodes_from([n for n in cyc if g.degree(n) == 2])


def _node_paths(g) -> list[list[int]]:
    """Polylines of nodes between nodes of degree != 2, then the junction-free cycles."""
    import networkx as nx

    ridges, seen = [], set()
    stops = {n for n in g.nodes if g.degree(n) != 2}
    for s in stops:
        for nb in g.neighbors(s):
            if (s, nb) in seen:
                continue
            path, prev, cur = [s], s, nb
            seen.add((s, nb))
            while True:
                path.append(cur)
                if cur in stops:
                    seen.add((cur, prev))
                    break
                nxt = [m for m in g.neighbors(cur) if m != prev][0]
                prev, cur = cur, nxt
            ridges.append(path)
    on_paths = {n for r in ridges for n in r}
    for comp in nx.connected_components(g):
        if not comp & on_paths:
            cyc = [u for u, _ in nx.find_cycle(g.subgraph(comp))]
            ridges.append(cyc + cyc[:1])
    return ridges


def fem_ridges(sol, angle: float = 30.0, min_branch: float | None = None, band: int = 3,
               reach: int = REACH) -> FemRidges:
    """Ridge network of a P1 pile.

    The mesh edges across whose band the pile's surface turns by more than ``angle`` are bridged where a ridge
    crosses the mesh obliquely, thinned to a one-edge-wide network, pruned of spurs and short
    branches, and cut into polylines between junctions and end points.

    Parameters
    ----------
    sol : FemSolution
    angle : float
        Threshold in degrees, in (0, 180), on the turn of the surface's gradient across a crest
        (the turn of :math:`\\nabla d` of ``exact_ridges``), measured across the band of elements
        the scheme spreads the kink over.
    min_branch : float, optional
        Terminal branches shorter than this are pruned; default the longest mesh edge.
    band : int
        Thinning removes an edge while its ends stay joined by at most this many edges.
    reach : int
        Facet steps from an edge's two elements within which gradients are compared (0: the
        edge's own two elements).

    Returns
    -------
    FemRidges
    """
    import networkx as nx

    if not 0 < angle < 180:
        raise InputError(f"ridge angle threshold must be in (0, 180) degrees, got {angle}")
    mesh = sol.mesh
    facets, turn = ridge_edges(sol, angle, reach)
    p = mesh.p
    h_max = sol.p1.h_max
    if min_branch is None:
        min_branch = h_max
    g = nx.Graph()
    for f, t in zip(facets, turn):
        u, v = int(mesh.facets[0, f]), int(mesh.facets[1, f])
        g.add_edge(u, v, turn=float(t), length=_edge_length(p, u, v))
    _bridge(g, sol)
    _thin(g, p, band)
    spur_length = 5.0 * h_max
    pruned = _prune(g, p, sol.h, min_branch, spur_height=sol.k * h_max, spur_length=spur_length,
                    band_width=BAND_WIDTH * h_max)
    merge_close_junctions(g, p, sol.h, spur_length)
    _open_triangles(g)
    lines = [FemRidge(points=p[:, r].T.copy(), heights=sol.h[r].copy()) for r in _node_paths(g)]
    junctions = np.array([p[:, n] for n in g.nodes if g.degree(n) >= 3]).reshape(-1, 2)
    endpoints = np.array([p[:, n] for n in g.nodes if g.degree(n) == 1]).reshape(-1, 2)
    return FemRidges(ridges=lines, junctions=junctions, endpoints=endpoints, graph=g, pruned_edges=pruned)
