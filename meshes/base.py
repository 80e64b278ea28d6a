"""The base: an exact polygon (holes allowed, rings touching at isolated points) in normalised coordinates."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

__all__ = ["Base", "IntegerForm"]


@dataclass(frozen=True, eq=False)
class IntegerForm:
    """Exact integer vertices: ``float coordinates == integer / denominator``.

    Attributes
    ----------
    shell : ndarray of int64, shape (n, 2)
        Counter-clockwise outer ring, lower-left corner of the bounding box at 0.
    holes : tuple of ndarray of int64
        Clockwise inner rings.
    denominator : int
        The longer side of the bounding box in integer units (e.g. 3**n for ternary families).
    pinches : ndarray of int64, shape (k, 2)
        The points where rings touch (see :attr:`Base.pinches`), exact.
    """

    shell: np.ndarray
    holes: tuple[np.ndarray, ...] = ()
    denominator: int = 1
    pinches: np.ndarray = field(default_factory=lambda: np.empty((0, 2), np.int64))

    @property
    def rings(self) -> tuple[np.ndarray, ...]:
        return (self.shell, *self.holes)


@dataclass(frozen=True, eq=False)
class Base:
    """A sandpile base: a polygon normalised so the bounding box's longer side is 1.

    The lower-left corner of the bounding box is the origin. Rings are stored open (the
    first vertex is not repeated), the shell counter-clockwise and holes clockwise, so the
    interior is always on the left of every boundary segment.

    Attributes
    ----------
    name : str
        The spec string that rebuilds this base (``"vicsek:3"``) or a free label.
    shell : ndarray of float64, shape (n, 2)
    holes : tuple of ndarray of float64
    integer : IntegerForm or None
        The exact integer form where the family has one (``shell == integer.shell / integer.denominator``).
    similarity_dimension : float or None
        Similarity dimension of the generator, the root of :math:`\\sum_i r_i^D = 1`.
    repairs : tuple of str
        Repairs made on input (reorientation, merged repeated or collinear vertices).
    pinches : ndarray of float64, shape (k, 2)
        Points where the boundary touches itself (a vertex shared by two rings of the OGC
        normal form: the shell and a hole, or two holes), sorted. Empty for a simple polygon.
    """

    name: str
    shell: np.ndarray
    holes: tuple[np.ndarray, ...] = ()
    integer: IntegerForm | None = None
    similarity_dimension: float | None = None
    repairs: tuple[str, ...] = field(default=())
    pinches: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))

    @property
    def rings(self) -> tuple[np.ndarray, ...]:
        """Shell then holes, each an open ring of shape (n_i, 2)."""
        return (self.shell, *self.holes)

    @property
    def segments(self) -> np.ndarray:
        """All boundary segments, shape (m, 2, 2): ``segments[k] = (start, end)``, interior on the left."""
        return np.concatenate([np.stack([r, np.roll(r, -1, axis=0)], axis=1) for r in self.rings])

    @property
    def n_vertices(self) -> int:
        return int(sum(len(r) for r in self.rings))

    @property
    def area(self) -> float:
        """Shoelace area (holes, being clockwise, subtract themselves)."""
        s = 0.0
        for r in self.rings:
            x, y = r[:, 0], r[:, 1]
            s += 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
        return s

    @property
    def perimeter(self) -> float:
        seg = self.segments
        return float(np.hypot(*(seg[:, 1] - seg[:, 0]).T).sum())

    @cached_property
    def wedge_prev(self) -> tuple[np.ndarray, ...]:
        """Per ring, the previous vertex of each vertex's interior wedge: the ring's own
        previous vertex, except at pinches (see :func:`meshes.weakly_simple.wedge_predecessors`)."""
        from meshes.weakly_simple import wedge_predecessors

        return tuple(wedge_predecessors(self.rings, self.pinches))

    def _turns(self) -> list[np.ndarray]:
        # Cross product of incoming and outgoing edge of each vertex's interior wedge: > 0 is
        # a left turn, i.e. convex for the interior-on-the-left orientation of every ring.
        out = []
        for r, prev in zip(self.rings, self.wedge_prev):
            a = r - prev
            b = np.roll(r, -1, axis=0) - r
            out.append(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
        return out

    @property
    def reflex_vertices(self) -> np.ndarray:
        """Vertices with interior angle > pi (the valleys of the pile), shape (k, 2).

        At a pinch each ring's vertex there stands for one interior wedge, classified by that
        wedge's angle (so a pinch point can be listed once per wedge)."""
        pts = [r[t < 0] for r, t in zip(self.rings, self._turns())]
        return np.concatenate(pts) if pts else np.empty((0, 2))

    @property
    def convex_vertices(self) -> np.ndarray:
        """Vertices with interior angle < pi, shape (k, 2)."""
        pts = [r[t > 0] for r, t in zip(self.rings, self._turns())]
        return np.concatenate(pts) if pts else np.empty((0, 2))

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the shell."""
        return (*self.shell.min(axis=0), *self.shell.max(axis=0))

    def to_shapely(self):
        """The base as a ``shapely.Polygon``."""
        import shapely

        return shapely.Polygon(self.shell, [h for h in self.holes])

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Strict interior test for points of shape (..., 2); boundary points are outside."""
        import shapely

        p = np.asarray(points, dtype=float)
        return shapely.contains_xy(self.to_shapely(), p[..., 0], p[..., 1])

    def box_counting_dimension(self, **kwargs):
        """Box-counting dimension of the perimeter (see :func:`meshes.dimension.box_counting_dimension`)."""
        from meshes.dimension import box_counting_dimension

        return box_counting_dimension(self, **kwargs)

    def __repr__(self) -> str:
        return f"Base({self.name!r}, vertices={self.n_vertices}, holes={len(self.holes)})"
