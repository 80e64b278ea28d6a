"""Rasterise a base: which lattice sites lie on it, exactly where the base has an integer form."""

from __future__ import annotations

import math

import numpy as np

from lattice import _kernels
from meshes.errors import InputError

__all__ = ["rasterise"]

#: The largest lattice size: 2**28 sites, a few GB of heights and outflow; beyond it numpy would
#: try (and the kernel fail) to allocate, so it is refused up front.
MAX_SIZE = 16384

#: Scaled integer coordinates below this keep every product of the scanline exact in int64 ...
_INT_LIMIT = 1 << 30
#: ... and below this the wide kernel's 96-bit products are exact (operands below 2**47).
_WIDE_LIMIT = 1 << 46


def _segments(rings):
    a = np.concatenate([r for r in rings])
    b = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    return a, b


def rasterise(base, size: int, *, check: bool = True) -> np.ndarray:
    r"""The sites of an ``size`` x ``size`` lattice whose centres lie strictly inside the base.

    Site ``(i, j)`` (``i`` along x, ``j`` along y) has centre

    .. math:: c_{ij} = \left(\frac{i + 1/2}{L}, \frac{j + 1/2}{L}\right), \qquad L = \mathrm{size},

    and is on the base when :math:`c_{ij}` is in the open polygon (holes excluded). A centre
    lying exactly on the boundary is **off** the base (a sink), like ``Base.contains``.

    When ``base.integer`` is set the test is exact at any coordinate size: with vertices
    :math:`V/D` every comparison is made between the integers :math:`(2i+1)D` and :math:`2LV`
    (scanline crossing parity, half-open rule on rows), in int64 while the scaled coordinates
    stay below :math:`2^{30}` and with exact 96-bit products beyond (up to :math:`2^{46}`,
    more than any base from :func:`meshes.make_base` reaches at ``size`` <= 16384). Otherwise
    the same scanline runs in float64 on ``base.shell``/``base.holes``. Pinches are boundary
    points, so a centre on one is off the base; for :math:`L` a multiple of the denominator no
    centre is on one (and none is on the boundary at all when the denominator is odd).

    Parameters
    ----------
    base : meshes.Base
    size : int
        Sites along the longer side of the bounding box (the box is the unit square's corner).
    check : bool
        Raise when the raster is empty or falls apart into several 4-connected pieces (a neck of
        the base narrower than a site), naming where.

    Returns
    -------
    ndarray of bool, shape (size, size)
        ``mask[i, j]`` is True on the base.
    """
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
        raise InputError(f"lattice size must be a positive integer, got {size!r}")
    if size > MAX_SIZE:
        raise InputError(f"lattice size {int(size):,} is more than the limit of {MAX_SIZE:,} sites per side")
    L = int(size)
    out = np.zeros((L, L), np.uint8)
    edge = np.zeros((L, L), np.uint8)
    ig = base.integer
    if ig is not None:
        rings = [np.asarray(r, dtype=np.int64) for r in ig.rings]
        D = int(ig.denominator)
        g = D
        for r in rings:
            g = math.gcd(g, *map(int, np.unique(r)))
        g = max(g, 1)
        rings = [r // g for r in rings]
        D //= g
        peak = max(max(2 * L * int(np.abs(r).max()) for r in rings), (2 * L + 1) * D)
        if peak >= _WIDE_LIMIT:  # unreachable from make_base (|coordinates| < 2**30, L <= 2**14)
            raise InputError(f"base {base.name!r}: integer coordinates too large to rasterise exactly at size {L}")
        a, b = _segments([2 * L * r for r in rings])
        kernel = _kernels.raster_rows_int if peak < _INT_LIMIT else _kernels.raster_rows_wide
        kernel(a[:, 0], a[:, 1], b[:, 0], b[:, 1], L, D, out, edge)
    else:
        a, b = _segments([np.asarray(r, dtype=np.float64) for r in base.rings])
        _kernels.raster_rows_float(a[:, 0], a[:, 1], b[:, 0], b[:, 1], L, out, edge)
    mask = (out == 1) & (edge == 0)
    if check:
        _check_connected(base, mask, L)
    return mask


def _check_connected(base, mask, L):
    from scipy import ndimage

    if not mask.any():
        raise InputError(f"size {L} too small for base {base.name!r}: no site centre lies inside it")
    labels, n = ndimage.label(mask)
    if n == 1:
        _check_covered(base, mask, L)
        return
    x, y = _locate_neck(base, labels, L)
    raise InputError(
        f"size {L} too small for base {base.name!r}: the raster falls apart into {n} pieces "
        f"(a neck narrower than a site near ({x:.4g}, {y:.4g})); use a larger size"
    )


def _locate_neck(base, labels, L, refine=4):
    """Where the base joins two raster pieces: the centroid of a piece of the ``refine * L`` raster
    lying between coarse sites and touching two coarse pieces (else the closest pair of pieces)."""
    from scipy import ndimage

    fine = rasterise(base, refine * L, check=False)
    parent = np.repeat(np.repeat(labels, refine, 0), refine, 1)
    gap = fine & (parent == 0)
    glabels, n = ndimage.label(gap)
    for k in range(1, n + 1):
        part = glabels == k
        ring = ndimage.binary_dilation(part) & (parent > 0)
        if len(np.unique(parent[ring])) >= 2:
            i, j = np.nonzero(part)
            return (i.mean() + 0.5) / (refine * L), (j.mean() + 0.5) / (refine * L)
    # Fallback: midpoint of the closest pair of sites of the two largest pieces.
    sizes = np.bincount(labels.ravel())[1:]
    order = np.argsort(sizes)[::-1]
    dist, idx = ndimage.distance_transform_edt(labels != order[0] + 1, return_indices=True)
    d = np.where(labels == order[1] + 1, dist, np.inf)
    k = np.unravel_index(np.argmin(d), d.shape)
    return (k[0] + idx[0][k] + 1) / (2 * L), (k[1] + idx[1][k] + 1) / (2 * L)


#: A part of the base farther than this (in sites) from every base site means the lattice misses it.
#: Measured on the families at L = 7..160 when the raster is adequate: at most 1.12 sites.
_UNCOVERED_SITES = 2.0


def _check_covered(base, mask, L, refine=2):
    """Refuse a raster that misses a whole part of the base (an arm narrower than a site)."""
    from scipy import ndimage

    if L > 256:  # the check costs a (2L)^2 distance transform (0.1 s at L = 256); small L is where it matters
        return
    fine = rasterise(base, refine * L, check=False)
    up = np.repeat(np.repeat(mask, refine, 0), refine, 1)
    d = ndimage.distance_transform_edt(~up)
    d = np.where(fine, d, 0.0)
    k = np.unravel_index(np.argmax(d), d.shape)
    if d[k] / refine > _UNCOVERED_SITES:
        x, y = (k[0] + 0.5) / (refine * L), (k[1] + 0.5) / (refine * L)
        raise InputError(
            f"size {L} too small for base {base.name!r}: the part of the base near ({x:.4g}, {y:.4g}) "
            f"holds no site (narrower than a site); use a larger size"
        )
