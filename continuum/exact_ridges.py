"""The exact ridge network of the critical-slope pile: where the gradient of h = k d jumps.

For ``l2`` the ridges are the interior medial axis of the base, taken from the segment
Voronoi diagram of the boundary (Boost.Polygon through pyvoronoi, on integer coordinates).
The constructions live in :mod:`continuum.ridges_l2` and :mod:`continuum.ridges_l1`; this
module dispatches on the norm, as :func:`continuum.solve` does on the method.
"""

from __future__ import annotations

import weakref

import numpy as np

from continuum.ridge_types import Feature, Ridge
from meshes.coerce import as_base
from meshes.errors import InputError

__all__ = ["Feature", "Ridge", "exact_ridges"]

# The network of one base per (norm, sampling), kept as long as the base: ``reproduce`` asks for
# the same base's ridges from the lattice comparisons and from every convergence level
# (``continuum.fem_error``), and the l1 construction is the costly one.
_NETWORKS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def exact_ridges(
    base, norm: str = "l2", *, max_step: float = 1e-3, min_angle: float = 0.0, grid: int | None = None
) -> list[Ridge]:
    """The ridge network of :math:`h = k\\,d` over ``base`` as polylines.

    Parameters
    ----------
    base : meshes.Base, spec str or shapely.Polygon (see :func:`meshes.as_base`)
    norm : {"l2", "l1"}
        ``l2``: the exact interior medial axis (segment Voronoi diagram). ``l1``: the lines
        where the l1 distance has a concave kink (see :func:`continuum.ridges_l1.ridges_l1`).
    max_step : float
        Largest spacing of the samples of a curved ridge.
    min_angle : float
        Drop ridges whose turning angle of :math:`\\nabla d` never exceeds this (radians):
        the spokes of a finely polygonised curve turn by the polygon's exterior angle only.
    grid : int, optional
        ``l1`` only: samples per side of the grid that finds the ridges (default: 4 per
        shortest boundary segment, 512 to 2048; pieces shorter than about ``1 / grid`` are
        missed; see :func:`continuum.ridges_l1.ridges_l1`).

    Returns
    -------
    list of Ridge
        One polyline per pair of boundary features that meet; along a straight bisector of
        two sides meeting at interior angle :math:`\\varphi` the height rises with slope
        :math:`k \\sin(\\varphi/2)`, e.g. :math:`k/\\sqrt 2` on the square's diagonals.
    """
    base = as_base(base)
    if not (np.isfinite(max_step) and max_step > 0):
        raise InputError(f"max_step must be a positive number, got {max_step!r}")
    if norm not in ("l1", "l2"):
        raise InputError(f"exact_ridges: norm must be 'l2' or 'l1', got {norm!r}")
    memo = _NETWORKS.setdefault(base, {})
    # max_step samples curved (l2) ridges only, grid is l1's: the l1 network is one per grid.
    key = (norm, float(max_step)) if norm == "l2" else (norm, grid)
    if key not in memo:
        if norm == "l2":
            from continuum.ridges_l2 import ridges_l2

            memo[key] = ridges_l2(base, max_step)
        else:
            from continuum.ridges_l1 import ridges_l1

            memo[key] = ridges_l1(base, grid)
    ridges = memo[key]
    # A new list each call (a caller may edit its list; the Ridge records are frozen).
    return [r for r in ridges if r.angle.max() > min_angle] if min_angle > 0 else list(ridges)
