"""One entry point to every finite-element route: ``solve(mesh, norm, k, method) -> FemSolution``.

``solve(base, norm, k, tol=T)`` meshes and refines by itself until the estimated L-infinity
error is below T (:mod:`continuum.tolerance`).
"""

from __future__ import annotations

import time

import numpy as np

from continuum.errors import SolverError
from continuum.mesh_input import as_mesh
from continuum.p1 import P1Mesh, check_norm
from continuum.solution import FemSolution
from meshes.errors import InputError

__all__ = ["METHODS", "FemSolution", "solve"]

#: Routes to the critical-slope pile on a P1 mesh:
#: ``hopf-lax`` -- the local variational scheme, monotone sweeps (numba), O(n) per sweep;
#: ``lp`` -- the discrete maximal pile, LP (HiGHS) for l1, SOCP (Clarabel) for l2;
#: ``viscosity`` -- vanishing viscosity, Newton continuation (scikit-fem assembly);
#: ``heat`` -- the heat method, two linear solves (scikit-fem assembly), ``l2`` only.
METHODS = ("heat", "hopf-lax", "lp", "viscosity")


def solve(mesh, norm: str = "l2", k: float = 1.0, method: str = "hopf-lax", tol: float | None = None, *,
          h: float | None = None, **options) -> FemSolution:
    r"""The critical-slope pile :math:`\|\nabla h\| = k`, :math:`h = 0` on the boundary, on a P1 mesh.

    Parameters
    ----------
    mesh : skfem.MeshTri, meshio.Mesh, P1Mesh, or a base (meshes.Base, spec str, shapely.Polygon)
        Boundary nodes are those of facets with a single element. A base is meshed first by
        :func:`meshes.mesh` at edge length ``h``, or, with ``tol``, coarsely and then refined.
    norm : {"l2", "l1"}
        ``l2``: :math:`|\nabla h|_2 \le k`; ``l1``: :math:`\max(|h_x|, |h_y|) \le k`.
    k : float
        The slope bound :math:`\tan\theta`, finite and > 0.
    method : {"hopf-lax", "lp", "viscosity", "heat"}
    h : float, optional
        Target mesh edge length when ``mesh`` is a base.
    tol : float, optional
        Target L-infinity error divided by k: ``mesh`` must then be a base, which is meshed
        coarsely, with the kinks known from the polygon as mesh edges (``align=False`` leaves
        them to the refinement), and refined where the two-level estimate says
        (:func:`continuum.tolerance.solve_to_tolerance`, hopf-lax only); ``info["estimate"]``
        is the estimated error (times k gives heights) and ``seconds`` the whole wall time.
    **options
        Passed to the route (``rtol``, ``max_sweeps``, ``c_eps``, ...; with ``tol``: ``h0``, ``align``,
        ``max_nodes``, ``cache``, ``progress``).

    Returns
    -------
    FemSolution

    Raises
    ------
    InputError
        Bad norm, method, k, or a degenerate mesh.
    SolverError
        The route did not converge, or returned non-finite values.
    """
    check_norm(norm)
    if method not in METHODS:
        raise InputError(f"method {method!r} is not one of {', '.join(METHODS)}")
    if tol is not None:
        if h is not None:
            raise InputError("tol= chooses the mesh itself: give h= or tol=, not both")
        if method != "hopf-lax":
            raise InputError(f"solve to a tolerance uses hopf-lax, not {method!r}")
        from continuum.tolerance import solve_to_tolerance
        from meshes.coerce import as_base

        # a base, a spec or a polygon; a mesh takes no tol (as_base refuses it)
        return solve_to_tolerance(as_base(mesh), tol, norm, k, **options)
    k = float(k)
    if not (np.isfinite(k) and k > 0):
        raise InputError(f"slope k must be finite and > 0, got {k}")
    mesh = as_mesh(mesh, h)  # meshing a base is not part of the solve's seconds
    t0 = time.perf_counter()
    p1 = mesh if isinstance(mesh, P1Mesh) else P1Mesh.from_mesh(mesh)
    # Every route is homogeneous of degree one in k: solve k = 1, scale at the end, so
    # k = 1e-3 or 1e3 cannot under- or overflow anything inside the solvers.
    if method == "hopf-lax":
        from continuum.hopf_lax import hopf_lax as route
    elif method == "heat":
        from continuum.heat_method import heat_method as route
    elif method == "lp":
        from continuum.maximal_pile import maximal_pile_lp as route
    else:
        from continuum.eikonal_pde import viscosity_newton as route
    u, info = route(p1, norm, 1.0, **options)
    if not np.all(np.isfinite(u)):
        raise SolverError(f"{method} returned non-finite heights")
    h = k * u
    seconds = time.perf_counter() - t0
    return FemSolution(mesh=p1.mesh, h=h, grad=p1.element_gradients(h), norm=norm, k=k, method=method,
                       seconds=seconds, info=info, geometry=p1)
