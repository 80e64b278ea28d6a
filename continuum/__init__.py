"""The continuum critical-slope pile: exact references and scikit-fem solvers."""

from continuum.errors import SolverError
from continuum.exact_distance import NORMS, SegmentIndex, exact_distance, nearest_segment
from continuum.exact_ridges import Feature, Ridge, exact_ridges
from continuum.p1 import P1Mesh
from continuum.solve import FemSolution, solve

__all__ = [
    "Feature",
    "FemSolution",
    "NORMS",
    "P1Mesh",
    "Ridge",
    "SegmentIndex",
    "SolverError",
    "exact_distance",
    "exact_ridges",
    "nearest_segment",
    "solve",
]
