"""Exact distance to the boundary of a base, in the l2, l1 or l-infinity norm (no mesh).

The critical-slope pile is :math:`h = k\\,d(x, \\partial\\Omega)`; this module evaluates
:math:`d` in closed form per boundary segment and takes the minimum, with a uniform grid of
buckets over the segments so that only the segments near each point are visited.
"""

from __future__ import annotations

import weakref

import numba
import numpy as np
from scipy import ndimage

from continuum import _kernels
from meshes.base import Base
from meshes.coerce import as_base
from meshes.errors import InputError

__all__ = ["NORMS", "SegmentIndex", "exact_distance", "nearest_segment", "segment_index"]

#: Norms understood by :func:`exact_distance`: Euclidean, taxicab (4-neighbour lattice),
#: and maximum (8-neighbour lattice with unit diagonal steps).
NORMS = ("l1", "l2", "linf")

# Cells per segment of the bucket grid: measured on minkowski:3 (2,048 segments, 1e6 uniform
# points), the query time is flat between 0.5 and 4 cells per segment and grows beyond.
_CELLS_PER_SEGMENT = 1.0
_MAX_CELLS_PER_SIDE = 4096
# Candidate lists (a finer grid whose cells list every segment that can be nearest in them):
# at most 2**levels cells a side; a budget of list entries, exceeded while the mean list is
# longer than _LIST_LONG (l1 lists hold ties over whole regions); a margin around the
# segments' extent (fraction of it); the fewest points worth a build (about its cost).
_LIST_MAX_LEVELS = 10
_LIST_ITEMS = 2**19
# ... and at most this many entries per segment: a base of a few segments has lists about one
# long far above _LIST_ITEMS entries; finer cells then only cost their build (an l2 square to
# 512 cells a side: 0.1 s CPU, against 1.5 ms at 64) and cache, with the same answers.
_LIST_ITEMS_PER_SEGMENT = 4096
_LIST_LONG = 6
_LIST_HARD = 2**21  # entries, whatever the lists' length (bounds the build: ~0.1 s)
_LIST_MARGIN = 1 / 16
_LIST_MIN_POINTS = 20_000
# l2 lists are cut to the union of those of their cells' children (_LOOKAHEAD levels down):
# shorter lists at the same table size, for a longer build (benchmarks/bench_exact.py prints
# the list length and build time; 2 levels cut more for several times the build). l1 and
# linf lists barely shrink so: most of their entries are segments that tie over whole
# regions, whose computed distances then race by an ulp, so both are needed.
_LOOKAHEAD = 1
_LOOKAHEAD_HARD = 2**23
_LIST_PARALLEL_FROM = 64
# Points farther than this many bucket-grid extents from it are searched by brute force.
_FAR = 1e6

_INDEX_CACHE: "weakref.WeakKeyDictionary[Base, SegmentIndex]" = weakref.WeakKeyDictionary()


class SegmentIndex:
    """A uniform grid of buckets over a set of segments, for nearest-segment queries.

    Parameters
    ----------
    segments : array_like, shape (m, 2, 2)
        ``segments[k] = (start, end)``.
    """

    def __init__(self, segments):
        seg = np.asarray(segments, dtype=np.float64)
        if seg.ndim != 3 or seg.shape[1:] != (2, 2) or len(seg) == 0:
            raise InputError(f"segments must have shape (m, 2, 2) with m >= 1, got {seg.shape}")
        if not np.isfinite(seg).all():
            raise InputError("segments contain NaN or infinite coordinates")
        self.segs = np.ascontiguousarray(seg.reshape(-1, 4))
        lo = seg.reshape(-1, 2).min(axis=0)
        hi = seg.reshape(-1, 2).max(axis=0)
        span = np.maximum(hi - lo, 1e-300)
        m = len(seg)
        # Square cells, about _CELLS_PER_SEGMENT cells per segment over the bounding box.
        area = max(span[0] * span[1], (max(span) / m) ** 2)
        cell = float(np.sqrt(area / (_CELLS_PER_SEGMENT * m)))
        cell = max(cell, float(max(span)) / _MAX_CELLS_PER_SIDE)
        self.nx = max(1, int(np.ceil(span[0] / cell)))
        self.ny = max(1, int(np.ceil(span[1] / cell)))
        self.cell = cell
        self.x0, self.y0 = float(lo[0]), float(lo[1])
        # Pad the cells by a few ulps of the coordinates so a segment lying on a cell border
        # is listed in both cells whatever the rounding of the box test.
        pad = 64 * np.finfo(float).eps * max(1.0, float(np.abs(seg).max()))
        self.start, self.items = _kernels.bucket_segments(self.segs, self.x0, self.y0, cell, self.nx, self.ny, pad)
        empty = (np.diff(self.start) == 0).reshape(self.nx, self.ny)
        if empty.all():  # pragma: no cover - every segment touches at least one cell
            raise AssertionError("bucket grid lost every segment")
        skip = ndimage.distance_transform_cdt(empty, metric="chessboard") if empty.any() else np.zeros_like(empty, int)
        self.skip = np.ascontiguousarray(skip.ravel(), dtype=np.int64)
        self._pad = pad
        self._lists: dict[int, tuple] = {}

    def _bucket(self):
        far = _FAR * self.cell * max(self.nx, self.ny)
        return self.segs, self.x0, self.y0, self.cell, self.nx, self.ny, self.start, self.items, self.skip, far

    def candidates(self, code: int) -> tuple:
        """The grid of candidate lists for one norm (built on first use, then kept).

        A square over the segments' extent and a margin, halved level by level as a quadtree
        whose every level filters the lists of the one above (``_kernels.refine_lists``),
        until the next level would hold more than ``_LIST_ITEMS`` entries (the table then
        stays in a core's cache: scattered points look it up at random), or more than
        ``_LIST_ITEMS_PER_SEGMENT`` per segment (few segments), and the lists are
        no longer than ``_LIST_LONG`` on average, or ``_LIST_MAX_LEVELS`` is reached. l2
        lists are then cut to what ``_LOOKAHEAD`` more levels would list (``_cut``).
        """
        if code not in self._lists:
            span = max(self.nx, self.ny) * self.cell
            side = span * (1 + 2 * _LIST_MARGIN)
            gx0 = self.x0 + 0.5 * (self.nx * self.cell - side)
            gy0 = self.y0 + 0.5 * (self.ny * self.cell - side)
            m = len(self.segs)
            budget = max(min(_LIST_ITEMS, _LIST_ITEMS_PER_SEGMENT * m), 16 * m)
            # Rounding: a point may sit a few ulps outside the cell it is filed in, and the
            # bounds are computed in floating point; 4 bucket pads cover both.
            pad = 4 * self._pad
            start, items = np.array([0, m], dtype=np.int32), np.arange(m, dtype=np.int32)
            h, n = side, 1
            threads = numba.get_num_threads()
            try:
                while (n < 2**_LIST_MAX_LEVELS and 4 * len(items) <= _LIST_HARD
                       and (4 * len(items) <= budget or len(items) > _LIST_LONG * n * n)):
                    # The small top levels run on one thread: their work is a few microseconds,
                    # less than the cost of waking the others (much less on a loaded machine).
                    numba.set_num_threads(threads if n >= _LIST_PARALLEL_FROM else 1)
                    start, items = _kernels.refine_lists(code, self.segs, gx0, gy0, h, n, start, items, pad)
                    h, n = h / 2, 2 * n
                if code == _kernels.NORM_CODES["l2"]:
                    start, items = self._cut(code, gx0, gy0, h, n, start, items, pad, _LOOKAHEAD)
            finally:
                numba.set_num_threads(threads)
            if m <= 2**16:  # half the table, so more of it stays in cache for scattered points
                items = items.astype(np.uint16)
            self._lists[code] = (gx0, gy0, h, n, start, items)
        return self._lists[code]

    def _cut(self, code, gx0, gy0, h, n, start, items, pad, levels):
        # The lists cut to the union of those ``levels`` further refinements down (see
        # ``_kernels.merge_lists``): shorter lists, at the same table size.
        if levels == 0 or 4 * len(items) > _LOOKAHEAD_HARD:
            return start, items
        cstart, citems = _kernels.refine_lists(code, self.segs, gx0, gy0, h, n, start, items, pad)
        cstart, citems = self._cut(code, gx0, gy0, h / 2, 2 * n, cstart, citems, pad, levels - 1)
        return _kernels.merge_lists(n, start, items, cstart, citems)

    def query(self, points, norm: str = "l2") -> tuple[np.ndarray, np.ndarray]:
        """Distances and nearest-segment indices (lowest index on ties) for points (..., 2)."""
        pts, shape = _as_points(points)
        code = _norm_code(norm)
        out = np.empty(len(pts))
        arg = np.empty(len(pts), dtype=np.int64)
        # The build costs about as much as the ring search of 16 points per segment.
        if code in self._lists or len(pts) >= max(_LIST_MIN_POINTS, 16 * len(self.segs)):
            _kernels.query_lists(code, pts, *self._bucket(), *self.candidates(code), out, arg)
        elif len(pts):
            _kernels.query(code, pts, *self._bucket(), out, arg)
        return out.reshape(shape), arg.reshape(shape)


def _norm_code(norm: str) -> int:
    try:
        return _kernels.NORM_CODES[norm]
    except (KeyError, TypeError):
        raise InputError(f"norm must be one of {', '.join(NORMS)}; got {norm!r}") from None


def _as_points(points) -> tuple[np.ndarray, tuple[int, ...]]:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim == 0 or p.shape[-1] != 2:
        raise InputError(f"points must have shape (..., 2), got {p.shape}")
    if not np.isfinite(p).all():
        raise InputError("points contain NaN or infinite coordinates")
    flat = np.ascontiguousarray(p.reshape(-1, 2))
    # Writable, so the kernels keep one numba specialisation (a read-only array, such as a
    # frozen Ridge's points, is another type: one more compiled version to load).
    return (flat if flat.flags.writeable else flat.copy()), p.shape[:-1]


def segment_index(base: Base) -> SegmentIndex:
    base = as_base(base)
    idx = _INDEX_CACHE.get(base)
    if idx is None:
        idx = SegmentIndex(base.segments)
        _INDEX_CACHE[base] = idx
    return idx


def nearest_segment(base: Base, points, norm: str = "l2") -> tuple[np.ndarray, np.ndarray]:
    """Distance to the boundary and the index of the nearest segment of ``base.segments``.

    Returns
    -------
    distance : ndarray, shape points.shape[:-1]
    segment : ndarray of int64, same shape
        The lowest index among the segments at the minimum distance.
    """
    return segment_index(base).query(points, norm)


def exact_distance(base: Base, points, norm: str = "l2") -> np.ndarray:
    """Exact distance from points to the boundary of ``base`` (all rings, holes included).

    Per segment :math:`[a, b]` the distance is closed form:

    .. math::

        d_2(p) = \\min_{t\\in[0,1]} \\lVert a + t(b-a) - p \\rVert_2, \\qquad
        d_1(p) = \\min_{t\\in[0,1]} \\lVert a + t(b-a) - p \\rVert_1,

    the l2 one by projection, the l1 one (the continuum limit of the 4-neighbour lattice's
    taxicab distance, solution of :math:`\\max(|h_x|, |h_y|) = 1`) at an endpoint or where
    the segment crosses the horizontal or vertical line through :math:`p`; ``linf`` (the
    8-neighbour lattice, :math:`|h_x| + |h_y| = 1`) at an endpoint or a crossing of the
    diagonals through :math:`p`. The boundary distance is the minimum over segments.

    Parameters
    ----------
    base : meshes.Base, spec str or shapely.Polygon (see :func:`meshes.as_base`)
    points : array_like, shape (..., 2)
    norm : {"l2", "l1", "linf"}

    Returns
    -------
    ndarray, shape points.shape[:-1]
        Unsigned distance (points outside the base get their distance too; mask them with
        ``base.contains`` if needed).

    Examples
    --------
    >>> import numpy as np
    >>> from meshes import Base
    >>> sq = Base("square", np.array([[0., 0.], [1., 0.], [1., 1.], [0., 1.]]))
    >>> float(exact_distance(sq, [0.25, 0.5]))
    0.25
    """
    return segment_index(base).query(points, norm)[0]
