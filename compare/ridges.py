r"""Metrics between a lattice ridge network (sites) and a continuum one (polylines).

Distances are in lattice spacings :math:`a = 1/L`. With :math:`A` the ridge-site centres and
:math:`B` the continuum ridges (polylines sampled every :math:`a/8`):

* symmetric Hausdorff :math:`\max(\max_{p\in A} d(p,B), \max_{q\in B} d(q,A)) / a`;
* mean distance :math:`\tfrac12(\overline{d(A,B)} + \overline{d(B,A)}) / a` (the second mean by arc length);
* precision: the fraction of ridge sites within :math:`\tau a` of :math:`B`;
  recall: the fraction of the continuum ridges' length within :math:`\tau a` of a ridge site;
* junction and end-point counts: of the lattice skeleton
  (:func:`compare.lattice_ridges.skeleton_counts`) and of the polyline graph (ends joined when
  closer than a tolerance).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from continuum.polylines import polyline_points, sample_polylines, strong_parts
from meshes.errors import InputError

__all__ = [
    "LATTICE_MIN_ANGLE",
    "fem_mesh_kind",
    "fem_ridge_comparison",
    "polyline_counts",
    "ridge_comparison",
    "ridge_metrics",
]

#: Turning angle of the gradient (radians) below which the lattice cannot see a ridge: the
#: extraction of :mod:`compare.lattice_ridges` tests strict maxima along directions 45 degrees
#: apart, and a crest whose two uphill gradients turn by less than that is crossed by none of
#: them (on the integer pile it shows as a plateau). Continuum ridges are compared where they
#: turn by at least this much.
LATTICE_MIN_ANGLE = np.pi / 4


def ridge_metrics(sites, ridges, size: int, tau: float = 1.0, recall_ridges=None) -> dict:
    """Hausdorff, mean distance (lattice spacings), precision and recall within ``tau`` spacings.

    Parameters
    ----------
    sites : ndarray, shape (n, 2)
        Centres of the lattice ridge sites (base units).
    ridges : sequence of polylines
        The continuum ridge network (arrays (m, 2) or objects with ``points``).
    size : int
        Lattice size L; distances are reported in units of :math:`a = 1/L`.
    tau : float
        Tolerance, in lattice spacings, of precision and recall.
    recall_ridges : sequence of polylines, optional
        The part of the network the lattice is expected to find (e.g. :func:`strong_parts` at
        :data:`LATTICE_MIN_ANGLE`): distances from the continuum to the lattice (recall, and that
        half of the Hausdorff and mean distances) use it; default ``ridges``.

    Returns
    -------
    dict
        ``hausdorff``, ``mean_distance``, ``precision``, ``recall``, ``tau``, ``n_sites``,
        ``ridge_length`` (base units). Empty on either side gives NaN distances and 0 rates.
    """
    a = 1.0 / size
    sites = np.asarray(sites, dtype=float).reshape(-1, 2)
    ref, _ = sample_polylines(ridges, a / 8)
    rec, w = sample_polylines(ridges if recall_ridges is None else recall_ridges, a / 8)
    out = {"tau": float(tau), "n_sites": int(len(sites)), "ridge_length": float(w.sum())}
    if len(sites) == 0 or len(ref) == 0 or len(rec) == 0:
        out.update(hausdorff=float("nan"), mean_distance=float("nan"), precision=0.0, recall=0.0)
        return out
    # The polylines are sampled a/8 apart, so distances to them are exact within a/16.
    d_ab, _ = cKDTree(ref).query(sites)
    d_ba, _ = cKDTree(sites).query(rec)
    out["hausdorff"] = float(max(d_ab.max(), d_ba.max()) / a)
    out["mean_distance"] = float(0.5 * (d_ab.mean() + np.average(d_ba, weights=w)) / a)
    out["precision"] = float(np.mean(d_ab <= tau * a))
    out["recall"] = float(np.sum(w[d_ba <= tau * a]) / w.sum())
    out["directed_lattice_to_continuum"] = float(d_ab.max() / a)
    out["directed_continuum_to_lattice"] = float(d_ba.max() / a)
    return out


def polyline_counts(ridges, tol: float) -> dict:
    """Junctions (degree >= 3) and end points (degree 1) of a polyline network.

    Polyline ends closer than ``tol`` are one node; a polyline's interior vertices count as
    nodes of degree 2 (a polyline may also end on another's interior: such an end within ``tol``
    of an interior vertex raises that vertex's degree).
    """
    pts = [p for p in map(polyline_points, ridges) if len(p) >= 2]
    if not pts:
        return {"junctions": 0, "endpoints": 0}
    allp = np.concatenate(pts)
    # Snap every vertex to a node: vertices closer than tol merge; a node is named by its
    # cluster's lowest vertex (the connected components of the tree pairs).
    pairs = cKDTree(allp).query_pairs(tol, output_type="ndarray")
    n = len(allp)
    _, label = connected_components(coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)),
                                    directed=False)
    low = np.full(label.max() + 1, n)
    np.minimum.at(low, label, np.arange(n))
    node = low[label]
    # The network's edges: consecutive vertices of a polyline on different nodes, each
    # undirected pair once; a node's degree is its number of distinct neighbours.
    last = np.cumsum([len(p) for p in pts]) - 1
    u, v = node[:-1], node[1:]
    keep = (u != v) & ~np.isin(np.arange(n - 1), last)
    edges = np.unique(np.sort(np.column_stack([u[keep], v[keep]]), axis=1), axis=0)
    deg = np.bincount(edges.ravel(), minlength=n)
    return {"junctions": int((deg >= 3).sum()), "endpoints": int((deg == 1).sum())}


def ridge_comparison(lat, z_c: int, height=None, *, tau: float = 1.0,
                     min_angle: float = LATTICE_MIN_ANGLE, weak_angle: float = np.radians(10.0),
                     norms=("l1", "l2"), continuum_ridges=None) -> dict:
    """Lattice ridge sites of a pile against the exact continuum ridges, ``l1`` and ``l2``.

    The ``l1`` network (the automaton's limit) is the reference of the ``ridge_*`` numbers; the
    ``l2`` medial axis (isotropic sand) is reported beside it as ``l2_ridge_*``. Precision is
    measured against the continuum ridges turning by at least ``weak_angle`` (a finely
    polygonised curve's spokes turn by less and are not ridges of the curve), recall against
    the parts turning by at least ``min_angle`` (what the lattice can resolve, see
    :data:`LATTICE_MIN_ANGLE`). ``lat`` is the :class:`compare.Lattice` of the base; ``height``
    a pile on ``lat.mask`` (default its exact maximal pile). ``norms`` selects the references;
    ``continuum_ridges`` may hold ``{norm: exact_ridges(base, norm)}`` already computed (they
    do not depend on L; :class:`compare.Catalogue` keeps them per base).

    Returns
    -------
    dict
        ``ridge_hausdorff``, ``ridge_mean_distance`` (lattice spacings), ``ridge_precision``,
        ``ridge_recall``, ``ridge_tau``, junction and end-point counts of both networks
        (``lattice_junctions``, ``lattice_endpoints``, ``continuum_junctions``,
        ``continuum_endpoints``), the same with prefix ``l2_``; and ``ridge_mask``,
        ``ridges_l1``, ``ridges_l2`` (the strong parts), ``ridges_l1_all``, ``ridges_l2_all``
        (turning by at least ``weak_angle``) for figures.
    """
    from continuum import exact_ridges

    from compare.lattice_ridges import ridge_sites, skeleton_counts

    base, size = lat.base, lat.size
    if height is None:
        height = lat.full_pile(z_c)
    rmask = ridge_sites(height, lat.mask)
    sites = lat.centres[rmask]
    out = {"ridge_tau": float(tau), "ridge_sites": int(rmask.sum())}
    sk = skeleton_counts(rmask)
    out["lattice_junctions"], out["lattice_endpoints"] = sk["junctions"], sk["endpoints"]
    for prefix, norm in (("", "l1"), ("l2_", "l2")):
        if norm not in norms:
            continue
        all_r = (continuum_ridges or {}).get(norm)
        if all_r is None:
            all_r = exact_ridges(base, norm)
        weak = strong_parts(all_r, weak_angle)
        strong = strong_parts(all_r, min_angle)
        m = ridge_metrics(sites, weak, size, tau, recall_ridges=strong)
        out[f"{prefix}ridge_hausdorff"] = m["hausdorff"]
        out[f"{prefix}ridge_mean_distance"] = m["mean_distance"]
        out[f"{prefix}ridge_precision"] = m["precision"]
        out[f"{prefix}ridge_recall"] = m["recall"]
        c = polyline_counts(strong, 0.25 / size)
        out[f"{prefix}continuum_junctions"], out[f"{prefix}continuum_endpoints"] = c["junctions"], c["endpoints"]
        out[f"ridges_{norm}"] = strong
        out[f"ridges_{norm}_all"] = weak
    out["ridge_mask"] = rmask
    return out


def fem_mesh_kind(base, size: int, norm: str = "l1") -> str:
    """``"grid"`` when :func:`fem_ridge_comparison` meshes on the lattice's own cells, else ``"gmsh"``.

    The grid (``meshes.grid_mesh(base, size)``, cells of side ``a`` cut by both diagonals) is used
    for ``norm="l1"`` when the base has an integer form with axis-parallel edges and ``size`` is a
    multiple of its denominator: its edges are the grid lines and diagonals along which the l1
    pile kinks, so the FEM ridges land where the lattice's do.
    """
    from compare.conventions import is_lattice_aligned

    if norm == "l1" and is_lattice_aligned(base, size):
        return "grid"
    return "gmsh"


def fem_ridge_comparison(lat, ridge_mask, *, norm: str = "l1", method: str = "hopf-lax",
                         angle: float = 30.0, tau: float = 1.0, mesh: str = "auto", grid_sub: int = 1) -> dict:
    """Lattice ridge sites (``ridge_mask`` on ``lat``) against the ridges of a scikit-fem solution, ``h = a``.

    The mesh resolves the lattice's scale: for ``norm="l1"`` (the automaton's limit) on a base
    that allows it (:func:`fem_mesh_kind`), the lattice's own cells cut by both diagonals
    (``meshes.grid_mesh(base, size)``); otherwise a Gmsh mesh of edge length ``a``. FEM ridges:
    interior edges where the element gradients turn by more than ``angle`` degrees
    (``continuum.fem_ridges``).

    Parameters
    ----------
    mesh : {"auto", "grid", "gmsh"}
        ``"auto"`` picks with :func:`fem_mesh_kind`; ``"grid"`` on a base that does not allow it
        raises ``InputError`` (from ``meshes.grid_mesh``).
    grid_sub : int
        Grid cells per lattice spacing (``meshes.grid_mesh(base, grid_sub * size)``). With 2 the
        crests of slope 1/2 (reflex corner against a side) are resolved twice as finely:
        measured on minkowski:2 at L = 52/104/208, Hausdorff 2.35/2.06/2.06 spacings (1) against
        1.83/2.06/2.06 (2), which is the lattice's own distance to the exact ridges (with the
        one-edge turn of ``fem_ridges(reach=0)``, 2.35/5.16/2.97 on cells of side a).

    Returns
    -------
    dict
        ``fem_ridge_hausdorff``, ``fem_ridge_mean_distance``, ``fem_ridge_precision``,
        ``fem_ridge_recall`` (lattice spacings / fractions), ``fem_nodes``, ``fem_seconds``,
        ``fem_junctions``, ``fem_endpoints``, ``fem_mesh`` (``"grid"`` or ``"gmsh"``), and
        ``fem_ridges`` (polylines).
    """
    import meshes
    from continuum import solve
    from continuum.fem_ridges import fem_ridges

    base, size = lat.base, lat.size
    if mesh not in ("auto", "grid", "gmsh"):
        raise InputError(f"mesh must be 'auto', 'grid' or 'gmsh', got {mesh!r}")
    kind = fem_mesh_kind(base, size, norm) if mesh == "auto" else mesh
    if isinstance(grid_sub, bool) or not isinstance(grid_sub, (int, np.integer)) or grid_sub < 1:
        raise InputError(f"grid_sub must be a positive integer, got {grid_sub!r}")
    mesh = meshes.grid_mesh(base, int(grid_sub) * size) if kind == "grid" else meshes.mesh(base, 1.0 / size)
    sol = solve(mesh, norm, 1.0, method)
    fr = fem_ridges(sol, angle)
    polys = [r.points for r in fr.ridges]
    m = ridge_metrics(lat.centres[ridge_mask], polys, size, tau)
    return {"fem_ridge_hausdorff": m["hausdorff"], "fem_ridge_mean_distance": m["mean_distance"],
            "fem_ridge_precision": m["precision"], "fem_ridge_recall": m["recall"], "fem_nodes": int(mesh.p.shape[1]),
            "fem_seconds": float(sol.seconds), "fem_junctions": int(len(fr.junctions)),
            "fem_endpoints": int(len(fr.endpoints)), "fem_norm": norm, "fem_method": method, "fem_mesh": kind,
            "fem_ridges": polys}
