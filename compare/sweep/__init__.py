"""Ensembles and parameter sweeps of independent tasks on dask.distributed."""

__all__ = []
