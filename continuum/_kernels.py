"""Numba kernels of the exact references: point-segment distances and the bucket grid.

Arrays and scalars in, no validation (the public wrappers in ``exact_distance.py`` do that).
Segments are rows ``(ax, ay, bx, by)``. Norm codes: 0 = l2, 1 = l1, 2 = linf.
"""

import numba
import numpy as np

from meshes._jit import njit

NORM_CODES = {"l2": 0, "l1": 1, "linf": 2}


@njit(inline="always")
def seg_dist2_l2(px, py, ax, ay, bx, by):
    # Squared l2 distance to the projection clamped to the segment (the search compares
    # squares and takes one square root at the end). min/max instead of branches on the
    # three cases: scattered points then cost no mispredicted branches.
    ux = bx - ax
    uy = by - ay
    len2 = ux * ux + uy * uy
    wx = px - ax
    wy = py - ay
    t = (wx * ux + wy * uy) / len2 if len2 > 0.0 else 0.0
    t = min(max(t, 0.0), 1.0)
    dx = wx - t * ux
    dy = wy - t * uy
    return dx * dx + dy * dy


@njit(inline="always")
def seg_key(norm, px, py, ax, ay, bx, by):
    """What the search minimises: the squared distance for l2, the distance otherwise."""
    if norm == 0:
        return seg_dist2_l2(px, py, ax, ay, bx, by)
    if norm == 1:
        return seg_dist_l1(px, py, ax, ay, bx, by)
    return seg_dist_linf(px, py, ax, ay, bx, by)


@njit(inline="always")
def seg_dist_l1(px, py, ax, ay, bx, by):
    # |x(t)-px| + |y(t)-py| is convex and piecewise linear in t; its breakpoints are the
    # crossings of the horizontal and vertical lines through p, so the minimum is there or
    # at an endpoint.
    best = min(abs(ax - px) + abs(ay - py), abs(bx - px) + abs(by - py))
    if (ay - py) * (by - py) <= 0.0 and ay != by:
        t = (py - ay) / (by - ay)
        best = min(best, abs(ax + t * (bx - ax) - px))
    if (ax - px) * (bx - px) <= 0.0 and ax != bx:
        t = (px - ax) / (bx - ax)
        best = min(best, abs(ay + t * (by - ay) - py))
    return best


@njit(inline="always")
def seg_dist_linf(px, py, ax, ay, bx, by):
    # max(|wx + t ux|, |wy + t uy|) is convex and piecewise linear in t; it can only bend
    # where the two components have equal magnitude (the diagonals through p). The crossings
    # are computed unconditionally and dropped (inf) off the segment: a select, not a branch
    # that scattered points mispredict (measured faster on them, a little slower on a grid).
    wx = ax - px
    wy = ay - py
    ux = bx - ax
    uy = by - ay
    best = min(max(abs(wx), abs(wy)), max(abs(wx + ux), abs(wy + uy)))
    den = ux - uy
    t = (wy - wx) / den
    v = max(abs(wx + t * ux), abs(wy + t * uy))
    best = min(best, v if (den != 0.0) & (0.0 < t) & (t < 1.0) else np.inf)
    den = ux + uy
    t = -(wx + wy) / den
    v = max(abs(wx + t * ux), abs(wy + t * uy))
    return min(best, v if (den != 0.0) & (0.0 < t) & (t < 1.0) else np.inf)


@njit
def seg_dist(norm, px, py, ax, ay, bx, by):
    """The distance itself: :func:`seg_key`, square-rooted for l2 (one dispatch on the norm)."""
    key = seg_key(norm, px, py, ax, ay, bx, by)
    return np.sqrt(key) if norm == 0 else key


@njit
def _seg_hits_box(ax, ay, bx, by, x0, y0, x1, y1):
    # Separating-axis test of a segment against an axis-aligned box: the bounding boxes
    # overlap (checked by the caller) and the box's corners are not all on one side of
    # the segment's line.
    ux = bx - ax
    uy = by - ay
    s1 = ux * (y0 - ay) - uy * (x0 - ax)
    s2 = ux * (y0 - ay) - uy * (x1 - ax)
    s3 = ux * (y1 - ay) - uy * (x0 - ax)
    s4 = ux * (y1 - ay) - uy * (x1 - ax)
    if s1 > 0.0 and s2 > 0.0 and s3 > 0.0 and s4 > 0.0:
        return False
    if s1 < 0.0 and s2 < 0.0 and s3 < 0.0 and s4 < 0.0:
        return False
    return True


@njit
def _cell_range(lo, hi, origin, cell, n, pad):
    i0 = int(np.floor((lo - pad - origin) / cell))
    i1 = int(np.floor((hi + pad - origin) / cell))
    return max(i0, 0), min(i1, n - 1)


@njit
def bucket_segments(segs, x0, y0, cell, nx, ny, pad):
    """CSR lists of the segments touching each cell (cells padded by ``pad``)."""
    m = segs.shape[0]
    counts = np.zeros(nx * ny + 1, dtype=np.int64)
    for pass_ in range(2):
        if pass_ == 1:
            for k in range(nx * ny):
                counts[k + 1] += counts[k]
            items = np.empty(counts[nx * ny], dtype=np.int64)
            fill = counts[:-1].copy()
        for s in range(m):
            ax, ay, bx, by = segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3]
            i0, i1 = _cell_range(min(ax, bx), max(ax, bx), x0, cell, nx, pad)
            j0, j1 = _cell_range(min(ay, by), max(ay, by), y0, cell, ny, pad)
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    cx0 = x0 + i * cell - pad
                    cy0 = y0 + j * cell - pad
                    if _seg_hits_box(ax, ay, bx, by, cx0, cy0, cx0 + cell + 2 * pad, cy0 + cell + 2 * pad):
                        k = i * ny + j
                        if pass_ == 0:
                            counts[k + 1] += 1
                        else:
                            items[fill[k]] = s
                            fill[k] += 1
    return counts, items


@njit
def _scan_cell(norm, px, py, segs, start, items, k, best, arg):
    for q in range(start[k], start[k + 1]):
        s = items[q]
        d = seg_key(norm, px, py, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
        if d < best or (d == best and s < arg):
            best = d
            arg = s
    return best, arg


@njit
def _ring_search(norm, px, py, segs, x0, y0, cell, nx, ny, start, items, skip):
    """Key and index of the segment nearest to (px, py), searching rings of cells outward.

    After the rings ``0..r`` around the point's cell, every segment not yet seen lies outside
    that block of cells, hence at l-infinity distance (a lower bound of all three norms) at
    least the point's distance to the block's border; the search stops once the best
    distance found is within that bound. For l2 squared distances are compared. ``skip[cell]``
    is the chessboard distance to the nearest non-empty cell, so the empty rings in between
    are not visited.
    """
    ci = int(np.floor((px - x0) / cell))
    cj = int(np.floor((py - y0) / cell))
    inside = 0 <= ci < nx and 0 <= cj < ny
    if inside:
        r = skip[ci * ny + cj]
    else:
        r = max(max(-ci, ci - (nx - 1)), max(-cj, cj - (ny - 1)))
    best = np.inf
    a = -1
    while True:
        if r == 0:
            best, a = _scan_cell(norm, px, py, segs, start, items, ci * ny + cj, best, a)
        else:
            for jj in (cj - r, cj + r):
                if 0 <= jj < ny:
                    for ii in range(max(ci - r, 0), min(ci + r, nx - 1) + 1):
                        best, a = _scan_cell(norm, px, py, segs, start, items, ii * ny + jj, best, a)
            for ii in (ci - r, ci + r):
                if 0 <= ii < nx:
                    for jj in range(max(cj - r + 1, 0), min(cj + r - 1, ny - 1) + 1):
                        best, a = _scan_cell(norm, px, py, segs, start, items, ii * ny + jj, best, a)
        lb = min(
            min(px - (x0 + (ci - r) * cell), x0 + (ci + r + 1) * cell - px),
            min(py - (y0 + (cj - r) * cell), y0 + (cj + r + 1) * cell - py),
        )
        if best <= (lb * lb if norm == 0 else lb):
            break
        if ci - r <= 0 and ci + r >= nx - 1 and cj - r <= 0 and cj + r >= ny - 1:
            break
        r += 1
    return best, a


@njit
def _nearest(norm, px, py, segs, x0, y0, cell, nx, ny, start, items, skip, far):
    # Points farther than ``far`` from the bucket grid's origin would overflow its integer
    # cell index and gain nothing from it: brute force for those.
    if abs(px - x0) > far or abs(py - y0) > far:
        best = np.inf
        a = -1
        for s in range(segs.shape[0]):
            d = seg_key(norm, px, py, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
            if d < best:
                best = d
                a = s
        return best, a
    return _ring_search(norm, px, py, segs, x0, y0, cell, nx, ny, start, items, skip)


@njit(parallel=True)
def query(norm, pts, segs, x0, y0, cell, nx, ny, start, items, skip, far, out, arg):
    """Distance from each point to the nearest segment by the ring search of ``_ring_search``."""
    for p in numba.prange(pts.shape[0]):
        best, a = _nearest(norm, pts[p, 0], pts[p, 1], segs, x0, y0, cell, nx, ny, start, items, skip, far)
        out[p] = np.sqrt(best) if norm == 0 else best
        arg[p] = a


@njit
def _point_box(norm, px, py, x0, y0, x1, y1):
    # Distance from a point to a box: each component clamped separately, which is the
    # nearest box point in all three norms (each is monotone in |dx| and |dy|).
    dx = max(x0 - px, 0.0, px - x1)
    dy = max(y0 - py, 0.0, py - y1)
    if norm == 0:
        return np.sqrt(dx * dx + dy * dy)
    if norm == 1:
        return dx + dy
    return max(dx, dy)


@njit
def _box_seg_min(norm, ax, ay, bx, by, x0, y0, x1, y1):
    # Distance between a segment and a box: 0 if they meet; otherwise the minimum over
    # (segment, box edge) pairs of a convex function that is smooth (l2) or piecewise linear
    # (l1, linf) in the two parameters, attained where one parameter sits at an end: an
    # endpoint of the segment against the box, or a box corner against the segment.
    if max(ax, bx) >= x0 and min(ax, bx) <= x1 and max(ay, by) >= y0 and min(ay, by) <= y1:
        if _seg_hits_box(ax, ay, bx, by, x0, y0, x1, y1):
            return 0.0
    d = min(_point_box(norm, ax, ay, x0, y0, x1, y1), _point_box(norm, bx, by, x0, y0, x1, y1))
    d = min(d, seg_dist(norm, x0, y0, ax, ay, bx, by), seg_dist(norm, x1, y0, ax, ay, bx, by))
    return min(d, seg_dist(norm, x0, y1, ax, ay, bx, by), seg_dist(norm, x1, y1, ax, ay, bx, by))


@njit
def _box_seg_max(norm, ax, ay, bx, by, x0, y0, x1, y1):
    # The distance to a segment is convex in the point, so over a box it peaks at a corner.
    d = max(seg_dist(norm, x0, y0, ax, ay, bx, by), seg_dist(norm, x1, y0, ax, ay, bx, by))
    return max(d, seg_dist(norm, x0, y1, ax, ay, bx, by), seg_dist(norm, x1, y1, ax, ay, bx, by))


@njit(parallel=True)
def refine_lists(norm, segs, gx0, gy0, h, n, start, items, pad):
    r"""Candidate lists of the 2n x 2n grid of cells of side h / 2 from those of the n x n grid.

    A cell's list holds every segment that can be the nearest one somewhere in the cell: with
    :math:`U = \max_{x \in C} d(x, s^*)` for the listed segment :math:`s^*` nearest to the
    cell centre (a distance to one segment is convex in the point, so it peaks at a corner),
    every segment whose distance to the cell exceeds :math:`U` is beaten everywhere in it.
    A child cell's candidates are among its parent's (its :math:`U` is no larger, its
    distances no smaller), so each level filters the last; lists stay sorted by index (the
    lowest index wins ties). ``pad`` widens :math:`U` against rounding.
    Cells are numbered ``i * n + j``; cell g lists ``items[start[g]:start[g + 1]]`` (int32, so
    the grid of a million points' worth of cells stays in cache).
    """
    c = 0.5 * h
    if norm == 0:
        r = c * np.sqrt(0.5)  # centre to corner of the child cell
    elif norm == 1:
        r = c
    else:
        r = 0.5 * c
    m = 2 * n
    ccount = np.zeros(m * m, dtype=np.int64)
    buf = np.empty(4 * items.shape[0], dtype=np.int64)  # child k of parent P at 4 start[P] + k count[P]
    for pp in numba.prange(n * n):
        pi = pp // n
        pj = pp % n
        p0 = start[pp]
        pc = start[pp + 1] - p0
        key = np.empty(pc)
        for k in range(4):
            ci = 2 * pi + k // 2
            cj = 2 * pj + k % 2
            bx0 = gx0 + ci * c
            by0 = gy0 + cj * c
            bx1 = bx0 + c
            by1 = by0 + c
            mx = bx0 + 0.5 * c
            my = by0 + 0.5 * c
            best = np.inf
            sb = -1
            for q in range(pc):
                s = items[p0 + q]
                key[q] = seg_dist(norm, mx, my, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
                if key[q] < best:
                    best = key[q]
                    sb = s
            u = _box_seg_max(norm, segs[sb, 0], segs[sb, 1], segs[sb, 2], segs[sb, 3], bx0, by0, bx1, by1)
            u += pad
            o = 4 * p0 + k * pc
            nk = 0
            for q in range(pc):
                # The distance is 1-Lipschitz: key - r bounds it below over the cell, and the
                # exact box distance is only needed where that bound does not decide.
                if key[q] - r > u:
                    continue
                s = items[p0 + q]
                if key[q] > u and _box_seg_min(norm, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3],
                                                bx0, by0, bx1, by1) > u:
                    continue
                buf[o + nk] = s
                nk += 1
            ccount[ci * m + cj] = nk
    cstart = np.zeros(m * m + 1, dtype=np.int32)
    total = 0
    for g in range(m * m):
        cstart[g] = total
        total += ccount[g]
    cstart[m * m] = total
    citems = np.empty(total, dtype=np.int32)
    for pp in numba.prange(n * n):
        pi = pp // n
        pj = pp % n
        for k in range(4):
            g = (2 * pi + k // 2) * m + 2 * pj + k % 2
            o = 4 * start[pp] + k * (start[pp + 1] - start[pp])
            for q in range(ccount[g]):
                citems[cstart[g] + q] = buf[o + q]
    return cstart, citems


@njit(parallel=True)
def merge_lists(n, start, items, cstart, citems):
    """The lists of the n x n grid cut to the segments that at least one of each cell's four
    children lists (``cstart, citems``: the 2n x 2n grid that ``refine_lists`` made from them).

    Every point of a cell lies in one of its children, so the cut lists still hold every
    segment that can be nearest in the cell; a child's list is a sorted subset of its parent's.
    """
    m = 2 * n
    keep = np.zeros(items.shape[0], dtype=np.bool_)
    count = np.zeros(n * n, dtype=np.int64)
    for pp in numba.prange(n * n):
        for k in range(4):
            g = (2 * (pp // n) + k // 2) * m + 2 * (pp % n) + k % 2
            q = start[pp]
            for c in range(cstart[g], cstart[g + 1]):
                while items[q] != citems[c]:
                    q += 1
                keep[q] = True
        for q in range(start[pp], start[pp + 1]):
            count[pp] += keep[q]
    nstart = np.zeros(n * n + 1, dtype=np.int32)
    for g in range(n * n):
        nstart[g + 1] = nstart[g] + count[g]
    nitems = np.empty(nstart[n * n], dtype=np.int32)
    for pp in numba.prange(n * n):
        o = nstart[pp]
        for q in range(start[pp], start[pp + 1]):
            if keep[q]:
                nitems[o] = items[q]
                o += 1
    return nstart, nitems


@njit(parallel=True)
def query_lists(norm, pts, segs, x0, y0, cell, nx, ny, start, items, skip, far, gx0, gy0, h, n, lstart, litems,
                out, arg):
    """Like ``query``, but a point in a cell of the n x n grid of candidate lists (cells of
    side h from (gx0, gy0), see ``refine_lists``) only tests that cell's list.

    Points go by batches: first the list bounds of every point of the batch, then the first
    candidate of every list, then the rest of the lists. The loads of each pass are then
    independent of one another and their cache misses overlap (scattered points look the
    table up at random; one point at a time, a mispredicted end of a list discards the next
    point's loads). The candidates are compared in list order as in one loop, so the answer is
    the same. Measured against one point at a time, in CPU seconds: faster on scattered
    points by more than any other change, and on a grid too; the pass of first candidates
    took a few per cent more off scattered points (minkowski:3 l1 and linf), none off a grid.
    Sorting the points by cell first (a counting sort; the lists then stay in L1) measured
    slower in all but l1: the sort and the scattered reads and writes of points and results
    cost more than the locality gains.
    """
    batch = 32
    for b in numba.prange((pts.shape[0] + batch - 1) // batch):
        p0 = b * batch
        p1 = min(p0 + batch, pts.shape[0])
        lo = np.empty(batch, dtype=np.int64)
        hi = np.empty(batch, dtype=np.int64)
        bk = np.empty(batch)
        ba = np.empty(batch, dtype=np.int64)
        for p in range(p0, p1):
            gi = int(np.floor((pts[p, 0] - gx0) / h))
            gj = int(np.floor((pts[p, 1] - gy0) / h))
            if 0 <= gi < n and 0 <= gj < n:
                lo[p - p0] = lstart[gi * n + gj]
                hi[p - p0] = lstart[gi * n + gj + 1]
            else:
                lo[p - p0] = -1  # off the grid: the ring search
        for p in range(p0, p1):
            best = np.inf
            a = -1
            q = lo[p - p0]
            if q >= 0 and q < hi[p - p0]:
                s = litems[q]
                d = seg_key(norm, pts[p, 0], pts[p, 1], segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
                if d < best:
                    best = d
                    a = s
            bk[p - p0] = best
            ba[p - p0] = a
        for p in range(p0, p1):
            px = pts[p, 0]
            py = pts[p, 1]
            if lo[p - p0] >= 0:
                best = bk[p - p0]
                a = ba[p - p0]
                for q in range(lo[p - p0] + 1, hi[p - p0]):
                    s = litems[q]
                    d = seg_key(norm, px, py, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
                    if d < best:
                        best = d
                        a = s
            else:
                best, a = _nearest(norm, px, py, segs, x0, y0, cell, nx, ny, start, items, skip, far)
            out[p] = np.sqrt(best) if norm == 0 else best
            arg[p] = a


@njit(parallel=True)
def brute_force(norm, pts, segs, out, arg):
    """Every point against every segment (the reference of the bucket search, and small cases)."""
    for p in numba.prange(pts.shape[0]):
        best = np.inf
        a = -1
        for s in range(segs.shape[0]):
            d = seg_key(norm, pts[p, 0], pts[p, 1], segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
            if d < best:
                best = d
                a = s
        out[p] = np.sqrt(best) if norm == 0 else best
        arg[p] = a


@njit(inline="always")
def _crossing_piece(best, pu, pv, au, av, bu, bv):
    """``(distance, g_u, g_v)`` of the l1 candidate where the segment crosses the line ``v = pv``
    through p (the distance along u and its gradient in p) when it is below ``best``; else
    ``(inf, 0, 0)``, also when the segment does not cross that line or runs along it. One
    function for both lines of :func:`l1_piece` (called with x and y swapped), so their formulas
    cannot drift apart; the gradient is computed only for a winner, as the hot loop needs."""
    if (av - pv) * (bv - pv) <= 0.0 and av != bv:
        t = (pv - av) / (bv - av)
        us = au + t * (bu - au)
        v = abs(us - pu)
        if v < best:
            sg = np.sign(pu - us)
            return v, sg, -sg * (bu - au) / (bv - av)
    return np.inf, 0.0, 0.0


@njit
def l1_piece(pts, segs, arg, g, kind):
    """The affine piece of the l1 distance to segment ``arg[p]`` active at each point.

    ``d = g . p + c`` near p; ``kind`` says which candidate attains the minimum:
    0 the crossing of the horizontal or vertical line through p, 1 the start vertex, 2 the
    end vertex (the gradient of that candidate's closed form, see ``seg_dist_l1``).
    """
    for p in range(pts.shape[0]):
        px = pts[p, 0]
        py = pts[p, 1]
        s = arg[p]
        ax, ay, bx, by = segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3]
        best = abs(ax - px) + abs(ay - py)
        gx = np.sign(px - ax)
        gy = np.sign(py - ay)
        k = 1
        v = abs(bx - px) + abs(by - py)
        if v < best:
            best, gx, gy, k = v, np.sign(px - bx), np.sign(py - by), 2
        v, gu, gv = _crossing_piece(best, px, py, ax, ay, bx, by)  # the horizontal line through p
        if v < best:
            best, gx, gy, k = v, gu, gv, 0
        v, gu, gv = _crossing_piece(best, py, px, ay, ax, by, bx)  # the vertical one: x and y swapped
        if v < best:
            best, gx, gy, k = v, gv, gu, 0
        g[p, 0] = gx
        g[p, 1] = gy
        kind[p] = k
