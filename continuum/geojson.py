"""GeoJSON export of an exact ridge network (and valleys), in the base's normalised coordinates."""

from __future__ import annotations

import json
import os

import numpy as np

from meshes.export import UNITS_NOTE

__all__ = ["NODE_TOL", "network_nodes", "ridges_to_geojson", "write_geojson"]

# Ridge ends closer than this are one node of the network: Boost's vertices are exact to
# round-off on integer bases, but a float base rounded to the 2**-28 grid splits a vertex
# where four or more ridges meet into a few nearby ones (the sub-grid edges are dropped).
NODE_TOL = 1e-7


def network_nodes(ridges, tol: float = NODE_TOL) -> tuple[np.ndarray, np.ndarray]:
    """Junctions (three or more ridge ends meet) and end points (one end) of the network.

    Ends within ``tol`` of each other (transitively) are one node, placed at the first.
    """
    if not ridges:
        return np.empty((0, 2)), np.empty((0, 2))
    from scipy.cluster.hierarchy import DisjointSet
    from scipy.spatial import cKDTree

    ends = np.array([r.points[i] for r in ridges for i in (0, -1)])
    ds = DisjointSet(range(len(ends)))
    for i, j in cKDTree(ends).query_pairs(tol):
        ds.merge(i, j)
    groups = ds.subsets()
    first = np.array([min(g) for g in groups])
    count = np.array([len(g) for g in groups])
    order = np.argsort(first)
    pts, count = ends[first[order]], count[order]
    return pts[count >= 3], pts[count == 1]


def ridges_to_geojson(ridges, k: float = 1.0, valleys=(), properties: dict | None = None) -> dict:
    """A GeoJSON FeatureCollection of the ridges (LineStrings), junctions, end points and valleys.

    Each ridge carries ``kind="ridge"``, ``index``, ``norm``, ``features`` (the two boundary
    features as ``[kind, index]``), ``heights`` (:math:`k\\,d` at its vertices), ``length``
    and ``max_angle`` (largest turning angle of :math:`\\nabla d`, radians). Junctions and end
    points are ``Point`` features of kind ``"junction"`` / ``"endpoint"``; each valley is a
    ``Point`` of kind ``"valley"`` with its ``vertex``, ``opening`` and ``bisector``. The
    collection's properties carry ``units`` (base units, not WGS84) and ``crs`` (None).
    """
    feats = []
    for i, r in enumerate(ridges):
        feats.append({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": r.points.tolist()},
            "properties": {
                "kind": "ridge", "index": i, "norm": r.norm,
                "features": [[f.kind, int(f.index)] for f in r.features],
                "heights": (k * r.distance).tolist(), "length": r.length, "max_angle": float(r.angle.max()),
            },
        })
    junctions, endpoints = network_nodes(ridges)
    for kind, pts in (("junction", junctions), ("endpoint", endpoints)):
        for q in pts:
            feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": q.tolist()},
                          "properties": {"kind": kind}})
    for v in valleys:
        feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": v.point.tolist()},
                      "properties": {"kind": "valley", "vertex": v.vertex, "opening": v.opening,
                                     "bisector": v.bisector.tolist()}})
    return {"type": "FeatureCollection", "features": feats,
            "properties": {"units": UNITS_NOTE, "crs": None, **dict(properties or {})}}


def write_geojson(path: str | os.PathLike, ridges, k: float = 1.0, valleys=(), properties: dict | None = None) -> None:
    """Write :func:`ridges_to_geojson` to ``path``."""
    with open(path, "w") as fh:
        json.dump(ridges_to_geojson(ridges, k, valleys, properties), fh)
        fh.write("\n")
