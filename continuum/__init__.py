"""The continuum critical-slope pile: exact references and scikit-fem solvers."""

from continuum.exact_distance import NORMS, SegmentIndex, exact_distance, nearest_segment

__all__ = ["NORMS", "SegmentIndex", "exact_distance", "nearest_segment"]
