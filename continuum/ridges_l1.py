"""The ridge network of the l1 pile (the 4-neighbour lattice's limit), exact line by line.

On a polygon the l1 distance to one segment is convex and piecewise affine (the partial
minimum of a polyhedral function), so :math:`d_1 = \\min_s d_{1,s}` is piecewise affine
with finitely many gradients. Its ridges are the *concave* kinks: lines where two affine
pieces :math:`A(x) = g_A\\cdot x + c_A` and :math:`B` of different gradients are equal and
both minimal. (The convex kinks inside one segment's field, e.g. along the perpendicular
through an axis-aligned reflex corner, are not ridges: both gradients there lie on the same
face of the unit ball :math:`\\max(|p_x|, |p_y|) = 1`.)

Construction: sample the active piece (gradient, offset, feature) at the centres of a
fine grid; on every grid edge whose two ends carry different pieces with a concave jump,
solve :math:`A = B` exactly on the edge and keep the point if :math:`d_1` there equals
both; group the points by piece pair (each group lies on the straight line :math:`A = B`);
split a group where consecutive points are more than 1.5 grid steps apart; extend each end
outward along its line while it stays on the ridge (a test point is on it when
:math:`d_1 = A = B` there and :math:`d_1 = \\min(A, B)` a probe of 1e-9 to either side), bisect
the last step, and snap the end to the exact vertex of the arrangement (the corner where
:math:`A = B = 0`, or the junction :math:`A = B = C` with the piece found just past it); merge
runs of one line that now overlap. Ridge lines and snapped ends are exact to round-off
(unsnapped ends to ~1e-9); a ridge piece that no grid edge crosses (shorter than about one
grid step) is missed, and the result does not change with the grid once every piece is
crossed (tested between 128 and 512 samples per side). Where several features give the same
affine piece over a region (two vertices on one diagonal), a ridge is tagged with the
commonest pair whose own distances hold at both of its ends.
"""

from __future__ import annotations

import weakref
from typing import NamedTuple

import numpy as np
import shapely

from continuum import _kernels
from continuum.exact_distance import exact_distance, segment_index
from continuum.ridge_types import Feature, Ridge, turning_angle
from meshes.base import Base
from meshes.errors import InputError

__all__ = ["default_grid", "ridges_l1"]

# Pieces are identified by their gradient and offset rounded to this many digits (the
# gradients are ratios of integer-coordinate differences, the offsets O(1)). Not by feature:
# different features can give the same piece over a whole region (two vertices on one
# diagonal), and the sample labels flip between them there.
_KEY_DIGITS = 9
# A gradient jump smaller than this along a unit step is no kink (round-off of g).
_JUMP_TOL = 1e-9
# Equality of d and a piece on a ridge: a few ulps of O(1) values.
_ON_TOL = 1e-14
# Sideways probe of the ridge test; a ridge end is located to about this over the sine of
# the angle at which the next ridge meets it.
_PROBE = 1e-9
# Longest stretch (in grid steps) a ridge end may be extended past its last detected point.
_MAX_STEPS = 64
# Halvings of the last step (h <= 1/512 down to ~1e-16; the snap then makes ends exact).
_BISECTIONS = 44
# Off-centre shift of the sample grid, in grid steps: keeps samples off the lines x, y = j/2^m
# and j/3^m and the diagonals, where the active piece is ambiguous.
_SHIFT = 0.5 + 0.0137

_PREPARED: "weakref.WeakKeyDictionary[Base, shapely.Polygon]" = weakref.WeakKeyDictionary()


def _end_vertex(base: Base) -> np.ndarray:
    out = []
    o = 0
    for r in base.rings:
        n = len(r)
        out.append(o + (np.arange(n) + 1) % n)
        o += n
    return np.concatenate(out)


def _pieces(base, pts):
    d, arg = segment_index(base).query(pts, "l1")
    g = np.empty((len(pts), 2))
    kind = np.empty(len(pts), dtype=np.int64)
    _kernels.l1_piece(pts, segment_index(base).segs, arg, g, kind)
    c = d - np.einsum("ij,ij->i", g, pts)
    feat = np.where(kind == 2, _end_vertex(base)[arg], arg)
    return d, g, c, kind, feat, arg


def _prepared(base):
    poly = _PREPARED.get(base)
    if poly is None:
        poly = base.to_shapely()
        shapely.prepare(poly)
        _PREPARED[base] = poly
    return poly


def _on_ridge(base, x, ga, ca, gb, cb, nrm):
    """x is on the ridge of the affine pieces A, B (row-wise arrays): d = A = B at x, and a
    step of _PROBE to either side along the normal ``nrm`` finds d = min(A, B). The probes
    reject the points past the ridge's end, where a third piece undercuts min(A, B) or one
    feature's own field rises above its affine extension (beyond a convex kink)."""
    ok = shapely.contains_xy(_prepared(base), x[:, 0], x[:, 1])
    probes = np.concatenate([x, x + _PROBE * nrm, x - _PROBE * nrm])
    d = exact_distance(base, probes, "l1").reshape(3, -1)
    for k, q in enumerate(np.split(probes, 3)):
        a = np.einsum("ij,ij->i", ga, q) + ca
        b = np.einsum("ij,ij->i", gb, q) + cb
        ok &= np.abs(d[k] - (a if k == 0 else np.minimum(a, b))) <= _ON_TOL
        if k == 0:
            ok &= np.abs(d[k] - b) <= _ON_TOL
    return ok


def _solve2(g1, c1, g2, c2):
    # Row-wise solution of g1 . x = -c1, g2 . x = -c2 (nan where singular).
    det = g1[:, 0] * g2[:, 1] - g1[:, 1] * g2[:, 0]
    good = np.abs(det) > 1e-12
    det = np.where(good, det, 1.0)
    x = (-c1 * g2[:, 1] + c2 * g1[:, 1]) / det
    y = (-g1[:, 0] * c2 + g2[:, 0] * c1) / det
    return np.column_stack([x, y]), good


def _snap(base, end, out, nrm, ga, ca, gb, cb):
    """Replace bisected ends (exact to ~_PROBE) by the exact vertex of the piece arrangement:
    the corner where A = B = 0, or the junction A = B = C with the piece C found just past
    the end. An end moves only if the exact point is within a few probes and on the ridge."""
    near = 16 * _PROBE
    best = end.copy()
    done = np.zeros(len(end), dtype=bool)
    cands = [_solve2(ga, ca, gb, cb)]  # the corner: both pieces vanish
    for off in (0.0, 1.0, -1.0):
        q = end + 8 * _PROBE * (out + off * nrm)
        _, gq, cq, *_ = _pieces(base, q)
        cands.append(_solve2(ga - gb, ca - cb, ga - gq, ca - cq))
    for x, good in cands:
        x = np.where(good[:, None], x, end)
        a = np.einsum("ij,ij->i", ga, x) + ca
        b = np.einsum("ij,ij->i", gb, x) + cb
        d = exact_distance(base, x, "l1")
        ok = good & ~done & (np.hypot(*(x - end).T) <= near) & (np.abs(a - b) <= _ON_TOL) & (np.abs(d - a) <= _ON_TOL)
        best[ok] = x[ok]
        done |= ok
    return best


def default_grid(base: Base) -> int:
    """Samples per side: 4 per shortest boundary segment, between 512 and 2048."""
    seg = base.segments
    shortest = float(np.hypot(*(seg[:, 1] - seg[:, 0]).T).min())
    x0, y0, x1, y1 = base.bounds
    return int(np.clip(np.ceil(4 * max(x1 - x0, y1 - y0) / shortest), 512, 2048))


class _Samples(NamedTuple):
    """The active piece at every grid sample: ``d = g . x + c``, its ``kind`` (2 at a vertex),
    feature ``feat`` and nearest segment ``arg`` (see :func:`_pieces`)."""

    P: np.ndarray
    d: np.ndarray
    g: np.ndarray
    c: np.ndarray
    kind: np.ndarray
    feat: np.ndarray
    arg: np.ndarray


def _sample(base, grid):
    """Samples on the shifted grid (see ``_SHIFT``) with their pieces; ``(samples, h, nx, ny)``."""
    x0, y0, x1, y1 = base.bounds
    h = max(x1 - x0, y1 - y0) / grid
    nx, ny = int(np.ceil((x1 - x0) / h)), int(np.ceil((y1 - y0) / h))
    X, Y = np.meshgrid(x0 + (np.arange(nx) + _SHIFT) * h, y0 + (np.arange(ny) + _SHIFT) * h, indexing="ij")
    P = np.column_stack([X.ravel(), Y.ravel()])
    return _Samples(P, *_pieces(base, P)), h, nx, ny


def _edge_hits(base, s, h, nx, ny):
    """Ridge points on the grid edges, ``(a, b, x)``: the edge's end samples (``a``'s piece
    minimal at ``a``) and the exact point where their pieces meet, kept where the jump of the
    gradient along the edge is concave and :func:`_on_ridge` holds there."""
    P, d, g, c = s.P, s.d, s.g, s.c
    ids = np.arange(nx * ny).reshape(nx, ny)
    g3 = g.reshape(nx, ny, 2)
    # Only edges whose ends differ in gradient can jump (equal ones give 0): found on views,
    # so that the gathers and the inside test below see only these few edges and samples.
    pairs = []
    for ea, eb in (((slice(None, -1), slice(None)), (slice(1, None), slice(None))),
                   ((slice(None), slice(None, -1)), (slice(None), slice(1, None)))):
        differ = (g3[ea] != g3[eb]).any(axis=-1).ravel()
        pairs.append((ids[ea].ravel()[differ], ids[eb].ravel()[differ]))
    ends = np.unique(np.concatenate([np.concatenate(ab) for ab in pairs]))
    inside = np.zeros(nx * ny, dtype=bool)
    inside[ends] = shapely.contains_xy(_prepared(base), P[ends, 0], P[ends, 1])
    cols = []
    for a, b in pairs:
        ok = inside[a] & inside[b]
        a, b = a[ok], b[ok]
        e = P[b] - P[a]
        jump = np.einsum("ij,ij->i", g[b] - g[a], e)
        ok = jump < -_JUMP_TOL * h
        a, b, e, jump = a[ok], b[ok], e[ok], jump[ok]
        # Along the edge A - B starts <= 0 at a (A is minimal there) and grows like -jump.
        t = (d[a] - (np.einsum("ij,ij->i", g[b], P[a]) + c[b])) / jump
        ok = (t >= 0) & (t <= 1)
        cols.append((a[ok], b[ok], P[a[ok]] + t[ok, None] * e[ok]))
    a, b, x = (np.concatenate([col[k] for col in cols]) for k in range(3))
    nrm = g[a] - g[b]
    nrm /= np.hypot(nrm[:, 0], nrm[:, 1])[:, None]
    on = _on_ridge(base, x, g[a], c[a], g[b], c[b], nrm)  # both directions in one query
    return a[on], b[on], x[on]


def _pair_groups(s, a, b):
    """One group id per unordered piece pair of the hits, and the hits' samples ordered so that
    ``lo``'s piece key is the lexicographically smaller: ``(lo, hi, group)``."""
    g, c = s.g, s.c
    ka = np.round(np.column_stack([g[a], c[a]]), _KEY_DIGITS)
    kb = np.round(np.column_stack([g[b], c[b]]), _KEY_DIGITS)
    differ = ka != kb
    first = np.argmax(differ, axis=1)
    rows = np.arange(len(ka))
    swap = differ.any(axis=1) & (ka[rows, first] > kb[rows, first])  # lexicographic ka > kb
    lo = np.where(swap, b, a)
    hi = np.where(swap, a, b)
    key = np.column_stack([np.where(swap[:, None], kb, ka), np.where(swap[:, None], ka, kb)])
    _, group = np.unique(key, axis=0, return_inverse=True)
    return lo, hi, group.ravel()


def _runs(s, x, lo, hi, group, h):
    """Split every group's points along its line where they are more than 1.5 h apart. A run is
    ``(i, j, first point, last point, direction, group, reps)`` with ``reps`` the sample pairs of
    its feature pairs, commonest first, and ``(i, j)`` the first of them."""
    g = s.g
    fid = np.where(s.kind > 0, -1 - s.feat, s.feat)  # one integer per feature: vertices negative
    runs, members = [], []
    by_group = np.argsort(group, kind="stable")
    bounds = np.flatnonzero(np.diff(group[by_group])) + 1
    for gi, sel in enumerate(np.split(by_group, bounds)):
        i, j = lo[sel[0]], hi[sel[0]]
        tdir = np.array([-(g[i, 1] - g[j, 1]), g[i, 0] - g[j, 0]])
        tdir /= np.hypot(*tdir)
        t = x[sel] @ tdir
        order = np.argsort(t)
        t, pts = t[order], x[sel][order]
        cuts = np.flatnonzero(np.diff(t) > 1.5 * h) + 1
        for seg in np.split(np.arange(len(t)), cuts):
            runs.append([pts[seg[0]], pts[seg[-1]], tdir, gi])
            members.append(sel[order[seg]])
    # Tag each run with the feature pair most of its samples saw (ties flip labels): the
    # pairs of all runs counted at once, as one integer per (run, pair) in lexicographic order.
    hit = np.concatenate(members)
    run = np.repeat(np.arange(len(members)), [len(m) for m in members])
    flo, fhi = fid[lo[hit]], fid[hi[hit]]
    span = int(fhi.max() - fhi.min()) + 1
    pair = (flo - flo.min()) * span + (fhi - fhi.min())
    _, first, cnt = np.unique(run * (int(pair.max()) + 1) + pair, return_index=True, return_counts=True)
    per_run = np.split(np.arange(len(first)), np.flatnonzero(np.diff(run[first])) + 1)
    out = []
    for (p0, p1, tdir, gi), k in zip(runs, per_run):
        f = first[k] if len(k) == 1 else first[k][np.argsort(-cnt[k])]
        reps = [(lo[hit[q]], hi[hit[q]]) for q in f]
        out.append((*reps[0], p0, p1, tdir, gi, reps))
    return out


def _extend(base, start, sign, T, args, h):
    """Outward from ``start`` (all run ends at once, direction ``sign * T`` row-wise): step by
    h while still on the ridge (a stretch no grid edge crossed), then bisect the last step and
    snap."""
    lo_s = np.zeros(len(start))
    going = np.ones(len(start), dtype=bool)
    for _ in range(_MAX_STEPS):
        idx = np.flatnonzero(going)
        if len(idx) == 0:
            break
        sub = tuple(a[idx] for a in args)
        going[idx] = _on_ridge(base, start[idx] + (sign[idx] * (lo_s[idx] + h))[:, None] * T[idx], *sub)
        lo_s = np.where(going, lo_s + h, lo_s)
    hi_s = lo_s + h
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo_s + hi_s)
        ok = _on_ridge(base, start + (sign * mid)[:, None] * T, *args)
        lo_s = np.where(ok, mid, lo_s)
        hi_s = np.where(ok, hi_s, mid)
    return _snap(base, start + (sign * lo_s)[:, None] * T, sign[:, None] * T, args[4], *args[:4])


def _merge_overlaps(runs, ends, T):
    """Indices of the runs kept after merging the runs of one line that the extension made
    overlap (a gap with no grid crossing between two detected stretches): the first run of a
    chain keeps its features and takes the chain's far end (``ends[1]`` is updated in place)."""
    line = np.array([r[5] for r in runs])
    t0 = np.einsum("ij,ij->i", ends[0], T)
    t1 = np.einsum("ij,ij->i", ends[1], T)
    keep = []
    for ln in np.unique(line):
        idx = np.flatnonzero(line == ln)
        idx = idx[np.argsort(t0[idx])]
        cur = idx[0]
        for k in idx[1:]:
            if t0[k] <= t1[cur] + _ON_TOL:
                if t1[k] > t1[cur]:
                    ends[1][cur], t1[cur] = ends[1][k], t1[k]
            else:
                keep.append(cur)
                cur = k
        keep.append(cur)
    return np.sort(np.array(keep))


def _tagged(base, s, runs, ends, keep, I, J):
    """The kept runs as :class:`Ridge` objects, each tagged with the commonest feature pair whose
    own distances hold at both ends (where features tie over a region the samples' labels flip
    between them); zero-length runs are dropped."""
    kind, feat, arg = s.kind, s.feat, s.arg
    dist = exact_distance(base, np.stack([ends[0][keep], ends[1][keep]], axis=1), "l1")  # one batched call
    ang = turning_angle(s.g[I[keep]], s.g[J[keep]])
    verts = np.concatenate(base.rings)
    segs = segment_index(base).segs

    def feature(i):
        return Feature("vertex" if kind[i] else "segment", int(feat[i]))

    def fdist(i, x):
        if kind[i]:
            return np.abs(x - verts[feat[i]]).sum(axis=1)
        return np.array([_kernels.seg_dist_l1(*p, *segs[arg[i]]) for p in x])

    out = []
    for n, k in enumerate(keep):
        p0, p1 = ends[0][k], ends[1][k]
        if np.hypot(*(p1 - p0)) == 0.0:
            continue
        pts = np.array([p0, p1])
        reps = runs[k][6]
        i, j = next(((i, j) for i, j in reps[:8] if all(np.abs(fdist(f, pts) - dist[n]).max() <= _ON_TOL for f in (i, j))),
                    reps[0])
        out.append(Ridge(pts, (feature(i), feature(j)), dist[n], np.full(2, ang[n]), "l1"))
    return out


def ridges_l1(base: Base, grid: int | None = None) -> list[Ridge]:
    """Ridges of the l1 distance (concave kinks), one straight segment per piece pair and run.

    Parameters
    ----------
    base : meshes.Base
    grid : int, optional
        Samples along the longer side of the bounding box; sets which short ridges are found
        (see the module docstring), not the accuracy of those found. Default
        :func:`default_grid` (vicsek:5 needs 1024 to find all its 6,880 ridges).

    Returns
    -------
    list of Ridge
        ``features`` are the boundary features of the two pieces (``("vertex", k)`` when the
        piece is the l1 distance to a vertex); ``angle`` is the angle between their gradients.
    """
    if grid is None:
        grid = default_grid(base)
    if not (isinstance(grid, (int, np.integer)) and grid >= 8):
        raise InputError(f"ridges_l1: grid must be an integer >= 8, got {grid!r}")
    s, h, nx, ny = _sample(base, grid)
    a, b, x = _edge_hits(base, s, h, nx, ny)
    if len(a) == 0:
        return []
    lo, hi, group = _pair_groups(s, a, b)
    runs = _runs(s, x, lo, hi, group, h)
    if not runs:
        return []
    I = np.array([r[0] for r in runs])
    J = np.array([r[1] for r in runs])
    T = np.array([r[4] for r in runs])
    N = np.column_stack([T[:, 1], -T[:, 0]])
    args = (s.g[I], s.c[I], s.g[J], s.c[J], N)
    # Both ends of every run in one pass (rows: first ends, then last ends).
    n = len(runs)
    both = _extend(base, np.array([r[2] for r in runs] + [r[3] for r in runs]), np.repeat([-1.0, 1.0], n),
                   np.concatenate([T, T]), tuple(np.concatenate([a, a]) for a in args), h)
    ends = [both[:n], both[n:]]
    keep = _merge_overlaps(runs, ends, T)
    return _tagged(base, s, runs, ends, keep, I, J)
