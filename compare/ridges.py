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
from scipy.spatial import cKDTree

from meshes.errors import InputError

__all__ = ["polyline_counts", "polyline_points", "ridge_metrics", "sample_polylines"]


def polyline_points(ridge) -> np.ndarray:
    """The (n, 2) vertices of a ridge given as an array or as an object with ``points``."""
    pts = getattr(ridge, "points", ridge)
    if isinstance(ridge, dict):
        pts = ridge["points"]
    pts = np.asarray(pts, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"a ridge polyline must have shape (n, 2), got {pts.shape}")
    return pts


def sample_polylines(ridges, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Points along every polyline at most ``step`` apart, and the arc length each one stands for.

    Returns
    -------
    points : ndarray, shape (n, 2)
    weights : ndarray, shape (n,)
        Length of polyline represented by each point (sums to the total length; an isolated
        point — a degenerate ridge such as a disk's centre — gets weight ``step``).
    """
    if step <= 0:
        raise InputError(f"sampling step must be positive, got {step}")
    out, w = [], []
    for r in ridges:
        p = polyline_points(r)
        if len(p) == 1:
            out.append(p)
            w.append(np.array([step]))
            continue
        for a, b in zip(p[:-1], p[1:]):
            ln = float(np.hypot(*(b - a)))
            n = max(1, int(np.ceil(ln / step)))
            t = (np.arange(n) + 0.5) / n
            out.append(a + t[:, None] * (b - a))
            w.append(np.full(n, ln / n if ln > 0 else step))
    if not out:
        return np.empty((0, 2)), np.empty(0)
    return np.concatenate(out), np.concatenate(w)


def ridge_metrics(sites, ridges, size: int, tau: float = 1.0) -> dict:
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

    Returns
    -------
    dict
        ``hausdorff``, ``mean_distance``, ``precision``, ``recall``, ``tau``, ``n_sites``,
        ``ridge_length`` (base units). Empty on either side gives NaN distances and 0 rates.
    """
    a = 1.0 / size
    sites = np.asarray(sites, dtype=float).reshape(-1, 2)
    ref, w = sample_polylines(ridges, a / 8)
    out = {"tau": float(tau), "n_sites": int(len(sites)), "ridge_length": float(w.sum())}
    if len(sites) == 0 or len(ref) == 0:
        out.update(hausdorff=float("nan"), mean_distance=float("nan"), precision=0.0, recall=0.0)
        return out
    # The polylines are sampled a/8 apart, so distances to them are exact within a/16.
    d_ab, _ = cKDTree(ref).query(sites)
    d_ba, _ = cKDTree(sites).query(ref)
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
    import networkx as nx

    g = nx.Graph()
    pts, owner = [], []
    for k, r in enumerate(ridges):
        p = polyline_points(r)
        if len(p) < 2:
            continue
        pts.append(p)
        owner.append(np.full(len(p), k))
    if not pts:
        return {"junctions": 0, "end_points": 0}
    allp = np.concatenate(pts)
    # Snap every vertex to a node: vertices closer than tol merge (union-find via the tree pairs).
    tree = cKDTree(allp)
    parent = np.arange(len(allp))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in tree.query_pairs(tol):
        ri, rj = find(i), find(j)
        if ri != rj:
            parent[max(ri, rj)] = min(ri, rj)
    node = np.array([find(i) for i in range(len(allp))])
    start = 0
    for p in pts:
        ids = node[start:start + len(p)]
        for u, v in zip(ids[:-1], ids[1:]):
            if u != v:
                g.add_edge(int(u), int(v))
        start += len(p)
    deg = np.array([d for _, d in g.degree()])
    return {"junctions": int((deg >= 3).sum()), "end_points": int((deg == 1).sum())}
