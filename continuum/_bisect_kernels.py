"""numba kernels of the tolerance loop's meshes: edges, uniform (red) and red-green-blue refinement.

ndarrays and scalars in, no validation; the wrappers live in ``continuum/bisection.py``.
An element ``(t0, t1, t2)`` has local edge r opposite node r; the refinement keeps its longest
edge as edge 0, ``(t1, t2)``.
"""

import numpy as np

from meshes._jit import njit


@njit(inline="always")
def csr_pointers(tri, n_nodes):
    """Row pointers of the CSR node -> elements of a (3, n_elements) connectivity, by counting."""
    ptr = np.zeros(n_nodes + 1, dtype=np.int64)
    for r in range(3):
        for e in range(tri.shape[1]):
            ptr[tri[r, e] + 1] += 1
    for i in range(n_nodes):
        ptr[i + 1] += ptr[i]
    return ptr


@njit
def node_element_csr(tri, n_nodes):
    """CSR node -> (element, local index) of a (3, n_elements) connectivity, by counting."""
    ne = tri.shape[1]
    ptr = csr_pointers(tri, n_nodes)
    fill = ptr[:-1].copy()
    elem = np.empty(3 * ne, dtype=np.int64)
    local = np.empty(3 * ne, dtype=np.int64)
    for e in range(ne):
        for r in range(3):
            i = tri[r, e]
            elem[fill[i]] = e
            local[fill[i]] = r
            fill[i] += 1
    return ptr, elem, local


@njit
def mesh_edges(tri, n_nodes):
    """Unique edges ``(2, m)``, element-to-edge map ``t2e`` (3, n_elements), elements per edge.

    Each edge is found from its smaller node by a stamp array over that node's elements: linear
    in the mesh size, where sorting the edge keys (scikit-fem's facets) is n log n.
    """
    ptr, elem, local = node_element_csr(tri, n_nodes)
    ne = tri.shape[1]
    stamp = np.full(n_nodes, -1, dtype=np.int64)
    slot = np.empty(n_nodes, dtype=np.int64)
    edges = np.empty((2, 3 * ne), dtype=np.int64)
    count = np.zeros(3 * ne, dtype=np.int64)
    t2e = np.empty((3, ne), dtype=np.int64)
    m = 0
    for a in range(n_nodes):
        for s in range(ptr[a], ptr[a + 1]):
            e = elem[s]
            r = local[s]
            for q in range(1, 3):
                b = tri[(r + q) % 3, e]
                if b < a:
                    continue
                if stamp[b] != a:
                    stamp[b] = a
                    slot[b] = m
                    edges[0, m] = a
                    edges[1, m] = b
                    m += 1
                k = slot[b]
                t2e[(r + 3 - q) % 3, e] = k  # the edge (a, b) is opposite the third node
                count[k] += 1
    return edges[:, :m].copy(), t2e, count[:m].copy()


@njit
def red_refine(p, tri, edges, t2e):
    """Every element split in four at its edge midpoints; the midpoint of edge j is node n + j."""
    n = p.shape[1]
    m = edges.shape[1]
    ne = tri.shape[1]
    pf = np.empty((2, n + m))
    pf[:, :n] = p
    for j in range(m):
        pf[0, n + j] = 0.5 * (p[0, edges[0, j]] + p[0, edges[1, j]])
        pf[1, n + j] = 0.5 * (p[1, edges[0, j]] + p[1, edges[1, j]])
    tf = np.empty((3, 4 * ne), dtype=np.int64)
    for e in range(ne):
        a, b, c = tri[0, e], tri[1, e], tri[2, e]
        ma, mb, mc = n + t2e[0, e], n + t2e[1, e], n + t2e[2, e]
        q = 4 * e
        tf[0, q], tf[1, q], tf[2, q] = a, mc, mb
        tf[0, q + 1], tf[1, q + 1], tf[2, q + 1] = b, ma, mc
        tf[0, q + 2], tf[1, q + 2], tf[2, q + 2] = c, mb, ma
        tf[0, q + 3], tf[1, q + 3], tf[2, q + 3] = ma, mb, mc
    return pf, tf


@njit
def close_marks(t2e, mark):
    """Closure: an element with any marked edge gets its longest edge (edge 0) marked.

    A worklist of newly marked edges; each visits its (at most two) elements. Only existing
    edges are marked, so it ends, and afterwards every element is split conformingly.
    """
    ne = t2e.shape[1]
    m = mark.shape[0]
    e2t = np.full((2, m), -1, dtype=np.int64)
    for e in range(ne):
        for r in range(3):
            k = t2e[r, e]
            if e2t[0, k] < 0:
                e2t[0, k] = e
            else:
                e2t[1, k] = e
    stack = np.empty(m, dtype=np.int64)
    size = 0
    for k in range(m):
        if mark[k]:
            stack[size] = k
            size += 1
    while size > 0:
        size -= 1
        k = stack[size]
        for c in range(2):
            e = e2t[c, k]
            if e >= 0 and not mark[t2e[0, e]]:
                mark[t2e[0, e]] = True
                stack[size] = t2e[0, e]
                size += 1


@njit
def _put(out, q, a, b, c):
    out[0, q], out[1, q], out[2, q] = a, b, c
    return q + 1


@njit
def bisect_marked(p, tri, edges, t2e, mark):
    """Red-green-blue split of every element along its marked edges (after ``close_marks``).

    Edge 0 ``(t1, t2)`` of ``(t0, t1, t2)`` is its longest edge. All three marked: red (four
    children, edge midpoints joined). Otherwise the longest edge is bisected at its midpoint
    c, giving ``(c, t0, t1)`` and ``(c, t2, t0)`` (same orientation), and a child is bisected
    again if its other parent edge is marked (blue). Returns the new nodes and elements, each
    element's longest edge again first.
    """
    n = p.shape[1]
    m = edges.shape[1]
    ne = tri.shape[1]
    mid = np.full(m, -1, dtype=np.int64)
    k = n
    for j in range(m):
        if mark[j]:
            mid[j] = k
            k += 1
    p2 = np.empty((2, k))
    p2[:, :n] = p
    for j in range(m):
        if mark[j]:
            p2[0, mid[j]] = 0.5 * (p[0, edges[0, j]] + p[0, edges[1, j]])
            p2[1, mid[j]] = 0.5 * (p[1, edges[0, j]] + p[1, edges[1, j]])
    total = 0
    for e in range(ne):
        if mark[t2e[0, e]]:
            total += 2 + int(mark[t2e[1, e]]) + int(mark[t2e[2, e]])
        else:
            total += 1
    out = np.empty((3, total), dtype=np.int64)
    q = 0
    for e in range(ne):
        t0, t1, t2 = tri[0, e], tri[1, e], tri[2, e]
        if not mark[t2e[0, e]]:
            q = _put(out, q, t0, t1, t2)
            continue
        c = mid[t2e[0, e]]
        if mark[t2e[1, e]] and mark[t2e[2, e]]:  # red: four children similar to the parent
            m1, m2 = mid[t2e[1, e]], mid[t2e[2, e]]
            q = _put(out, q, t0, m2, m1)
            q = _put(out, q, t1, c, m2)
            q = _put(out, q, t2, m1, c)
            q = _put(out, q, c, m1, m2)
            continue
        if mark[t2e[2, e]]:  # blue: child (c, t0, t1) split again at the midpoint of (t0, t1)
            g = mid[t2e[2, e]]
            q = _put(out, q, g, c, t0)
            q = _put(out, q, g, t1, c)
        else:  # green (or the other blue child)
            q = _put(out, q, c, t0, t1)
        if mark[t2e[1, e]]:
            g = mid[t2e[1, e]]
            q = _put(out, q, g, c, t2)
            q = _put(out, q, g, t0, c)
        else:
            q = _put(out, q, c, t2, t0)
    return p2, longest_edge_first(p2, out)


@njit
def longest_edge_first(p, tri):
    """Rotate each element's nodes so that its longest edge is edge 0 (the refinement edge)."""
    out = tri.copy()
    for e in range(tri.shape[1]):
        best, r_best = -1.0, 0
        for r in range(3):
            a = tri[(r + 1) % 3, e]
            b = tri[(r + 2) % 3, e]
            d = (p[0, a] - p[0, b]) ** 2 + (p[1, a] - p[1, b]) ** 2
            if d > best:
                best, r_best = d, r
        for r in range(3):
            out[r, e] = tri[(r + r_best) % 3, e]
    return out
