r"""Point source and screening: the pile at first contact against the inscribed cone, and how
much of the perimeter a centre-fed pile reaches as :math:`z_c` and the grains dropped vary.

The inscribed cone. A pile fed at :math:`x_0` whose slope is critical everywhere is the cone
:math:`k\,(d(x_0) - \lVert x - x_0\rVert)^+`; it first touches the boundary when its radius is
the distance from :math:`x_0` to the boundary. For the 4-neighbour automaton the consistent
norm is :math:`\ell_1` (a diamond), and with the half-site offset of
:mod:`compare.conventions` the lattice cone in grains is

.. math:: C_p = z_c\,\bigl(n_0 - \lVert p - p_0\rVert_1\bigr)^+, \qquad n_0 = L\,d_1(c_{p_0}) + \tfrac12
          \ (\text{exactly: the source's taxicab distance to the nearest sink}).

Screening. The paper: with a high angle of repose the pile stays small and its avalanches
die in the valleys nearest the centre, so only part of the fractal perimeter takes part; with
a low angle the whole perimeter does. As numbers: the *active perimeter fraction* (perimeter
sinks that received a grain) and the pile's extent (footprint and volume as fractions of the
base and of the full pile) after :math:`G` grains per base site, for several :math:`z_c`.
"""

from __future__ import annotations

import numpy as np

from meshes.errors import InputError

__all__ = ["SCREENING_KEYS", "cone_comparison", "inscribed_cone", "screening_study"]


def inscribed_cone(lat, z_c: int, source) -> np.ndarray:
    """The lattice's inscribed :math:`\\ell_1` cone (grains) about the site ``source`` of ``lat``."""
    mask = lat.mask
    i0, j0 = source
    if not mask[i0, j0]:
        raise InputError(f"cone source {source} is off the base")
    n0 = int(lat.full_pile(1)[i0, j0])
    i, j = np.indices(mask.shape)
    cone = z_c * np.maximum(0, n0 - np.abs(i - i0) - np.abs(j - j0))
    return np.where(mask, cone, 0).astype(np.int64)


def cone_comparison(lat, z_c: int, *, seed: int = 0, move: str = "down-side") -> dict:
    """Run a centre source on ``lat`` to first contact and compare the pile with the inscribed cone.

    Returns
    -------
    dict
        ``cone_linf`` and ``cone_mean_abs`` (grains, over the cone's footprint), ``cone_volume_ratio``
        (pile volume / cone volume), ``cone_jaccard`` (overlap of the footprints),
        ``first_contact`` (grains), ``cone_first_contact`` (the cone's volume: what the
        grains at first contact would be if every grain stayed), and arrays ``height``, ``cone``.
    """
    import lattice

    res = lat.run(z_c, source="centre", stop="first-contact", seed=seed, move=move)
    if res.first_contact is None:  # a budget cut the run short: there is no pile at first contact to compare
        raise RuntimeError(f"centre source on {lat.name!r} stopped ({res.stop_reason}) before first contact")
    src = lattice.centre_site(res.mask)
    cone = inscribed_cone(lat, z_c, src)
    h = res.height.astype(np.int64)
    foot = cone > 0
    a, b = h > 0, foot
    return {
        "cone_linf": int(np.abs(h - cone)[foot].max()),
        "cone_mean_abs": float(np.abs(h - cone)[foot].mean()),
        "cone_volume_ratio": float(h.sum() / cone.sum()),
        "cone_jaccard": float((a & b).sum() / (a | b).sum()),
        "first_contact": int(res.first_contact),
        "cone_first_contact": int(cone.sum()),
        "height": h,
        "cone": cone,
        "mask": res.mask,
    }


#: The observables of :func:`screening_study`, each shaped (z_c, G) as a mean and a spread over seeds.
SCREENING_KEYS = ("active_fraction", "footprint_fraction", "volume_fraction", "lost_fraction")


def screening_study(lat, zcs=(1, 2, 3, 4), grains_per_site=(1, 2, 4, 8, 16, 32), *, seeds=(0,),
                    move: str = "down-side", progress=None) -> dict:
    """Centre source on ``lat``: active perimeter fraction and extent against :math:`z_c` and grains per site.

    One run per (z_c, seed), read after every ``G`` of ``grains_per_site`` (increasing) by
    :func:`compare.pieces.run_in_pieces`: the state after G grains is the same as a run
    stopped there, and no grain is rolled twice.

    Returns
    -------
    dict
        ``zcs``, ``grains_per_site``, ``seeds`` and, shaped (len(zcs), len(grains_per_site)):
        the mean over seeds of ``active_fraction``, ``footprint_fraction``, ``volume_fraction``
        (of the full pile), ``lost_fraction`` (of the grains dropped), and their sample
        standard deviations ``<key>_std`` (NaN with one seed); ``per_seed`` (seeds first).
    """
    from compare.pieces import run_in_pieces

    n = lat.n_sites
    Gs = [max(1, int(round(g * n))) for g in grains_per_site]
    if any(b <= a for a, b in zip(Gs, Gs[1:])):
        raise InputError(f"grains_per_site must increase, got {list(grains_per_site)}")
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise InputError("screening_study needs at least one seed")
    per = np.zeros((len(seeds), len(zcs), len(Gs), len(SCREENING_KEYS)))
    for a, z in enumerate(zcs):
        full = float(lat.full_pile(z).sum())
        for k, seed in enumerate(seeds):
            stops = [f"grains={G}" for G in Gs]
            for b, r in enumerate(run_in_pieces(lat.mask, stops, z=z, source="centre", seed=seed, move=move)):
                per[k, a, b] = (r.active_perimeter_fraction, r.footprint / n, r.volume / full,
                                r.grains_lost / max(1, r.grains_dropped))
                if progress:
                    progress()
    out = {key: per[..., q].mean(axis=0) for q, key in enumerate(SCREENING_KEYS)}
    for q, key in enumerate(SCREENING_KEYS):
        out[f"{key}_std"] = per[..., q].std(axis=0, ddof=1) if len(seeds) > 1 else np.full(per.shape[1:3], np.nan)
    out.update(zcs=list(map(int, zcs)), grains_per_site=list(map(float, grains_per_site)), size=lat.size,
               base=lat.name, base_sites=n, move=move, seeds=seeds, per_seed=per)
    return out
