"""``report.md`` of ``sandpile reproduce``: the summary's rows as tables, the tolerances and claims of
:mod:`compare.claims` as text. Every number here comes from the summary or from :mod:`compare.claims`.
"""

from __future__ import annotations

from compare import claims as C
from compare.tables import fmt, markdown_table as table

__all__ = ["SECTIONS", "report_markdown"]


def _figs(s, key):
    return [f"![{n}]({n})\n" for n in s["figures"].get(key, ()) if n.endswith((".png", ".gif"))]


def _claims(s, cfg) -> list[str]:
    """The paper's claims, each with its verdict per base (:mod:`compare.claims`)."""
    verdict = {True: "holds", False: "**does not hold**", None: "undecided"}
    out = ["## The paper's claims on the paper's base", "",
           f"Each claim of Vandewalle & D'hulst tested on `{s['paper_base']}` (Figure 1d) and beside it on the other "
           "bases measured; the test and its threshold are in `compare.claims`.", ""]
    for c in C.CLAIMS:
        rows = [r for r in s["claims"] if r["claim"] == c.key]
        if not rows:
            continue
        out += [f"- **{c.key}** ({c.where}): *\"{c.paper}\"*. Test: {c.test}."]
        out += [f"  - `{r['base']}`: {verdict[r['holds']]}: {r['evidence']}." for r in rows]
    return out + [""]


def _screening_tables(s) -> list[str]:
    out = []
    for st in s["screening"]["studies"]:
        cols = [f"G={g:g}" for g in st["grains_per_site"]]
        for q, label in (("active_fraction", "active perimeter fraction"), ("footprint_fraction", "footprint fraction")):
            rows = [{"z_c": z, **{c: f"{fmt(m)} ± {fmt(e)}" for c, m, e in zip(cols, st[q][a], st[f"{q}_std"][a])}}
                    for a, z in enumerate(st["zcs"])]
            out += [f"{st['base']} (L = {st['size']}, {len(st['seeds'])} seeds), {label}, mean ± s.d.; rows z_c, "
                    "columns G grains dropped per base site:", "", table(rows, ["z_c"] + cols)]
    return out


def _intro(s, cfg) -> list[str]:
    """The title and the conventions."""
    return [
        f"# Sandpiles on fractal bases: lattice against continuum ({s['mode']} run, "
        f"{s['seconds']['total']:.0f} s)", "",
        "Conventions (`compare.conventions`): lattice spacing a = 1/L in base units (bounding box's longer side 1), "
        "site (i, j) centred at ((i+1/2)a, (j+1/2)a), one grain is a = 1/L high, so z_c plays k = tan(theta) and the "
        "4-neighbour automaton's continuum limit is h = k d_1 (taxicab distance). Sinks sit half a site outside "
        "the polygon: on a lattice-aligned base the maximal pile is exactly z_c L d_1 of the polygon grown by "
        "half a site, i.e. z_c (L d_1 + 1/2) next to edges and z_c (L d_1 + 1) in reflex-corner wedges. "
        f"Heights in grains, distances in lattice spacings unless stated. The paper's base (Figure 1d) is "
        f"`{s['paper_base']}`; `vicsek:3` has the same dimension ln5/ln3.", "",
    ]


def _fig1(s, cfg) -> list[str]:
    """Figure 1: the bases' ridge networks."""
    return [
        "## Figure 1: bases and their ridge networks", "", *_figs(s, "fig1"),
        "Lattice ridge sites (grey) of the maximal pile at z_c = 2 against the exact l1 ridges (red, the "
        "automaton's limit) and the exact l2 medial axis (blue dotted, isotropic sand). The disk shows the "
        "lattice anisotropy: its l1 pile is a pyramid (ridges on the diagonals), its l2 pile a cone (no ridge).", "",
        table(s["fig1"], ["base", "L", "ridge_hausdorff", "ridge_mean_distance", "ridge_precision", "ridge_recall",
                          "lattice_junctions", "continuum_junctions", "lattice_endpoints", "continuum_endpoints",
                          "l2_ridge_hausdorff", "l2_ridge_precision", "l2_ridge_recall"]),
    ]


def _ridge_convergence(s, cfg) -> list[str]:
    """Ridge networks as L grows, against the exact and the FEM ones."""
    return [
        "## Ridge networks as L grows", "",
        f"Tolerances (`compare.claims`, asserted in tests/test_compare_ridges.py): on lattice-aligned bases "
        f"Hausdorff <= sqrt(2)/2 + 1/16 = {C.RIDGE_HALF_DIAGONAL:.3f} spacings and precision = recall = 1 at "
        "tau = 1 spacing (the pile is exactly the grown polygon's l1 surface, so each ridge passes within half a "
        "site diagonal of a ridge site); minkowski:2, whose weak crests along knight directions are marked every "
        f"other column, within sqrt(5) + 1/16 = {C.RIDGE_KNIGHT:.2f} spacings. In base units these bounds shrink "
        "like 1/L (column hausdorff_base_units).", "",
        table(s["ridge_convergence"], ["base", "L", "ridge_hausdorff", "hausdorff_base_units", "ridge_mean_distance",
                                       "ridge_precision", "ridge_recall", "lattice_junctions", "continuum_junctions",
                                       "lattice_endpoints", "continuum_endpoints"]),
        "Against the FEM ridges (scikit-fem `hopf-lax`, l1, gradient turn > 30 degrees; "
        "`compare.ridges.fem_ridge_comparison`) on the lattice's own cells cut by both diagonals "
        "(`meshes.grid_mesh(base, L)`, column fem_mesh = grid) where the base is integer and axis-parallel "
        "and L a multiple of its denominator, else on a Gmsh mesh of h = a. On the grid the l1 pile's kinks "
        f"along grid lines and diagonals are mesh edges: tolerance {C.RIDGE_HALF_DIAGONAL:.3f} spacings "
        f"(tests/test_fem_grid.py), {C.FEM_RIDGE_SLOPE_HALF:.2f} on lshape, whose slope-1/2 crests (between the "
        "reflex corner's wedge and a side) cross the cells. minkowski:2 has such crests at many corners and the "
        "FEM misses short pieces of them: not asserted.", "",
        table(s["ridge_convergence"], ["base", "L", "fem_mesh", "fem_ridge_hausdorff", "fem_ridge_mean_distance",
                                       "fem_ridge_precision", "fem_ridge_recall", "fem_junctions", "fem_endpoints",
                                       "fem_nodes", "fem_seconds"]),
    ]


def _fig5(s, cfg) -> list[str]:
    """Figure 5: the ridge network at z_c = 2, rain and centre source."""
    return [
        "## Figure 5: the ridge network at z_c = 2", "", *_figs(s, "fig5"),
        "Rain to the steady state (rain_grains grains; rain_is_full_pile: the steady pile equals the maximal "
        "pile) and a centre source of centre_grains grains. The active perimeter fraction is the fraction of "
        "perimeter sinks that received grains (rain: during the extra grains at steady state).", "",
        table(s["fig5"], ["base", "L", "rain_grains", "rain_is_full_pile", "ridge_hausdorff", "ridge_precision",
                          "ridge_recall", "lattice_junctions", "continuum_junctions", "lattice_endpoints",
                          "continuum_endpoints", "centre_grains", "centre_active_perimeter_fraction",
                          "centre_footprint_fraction", "rain_active_perimeter_fraction"]),
    ]


def _pile3d(s, cfg) -> list[str]:
    """Figure 2: the lit 3-D view."""
    return [
        "## Figure 2: the pile in 3-D", "", *_figs(s, "pile3d"),
        f"Hillshaded surface (matplotlib LightSource, light from the west, `compare.pile3d`) drawn from a "
        f"{s['pile3d']['shape'][0]} x {s['pile3d']['shape'][1]} field (downsampled by {s['pile3d']['step']}): "
        "the centre-fed pile with its lattice ridge sites, and the binary pile coloured by its top species.", "",
    ]


def _growth(s, cfg) -> list[str]:
    """growth.gif: the pile in time."""
    gr = s["growth"]
    return [
        "## Growth in time", "", *_figs(s, "growth"),
        f"`growth.gif`: {gr['frames']} frames of {gr['width']} x {gr['height']} pixels, {gr['bytes']} bytes, "
        f"one every {gr['grains_per_frame']} grains on `{gr['base']}` (L = {gr['L']}) at z_c = "
        f"{', '.join(map(str, gr['zcs']))} side by side; perimeter sinks light up (red) as they first receive a "
        "grain. Final active perimeter fractions: "
        + ", ".join(f"z_c = {z}: {a:.3f}" for z, a in zip(gr["zcs"], gr["final_active_fraction"])) + ".", "",
    ]


def _heights(s, cfg) -> list[str]:
    """Heights: orders over L, the l2 excess."""
    return [
        "## Heights", "",
        "Order of max|h a - z_c d_1| (continuum units) against a, fitted over the sizes; the grain error stays "
        "between grains_min and grains_max, so the order can be off 1 by at most log(max/min)/log(L_max/L_min). "
        "Against l2 the excess z_c L (d_1 - d_2) lies on reflex-wedge and oblique-edge sites (excess_located = 1, "
        "excess_max_axis = 0 to round-off).", "",
        table(s["heights"], ["base", "sizes", "order", "grains_min", "grains_max", "linf_l2_grains", "excess_located",
                             "excess_max_axis"]),
        *_figs(s, "heights"),
    ]


def _outflow(s, cfg) -> list[str]:
    """Outflow under rain against the normal-ray prediction."""
    return [
        "## Outflow under rain", "",
        f"Lattice outflow per sink (rain at steady state, continued by {cfg.outflow_grains_per_site:g} grains per "
        "site) against the continuum prediction (each base point drains along its normal ray; reflex corners "
        "collect their wedge as an atom), binned along the perimeter in bins bin_length base units long, centred "
        "on the vertex grid so no corner atom is split by a bin edge; fixed in base units, so the comparison "
        "converges with L (the grains' random walk spreads a corner atom over O(sqrt(L)) sites, a vanishing "
        "length). Bounds asserted in tests (`compare.claims.OUTFLOW_CORRELATION`): "
        + ", ".join(f"correlation > {v} ({b} L={L}, bins 1/{n})" for (b, n, L), v in C.OUTFLOW_CORRELATION.items())
        + f", KS < {C.OUTFLOW_KS}. On the disk the prediction is flat and correlation is meaningless: read L1 and "
        "KS.", "",
        table(s["outflow"], ["base", "L", "bin_length", "bin_sites", "correlation", "l1", "ks", "active_sinks"]),
        *_figs(s, "outflow"),
    ]


def _screening(s, cfg) -> list[str]:
    """Point source: active perimeter and footprint against z_c, the cone at first contact."""
    return [
        "## Point source and screening", "", *_figs(s, "screening"),
        "Active perimeter fraction and footprint of a centre-fed pile at fixed sand per site against z_c, mean "
        "and sample standard deviation over seeds (one run per z_c and seed, read at each G):", "",
        table(s["screening"]["at_fixed_grains"], ["base", "L", "z_c", "grains_per_site", "active_fraction",
                                                   "active_fraction_std", "footprint_fraction",
                                                   "footprint_fraction_std", "volume_fraction", "seeds"]),
        *_screening_tables(s),
        "Pile at first contact against the inscribed l1 cone z_c (n_0 - |p - p_0|_1)^+ (n_0: the source's taxicab "
        f"distance to the nearest sink). With `down` moves the pile is the cone plus at most {C.CONE_DOWN_EXCESS} "
        "grain per site (asserted); with `down-side` moves grains also roll sideways, the pile spreads before "
        "it touches (volume ratio > 1).", "",
        table(s["screening"]["cone"], ["base", "L", "move", "cone_linf", "cone_mean_abs", "cone_volume_ratio",
                                       "cone_jaccard", "first_contact", "cone_first_contact"]),
    ]


def _segregation(s, cfg) -> list[str]:
    """Figure 6: binary piles, valleys against ridges."""
    return [
        "## Figure 6: binary piles, z = " + ",".join(map(str, cfg.binary_z)), "", *_figs(s, "segregation"),
        "Species-1 (the steeper, 'brown') top fraction on covered valley sites (reflex-corner wedges, i.e. the "
        "holes' and pockets' corners too) and ridge sites (ridges of the base's maximal pile, grown by one site), "
        "mean and spread over seeds; contrast = valley - ridge, t its t statistic over seeds, p_t the two-sided "
        "t-test p-value and p_flip the exact sign-flip p-value (`compare.segregation.sign_test`; distribution-free "
        "but p_flip >= 2/2^n with n seeds). The paper: valleys dark "
        "(species 1), ridges white: a positive contrast. all_covered is the species-1 fraction over every covered "
        "site (the baseline), footprint the covered fraction of the base; valley_sites and ridge_sites count the "
        "covered region sites of the first seed.", "",
        table(s["segregation"], ["base", "L", "source", "valley", "valley_std", "ridge", "ridge_std", "contrast",
                                 "contrast_std", "t", "p_t", "p_flip", "seeds", "seeds_run", "valley_sites", "ridge_sites",
                                 "all_covered", "footprint"]),
    ]


def _convergence(s, cfg) -> list[str]:
    """Continuum solvers: fitted orders and every level."""
    return [
        "## Continuum solvers: speed against error", "",
        "scikit-fem on Gmsh meshes (mesh = gmsh) or on the integer grid's cells cut by both diagonals (mesh = "
        "grid, `meshes.grid_mesh`, h = the cell side), h halved per level; errors of h against "
        "`continuum.exact_distance`, ridge Hausdorff against `continuum.exact_ridges` (continuum.convergence). "
        "Fitted orders (slope of log error against log h):", "",
        table(s["convergence"]["orders"], ["base", "norm", "mesh", "method", "order_linf", "order_l2",
                                           "order_ridges"]),
        table(s["convergence"]["rows"], ["base", "norm", "mesh", "method", "h", "nodes", "linf",
                                         "linf_nodes", "l2", "ridge_hausdorff", "solve_seconds"]),
        *_figs(s, "convergence"),
    ]


def _timing(s, cfg) -> list[str]:
    """Wall and CPU time per section, in this process and in the background one."""
    bg = s.get("background_seconds", {})
    return [
        "## Time per section", "",
        "Two processes share the work (`compare.background`): figures, convergence studies, FEM ridge comparisons "
        "and the steady-rain runs are queued, and a second process takes them while the main one goes on. `seconds`: wall time of the "
        "section in the main process (with the queued calls it ran meanwhile); `background_seconds`: wall time of "
        "the section's calls that the second process ran; `cpu_seconds`: CPU time of both. `finish`: the main "
        "process running what was left in the queue and waiting for the rest. `total` is the wall time of the "
        "whole run, `cpu_seconds` there the CPU time of both processes (a shared machine stretches the wall time, "
        "not the CPU time).", "",
        table([{"section": k, "seconds": v, "background_seconds": bg.get(k), "cpu_seconds": s["cpu_seconds"].get(k)}
               for k, v in s["seconds"].items()], ["section", "seconds", "background_seconds", "cpu_seconds"]),
    ]


#: The report's sections in order, each ``(summary, config) -> lines``.
SECTIONS = (_intro, _claims, _fig1, _ridge_convergence, _fig5, _pile3d, _growth, _heights,
            _outflow, _screening, _segregation, _convergence, _timing)


def report_markdown(s: dict, cfg) -> str:
    """The whole report as markdown text: the sections of :data:`SECTIONS` in order."""
    return "\n".join(line for section in SECTIONS for line in section(s, cfg)) + "\n"
