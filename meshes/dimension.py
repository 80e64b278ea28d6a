"""Box-counting dimension of a base's perimeter over a stated range of scales.

:math:`N(\\varepsilon)` counts the cells of a square grid of side :math:`\\varepsilon` that the
boundary meets; the dimension is the least-squares slope

.. math:: D_\\text{box} = -\\frac{d \\log N(\\varepsilon)}{d \\log \\varepsilon}

over the scales used. A real polygon is a curve of dimension 1 below its shortest edge, so
the scales must stay above the finest detail (the default range stops at 2 shortest edges).
"""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np

from meshes.base import Base
from meshes.coerce import as_base
from meshes.errors import InputError

__all__ = ["BoxCounting", "box_count", "box_counting_dimension"]

#: Grid offset, in cells: an irrational fraction so that no edge of a base on a 2^-k or 3^-k
#: grid lies on a cell boundary (which would count it twice or once depending on round-off).
_OFFSET = (np.sqrt(5.0) - 1.0) / 2.0 * 0.5


def box_count(base: Base, eps: float) -> int:
    """Number of grid cells of side ``eps`` meeting the boundary (every ring).

    Each segment is sampled at spacing at most ``eps / 8``; a cell clipped by less than that
    at a corner can be missed, so the count is a lower bound sharp to a few percent.
    """
    base = as_base(base)
    if not (np.isfinite(eps) and eps > 0):
        raise InputError(f"box_count: eps must be positive and finite, got {eps!r}")
    seg = base.segments
    d = seg[:, 1] - seg[:, 0]
    n = np.maximum(1, np.ceil(np.hypot(d[:, 0], d[:, 1]) / (eps / 8)).astype(np.int64))
    total = int(n.sum())
    if total > 50_000_000:
        raise InputError(f"box_count: eps = {eps:g} needs {total:,} samples; use a larger eps")
    owner = np.repeat(np.arange(len(seg)), n)
    start = np.cumsum(n) - n
    t = (np.arange(total) - start[owner]) / n[owner]
    pts = seg[owner, 0] + t[:, None] * d[owner]
    cells = np.floor(pts / eps + _OFFSET).astype(np.int64)
    keys = cells[:, 0] * (1 << 32) + cells[:, 1]
    return int(np.unique(keys).size)


@dataclass(frozen=True)
class BoxCounting:
    """A box-counting fit: ``dimension`` and the data it came from."""

    dimension: float
    eps: np.ndarray
    counts: np.ndarray
    residual: float  #: RMS residual of the log-log fit

    def describe(self) -> str:
        return (f"{self.dimension:.3f} (box counting over eps = {self.eps.max():.3g} .. {self.eps.min():.3g}, "
                f"{len(self.eps)} scales)")


def box_counting_dimension(base: Base, eps_max: float = 1 / 4, eps_min: float | None = None,
                           n_scales: int | None = None) -> BoxCounting:
    """Fit the box-counting dimension of the perimeter over :math:`[\\varepsilon_\\min, \\varepsilon_\\max]`.

    Parameters
    ----------
    base : meshes.Base, spec str or shapely.Polygon (see :func:`meshes.as_base`)
    eps_max : float
        Largest cell side (default 1/4 of the bounding box).
    eps_min : float, optional
        Smallest cell side; default twice the shortest boundary edge (below it the polygon
        is a union of straight segments, dimension 1), but at least ``eps_max / 64``.
    n_scales : int, optional
        Number of geometrically spaced scales; default 2 per octave.

    Returns
    -------
    BoxCounting
    """
    base = as_base(base)
    seg = base.segments
    shortest = float(np.hypot(*(seg[:, 1] - seg[:, 0]).T).min())
    if eps_min is None:
        eps_min = min(max(2 * shortest, eps_max / 64), eps_max / 4)
    if not (0 < eps_min < eps_max):
        raise InputError(f"box counting: need 0 < eps_min < eps_max, got {eps_min!r} and {eps_max!r}")
    if n_scales is None:
        n_scales = max(3, int(round(2 * np.log2(eps_max / eps_min))) + 1)
    eps = np.geomspace(eps_max, eps_min, n_scales)
    counts = np.array([box_count(base, e) for e in eps])
    x, y = np.log(eps), np.log(counts)
    slope, icpt = np.polyfit(x, y, 1)
    res = float(np.sqrt(np.mean((y - (slope * x + icpt)) ** 2)))
    return BoxCounting(dimension=float(-slope), eps=eps, counts=counts, residual=res)
