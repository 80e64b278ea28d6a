"""``sandpile reproduce``: the paper's figures and every agreement number, into one folder.

Figure 1 (disk, square, an irregular convex polygon, the fractal base ``vicsek:3`` with its
perimeter of dimension ln5/ln3, each with its ridge network, lattice and continuum overlaid),
Figure 5 (the fractal base's ridge network at z_c = 2), Figure 6 (binary top view, z = 5,4,3,3,
and a vertical section), the screening plot, the outflow comparison, the height difference
maps and the convergence of heights and ridges with L, and a speed-against-error study of the
continuum solvers, all summarised in ``report.md``.
"""

from __future__ import annotations

import csv
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["FULL", "QUICK", "Config", "reproduce"]


@dataclass(frozen=True)
class Config:
    """Sizes and budgets of one ``reproduce`` run."""

    fig1_size: int
    fractal_size: int
    ridge_sizes: dict
    height_sizes: tuple
    outflow_sizes: dict
    screening_size: int
    screening_grains: tuple
    binary_size: int
    binary_seeds: tuple
    binary_grains_per_site: float
    convergence: tuple  # (spec, norm, levels[, mesh "gmsh" | "grid"[, methods]])
    z_c: int = 2


QUICK = Config(
    fig1_size=64, fractal_size=81,
    ridge_sizes={"square": (32, 64), "lshape": (32, 64), "vicsek:2": (54, 108), "minkowski:2": (52, 104)},
    height_sizes=(32, 64, 96, 128),
    outflow_sizes={"square": (32, 64), "lshape": (32, 64), "vicsek:2": (54, 108), "disk": (64,)}, screening_size=81, screening_grains=(1, 4, 16),
    binary_size=81, binary_seeds=(0, 1, 2), binary_grains_per_site=20.0,
    convergence=(("square", "l2", 3), ("lshape", "l1", 3, "gmsh", ("hopf-lax",)),
                 ("lshape", "l1", 3, "grid", ("hopf-lax",))),
)

FULL = Config(
    fig1_size=128, fractal_size=243,
    ridge_sizes={"square": (32, 64, 128), "lshape": (32, 64, 128), "vicsek:2": (54, 108, 216),
                 "minkowski:2": (52, 104, 208), "vicsek:3": (81, 162, 243), "disk": (64, 128, 256),
                 "convex:7:3": (64, 128, 256)},
    height_sizes=(32, 64, 128, 256, 512),
    outflow_sizes={"square": (32, 64, 128, 256), "lshape": (32, 64, 128, 256), "vicsek:2": (54, 108, 216),
                   "disk": (64, 128, 256)}, screening_size=208,
    screening_grains=(1, 2, 4, 8, 16, 32, 64), binary_size=162, binary_seeds=(0, 1, 2, 3, 4, 5),
    binary_grains_per_site=40.0,
    convergence=(("square", "l2", 4), ("square", "l1", 4), ("lshape", "l2", 4), ("vicsek:3", "l2", 4),
                 ("lshape", "l1", 5, "gmsh", ("hopf-lax",)), ("lshape", "l1", 5, "grid", ("hopf-lax",)),
                 ("vicsek:3", "l1", 4, "gmsh", ("hopf-lax",)), ("vicsek:3", "l1", 4, "grid", ("hopf-lax",))),
)

FIG1 = (("disk", "disk"), ("square", "square"), ("convex:7:3", "irregular convex polygon"),
        ("vicsek:3", "fractal base vicsek:3, D = ln5/ln3"))


class _Progress:
    def __init__(self, total: int, enabled: bool):
        self.total, self.n, self.enabled, self.t0 = total, 0, enabled, time.perf_counter()

    def step(self, msg: str):
        self.n += 1
        if self.enabled:
            print(f"[reproduce {self.n}/{self.total} {time.perf_counter() - self.t0:6.1f} s] {msg}",
                  file=sys.stderr, flush=True)


def reproduce(out: Path, quick: bool = False, progress: bool = True, config: Config | None = None) -> dict:
    """Run everything into the folder ``out`` (which must exist); returns the summary numbers.

    ``config`` overrides the sizes of :data:`QUICK` / :data:`FULL` (tests use a tiny one).
    """
    import lattice
    import meshes
    from compare import figures
    from compare.outputs import write_json
    from compare.heights import height_comparison, height_convergence
    from compare.lattice_ridges import ridge_sites
    from compare.outflow import outflow_comparison, steady_outflow
    from compare.report import jsonable, markdown_table
    from compare.ridges import fem_ridge_comparison, ridge_comparison
    from compare.screening import cone_comparison, screening_study
    from compare.segregation import segregation_study
    from continuum import exact_ridges

    cfg = config or (QUICK if quick else FULL)
    out = Path(out)
    z = cfg.z_c
    pr = _Progress(9, progress)
    t_start = time.perf_counter()
    summary: dict = {"mode": "quick" if quick else "full", "z_c": z}
    md: list[str] = []
    ridge_cache: dict = {}

    def ridges_of(spec):
        if spec not in ridge_cache:
            b = meshes.parse_base(spec)
            ridge_cache[spec] = (b, {n: exact_ridges(b, n) for n in ("l1", "l2")})
        return ridge_cache[spec]

    # 1. Figure 1 ---------------------------------------------------------------------------
    pr.step("Figure 1: four bases and their ridge networks")
    panels, rows = [], []
    for spec, title in FIG1:
        base, ref = ridges_of(spec)
        L = cfg.fractal_size if spec.startswith("vicsek") else cfg.fig1_size
        rc = ridge_comparison(base, L, z, continuum_ridges=ref)
        panels.append({"base": base, "ridge_mask": rc["ridge_mask"], "size": L, "ridges": rc["ridges_l1_all"],
                       "ridges_l2": rc["ridges_l2_all"], "title": f"{title}, L={L}"})
        rows.append({"base": spec, "L": L, **{k: v for k, v in rc.items() if np.isscalar(v)}})
    figures.plot_ridge_panels(out / "fig1_bases.png", panels,
                              "Figure 1: perimeter (black), lattice ridge sites of the maximal pile z_c=2 (grey), "
                              "exact l1 ridges (red), exact l2 medial axis (blue dotted)")
    summary["fig1"] = rows

    # 2. Ridge convergence over L -------------------------------------------------------------
    pr.step("ridge networks against the exact ones as L grows")
    conv_rows = []
    for spec, sizes in cfg.ridge_sizes.items():
        base, ref = ridges_of(spec)
        for L in sizes:
            rc = ridge_comparison(base, L, z, continuum_ridges=ref)
            fc = fem_ridge_comparison(base, L, rc["ridge_mask"])
            conv_rows.append({"base": spec, "L": L, **{k: v for k, v in rc.items() if np.isscalar(v)},
                              **{k: v for k, v in fc.items() if np.isscalar(v)},
                              "hausdorff_base_units": rc["ridge_hausdorff"] / L})
    summary["ridge_convergence"] = conv_rows

    # 3. Figure 5: the fractal base's network at z_c = 2 --------------------------------------
    pr.step("Figure 5: ridge network on the fractal base at z_c = 2 (rain and centre source)")
    base, ref = ridges_of("vicsek:3")
    L = cfg.fractal_size
    _, rain = steady_outflow(base, z, L, seed=0)
    rc_rain = ridge_comparison(base, L, z, rain.height, rain.mask, continuum_ridges=ref)
    n_sites = int(rain.mask.sum())
    centre = lattice.run(base, z, size=L, source="center", stop=f"grains={20 * n_sites}", seed=0)
    r_centre = ridge_sites(centre.height, centre.mask)
    figures.plot_ridge_panels(out / "fig5_fractal_ridges.png", [
        {"base": base, "ridge_mask": rc_rain["ridge_mask"], "size": L, "ridges": None, "site_color": "0.35",
         "title": f"lattice ridges, rain to steady state, L={L}"},
        {"base": base, "ridge_mask": rc_rain["ridge_mask"], "size": L, "ridges": rc_rain["ridges_l1_all"],
         "zoom": ((0.0, 0.5), (0.25, 0.75)),
         "title": "left arm: lattice (grey) and exact l1 (red)"},
        {"base": base, "ridge_mask": r_centre, "size": L, "ridges": None, "height": centre.height, "site_color": "0.2",
         "title": f"centre source, {20 * n_sites} grains: pile (orange), ridges"},
    ], f"Figure 5: ridge network of the pile on vicsek:3 at z_c = 2; the centre-fed pile reaches "
       f"{centre.active_perimeter_fraction:.2f} of the perimeter sinks")
    summary["fig5"] = {"L": L, "rain_grains": rain.grains_dropped,
                       "rain_is_full_pile": bool(np.array_equal(rain.height, lattice.full_pile(rain.mask, z))),
                       **{k: v for k, v in rc_rain.items() if np.isscalar(v)},
                       "centre_active_perimeter_fraction": centre.active_perimeter_fraction,
                       "centre_footprint_fraction": centre.footprint / n_sites}

    # 4. Heights -------------------------------------------------------------------------------
    pr.step("heights: lattice maximal pile against z_c d_1 and z_c d_2")
    h_rows = []
    for spec in ("disk", "convex:7:3", "lshape", "vicsek:2", "minkowski:2"):
        b = meshes.parse_base(spec)
        sizes = cfg.height_sizes
        if b.integer is not None and b.integer.denominator > 1:
            den = int(b.integer.denominator)
            s0 = den * -(-24 // den)  # the smallest multiple of the denominator >= 24
            sizes = tuple(s0 * k for k in (1, 2, 3, 4)) if quick else tuple(s0 * k for k in (1, 2, 4, 8))
        hc = height_convergence(b, sizes, z)
        last = height_comparison(b, sizes[-1], z)
        h_rows.append({"base": spec, "sizes": " ".join(map(str, sizes)), "order": hc["order"],
                       "grains_min": min(hc["linf_l1_grains"]), "grains_max": max(hc["linf_l1_grains"]),
                       "linf_l2_grains": last["height_linf_l2"],
                       "excess_located": last["l2_excess_in_wedges_and_oblique"],
                       "excess_max_axis": last["l2_excess_max_axis_edge"]})
    for spec, L in (("vicsek:3", cfg.fractal_size), ("disk", cfg.fig1_size)):
        b = meshes.parse_base(spec)
        figures.plot_height_difference(out / f"heights_{spec.split(':')[0]}.png", b, height_comparison(b, L, z), L,
                                       title=f"{spec}, L={L}, z_c={z}: lattice maximal pile minus the continuum "
                                             "surfaces (grains)")
    summary["heights"] = h_rows

    # 5. Outflow -------------------------------------------------------------------------------
    pr.step("outflow under rain at steady state against the normal-ray prediction")
    o_rows, o_plot = [], []
    for spec in ("square", "lshape", "vicsek:2", "disk"):
        b = meshes.parse_base(spec)
        sizes = cfg.outflow_sizes[spec]
        for L in sizes:
            flow, _ = steady_outflow(b, z, L, seed=0)
            # Bins fixed in base units, centred on the vertex grid (1/16; 1/18 for the ternary
            # vicsek:2), so the comparison converges as L grows and no corner atom sits on a bin edge.
            oc = outflow_comparison(b, flow, L, bin_sites=L / (18 if spec == "vicsek:2" else 16))
            o_rows.append({"base": spec, "L": L, "bin_sites": oc["bin_sites"], "correlation": oc["outflow_correlation"],
                           "l1": oc["outflow_l1"], "ks": oc["outflow_ks"], "active_sinks": oc["active_sinks"]})
        o_plot.append((f"{spec}, L={L}", oc))
    figures.plot_outflow(out / "outflow.png", o_plot, "Outflow per perimeter bin (1/16 base units; 1/18 on vicsek:2) "
                                                      "under steady rain, z_c=2")
    summary["outflow"] = o_rows

    # 6. Screening -------------------------------------------------------------------------------
    pr.step("screening: centre source, active perimeter against z_c and grains")
    b = meshes.parse_base("minkowski:2")
    st = screening_study(b, cfg.screening_size, grains_per_site=cfg.screening_grains)
    st_v = screening_study(meshes.parse_base("vicsek:3"), cfg.fractal_size, grains_per_site=cfg.screening_grains)
    cone_rows, cone_plot = [], []
    for spec, L in (("square", 41), ("disk", 64), ("vicsek:3", cfg.fractal_size)):
        for move in ("down", "down-side"):
            c = cone_comparison(meshes.parse_base(spec), L, z, move=move)
            cone_rows.append({"base": spec, "L": L, "move": move,
                              **{k: v for k, v in c.items() if np.isscalar(v)}})
            if spec == "square":
                cone_plot.append((f"lattice at first contact, {move} moves", c))
    figures.plot_screening(out / "screening.png", st, cone_plot,
                           f"Screening on minkowski:2 (L={cfg.screening_size}, centre source, down-side moves); "
                           "right: pile at first contact vs inscribed l1 cone (square, L=41)")
    summary["screening"] = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in st.items()}
    summary["screening_vicsek"] = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in st_v.items()}
    summary["cone"] = cone_rows

    # 7. Segregation -------------------------------------------------------------------------------
    pr.step("Figure 6: binary pile z = 5,4,3,3, segregation near valleys and ridges")
    seg_rows = []
    for spec, L, source in (("vicsek:3", cfg.binary_size, "center"), ("vicsek:3", cfg.binary_size, "rain"),
                            ("minkowski:2", 104, "center"), ("minkowski:2", 104, "rain")):
        b = meshes.parse_base(spec)
        s = segregation_study(b, L, seeds=cfg.binary_seeds, grains_per_site=cfg.binary_grains_per_site, source=source)
        seg_rows.append({"base": spec, "L": L, "source": source, "valley": s["valley_mean"],
                         "valley_std": s["valley_std"], "ridge": s["ridge_mean"], "ridge_std": s["ridge_std"],
                         "contrast": s["contrast_mean"], "contrast_std": s["contrast_std"],
                         "seeds": s["contrast_n"], "seeds_run": len(cfg.binary_seeds)})
        if source == "center":
            name = "fig6_binary.png" if spec.startswith("vicsek") else "fig6_binary_minkowski.png"
            figures.plot_binary(out / name, b, s["example"], L,
                                f"Figure 6: binary pile on {spec}, L={L}, centre source, "
                                f"{cfg.binary_grains_per_site:g} grains per site, mix 1/2, seed 0")
    summary["segregation"] = seg_rows

    # 8. Continuum convergence -------------------------------------------------------------------------------
    pr.step("continuum solvers: speed against error (scikit-fem)")
    from continuum.convergence import fitted_orders, plot_error_vs_time

    conv, studies = [], [(*e, "gmsh", None)[:5] for e in cfg.convergence]
    for spec, norm, levels, mesh, methods in studies:
        rows_c = _convergence(spec, norm, levels, mesh, methods)
        for r in rows_c:
            r["base"], r["mesh"] = spec, mesh
        conv += rows_c
    with open(out / "convergence.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["base", "mesh", "method", "norm", "h", "nodes", "linf", "linf_nodes", "l2",
                                          "ridge_hausdorff", "solve_seconds"])
        w.writeheader()
        for r in conv:
            w.writerow({k: r[k] for k in w.fieldnames})

    def study(spec, norm, mesh):
        return [r for r in conv if (r["base"], r["norm"], r["mesh"]) == (spec, norm, mesh)]

    s0 = studies[0]
    plot_error_vs_time(study(s0[0], s0[1], s0[3]), out / "convergence.png", title=f"{s0[0]}, {s0[1]}")
    orders = []
    for spec, norm, _, mesh, _ in studies:
        for m, fit in fitted_orders(study(spec, norm, mesh)).items():
            orders.append({"base": spec, "norm": norm, "mesh": mesh, "method": m, "order_linf": fit["linf"],
                           "order_l2": fit["l2"], "order_ridges": fit["ridge_hausdorff"]})
    summary["convergence"] = conv
    summary["convergence_orders"] = orders

    # 9. The report -------------------------------------------------------------------------------
    pr.step("writing report.md")
    summary["seconds"] = time.perf_counter() - t_start
    md += _report(summary, cfg, markdown_table)
    (out / "report.md").write_text("\n".join(md) + "\n")
    write_json(out / "summary.json", jsonable(summary))
    return summary


def _convergence(spec, norm, levels, mesh="gmsh", methods=None):
    import meshes
    from continuum.convergence import convergence_study

    kw = {} if methods is None else {"methods": methods}
    return convergence_study(meshes.parse_base(spec), norm, levels=levels, h0=0.1, mesh=mesh, **kw)


def _screening_tables(s, table) -> list[str]:
    out = []
    for key, name in (("screening", "minkowski:2"), ("screening_vicsek", "vicsek:3")):
        st = s[key]
        cols = [f"G={g:g}" for g in st["grains_per_site"]]
        for q, label in (("active_fraction", "active perimeter fraction"), ("footprint_fraction", "footprint fraction")):
            out += [f"{name} (L = {st['size']}), {label}; rows z_c, columns G grains dropped per base site:", "",
                    table([{"z_c": z, **dict(zip(cols, st[q][a]))} for a, z in enumerate(st["zcs"])], ["z_c"] + cols)]
    return out


def _report(s: dict, cfg: Config, table) -> list[str]:
    tol_half = np.sqrt(2) / 2 + 1 / 16
    md = [f"# Sandpiles on fractal bases: lattice against continuum ({s['mode']} run, {s['seconds']:.0f} s)", "",
          "Conventions (`compare.conventions`): lattice spacing a = 1/L in base units (bounding box's longer side 1), "
          "site (i, j) centred at ((i+1/2)a, (j+1/2)a), one grain is a = 1/L high, so z_c plays k = tan(theta) and the "
          "4-neighbour automaton's continuum limit is h = k d_1 (taxicab distance). Sinks sit half a site outside "
          "the polygon: on a lattice-aligned base the maximal pile is exactly z_c L d_1 of the polygon grown by "
          "half a site, i.e. z_c (L d_1 + 1/2) next to edges and z_c (L d_1 + 1) in reflex-corner wedges. "
          "Heights in grains, distances in lattice spacings unless stated.", "",
          "## Figure 1: bases and their ridge networks", "",
          "![Figure 1](fig1_bases.png)", "",
          "Lattice ridge sites (grey) of the maximal pile at z_c = 2 against the exact l1 ridges (red, the "
          "automaton's limit) and the exact l2 medial axis (blue dotted, isotropic sand). The disk shows the "
          "lattice anisotropy: its l1 pile is a pyramid (ridges on the diagonals), its l2 pile a cone (no ridge).", "",
          table(s["fig1"], ["base", "L", "ridge_hausdorff", "ridge_mean_distance", "ridge_precision", "ridge_recall",
                            "lattice_junctions", "continuum_junctions", "lattice_end_points", "continuum_end_points",
                            "l2_ridge_hausdorff", "l2_ridge_precision", "l2_ridge_recall"]),
          "## Ridge networks as L grows", "",
          f"Tolerances (tests/test_compare_ridges.py): on lattice-aligned bases Hausdorff <= sqrt(2)/2 + 1/16 = "
          f"{tol_half:.3f} spacings and precision = recall = 1 at tau = 1 spacing (the pile is exactly the grown "
          "polygon's l1 surface, so each ridge passes within half a site diagonal of a ridge site); minkowski:2, whose "
          "weak crests along knight directions are marked every other column, within sqrt(5) + 1/16 = 2.30 spacings "
          "and recall >= 0.9. In base units these bounds shrink like 1/L (column hausdorff_base_units).", "",
          table(s["ridge_convergence"], ["base", "L", "ridge_hausdorff", "hausdorff_base_units", "ridge_mean_distance",
                                         "ridge_precision", "ridge_recall", "lattice_junctions", "continuum_junctions",
                                         "lattice_end_points", "continuum_end_points"]),
          "Against the FEM ridges (scikit-fem `hopf-lax`, l1, gradient turn > 30 degrees; "
          "`compare.ridges.fem_ridge_comparison`) on the lattice's own cells cut by both diagonals "
          "(`meshes.grid_mesh(base, L)`, column fem_mesh = grid) where the base is integer and axis-parallel "
          "and L a multiple of its denominator, else on a Gmsh mesh of h = a. On the grid the l1 pile's kinks "
          "along grid lines and diagonals are mesh edges: tolerance (tests/test_fem_grid.py) sqrt(2)/2 + 1/16 = "
          f"{tol_half:.3f} spacings on square, vicsek:2, vicsek:3 (measured 0.65-0.67 at every L; on Gmsh meshes "
          "vicsek:2 drifted 3.0/5.6/5.6, vicsek:3 0.8/3.0/4.2); sqrt(2)/2 + 1 + 1/16 = 1.77 on lshape, whose "
          "slope-1/2 crests (between the reflex corner's wedge and a side) cross the cells. minkowski:2 has such "
          "crests at many corners: the FEM misses short pieces of them (2.3/5.2/3.0 spacings, Gmsh 3.6/7.1/10.6); "
          "not asserted.", "",
          table(s["ridge_convergence"], ["base", "L", "fem_mesh", "fem_ridge_hausdorff", "fem_ridge_mean_distance",
                                         "fem_ridge_precision", "fem_ridge_recall", "fem_junctions", "fem_end_points",
                                         "fem_nodes", "fem_seconds"]),
          "## Figure 5: the fractal base's ridge network at z_c = 2", "",
          "![Figure 5](fig5_fractal_ridges.png)", "",
          f"Rain to the steady state on vicsek:3 at L = {s['fig5']['L']} ({s['fig5']['rain_grains']} grains; "
          f"reached the maximal pile: {s['fig5']['rain_is_full_pile']}): Hausdorff {s['fig5']['ridge_hausdorff']:.3f} "
          f"spacings, precision {s['fig5']['ridge_precision']:.3f}, recall {s['fig5']['ridge_recall']:.3f}, "
          f"junctions {s['fig5']['lattice_junctions']} (exact {s['fig5']['continuum_junctions']}), end points "
          f"{s['fig5']['lattice_end_points']} (exact {s['fig5']['continuum_end_points']}). The centre-fed pile "
          f"(right) reaches only {s['fig5']['centre_active_perimeter_fraction']:.3f} of the perimeter sinks and "
          f"covers {s['fig5']['centre_footprint_fraction']:.3f} of the base: the screening of the paper.", "",
          "## Heights", "",
          "Order of max|h a - z_c d_1| (continuum units) against a, fitted over the sizes; the grain error stays "
          "between grains_min and grains_max, so the order can be off 1 by at most log(max/min)/log(L_max/L_min). "
          "Against l2 the excess z_c L (d_1 - d_2) lies entirely on reflex-wedge and oblique-edge sites "
          "(excess_located = 1, excess_max_axis = 0 to round-off).", "",
          table(s["heights"], ["base", "sizes", "order", "grains_min", "grains_max", "linf_l2_grains", "excess_located",
                               "excess_max_axis"]),
          "![heights vicsek:3](heights_vicsek.png)", "", "![heights disk](heights_disk.png)", "",
          "## Outflow under rain", "",
          "Lattice outflow per sink (rain at steady state, then 20 grains per site) against the continuum "
          "prediction (each base point drains along its normal ray; reflex corners collect their wedge as an atom), "
          "binned along the perimeter in bins 1/16 base units long (1/18 on vicsek:2), centred on the vertex grid "
          "so no corner atom is split by a bin edge; fixed in base units, so the comparison converges with L (the "
          "grains' random walk spreads a corner atom over O(sqrt(L)) sites, a vanishing length). Bounds asserted in "
          "tests: correlation > 0.97 (square L=32, bins 1/8), > 0.9 (lshape L=32, 1/8), > 0.97 (vicsek:2 L=54, "
          "1/9), KS < 0.035; the L1 distance shrinks with L (square, 32 -> 64). On the disk the prediction is flat "
          "and correlation is meaningless: read L1 and KS.", "",
          table(s["outflow"], ["base", "L", "bin_sites", "correlation", "l1", "ks", "active_sinks"]),
          "![outflow](outflow.png)", "",
          "## Point source and screening", "",
          "![screening](screening.png)", "",
          *_screening_tables(s, table),
          "Pile at first contact against the inscribed l1 cone z_c (n_0 - |p - p_0|_1)^+ (n_0: the source's taxicab "
          "distance to the nearest sink). With `down` moves the pile is the cone plus at most one grain per site "
          "(asserted: 0 <= h - cone <= 1); with `down-side` moves grains also roll sideways, the pile spreads before "
          "it touches (volume ratio > 1).", "",
          table(s["cone"], ["base", "L", "move", "cone_linf", "cone_mean_abs", "cone_volume_ratio", "cone_jaccard",
                            "first_contact", "cone_first_contact"]),
          "## Figure 6: binary pile, z = 5,4,3,3", "",
          "![Figure 6](fig6_binary.png)", "", "![Figure 6, minkowski:2](fig6_binary_minkowski.png)", "",
          "Species-1 (the steeper, 'brown') surface fraction on covered valley sites (reflex-corner wedges) and ridge "
          "sites (ridges of the base's maximal pile, grown by one site), mean and spread over seeds. The paper: "
          "valleys dark (species 1), ridges white: a positive contrast.", "",
          table(s["segregation"], ["base", "L", "source", "valley", "valley_std", "ridge", "ridge_std", "contrast",
                                   "contrast_std", "seeds", "seeds_run"]),
          "## Continuum solvers: speed against error", "",
          "scikit-fem on Gmsh meshes (mesh = gmsh) or on the integer grid's cells cut by both diagonals (mesh = "
          "grid, `meshes.grid_mesh`, h = the cell side), h halved per level; errors of h against "
          "`continuum.exact_distance`, ridge Hausdorff against `continuum.exact_ridges` (continuum.convergence). "
          "l1 on the grid: round-off where every kink is a grid line or diagonal (vicsek:3 from n = 54 on, so its "
          "fitted 'order' only measures the drop to round-off), "
          "first order on lshape (its slope-1/2 crests cut cells); on Gmsh meshes the valleys cut elements too "
          "and L-infinity drops to order ~0.6. Fitted orders (slope of log error against log h):", "",
          table(s["convergence_orders"], ["base", "norm", "mesh", "method", "order_linf", "order_l2", "order_ridges"]),
          table(s["convergence"], ["base", "norm", "mesh", "method", "h", "nodes", "linf", "linf_nodes", "l2",
                                   "ridge_hausdorff", "solve_seconds"]),
          "![convergence](convergence.png)", ""]
    return md
