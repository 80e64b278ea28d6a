"""The ridge types shared by the l2 and l1 constructions: a boundary feature, a ridge polyline,
and the turning angle of :math:`\\nabla d` across a ridge."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = ["Feature", "Ridge", "turning_angle"]


class Feature(NamedTuple):
    """A boundary feature: ``("segment", k)`` is ``base.segments[k]``; ``("vertex", k)`` is the
    start vertex of segment ``k`` (vertices numbered through shell then holes)."""

    kind: str
    index: int


@dataclass(frozen=True, eq=False)
class Ridge:
    """One ridge polyline, separating the regions whose nearest boundary features differ.

    Attributes
    ----------
    points : ndarray, shape (n, 2)
        Vertices of the polyline (parabolic arcs sampled).
    features : tuple of Feature
        The two boundary features whose distance fields meet along the ridge.
    distance : ndarray, shape (n,)
        Boundary distance at the points; the pile's height there is :math:`h = k\\,d`.
    angle : ndarray, shape (n,)
        Turning angle of :math:`\\nabla d` across the ridge (radians, in (0, pi]).
    norm : str
    """

    points: np.ndarray
    features: tuple[Feature, Feature]
    distance: np.ndarray
    angle: np.ndarray
    norm: str = "l2"

    @property
    def heights(self) -> np.ndarray:
        """Pile height along the ridge for slope k = 1 (i.e. ``distance``; scale by k)."""
        return self.distance

    def height(self, k: float = 1.0) -> np.ndarray:
        """Pile height :math:`h = k\\,d` along the ridge."""
        return k * self.distance

    @property
    def length(self) -> float:
        return float(np.hypot(*np.diff(self.points, axis=0).T).sum())


def turning_angle(u, v):
    """Angle between the rows of ``u`` and ``v`` (radians, in [0, pi]): the turn of the gradient."""
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    return np.arctan2(np.abs(cross), np.einsum("ij,ij->i", u, v))
