r"""Segregation of a binary (Head–Rodgers) pile: which species tops the valleys, which the ridges.

Regions, on the lattice of the run, among the covered sites (height > 0):

* **valley** sites: those whose Euclidean-nearest boundary point is a reflex corner (the
  corner's wedge, the funnel its valley drains into: :func:`compare.heights.classify_sites`),
  plus the sites within ``corner_sites`` lattice spacings of a reflex corner;
* **ridge** sites: the ridge sites of the base's full pile (:func:`compare.lattice_ridges.ridge_sites`
  on ``full_pile(mask, 1)``: the ridge network the base imposes), grown by one site.

The surface fraction of species :math:`s` in a region is the fraction of its covered sites
whose top grain is :math:`s`. The paper's claim (valleys dark, ridges white, i.e. the
steeper species 1 in the valleys) reads :math:`f_1(\text{valley}) > f_1(\text{ridge})`; its
spread is the standard deviation over seeds. The vertical section along the row through the
source shows whether the stack stratifies (alternating layers) or not.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from meshes.errors import InputError

__all__ = ["segregation_regions", "segregation_study", "sign_test", "species_fractions"]


def segregation_regions(lat, corner_sites: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """Bool maps ``(valley, ridge)`` of the sites of ``lat`` (see the module docstring)."""
    from compare.lattice_ridges import ridge_sites

    mask = lat.mask
    valley = lat.on_base(lat.region == 1, False)
    rv = lat.base.reflex_vertices
    if len(rv):
        from scipy.spatial import cKDTree

        # Chebyshev distance to the nearest reflex corner, by a tree (a fractal has hundreds of them).
        d, _ = cKDTree(rv).query(lat.base_centres, p=np.inf)
        valley |= lat.on_base(d <= corner_sites / lat.size, False)
    ridge = ridge_sites(lat.full_pile(1), mask)
    ridge = ndimage.binary_dilation(ridge, structure=np.ones((3, 3), bool)) & mask & ~valley
    return valley, ridge


def species_fractions(top_species, height, valley, ridge) -> dict:
    """Species-1 surface fraction on covered valley, ridge and all sites (NaN where none is covered)."""
    top = np.asarray(top_species)
    cov = np.asarray(height) > 0

    def frac(region):
        sel = region & cov
        return float((top[sel] == 1).mean()) if sel.any() else float("nan")

    return {"valley": frac(valley), "ridge": frac(ridge), "all": frac(np.ones_like(cov)),
            "covered_valley_sites": int((valley & cov).sum()), "covered_ridge_sites": int((ridge & cov).sum())}


def sign_test(x) -> dict:
    r"""How far the mean of ``x`` (one value per seed) is from 0: t statistic, t-test and sign-flip p-values.

    ``t`` is :math:`\bar x / (s/\sqrt n)`; ``p_t`` its two-sided p-value on :math:`n - 1` degrees
    of freedom (Student's t: assumes normal per-seed values); ``p_flip`` the exact two-sided
    permutation p-value of the mean under random signs (all :math:`2^n` flips, n <= 16), which
    assumes only symmetry but can be no smaller than :math:`2/2^n`. NaN for n < 2; with every
    value the same non-zero number, ``t`` is infinite and ``p_t`` 0.
    """
    # Student's t survival function straight from scipy.special (what scipy.stats.t.sf calls):
    # importing scipy.stats costs more than every segregation run of ``reproduce --quick``.
    from scipy.special import stdtr

    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    n = len(x)
    if n > 16:
        raise InputError(f"sign_test enumerates 2^n sign flips: at most 16 values, got {n}")
    if n < 2:
        return {"t": float("nan"), "p_t": float("nan"), "p_flip": float("nan"), "n": n}
    sd, m = float(x.std(ddof=1)), float(x.mean())
    t = m / (sd / np.sqrt(n)) if sd > 0 else (np.copysign(np.inf, m) if m else float("nan"))
    p_t = float(2 * stdtr(n - 1, -abs(t))) if np.isfinite(t) else (0.0 if m else float("nan"))
    signs = 1 - 2 * ((np.arange(2**n)[:, None] >> np.arange(n)) & 1)
    means = np.abs(signs @ x) / n
    p_flip = float(np.mean(means >= abs(m) - 1e-12))
    return {"t": float(t), "p_t": p_t, "p_flip": p_flip, "n": n}


def segregation_study(lat, z=(5, 4, 3, 3), mix: float = 0.5, *, seeds=(0, 1, 2, 3),
                      grains_per_site: float = 20.0, source: str = "centre", progress=None) -> dict:
    """Binary runs on ``lat`` over seeds: species-1 surface fractions near valleys and near ridges.

    Returns
    -------
    dict
        ``valley_mean``, ``valley_std``, ``ridge_mean``, ``ridge_std``, ``contrast_mean``
        (valley minus ridge), ``contrast_std`` (sample standard deviations over the seeds whose
        region was covered, ``valley_n``/``ridge_n``/``contrast_n`` of them), ``contrast_t`` and
        ``contrast_p_t``, ``contrast_p_flip`` (:func:`sign_test` of the per-seed contrasts), ``per_seed`` (list of dicts), the parameters, and
        ``example`` (the first seed's ``top_species``, ``height``, ``section``, ``valley``, ``ridge``).
    """
    import lattice

    valley, ridge = segregation_regions(lat)
    G = max(1, int(round(grains_per_site * lat.n_sites)))
    per, example = [], None
    for s in seeds:
        r = lat.run_binary(z, mix, source=source, stop=f"grains={G}", seed=int(s))
        f = species_fractions(r.top_species, r.height, valley, ridge)
        f["seed"] = int(s)
        f["footprint_fraction"] = r.footprint / lat.n_sites
        per.append(f)
        if example is None:
            src = lattice.centre_site(r.mask)
            example = {"top_species": r.top_species, "height": r.height, "section": r.section(j=int(src[1])),
                       "section_row": int(src[1]), "valley": valley, "ridge": ridge, "mask": r.mask}
        if progress:
            progress()
    v = np.array([p["valley"] for p in per])
    g = np.array([p["ridge"] for p in per])

    def mean_std(x):
        # Over the seeds whose region was covered at all (their number is returned as ``*_n``);
        # the spread is the sample standard deviation (ddof = 1, as in compare.sweep.stats),
        # NaN when fewer than two seeds count: one value has no spread.
        x = x[np.isfinite(x)]
        mean = float(x.mean()) if len(x) else float("nan")
        return mean, (float(x.std(ddof=1)) if len(x) > 1 else float("nan")), int(len(x))

    (vm, vs, vn), (gm, gs, gn), (cm, cs, cn) = mean_std(v), mean_std(g), mean_std(v - g)
    sig = sign_test(v - g)
    return {
        "valley_mean": vm, "valley_std": vs, "ridge_mean": gm, "ridge_std": gs, "contrast_mean": cm, "contrast_std": cs,
        "valley_n": vn, "ridge_n": gn, "contrast_n": cn, "contrast_t": sig["t"], "contrast_p_t": sig["p_t"],
        "contrast_p_flip": sig["p_flip"],
        "per_seed": per, "z": list(map(int, z)), "mix": float(mix), "size": lat.size, "base": lat.name,
        "grains_per_site": float(grains_per_site), "source": source, "example": example,
    }
