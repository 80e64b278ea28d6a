"""Masks as users have them (bool arrays, or 0/1 integer arrays: an image, a CSV), made bool; the
steps a grain can take on one."""

from __future__ import annotations

import numpy as np

from lattice import _kernels as K
from meshes.errors import InputError

__all__ = ["as_mask", "steps_grid"]

#: The diagonal directions 4-7 of the kernel, ``(di, dj)``, after the axis ones +x, -x, +y, -y.
DIAGONALS = ((1, 1), (1, -1), (-1, 1), (-1, -1))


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


def steps_grid(mask: np.ndarray) -> np.ndarray:
    """Padded (L+2, M+2) uint8 grid of the steps a grain can take: 0 on sinks (off-base sites
    and the border ring); on a base site bit ``d`` set when the step in direction ``d`` exists.

    Directions in the kernel's order: +x, -x, +y, -y (bits 0-3, always set), then +x+y, +x-y,
    -x+y, -x-y (bits 4-7, read with 8 neighbours). A diagonal step exists only when at least one
    of the two axis sites it passes is a base site: two sites touching only at a corner point (a
    pinch of the raster, or a convex corner of the base and the sink beyond it) are not
    neighbours, so no grain steps through a single boundary point. Requiring *both* axis sites
    instead would also cut every diagonal step along a straight edge or round a reflex corner,
    where the step stays inside the closed base: it would change the 8-neighbour model
    everywhere, not only at points.
    """
    m = as_mask(mask)
    sink = np.ones((m.shape[0] + 2, m.shape[1] + 2), np.uint8)
    sink[1:-1, 1:-1] = ~m
    out = np.empty(sink.size, np.uint8)
    K.step_masks(sink.ravel(), sink.shape[0], sink.shape[1], out)
    return out.reshape(sink.shape)
