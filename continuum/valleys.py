"""Valleys of the critical-slope pile: the reflex corners of the base and their wedges.

At a reflex corner :math:`v` (interior angle above :math:`\\pi`) the pile's height falls
to 0 from all the directions of a wedge: for ``l2`` the points whose nearest boundary point
is :math:`v` itself form the wedge between the inward normals of the two sides at
:math:`v`, and there :math:`h = k\\,|x - v|` is a cone whose contour lines wrap around the
corner. For ``l1`` the nearest point on a side is reached along the coordinate axis closest
to the side's normal, so the wedge is bounded by those axis directions (the whole quadrant
at an axis-aligned corner; it shrinks to a ray when both sides round to the same axis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshes.base import Base
from meshes.errors import InputError
from meshes.weakly_simple import wedge_predecessors

__all__ = ["Valley", "valleys"]


@dataclass(frozen=True, eq=False)
class Valley:
    """One reflex corner.

    Attributes
    ----------
    point : ndarray, shape (2,)
    vertex : int
        Index of the corner among the base's vertices (shell then holes), i.e. the start of
        segment ``vertex`` of ``base.segments``.
    wedge : ndarray, shape (2, 2)
        Unit directions bounding the wedge, counter-clockwise from ``wedge[0]`` to ``wedge[1]``.
    opening : float
        Angle of the wedge (radians); for ``l2`` the interior angle minus pi.
    bisector : ndarray, shape (2,)
        Unit direction into the base halving the wedge (the axis of the valley).
    """

    point: np.ndarray
    vertex: int
    wedge: np.ndarray
    opening: float
    bisector: np.ndarray


def _turns(base: Base) -> list[np.ndarray]:
    # Exact on the integer form where there is one (int64 cross products), else in floats.
    # Each vertex's corner is that of its interior wedge: at a pinch the in-coming side may
    # belong to another ring (meshes.weakly_simple.wedge_predecessors).
    if base.integer is not None:
        rings = base.integer.rings
        prevs = wedge_predecessors(rings, base.integer.pinches)
    else:
        rings, prevs = base.rings, base.wedge_prev
    out = []
    for r, prev in zip(rings, prevs):
        a = r - prev
        b = np.roll(r, -1, axis=0) - r
        out.append(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    return out


def _axis_round(n: np.ndarray) -> np.ndarray:
    # The coordinate axis nearest to n (ties go to x): the direction along which the l1
    # distance to a side with inward normal n is attained.
    return np.array([np.sign(n[0]), 0.0]) if abs(n[0]) >= abs(n[1]) else np.array([0.0, np.sign(n[1])])


def valleys(base: Base, norm: str = "l2") -> list[Valley]:
    """The reflex corners of ``base`` (shell and holes) with their wedges of steepest descent.

    A vertex is reflex when the boundary turns clockwise there (cross product of the
    incoming and outgoing side < 0, interior on the left), computed exactly on
    ``base.integer`` when present. At a pinch the incoming side is that of the vertex's
    interior wedge (:attr:`meshes.Base.wedge_prev`).

    Parameters
    ----------
    base : meshes.Base
    norm : {"l2", "l1"}

    Returns
    -------
    list of Valley
        In vertex order.
    """
    if not isinstance(base, Base):
        raise InputError(f"expected a meshes.Base, got {type(base).__name__}")
    if norm not in ("l2", "l1"):
        raise InputError(f"valleys: norm must be 'l2' or 'l1', got {norm!r}")
    out = []
    offset = 0
    for ring, prev, turn in zip(base.rings, base.wedge_prev, _turns(base)):
        n = len(ring)
        for i in np.flatnonzero(turn < 0):
            a = ring[i] - prev[i]
            b = ring[(i + 1) % n] - ring[i]
            n_in = np.array([-a[1], a[0]]) / np.hypot(*a)
            n_out = np.array([-b[1], b[0]]) / np.hypot(*b)
            # The boundary turns clockwise, so the inward normals turn clockwise too: the
            # wedge runs counter-clockwise from n_out to n_in.
            w0, w1 = (n_out, n_in) if norm == "l2" else (_axis_round(n_out), _axis_round(n_in))
            opening = float(np.arctan2(w0[0] * w1[1] - w0[1] * w1[0], w0 @ w1))
            opening = max(opening, 0.0)
            mid = w0 + w1
            if np.hypot(*mid) == 0.0:  # pragma: no cover - opening pi needs a zero-angle spike
                mid = np.array([-w0[1], w0[0]])
            out.append(Valley(ring[i].copy(), offset + int(i), np.array([w0, w1]), opening, mid / np.hypot(*mid)))
        offset += n
    return out
