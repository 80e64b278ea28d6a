"""All comparisons for one base at one size (``sandpile compare``), and every file they write."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from compare.tables import markdown_table

__all__ = ["METRIC_KEYS", "compare_base", "metrics_markdown"]

#: The scalar metrics ``sandpile compare`` always writes, with their units.
METRIC_KEYS = {
    "height_linf_l1": "grains, max |h - z_c L d_1| at the site centres",
    "height_linf_l1_offset": "grains, the same after the half-site offset z_c/2",
    "height_linf_l2": "grains, max |h - z_c L d_2|",
    "l2_excess_in_wedges_and_oblique": "fraction of z_c L (d_1 - d_2) on reflex-wedge and oblique-edge sites",
    "ridge_hausdorff": "lattice spacings, symmetric Hausdorff to the exact l1 ridges",
    "ridge_mean_distance": "lattice spacings, symmetric mean distance",
    "ridge_precision": "fraction of ridge sites within tau of an exact ridge",
    "ridge_recall": "fraction of exact ridge length within tau of a ridge site",
    "l2_ridge_hausdorff": "lattice spacings, against the exact l2 medial axis",
    "fem_ridge_hausdorff": "lattice spacings, against the FEM (l1) ridges on the lattice's cells (fem_mesh grid) "
                           "or a Gmsh mesh of h = a",
    "fem_mesh": "grid: meshes.grid_mesh(base, L), cells cut by both diagonals; gmsh: meshes.mesh(base, 1/L)",
    "outflow_correlation": "Pearson, lattice outflow vs normal-ray prediction per perimeter bin (bin_length long)",
    "bin_length": "base units, the length of one outflow bin (1/16; 1/18 on vicsek:2, on its vertex grid)",
    "outflow_l1": "sum of |p - q| over the perimeter bins (0 equal, 2 disjoint)",
    "outflow_ks": "largest gap of the cumulative outflow along the perimeter",
}


def metrics_markdown(metrics: dict) -> str:
    """The :data:`METRIC_KEYS` of ``metrics`` as a two-column table with their units."""
    rows = [{"metric": k, "value": metrics.get(k), "meaning": v} for k, v in METRIC_KEYS.items()]
    return markdown_table(rows, ["metric", "value", "meaning"])


def _log(progress, msg):
    if progress:
        print(msg, file=sys.stderr, flush=True)


def compare_base(lat, z_c: int, *, seed: int = 0, out_dir=None, progress: bool = False,
                 outflow_grains_per_site: float = 20.0, catalogue=None) -> dict:
    """Heights, ridges and outflow of one lattice; ``metrics.json``, ``report.md`` and figures into ``out_dir``.

    Heights and ridges use the exact maximal pile (``lat.full_pile``, which rain reaches);
    the outflow a rain run to the steady state continued by ``outflow_grains_per_site`` more
    grains per site (:func:`compare.outflow.steady_outflow`).

    Parameters
    ----------
    lat : compare.Lattice
    z_c : int
    out_dir : path, optional
        An existing folder: ``metrics.json`` (every scalar), ``report.md``, ``ridges.png``,
        ``heights.png``, ``outflow.png``. Nothing is written without it.
    catalogue : compare.Catalogue, optional
        Where the exact continuum ridges of the base are kept (a new one by default).

    Returns
    -------
    dict
        Every scalar of :data:`METRIC_KEYS` and more (counts, timings, parameters).
    """
    from compare import figures
    from compare.heights import height_comparison
    from compare.lattice_value import Catalogue
    from compare.outflow import bins_per_unit, outflow_comparison, steady_outflow
    from compare.outputs import write_json
    from compare.ridges import fem_ridge_comparison, ridge_comparison

    cat = catalogue or Catalogue()
    base, size = lat.base, lat.size
    t0 = time.perf_counter()
    out = {"base": base.name, "size": int(size), "z_c": int(z_c), "seed": int(seed)}
    _log(progress, f"[compare] {base.name}: heights (L={size}, z_c={z_c})")
    heights = height_comparison(lat, z_c)
    out.update({k: v for k, v in heights.items() if not isinstance(v, np.ndarray)})
    _log(progress, f"[compare] {base.name}: ridges")
    ridges = ridge_comparison(lat, z_c, continuum_ridges=cat.ridge_pair(base))
    out.update({k: v for k, v in ridges.items() if isinstance(v, (int, float, np.integer, np.floating))})
    _log(progress, f"[compare] {base.name}: FEM ridges (scikit-fem, l1, h = 1/L)")
    fem = fem_ridge_comparison(lat, ridges["ridge_mask"])
    out.update({k: v for k, v in fem.items() if isinstance(v, (int, float, str, np.integer, np.floating))})
    _log(progress, f"[compare] {base.name}: outflow under rain")
    flow, rain, _ = steady_outflow(lat, z_c, seed=seed, grains_per_site=outflow_grains_per_site)
    # Bins on the vertex grid (compare.outflow.bins_per_unit: 1/16, 1/18 on vicsek:2), as in reproduce.
    outflow = outflow_comparison(lat, flow, bin_sites=size / bins_per_unit(base))
    out.update({k: v for k, v in outflow.items() if isinstance(v, (int, float, np.integer, np.floating))})
    out["rain_reached_full_pile"] = bool(np.array_equal(rain.height, heights["height"]))
    out["seconds"] = time.perf_counter() - t0
    if out_dir is not None:
        d = Path(out_dir)
        write_json(d / "metrics.json", out, drop_arrays=True)
        figures.plot_ridge_overlay(d / "ridges.png", base, ridges["ridge_mask"], size, ridges["ridges_l1_all"],
                                   title=f"{base.name}, L={size}, z_c={z_c}: lattice ridge sites (grey), "
                                         f"exact l1 ridges (red), l2 (blue dotted)", ridges_l2=ridges["ridges_l2_all"])
        figures.plot_height_difference(d / "heights.png", base, heights, size, title=f"{base.name}, L={size}, z_c={z_c}")
        figures.plot_outflow(d / "outflow.png", [(base.name, outflow)])
        text = [f"# Lattice against continuum: `{base.name}`, L = {size}, z_c = {z_c}", "",
                "Conventions: spacing a = 1/L, grain height a, z_c plays k = tan(theta); heights in grains, "
                "distances in lattice spacings. Heights and ridges from the exact maximal pile "
                "(`lattice.full_pile`); outflow from rain at steady state "
                f"(rain reached the full pile: {out['rain_reached_full_pile']}).", "",
                metrics_markdown(out), "",
                f"Ridge counts: lattice {out['lattice_junctions']} junctions / {out['lattice_endpoints']} end points; "
                f"exact l1 {out['continuum_junctions']} / {out['continuum_endpoints']}.", "",
                "![ridges](ridges.png)", "", "![heights](heights.png)", "", "![outflow](outflow.png)", ""]
        (d / "report.md").write_text("\n".join(text))
    return out
