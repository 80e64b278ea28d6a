r"""The heat method (Crane, Weischedel & Wardetzky 2013) for the Euclidean pile, scikit-fem assembly.

Three linear solves on the P1 mesh:

1. one backward-Euler heat step from the boundary, :math:`(M + tK)\,u = 0` inside, :math:`u = 1`
   on the boundary, so that :math:`u \approx e^{-d/\sqrt t}` (Varadhan);
2. the unit field :math:`X = -\nabla u / |\nabla u|` on every element (``hypot``: the squares
   underflow first);
3. the Poisson problem :math:`\int \nabla\phi\cdot\nabla v = \int X\cdot\nabla v`, :math:`\phi = 0`
   on the boundary; :math:`h = k\phi`.

Only ``l2``: the heat kernel's short-time limit is the Euclidean distance. Measured on the
square (h = 0.05 ... 0.006, L-infinity at the nodes): :math:`t = h^2` gives order 0.64,
:math:`t = h^{1.5}` 0.29, :math:`t = h` 0.11 (0.24 with :math:`t = 0.1 h`); on fine meshes
:math:`t = h^2` stalls near 3e-3 (its floor is set by :math:`t / h^2`, see the anchors).
"""

from __future__ import annotations

import numpy as np

from continuum.errors import SolverError
from continuum.p1 import P1Mesh, check_norm
from meshes.errors import InputError

__all__ = ["heat_method"]


def heat_method(p1: P1Mesh, norm: str = "l2", k: float = 1.0, c_t: float = 1.0,
                t_power: float = 2.0) -> tuple[np.ndarray, dict]:
    """Distance by the heat method, scaled by k.

    Parameters
    ----------
    p1 : P1Mesh
    norm : {"l2"}
    k : float
    c_t, t_power : float
        Time step :math:`t = c_t\\,h_{max}^{p}`; ``p = 2`` (Crane's choice) measured best.

    Raises
    ------
    InputError
        For ``norm="l1"`` (the heat kernel knows only the Euclidean metric).
    SolverError
        If the heat solution underflows to zero at some node.
    """
    import scipy.sparse.linalg as spla
    import skfem
    from skfem.models.poisson import laplace, mass

    check_norm(norm)
    if norm != "l2":
        raise InputError("the heat method computes the Euclidean distance only: use norm l2")
    if not (c_t > 0 and t_power > 0):
        raise InputError(f"need c_t > 0 and t_power > 0, got {c_t} and {t_power}")
    basis = skfem.Basis(p1.mesh, skfem.ElementTriP1())
    kk, mm = laplace.assemble(basis), mass.assemble(basis)
    t = c_t * p1.h_max**t_power
    bnd = np.flatnonzero(p1.boundary)
    free = np.flatnonzero(~p1.boundary)
    if free.size == 0:
        raise InputError("the mesh has no interior node: refine it (smaller h)")
    a = (mm + t * kk).tocsr()
    u = np.zeros(p1.n_nodes)
    u[bnd] = 1.0
    u[free] = spla.spsolve(a[free][:, free].tocsc(), -a[free][:, bnd] @ u[bnd])
    if not np.all(u[free] > 0):
        raise SolverError(f"heat method: the heat solution underflows to 0 at {int((u[free] <= 0).sum())} nodes "
                          f"(distance / sqrt(t) too large, t = {t:.3g}): use a larger t")
    g = p1.element_gradients(u)
    norm_g = np.hypot(g[:, 0], g[:, 1])
    # An exactly zero gradient is a symmetric cancellation (a centre, a ridge element): no
    # direction there, X = 0 on that element.
    x = -g / np.where(norm_g > 0, norm_g, 1.0)[:, None]
    # Right-hand side: sum over elements of |T| X_T . grad(phi_i).
    rhs = np.zeros(p1.n_nodes)
    np.add.at(rhs, p1.tri.T, p1.areas[:, None] * np.einsum("ec,erc->er", x, p1.grads))
    phi = np.zeros(p1.n_nodes)
    kc = kk.tocsr()
    phi[free] = spla.spsolve(kc[free][:, free].tocsc(), rhs[free])
    if not np.all(np.isfinite(phi)):
        raise SolverError("heat method: the Poisson solve returned non-finite values")
    return k * phi, {"solver": "heat", "t": t}
