r"""Outflow under rain at steady state: lattice sinks against the continuum drainage prediction.

Continuum prediction. At steady state every grain rolls down the pile's steepest descent,
which on the critical-slope surface is the straight ray to the nearest boundary point (the
inward normal ray, read backwards). So the outflow density at a boundary point :math:`s` is
the rain collected along its normal ray up to the ridge — for uniform rain and a straight
edge, the ray's length — and a reflex corner collects, as an atom, the whole wedge of points
whose nearest boundary point it is:

.. math:: q(s) = \lvert\{x \in \Omega : \pi(x) = s\}\rvert, \qquad \int_{\partial\Omega} q = |\Omega|,

:math:`\pi` the nearest-point map. For isotropic sand (``norm="l2"``) :math:`\pi` is Euclidean;
the automaton's pile is :math:`z_c d_1`, whose steepest descent runs to the *taxicab*-nearest
boundary point (``norm="l1"``): the same on axis-parallel edges and at reflex corners (the
taxicab-nearest point of a wedge point is the corner), along the axes next to oblique edges.
The automaton's grains, though, choose at random among their down and sideways moves, and on
a staircase edge at angle :math:`\varphi` the down moves along the two axes occur in the
ratio :math:`1 : \tan\varphi`: their mean drift is the edge's *normal*, so ``l2``, the
inward normal rays, is the default prediction (measured on the disk: L1 distance 0.12 for
``l2`` against 0.53 for ``l1`` at 8-site bins). It is evaluated by mapping the
centres of a fine grid (``oversample`` points per lattice spacing) to their nearest points.

Lattice side. Each sink's outflow is placed at the nearest boundary point of its centre.
Both are expressed as a perimeter coordinate :math:`s` (arc length along the rings in
``base.segments`` order), binned into bins ``bin_sites`` lattice spacings long, normalised to
sum 1, and compared by Pearson correlation, the L1 distance :math:`\sum_b |p_b - q_b|`
(0 equal, 2 disjoint) and the largest gap between the cumulative distributions (robust to the
few-site spreading of the corner atoms by the grains' random walk). Correlation is
meaningless where the prediction is flat (a disk): read the distances there.
"""

from __future__ import annotations

import numpy as np

from compare.conventions import site_centres
from meshes.errors import InputError

__all__ = [
    "bin_centres",
    "bins_per_unit",
    "compare_profiles",
    "continuum_outflow",
    "lattice_outflow",
    "outflow_comparison",
    "perimeter_bins",
    "perimeter_coordinate",
    "steady_outflow",
]


def _nearest_t(pts, a, d, norm):
    # Parameter of the nearest point on a + t d (t in [0, 1]): projection for l2; for l1 the
    # convex piecewise-linear |a + t d - p|_1 is least at an end or where a coordinate matches.
    if norm == "l2":
        return np.clip(np.einsum("ij,ij->i", pts - a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    cand = [np.zeros(len(pts)), np.ones(len(pts))]
    for c in (0, 1):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(d[:, c] != 0, (pts[:, c] - a[:, c]) / np.where(d[:, c] != 0, d[:, c], 1.0), 0.0)
        cand.append(np.clip(t, 0.0, 1.0))
    cand = np.stack(cand, axis=1)
    dist = np.abs(a[:, None, :] + cand[..., None] * d[:, None, :] - pts[:, None, :]).sum(axis=-1)
    return cand[np.arange(len(pts)), dist.argmin(axis=1)]


def perimeter_coordinate(base, points, norm: str = "l2") -> np.ndarray:
    """Arc length (along ``base.segments``, rings in order) of each point's nearest boundary point.

    ``norm="l2"``: the Euclidean nearest point (the inward normal ray of isotropic sand);
    ``norm="l1"``: the taxicab nearest point (the steepest descent of the 4-neighbour pile,
    unique except on 45-degree edges, where the lowest parameter is taken).
    """
    from continuum import nearest_segment

    if norm not in ("l1", "l2"):
        raise InputError(f"norm must be l1 or l2, got {norm!r}")
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        return np.empty(0)
    _, k = nearest_segment(base, pts, norm)
    seg = base.segments
    a, b = seg[k, 0], seg[k, 1]
    ln = np.hypot(*(seg[:, 1] - seg[:, 0]).T)
    start = np.concatenate([[0.0], np.cumsum(ln)[:-1]])
    return start[k] + _nearest_t(pts, a, b - a, norm) * ln[k]


def _histogram(s, edges, weights=None):
    # Bins are centred on the edges' grid points (the bin b covers [e_b - w/2, e_b + w/2) cyclically
    # along the perimeter), so that a corner at a multiple of the bin length sits in the middle of
    # a bin and its atom is not split by round-off between two.
    w = edges[1] - edges[0]
    per = edges[-1]
    q, _ = np.histogram((np.asarray(s) + 0.5 * w) % per, bins=edges, weights=weights)
    return q


def bin_centres(edges) -> np.ndarray:
    """Perimeter coordinates of the bins' centres (see the cyclic shift in the binning)."""
    return np.asarray(edges[:-1], dtype=float)


def bins_per_unit(base, target: int = 16) -> int:
    """Outflow bins per base unit, shared by ``compare`` and ``reproduce``: ``target``, or where the
    base has an integer form of denominator ``D <= target``, the least multiple of ``D`` that is
    at least ``target`` (so bins sit on the vertex grid: 18 on vicsek:2, D = 9).

    Bins are ``1 / bins_per_unit(base)`` base units long; every output quoting an outflow number
    states this length beside it.
    """
    d = base.integer.denominator if base.integer is not None else None
    if d is None or d > target:
        return int(target)
    return int(d * -(-target // d))


def perimeter_bins(base, size: int, bin_sites: float = 4.0) -> np.ndarray:
    """Bin edges along the perimeter, about ``bin_sites`` lattice spacings long each.

    The bins are used cyclically shifted by half a bin: bin ``b`` is centred at ``edges[b]``.
    """
    if bin_sites <= 0:
        raise InputError(f"bin length must be positive, got {bin_sites}")
    per = base.perimeter
    n = max(1, int(round(per * size / bin_sites)))
    return np.linspace(0.0, per, n + 1)


def continuum_outflow(base, edges, oversample: int = 4, size: int = 128, norm: str = "l2") -> np.ndarray:
    """Predicted fraction of the rain leaving through each perimeter bin (sums to 1).

    Parameters
    ----------
    base : meshes.Base
    edges : ndarray
        Bin edges along the perimeter (:func:`perimeter_bins`).
    oversample, size : int
        The drainage map is sampled at the centres of a ``oversample * size`` square grid.
    norm : {"l1", "l2"}
        Whose steepest descent drains the pile: ``l1`` the automaton's continuum limit,
        ``l2`` the inward normal rays (isotropic sand, and the automaton's mean drift).
    """
    import lattice

    n = int(oversample) * int(size)
    mask = lattice.rasterise(base, n, check=False)
    s = perimeter_coordinate(base, site_centres(n)[mask], norm)
    q = _histogram(s, edges)
    return q / max(q.sum(), 1)


def lattice_outflow(base, outflow, size: int, edges) -> np.ndarray:
    """Fraction of the lattice outflow leaving through each perimeter bin (sums to 1).

    Parameters
    ----------
    outflow : ndarray, shape (L+2, M+2) or (L, M)
        Grains lost per sink; padded (``lattice.LatticeResult.outflow``: entry ``[i+1, j+1]``
        is site ``(i, j)``) or not.
    """
    out = np.asarray(outflow)
    L = int(size)
    c = site_centres(L, (out.shape[0], out.shape[1]))
    if out.shape[0] == L + 2:
        c = c - 1.0 / L  # padded: index i+1 is site i
    sel = out > 0
    if not sel.any():
        raise InputError("the lattice run lost no grain: no outflow to compare")
    s = perimeter_coordinate(base, c[sel])
    p = _histogram(s, edges, out[sel].astype(float))
    return p / p.sum()


def compare_profiles(p, q) -> dict:
    """Pearson correlation, L1 distance and largest cumulative gap of two binned distributions."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    if p.shape != q.shape or len(p) < 2:
        raise InputError("profiles must have the same length >= 2")
    sp, sq = p.std(), q.std()
    corr = float(np.mean((p - p.mean()) * (q - q.mean())) / (sp * sq)) if sp > 0 and sq > 0 else float("nan")
    ks = float(np.abs(np.cumsum(p) - np.cumsum(q)).max())
    return {"outflow_correlation": corr, "outflow_l1": float(np.abs(p - q).sum()), "outflow_ks": ks}


def outflow_comparison(lat, outflow, bin_sites: float = 8.0, oversample: int = 4, norm: str = "l2") -> dict:
    """Bin the lattice outflow on ``lat`` (a :class:`compare.Lattice`) and the continuum prediction
    along the perimeter and compare them.

    Returns
    -------
    dict
        ``outflow_correlation``, ``outflow_l1``, ``outflow_ks``, ``bin_sites`` (lattice spacings),
        ``bin_length`` (base units, ``bin_sites / size``), ``norm``, and arrays ``edges``,
        ``lattice``, ``continuum`` (fractions per bin), ``active_sinks`` (sinks that lost a grain).
    """
    base, size = lat.base, lat.size
    edges = perimeter_bins(base, size, bin_sites)
    p = lattice_outflow(base, outflow, size, edges)
    q = continuum_outflow(base, edges, oversample, size, norm)
    out = compare_profiles(p, q)
    out.update(bin_sites=float(bin_sites), bin_length=float(bin_sites) / size, norm=norm, edges=edges, lattice=p, continuum=q,
               active_sinks=int((np.asarray(outflow) > 0).sum()))
    return out


def steady_outflow(lat, z_c: int, *, seed: int = 0, grains_per_site: float = 20.0, move="down-side"):
    """Rain to the steady state, then ``grains_per_site`` more grains per base site: their outflow.

    One run in two pieces (:func:`compare.pieces.run_in_pieces`): the second piece goes on
    from the first's state, so the difference of their outflows is the outflow of the extra
    grains alone, and no grain is rolled twice.

    Returns
    -------
    outflow : ndarray of int64, shape (L+2, L+2)
        Padded, like ``lattice.LatticeResult.outflow``.
    result : lattice.LatticeResult
        The state at the end (``grains_dropped`` counts both pieces).
    steady : lattice.LatticeResult
        The state when the steady state was reached (the first piece).
    """
    from compare.pieces import run_in_pieces

    extra = int(np.ceil(grains_per_site * lat.n_sites))
    first, second = run_in_pieces(lat.mask, ["steady", lambda r: f"grains={r.grains_dropped + extra}"], z=z_c,
                                  source="rain", seed=seed, move=move)
    return second.outflow - first.outflow, second, first
