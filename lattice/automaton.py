r"""The rolling-grain automaton: the public wrappers around :func:`lattice._kernels.roll`.

The model, exactly as implemented
---------------------------------
Heights are integer grain counts on the base sites of a mask; off-base sites and a ring of
sites around the lattice are sinks, at height 0 for ever. A grain of species ``a`` at site
``p`` whose column top is species ``b`` (a bare column counts as ``b = a``) is **stable** when

.. math:: (h_p + 1) - h_q \le z_{ab} \quad \text{for every neighbour } q,

with :math:`\lfloor z_{ab}\sqrt2\rfloor` on the diagonal neighbours when ``neighbours=8``. A
diagonal neighbour counts only when one of the two axis sites between them is a base site
(no corner cutting, :func:`lattice.masks.steps_grid`): no grain steps through a single point,
across a pinch or off a convex corner. The largest stable pile is unchanged by it (a site
missing a diagonal has a sink as axis neighbour, so its height is at most ``z_c`` anyway).
A stable grain stays (:math:`h_p \mathrel{+}= 1`). Otherwise it steps to a uniformly random
neighbour of its move set and is tested again there: ``down`` = the neighbours that break the
rule, ``down-side`` (default) = the neighbours with :math:`h_q \le h_p`. A grain stepping onto a
sink is lost there (counted in that sink's outflow). Single species: :math:`z_{ab} = z_c`.

A *batch* of ``N`` grains lands on its column at once; then the top grain is taken off and
rolled (tested first on its own column), again and again, until a grain comes to rest on
the source column or the batch is used up. ``N = 1`` is the ordinary one-grain drop.

Random stream: SplitMix64 (state ``uint64``). Per batch, rain draws one number (site
``sites[(u >> 32) * n >> 32]``); per grain, a binary feed draws one (species 1 when
``u >> 32 < round(mix * 2**32)``); every move uses one 32-bit half of a number, high half first,
and picks the ``((r * c) >> 32)``-th allowed direction (``c`` allowed, in the order
+x, -x, +y, -y, then +x+y, +x-y, -x+y, -x-y). The selection bias is below ``c / 2**32``.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from pathlib import Path

import numpy as np

from lattice import _kernels as K
from lattice.checkpoint import Interrupted, State, load, save
from lattice.full import check_zc, diagonal_threshold, full_pile_padded, pad
from lattice.masks import as_mask, steps_grid
from lattice.memory import check_memory
from lattice.raster import rasterise
from lattice.result import LatticeResult
from lattice.sources import RAIN, parse_source
from meshes.coerce import as_base
from meshes.errors import InputError

__all__ = ["PAPER_Z", "parse_stop", "run", "run_binary"]

#: The Head-Rodgers matrix of the paper: z11, z12, z21, z22.
PAPER_Z = (5, 4, 3, 3)

_MOVES = ("down-side", "down")
#: Moves per kernel call between progress, time and checkpoint checks (about 0.2 s).
_CHUNK_MOVES = 1 << 24
#: A kernel call ends only between batches: a batch whose surplus over the full pile's volume
#: must roll off (each surplus grain moves at least once) may make at most this many moves,
#: about 3 s at 85 M moves/s, or it could run for minutes with no progress and no interrupt.
MAX_BATCH_MOVES = 1 << 28
#: The time series keeps at most this many samples (40 bytes each as int64): beyond it every
#: other sample is dropped and the period doubled, so memory stays bounded on any run.
MAX_SERIES = 1 << 16


@contextlib.contextmanager
def _deferred_signals(enabled: bool):
    """While active, SIGINT and SIGTERM are recorded (yielded list) instead of raising, so a run
    can save its checkpoint between kernel calls, where its state is whole. Main thread only."""
    got: list[int] = []
    if not enabled or threading.current_thread() is not threading.main_thread():
        yield got
        return
    old = {}
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            old[sig] = signal.signal(sig, lambda signum, frame: got.append(signum))
        yield got
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


def _tables(nnb: int):
    """Direction offsets of the r-th allowed direction for every direction mask, and popcounts."""
    offs = np.zeros((1 << nnb) * nnb, np.int64)
    cnt = np.zeros(1 << nnb, np.int64)
    for sel in range(1 << nnb):
        bits = [d for d in range(nnb) if sel >> d & 1]
        cnt[sel] = len(bits)
        for r, d in enumerate(bits):
            offs[sel * nnb + r] = d  # direction index; turned into offsets per grid below
    return offs, cnt


def _dirs(ncols: int, nnb: int) -> np.ndarray:
    W = ncols + 2
    d = [W, -W, 1, -1, W + 1, W - 1, -W + 1, -W - 1]
    return np.array(d[:nnb], np.int64)


def parse_stop(stop, window=None, n_sites: int = 1):
    """A stop rule ``steady | first-contact | grains=G | budget`` -> ``(stop_first, window, max_grains)``.

    The one check of the spelling, used by :func:`run` and by plans before anything runs;
    ``steady``'s window defaults to ``n_sites``. Raises :class:`~meshes.errors.InputError`.
    """
    if not isinstance(stop, str):
        raise InputError(f"stop must be a string, got {stop!r}")
    if stop == "first-contact":
        return True, 0, None
    if stop == "steady":
        w = n_sites if window is None else window
        if isinstance(w, bool) or not isinstance(w, (int, np.integer)) or w < 1:
            raise InputError(f"steady window must be a positive integer, got {window!r}")
        return False, int(w), None
    if stop.startswith("grains="):
        try:
            g = int(stop[7:])
        except ValueError:
            g = -1
        if g < 1:
            raise InputError(f"stop {stop!r}: expected grains=G with G a positive integer")
        return False, 0, g
    if stop == "budget":
        return False, 0, None
    raise InputError(f"unknown stop rule {stop!r}: expected steady, first-contact, grains=G or budget")


def _check_z(z):
    try:
        zz = np.array(z, dtype=object).ravel()
    except Exception:  # pragma: no cover - exotic input
        zz = None
    if zz is None or zz.size != 4:
        raise InputError(f"the z matrix must have 4 entries z11,z12,z21,z22, got {z!r}")
    vals = [check_zc(v, f"z entry {n}") for n, v in zip(("z11", "z12", "z21", "z22"), zz)]
    return np.array(vals, np.int64).reshape(2, 2)


def _as_mask(base_or_mask, size):
    if isinstance(base_or_mask, (np.ndarray, list)):
        m = as_mask(base_or_mask)
        if not m.any():
            raise InputError("the mask has no base site")
        return m, None
    if size is None:
        raise InputError("give size= (sites along the longer side) with a base")
    base = as_base(base_or_mask)
    return rasterise(base, size), base.name


def _check_options(move, neighbours, batch, seed, stop, window, n_sites, max_moves, max_seconds):
    """Refuse bad run options, in the order the public docstring lists them; returns
    :func:`parse_stop`'s ``(stop_first, window, max_grains)``."""
    if move not in _MOVES:
        raise InputError(f"unknown move set {move!r}: expected down-side or down")
    if neighbours not in (4, 8):
        raise InputError(f"neighbours must be 4 or 8, got {neighbours!r}")
    if isinstance(batch, bool) or not isinstance(batch, (int, np.integer)) or batch < 1:
        raise InputError(f"batch must be a positive integer, got {batch!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise InputError(f"seed must be an integer in [0, 2**64), got {seed!r}")
    parsed = parse_stop(stop, window, n_sites)
    for what, v in (("max_moves", max_moves), ("max_seconds", max_seconds)):
        if v is not None and not (v > 0):
            raise InputError(f"{what} must be positive, got {v!r}")
    if stop == "budget" and max_moves is None and max_seconds is None:
        raise InputError("stop 'budget' needs max_moves or max_seconds")
    return parsed


def _thresholds(zmat_or_zc, binary, mix):
    """The kernel's threshold tables: ``(zmat, zo, zcode, mix_thr)``.

    ``zo[a, b]`` is the threshold of a species-``a`` grain on a species-``b`` top (row and
    column 0: a bare column, which counts as the grain's own species; single species: all
    ``z_c``); ``zcode`` is what ``params`` records and ``mix_thr`` the feed's 32-bit threshold.
    """
    if not binary:
        return None, np.full((3, 3), zmat_or_zc, np.int64), int(zmat_or_zc), np.uint64(0)
    zmat = zmat_or_zc
    if not (isinstance(mix, (int, float, np.integer, np.floating)) and 0.0 <= float(mix) <= 1.0):
        raise InputError(f"mix must be a number in [0, 1], got {mix!r}")
    zo = np.zeros((3, 3), np.int64)
    zo[1:, 1:] = zmat
    zo[1, 0], zo[2, 0] = zmat[0, 0], zmat[1, 1]  # a bare column counts as the grain's own species
    return zmat, zo, zmat.ravel().tolist(), np.uint64(int(round(float(mix) * 2**32)))


def _check_size(mask, zo, neighbours, batch, binary, n_sites):
    """Refuse runs that would not fit in memory, overflow int32 heights, or make a batch too long
    to interrupt; all bounded by the full pile (the largest stable pile), computed once here."""
    L, M = mask.shape
    fp = full_pile_padded(mask, int(zo.max()), neighbours)
    fmax = int(fp.max())
    volume = int(fp.sum(dtype=np.int64))
    # A binary run stacks one byte per grain of the largest stable pile (State.stack).
    stack = (volume + batch * n_sites) / (L * M) if binary else 0.0
    del fp
    check_memory(max(L, M), "binary" if binary else "run", extra_per_site=stack)
    if fmax + batch >= 2**31:
        raise InputError("heights would overflow int32: lower z_c, size or batch")
    if batch - volume > MAX_BATCH_MOVES:
        raise InputError(f"batch {batch:,}: one batch makes at least {batch - volume:,} moves in one uninterruptible "
                         f"kernel call (every grain beyond the full pile's {volume:,} rolls off), more than the limit "
                         f"{MAX_BATCH_MOVES:,} (about 3 s): use a batch of at most {volume + MAX_BATCH_MOVES:,}")


def _grids(mask, neighbours):
    """The kernel's geometry: ``(steps, sites, dirs, offs, cnt_tab)`` on the padded flat grid
    (``steps``: 0 on sinks, else the steps that exist from the site, :func:`lattice.masks.steps_grid`)."""
    sel_dir, cnt_tab = _tables(neighbours)
    # Unsigned offsets (two's complement) so that flat indices are uint64: numba then skips the
    # negative-index wraparound test on every array access of the hot loop.
    dirs = _dirs(mask.shape[1], neighbours).astype(np.uint64)
    offs = dirs[sel_dir]
    steps = steps_grid(mask).ravel()
    # int32 site indices while they fit (4 bytes a base site, not 8).
    sites = np.flatnonzero(steps).astype(np.int32 if len(steps) < 2**31 else np.int64)
    return steps, sites, dirs, offs, cnt_tab


def _simulate(mask, zmat_or_zc, *, binary, mix, name, source, move, neighbours, batch, stop, window,
              max_moves, max_seconds, seed, series_every, checkpoint, checkpoint_every, progress):
    L, M = mask.shape
    n_sites = int(mask.sum())
    stop_first, win, max_grains = _check_options(move, neighbours, batch, seed, stop, window, n_sites, max_moves,
                                                 max_seconds)
    k_series = n_sites if series_every is None else int(series_every)
    if k_series < 1:
        raise InputError(f"series_every must be a positive integer, got {series_every!r}")
    src = parse_source(source, mask)
    W = M + 2
    src_flat = RAIN if src == RAIN else (src[0] + 1) * W + src[1] + 1
    zmat, zo, zcode, mix_thr = _thresholds(zmat_or_zc, binary, mix)
    zd = np.vectorize(diagonal_threshold, otypes=[np.int64])(zo)
    _check_size(mask, zo, neighbours, batch, binary, n_sites)
    params = {
        "base": name, "shape": [L, M], ("z" if binary else "z_c"): zcode, "species": 2 if binary else 1, "mix": float(mix) if binary else None,
        "source": "centre" if source == "center" else source, "move": move, "neighbours": neighbours,
        "batch": int(batch), "stop": stop,
        "window": win or None, "max_moves": max_moves, "seed": int(seed), "series_every": k_series,
    }
    st = State(mask, zmat, neighbours, batch, src, seed)
    st.series_k = k_series
    steps, sites, dirs, offs, cnt_tab = _grids(mask, neighbours)
    ckpt = Path(checkpoint) if checkpoint is not None else None
    seconds, reason = 0.0, None
    if ckpt is not None and ckpt.exists():
        # A finished run stored in its checkpoint resumes to the same result without rolling.
        seconds, reason = load(ckpt, st, params)
        k_series = st.series_k or k_series  # the period of a series thinned before the interrupt
    series = [tuple(r) for r in st.series]
    final = series
    t_start = time.perf_counter()
    t_ckpt = t_start
    with _deferred_signals(ckpt is not None) as signals:
        reason, final, seconds = _loop(st, params, series, reason, seconds, k_series, max_grains, max_moves,
                                       max_seconds, ckpt, checkpoint_every, progress, signals, t_start, t_ckpt,
                                       (steps, zo, zd, dirs, offs, cnt_tab, neighbours, move == "down-side",
                                        binary, sites, src_flat, int(batch), mix_thr, stop_first, win))
    del sites, steps  # not needed by the final checks, which need room
    if st.series_k != params["series_every"]:
        params = {**params, "series_every_used": st.series_k}  # thinned to stay within MAX_SERIES samples
    return _finish(mask, st, params, final, reason, seconds, binary, zo, neighbours)


def _loop(st, params, series, reason, seconds, k_series, max_grains, max_moves, max_seconds, ckpt, checkpoint_every,
          progress, signals, t_start, t_ckpt, kargs):
    """Kernel calls until a stop reason; returns ``(reason, final series, seconds)``."""
    (steps, zo, zd, dirs, offs, cnt_tab, neighbours, downside, binary, sites, src_flat, batch, mix_thr,
     stop_first, win) = kargs
    final = series
    while reason is None:
        c = st.cnt
        target = (int(c[K.DROPPED]) // k_series + 1) * k_series
        if max_grains is not None:
            target = min(target, max_grains)
        mm = int(c[K.MOVES]) + _CHUNK_MOVES
        if max_moves is not None:
            mm = min(mm, int(max_moves))
        t0 = time.perf_counter()
        code = K.roll(st.h, steps, st.top, st.stack, st.start, st.outflow, zo, zd, dirs, offs, cnt_tab,
                      neighbours, downside, binary, sites, src_flat, batch, mix_thr, st.rng, st.cnt, target, mm,
                      stop_first, win)
        seconds += time.perf_counter() - t0
        dropped = int(c[K.DROPPED])
        sample = (dropped, dropped - int(c[K.LOST]), int(c[K.FOOTPRINT]), int(c[K.LOST]), int(c[K.MOVES]))
        if dropped >= (series[-1][0] + k_series if series else k_series):
            series.append(sample)
            if len(series) > MAX_SERIES:  # samples at k, 2k, ...: keep 2k, 4k, ... and sample every 2k
                series = series[1::2]
                k_series *= 2
                st.series_k = k_series
        if code == K.DONE_FIRST:
            reason = "first-contact"
        elif code == K.DONE_STEADY:
            reason = "steady"
        elif max_grains is not None and dropped >= max_grains:
            reason = "grains"
        elif max_moves is not None and int(c[K.MOVES]) >= max_moves:
            reason = "moves"
        elif max_seconds is not None and time.perf_counter() - t_start >= max_seconds:
            reason = "seconds"
        final = series
        if reason is not None and (not series or series[-1][0] != dropped):
            final = series + [sample]
        now = time.perf_counter()
        if ckpt is not None and (reason is not None or now - t_ckpt >= checkpoint_every):
            # A time budget is not an end: started again, the run goes on from here (so its
            # off-period last sample is not stored).
            end = None if reason == "seconds" else reason
            st.series = np.array(final if end else series, np.int64).reshape(-1, 5)
            save(ckpt, st, params, seconds, end)
            t_ckpt = now
        if signals and reason is None:
            if ckpt is not None:
                st.series = np.array(series, np.int64).reshape(-1, 5)
                save(ckpt, st, params, seconds, None)
            raise Interrupted(signals[0], ckpt, dropped)
        if progress is not None:
            progress(dropped, max_grains, reason)
    return reason, final, seconds


def _finish(mask, st, params, series, reason, seconds, binary, zo, neighbours):
    L, M = mask.shape
    sink = pad(mask)  # built again here, where the kernel's steps grid is gone
    h = st.h.reshape(L + 2, M + 2)
    c = st.cnt
    # Exact integer conservation and the slope invariant: a violation is a bug, not bad input.
    # (One bool temporary at a time: these run at the memory peak of a large run.)
    if int(h.sum(dtype=np.int64)) != int(c[K.DROPPED] - c[K.LOST]) or int(st.outflow.sum()) != int(c[K.LOST]):
        raise RuntimeError("grain conservation violated")
    off = h != 0
    off &= sink.reshape(L + 2, M + 2).view(bool)
    if off.any() or np.any(h > full_pile_padded(mask, int(zo.max()), neighbours)):
        raise RuntimeError("slope invariant violated")
    del off
    height = h[1:-1, 1:-1].copy()
    st.h = None
    ser = np.array(series, np.int64).reshape(-1, 5)
    res = LatticeResult(
        height=height, mask=mask.copy(), outflow=st.outflow.reshape(L + 2, M + 2), params=params,
        grains_dropped=int(c[K.DROPPED]), grains_lost=int(c[K.LOST]), moves=int(c[K.MOVES]),
        first_contact=int(c[K.FIRST]) if c[K.FIRST] >= 0 else None, stop_reason=reason, seconds=seconds,
        series={k: ser[:, n] for n, k in enumerate(("grains", "volume", "footprint", "lost", "moves"))},
    )
    if binary:
        res.top_species = st.top.reshape(L + 2, M + 2)[1:-1, 1:-1].copy()
        res.stack = st.stack
        res.stack_start = st.start[:-1].reshape(L + 2, M + 2)[1:-1, 1:-1].copy()
    return res


_DOC_PARAMS = """
    base : meshes.Base, spec str, shapely.Polygon, or a mask (bool or 0/1 integer ndarray)
        A base (rasterised at ``size``) or a mask from :func:`lattice.rasterise`.
    size : int, optional
        Sites along the longer side; required with a base.
    source : str
        ``"centre"`` (see :func:`lattice.centre_site`), ``"rain"`` (a uniformly random base site
        per batch) or ``"point:X,Y"`` (the site whose cell holds the unit-box point).
    move : {"down-side", "down"}
    neighbours : {4, 8}
    batch : int
        Grains landing on the column at once (the paper's ``N``).
    stop : str
        ``"steady"`` (stop after ``window`` consecutive grains all lost; default window = the
        number of base sites), ``"first-contact"`` (after the batch that lost the first grain),
        ``"grains=G"`` (after ``G`` grains; a batch is never split, so up to ``batch - 1`` more),
        or ``"budget"`` (only the budgets). ``max_moves``/``max_seconds`` stop any rule early,
        checked between batches (``max_seconds``, of this call, between kernel calls, so not
        reproducible; a run stopped by it continues from its checkpoint when started again).
    seed : int
        The SplitMix64 seed; same seed, same bits.
    series_every : int, optional
        Time-series sampling period in grains (default: the number of base sites). At most
        ``MAX_SERIES`` samples are kept: past that the period doubles (every other sample is
        dropped) and ``params["series_every_used"]`` gives the period in the result.
    checkpoint : path, optional
        An ``.npz`` file: resumed from when it exists (same parameters required), rewritten
        atomically every ``checkpoint_every`` seconds and at the end. With a checkpoint, SIGINT
        and SIGTERM (main thread) are handled between kernel calls: the checkpoint is written,
        then :class:`lattice.checkpoint.Interrupted` (a ``KeyboardInterrupt``) is raised.
    progress : callable, optional
        ``progress(grains_dropped, max_grains_or_None, stop_reason_or_None)`` after each kernel call.
"""


#: The options run and run_binary share, forwarded to :func:`_simulate` by name.
_RUN_OPTIONS = ("source", "move", "neighbours", "batch", "stop", "window", "max_moves", "max_seconds", "seed",
                "series_every", "checkpoint", "checkpoint_every", "progress")


def _run_options(args: dict) -> dict:
    """The shared options out of a public wrapper's ``locals()``: one list for both wrappers."""
    return {k: args[k] for k in _RUN_OPTIONS}


def run(base, z_c: int = 2, *, size=None, source="centre", move="down-side", neighbours=4, batch=1, stop="steady",
        window=None, max_moves=None, max_seconds=None, seed=0, series_every=None, checkpoint=None,
        checkpoint_every=60.0, progress=None) -> LatticeResult:
    options = _run_options(locals())
    mask, name = _as_mask(base, size)
    return _simulate(mask, check_zc(z_c), binary=False, mix=None, name=name, **options)


def run_binary(base, z=PAPER_Z, mix: float = 0.5, *, size=None, source="centre", move="down-side", neighbours=4,
               batch=1, stop="steady", window=None, max_moves=None, max_seconds=None, seed=0, series_every=None,
               checkpoint=None, checkpoint_every=60.0, progress=None) -> LatticeResult:
    options = _run_options(locals())
    mask, name = _as_mask(base, size)
    return _simulate(mask, _check_z(z), binary=True, mix=mix, name=name, **options)


run.__doc__ = f"""Single-species rolling-grain pile (the model in :mod:`lattice.automaton`).

    Parameters
    ----------{_DOC_PARAMS}    z_c : int
        Critical height difference, a positive integer.

    Returns
    -------
    LatticeResult
    """

run_binary.__doc__ = f"""Binary (Head-Rodgers) pile: species 1 and 2, thresholds ``z = (z11, z12, z21, z22)``.

    ``z[a][b]`` is the largest slope on which a type-``a`` grain stays on top of a type-``b``
    grain; a bare column counts as the grain's own species. Each grain is species 1 with
    probability ``mix``, i.i.d.

    Parameters
    ----------{_DOC_PARAMS}    z : 4 positive integers
    mix : float in [0, 1]

    Returns
    -------
    LatticeResult
        With ``top_species``, ``stack`` and ``stack_start``.
    """
