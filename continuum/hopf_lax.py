r"""The Hopf-Lax (local variational) scheme on triangles, solved by monotone sweeps.

After Bornemann & Rasch (2006): at every free node

.. math::

    h_i = \min_{T \ni i} \ \min_{y \in e_T} \Big( h(y) + k\,\|x_i - y\| \Big),

with :math:`e_T` the edge of T opposite node i, :math:`h(y)` linear along it, and
:math:`\|\cdot\|` the metric dual to the slope bound (Euclidean for ``l2``, the l1 length
:math:`|dx| + |dy|` for ``l1``). The update is monotone in the neighbours' values, so
Gauss-Seidel sweeps started from a supersolution (here k times the shortest path along mesh
edges) decrease to the scheme's unique solution; each sweep visits the nodes in increasing
order of their current height, so information flows from the boundary inwards and a few
sweeps suffice.

The maximal pile (``continuum.maximal_pile``) satisfies the same inequalities with ``<=``, so
it lies below this solution; both converge to :math:`k\,d(x,\partial\Omega)`. This one needs
no optimiser and costs O(n) per sweep.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from continuum import _fem_kernels as K
from continuum.errors import SolverError
from continuum.p1 import P1Mesh, check_norm
from meshes.errors import InputError

__all__ = ["graph_distance", "hopf_lax", "hopf_lax_ordered"]


def graph_distance(p1: P1Mesh, norm: str = "l2") -> np.ndarray:
    """Shortest path to a boundary node along mesh edges, edge lengths in the dual metric."""
    from scipy.sparse.csgraph import dijkstra

    t = p1.tri
    i = np.concatenate([t[0], t[1], t[2]])
    j = np.concatenate([t[1], t[2], t[0]])
    d = p1.mesh.p[:, i] - p1.mesh.p[:, j]
    length = np.abs(d).sum(axis=0) if norm == "l1" else np.hypot(*d)
    g = sp.coo_matrix((length, (i, j)), shape=(p1.n_nodes,) * 2).tocsr()
    g = g.maximum(g.T)
    src = np.flatnonzero(p1.boundary)
    if src.size == 0:
        raise InputError("the mesh has no boundary node")
    dist = dijkstra(g, directed=False, indices=src, min_only=True)
    if not np.all(np.isfinite(dist)):
        raise InputError(f"{int((~np.isfinite(dist)).sum())} mesh nodes are not connected to the boundary")
    return dist


def hopf_lax(p1: P1Mesh, norm: str = "l2", k: float = 1.0, rtol: float = 1e-13,
             max_sweeps: int | None = None) -> tuple[np.ndarray, dict]:
    """Solve the Hopf-Lax scheme by Gauss-Seidel sweeps (numba).

    Parameters
    ----------
    p1 : P1Mesh
    norm : {"l2", "l1"}
    k : float
        Slope bound, ``tan(theta)``.
    rtol : float
        Stop when a sweep lowers no node by more than ``rtol`` times the mesh diameter.
    max_sweeps : int, optional
        Default ``50 + 2 sqrt(n_nodes)``; reaching it without convergence raises.

    Returns
    -------
    h : ndarray, shape (n_nodes,)
    info : dict
        ``sweeps`` done and the ``last_drop`` of the final sweep.

    Raises
    ------
    SolverError
        If the sweeps stop before the drop falls below the tolerance.
    """
    check_norm(norm)
    if not np.any(~p1.boundary):
        raise InputError("the mesh has no interior node: refine it (smaller h)")
    code = K.NORM_L1 if norm == "l1" else K.NORM_L2
    h = graph_distance(p1, norm)
    if max_sweeps is None:
        max_sweeps = int(50 + 2 * np.sqrt(p1.n_nodes))
    diam = float(np.ptp(p1.mesh.p, axis=1).max())
    # Renumber nodes by their starting height and elements by their lowest node: the sweeps
    # visit nodes in nearly that order, so memory is walked almost sequentially (measured
    # 0.8 s -> 0.2 s per sweep at 6e5 nodes).
    perm = np.argsort(h, kind="stable")
    inv = np.empty_like(perm)
    inv[perm] = np.arange(perm.size)
    tri = inv[p1.tri]
    tri = np.ascontiguousarray(tri[:, np.argsort(tri.min(axis=0), kind="stable")])
    ptr, pair = K.node_pair_csr(tri, p1.n_nodes)
    p = np.ascontiguousarray(p1.mesh.p[:, perm], dtype=float)
    fixed = np.ascontiguousarray(p1.boundary[perm])
    h = np.ascontiguousarray(h[perm])
    # One ascending sweep per pass, in the order of the current heights (a fast-marching
    # order without the heap): measured 5-14 sweeps on square, lshape, vicsek:3 at 1e4-4e4
    # nodes, against 6-42 for alternating sweeps in the fixed order of the graph distance.
    sweeps, last = 0, np.inf
    while sweeps < max_sweeps and last > rtol * diam:
        order = np.argsort(h, kind="stable").astype(np.int64)
        _, last = K.hopf_lax_sweeps(h, p, ptr, pair, order, fixed, code, rtol * diam, 1)
        sweeps += 1
    h = h[inv]
    if last > rtol * diam or not np.all(np.isfinite(h)):
        raise SolverError(f"Hopf-Lax sweeps did not converge in {sweeps} sweeps on {p1.n_nodes} nodes "
                          f"(last drop {last:.3g} > tolerance {rtol * diam:.3g})")
    return k * h, {"solver": "hopf-lax", "sweeps": int(sweeps), "last_drop": float(last * k)}


def hopf_lax_ordered(p: np.ndarray, tri: np.ndarray, fixed: np.ndarray, norm: str = "l2",
                     rtol: float = 1e-13, sources: np.ndarray | None = None,
                     source_heights: np.ndarray | None = None) -> tuple[np.ndarray, dict]:
    r"""The same scheme (k = 1) from a fast-marching upper bound, on bare arrays (no mesh checks).

    One ordered pass (:func:`continuum._fem_kernels.ordered_upper`: nodes accepted in
    increasing height, each updated from accepted neighbours only) gives a supersolution, hence
    an upper bound of the scheme's solution, and an order; one Gauss-Seidel sweep in that
    order and a heap of the nodes that dropped, whose neighbours are re-evaluated until none
    drops by more than the tolerance (:func:`continuum._fem_kernels.correct_descending`),
    lower it to the solution. On acute elements the pass is already the solution (the update
    is causal there); obtuse ones (Gmsh's, red-green refinement's right angles) leave a few
    corrections, re-evaluated locally instead of by whole sweeps.

    Parameters
    ----------
    p : ndarray, shape (2, n_nodes)
    tri : ndarray of int64, shape (3, n_elements)
    fixed : ndarray of bool, shape (n_nodes,)
        Boundary nodes (height 0).
    norm : {"l2", "l1"}
    rtol : float
        Stop when no node would drop by more than ``rtol`` times the mesh diameter.
    sources : ndarray, shape (m, 2), optional
        Boundary points whose distance (in the dual metric) every node may take directly:
        :math:`h_i = \min(\text{update}_i, \min_c \|x_i - c\|)`. Any boundary point c gives
        :math:`d(x) \le \|x - c\|`, so this never goes below the exact pile; given the reflex
        corners it makes the scheme exact in their cones, where :math:`d = \|x - c\|` and the
        plain scheme overestimates (the chord above the cone) and carries that outwards.
    source_heights : ndarray, shape (n_nodes,), optional
        The nodes' distances to ``sources``, if already known (used instead of ``sources``;
        the tolerance loop queries them once for a mesh and its refinement).

    Returns
    -------
    h : ndarray
    info : dict
        ``corrections``: node updates evaluated after the checking sweep.
    """
    code = K.NORM_L1 if norm == "l1" else K.NORM_L2
    p = np.ascontiguousarray(p, dtype=float)
    tri = np.ascontiguousarray(tri, dtype=np.int64)
    fixed = np.ascontiguousarray(fixed, dtype=np.bool_)
    n = p.shape[1]
    ptr, pair = K.node_pair_csr(tri, n)
    h = np.full(n, np.inf)
    if source_heights is not None:
        h = np.array(source_heights, dtype=float)  # a copy: the pass overwrites it
    elif sources is not None and len(sources):
        h = K.nearest_distance(p, np.ascontiguousarray(sources, dtype=float).reshape(-1, 2), code)
    order = K.ordered_upper(h, p, ptr, pair, fixed, code)
    if order.size < n:
        raise InputError(f"{n - order.size} mesh nodes are not connected to the boundary")
    tol = rtol * float(np.ptp(p, axis=1).max())
    work = K.correct_descending(h, p, ptr, pair, order, fixed, code, tol)
    if work < 0 or not np.all(np.isfinite(h)):
        raise SolverError(f"Hopf-Lax correction overflowed its heap or left non-finite heights on {n} nodes")
    return h, {"solver": "hopf-lax", "start": "ordered", "corrections": int(work)}
