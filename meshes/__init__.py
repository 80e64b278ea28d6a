"""Sandpile bases: exact polygons, named fractal families, and their Gmsh meshes."""

from meshes.base import Base, IntegerForm
from meshes.errors import GeometryError, InputError

__all__ = ["Base", "GeometryError", "InputError", "IntegerForm"]
