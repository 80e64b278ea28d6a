"""Where grains are dropped: the centre column, a given point, or rain on every base site."""

from __future__ import annotations

import numpy as np

from lattice.masks import as_mask
from meshes.errors import InputError

__all__ = ["RAIN", "centre_site", "parse_source", "source_point"]

#: The source index the kernel reads as "a uniformly random base site per batch".
RAIN = -1


def centre_site(mask: np.ndarray) -> tuple[int, int]:
    """The centre column of a mask.

    When the mask is symmetric under the point reflection through the centre of its bounding
    box (on sites), the centre is the site at (or, for an even extent, just below and left of)
    that centre, provided it is on the base. Otherwise it is the base site farthest from every
    sink in the Euclidean distance transform (first in C order on ties).
    """
    m = as_mask(mask)
    ii, jj = np.nonzero(m)
    if ii.size == 0:
        raise InputError("the mask has no base site")
    i0, i1, j0, j1 = ii.min(), ii.max(), jj.min(), jj.max()
    box = m[i0 : i1 + 1, j0 : j1 + 1]
    ci, cj = int((i0 + i1) // 2), int((j0 + j1) // 2)
    if np.array_equal(box, box[::-1, ::-1]) and m[ci, cj]:
        return ci, cj
    from scipy import ndimage

    d = ndimage.distance_transform_edt(np.pad(m, 1))[1:-1, 1:-1]
    k = int(np.argmax(d))
    return k // m.shape[1], k % m.shape[1]


def source_point(spec) -> tuple[float, float] | None:
    """Check a source spec's spelling, before any mask exists: ``(X, Y)`` of ``"point:X,Y"``, else None.

    ``"centre"`` (``"center"`` is read as it) and ``"rain"`` give None; anything else raises
    :class:`~meshes.errors.InputError`. The one check, used by :func:`parse_source` and by plans.
    """
    if not isinstance(spec, str):
        raise InputError(f"source must be a string, got {spec!r}")
    if spec in ("centre", "center", "rain"):  # one spelling, centre; the American one is read as it
        return None
    if spec.startswith("point:"):
        try:
            x, y = (float(v) for v in spec[6:].split(","))
        except ValueError:
            raise InputError(f"source {spec!r}: expected point:X,Y with two numbers") from None
        if not (np.isfinite(x) and np.isfinite(y)):
            raise InputError(f"source {spec!r}: X and Y must be finite numbers")
        return x, y
    raise InputError(f"unknown source {spec!r}: expected centre, rain or point:X,Y")


def parse_source(spec: str, mask: np.ndarray) -> tuple[int, int] | int:
    """``"centre"`` (``"center"`` is read as it), ``"rain"`` or ``"point:X,Y"`` (unit coordinates) -> site ``(i, j)``
    or :data:`RAIN`.

    The point source is the site whose cell ``[i/L, (i+1)/L) x [j/L, (j+1)/L)`` contains ``(X, Y)``;
    it must be a base site.
    """
    m = as_mask(mask)
    xy = source_point(spec)
    if xy is None:
        return RAIN if spec == "rain" else centre_site(m)
    L = m.shape[0]
    i, j = int(np.floor(xy[0] * L)), int(np.floor(xy[1] * L))
    if not (0 <= i < m.shape[0] and 0 <= j < m.shape[1]) or not m[i, j]:
        raise InputError(f"source {spec!r} is off the base (site ({i}, {j}) is a sink)")
    return i, j
