"""Numba kernels of the lattice area: arrays and scalars in, no validation, no Python objects.

The public wrappers (``lattice.raster``, ``lattice.full``, ``lattice.automaton``) validate,
pad, allocate and call these. Grids are padded by one sink ring and addressed by flat index
``k = (i + 1) * W + (j + 1)`` with ``W = L + 2`` (``i`` the x index, ``j`` the y index).
"""

import numba
import numpy as np

from meshes._jit import njit

# ---------------------------------------------------------------------------- rasterisation
#
# The three scanline kernels share one row loop and differ only in how a segment's crossing
# with a row is located: exactly in int64 (``raster_rows_int``), exactly with 96-bit products
# (``raster_rows_wide``), or in float64 (``raster_rows_float``). The helpers below are small
# enough for LLVM to inline, so the shared code costs no calls in the hot loop.


@njit
def _mark_run(a, b, L, D, j, edge):
    """Mark the centres ``(2i+1) D`` in ``[a, b]`` of row ``j``: a horizontal segment on the
    row is boundary at every centre it covers."""
    for i in range(L):
        X = (2 * i + 1) * D
        if a <= X <= b:
            edge[i, j] = 1


@njit
def _flip(par, k, L):
    """A crossing with ``k`` centres to its left toggles the parity of columns ``0 .. k-1``:
    recorded as two toggles of the difference array ``par`` (summed by :func:`_fill_row`)."""
    if k > L:
        k = L
    if k > 0:
        par[0] ^= 1
        par[k] ^= 1


@njit
def _fill_row(par, L, j, out):
    """Row ``j`` of ``out`` from the toggles of :func:`_flip`: a centre is inside when an odd
    number of crossings lies to its right (prefix XOR of ``par``)."""
    acc = 0
    for i in range(L):
        acc ^= par[i]
        out[i, j] = acc


@njit
def _crossing_int(x0, y0, x1, y1, Y, D):
    """``(q, exact)`` for the crossing of a segment with the row ``y = Y``: ``q = ceil(xc / D)``
    and ``exact`` when ``xc / D`` is an integer (then, if odd, the crossing is a centre).
    int64, exact while scaled coordinates stay below 2**30."""
    dy = y1 - y0
    num = x0 * dy + (Y - y0) * (x1 - x0)  # crossing x = num / dy
    den = dy
    if den < 0:
        num = -num
        den = -den
    dd = D * den
    # Columns with (2i+1) D den < num are left of the crossing: i < ceil(num/dd) // 2.
    return -((-num) // dd), num % dd == 0


# Exact products of integers below 2**47 in int64 pairs: a value is ``hi * 2**48 + lo`` with
# ``0 <= lo < 2**48`` (limbs of 24 bits, so every partial product stays below 2**49).
_M24 = (1 << 24) - 1
_M48 = (1 << 48) - 1


@njit
def _mul_wide(a, b):
    a1 = a >> 24
    a0 = a & _M24
    b1 = b >> 24
    b0 = b & _M24
    mid = a1 * b0 + a0 * b1
    lo = a0 * b0 + ((mid & _M24) << 24)
    hi = a1 * b1 + (mid >> 24) + (lo >> 48)
    return hi, lo & _M48


@njit
def _add_wide(h1, l1, h2, l2):
    lo = l1 + l2
    return h1 + h2 + (lo >> 48), lo & _M48


@njit
def _cmp_wide(h1, l1, h2, l2):
    """-1, 0 or 1 as ``(h1, l1)`` is below, equal to or above ``(h2, l2)``."""
    if h1 != h2:
        return -1 if h1 < h2 else 1
    if l1 != l2:
        return -1 if l1 < l2 else 1
    return 0


@njit
def _crossing_wide(x0, y0, x1, y1, Y, D, L):
    """:func:`_crossing_int` for scaled coordinates up to 2**46: the crossing abscissa
    ``num / (D den)`` needs products up to 2**93, so it is estimated in float64 (error far
    below one column) and then fixed exactly with 96-bit products (:func:`_mul_wide`).
    Crossings far outside the row are clamped to ``q = -2`` or ``2L + 3`` (never a centre)."""
    dy = y1 - y0
    # num = x0 dy + (Y - y0)(x1 - x0), den = dy, both negated when dy < 0.
    h1, l1 = _mul_wide(x0, dy)
    h2, l2 = _mul_wide(Y - y0, x1 - x0)
    nh, nl = _add_wide(h1, l1, h2, l2)
    den = dy
    if den < 0:
        nh, nl = (-nh - 1, _M48 + 1 - nl) if nl != 0 else (-nh, 0)
        den = -den
    # q = ceil(num / (D den)): the float estimate is within 1e-6 of the truth (both
    # terms of num / (D den) are below 2L in size), so a few exact steps settle it.
    qf = (x0 + (Y - y0) * ((x1 - x0) / dy)) / D
    if qf < -2.0:
        return -2, False
    if qf > 2.0 * L + 3.0:
        return 2 * L + 3, False
    q = int(np.ceil(qf))
    while True:  # smallest q with q D den >= num
        th, tl = _mul_wide(q * D, den)
        if _cmp_wide(th, tl, nh, nl) < 0:
            q += 1
            continue
        ph, pl = _mul_wide((q - 1) * D, den)
        if _cmp_wide(ph, pl, nh, nl) >= 0:
            q -= 1
            continue
        break
    th, tl = _mul_wide(q * D, den)
    return q, _cmp_wide(th, tl, nh, nl) == 0


@njit
def _raster_rows_exact(ax, ay, bx, by, L, D, out, edge, wide):
    """The row loop of :func:`raster_rows_int` (``wide`` False) and :func:`raster_rows_wide`
    (``wide`` True): one kernel, so the two exact rules cannot drift apart."""
    m = ax.shape[0]
    par = np.zeros(L + 1, np.uint8)
    for j in range(L):
        Y = (2 * j + 1) * D
        par[:] = 0
        for s in range(m):
            x0, y0, x1, y1 = ax[s], ay[s], bx[s], by[s]
            if Y < min(y0, y1) or Y > max(y0, y1):
                continue
            if y0 == y1:
                _mark_run(min(x0, x1), max(x0, x1), L, D, j, edge)
                continue
            if wide:
                q, exact = _crossing_wide(x0, y0, x1, y1, Y, D, L)
            else:
                q, exact = _crossing_int(x0, y0, x1, y1, Y, D)
            if exact and q % 2 == 1 and 0 <= (q - 1) // 2 < L:
                edge[(q - 1) // 2, j] = 1
            if (y0 > Y) != (y1 > Y):
                _flip(par, q // 2, L)
        _fill_row(par, L, j, out)


@njit
def raster_rows_int(ax, ay, bx, by, L, D, out, edge):
    """Exact scanline rasterisation of integer segments (already scaled by ``2L``).

    Site (i, j) has scaled centre ``((2i+1)D, (2j+1)D)``. ``out[i, j]`` gets 1 when the centre
    is strictly inside (crossing parity, half-open rule), ``edge[i, j]`` 1 when it lies on a
    segment. All arithmetic is int64 and exact while scaled coordinates stay below 2**30.
    """
    _raster_rows_exact(ax, ay, bx, by, L, D, out, edge, False)


@njit
def raster_rows_wide(ax, ay, bx, by, L, D, out, edge):
    """:func:`raster_rows_int` for scaled coordinates up to 2**46 (:func:`_crossing_wide`)."""
    _raster_rows_exact(ax, ay, bx, by, L, D, out, edge, True)


@njit
def raster_rows_float(ax, ay, bx, by, L, out, edge):
    """Float twin of :func:`raster_rows_int` for bases without an integer form (unit coordinates)."""
    m = ax.shape[0]
    par = np.zeros(L + 1, np.uint8)
    for j in range(L):
        Y = (j + 0.5) / L
        par[:] = 0
        for s in range(m):
            x0, y0, x1, y1 = ax[s], ay[s], bx[s], by[s]
            if Y < min(y0, y1) or Y > max(y0, y1):
                continue
            if y0 == y1:
                a = min(x0, x1)
                b = max(x0, x1)
                for i in range(L):
                    X = (i + 0.5) / L
                    if a <= X <= b:
                        edge[i, j] = 1
                continue
            xc = x0 + (Y - y0) * (x1 - x0) / (y1 - y0)
            t = xc * L - 0.5
            if t == np.floor(t) and 0 <= t < L:
                edge[int(t), j] = 1
            if (y0 > Y) != (y1 > Y):
                _flip(par, int(np.ceil(t)) if t > 0 else 0, L)
        _fill_row(par, L, j, out)


# ---------------------------------------------------------------------------- full pile


@njit
def chamfer(sink, a, b, big, out):
    """Two-pass chamfer distance to the nearest sink, orthogonal step ``a``, diagonal ``b``.

    ``sink`` is a padded (n, m) uint8 grid whose border ring is all sinks. With ``a <= b <= 2a``
    the two raster passes give the exact weighted 8-neighbour path length (a path to the nearest
    sink can always be chosen monotone within one octant); ``b = 2a`` is the 4-neighbour metric.
    Sums are int64, so ``out`` may be int32 with ``big`` its largest value: a site whose
    distance is ``big`` or more gets ``big``.
    """
    n, m = sink.shape
    for i in range(n):
        for j in range(m):
            out[i, j] = 0 if sink[i, j] else big
    for i in range(1, n - 1):
        for j in range(1, m - 1):
            v = out[i, j]
            if v == 0:
                continue
            v = min(v, out[i - 1, j] + a, out[i, j - 1] + a, out[i - 1, j - 1] + b, out[i - 1, j + 1] + b)
            out[i, j] = v
    for i in range(n - 2, 0, -1):
        for j in range(m - 2, 0, -1):
            v = out[i, j]
            if v == 0:
                continue
            v = min(v, out[i + 1, j] + a, out[i, j + 1] + a, out[i + 1, j + 1] + b, out[i + 1, j - 1] + b)
            out[i, j] = v


@njit
def unpad_in_place(out):
    """Move the interior of a padded (n, m) grid to the front of its own buffer, row after row.

    Returns the flat buffer; its first ``(n - 2) * (m - 2)`` entries are the interior in C order.
    Each entry moves to an index no larger than its own and the copy runs forwards, so no entry
    is overwritten before it is read: no second full-size array (a fresh 268 MB copy at
    L = 8192 cost a second in page faults here, three times the chamfer itself).
    """
    n, m = out.shape
    flat = out.reshape(n * m)
    k = 0
    for i in range(1, n - 1):
        for j in range(1, m - 1):
            flat[k] = flat[i * m + j]
            k += 1
    return flat


# ---------------------------------------------------------------------------- steps


@njit
def step_masks(sink, n, m, out):
    """``out[k]`` (uint8, flat padded (n, m) grid): 0 on a sink or the border ring, else bit ``d``
    set for each step ``d`` that exists from the site: the axis steps +x, -x, +y, -y (bits 0-3,
    always) and the diagonal steps +x+y, +x-y, -x+y, -x-y (bits 4-7) that pass a base site on
    at least one of their two axis sites (no corner cutting). No temporaries (it runs at a
    run's start-up, next to its large arrays)."""
    for i in range(n):
        for j in range(m):
            k = i * m + j
            if sink[k] or i == 0 or j == 0 or i == n - 1 or j == m - 1:
                out[k] = 0
                continue
            px = sink[k + m] == 0
            mx = sink[k - m] == 0
            py = sink[k + 1] == 0
            my = sink[k - 1] == 0
            out[k] = 15 | (int(px or py) << 4) | (int(px or my) << 5) | (int(mx or py) << 6) | (int(mx or my) << 7)


# ---------------------------------------------------------------------------- random stream

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S32 = np.uint64(32)
_LO32 = np.uint64(0xFFFFFFFF)


@njit
def splitmix64(s):
    """One step of SplitMix64: returns ``(new_state, output)``, both uint64."""
    s = s + _GOLDEN
    z = s
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    return s, z ^ (z >> _S31)


# ---------------------------------------------------------------------------- the rolling grain

#: Layout of the int64 counter array shared by the kernel and its wrapper.
DROPPED, LOST, MOVES, FIRST, CONSEC, FOOTPRINT, BATCHES = range(7)
N_COUNTERS = 7

#: Return codes of :func:`roll`.
DONE_CHUNK, DONE_FIRST, DONE_STEADY, DONE_MOVES = 0, 1, 2, 3


@njit
def _walk(h, steps, top, p, dirs, offs, cnt_tab, unnb, downside, binary, eight, zo0, zo1, zo2, zd0, zd1, zd2,
          s, buf, have):
    """Roll one grain from ``p`` until it rests or falls into a sink (see :func:`roll`).

    Bit ``d`` of ``down`` is set when neighbour ``d`` is low enough for the grain to roll there
    (orthogonal threshold on bits 0-3, diagonal on 4-7 when ``eight``); with ``downside`` the
    grain picks uniformly among the neighbours not higher than its column, else among ``down``.
    With ``eight``, both masks keep only the steps that exist from ``p``, ``steps[p]`` (no
    corner cutting; dropping a missing diagonal from ``down`` never changes whether the grain
    rests: such a site has a sink as axis neighbour, whose bit is then set too). ``steps[p]`` is
    read once per site, where the sink test needs it anyway (0 on a sink).
    Returns ``(p, hp, s, buf, have, moves)``: the final site, the height of the column it stood
    on last, the random stream's state and the number of moves.
    """
    numba.literally(eight)
    moves = 0
    d0, d1, d2, d3 = dirs[0], dirs[1], dirs[2], dirs[3]
    d4, d5, d6, d7 = (dirs[4], dirs[5], dirs[6], dirs[7]) if eight else (d0, d0, d0, d0)
    ok = int(steps[p])
    while True:
        hp = h[p]
        b = top[p] if binary else 0
        t = hp + 1 - (zo1 if b == 1 else (zo2 if b == 2 else zo0))
        h0 = h[p + d0]
        h1 = h[p + d1]
        h2 = h[p + d2]
        h3 = h[p + d3]
        down = int(h0 < t) | (int(h1 < t) << 1) | (int(h2 < t) << 2) | (int(h3 < t) << 3)
        if eight:
            td = hp + 1 - (zd1 if b == 1 else (zd2 if b == 2 else zd0))
            h4 = h[p + d4]
            h5 = h[p + d5]
            h6 = h[p + d6]
            h7 = h[p + d7]
            down |= (int(h4 < td) << 4) | (int(h5 < td) << 5) | (int(h6 < td) << 6) | (int(h7 < td) << 7)
            down &= ok
        if down == 0:
            break
        if downside:
            sel = int(h0 <= hp) | (int(h1 <= hp) << 1) | (int(h2 <= hp) << 2) | (int(h3 <= hp) << 3)
            if eight:
                sel |= (int(h4 <= hp) << 4) | (int(h5 <= hp) << 5) | (int(h6 <= hp) << 6) | (int(h7 <= hp) << 7)
                sel &= ok
        else:
            sel = down
        if have:
            r = buf & _LO32
            have = np.uint64(0)
        else:
            s, buf = splitmix64(s)
            r = buf >> _S32
            have = np.uint64(1)
        c = np.uint64(cnt_tab[sel])
        p += offs[np.uint64(sel) * unnb + ((r * c) >> _S32)]
        moves += 1
        ok = int(steps[p])
        if ok == 0:  # a sink
            break
    return p, hp, s, buf, have, moves


@njit
def roll(h, steps, top, stack, start, outflow, zo, zd, dirs, offs, cnt_tab, nnb, downside, binary,
         sites, source, batch, mix_thr, rng, cnt, max_dropped, max_moves, stop_first, window):
    """Drop batches and roll grains until a stop condition; returns a ``DONE_*`` code.

    ``h`` int32 padded flat heights (sinks 0), ``steps`` uint8 per site: 0 on a sink, else the
    direction mask of the steps that exist there (see :func:`step_masks`; the diagonal bits are
    read only when ``nnb = 8``), ``top`` uint8 top species
    (0 on a bare column), ``stack``/``start`` the flat species stacks (binary only),
    ``outflow`` int64 per padded site. ``zo[a, b]``/``zd[a, b]`` the orthogonal/diagonal
    thresholds of a species-``a`` grain on a column whose top is ``b`` (``b = 0`` bare).
    ``dirs[d]`` the flat offset of direction ``d`` (orthogonal first, then diagonal);
    ``offs[sel * nnb + r]`` is the flat offset of the ``r``-th set bit of the direction mask
    ``sel``; ``cnt_tab[sel]`` its popcount. Offsets are uint64 (two's complement of negative
    ones, so ``p + off`` wraps to the right index) to keep every hot-loop index unsigned. ``sites`` the base sites (rain when ``source < 0``).
    ``rng = [state, buffer, buffered]`` is the SplitMix64 stream with one buffered 32-bit half.
    Checks stop conditions between batches only, so every call resumes exactly.
    """
    s = rng[0]
    buf = rng[1]
    have = rng[2]
    nsites = np.uint64(sites.shape[0])
    unnb = np.uint64(nnb)
    moves = cnt[MOVES]
    code = DONE_CHUNK
    while True:
        if cnt[DROPPED] >= max_dropped:
            code = DONE_CHUNK
            break
        if moves >= max_moves:
            code = DONE_MOVES
            break
        if source < 0:
            s, x = splitmix64(s)
            s0 = np.uint64(sites[((x >> _S32) * nsites) >> _S32])
        else:
            s0 = np.uint64(source)
        # The batch lands on the column at once (species i.i.d.), then relaxes from the top.
        for g in range(batch):
            a = 1
            if binary:
                s, x = splitmix64(s)
                a = 1 if (x >> _S32) < mix_thr else 2
                stack[start[s0] + h[s0]] = a
                top[s0] = a
            if h[s0] == 0:
                cnt[FOOTPRINT] += 1
            h[s0] += 1
        cnt[DROPPED] += batch
        cnt[BATCHES] += 1
        remaining = batch
        lost_here = 0
        while remaining > 0:
            remaining -= 1
            hp = h[s0] - 1
            h[s0] = hp
            a = 1
            if binary:
                a = stack[start[s0] + hp]
                top[s0] = stack[start[s0] + hp - 1] if hp > 0 else 0
            if hp == 0:
                cnt[FOOTPRINT] -= 1
            p = s0
            # Thresholds of this grain on a bare column / on species 1 / on species 2.
            zo0, zo1, zo2 = zo[a, 0], zo[a, 1], zo[a, 2]
            zd0, zd1, zd2 = zd[a, 0], zd[a, 1], zd[a, 2]
            # Two call sites with a literal ``eight`` so each compiles without the other's branch.
            if nnb == 4:
                p, hp, s, buf, have, n = _walk(h, steps, top, p, dirs, offs, cnt_tab, unnb, downside, binary, False,
                                               zo0, zo1, zo2, zd0, zd1, zd2, s, buf, have)
            else:
                p, hp, s, buf, have, n = _walk(h, steps, top, p, dirs, offs, cnt_tab, unnb, downside, binary, True,
                                               zo0, zo1, zo2, zd0, zd1, zd2, s, buf, have)
            moves += n
            if steps[p] == 0:  # a sink
                outflow[p] += 1
                lost_here += 1
                cnt[LOST] += 1
                if cnt[FIRST] < 0:
                    cnt[FIRST] = cnt[DROPPED]
                continue
            if binary:
                stack[start[p] + hp] = a
                top[p] = a
            if hp == 0:
                cnt[FOOTPRINT] += 1
            h[p] = hp + 1
            if p == s0:
                break
        if lost_here == batch:
            cnt[CONSEC] += batch
        else:
            cnt[CONSEC] = 0
        if stop_first and cnt[LOST] > 0:
            code = DONE_FIRST
            break
        if window > 0 and cnt[CONSEC] >= window:
            code = DONE_STEADY
            break
    cnt[MOVES] = moves
    rng[0] = s
    rng[1] = buf
    rng[2] = have
    return code
