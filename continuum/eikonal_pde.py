r"""The PDE route: vanishing viscosity, Newton's method with continuation in the viscosity.

For :math:`u = h / k` (the problem is homogeneous in k) solve on P1 elements

.. math::

    \varepsilon \int_\Omega \nabla u \cdot \nabla v + \int_\Omega \big(H_\delta(\nabla u) - 1\big)\, v = 0
    \quad \forall v \in V_h^0, \qquad u = 0 \text{ on } \partial\Omega,

with :math:`H(p) = |p|` (``l2``) or :math:`\max(|p_x|, |p_y|)` (``l1``), smoothed as
:math:`|a| \approx \sqrt{a^2 + \delta^2}` so that Newton's Jacobian exists. As
:math:`\varepsilon \to 0` the solution tends to the viscosity solution, the distance to the
boundary. Continuation: start at :math:`\varepsilon = 1` (an almost linear problem) and divide by
``factor`` down to :math:`\varepsilon = c_\varepsilon h`, each stage a damped Newton solve from the
previous one. Galerkin is stable while the cell Peclet number :math:`h / (2\varepsilon)` stays
below about one, which is what sets the final :math:`\varepsilon \propto h` and makes this route
first order at best. Assembled with scikit-fem.
"""

from __future__ import annotations

import numpy as np

from continuum.errors import SolverError
from continuum.p1 import P1Mesh, check_norm
from meshes.errors import InputError

__all__ = ["viscosity_newton"]


def _hamiltonian(px, py, norm, delta):
    """Smoothed H and its gradient (dH/dpx, dH/dpy)."""
    if norm == "l2":
        r = np.sqrt(px * px + py * py + delta * delta)
        return r, px / r, py / r
    ax, ay = np.sqrt(px * px + delta * delta), np.sqrt(py * py + delta * delta)
    dxy = ax - ay
    s = np.sqrt(dxy * dxy + delta * delta)
    # max(a, b) ~ (a + b + |a - b|) / 2 with the same smoothing of |.|
    val = 0.5 * (ax + ay + s)
    dax, day = px / ax, py / ay
    return val, 0.5 * (1 + dxy / s) * dax, 0.5 * (1 - dxy / s) * day


def viscosity_newton(p1: P1Mesh, norm: str = "l2", k: float = 1.0, c_eps: float = 0.5,
                     factor: float = 2.0, rtol: float = 1e-10, max_newton: int = 30) -> tuple[np.ndarray, dict]:
    """Vanishing-viscosity solution by Newton continuation.

    Parameters
    ----------
    p1 : P1Mesh
    norm : {"l2", "l1"}
    k : float
    c_eps : float
        Final viscosity is ``c_eps * h_max`` (``h_max`` the longest edge).
    factor : float
        Viscosity ratio between continuation stages.
    rtol : float
        Newton stops when the residual's max norm falls below ``rtol`` times the initial one.
    max_newton : int
        Newton iterations allowed per stage; exceeding them raises.

    Returns
    -------
    h : ndarray, shape (n_nodes,)
    info : dict
        ``stages``, total ``newton`` iterations, final ``eps``.

    Raises
    ------
    SolverError
        If a Newton stage does not converge (no decrease along the damped direction, or
        too many iterations).
    """
    import skfem

    check_norm(norm)
    if factor <= 1 or c_eps <= 0:
        raise InputError(f"need factor > 1 and c_eps > 0, got {factor} and {c_eps}")
    mesh = p1.mesh
    basis = skfem.Basis(mesh, skfem.ElementTriP1())
    free = np.flatnonzero(~p1.boundary)
    if free.size == 0:
        raise InputError("the mesh has no interior node: refine it (smaller h)")
    eps_final = c_eps * p1.h_max
    # The smoothing of |.| costs O(delta) in u; keep it below the viscosity's own error.
    delta = 0.1 * eps_final

    residual, jacobian = _viscous_forms(norm, delta)
    u = np.zeros(p1.n_nodes)
    eps = max(1.0, eps_final)
    stages, total = 0, 0
    while True:
        stages += 1
        u, its = _newton_stage(u, eps, basis, free, residual, jacobian, rtol, max_newton)
        total += its
        if eps <= eps_final:
            break
        eps = max(eps / factor, eps_final)
    if not np.all(np.isfinite(u)):
        raise SolverError("vanishing-viscosity solution has non-finite values")
    return k * u, {"solver": "viscosity-newton", "stages": stages, "newton": total, "eps": eps}


def _viscous_forms(norm: str, delta: float):
    """The residual and Jacobian forms of :math:`-\\varepsilon\\Delta u + H_\\delta(\\nabla u) = 1`."""
    import skfem
    from skfem.helpers import dot, grad

    @skfem.BilinearForm
    def jacobian(u, v, w):
        _, bx, by = _hamiltonian(w.gx, w.gy, norm, delta)
        return w.eps * dot(grad(u), grad(v)) + (bx * grad(u)[0] + by * grad(u)[1]) * v

    @skfem.LinearForm
    def residual(v, w):
        val, _, _ = _hamiltonian(w.gx, w.gy, norm, delta)
        return w.eps * (w.gx * grad(v)[0] + w.gy * grad(v)[1]) + (val - 1.0) * v

    return residual, jacobian


def _newton_stage(u, eps, basis, free, residual, jacobian, rtol, max_newton):
    """Damped Newton at one viscosity ``eps`` from ``u``; returns the solution and its iterations."""
    n_nodes = u.size
    r0 = None
    for it in range(max_newton + 1):
        g = basis.interpolate(u).grad
        fields = {"gx": g[0], "gy": g[1], "eps": eps}
        r = residual.assemble(basis, **fields)[free]
        rn = float(np.abs(r).max())
        r0 = rn if r0 is None else r0
        if rn <= rtol * max(r0, 1e-300) or rn < 1e-14:
            return u, it
        if it == max_newton:
            raise SolverError(f"Newton did not converge at viscosity {eps:.3g} in {max_newton} "
                              f"iterations (residual {rn:.3g}, started at {r0:.3g}) on {n_nodes} nodes")
        a = jacobian.assemble(basis, **fields)
        du = np.zeros_like(u)
        du[free] = _solve_free(a, -r, free)
        # Damped Newton: halve the step until the residual's max norm decreases.
        step = 1.0
        while True:
            un = u + step * du
            gn = basis.interpolate(un).grad
            rn_new = float(np.abs(residual.assemble(basis, gx=gn[0], gy=gn[1], eps=eps)[free]).max())
            if rn_new < rn or step < 1e-4:
                break
            step *= 0.5
        if rn_new >= rn:
            raise SolverError(f"Newton stalled at viscosity {eps:.3g}: no decrease along the damped "
                              f"direction (residual {rn:.3g}) on {n_nodes} nodes")
        u = un
    raise AssertionError("unreachable")  # pragma: no cover


def _solve_free(a, rhs_free, free):
    import scipy.sparse.linalg as spla

    a = a.tocsr()[free][:, free].tocsc()
    return spla.spsolve(a, rhs_free)
