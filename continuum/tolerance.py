r"""The Hopf-Lax pile to a requested L-infinity accuracy: two-level estimate, local refinement.

Start from a coarse Gmsh mesh :math:`M_0` and repeat:

1. solve the scheme on :math:`M_j` (:math:`u_M`) and on its uniform refinement :math:`F_j`
   (:math:`u_F`, every element split in four; :func:`continuum.bisection.uniform`);
2. estimate the error of :math:`u_M` by the two-level difference at its sample points
   (nodes, edge midpoints and centroids, where ``fem_errors`` measures the true error),

   .. math::

       \eta = C \max_{x} |u_M(x) - u_F(x)|, \qquad C = 2 \ (l2), \ 2.5 \ (l1);

   safeguarded by the slope deficit of :math:`u_M` (below);
3. stop if the estimate is :math:`\le T`, returning it with the solution it is of: for l2
   the fine :math:`u_F` with :math:`\eta_F = C_F \max_x |u_M - u_F|`, :math:`C_F = 1.5`
   (below), for l1 :math:`u_M` with :math:`\eta`;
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

*Returning u_F (l2), C_F = 1.5.* The same expansion bounds the fine error,
:math:`e_F \approx 2^{-p} e_M \lesssim |u_M - u_F|\, 2^{-p} / (1 - 2^{-p}) = C_F |u_M - u_F|`:
1 for p = 1, 1.5 for p = 0.74. The loop then stops when :math:`C_F |u_M - u_F| \le T`
instead of :math:`C |u_M - u_F| \le T` and returns the more accurate of the two solutions it
has computed anyway. The spread of :math:`\eta_F / e_F` is wider than that of
:math:`\eta / e_M` (:math:`|u_M - u_F| / e_F = 2^p - 1` against
:math:`|u_M - u_F| / e_M = 1 - 2^{-p}`), and measured on the table of tests/test_tolerance.py:
with :math:`C_F = 1` (p = 1) convex:9:3 and minkowski:2 at T = 4e-4 ended at 0.89-0.95 x
the true error (a ridge junction, where p < 1), with 1.25 (p = 0.85) convex:9:3 still at
0.91; with 1.5 every l2 row lies in 1.05-2.8. (1.25 with the children's slope deficit
weighted 3x, which covers the missed kink at convex:9:3, also passes, 1.11-2.95, but the
deficit then drives the marking: at T = 4e-4 vicsek:3 171k nodes against 256k, lshape 113k
against 101k, vicsek:2 214k against 172k; and 2.95 leaves no margin.) For l1 no single constant fits: with 1.5 the
ratio spans exactly 1.00 (convex:9:3, T = 4e-4) to 3.00 (vicsek:3, where the kinks give
:math:`|u_M - u_F| = 2 e_F`), so l1 keeps returning :math:`u_M`. The returned mesh is the
refinement, ``nodes`` its nodes; ``levels`` lists both. It also made disk:64 at T = 1e-2
honest (1.3 x the true error, where :math:`u_M`'s estimate ended at 0.91 x).

*Focusing characteristics (disk:64, l2, T <= 1e-3: not reached within 1e6 nodes).* The
spokes of a 64-gon converge at its centre, and where they are closer than the mesh size
the level sets look curved: every element then puts the chord under the concave front,
:math:`\sim h^2/(8r)`, and the scheme carries it inwards along the characteristics, so the
error at the centre is :math:`\approx \int h(r)/(8r)\,dr`, the sum of what every radius
contributed. The two-level difference sees that sum, not where it was made: at T = 1e-3
(marking by :math:`\eta`) it is above T on 77 % of the elements at level 5, nearly all
within r < 0.3 (refined every level, the nodes tripling per level), while the outer ring
0.4 < r < 0.6, whose elements of size up to 0.05 made about half of it, stays just below T
and unrefined; the error at the centre falls at order 0.3-0.5 per level (measured: the
uniform refinement :math:`u_F` of level 5, 346k nodes, has 1.03e-3, the marked level 6
:math:`u_M` 1.53e-3 with 288k nodes). Marking also where the variation of
:math:`u_M - u_F` across an element exceeds T/4 or T/8 (where the error is made), or
everything above T/2, did not reach T = 1e-3 within 1e6 nodes either: a mesh graded
:math:`h \propto T r` over the whole disk is what the sum asks for, ~3.5e5 nodes by that
model. The loop raises SolverError there rather than return a wrong estimate.

*Safeguard.* Where the pile's structure sits inside an element whose edges all lie on single
planes of :math:`d` (e.g. the apex of the l1 pyramid at the tip of an arm, inside the middle
child of a triangle spanning the tip), :math:`u_M` and :math:`u_F` agree on the whole element
and the difference sees nothing. The slope does: :math:`|\nabla d| = 1` almost everywhere, and
the interpolant of a kinked :math:`d` has a shorter gradient (an average of unit vectors), so
each element also contributes :math:`\rho_T = \tfrac12 h_T (1 - |\nabla u_T|)_+`, which is below
the kink error :math:`\sim h_T [\nabla d] / 4` at ordinary ridges. For :math:`u_F` the same
bound is taken on each of the four children (half the size).

*Reflex corners as sources.* In the cone of a reflex corner c the pile is
:math:`\|x - c\|`; the plain scheme overestimates it on every element (the chord above a
convex cone, :math:`\sim h^2/(8r)` at distance r) and carries that outwards along the rays,
so its error there is :math:`\approx (h/8)\ln(R/h)` and a tolerance of 4e-4 on lshape needs
~1e6 nodes. Every node may therefore also take its distance to the nearest reflex corner
directly (``sources`` of :func:`continuum.hopf_lax.hopf_lax_ordered`). This never goes below
the exact pile (:math:`d(x) \le \|x - c\|` for every boundary point c) and is exact in the
cones; what is left is the O(h) kink at the ridges, which is not carried (characteristics
end there).

*Marking.* Element T is refined where its own estimate (:math:`\eta_F` for l2) exceeds T
or its slope deficit exceeds T/2 (never nothing while the estimate, their maximum, is above
T). Marking also where the injection, the second difference of :math:`u_F` along an edge,
exceeds T/4 (refining ridges ahead of need) cost 13-66 % more nodes for the same tolerance
(vicsek:3 87k against 77k, lshape 58k against 35k at T = 4e-4, l2). Refining twice per level
where the estimate exceeds 3T (it halves per red refinement at order 1) cost more too:
vicsek:3 at T = 4e-4 223k fine nodes and 0.89 s CPU against 157k and 0.54 s for l2, 69k
and 2.1 s against 61k and 1.06 s for l1 (measured with :math:`C_F = 1.25`; the estimates
of the coarse levels are not yet asymptotic, as for bisection in
:mod:`continuum.bisection`).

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
from continuum._estimate_kernels import two_level_estimate as estimate_kernel
from continuum._fem_kernels import NORM_L1, NORM_L2, nearest_distance
from continuum.errors import SolverError
from continuum.hopf_lax import hopf_lax_ordered
from continuum.p1 import check_norm
from meshes.errors import InputError

__all__ = ["ESTIMATE_FACTOR", "FINE_FACTOR", "solve_to_tolerance", "two_level"]

#: :math:`C = 1/(1 - 2^{-p})` of the two-level estimate per norm (module docstring): p = 1 for
#: l2; p = 0.75 for l1, whose order stays below 1 even with its kinks embedded (measured
#: 0.84-0.97; with C = 2 the dumbbell's l1 estimate fell to 0.78 x the true error at T = 4e-4).
ESTIMATE_FACTOR = {"l2": 2.0, "l1": 2.5}
#: The smallest tolerance accepted, relative to the base's size 1 (below it the node count
#: explodes: every halving of T doubles the nodes along the ridges).
MIN_TOL = 1e-5
#: :math:`C_F = 2^{-p} / (1 - 2^{-p})` of the estimate of the fine solution :math:`u_F`, for
#: the norms whose result is :math:`u_F` (module docstring): p = 0.74 for l2.
FINE_FACTOR = {"l2": 1.5}


def two_level(p, t, norm: str, sources=None) -> dict:
    """Solve on the mesh ``(p, t)`` and on its uniform refinement; the per-element estimates.

    Returns a dict with ``u`` (on the mesh), ``pf``, ``tf``, ``uf`` (the refinement and its
    solution), ``delta`` (per element: the largest :math:`|u_M - u_F|` at its nodes, edge
    midpoints and centroid), ``eta`` (the estimate of ``u``'s error: ``delta`` times
    :data:`ESTIMATE_FACTOR`, or the slope deficit ``rho`` if larger), ``eta_fine`` (of ``uf``'s
    error on the element's four children: ``delta`` times :data:`FINE_FACTOR`, or their slope
    deficit ``rho_fine`` if larger), ``rho``, ``rho_fine``, ``corrections``.
    """
    b = bisection.boundary(p, t)
    pf, tf, fixed_f = bisection.uniform(p, t, b)  # new node n + j is the midpoint of edge j
    code = NORM_L1 if norm == "l1" else NORM_L2
    sd = None
    if sources is not None and len(sources):
        sd = nearest_distance(pf, np.ascontiguousarray(sources, dtype=float).reshape(-1, 2), code)
    n, t2e = p.shape[1], b["t2e"]
    u, info = hopf_lax_ordered(p, t, b["boundary_nodes"], norm, source_heights=None if sd is None else sd[:n])
    uf, info_f = hopf_lax_ordered(pf, tf, fixed_f, norm, source_heights=sd)
    delta, rho, rho_f = estimate_kernel(p, pf, t, b["edges"], t2e, u, uf, code)
    return {"u": u, "pf": pf, "tf": tf, "uf": uf, "delta": delta, "rho": rho, "rho_fine": rho_f,
            "eta": np.maximum(ESTIMATE_FACTOR[norm] * delta, rho),
            "eta_fine": np.maximum(FINE_FACTOR.get(norm, np.nan) * delta, rho_f),
            "corrections": (info["corrections"], info_f["corrections"])}


def _first_mesh(base, norm: str, h0, cache: bool):
    """The coarse Gmsh mesh the refinement starts from (l1: its valleys and axis crests embedded
    as edges), as bare node and element arrays."""
    import meshes

    lines = None
    if norm == "l1":
        from continuum.l1_kinks import axis_crests, l1_valleys

        vs = l1_valleys(base)
        lines = [v.points for v in vs] + axis_crests(base, valleys=vs)
    mesh = meshes.mesh(base, 0.05 if h0 is None else h0, embed=lines or None, cache=cache)
    return bisection.start(mesh.p, mesh.t)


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
        On the last level's uniform refinement (l2) or on its mesh (l1; module docstring).
        ``method="hopf-lax"``; ``seconds`` is the whole wall time (meshing, every level, every
        solve); ``info`` holds ``estimate`` (of the L-infinity error of the returned pile, in
        units of k), ``tol``, ``levels`` (per level: nodes of the solution it would return,
        fine nodes, estimate, seconds so far), ``seconds_mesh``.

    Raises
    ------
    InputError
        Bad tol, norm or k.
    SolverError
        ``max_nodes`` reached before the estimate fell below ``tol``.
    """
    import skfem

    from continuum.p1 import P1Mesh
    from continuum.solution import FemSolution

    check_norm(norm)
    tol, k = float(tol), float(k)
    if not (np.isfinite(tol) and MIN_TOL <= tol < 1):
        raise InputError(f"tolerance must be in [{MIN_TOL:g}, 1), got {tol:g}")
    if not (np.isfinite(k) and k > 0):
        raise InputError(f"slope k must be finite and > 0, got {k}")
    t0 = time.perf_counter()
    p, t = _first_mesh(base, norm, h0, cache)
    t_mesh = time.perf_counter() - t0
    sources = np.asarray(base.reflex_vertices, dtype=float).reshape(-1, 2)
    levels = []
    while True:
        if 4 * p.shape[1] > max_nodes:
            best = levels[-1]["estimate"] if levels else float("nan")
            raise SolverError(f"tolerance {tol:g} not reached within {max_nodes:,} nodes "
                              f"(estimate {best:.3g} at {p.shape[1]:,} nodes)")
        lev = two_level(p, t, norm, sources)
        fine = norm in FINE_FACTOR
        eta, rho = (lev["eta_fine"], lev["rho_fine"]) if fine else (lev["eta"], lev["rho"])
        est = float(eta.max())
        levels.append({"nodes": int(lev["uf"].size if fine else p.shape[1]), "fine_nodes": int(lev["uf"].size),
                       "estimate": est, "corrections": list(lev["corrections"]),
                       "seconds": time.perf_counter() - t0})
        if progress is not None:
            progress(f"level {len(levels) - 1}: {levels[-1]['nodes']} nodes, estimate {est:.3g} (target {tol:g})")
        if est <= tol:
            break
        # Refine where the estimate is above T or the slope deficit above T/2 (not empty: est > T).
        p, t = bisection.refine_marked(p, t, (eta > tol) | (rho > 0.5 * tol))
    seconds = time.perf_counter() - t0
    mesh = skfem.MeshTri(lev["pf"], lev["tf"]) if fine else skfem.MeshTri(p, t)
    p1 = P1Mesh.from_mesh(mesh)
    h = k * (lev["uf"] if fine else lev["u"])
    info = {"solver": "hopf-lax", "start": "ordered", "estimate": est, "tol": tol, "levels": levels,
            "seconds_mesh": t_mesh}
    return FemSolution(mesh=mesh, h=h, grad=p1.element_gradients(h), norm=norm, k=k, method="hopf-lax",
                       seconds=seconds, info=info, geometry=p1)
