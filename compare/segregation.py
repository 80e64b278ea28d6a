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

from compare.conventions import site_centres
from meshes.coerce import as_base

__all__ = ["segregation_regions", "segregation_study", "species_fractions"]


def segregation_regions(base, mask, size: int, corner_sites: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """Bool maps ``(valley, ridge)`` of the lattice sites (see the module docstring)."""
    import lattice

    from compare.heights import classify_sites
    from compare.lattice_ridges import ridge_sites

    mask = lattice.as_mask(mask)
    c = site_centres(size, mask.shape)
    valley = np.zeros(mask.shape, bool)
    valley[mask] = classify_sites(base, c[mask]) == 1
    rv = base.reflex_vertices
    if len(rv):
        near = np.abs(c[..., None, :] - rv).max(axis=-1).min(axis=-1) <= corner_sites / size
        valley |= near & mask
    ridge = ridge_sites(lattice.full_pile(mask, 1), mask)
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


def segregation_study(base, size: int, z=(5, 4, 3, 3), mix: float = 0.5, *, seeds=(0, 1, 2, 3),
                      grains_per_site: float = 20.0, source: str = "center", progress=None) -> dict:
    """Binary runs over seeds: species-1 surface fractions near valleys and near ridges.

    Returns
    -------
    dict
        ``valley_mean``, ``valley_std``, ``ridge_mean``, ``ridge_std``, ``contrast_mean``
        (valley minus ridge), ``contrast_std`` (sample standard deviations over the seeds whose
        region was covered, ``valley_n``/``ridge_n``/``contrast_n`` of them), ``per_seed`` (list of dicts), the parameters, and
        ``example`` (the first seed's ``top_species``, ``height``, ``section``, ``valley``, ``ridge``).
    """
    base = as_base(base)
    import lattice

    mask = lattice.rasterise(base, size)
    valley, ridge = segregation_regions(base, mask, size)
    G = max(1, int(round(grains_per_site * mask.sum())))
    per, example = [], None
    for s in seeds:
        r = lattice.run_binary(base, z, mix, size=size, source=source, stop=f"grains={G}", seed=int(s))
        f = species_fractions(r.top_species, r.height, valley, ridge)
        f["seed"] = int(s)
        f["footprint_fraction"] = r.footprint / mask.sum()
        per.append(f)
        if example is None:
            src = lattice.center_site(r.mask)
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
    return {
        "valley_mean": vm, "valley_std": vs, "ridge_mean": gm, "ridge_std": gs, "contrast_mean": cm, "contrast_std": cs,
        "valley_n": vn, "ridge_n": gn, "contrast_n": cn,
        "per_seed": per, "z": list(map(int, z)), "mix": float(mix), "size": int(size),
        "grains_per_site": float(grains_per_site), "source": source, "example": example,
    }
