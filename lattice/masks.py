"""Masks as users have them: bool arrays, or 0/1 integer arrays (an image, a CSV), made bool."""

from __future__ import annotations

import numpy as np

from meshes.errors import InputError

__all__ = ["as_mask"]


def as_mask(mask, what: str = "mask") -> np.ndarray:
    """``mask`` as a 2-D bool array: True on base sites, ``mask[i, j]`` with ``i`` along x.

    Parameters
    ----------
    mask : array_like of bool or of integers in {0, 1}, 2-D
        An integer array with any other value is refused, not cast (``2`` is not obviously "on").

    Returns
    -------
    ndarray of bool
        A view where the input is bool already, else a new array.

    Raises
    ------
    InputError
        Not 2-D, empty, not bool or 0/1 integers.
    """
    m = np.asarray(mask)
    if m.ndim != 2 or m.size == 0:
        raise InputError(f"{what} must be a non-empty 2-D array, got shape {m.shape}")
    if m.dtype == bool:
        return m
    if np.issubdtype(m.dtype, np.integer):
        bad = (m != 0) & (m != 1)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise InputError(f"{what} must hold only 0 and 1, got {m[i, j]} at [{i}, {j}]")
        return m.astype(bool)
    raise InputError(f"{what} must be a 2-D bool or 0/1 integer array, got {m.dtype} with shape {m.shape}")
