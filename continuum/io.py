"""Files of a FEM pile: nodal h and element gradients as VTU (meshio, opens in ParaView), series of them
as a PVD collection, ridges as GeoJSON (base units, not WGS84)."""

from __future__ import annotations

import json
import os

import numpy as np

from meshes.export import UNITS_NOTE

__all__ = ["read_solution_vtu", "write_pvd", "write_ridges_geojson", "write_solution_vtu"]


def write_solution_vtu(path: str | os.PathLike, sol, error: np.ndarray | None = None) -> None:
    """Write ``sol`` (a FemSolution) as VTU: point data ``h`` (and ``error`` if given), cell data
    ``grad`` (3 components, z = 0, as ParaView's vectors want), ``slope`` (gradient norm / k)."""
    import meshio

    pts = np.column_stack([sol.mesh.p.T, np.zeros(sol.nodes)])
    grad3 = np.column_stack([sol.grad, np.zeros(len(sol.grad))])
    point_data = {"h": sol.h}
    if error is not None:
        point_data["error"] = np.asarray(error, dtype=float)
    m = meshio.Mesh(pts, [("triangle", sol.mesh.t.T.astype(np.int64))], point_data=point_data,
                    cell_data={"grad": [grad3], "slope": [sol.slope() / sol.k]})
    meshio.write(str(path), m, file_format="vtu")


def read_solution_vtu(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Read back ``(points (n, 2), triangles (m, 3), h (n,), grad (m, 2))``."""
    import meshio

    m = meshio.read(str(path))
    return m.points[:, :2], m.cells_dict["triangle"], m.point_data["h"], m.cell_data["grad"][0][:, :2]


def write_ridges_geojson(path: str | os.PathLike, ridges, properties: dict | None = None) -> None:
    """Write a FemRidges network as a GeoJSON FeatureCollection.

    Each polyline is a ``LineString`` with property ``heights``; junctions and end points are
    ``Point`` features with ``kind`` ``"junction"`` / ``"endpoint"``. Coordinates are the base's
    normalised ones; the collection's properties say so (``units``, ``crs`` None).
    """
    feats = []
    for i, r in enumerate(ridges.ridges):
        feats.append({"type": "Feature", "geometry": {"type": "LineString", "coordinates": r.points.tolist()},
                      "properties": {"kind": "ridge", "index": i, "heights": r.heights.tolist(),
                                     "length": r.length}})
    for kind, pts in (("junction", ridges.junctions), ("endpoint", ridges.endpoints)):
        for q in pts:
            feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": q.tolist()},
                          "properties": {"kind": kind}})
    doc = {"type": "FeatureCollection", "features": feats,
           "properties": {"units": UNITS_NOTE, "crs": None, **dict(properties or {})}}
    with open(path, "w") as fh:
        json.dump(doc, fh)
        fh.write("\n")


def write_pvd(path: str | os.PathLike, datasets) -> None:
    """Write a ParaView collection (``.pvd``) of VTK files, e.g. the levels of a convergence study.

    ``datasets``: ``(timestep, part, file)`` triples, ``file`` relative to the ``.pvd``'s folder;
    ParaView shows one timestep at a time (the level, the refinement step) and the parts of a
    timestep together (one per method).
    """
    from xml.sax.saxutils import quoteattr

    lines = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    for step, part, file in datasets:
        lines.append(f'    <DataSet timestep="{step}" group="" part="{int(part)}" file={quoteattr(str(file))}/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    with open(path, "w") as fh:
        fh.write("\n".join(lines))
