"""numba kernels of the finite-element routes: ndarrays and scalars in, no validation.

The public wrapper lives in ``continuum/hopf_lax.py``; the priority queue of the ordered pass
and of the correction in ``continuum/_queue_kernels.py``.
"""

import numpy as np

from continuum._bisect_kernels import csr_pointers
from continuum._queue_kernels import heap_pop, heap_push, sorted_finite
from meshes._jit import njit

#: Norm codes shared with the wrappers: the bound on the gradient is Euclidean (``l2``) or
#: ``max(|h_x|, |h_y|)`` (``l1``); the metric in which lengths are measured is its dual
#: (Euclidean, resp. the l1 length ``|dx| + |dy|``).
NORM_L2 = 0
NORM_L1 = 1


@njit
def edge_min(hj, hl, vx, vy, ex, ey, norm):
    r"""Hopf-Lax update of a node from one element: :math:`\min_{s \in [0,1]} (1-s) h_j + s h_l + \|v + s e\|`.

    ``v`` is node j minus node i, ``e`` node l minus node j; the length is Euclidean for
    ``NORM_L2`` and ``|x| + |y|`` for ``NORM_L1``. Convex in s, so the clamped stationary
    point (l2) or the best breakpoint (l1, piecewise linear) is the minimum. Lengths are
    ``sqrt(x*x + y*y)``, not ``hypot`` (its overflow guard costs here, and mesh coordinates
    are O(1)).
    """
    delta = hl - hj
    if norm == NORM_L2:
        e2 = ex * ex + ey * ey
        e_len = np.sqrt(e2)
        a = np.sqrt(vx * vx + vy * vy) + hj
        b = np.sqrt((vx + ex) ** 2 + (vy + ey) ** 2) + hl
        best = a if a < b else b
        if abs(delta) < e_len:
            # Foot of the perpendicular from node i at s_p, distance rho; the optimum leaves
            # the edge line at the angle whose cosine is -delta / |e| (Snell for a linear h).
            s_p = -(vx * ex + vy * ey) / e2
            rho = abs(vx * ey - vy * ex) / e_len
            s = s_p - delta * rho / (e_len * np.sqrt(e2 - delta * delta))
            if 0.0 < s < 1.0:
                c = hj + s * delta + np.sqrt((vx + s * ex) ** 2 + (vy + s * ey) ** 2)
                if c < best:
                    best = c
        return best
    best = hj + abs(vx) + abs(vy)
    c = hl + abs(vx + ex) + abs(vy + ey)
    if c < best:
        best = c
    if ex != 0.0:
        s = -vx / ex
        if 0.0 < s < 1.0:
            c = hj + s * delta + abs(vy + s * ey)
            if c < best:
                best = c
    if ey != 0.0:
        s = -vy / ey
        if 0.0 < s < 1.0:
            c = hj + s * delta + abs(vx + s * ex)
            if c < best:
                best = c
    return best


@njit(inline="always")
def _full_update(i, h, p, ptr, pair, norm):
    """The local solver at node i: the least update over its elements (never above ``h[i]``)."""
    new = h[i]
    xi = p[0, i]
    yi = p[1, i]
    for s in range(ptr[i], ptr[i + 1]):
        j = pair[s, 0]
        k = pair[s, 1]
        v = edge_min(h[j], h[k], p[0, j] - xi, p[1, j] - yi, p[0, k] - p[0, j], p[1, k] - p[1, j], norm)
        if v < new:
            new = v
    return new


@njit
def hopf_lax_sweeps(h, p, ptr, pair, order, fixed, norm, tol, max_sweeps):
    """Gauss-Seidel ``h_i <- min(h_i, min_T edge_min(...))`` over ``order``, forwards then backwards.

    ``h`` must start as a supersolution (e.g. the edge-graph distance); the update is
    monotone, so ``h`` decreases to the scheme's solution. Stops when no node drops by more
    than ``tol`` in a sweep. Returns ``(sweeps, last_drop)``.
    """
    n_order = order.shape[0]
    last = np.inf
    for sweep in range(max_sweeps):
        last = 0.0
        for q in range(n_order):
            i = order[q] if sweep % 2 == 0 else order[n_order - 1 - q]
            if fixed[i]:
                continue
            new = _full_update(i, h, p, ptr, pair, norm)
            if h[i] - new > last:
                last = h[i] - new
            h[i] = new
        if last <= tol:
            return sweep + 1, last
    return max_sweeps, last


@njit
def node_pair_csr(tri, n_nodes):
    """CSR node -> the other two nodes of each of its elements: ``ptr`` (n + 1,), ``pair`` (3 n_elements, 2).

    Slot s of node i (``ptr[i] <= s < ptr[i + 1]``, elements in increasing order) holds
    ``tri[(m + 1) % 3, e], tri[(m + 2) % 3, e]`` for the element e where i is local node m.
    The Hopf-Lax kernels need only these two nodes, so each slot is one contiguous pair
    instead of an (element, local) index into the three rows of ``tri`` (three cache lines
    per element). The pairs are int32 (node counts stay below 2**31): half the memory traffic,
    measured 5-15 % less CPU in the CSR, the pass and the correction (vicsek:3, both norms).
    """
    ne = tri.shape[1]
    ptr = csr_pointers(tri, n_nodes)
    fill = ptr[:-1].copy()
    pair = np.empty((3 * ne, 2), dtype=np.int32)
    for e in range(ne):
        t0, t1, t2 = tri[0, e], tri[1, e], tri[2, e]
        pair[fill[t0], 0] = t1
        pair[fill[t0], 1] = t2
        fill[t0] += 1
        pair[fill[t1], 0] = t2
        pair[fill[t1], 1] = t0
        fill[t1] += 1
        pair[fill[t2], 0] = t0
        pair[fill[t2], 1] = t1
        fill[t2] += 1
    return ptr, pair


@njit
def ordered_upper(h, p, ptr, pair, fixed, norm):
    """Fast-marching pass: accept nodes in increasing height, update from accepted nodes only.

    ``h`` comes in as the heights of direct sources (inf where there is none; fixed nodes are
    set to 0) and goes out as the heights of the pass. Each accepted height is the minimum of
    its source and of Hopf-Lax candidates whose other nodes were accepted before it, so it is
    at least the full update: the result is a supersolution of the scheme, an upper bound of
    its solution. Returns the acceptance order (nodes never reached are left at inf and not
    listed).
    """
    n = h.shape[0]
    state = np.zeros(n, dtype=np.int8)  # 0 far, 1 trial, 2 accepted
    cap = 2 * pair.shape[0] + n + 1
    hv = np.empty(cap)
    hi = np.empty(cap, dtype=np.int64)
    size = 0
    for i in range(n):
        if fixed[i]:
            h[i] = 0.0
    # The starting heights (boundary and sources) are merged in from a sorted list instead of
    # being pushed: the heap then holds only the front, not every node (vicsek:3 with its
    # corner sources: every node has a starting height).
    start = sorted_finite(h)
    n_start = start.shape[0]
    s0 = np.empty(n_start)
    for q in range(n_start):
        s0[q] = h[start[q]]
    nxt = 0
    order = np.empty(n, dtype=np.int64)
    n_acc = 0
    while size > 0 or nxt < n_start:
        if nxt < n_start and (size == 0 or s0[nxt] <= hv[0]):
            v, i = s0[nxt], start[nxt]
            nxt += 1
        else:
            v, i, size = heap_pop(hv, hi, size)
        if state[i] == 2 or v > h[i]:
            continue
        state[i] = 2
        order[n_acc] = i
        n_acc += 1
        xi = p[0, i]
        yi = p[1, i]
        for s in range(ptr[i], ptr[i + 1]):
            for q in range(2):
                a = pair[s, q]
                if state[a] == 2:
                    continue
                b = pair[s, 1 - q]  # the third node of the element
                xa = p[0, a]
                ya = p[1, a]
                if state[b] == 2:
                    c = edge_min(h[i], h[b], xi - xa, yi - ya, p[0, b] - xi, p[1, b] - yi, norm)
                elif norm == NORM_L2:
                    c = h[i] + np.sqrt((xi - xa) ** 2 + (yi - ya) ** 2)
                else:
                    c = h[i] + abs(xi - xa) + abs(yi - ya)
                if c < h[a]:
                    h[a] = c
                    state[a] = 1
                    size = heap_push(hv, hi, size, c, a)
    return order[:n_acc]


@njit
def _obtuse_at(i, p, ptr, pair, tol):
    """Whether some element of node i is obtuse at i by more than a drop of ``tol`` allows.

    With ``a``, ``b`` the edges from i, a Snell candidate lies at most
    ``-(a.b) |b - a| / |a x b|`` below the larger of the other two heights (see
    :func:`correct_descending`), so an angle that is right up to round-off (red-green
    refinement, Gmsh on axis-parallel bases) counts as right.
    """
    xi = p[0, i]
    yi = p[1, i]
    for s in range(ptr[i], ptr[i + 1]):
        j = pair[s, 0]
        k = pair[s, 1]
        ax, ay = p[0, j] - xi, p[1, j] - yi
        bx, by = p[0, k] - xi, p[1, k] - yi
        dot = ax * bx + ay * by
        if dot < 0.0 and -dot * np.sqrt((bx - ax) ** 2 + (by - ay) ** 2) > tol * abs(ax * by - ay * bx):
            return True
    return False


@njit
def correct_descending(h, p, ptr, pair, order, fixed, norm, tol):
    r"""Lower a supersolution ``h`` to the scheme's fixed point, re-checking only what changed.

    One Gauss-Seidel sweep over ``order``; every node that drops by more than ``tol`` goes on a
    heap (lowest first), and popping it re-evaluates its neighbours, which go on the heap in
    turn when they drop. Values only decrease, and a node's update can only change when a
    neighbour's value does, so an empty heap means no node drops by more than ``tol``.
    Returns the number of node updates evaluated after the first sweep.

    For l2 the sweep skips nodes with no obtuse angle: there the ordered pass is already the
    full update (``order`` must be the pass's). An element (i, a, b) with a non-obtuse angle
    at i gives i either a vertex candidate, h_a + |x_i - x_a| (taken by the pass if a came
    first, at least h_b >= h_i otherwise), or a Snell candidate, whose unit gradient g points
    from the edge point y = (1-s) x_a + s x_b to x_i, so that
    :math:`h_i - h_a = g \cdot (x_i - x_a) = [(1-s)|x_i - x_a|^2 + s (x_i - x_a) \cdot (x_i - x_b)] / |x_i - y| \ge 0`
    and likewise for b: the candidate is at least max(h_a, h_b), so it cannot lower h_i
    below a node accepted after i. (If a neighbour drops, the heap re-evaluates i anyway.)
    An angle a hair above 90 degrees, :math:`a \cdot b < 0` with the edges
    :math:`a = x_a - x_i`, :math:`b = x_b - x_i`, lowers that bound by at most
    :math:`|a \cdot b| / |x_i - y| \le |a \cdot b|\,|b - a| / |a \times b|` (the height of the
    triangle at i), so it is skipped too while that is at most ``tol``.
    """
    n = h.shape[0]
    cap = 2 * pair.shape[0] + n + 1
    hv = np.empty(cap)
    hi = np.empty(cap, dtype=np.int64)
    size = 0
    for q in range(order.shape[0]):
        i = order[q]
        if fixed[i] or (norm == NORM_L2 and not _obtuse_at(i, p, ptr, pair, tol)):
            continue
        new = _full_update(i, h, p, ptr, pair, norm)
        if h[i] - new > tol:
            h[i] = new
            size = heap_push(hv, hi, size, new, i)
    work = 0
    while size > 0:
        v, i, size = heap_pop(hv, hi, size)
        if v > h[i]:
            continue
        for s in range(ptr[i], ptr[i + 1]):
            for q in range(2):
                a = pair[s, q]
                if fixed[a]:
                    continue
                work += 1
                new = _full_update(a, h, p, ptr, pair, norm)
                if h[a] - new > tol:
                    h[a] = new
                    if size >= cap:  # pragma: no cover - each push follows a drop > tol
                        return -1
                    size = heap_push(hv, hi, size, new, a)
    return work


@njit
def nearest_distance(pts, src, norm):
    """Distance (Euclidean, or l1 for ``NORM_L1``) from each of ``pts`` (2, n) to the nearest of ``src`` (m, 2).

    The sources are binned on a square grid of about one per cell; each point searches the
    rings of cells around its own until the next ring is no nearer than the best found: a
    cell k rings away is at least (k - 1) cells away in both norms. A few cells per point,
    where a k-d tree query cost 0.2 us.
    """
    m = src.shape[0]
    n = pts.shape[1]
    out = np.full(n, np.inf)
    if m == 0:
        return out
    x0, y0 = src[:, 0].min(), src[:, 1].min()
    span = max(src[:, 0].max() - x0, src[:, 1].max() - y0)
    g = max(1, int(np.sqrt(m)))
    cell = span / g if span > 0 else 1.0
    # Counting sort of the sources into cells.
    cx = np.minimum((((src[:, 0] - x0) / cell).astype(np.int64)), g - 1)
    cy = np.minimum((((src[:, 1] - y0) / cell).astype(np.int64)), g - 1)
    key = cx * g + cy
    start = np.zeros(g * g + 1, dtype=np.int64)
    for s in range(m):
        start[key[s] + 1] += 1
    for c in range(g * g):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    sx = np.empty(m)
    sy = np.empty(m)
    for s in range(m):
        sx[fill[key[s]]] = src[s, 0]
        sy[fill[key[s]]] = src[s, 1]
        fill[key[s]] += 1
    for i in range(n):
        px, py = pts[0, i], pts[1, i]
        # The cell of the point, clamped onto the grid: a point off it lies beyond its clamped
        # cell, so the ring bound below still holds, and the rings end with the grid.
        ix = min(max(int(np.floor((px - x0) / cell)), 0), g - 1)
        iy = min(max(int(np.floor((py - y0) / cell)), 0), g - 1)
        best = np.inf
        r = 0
        while True:
            for a in range(ix - r, ix + r + 1):
                if a < 0 or a >= g:
                    continue
                step = 1 if (a == ix - r or a == ix + r) else 2 * r
                for b in range(iy - r, iy + r + 1, max(step, 1)):
                    if b < 0 or b >= g:
                        continue
                    c = a * g + b
                    for s in range(start[c], start[c + 1]):
                        dx = px - sx[s]
                        dy = py - sy[s]
                        d = abs(dx) + abs(dy) if norm == NORM_L1 else np.sqrt(dx * dx + dy * dy)
                        if d < best:
                            best = d
            # Ring r + 1 lies at least r cells away; once the rings cover the grid nothing is left.
            if best <= r * cell or (ix - r <= 0 and iy - r <= 0 and ix + r >= g - 1 and iy + r >= g - 1):
                break
            r += 1
        out[i] = best
    return out
