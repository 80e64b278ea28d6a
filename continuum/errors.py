"""The continuum solvers' error type (bad input stays ``meshes.errors.InputError``)."""

__all__ = ["SolverError"]


class SolverError(RuntimeError):
    """A solver did not converge or its answer failed a check; the message names the cause."""
