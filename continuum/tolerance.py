r"""The Hopf-Lax pile to a requested L-infinity accuracy: two-level estimate, local refinement.

Start from a coarse Gmsh mesh :math:`M_0` and repeat:

1. solve the scheme on :math:`M_j` (:math:`u_M`) and on its uniform refinement :math:`F_j`
   (:math:`u_F`, every element split in four; :func:`continuum.bisection.uniform`);
2. estimate the error of :math:`u_M` by the two-level difference at its sample points
   (nodes, edge midpoints and centroids, where ``fem_errors`` measures the true error),

   .. math::

       \eta = C \max_{x} |u_M(x) - u_F(x)|, \qquad C = 2 \ (l2), \ 2.5 \ (l1);

   safeguarded by the slope deficit of :math:`u_M` (below);
3. stop if :math:`\eta \le T`, returning :math:`u_M` with ``estimate`` :math:`\eta`;
4. otherwise refine the marked elements of :math:`M_j` (red-green-blue, no re-meshing;
   :func:`continuum.bisection.refine_marked`) into :math:`M_{j+1}`.

The loop works on bare node and element arrays (edges and boundary from linear numba kernels);
a :class:`skfem.MeshTri` is built once, for the result.

*Why C = 2 (l2), 2.5 (l1).* The scheme converges with order p in h, so :math:`e_F \approx 2^{-p} e_M` and
:math:`e_M \le |u_M - u_F| + e_F` gives :math:`e_M \lesssim |u_M - u_F| / (1 - 2^{-p})`:
2 for p = 1 (l2: ridges, where the error is the O(h) kink of the interpolant, and the cones of
reflex corners), 2.5 for p = 0.75. The lower side, :math:`e_M \ge |u_M - u_F| - e_F`, gives
:math:`e_M \ge |u_M - u_F| / (1 + 2^{-p})`, so :math:`\eta / e_M \le 2 (1 + 2^{-p}) = 3`
for p = 1. The l1 pile converges with order ~0.6 on plain meshes (its valleys are
characteristics that carry the error, see docs/continuum.md); here the l1 valleys and axis
crests (:mod:`continuum.l1_kinks`, computed from the polygon) are mesh edges, which
brings it back to order ~0.9, and C = 2.5 (p = 0.75) for l1. Measured :math:`\eta / e_M`:
tests/test_tolerance.py.

*Safeguard.* Where the pile's structure sits inside an element whose edges all lie on single
planes of :math:`d` (e.g. the apex of the l1 pyramid at the tip of an arm, inside the middle
child of a triangle spanning the tip), :math:`u_M` and :math:`u_F` agree on the whole element
and the difference sees nothing. The slope does: :math:`|\nabla d| = 1` almost everywhere, and
the interpolant of a kinked :math:`d` has a shorter gradient (an average of unit vectors), so
each element also contributes :math:`\rho_T = \tfrac12 h_T (1 - |\nabla u_T|)_+`, which is below
the kink error :math:`\sim h_T [\nabla d] / 4` at ordinary ridges.

*Reflex corners as sources.* In the cone of a reflex corner c the pile is
:math:`\|x - c\|`; the plain scheme overestimates it on every element (the chord above a
convex cone, :math:`\sim h^2/(8r)` at distance r) and carries that outwards along the rays,
so its error there is :math:`\approx (h/8)\ln(R/h)` and a tolerance of 4e-4 on lshape needs
~1e6 nodes. Every node may therefore also take its distance to the nearest reflex corner
directly (``sources`` of :func:`continuum.hopf_lax.hopf_lax_ordered`). This never goes below
the exact pile (:math:`d(x) \le \|x - c\|` for every boundary point c) and is exact in the
cones; what is left is the O(h) kink at the ridges, which is not carried (characteristics
end there).

*Marking.* Element T is refined where its own estimate exceeds T or its slope deficit
exceeds T/2 (never nothing while the estimate, their maximum, is above T).
Marking also where the injection, the second difference of :math:`u_F` along an edge, exceeds
T/4 (refining ridges ahead of need) cost 13-66 % more nodes for the same tolerance (vicsek:3
87k against 77k, lshape 58k against 35k at T = 4e-4, l2).

*Warm start.* The previous level's solution is not used as the initial guess: interpolated
onto the refined mesh it lies *below* the new solution across every ridge (the coarse chord
under a concave kink), and the monotone Gauss-Seidel iteration ``h <- min(h, update)`` only
descends, so from there it would stop at a wrong fixed point. Each level starts instead from
one ordered, fast-marching pass (:func:`continuum.hopf_lax.hopf_lax_ordered`), an upper bound
by construction, lowered to the solution by local corrections.
"""

from __future__ import annotations

import time

import numpy as np

from continuum import bisection
from continuum.errors import SolverError
from continuum.hopf_lax import hopf_lax_ordered
from continuum.p1 import check_norm
from meshes.errors import InputError

__all__ = ["ESTIMATE_FACTOR", "solve_to_tolerance", "two_level"]

#: :math:`C = 1/(1 - 2^{-p})` of the two-level estimate per norm (module docstring): p = 1 for
#: l2; p = 0.75 for l1, whose order stays below 1 even with its kinks embedded (measured
#: 0.84-0.97; with C = 2 the dumbbell's l1 estimate fell to 0.78 x the true error at T = 4e-4).
ESTIMATE_FACTOR = {"l2": 2.0, "l1": 2.5}
#: The smallest tolerance accepted, relative to the base's size 1 (below it the node count
#: explodes: every halving of T doubles the nodes along the ridges).
MIN_TOL = 1e-5


def _sizes_and_slopes(p, t, edges, t2e, u, norm) -> tuple[np.ndarray, np.ndarray]:
    """Longest edge of each element and the length (dual to ``norm``) of the P1 gradient of ``u``."""
    h_t = np.hypot(*(p[:, edges[0]] - p[:, edges[1]]))[t2e].max(axis=0)
    x, y, uu = p[0, t], p[1, t], u[t]
    det = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])
    gx = ((uu[1] - uu[0]) * (y[2] - y[0]) - (uu[2] - uu[0]) * (y[1] - y[0])) / det
    gy = ((x[1] - x[0]) * (uu[2] - uu[0]) - (x[2] - x[0]) * (uu[1] - uu[0])) / det
    return h_t, (np.maximum(np.abs(gx), np.abs(gy)) if norm == "l1" else np.hypot(gx, gy))


def two_level(p, t, norm: str, sources=None) -> dict:
    """Solve on the mesh ``(p, t)`` and on its uniform refinement; the per-element estimate.

    Returns a dict with ``u`` (on the mesh), ``eta`` (per element: the largest
    :math:`|u_M - u_F|` at its nodes, edge midpoints and centroid, times
    :data:`ESTIMATE_FACTOR`, or the slope deficit ``rho`` if larger), ``rho``,
    ``fine_nodes``, ``corrections``.
    """
    b = bisection.boundary(p, t)
    pf, tf, fixed_f = bisection.uniform(p, t, b)  # new node n + j is the midpoint of edge j
    sd = None
    if sources is not None and len(sources):
        from scipy.spatial import cKDTree

        sd = cKDTree(sources).query(pf.T, p=1 if norm == "l1" else 2)[0]
    n, t2e = p.shape[1], b["t2e"]
    u, info = hopf_lax_ordered(p, t, b["boundary_nodes"], norm, source_heights=None if sd is None else sd[:n])
    uf, info_f = hopf_lax_ordered(pf, tf, fixed_f, norm, source_heights=sd)
    e = b["edges"]
    mid_f = uf[n:]
    d_node = np.abs(u - uf[:n])
    d_mid = np.abs(0.5 * (u[e[0]] + u[e[1]]) - mid_f)
    # The centroid lies in the middle child, whose nodes are the three edge midpoints.
    d_cen = np.abs(u[t].mean(axis=0) - mid_f[t2e].mean(axis=0))
    eta = np.maximum(np.maximum(d_node[t].max(axis=0), d_mid[t2e].max(axis=0)), d_cen)
    h_t, slope = _sizes_and_slopes(p, t, e, t2e, u, norm)
    rho = 0.5 * h_t * np.maximum(0.0, 1.0 - slope)
    return {"u": u, "eta": np.maximum(ESTIMATE_FACTOR[norm] * eta, rho), "rho": rho,
            "fine_nodes": int(uf.size),
            "corrections": (info["corrections"], info_f["corrections"])}


def solve_to_tolerance(base, tol: float, norm: str = "l2", k: float = 1.0, h0: float | None = None,
                       max_nodes: int = 1_000_000, cache: bool = True, progress=None):
    r"""The Hopf-Lax pile on ``base`` with estimated L-infinity error :math:`\le` ``tol``.

    Parameters
    ----------
    base : meshes.Base
    tol : float
        Target L-infinity error of the pile divided by k (the estimate is of :math:`h/k - d`).
    norm : {"l2", "l1"}
    k : float
    h0 : float, optional
        Size of the first Gmsh mesh; default 0.05 (the refinement does the rest).
    max_nodes : int
        Refuse (SolverError) to build a level whose uniform refinement would exceed this.
    cache : bool
        Passed to :func:`meshes.mesh` (``False``: mesh from scratch, as the benchmark does).
    progress : callable, optional
        Called with one line per level.

    Returns
    -------
    FemSolution
        ``method="hopf-lax"``; ``seconds`` is the whole wall time (meshing, every level, every
        solve); ``info`` holds ``estimate`` (of the L-infinity error, in units of k), ``tol``,
        ``levels`` (per level: nodes, fine nodes, estimate, seconds so far), ``seconds_mesh``.

    Raises
    ------
    InputError
        Bad tol, norm or k.
    SolverError
        ``max_nodes`` reached before the estimate fell below ``tol``.
    """
    import skfem

    import meshes
    from continuum.p1 import P1Mesh
    from continuum.solution import FemSolution

    check_norm(norm)
    tol, k = float(tol), float(k)
    if not (np.isfinite(tol) and MIN_TOL <= tol < 1):
        raise InputError(f"tolerance must be in [{MIN_TOL:g}, 1), got {tol:g}")
    if not (np.isfinite(k) and k > 0):
        raise InputError(f"slope k must be finite and > 0, got {k}")
    t0 = time.perf_counter()
    lines = None
    if norm == "l1":
        from continuum.l1_kinks import axis_crests, l1_valleys

        lines = [v.points for v in l1_valleys(base)] + axis_crests(base)
    mesh = meshes.mesh(base, 0.05 if h0 is None else h0, embed=lines or None, cache=cache)
    p, t = bisection.start(mesh.p, mesh.t)
    t_mesh = time.perf_counter() - t0
    sources = np.asarray(base.reflex_vertices, dtype=float).reshape(-1, 2)
    levels = []
    while True:
        if 4 * p.shape[1] > max_nodes:
            best = levels[-1]["estimate"] if levels else float("nan")
            raise SolverError(f"tolerance {tol:g} not reached within {max_nodes:,} nodes "
                              f"(estimate {best:.3g} at {p.shape[1]:,} nodes)")
        lev = two_level(p, t, norm, sources)
        est = float(lev["eta"].max())
        levels.append({"nodes": int(p.shape[1]), "fine_nodes": lev["fine_nodes"], "estimate": est,
                       "corrections": list(lev["corrections"]), "seconds": time.perf_counter() - t0})
        if progress is not None:
            progress(f"level {len(levels) - 1}: {p.shape[1]} nodes, estimate {est:.3g} (target {tol:g})")
        if est <= tol:
            break
        # Refine where the estimate is above T or the slope deficit above T/2 (not empty: est > T).
        p, t = bisection.refine_marked(p, t, (lev["eta"] > tol) | (lev["rho"] > 0.5 * tol))
    seconds = time.perf_counter() - t0
    mesh = skfem.MeshTri(p, t)
    p1 = P1Mesh.from_mesh(mesh)
    h = k * lev["u"]
    info = {"solver": "hopf-lax", "start": "ordered", "estimate": est, "tol": tol, "levels": levels,
            "seconds_mesh": t_mesh}
    return FemSolution(mesh=mesh, h=h, grad=p1.element_gradients(h), norm=norm, k=k, method="hopf-lax",
                       seconds=seconds, info=info, geometry=p1)
