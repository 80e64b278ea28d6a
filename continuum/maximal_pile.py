r"""The discrete maximal pile: the largest P1 function with the slope bound on every element.

.. math::

    \max_{h \in V_h} \int_\Omega h \quad \text{subject to} \quad
    \|\nabla h|_T\|_* \le k \ \ \forall T, \qquad h = 0 \text{ on boundary nodes},

with :math:`\|\cdot\|_*` the Euclidean norm (``l2``) or :math:`\max(|h_x|, |h_y|)` (``l1``).
Every admissible P1 function is k-Lipschitz in the norm's dual metric and vanishes on the
boundary, so it lies below :math:`k\,d(x, \partial\Omega)`; the maximal one is the discrete pile.

``l1`` is a sparse linear programme (HiGHS through ``scipy.optimize.linprog``), ``l2`` a
second-order-cone programme (Clarabel). The optimum is exact to the solver's tolerance; the
cost grows faster than linearly with the number of nodes. (Raising one node at a time to the
largest value its elements allow does *not* reach this optimum: with the round ``l2`` ball two
neighbours across a saturated element block each other.)

The problem is homogeneous of degree one in k, so every route solves k = 1 and scales.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from continuum.errors import SolverError
from continuum.p1 import P1Mesh, check_norm
from meshes.errors import InputError

__all__ = ["maximal_pile_lp"]


def _free_columns(p1: P1Mesh):
    free = np.flatnonzero(~p1.boundary)
    if free.size == 0:
        raise InputError("the mesh has no interior node: refine it (smaller h)")
    return free


def maximal_pile_lp(p1: P1Mesh, norm: str = "l2", k: float = 1.0) -> tuple[np.ndarray, dict]:
    """Maximal pile by linear (``l1``) or second-order-cone (``l2``) programming.

    Parameters
    ----------
    p1 : P1Mesh
    norm : {"l2", "l1"}
    k : float
        Slope bound, ``tan(theta)``.

    Returns
    -------
    h : ndarray, shape (n_nodes,)
        Nodal heights.
    info : dict
        Solver name, status, iterations, objective.

    Raises
    ------
    SolverError
        If the solver does not report an optimal solution.
    """
    check_norm(norm)
    free = _free_columns(p1)
    gx, gy = p1.gradient_matrix()
    gx, gy = gx[:, free].tocsc(), gy[:, free].tocsc()
    w = p1.lumped_mass[free]
    h = np.zeros(p1.n_nodes)
    if norm == "l1":
        from scipy.optimize import linprog

        a = sp.vstack([gx, -gx, gy, -gy]).tocsr()
        b = np.ones(a.shape[0])
        res = linprog(-w, A_ub=a, b_ub=b, bounds=(None, None), method="highs")
        if res.status != 0:
            raise SolverError(f"HiGHS linear programme failed on {p1.n_nodes} nodes: {res.message}")
        h[free] = res.x
        info = {"solver": "highs", "status": res.message, "iterations": int(getattr(res, "nit", -1))}
    else:
        import clarabel

        ne = p1.n_elements
        # Clarabel: A x + s = b, s in K.  s_e = (1, gx_e h, gy_e h) in the 3-dimensional
        # Lorentz cone, i.e. b_e = (1, 0, 0) and A rows (0, -gx_e, -gy_e).
        blocks = sp.vstack([sp.csr_matrix((ne, free.size)), -gx, -gy]).tocsr()
        perm = np.arange(3 * ne).reshape(3, ne).T.ravel()  # interleave rows element by element
        a = blocks[perm].tocsc()
        b = np.zeros(3 * ne)
        b[0::3] = 1.0
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        # Default tolerances (1e-8): tighter ones end in AlmostSolved on 4k nodes; 1e-8 is
        # far below the discretisation error of every mesh in the convergence studies.
        solver = clarabel.DefaultSolver(sp.csc_matrix((free.size, free.size)), -w, a, b,
                                        [clarabel.SecondOrderConeT(3)] * ne, settings)
        sol = solver.solve()
        if str(sol.status) not in ("Solved", "SolverStatus.Solved"):
            raise SolverError(f"Clarabel cone programme failed on {p1.n_nodes} nodes: status {sol.status}")
        h[free] = np.asarray(sol.x)
        info = {"solver": "clarabel", "status": str(sol.status), "iterations": int(sol.iterations)}
    return k * h, info
