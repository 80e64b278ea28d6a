"""``sandpile reproduce``: the paper's figures and every agreement number, into one folder.

Declarative: :class:`Config` names every base and size (:data:`QUICK`, :data:`FULL`); each
section is one function ``section(cfg, cat, out, bg) -> (rows, figure names)`` run in order by
:func:`reproduce`, and :mod:`compare.report_text` turns the rows into ``report.md``. What no
later section reads (figures, convergence studies, FEM ridge comparisons, steady-rain runs) goes
to the queue ``bg``
(:class:`compare.background.Background`), shared with a second process; a section that has
handed its rows to it returns the :class:`~compare.background.Job` instead. The
paper's base is ``cfg.paper_base`` (``koch-quadratic:3``, Figure 1d), with ``vicsek:3``, a
second fractal of the same dimension, beside it. Bases, lattices, exact ridges and meshes are built once
per run (:class:`compare.Catalogue`).
"""

from __future__ import annotations

import csv
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["FULL", "QUICK", "SECTIONS", "Config", "Study", "reproduce"]


@dataclass(frozen=True)
class Study:
    """One continuum convergence study (``continuum.convergence_study``)."""

    base: str
    norm: str
    levels: int
    mesh: str = "gmsh"
    methods: tuple | None = None  # None: every method
    h0: float = 0.1


@dataclass(frozen=True)
class Config:
    """Every base, size, seed and budget of one ``reproduce`` run."""

    paper_base: str
    fig1: tuple  # (spec, title, L)
    ridge_sizes: dict  # spec -> sizes
    fig5: tuple  # (spec, L): the paper's base first
    height_sizes: dict  # spec -> sizes (order fits)
    height_maps: tuple  # (spec, L): difference maps, heights_<family>.png
    outflow_sizes: dict  # spec -> sizes
    outflow_bins: dict  # spec -> bins per base unit (centred on the vertex grid)
    cone: tuple  # (spec, L)
    screening: tuple  # (spec, L)
    screening_zcs: tuple
    screening_grains: tuple  # grains per base site, increasing; the last one is the "fixed sand" of the plot
    screening_seeds: tuple
    segregation: tuple  # (spec, L, source)
    binary_seeds: tuple
    binary_grains_per_site: float
    growth: tuple  # (spec, L, grains per site, frames)
    convergence: tuple  # Study records
    z_c: int = 2
    binary_z: tuple = (5, 4, 3, 3)
    outflow_grains_per_site: float = 20.0
    centre_grains_per_site: float = 20.0
    growth_zcs: tuple = (1, 4)
    cone_moves: tuple = ("down", "down-side")
    fig6_bases: tuple = field(default=())  # specs of the segregation list drawn as Figure 6 (centre source)


PAPER = "koch-quadratic:3"

QUICK = Config(
    paper_base=PAPER,
    fig1=(("disk", "disk", 64), ("square", "square", 64), ("convex:7:3", "irregular convex polygon", 64),
          (PAPER, "paper's base koch-quadratic:3", 106), ("vicsek:3", "vicsek:3, same D = ln5/ln3", 81)),
    ridge_sizes={"square": (32, 64), "lshape": (32, 64), "vicsek:2": (54, 108), "minkowski:2": (52, 104)},
    fig5=((PAPER, 106), ("vicsek:3", 81)),
    height_sizes={"disk": (32, 64, 96, 128), "convex:7:3": (32, 64, 96, 128), "lshape": (24, 48, 72, 96),
                  "vicsek:2": (27, 54, 81, 108), "minkowski:2": (26, 52, 78, 104)},
    height_maps=(("vicsek:3", 81), ("disk", 64), (PAPER, 106)),
    outflow_sizes={"square": (32, 64), "lshape": (32, 64), "vicsek:2": (54, 108), "disk": (64,)},
    outflow_bins={"square": 16, "lshape": 16, "vicsek:2": 18, "disk": 16},
    cone=(("square", 41), ("disk", 64), ("vicsek:3", 81)),
    screening=((PAPER, 106), ("vicsek:3", 81), ("minkowski:2", 81)),
    screening_zcs=(1, 2, 3, 4, 5), screening_grains=(1, 4, 16), screening_seeds=(0, 1, 2),
    segregation=((PAPER, 106, "centre"), (PAPER, 106, "rain"), ("vicsek:3", 81, "centre"), ("vicsek:3", 81, "rain"),
                 ("minkowski:2", 104, "centre"), ("minkowski:2", 104, "rain")),
    binary_seeds=(0, 1, 2), binary_grains_per_site=40.0,
    growth=(PAPER, 106, 8.0, 16),
    convergence=(Study("square", "l2", 3), Study("lshape", "l1", 3, "gmsh", ("hopf-lax",)),
                 Study("lshape", "l1", 3, "grid", ("hopf-lax",))),
    fig6_bases=(PAPER, "vicsek:3", "minkowski:2"),
)

FULL = Config(
    paper_base=PAPER,
    fig1=(("disk", "disk", 128), ("square", "square", 128), ("convex:7:3", "irregular convex polygon", 128),
          (PAPER, "paper's base koch-quadratic:3", 212), ("vicsek:3", "vicsek:3, same D = ln5/ln3", 243)),
    ridge_sizes={"square": (32, 64, 128), "lshape": (32, 64, 128), "vicsek:2": (54, 108, 216),
                 "minkowski:2": (52, 104, 208), "vicsek:3": (81, 162, 243), "disk": (64, 128, 256),
                 "convex:7:3": (64, 128, 256), PAPER: (106, 159, 212)},
    fig5=((PAPER, 212), ("vicsek:3", 243)),
    height_sizes={"disk": (32, 64, 128, 256, 512), "convex:7:3": (32, 64, 128, 256, 512),
                  "lshape": (24, 48, 96, 192), "vicsek:2": (27, 54, 108, 216), "minkowski:2": (26, 52, 104, 208),
                  PAPER: (53, 106, 212, 424)},
    height_maps=(("vicsek:3", 243), ("disk", 128), (PAPER, 212)),
    outflow_sizes={"square": (32, 64, 128, 256), "lshape": (32, 64, 128, 256), "vicsek:2": (54, 108, 216),
                   "disk": (64, 128, 256)},
    outflow_bins={"square": 16, "lshape": 16, "vicsek:2": 18, "disk": 16},
    cone=(("square", 41), ("disk", 64), ("vicsek:3", 243)),
    screening=((PAPER, 159), ("vicsek:3", 162), ("minkowski:2", 156)),
    screening_zcs=(1, 2, 3, 4, 5), screening_grains=(1, 4, 16, 32), screening_seeds=(0, 1, 2),
    segregation=((PAPER, 159, "centre"), (PAPER, 159, "rain"), ("vicsek:3", 162, "centre"),
                 ("vicsek:3", 162, "rain"), ("minkowski:2", 104, "centre"), ("minkowski:2", 104, "rain")),
    binary_seeds=(0, 1, 2, 3, 4, 5), binary_grains_per_site=40.0,
    growth=(PAPER, 159, 8.0, 40),
    convergence=(Study("square", "l2", 4), Study("square", "l1", 4), Study("lshape", "l2", 4),
                 Study("vicsek:3", "l2", 4), Study("lshape", "l1", 5, "gmsh", ("hopf-lax",)),
                 Study("lshape", "l1", 5, "grid", ("hopf-lax",)), Study("vicsek:3", "l1", 4, "gmsh", ("hopf-lax",)),
                 Study("vicsek:3", "l1", 4, "grid", ("hopf-lax",))),
    fig6_bases=(PAPER, "vicsek:3", "minkowski:2"),
)


def _scalars(d: dict) -> dict:
    return {k: v for k, v in d.items() if isinstance(v, (bool, int, float, str, np.integer, np.floating, np.bool_))}


def _family(spec: str) -> str:
    return spec.split(":")[0]


def _steady(cfg, cat, bg, lat):
    """Rain to the steady state and the extra grains (compare.outflow.steady_outflow), once per
    lattice: a Job, which either process may run (the lattice goes with its mask)."""
    from compare.outflow import steady_outflow

    lat.mask  # noqa: B018 - rasterised here, once, and sent along
    return cat.once(("steady", id(lat), cfg.z_c), lambda: bg.submit(
        steady_outflow, lat, cfg.z_c, seed=0, grains_per_site=cfg.outflow_grains_per_site))


def _max_pile_ridges(cfg, cat, spec, lat):
    """compare.ridges.ridge_comparison of the maximal pile, once per lattice (Figure 1 and the
    ridge convergence share sizes)."""
    from compare.ridges import ridge_comparison

    return cat.once(("max-pile ridges", id(lat), cfg.z_c), lambda: ridge_comparison(
        lat, cfg.z_c, continuum_ridges=cat.ridge_pair(spec)))


# -- sections: each returns (rows for summary.json, names of the figures it wrote) -------------------


def section_fig1(cfg, cat, out, bg):
    """Figure 1: the bases, each with its lattice ridge sites and exact l1 / l2 ridges."""
    from compare import figures

    panels, rows = [], []
    for spec, title, L in cfg.fig1:
        lat = cat.lattice(spec, L)
        rc = _max_pile_ridges(cfg, cat, spec, lat)
        panels.append({"base": lat.base, "ridge_mask": rc["ridge_mask"], "size": L, "ridges": rc["ridges_l1_all"],
                       "ridges_l2": rc["ridges_l2_all"], "title": f"{title}, L={L}"})
        rows.append({"base": spec, "L": L, **_scalars(rc)})
    bg.submit(figures.plot_ridge_panels, out / "fig1_bases.png", panels,
              f"Figure 1: perimeter (black), lattice ridge sites of the maximal pile z_c={cfg.z_c} "
              "(grey), exact l1 ridges (red), exact l2 medial axis (blue dotted)", here=False)
    return rows, ["fig1_bases.png"]


def _ridge_rows(keys, *fem_comparisons) -> list[dict]:
    """The rows of :func:`section_ridge_convergence`: each lattice's ridge numbers with its FEM ones."""
    return [{"base": spec, "L": L, **rc, **_scalars(fc), "hausdorff_base_units": rc["ridge_hausdorff"] / L}
            for (spec, L, rc), fc in zip(keys, fem_comparisons)]


def section_ridge_convergence(cfg, cat, out, bg):
    """Lattice ridges against the exact and the FEM ones as L grows (the FEM ones queued)."""
    from compare.ridges import fem_ridge_comparison

    keys, fem = [], []
    for spec, sizes in cfg.ridge_sizes.items():
        for L in sizes:
            lat = cat.lattice(spec, L)
            rc = _max_pile_ridges(cfg, cat, spec, lat)
            keys.append((spec, L, _scalars(rc)))
            fem.append(bg.submit(fem_ridge_comparison, lat, rc["ridge_mask"]))
    return bg.submit(_ridge_rows, keys, *fem), []


def section_fig5(cfg, cat, out, bg):
    """Figure 5: the ridge network at z_c = 2, rain to the steady state and a centre source."""
    from compare import figures
    from compare.lattice_ridges import ridge_sites
    from compare.ridges import ridge_comparison

    rows, panels, extra = [], [], {}
    rains = bg.wait([_steady(cfg, cat, bg, cat.lattice(spec, L)) for spec, L in cfg.fig5])
    for k, (spec, L) in enumerate(cfg.fig5):
        lat = cat.lattice(spec, L)
        # The end of the rain (steady state, then the extra grains): the pile the old replay reached.
        flow, rain, _ = rains[k]
        rc = ridge_comparison(lat, cfg.z_c, rain.height, continuum_ridges=cat.ridge_pair(spec))
        G = int(round(cfg.centre_grains_per_site * lat.n_sites))
        centre = lat.run(cfg.z_c, source="centre", stop=f"grains={G}", seed=0)
        r_centre = ridge_sites(centre.height, lat.mask)
        rows.append({"base": spec, "L": L, "rain_grains": rain.grains_dropped,
                     "rain_is_full_pile": bool(np.array_equal(rain.height, lat.full_pile(cfg.z_c))),
                     **_scalars(rc), "centre_grains": G,
                     "centre_active_perimeter_fraction": centre.active_perimeter_fraction,
                     "centre_footprint_fraction": centre.footprint / lat.n_sites,
                     "rain_active_perimeter_fraction": float(np.count_nonzero(flow[lat.perimeter_sinks]) /
                                                             np.count_nonzero(lat.perimeter_sinks))})
        # Kept for the 3-D view (section_pile3d): the centre-fed pile of the paper's base.
        extra[spec] = {"centre": centre, "ridge_mask": r_centre, "rain_ridge_mask": rc["ridge_mask"]}
        name = f"{spec}, L={L}"
        if k == 0:
            panels += [
                {"base": lat.base, "ridge_mask": rc["ridge_mask"], "size": L, "ridges": None, "site_color": "0.35",
                 "title": f"{name}\nlattice ridges, rain to steady state"},
                {"base": lat.base, "ridge_mask": rc["ridge_mask"], "size": L, "ridges": rc["ridges_l1_all"],
                 "zoom": ((0.0, 0.5), (0.25, 0.75)), "title": "left half\nlattice (grey), exact l1 (red)"},
            ]
        panels.append({"base": lat.base, "ridge_mask": r_centre, "size": L, "ridges": None, "height": centre.height,
                       "site_color": "0.2", "title": f"{name}, centre source\n{cfg.centre_grains_per_site:g} "
                                                     f"grains/site: pile (orange), ridges"})
    bg.submit(figures.plot_ridge_panels, out / "fig5_fractal_ridges.png", panels,
              f"Figure 5: ridge network at z_c = {cfg.z_c}; the centre-fed pile reaches "
              + ", ".join(f"{r['centre_active_perimeter_fraction']:.2f} ({r['base']})" for r in rows)
              + " of the perimeter sinks", here=False)
    cat.keep("fig5", extra)
    return rows, ["fig5_fractal_ridges.png"]


def section_heights(cfg, cat, out, bg):
    """Lattice maximal pile against z_c d_1 and z_c d_2: orders over L, difference maps."""
    from compare import figures
    from compare.heights import height_comparison, height_convergence

    rows, names = [], []
    for spec, sizes in cfg.height_sizes.items():
        lats = [cat.lattice(spec, L) for L in sizes]
        hc = height_convergence(lats, cfg.z_c)
        last = height_comparison(lats[-1], cfg.z_c)
        rows.append({"base": spec, "sizes": " ".join(map(str, sizes)), "order": hc["order"],
                     "grains_min": min(hc["linf_l1_grains"]), "grains_max": max(hc["linf_l1_grains"]),
                     "linf_l2_grains": last["height_linf_l2"],
                     "excess_located": last["l2_excess_in_wedges_and_oblique"],
                     "excess_max_axis": last["l2_excess_max_axis_edge"]})
    for spec, L in cfg.height_maps:
        lat = cat.lattice(spec, L)
        name = f"heights_{_family(spec)}.png"
        bg.submit(figures.plot_height_difference, out / name, lat.base, height_comparison(lat, cfg.z_c), L,
                  title=f"{spec}, L={L}, z_c={cfg.z_c}: lattice maximal pile minus the continuum surfaces "
                        "(grains)", here=False)
        names.append(name)
    return rows, names


def section_outflow(cfg, cat, out, bg):
    """Outflow under steady rain against the normal-ray prediction."""
    from compare import figures
    from compare.outflow import outflow_comparison

    rows, plot = [], []
    lattices = [cat.lattice(spec, L) for spec, sizes in cfg.outflow_sizes.items() for L in sizes]
    flows = iter(bg.wait([_steady(cfg, cat, bg, lat) for lat in lattices]))  # the runs side by side
    for spec, sizes in cfg.outflow_sizes.items():
        per_unit = cfg.outflow_bins[spec]
        for L in sizes:
            lat = cat.lattice(spec, L)
            flow, _, _ = next(flows)
            # Bins fixed in base units and centred on the vertex grid, so the comparison converges
            # as L grows and no corner atom sits on a bin edge.
            oc = outflow_comparison(lat, flow, bin_sites=L / per_unit)
            rows.append({"base": spec, "L": L, "bin_length": 1 / per_unit, "bin_sites": oc["bin_sites"],
                         "correlation": oc["outflow_correlation"], "l1": oc["outflow_l1"], "ks": oc["outflow_ks"],
                         "active_sinks": oc["active_sinks"]})
        plot.append((f"{spec}, L={L}, bins 1/{per_unit}", oc))
    bg.submit(figures.plot_outflow, out / "outflow.png", plot,
              f"Outflow per perimeter bin under steady rain, z_c={cfg.z_c}", here=False)
    return rows, ["outflow.png"]


def section_screening(cfg, cat, out, bg):
    """Centre source: the pile at first contact against the inscribed cone; active perimeter against z_c."""
    from compare import figures
    from compare.screening import SCREENING_KEYS, cone_comparison, screening_study

    cone_rows, cone_plot = [], []
    for spec, L in cfg.cone:
        for move in cfg.cone_moves:
            c = cone_comparison(cat.lattice(spec, L), cfg.z_c, move=move)
            cone_rows.append({"base": spec, "L": L, "move": move, **_scalars(c)})
            if spec == cfg.cone[0][0]:
                cone_plot.append((f"lattice at first contact, {move} moves", c))
    studies = []
    for spec, L in cfg.screening:
        st = screening_study(cat.lattice(spec, L), zcs=cfg.screening_zcs, grains_per_site=cfg.screening_grains,
                             seeds=cfg.screening_seeds)
        studies.append({k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in st.items()
                        if k != "per_seed"})
    g = cfg.screening_grains[-1]
    bg.submit(figures.plot_screening, out / "screening.png", studies, cone_plot,
              f"Screening: centre source, {g:g} grains per base site, down-side moves, mean +- s.d. over "
              f"{len(cfg.screening_seeds)} seeds; right: pile at first contact vs inscribed l1 cone "
              f"({cfg.cone[0][0]}, L={cfg.cone[0][1]})", here=False)
    rows = []
    for st in studies:
        for a, z in enumerate(st["zcs"]):
            rows.append({"base": st["base"], "L": st["size"], "z_c": z, "grains_per_site": g,
                         **{k: st[k][a][-1] for k in SCREENING_KEYS},
                         **{f"{k}_std": st[f"{k}_std"][a][-1] for k in SCREENING_KEYS},
                         "seeds": len(st["seeds"])})
    return {"cone": cone_rows, "studies": studies, "at_fixed_grains": rows}, ["screening.png"]


def section_segregation(cfg, cat, out, bg):
    """Figure 6: binary piles z = 5,4,3,3; species-1 top fraction near valleys and near ridges."""
    from compare import figures
    from compare.segregation import segregation_study

    rows, names, examples = [], [], {}
    for spec, L, source in cfg.segregation:
        lat = cat.lattice(spec, L)
        s = segregation_study(lat, z=cfg.binary_z, seeds=cfg.binary_seeds, grains_per_site=cfg.binary_grains_per_site,
                              source=source)
        rows.append({"base": spec, "L": L, "source": source, "valley": s["valley_mean"], "valley_std": s["valley_std"],
                     "ridge": s["ridge_mean"], "ridge_std": s["ridge_std"], "contrast": s["contrast_mean"],
                     "contrast_std": s["contrast_std"], "t": s["contrast_t"], "p_t": s["contrast_p_t"], "p_flip": s["contrast_p_flip"],
                     "seeds": s["contrast_n"], "seeds_run": len(cfg.binary_seeds),
                     "valley_sites": s["per_seed"][0]["covered_valley_sites"],
                     "ridge_sites": s["per_seed"][0]["covered_ridge_sites"],
                     "all_covered": float(np.mean([p["all"] for p in s["per_seed"]])),
                     "footprint": float(np.mean([p["footprint_fraction"] for p in s["per_seed"]]))})
        if source == "centre" and spec in cfg.fig6_bases:
            name = "fig6_binary.png" if spec == cfg.paper_base else f"fig6_binary_{_family(spec)}.png"
            z = ",".join(map(str, cfg.binary_z))
            bg.submit(figures.plot_binary, out / name, lat.base, s["example"], L,
                      f"Figure 6: binary pile on {spec}, L={L}, z = {z}, centre source, "
                      f"{cfg.binary_grains_per_site:g} grains per site, mix 1/2, seed {cfg.binary_seeds[0]}",
                      here=False)
            names.append(name)
            examples[spec] = s["example"]
    cat.keep("fig6", examples)
    return rows, names


def section_pile3d(cfg, cat, out, bg):
    """Figure 2 (the photograph) as a lit 3-D view: the centre-fed pile with its ridges, the binary pile."""
    from compare.pile3d import plot_pile3d_panels

    spec = cfg.paper_base
    f5 = cat.kept("fig5").get(spec)
    ex = cat.kept("fig6").get(spec)
    L = dict(cfg.fig5)[spec]
    lat = cat.lattice(spec, L)
    panels = [{"height": f5["centre"].height, "mask": lat.mask, "ridges": f5["ridge_mask"],
               "title": f"{spec}, L={L}, z_c={cfg.z_c}, centre source\npile and its ridge sites (red)"}]
    if ex is not None:
        panels.append({"height": ex["height"], "mask": ex["mask"], "top_species": ex["top_species"],
                       "title": "binary pile z = " + ",".join(map(str, cfg.binary_z)) + ", centre source\n"
                                "top species: 1 brown, 2 white"})
    from compare.pile3d import EXAGGERATION

    info = bg.submit(plot_pile3d_panels, out / "fig2_pile3d.png", panels,
                     f"Figure 2 as a lit view: light from the west, heights x {EXAGGERATION} (one grain = "
                     "one site); left the 3-D surface, middle the hillshade with ridge sites, right the "
                     "binary pile by top species", here=False)
    return info, ["fig2_pile3d.png"]


def section_growth(cfg, cat, out, bg):
    """The screening in time: growth.gif of the centre-fed pile at two z_c side by side."""
    from compare.growth import growth_runs, write_growth_gif

    spec, L, grains, frames = cfg.growth
    lat = cat.lattice(spec, L)
    recs, info = growth_runs(lat, cfg.growth_zcs, grains_per_site=grains, frames=frames)
    return bg.submit(write_growth_gif, out / "growth.gif", recs, info.pop("titles"), lat.base,
                     then=lambda gif: {**gif, **info}, here=False), ["growth.gif"]


def convergence_group(base, studies) -> tuple[list, list]:
    """The convergence studies of one base (``continuum.convergence_study``): rows and fitted orders.

    The studies of one base in l1 and l2 share their Gmsh meshes, so they run together.
    """
    from compare.lattice_value import Catalogue
    from continuum.convergence import convergence_study, fitted_orders

    cat = Catalogue()
    rows, orders = [], []
    for st in studies:
        kw = {} if st.methods is None else {"methods": st.methods}
        if st.mesh == "gmsh":
            kw["mesher"] = cat.mesh
        rs = convergence_study(cat.base(base), st.norm, levels=st.levels, h0=st.h0, mesh=st.mesh, **kw)
        for r in rs:
            r["base"], r["mesh"] = st.base, st.mesh
        rows += rs
        for m, fit in fitted_orders(rs).items():
            orders.append({"base": st.base, "norm": st.norm, "mesh": st.mesh, "method": m, "order_linf": fit["linf"],
                           "order_l2": fit["l2"], "order_ridges": fit["ridge_hausdorff"]})
    return rows, orders


def convergence_outputs(out, *groups) -> dict:
    """``convergence.csv`` and ``convergence.png`` of every group of :func:`convergence_group`, in order."""
    from compare import figures

    rows = [r for g in groups for r in g[0]]
    with open(out / "convergence.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["base", "mesh", "method", "norm", "h", "nodes", "linf", "linf_nodes",
                                          "l2", "ridge_hausdorff", "solve_seconds"])
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in w.fieldnames})
    figures.plot_convergence(out / "convergence.png", rows, "Continuum solvers: L-infinity error of h against "
                             "solve time (h at the ends of each line), every study of the report")
    return {"rows": rows, "orders": [o for g in groups for o in g[1]]}


def section_convergence(cfg, cat, out, bg):
    """Continuum solvers: speed against error over the convergence studies (queued for later)."""
    by_base: dict = {}
    for st in cfg.convergence:
        by_base.setdefault(st.base, []).append(st)
    # The studies read nothing else of the run: either process takes them when it is free.
    groups = [bg.submit(convergence_group, cat.base(b), tuple(sts)) for b, sts in by_base.items()]
    return bg.submit(convergence_outputs, out, *groups, here=False), ["convergence.png", "convergence.csv"]


#: The sections in order: (summary key, progress message, function).
SECTIONS = (
    # First: its studies read nothing else, so the background process starts on them at once.
    ("convergence", "continuum solvers: speed against error (scikit-fem), in the background", section_convergence),
    ("fig1", "Figure 1: bases and their ridge networks", section_fig1),
    ("ridge_convergence", "ridge networks against the exact and FEM ones as L grows", section_ridge_convergence),
    ("fig5", "Figure 5: ridge network at z_c = 2 (rain and centre source)", section_fig5),
    ("heights", "heights: lattice maximal pile against z_c d_1 and z_c d_2", section_heights),
    ("outflow", "outflow under steady rain against the normal-ray prediction", section_outflow),
    ("screening", "screening: cone at first contact, active perimeter against z_c", section_screening),
    ("segregation", "Figure 6: binary piles, segregation near valleys and ridges", section_segregation),
    ("pile3d", "Figure 2: lit 3-D view of the piles", section_pile3d),
    ("growth", "growth.gif: the pile in time at two z_c", section_growth),
)


class _Progress:
    def __init__(self, total: int, enabled: bool):
        self.total, self.n, self.enabled, self.t0 = total, 0, enabled, time.perf_counter()

    def step(self, msg: str):
        self.n += 1
        if self.enabled:
            print(f"[reproduce {self.n}/{self.total} {time.perf_counter() - self.t0:6.1f} s] {msg}",
                  file=sys.stderr, flush=True)


def reproduce(out: Path, quick: bool = False, progress: bool = True, config: Config | None = None,
              background: bool = True) -> dict:
    """Run every section into the folder ``out`` (which must exist); returns the summary.

    ``config`` replaces :data:`QUICK` / :data:`FULL` (tests use a tiny one); ``summary["mode"]``
    is ``"quick"``, ``"full"`` or ``"custom"`` accordingly. ``background``: draw the figures and
    run the convergence studies in a second process (:class:`compare.background.Background`)
    while the lattice sections go on; the numbers are the same either way.
    ``summary["seconds"]`` holds each section's wall time in this process (with the calls of
    the queue it ran meanwhile), ``finish`` (running what the worker had not started, and
    waiting for the rest) and the run's ``total``; ``background_seconds`` the wall time of each
    section's calls that the worker ran; ``cpu_seconds`` the CPU time of this process during the
    section plus that of its calls in the worker.
    """
    from compare.background import Background, Job
    from compare.claims import evaluate_claims
    from compare.lattice_value import Catalogue
    from compare.outputs import write_json
    from compare.report_text import report_markdown

    cfg = config or (QUICK if quick else FULL)
    out = Path(out)
    pr = _Progress(len(SECTIONS) + 1, progress)
    t_start = time.perf_counter()
    mode = "quick" if cfg is QUICK else "full" if cfg is FULL else "custom"
    summary: dict = {"mode": mode, "z_c": cfg.z_c, "paper_base": cfg.paper_base, "figures": {}, "seconds": {},
                     "background_seconds": {}, "cpu_seconds": {}}
    cat = Catalogue()
    c_start = time.process_time()
    with Background(enabled=background) as bg:
        for key, msg, fn in SECTIONS:
            pr.step(msg)
            bg.section = key
            t0, c0 = time.perf_counter(), time.process_time()
            summary[key], summary["figures"][key] = fn(cfg, cat, out, bg)
            summary["seconds"][key] = time.perf_counter() - t0
            summary["cpu_seconds"][key] = time.process_time() - c0
        pr.step("the figures and studies the background process has not finished" if bg.in_worker
                else "writing report.md")
        t0, c0 = time.perf_counter(), time.process_time()
    # "finish": this process running what the worker had not started, and waiting for the rest.
    summary["seconds"]["finish"], summary["cpu_seconds"]["finish"] = time.perf_counter() - t0, time.process_time() - c0
    for key, *_ in SECTIONS:  # a section handed to the background process returned its Job
        if isinstance(summary[key], Job):
            summary[key] = summary[key].result()
        summary["background_seconds"][key], cpu = bg.seconds(key)
        summary["cpu_seconds"][key] += cpu
    summary["claims"] = evaluate_claims(summary)
    summary["seconds"]["total"] = time.perf_counter() - t_start
    summary["cpu_seconds"]["total"] = time.process_time() - c_start + sum(
        bg.seconds(key)[1] for key in summary["background_seconds"])
    (out / "report.md").write_text(report_markdown(summary, cfg))
    write_json(out / "summary.json", summary, drop_arrays=True)
    return summary
