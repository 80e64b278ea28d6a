r"""Ridge networks as sets of polylines: their vertices, strong parts, samples and Hausdorff distance.

The one home of these operations for the exact ridges (:func:`continuum.exact_ridges`), the
FEM ridges (:func:`continuum.fem_ridges`) and the lattice comparisons in :mod:`compare`.

A polyline is sampled at the midpoints of :math:`n = \lceil \ell / s \rceil` equal pieces of
each segment of length :math:`\ell`, so every point of it lies within :math:`s/2` of a sample
and a Hausdorff distance between sampled sets is within :math:`s/2` of the true one on each side.
"""

from __future__ import annotations

import numpy as np

from meshes.errors import InputError

__all__ = ["hausdorff", "polyline_points", "sample_polylines", "strong_parts"]


def polyline_points(ridge) -> np.ndarray:
    """The (n, 2) vertices of a ridge given as an array, a dict or an object with ``points``."""
    pts = ridge["points"] if isinstance(ridge, dict) else getattr(ridge, "points", ridge)
    pts = np.asarray(pts, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"a ridge polyline must have shape (n, 2), got {pts.shape}")
    return pts


def strong_parts(ridges, min_angle: float, *, inclusive: bool = True) -> list[np.ndarray]:
    """The pieces of the ridge polylines along which the gradient turns by at least ``min_angle``.

    Parameters
    ----------
    ridges : iterable
        Polylines; those with a per-point ``angle`` (radians) are cut to their runs of strong
        vertices (a run of one vertex is a point ridge); plain arrays are kept whole.
    min_angle : float
        Threshold in radians.
    inclusive : bool
        Keep vertices turning by exactly ``min_angle`` (``>=``; the lattice sees a 45-degree
        crest, and l1 ridges turn by exactly 45 degrees) or only those beyond it (``>``, the
        rule of ``exact_ridges(min_angle=...)``).
    """
    pts, angs = [], []
    for r in ridges:
        pts.append(polyline_points(r))
        ang = getattr(r, "angle", None)
        angs.append(None if ang is None else np.asarray(ang))
    # The runs of every angled polyline at once: their flags end to end, each followed by a
    # False that keeps runs from joining across polylines.
    angled = [k for k, ang in enumerate(angs) if ang is not None]
    runs: dict[int, list] = {k: [] for k in angled}
    if angled:
        lens = np.array([len(angs[k]) for k in angled])
        offset = np.concatenate([[0], np.cumsum(lens + 1)[:-1]])
        ang = np.concatenate([angs[k] for k in angled])
        ok = np.zeros(int(lens.sum() + len(lens)), dtype=np.int8)
        strong = ang >= min_angle if inclusive else ang > min_angle
        ok[np.arange(len(ang)) + np.repeat(np.arange(len(lens)), lens)] = strong
        edges = np.flatnonzero(np.diff(np.concatenate([[0], ok, [0]])))
        owner = np.searchsorted(offset, edges[::2], side="right") - 1
        first, last = (edges[::2] - offset[owner]).tolist(), (edges[1::2] - offset[owner]).tolist()
        for o, a, b in zip(owner.tolist(), first, last):
            runs[angled[o]].append(pts[angled[o]][a:b])
    out = []
    for k, p in enumerate(pts):
        if angs[k] is None:
            out.append(p)
        else:
            out += runs[k]
    return out


def sample_polylines(ridges, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Points along every polyline at most ``step`` apart, and the arc length each one stands for.

    Returns
    -------
    points : ndarray, shape (n, 2)
        Midpoints of the equal pieces (see the module docstring).
    weights : ndarray, shape (n,)
        Length of polyline represented by each point (sums to the total length; an isolated
        point, a degenerate ridge such as a disk's centre, gets weight ``step``).
    """
    if not step > 0:
        raise InputError(f"sampling step must be positive, got {step}")
    # Every segment of every polyline at once, in order; an isolated point is the segment from
    # it to itself (one sample at t = 1/2, the point, of weight ``step``, as any zero-length one).
    pts = [polyline_points(r) for r in ridges]
    if not pts:
        return np.empty((0, 2)), np.empty(0)
    a = np.concatenate([p[:-1] if len(p) > 1 else p for p in pts])
    d = np.concatenate([p[1:] if len(p) > 1 else p for p in pts]) - a
    ln = np.hypot(d[:, 0], d[:, 1])
    n = np.maximum(1, np.ceil(ln / step).astype(np.int64))
    k = np.repeat(np.arange(len(d)), n)
    j = np.arange(len(k)) - np.repeat(np.cumsum(n) - n, n)  # segment k's samples at t = (j + 1/2) / n_k
    t = (j + 0.5) / n[k]
    return a[k] + t[:, None] * d[k], np.repeat(np.where(ln > 0, ln / n, step), n)


def hausdorff(a, b, step: float) -> float:
    """Symmetric Hausdorff distance between two sets of polylines, both sampled every ``step``.

    Within ``step / 2`` of the distance between the continuous sets. Returns ``inf`` when one
    side is empty.
    """
    from scipy.spatial import cKDTree

    pa, pb = sample_polylines(a, step)[0], sample_polylines(b, step)[0]
    if len(pa) == 0 or len(pb) == 0:
        return float("inf")
    return float(max(cKDTree(pb).query(pa)[0].max(), cKDTree(pa).query(pb)[0].max()))

