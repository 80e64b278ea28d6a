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

from meshes.coerce import as_base
from meshes.errors import InputError

__all__ = ["cone_comparison", "inscribed_cone", "screening_study"]


def inscribed_cone(mask, z_c: int, source) -> np.ndarray:
    """The lattice's inscribed :math:`\\ell_1` cone (grains) about the site ``source``."""
    import lattice

    mask = lattice.as_mask(mask)
    i0, j0 = source
    if not mask[i0, j0]:
        raise InputError(f"cone source {source} is off the base")
    n0 = int(lattice.full_pile(mask, 1)[i0, j0])
    i, j = np.indices(mask.shape)
    cone = z_c * np.maximum(0, n0 - np.abs(i - i0) - np.abs(j - j0))
    return np.where(mask, cone, 0).astype(np.int64)


def cone_comparison(base, size: int, z_c: int, *, seed: int = 0, move: str = "down-side") -> dict:
    """Run a centre source to first contact and compare the pile with the inscribed cone.

    Returns
    -------
    dict
        ``cone_linf`` and ``cone_mean_abs`` (grains, over the cone's footprint), ``cone_volume_ratio``
        (pile volume / cone volume), ``cone_jaccard`` (overlap of the footprints),
        ``first_contact`` (grains), ``cone_first_contact`` (the cone's volume: what the
        grains at first contact would be if every grain stayed), and arrays ``height``, ``cone``.
    """
    base = as_base(base)
    import lattice

    res = lattice.run(base, z_c, size=size, source="center", stop="first-contact", seed=seed, move=move)
    if res.first_contact is None:  # a budget cut the run short: there is no pile at first contact to compare
        raise RuntimeError(f"centre source on {base.name!r} stopped ({res.stop_reason}) before first contact")
    src = lattice.center_site(res.mask)
    cone = inscribed_cone(res.mask, z_c, src)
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


def screening_study(base, size: int, zcs=(1, 2, 3, 4), grains_per_site=(1, 2, 4, 8, 16, 32), *, seed: int = 0,
                    move: str = "down-side", progress=None) -> dict:
    """Centre source: active perimeter fraction and extent against :math:`z_c` and grains per site.

    Returns
    -------
    dict
        ``zcs``, ``grains_per_site`` and, shaped (len(zcs), len(grains_per_site)):
        ``active_fraction``, ``footprint_fraction``, ``volume_fraction`` (of the full pile),
        ``lost_fraction`` (of the grains dropped).
    """
    base = as_base(base)
    import lattice

    mask = lattice.rasterise(base, size)
    n = int(mask.sum())
    shape = (len(zcs), len(grains_per_site))
    out = {k: np.zeros(shape) for k in ("active_fraction", "footprint_fraction", "volume_fraction", "lost_fraction")}
    for a, z in enumerate(zcs):
        full = float(lattice.full_pile(mask, z).sum())
        for b, g in enumerate(grains_per_site):
            G = max(1, int(round(g * n)))
            r = lattice.run(base, z, size=size, source="center", stop=f"grains={G}", seed=seed, move=move)
            out["active_fraction"][a, b] = r.active_perimeter_fraction
            out["footprint_fraction"][a, b] = r.footprint / n
            out["volume_fraction"][a, b] = r.volume / full
            out["lost_fraction"][a, b] = r.grains_lost / max(1, r.grains_dropped)
            if progress:
                progress()
    out.update(zcs=list(map(int, zcs)), grains_per_site=list(map(float, grains_per_site)), size=int(size),
               base_sites=n, move=move)
    return out
