r"""Local refinement on bare arrays: red-green-blue refinement of marked triangles, and red refinement.

The tolerance loop (:mod:`continuum.tolerance`) refines a mesh many times and needs only its
nodes, elements, edges and boundary; scikit-fem builds those by sorting the edge keys at
every construction (``facets``, ``t2f``, ``f2t``, and again inside ``refined()``), which took
half of a vicsek:3 run. Here they come from linear numba kernels
(:mod:`continuum._bisect_kernels`), and a :class:`skfem.MeshTri` is built once, at the end.

*Red-green-blue.* As scikit-fem's ``refined(marked)`` (the same meshes, up to ties between
equally long edges): a marked element has its three edges marked; the closure marks the
longest edge of every element that has a marked edge; elements with three marked edges are
split red (four similar children), the others along their longest edge (green), once more
along a second marked edge (blue). Embedded lines (the l1 valleys) stay unions of edges.

*Why not newest-vertex bisection.* Splitting marked elements by two bisections instead of red
(children alternate between two shapes, with right and obtuse angles) reached vicsek:3 l2
T = 4e-4 with 11k nodes instead of 77k (its ridges lie along the axes and diagonals of the
bisected squares), but the two-level estimate fell below the true error at ridge junctions
of generic polygons: star l2 T = 1e-3 ended with true 1.06e-3, convex:9:3 l2 T = 4e-4 with
4.8e-4 (estimate / true 0.8-0.94; grading the closure by one ring did not help).

*No predicted multi-step refinement.* Halving an element as often as its score (estimate / T)
and the order p predict (children inheriting score x :math:`2^{-p/2}` per bisection) over-refined:
the coarse estimate is not yet asymptotic where the mesh does not resolve the base (an arm one
element wide has :math:`u_M = 0`), measured vicsek:3 l1 at T = 4e-4 (bisection): 189k nodes
with two halvings per level against 85k with one, and 428k nodes without reaching T with four.
"""

from __future__ import annotations

import numpy as np

from continuum import _bisect_kernels as K

__all__ = ["boundary", "refine_marked", "start", "uniform"]


def start(p, t) -> tuple[np.ndarray, np.ndarray]:
    """Contiguous float nodes and int64 elements, each element's longest edge first (edge 0)."""
    p = np.ascontiguousarray(p, dtype=float)
    return p, K.longest_edge_first(p, np.ascontiguousarray(t, dtype=np.int64))


def boundary(p, t) -> dict:
    """Edges, element-to-edge map, boundary edges and boundary nodes of a triangle mesh."""
    edges, t2e, count = K.mesh_edges(t, p.shape[1])
    bedge = count == 1
    nodes = np.zeros(p.shape[1], dtype=bool)
    nodes[edges[:, bedge].ravel()] = True
    return {"edges": edges, "t2e": t2e, "boundary_edges": bedge, "boundary_nodes": nodes}


def uniform(p, t, b: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Red refinement (node n + j is the midpoint of edge j) and its boundary nodes."""
    pf, tf = K.red_refine(p, t, b["edges"], b["t2e"])
    return pf, tf, np.concatenate([b["boundary_nodes"], b["boundary_edges"]])


def refine_marked(p, t, marked, b: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Halve the ``marked`` elements (three edges bisected, four children) and close conformingly.

    ``b``, if given, is :func:`boundary` of the same ``(p, t)``: its edges are used instead of
    being found again.
    """
    edges, t2e = (b["edges"], b["t2e"]) if b is not None else K.mesh_edges(t, p.shape[1])[:2]
    mark = np.zeros(edges.shape[1], dtype=np.bool_)
    mark[t2e[:, marked].ravel()] = True
    K.close_marks(t2e, mark)
    return K.bisect_marked(p, t, edges, t2e, mark)
