r"""The ridge network of a lattice pile, read off its integer heights.

A ridge is a crest: the pile's gradient jumps there with a concave kink and the surface falls
away on both sides. On the lattice a site :math:`p` is a **ridge site** when

1. the pile has a strict local maximum at :math:`p` along an axis or a diagonal,
   :math:`e \in \{(1,0), (0,1), (1,1), (1,-1)\}`, a flat top of two sites being allowed along
   an axis:

   .. math:: h_{p-e} < h_p > h_{p+e} \quad\text{or}\quad
             h_{p-e} < h_p = h_{p+e} > h_{p+2e} \;\;(e \text{ an axis; then } p+e \text{ too});

2. or, *weak* crests, where no site of (1) is adjacent: a strict maximum along a knight move
   :math:`(2,\pm1), (1,\pm2)`, or a two-site top along a diagonal. A crest whose two uphill
   gradients turn by less than 45 degrees is crossed by no axis or diagonal with a fall on
   both sides, and on the integer pile it shows as a chain of such sites, one every few rows.

Sinks count as height 0. Why so: the square's diagonal is a strict maximum only across it
(along :math:`(1,-1)`); a ridge between two parallel edges is a maximum across the strip with
a one- or two-site top (odd or even width); on a 1-site wide arm every site is a ridge site.
What is *not* a ridge: flat runs along contour lines, the staircase of a reflex-corner wedge
(the pile rises along x and y at once) and the rise-then-flat steps a staircase boundary
imprints (the lattice image of a polygon's many obtuse vertices, whose gradient jump vanishes
as the boundary is refined). Groups of fewer than ``min_size`` ridge sites (sites linked when
at most two apart) are dropped as noise.

For counting junctions and end points the ridge mask is thinned to one site wide (Zhang–Suen)
and read as a graph on the 8-neighbourhood (a weak crest's chain of sites counts as pieces).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from meshes.errors import InputError

__all__ = ["ridge_sites", "skeleton", "skeleton_counts"]

_EIGHT = np.ones((3, 3), dtype=bool)
#: Directions of the strong test (1) and the knight moves of the weak test (2).
_DIRECTIONS = ((1, 0), (0, 1), (1, 1), (1, -1))
_KNIGHT = ((2, 1), (1, 2), (2, -1), (1, -2))


def _check(height, mask):
    h = np.asarray(height)
    from lattice import as_mask

    m = as_mask(mask)
    if h.ndim != 2 or h.shape != m.shape:
        raise InputError(f"height {h.shape} and mask {m.shape} must be 2-D arrays of one shape")
    return np.where(m, h, 0).astype(np.int64), m


def ridge_sites(height, mask, min_size: int = 3) -> np.ndarray:
    """Ridge sites of an integer pile (concave kink along x or y), small groups pruned.

    Parameters
    ----------
    height : ndarray of int, shape (L, M)
        Grains per site; off-base sites are sinks at height 0 whatever the array holds.
    mask : ndarray of bool, shape (L, M)
        True on the base.
    min_size : int
        Groups of ridge sites (linked when at most two sites apart) smaller than this are dropped.

    Returns
    -------
    ndarray of bool, shape (L, M)
    """
    h, m = _check(height, mask)
    L, M = h.shape
    p = np.pad(h, 2)

    def at(k, e):  # the array of h[p + k e] over the sites
        return p[2 + k * e[0]:2 + k * e[0] + L, 2 + k * e[1]:2 + k * e[1] + M]

    c = h
    out = np.zeros_like(m)
    for e in _DIRECTIONS:
        lo, hi = at(-1, e), at(1, e)
        out |= (c > lo) & (c > hi)
        if e[0] and e[1]:
            continue  # an oblique line crossing the ridge between two sites is not a 2-site top
        hi2 = at(2, e)
        top2 = (c > lo) & (c == hi) & (hi > hi2)
        out |= top2
        # The second site of a two-site top is p + e.
        sh = np.zeros_like(top2)
        src = top2[max(0, -e[0]):L - max(0, e[0]), max(0, -e[1]):M - max(0, e[1])]
        sh[max(0, e[0]):L - max(0, -e[0]), max(0, e[1]):M - max(0, -e[1])] = src
        out |= sh
    # Weak crests (gradients turning by less than 45 degrees) are crossed by no axis or diagonal
    # with a fall on both sides; add them where no strong site is adjacent (next to a strong
    # ridge such a site is the same ridge seen one site off).
    weak = np.zeros_like(m)
    for e in _KNIGHT:
        weak |= (c > at(-1, e)) & (c > at(1, e))
    for e in ((1, 1), (1, -1)):
        weak |= (c > at(-1, e)) & (c == at(1, e)) & (c > at(2, e))
        weak |= (c > at(1, e)) & (c == at(-1, e)) & (c > at(-2, e))
    out |= weak & ~ndimage.binary_dilation(out, structure=_EIGHT)
    out &= m
    if min_size > 1 and out.any():
        # Groups: sites linked when at most two sites apart (Chebyshev), so that a weak oblique
        # ridge, found as a chain of knight-move maxima, is one group and is kept.
        lab, n = ndimage.label(ndimage.binary_dilation(out, structure=_EIGHT), structure=_EIGHT)
        lab = np.where(out, lab, 0)
        sizes = np.bincount(lab.ravel(), minlength=n + 1)
        keep = sizes >= min_size
        keep[0] = False
        out = keep[lab]
    return out


def _neighbours(img: np.ndarray) -> list[np.ndarray]:
    # P2..P9 clockwise from north, in (row=i, col=j) layout: north is i-1.
    p = np.pad(img, 1)
    s = [(0, 1), (0, 2), (1, 2), (2, 2), (2, 1), (2, 0), (1, 0), (0, 0)]
    n, k = img.shape
    return [p[a:a + n, b:b + k] for a, b in s]


def skeleton(ridge: np.ndarray) -> np.ndarray:
    """Zhang–Suen thinning of a bool mask to one site wide, keeping its connectivity."""
    img = np.asarray(ridge, dtype=np.uint8).copy()
    while True:
        changed = False
        for step in (0, 1):
            P = _neighbours(img)
            B = sum(P)
            seq = P + [P[0]]
            A = sum(((seq[i] == 0) & (seq[i + 1] == 1)).astype(np.uint8) for i in range(8))
            p2, p4, p6, p8 = P[0], P[2], P[4], P[6]
            if step == 0:
                c1, c2 = p2 * p4 * p6, p4 * p6 * p8
            else:
                c1, c2 = p2 * p4 * p8, p2 * p6 * p8
            kill = (img == 1) & (B >= 2) & (B <= 6) & (A == 1) & (c1 == 0) & (c2 == 0)
            if kill.any():
                img[kill] = 0
                changed = True
        if not changed:
            return img.astype(bool)


def skeleton_counts(ridge: np.ndarray, spur: int = 2) -> dict:
    """Junctions and end points of a ridge mask, from its skeleton's 8-neighbour graph.

    A skeleton site with one neighbour is an end point; sites with three or more neighbours,
    grouped when adjacent, form one junction. Spurs (end-to-junction branches of at most
    ``spur`` sites, thinning artefacts of two-site-wide ridges) are removed first.

    Returns
    -------
    dict
        ``junctions``, ``endpoints``, ``skeleton_sites``.
    """
    sk = skeleton(ridge)
    for _ in range(spur):
        deg = _degree(sk)
        ends = sk & (deg == 1)
        # An end site whose neighbour is a branching site is a spur tip: remove it.
        branching = ndimage.binary_dilation(sk & (deg >= 3), structure=_EIGHT)
        tips = ends & branching
        if not tips.any():
            break
        sk = sk & ~tips
    deg = _degree(sk)
    ends = int((sk & (deg == 1)).sum())
    _, junctions = ndimage.label(sk & (deg >= 3), structure=_EIGHT)
    return {"junctions": int(junctions), "endpoints": ends, "skeleton_sites": int(sk.sum())}


def _degree(sk: np.ndarray) -> np.ndarray:
    s = sk.astype(np.int32)
    return np.where(sk, ndimage.convolve(s, np.ones((3, 3), np.int32), mode="constant") - s, 0)
