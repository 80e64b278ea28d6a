"""What :func:`continuum.solve` accepts: a P1Mesh, a skfem or meshio triangle mesh, or a base with ``h=``."""

from __future__ import annotations

from continuum.p1 import P1Mesh
from meshes.errors import InputError

__all__ = ["as_mesh"]


def as_mesh(mesh, h=None, refine: bool = False):
    """``mesh`` as a P1Mesh or skfem.MeshTri, meshing it first when it is a base.

    Parameters
    ----------
    mesh : P1Mesh, skfem.MeshTri, meshio.Mesh, or a base (meshes.Base, spec str, shapely.Polygon)
        A base is meshed by :func:`meshes.mesh` at target edge length ``h``.
    h : float, optional
        Required with a base, refused with a mesh (it would be silently ignored).
    refine : bool
        Gmsh refinement at reflex corners, with a base only.

    Raises
    ------
    InputError
        A base without ``h``, a mesh with ``h``, or anything that is neither.
    """
    import meshio
    import shapely
    import skfem

    from meshes import Base, as_base, as_trimesh
    from meshes import mesh as make_mesh

    if isinstance(mesh, (Base, str, shapely.Polygon)):
        if h is None:
            raise InputError("solve(base) needs h= (the target mesh edge length), e.g. solve('lshape', h=0.05)")
        return make_mesh(as_base(mesh), h, refine=refine)
    if not isinstance(mesh, (P1Mesh, skfem.MeshTri, meshio.Mesh)):
        raise InputError("expected a triangle mesh (skfem.MeshTri, meshio.Mesh, P1Mesh) or a base (meshes.Base, "
                         f"spec string, shapely Polygon) with h=; got {type(mesh).__name__}")
    if h is not None or refine:
        raise InputError("h= and refine= are for a base; this is a mesh already")
    return mesh if isinstance(mesh, P1Mesh) else as_trimesh(mesh)
