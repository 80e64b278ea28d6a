"""Obviously-correct slow twins of the exact references, and hand-built test bases.

The bases here are built directly with ``meshes.Base`` (integer turtle for the fractal
one) so the exact-reference tests do not depend on the spec parser.
"""

from __future__ import annotations

import math

import numpy as np

from meshes import Base, IntegerForm


def seg_dist(p, a, b, norm):
    """Distance from point p to segment [a, b], minimising over a fine parameter set plus
    the analytic candidates written out long-hand (no shared code with the kernels)."""
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))
    u = b - a
    if norm == "l2":
        L2 = float(u @ u)
        t = 0.0 if L2 == 0 else min(1.0, max(0.0, float((p - a) @ u) / L2))
        return math.dist(p, a + t * u)
    # l1 and linf: the norm of a + t u - p is convex piecewise linear in t, so its minimum is
    # at a breakpoint; enumerate every t where a component vanishes or two components have
    # equal magnitude, and the endpoints.
    w = a - p
    cands = [0.0, 1.0]
    for i in range(2):
        if u[i] != 0:
            cands.append(-w[i] / u[i])
    for sgn in (1.0, -1.0):
        den = u[0] - sgn * u[1]
        if den != 0:
            cands.append((sgn * w[1] - w[0]) / den)
    ord_ = 1 if norm == "l1" else np.inf
    return min(float(np.linalg.norm(w + t * u, ord=ord_)) for t in cands if 0.0 <= t <= 1.0)


def distance(base: Base, points, norm="l2"):
    """Minimum over every segment of ``seg_dist``, point by point."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    segs = base.segments
    return np.array([min(seg_dist(p, s[0], s[1], norm) for s in segs) for p in pts])


def _from_int(name, shell, den, holes=()):
    shell = np.asarray(shell, dtype=np.int64)
    holes = tuple(np.asarray(h, dtype=np.int64) for h in holes)
    return Base(
        name,
        shell / den,
        tuple(h / den for h in holes),
        integer=IntegerForm(shell, holes, den),
    )


def square():
    return _from_int("square", [[0, 0], [1, 0], [1, 1], [0, 1]], 1)


def rect(w, h):
    """Rectangle with integer sides ``w >= h``, normalised so the longer side is 1."""
    return _from_int(f"rect:{w}:{h}", [[0, 0], [w, 0], [w, h], [0, h]], max(w, h))


def lshape():
    """The unit square minus its upper-right quarter (reflex vertex at (1/2, 1/2))."""
    return _from_int("lshape", [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], 2)


def regular_polygon(n):
    """Regular n-gon inscribed in the circle of centre (1/2, 1/2) and radius 1/2 (float only)."""
    t = 2 * np.pi * np.arange(n) / n
    return Base(f"ngon:{n}", 0.5 + 0.5 * np.column_stack([np.cos(t), np.sin(t)]))


def square_with_hole():
    """[0, 4]^2 minus [1, 2]^2, scaled by 1/4 (the hole clockwise)."""
    return _from_int("holed", [[0, 0], [4, 0], [4, 4], [0, 4]], 4, holes=[[[1, 1], [1, 2], [2, 2], [2, 1]]])


def minkowski(level):
    """The Minkowski sausage island: each side of the unit square replaced ``level`` times by
    the 8-piece generator (right, up, right, down, down, right, up, right) of step 1/4."""
    gen = [0, 1, 0, -1, -1, 0, 1, 0]  # turns relative to the side direction, in quarter turns
    dirs = [0]
    for _ in range(level):
        dirs = [d + g for d in dirs for g in gen]
    step = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    pts = [(0, 0)]
    for side in range(4):
        for d in dirs:
            dx, dy = step[(d + side) % 4]
            x, y = pts[-1]
            pts.append((x + dx, y + dy))
    pts = np.array(pts[:-1], dtype=np.int64)
    pts -= pts.min(axis=0)
    return _from_int(f"minkowski:{level}", pts, int(pts.max()))


def bow():
    """[0, 4]^2 minus two unit squares touching at the corner (2, 2): a pinch where four edges
    meet, with two convex 90-degree interior wedges (NW and SE), scaled by 1/4."""
    import meshes

    return meshes.make_base(np.array([[0, 0], [4, 0], [4, 4], [0, 4]]),
                            [np.array([[1, 1], [2, 1], [2, 2], [1, 2]]), np.array([[2, 2], [3, 2], [3, 3], [2, 3]])],
                            name="bow")


def koch_quadratic(level):
    """The paper's base family with its pinches (built by meshes; its area is checked there
    against the raw self-touching ring)."""
    import meshes

    return meshes.parse_base(f"koch-quadratic:{level}")
