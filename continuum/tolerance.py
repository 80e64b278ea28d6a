r"""The Hopf-Lax pile to a requested L-infinity accuracy: aligned first mesh, two-level estimate, local refinement.

Start from a coarse Gmsh mesh :math:`M_0` whose edges follow the kinks of :math:`d` known from
the polygon (``align=True``, :mod:`continuum.kink_lines`: the straight l2 ridges; the l1
ridges, valleys and crests) and repeat:

1. solve the scheme on :math:`M_j` (:math:`u_M`) and on its uniform refinement :math:`F_j`
   (:math:`u_F`, every element split in four; :func:`continuum.bisection.uniform`);
2. estimate the error of :math:`u_F` per element of :math:`M_j` from the two-level difference
   :math:`\delta = \max_x |u_M(x) - u_F(x)|` over the element's nodes, edge midpoints and
   centroid (where ``fem_errors`` measures the true error),

   .. math::

       \eta_F = \max\big(C_F\,\delta,\ \rho_F\big), \qquad
       C_F = 1.5,\ 1.2 \text{ or } 0.6 \text{ (below)},

   with :math:`\rho_F` the slope deficit of :math:`u_F` (below); the estimate of the pile is
   the largest :math:`\eta_F`, never below :data:`ROUNDING` nor twice the distance the kink
   lines were moved;
3. stop if the estimate is :math:`\le T`, returning :math:`u_F`;
4. otherwise refine the elements with :math:`\eta_F > T` or :math:`\rho_F > T/2`
   (red-green-blue, no re-meshing; :func:`continuum.bisection.refine_marked`) into
   :math:`M_{j+1}`.

The loop works on bare node and element arrays (edges and boundary from linear numba kernels);
a :class:`skfem.MeshTri` is built once, for the result.

*Aligned meshes.* On a polygon the l1 distance is piecewise affine and so is the l2 distance
away from the reflex corners' cones and the parabolic ridges. Where the mesh edges follow its
kinks the P1 pile is then exact: with the lines embedded, every l1 base of the table of
tests/test_tolerance.py is solved at level 0 to round-off (and to the lines' rounding, below),
and in l2 what is left is the cones (a smooth :math:`\|x - c\|`, O(h^2)) and the parabolas (a
kink the mesh cuts, O(h)), which the refinement resolves: vicsek:3 at T = 4e-4 takes 22k nodes
instead of 256k. The lines come from the exact constructions (Boost.Polygon on an integer grid,
bisection for the l1 ridge ends), so their ends are merged within 1e-6
(:data:`continuum.kink_lines.JUNCTION_MERGE`); a kink moved by m adds at most 2m of error (d is
1-Lipschitz on both sides), which no two-level difference sees, so the estimate never falls
below it (disk:64: 3.7e-7; its 64 spokes embedded, the error is round-off). ``align=False``
embeds only what the previous design did (the l1 valleys and axis crests, nothing for l2):
the scheme alone, e.g. to study its own ridges.

*Why three constants.* The scheme converges with a local order p, so :math:`e_F \approx 2^{-p}
e_M`, and the difference at a sample point x is :math:`\delta(x) = e_M(x) - e_F(x)`, between
:math:`e_M - e_F` and :math:`e_M` depending on how much of :math:`u_F`'s error sits at x.
Hence :math:`e_F / \delta` lies in :math:`[2^{-p},\ 2^{-p}/(1 - 2^{-p})]`:

- **carried** errors (u_M and u_F differ at the element's nodes by more than
  :data:`LOCAL_SHARE` of its :math:`\delta`: an error made upstream along the
  characteristics): both ends are possible, and with :math:`C_F = 1.5` the ratio
  :math:`\eta_F / e_F` lies in [1, 3] for p from 0.74 to 1 (:data:`FINE_FACTOR`; with 1 or
  1.25 convex:9:3 and minkowski:2 at T = 4e-4 ended below the true error on unaligned meshes);
- **local** errors (u_M and u_F differ at the element's nodes by at most
  :data:`LOCAL_SHARE` of its :math:`\delta`, e.g. 0 on aligned meshes, where the nodes are
  exact): u_F is then (nearly) exact at M's edge midpoints, its own nodes, so
  :math:`\delta \approx e_M` and :math:`e_F \approx 2^{-p}\,\delta`; p lies in [0, 1] (a kink
  cutting the element, or the pre-asymptotic sliver at a corner: the dumbbell's mouth has
  p = 0.02), so :math:`C_F = 1.2` (:data:`LOCAL_FACTOR`) gives ratios in [1.2, 2.4]; with 1.5
  the p = 1 elements of vicsek:2-3 and koch:2 gave exactly 3.0, with 0.6 the dumbbell's mouth
  0.61; with agreement to round-off only (no share), unaligned vicsek:3 l1 at T = 1e-2 gave
  3.00 (a node off by a seventh of :math:`\delta`, the element counted as carried);
- **cones**: local, the six fine nodes all at their reflex corner's distance (the sources,
  below) and at least :data:`CONE_REACH` longest edges from every corner. There the pile is the
  smooth :math:`\|x - c\|` and p lies in [1, 2] (2 asymptotically: the interpolation error
  :math:`h^2/(8r)`), so :math:`C_F = 0.6` (:data:`CONE_FACTOR`) gives [1.2, 2.4]; with 1.5 there
  lshape's ratio reached 3.07.

Measured over the tables of tests/test_tolerance.py, every true error below T: l2 aligned
1.22-2.40 (l1 aligned is exact), unaligned l2 1.25-2.40, unaligned l1 1.06-2.40.

*Safeguard.* Where the pile's structure sits inside an element whose edges all lie on single
planes of :math:`d` (e.g. the apex of the l1 pyramid at the tip of an arm, inside the middle
child of a triangle spanning the tip), :math:`u_M` and :math:`u_F` agree on the whole element
and the difference sees nothing. The slope does: :math:`|\nabla d| = 1` almost everywhere, and
the interpolant of a kinked :math:`d` has a shorter gradient (an average of unit vectors), so
each element also contributes :math:`\rho_F = \tfrac14 h_T (1 - |\nabla u|)_+`, the largest
over its four children, which is below the kink error :math:`\sim h_T [\nabla d] / 8` of the
children at ordinary ridges.

*Reflex corners as sources.* In the cone of a reflex corner c the pile is
:math:`\|x - c\|`; the plain scheme overestimates it on every element (the chord above a
convex cone, :math:`\sim h^2/(8r)` at distance r) and carries that outwards along the rays,
so its error there is :math:`\approx (h/8)\ln(R/h)` and a tolerance of 4e-4 on lshape needs
~1e6 nodes. Every node may therefore also take its distance to the nearest reflex corner
directly (``sources`` of :func:`continuum.hopf_lax.hopf_lax_ordered`). This never goes below
the exact pile (:math:`d(x) \le \|x - c\|` for every boundary point c) and is exact in the
cones; what is left is the interpolation between exact nodes, a local error.

*Focusing characteristics (disk:64, l2, unaligned: T <= 1e-3 not reached within 1e6 nodes).*
The spokes of a 64-gon converge at its centre, and where they are closer than the mesh size
every element puts the chord under the concave front, :math:`\sim h^2/(8r)`, carried inwards,
so the error at the centre is :math:`\approx \int h(r)/(8r)\,dr`, the sum of what every radius
contributed; the two-level difference sees that sum, not where it was made, and the coarse
outer ring that made half of it stays unrefined. With the spokes embedded (aligned) the pile is
exact at level 0.

*Marking.* Elements with :math:`\eta_F > T` (or :math:`\rho_F > T/2`) are refined. Where an
error is carried along the characteristics from elements below T (the unaligned l1 slit and
frame at T = 4e-4), refining the element that shows it does not lower it: the estimate then
stalled at T for 90 levels (102 levels, 30 s on the slit). A level whose estimate fell by less
than :data:`STALL` also refines everything above T/2 (slit: 10 levels, 1.5 s). Marking also
where the injection, the second difference of :math:`u_F` along an edge, exceeds T/4
(refining ridges ahead of need) cost 13-66 % more nodes on unaligned meshes; refining twice per
level where the estimate exceeds 3T cost more too (the estimates of the coarse levels are not
yet asymptotic, as for bisection in :mod:`continuum.bisection`).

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
from continuum.kink_lines import kink_lines
from continuum.p1 import check_norm
from meshes.errors import InputError

__all__ = ["CONE_FACTOR", "CONE_REACH", "FINE_FACTOR", "LOCAL_FACTOR", "LOCAL_SHARE", "MIN_TOL", "ROUNDING", "STALL",
           "solve_to_tolerance", "two_level"]

#: The smallest tolerance accepted, relative to the base's size 1 (below it the node count
#: explodes: every halving of T doubles the nodes along the ridges).
MIN_TOL = 1e-5
#: :math:`C_F` of carried errors, p from 0.74 to 1 (module docstring, *Why three constants*).
FINE_FACTOR = {"l2": 1.5, "l1": 1.5}
#: :math:`C_F` of local errors, p from 0 to 1.
LOCAL_FACTOR = {"l2": 1.2, "l1": 1.2}
#: An element's error is local when u_M and u_F differ at its nodes by at most this share of
#: its ``delta`` (and round-off).
LOCAL_SHARE = 0.25
#: :math:`C_F` inside a reflex corner's cone, p from 1 to 2 (l1 has no cones: its distance to a
#: corner is affine).
CONE_FACTOR = {"l2": 0.6}
#: Elements nearer a reflex corner than this many longest edges are not cone elements: there
#: the apex keeps p below 1.
CONE_REACH = 2.0
#: A level whose estimate fell by less than this factor stalled: its largest error was carried
#: from elements below T (module docstring, *Marking*).
STALL = 0.9
#: Round-off bound of a computed pile (base size 1): the scheme adds a few rounded terms per
#: element crossed, at most ~1e3 along a characteristic below 1e6 nodes. An estimate never
#: falls below it, and a node whose height is within it of a corner's distance took that
#: distance.
ROUNDING = 1e-12


def two_level(p, t, norm: str, sources=None) -> dict:
    """Solve on the mesh ``(p, t)`` and on its uniform refinement; the per-element estimates.

    Returns a dict with ``u`` (on the mesh), ``pf``, ``tf``, ``uf`` (the refinement and its
    solution), ``b`` (the mesh's edges and boundary), and per element of the mesh: ``delta``
    (the largest :math:`|u_M - u_F|` at its nodes, edge midpoints and centroid), ``local``
    (u_M and u_F agree at its nodes), ``cone`` (local, in a reflex corner's cone), ``eta_fine``
    (the estimate of ``uf``'s error on its four children: ``delta`` times
    :data:`CONE_FACTOR`, :data:`LOCAL_FACTOR` or :data:`FINE_FACTOR`, or their slope deficit
    ``rho_fine`` if larger), ``rho`` (u_M's slope deficit), ``rho_fine``; and ``corrections``.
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
    local = np.abs(u - uf[:n])[t].max(axis=0) <= ROUNDING + LOCAL_SHARE * delta
    cone = local & _in_cones(p, t, b, uf, sd) if sd is not None and norm in CONE_FACTOR else np.zeros_like(local)
    factor = np.where(cone, CONE_FACTOR.get(norm, np.nan), np.where(local, LOCAL_FACTOR[norm], FINE_FACTOR[norm]))
    return {"u": u, "pf": pf, "tf": tf, "uf": uf, "b": b, "delta": delta, "rho": rho, "rho_fine": rho_f,
            "local": local, "cone": cone, "eta_fine": np.maximum(factor * delta, rho_f),
            "corrections": (info["corrections"], info_f["corrections"])}


def _in_cones(p, t, b, uf, sd) -> np.ndarray:
    """Elements whose six fine nodes (corners and edge midpoints) all took a reflex corner's
    distance, at least :data:`CONE_REACH` longest edges from every corner (module docstring,
    *Cones*)."""
    on = uf >= sd - ROUNDING
    e = b["edges"]
    length = np.hypot(*(p[:, e[0]] - p[:, e[1]]))
    far = sd[t].min(axis=0) >= CONE_REACH * length[b["t2e"]].max(axis=0)
    return on[np.vstack([t, p.shape[1] + b["t2e"]])].all(axis=0) & far


def _first_mesh(base, norm: str, h0, cache: bool, align: bool = True):
    """The coarse Gmsh mesh the refinement starts from, with the kinks known from the polygon
    embedded as edges (:func:`continuum.kink_lines.kink_lines`), as bare node and element
    arrays, and how far those lines were moved."""
    import meshes

    lines, moved = kink_lines(base, norm, align)
    mesh = meshes.mesh(base, 0.05 if h0 is None else h0, embed=lines or None, cache=cache)
    return (*bisection.start(mesh.p, mesh.t), moved)


def solve_to_tolerance(base, tol: float, norm: str = "l2", k: float = 1.0, h0: float | None = None,
                       max_nodes: int = 1_000_000, cache: bool = True, progress=None, align: bool = True):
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
    align : bool
        Embed the kinks known from the polygon in the first mesh (module docstring, *Aligned
        meshes*); ``False``: only the l1 valleys and axis crests.

    Returns
    -------
    FemSolution
        On the last level's uniform refinement. ``method="hopf-lax"``; ``seconds`` is the whole
        wall time (meshing, every level, every solve); ``info`` holds ``estimate`` (of the
        L-infinity error of the returned pile, in units of k), ``tol``, ``align``,
        ``lines_moved`` (how far the embedded lines were moved), ``levels`` (per level: nodes
        of the solution it would return, estimate, seconds so far),
        ``seconds_mesh``.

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
    p, t, moved = _first_mesh(base, norm, h0, cache, align)
    t_mesh = time.perf_counter() - t0
    sources = np.asarray(base.reflex_vertices, dtype=float).reshape(-1, 2)
    levels = []
    while True:
        if 4 * p.shape[1] > max_nodes:
            best = levels[-1]["estimate"] if levels else float("nan")
            raise SolverError(f"tolerance {tol:g} not reached within {max_nodes:,} nodes "
                              f"(estimate {best:.3g} at {p.shape[1]:,} nodes): ask for a tolerance above "
                              "that estimate")
        lev = two_level(p, t, norm, sources)
        eta = lev["eta_fine"]
        # A line moved by m shifts the kink it embeds: at most 2 m of error (d is 1-Lipschitz on
        # both sides), which no two-level difference sees.
        est = max(float(eta.max()), ROUNDING, 2.0 * moved)
        levels.append({"nodes": int(lev["uf"].size), "estimate": est,
                       "corrections": list(lev["corrections"]), "seconds": time.perf_counter() - t0})
        if progress is not None:
            progress(f"level {len(levels) - 1}: {levels[-1]['nodes']} nodes, estimate {est:.3g} (target {tol:g})")
        if est <= tol:
            break
        # Refine where the estimate is above T or the slope deficit above T/2 (not empty: est > T);
        # where the estimate stalls, also what is above T/2 (module docstring, *Marking*).
        stalled = len(levels) > 1 and est > STALL * levels[-2]["estimate"]
        bar = 0.5 * tol if stalled else tol
        p, t = bisection.refine_marked(p, t, (eta > bar) | (lev["rho_fine"] > 0.5 * tol), lev["b"])
    seconds = time.perf_counter() - t0
    mesh = skfem.MeshTri(lev["pf"], lev["tf"])
    p1 = P1Mesh.from_mesh(mesh)
    h = k * lev["uf"]
    info = {"solver": "hopf-lax", "start": "ordered", "estimate": est, "tol": tol, "align": bool(align),
            "lines_moved": moved, "levels": levels, "seconds_mesh": t_mesh}
    return FemSolution(mesh=mesh, h=h, grad=p1.element_gradients(h), norm=norm, k=k, method="hopf-lax",
                       seconds=seconds, info=info, geometry=p1)
