"""Sandpile bases: exact polygons, named fractal families, and their Gmsh meshes."""

from meshes.base import Base, IntegerForm
from meshes.coerce import as_base, as_trimesh
from meshes.dimension import box_count, box_counting_dimension
from meshes.errors import GeometryError, InputError
from meshes.export import base_to_geojson, write_base
from meshes.families import convex, disk, koch, koch_quadratic, lshape, minkowski, rect, square, vicsek
from meshes.fileio import load_base
from meshes.generator import generator_similarity_dimension, iterate_generator, koch_base
from meshes.gmsh_mesh import mesh, mesh_file, packaged_mesh, read_msh
from meshes.grid_mesh import grid_mesh
from meshes.quality import mesh_quality
from meshes.spec import FAMILIES, parse_base
from meshes.validate import MAX_VERTICES, make_base

__all__ = [
    "Base",
    "FAMILIES",
    "GeometryError",
    "InputError",
    "IntegerForm",
    "MAX_VERTICES",
    "as_base",
    "as_trimesh",
    "base_to_geojson",
    "box_count",
    "box_counting_dimension",
    "convex",
    "disk",
    "generator_similarity_dimension",
    "grid_mesh",
    "iterate_generator",
    "koch",
    "koch_base",
    "koch_quadratic",
    "load_base",
    "lshape",
    "make_base",
    "mesh",
    "mesh_file",
    "mesh_quality",
    "minkowski",
    "packaged_mesh",
    "parse_base",
    "read_msh",
    "rect",
    "square",
    "vicsek",
    "write_base",
]
