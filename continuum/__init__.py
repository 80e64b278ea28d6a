"""The continuum critical-slope pile: exact references and scikit-fem solvers."""

from continuum.errors import SolverError
from continuum.exact_distance import NORMS, SegmentIndex, exact_distance, nearest_segment
from continuum.exact_ridges import Feature, Ridge, exact_ridges
from continuum.fem_error import fem_errors
from continuum.fem_ridges import FemRidges, fem_ridges
from continuum.geojson import ridges_to_geojson, write_geojson
from continuum.io import read_solution_vtu, write_pvd, write_ridges_geojson, write_solution_vtu
from continuum.kink_lines import kink_lines
from continuum.l1_kinks import ValleyLine, axis_crests, l1_valleys
from continuum.p1 import P1Mesh
from continuum.polylines import hausdorff, sample_polylines, strong_parts
from continuum.solve import FemSolution, solve
from continuum.valleys import Valley, valleys

__all__ = [
    "Feature",
    "FemRidges",
    "FemSolution",
    "NORMS",
    "P1Mesh",
    "Ridge",
    "SegmentIndex",
    "SolverError",
    "Valley",
    "ValleyLine",
    "axis_crests",
    "exact_distance",
    "exact_ridges",
    "fem_errors",
    "fem_ridges",
    "hausdorff",
    "kink_lines",
    "l1_valleys",
    "nearest_segment",
    "read_solution_vtu",
    "ridges_to_geojson",
    "sample_polylines",
    "solve",
    "strong_parts",
    "valleys",
    "write_geojson",
    "write_pvd",
    "write_ridges_geojson",
    "write_solution_vtu",
]
