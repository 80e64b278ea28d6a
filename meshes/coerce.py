"""What users have, made what the library computes on: a base from a spec or a shapely Polygon, a mesh from meshio."""

from __future__ import annotations

import os

import numpy as np

from meshes.base import Base
from meshes.errors import InputError

__all__ = ["as_base", "as_trimesh"]


def as_base(obj, name: str | None = None) -> Base:
    """``obj`` as a validated, normalised Base; every public function taking a base calls this first.

    Parameters
    ----------
    obj : meshes.Base, str, os.PathLike or shapely.Polygon
        A Base is returned as it is; a string is a spec (``"vicsek:3"``, ``"file:base.wkt"``,
        see :func:`meshes.parse_base`); a path is a base file (:func:`meshes.load_base`); a
        shapely ``Polygon`` (holes allowed) goes through :func:`meshes.make_base`, so it is
        normalised to the unit box like every base. A polygon whose coordinates are all integers
        keeps an exact integer form; ``base.to_shapely()`` of a fractal base has float
        coordinates and loses it (pass the Base itself).
    name : str, optional
        Label of a base made from a polygon (default ``"polygon"``).

    Returns
    -------
    Base

    Raises
    ------
    InputError
        Anything else (the message names the type), or a MultiPolygon / empty polygon.
    GeometryError
        A polygon that is not a valid base (see :func:`meshes.make_base`).
    """
    if isinstance(obj, Base):
        return obj
    if isinstance(obj, str):
        from meshes.spec import parse_base

        return parse_base(obj)
    if isinstance(obj, os.PathLike):
        from meshes.fileio import load_base

        return load_base(obj)
    try:
        import shapely
    except ImportError:  # pragma: no cover - shapely is a dependency
        shapely = None
    if shapely is not None and isinstance(obj, shapely.geometry.base.BaseGeometry):
        if isinstance(obj, shapely.MultiPolygon) and len(obj.geoms) == 1:
            obj = obj.geoms[0]
        if not isinstance(obj, shapely.Polygon):
            raise InputError(f"a base is one polygon; got a shapely {obj.geom_type}")
        from meshes.validate import make_base

        return make_base(obj, name=name or "polygon")
    raise InputError("expected a base: a meshes.Base, a spec string such as 'vicsek:3', a file path or a "
                     f"shapely Polygon; got {type(obj).__name__}")


def as_trimesh(obj):
    """``obj`` as a ``skfem.MeshTri``: a MeshTri as it is, a ``meshio.Mesh`` by its triangles.

    Of a meshio mesh only the ``triangle`` cells are kept and nodes no triangle uses are
    dropped (an orphan node, e.g. a Gmsh arc's centre, would make the stiffness matrix
    singular); z coordinates are dropped.

    Raises
    ------
    InputError
        Neither a MeshTri nor a meshio mesh with triangles (the message names the type).
    """
    import skfem

    if isinstance(obj, skfem.MeshTri):
        return obj
    try:
        import meshio
    except ImportError:  # pragma: no cover - meshio is a dependency
        meshio = None
    if meshio is not None and isinstance(obj, meshio.Mesh):
        tri = [c.data for c in obj.cells if c.type == "triangle"]
        if not tri:
            kinds = ", ".join(c.type for c in obj.cells) or "none"
            raise InputError(f"the meshio mesh has no triangle cells (only {kinds})")
        t = np.vstack(tri)
        used, t_new = np.unique(t, return_inverse=True)
        p = np.asarray(obj.points, dtype=float)[used, :2]
        return skfem.MeshTri(np.ascontiguousarray(p.T), np.ascontiguousarray(t_new.reshape(t.shape).T, dtype=np.int64))
    raise InputError(f"expected a triangle mesh: a skfem.MeshTri or a meshio.Mesh; got {type(obj).__name__}")
