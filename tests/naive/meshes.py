"""Hand-built test bases: integer rings written out (or turtle-walked), independent of the spec parser.

``vicsek`` and ``minkowski`` are twins of ``meshes.vicsek`` and ``meshes.minkowski`` (the same
point sets; ``minkowski`` keeps its 4 * 8**level unit steps unmerged); the others are small
shapes chosen for the cases they exercise.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from meshes import Base, IntegerForm


def area(rings, denominator=1):
    """Twin of ``Base.area`` for integer rings: the shoelace sum in Python integers, exact, as a
    ``Fraction`` of ``denominator**2`` (shell counter-clockwise, holes clockwise subtract)."""
    s = 0
    for r in rings:
        x, y = [int(v) for v in r[:, 0]], [int(v) for v in r[:, 1]]
        n = len(x)
        s += sum(x[k] * y[(k + 1) % n] - x[(k + 1) % n] * y[k] for k in range(n))
    return Fraction(s, 2 * int(denominator) ** 2)


def integer_base(name, shell, denominator, holes=()):
    """A ``meshes.Base`` from integer rings (shell CCW, holes CW), with its exact integer form."""
    shell = np.asarray(shell, dtype=np.int64)
    holes = tuple(np.asarray(h, dtype=np.int64) for h in holes)
    return Base(
        name,
        shell / denominator,
        tuple(h / denominator for h in holes),
        integer=IntegerForm(shell, holes, denominator),
    )


def square():
    return integer_base("square-test", [[0, 0], [1, 0], [1, 1], [0, 1]], 1)


def rect(w, h):
    """Rectangle with integer sides ``w >= h``, normalised so the longer side is 1."""
    return integer_base(f"rect-test:{w}:{h}", [[0, 0], [w, 0], [w, h], [0, h]], max(w, h))


def lshape():
    """The unit square minus its upper-right quarter (reflex vertex at (1/2, 1/2))."""
    return integer_base("lshape-test", [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], 2)


def annulus():
    """[0, 5]^2 minus [2, 3]^2, scaled by 1/5."""
    return integer_base("annulus-test", [[0, 0], [5, 0], [5, 5], [0, 5]], 5, holes=[[[2, 2], [2, 3], [3, 3], [3, 2]]])


def square_with_hole():
    """[0, 4]^2 minus [1, 2]^2, scaled by 1/4 (the hole clockwise)."""
    return integer_base("holed-test", [[0, 0], [4, 0], [4, 4], [0, 4]], 4, holes=[[[1, 1], [1, 2], [2, 2], [2, 1]]])


def diamond():
    """A slanted quadrilateral: every edge crosses rows at non-grid x."""
    return integer_base("diamond-test", [[3, 0], [7, 2], [4, 7], [0, 3]], 7)


def triangle():
    return integer_base("triangle-test", [[0, 0], [13, 4], [5, 13]], 13)


def dumbbell():
    """Two squares joined by a corridor 1/20 wide at y in (3/20, 4/20)."""
    shell = [[0, 0], [8, 0], [8, 3], [12, 3], [12, 0], [20, 0], [20, 8], [12, 8], [12, 4], [8, 4], [8, 8], [0, 8]]
    return integer_base("dumbbell-test", shell, 20)


def spike():
    """A square with an arm 1/40 wide along y in (8/40, 9/40) reaching x = 1."""
    shell = [[0, 0], [20, 0], [20, 8], [40, 8], [40, 9], [20, 9], [20, 20], [0, 20]]
    return integer_base("spike-test", shell, 40)


def regular_polygon(n):
    """Regular n-gon inscribed in the circle of centre (1/2, 1/2) and radius 1/2 (float only)."""
    t = 2 * np.pi * np.arange(n) / n
    return Base(f"ngon-test:{n}", 0.5 + 0.5 * np.column_stack([np.cos(t), np.sin(t)]))


def bow():
    """[0, 4]^2 minus two unit squares touching at the corner (2, 2): a pinch where four edges
    meet, with two convex 90-degree interior wedges (NW and SE), scaled by 1/4.

    Built by ``meshes.make_base``, which computes the pinch (a plain ``Base`` would lack it).
    """
    import meshes

    return meshes.make_base(np.array([[0, 0], [4, 0], [4, 4], [0, 4]]),
                            [np.array([[1, 1], [2, 1], [2, 2], [1, 2]]), np.array([[2, 2], [3, 2], [3, 3], [2, 3]])],
                            name="bow")


def vicsek(level):
    """The Vicsek cross (centre + 4 arms of the plus) on the integer 3**level lattice, by a
    union of unit boxes; the ring read back from shapely with collinear vertices removed."""
    import shapely

    cells = [(0, 0)]
    for _ in range(level):
        cells = [(3 * x + dx, 3 * y + dy) for x, y in cells for dx, dy in ((1, 1), (0, 1), (2, 1), (1, 0), (1, 2))]
    poly = shapely.union_all([shapely.box(x, y, x + 1, y + 1) for x, y in cells])
    poly = shapely.geometry.polygon.orient(shapely.simplify(poly, 0), 1.0)
    shell = np.rint(np.array(poly.exterior.coords[:-1]))
    return integer_base(f"vicsek-test:{level}", shell, 3**level)


def minkowski(level):
    """The Minkowski sausage island: each side of the unit square replaced ``level`` times by
    the 8-piece generator (right, down, right, up, up, right, down, right) of step 1/4, as
    4 * 8**level unit steps (collinear steps not merged)."""
    gen = [0, -1, 0, 1, 1, 0, -1, 0]  # turns relative to the side direction, in quarter turns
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
    return integer_base(f"minkowski-test:{level}", pts, int(pts.max()))


def embedded_segments(base, polylines, vertex_snap=1e-10, merge=1e-10):
    """Twin of ``meshes.embed.embedded_segments``, one shapely call per line and per segment
    (its first version; ``vertex_snap`` was ``merge`` there)."""
    import shapely
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    lines = [np.array(c, dtype=float) for c in polylines]
    verts = np.vstack(base.rings)
    for c in lines:
        d, i = cKDTree(verts).query(c, distance_upper_bound=vertex_snap)
        c[np.isfinite(d)] = verts[i[np.isfinite(d)]]
    geoms = [shapely.LineString(c) for c in lines]
    poly = base.to_shapely()
    for k, line in enumerate(geoms):
        if not poly.covers(line):
            raise ValueError(f"embedded line {k} leaves the base")
        if line.intersection(poly.boundary).length > 0:
            raise ValueError(f"embedded line {k} runs along the boundary")
    segs = []
    for part in shapely.get_parts(shapely.unary_union(geoms)):
        xy = np.asarray(part.coords)
        segs += [(a, b) for a, b in zip(xy[:-1], xy[1:]) if (a != b).any()]
    vpts = shapely.points(verts)
    out = []
    for a, b in segs:
        on = (shapely.distance(shapely.LineString([a, b]), vpts) == 0.0) & (verts != a).any(axis=1) & (verts != b).any(axis=1)
        chain = [a, *sorted(list(verts[on]), key=lambda v: float((v - a) @ (b - a))), b]
        out += [sorted([tuple(u), tuple(w)]) for u, w in zip(chain[:-1], chain[1:])]
    pts = np.array(out, dtype=float).reshape(-1, 2)
    given = np.vstack([verts, *lines])
    tree = cKDTree(pts)
    n, label = connected_components(tree.sparse_distance_matrix(tree, merge), directed=False)
    rep = np.full((n, 2), np.nan)
    d, i = cKDTree(given).query(pts, distance_upper_bound=merge)
    rep[label[np.isfinite(d)]] = given[i[np.isfinite(d)]]
    free = np.isnan(rep[:, 0])
    rep[free] = pts[np.unique(label, return_index=True)[1][free]]
    q = rep[label].reshape(-1, 2, 2)
    q = q[(q[:, 0] != q[:, 1]).any(axis=1)]
    q = np.array([sorted([tuple(u), tuple(w)]) for u, w in q]).reshape(-1, 2, 2)
    return np.unique(q.reshape(-1, 4), axis=0).reshape(-1, 2, 2)


def snap_to_segments(p, segments, snap=1e-13):
    """Twin of ``meshes.embed.snap_to_segments`` without the mesh's classification (its first
    version): every point (shape (n, 2)) within ``snap`` of a segment, projected onto it,
    segment by segment."""
    p = np.array(p, dtype=float)
    for a, b in segments:
        d = b - a
        t = np.clip((p - a) @ d / (d @ d), 0.0, 1.0)
        proj = a + t[:, None] * d
        if d[0] == 0.0:
            proj[:, 0] = a[0]
        if d[1] == 0.0:
            proj[:, 1] = a[1]
        for end in (a, b):
            proj[np.hypot(*(p - end).T) <= snap] = end
        ok = np.hypot(*(p - proj).T) <= snap
        p[ok] = proj[ok]
    return p
