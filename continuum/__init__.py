"""The continuum critical-slope pile: exact references and scikit-fem solvers."""

from continuum.exact_distance import NORMS, SegmentIndex, exact_distance, nearest_segment
from continuum.exact_ridges import Feature, Ridge, exact_ridges

__all__ = ["Feature", "NORMS", "Ridge", "SegmentIndex", "exact_distance", "exact_ridges", "nearest_segment"]
