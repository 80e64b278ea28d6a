"""The continuum critical-slope pile: exact references and scikit-fem solvers."""

__all__ = []
