"""Speed against error: the FEM routes beside scikit-fmm (fast marching, orders 1 and 2) on one base.

    python3 run.py bench continuum [SPEC] [--norm l2] [--levels 5] [--h0 0.05] [--out DIR]
    python3 run.py bench continuum vicsek:3 --tol 4e-4 [--norm l1] [--grid 1024] [--no-align]

Every error is the L-infinity error of the distance against ``continuum.exact_distance``,
measured at the method's own sample points inside the base: nodes, edge midpoints and
centroids for a P1 pile, cell centres for the grid. scikit-fmm gets the exact signed distance
as its level-set function (its best case: only the re-marching error remains) on N x N grids
with N = 1 / h of the FEM level, so both columns share the same h. scikit-fmm is optional:
without it (it is not a project dependency) its curve is skipped with a message.
Timings: medians of ``--repeat`` runs; meshing is excluded, as for the grid the set-up.

``--tol T`` times instead, in one run, ``continuum.solve(base, tol=T)`` (the whole wall time:
parsing the spec, the kink lines, Gmsh from scratch, every level, every solve; JIT compilation
excluded by a warm-up solve)
against scikit-fmm order 2 on a ``--grid`` N x N grid given the exact signed distance (for l1
as a time reference only: scikit-fmm is Euclidean), and prints both errors, wall and CPU
times and their ratios, and the load average. It also fits the cost growth CPU time ~ nodes^p
over the tolerances ``--fit-tols`` (one run each).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np


def _fmm_rows(base, hs, repeat):
    try:
        import skfmm
    except ImportError:
        print("scikit-fmm is not installed: its curve is skipped (pip install scikit-fmm)", file=sys.stderr)
        return []
    from continuum.exact_distance import exact_distance

    rows = []
    for h in hs:
        n = int(round(1.0 / h))
        # Two cells of padding: bases touch their bounding box, and the zero level set must
        # lie inside the grid there too.
        c = (np.arange(-2, n + 2) + 0.5) / n
        m = len(c)
        x, y = np.meshgrid(c, c, indexing="ij")
        pts = np.column_stack([x.ravel(), y.ravel()])
        inside = base.contains(pts).reshape(m, m)
        d = exact_distance(base, pts, "l2").reshape(m, m)
        phi = np.where(inside, d, -d)
        for order in (1, 2):
            times = []
            for _ in range(repeat):
                t0 = time.perf_counter()
                out = skfmm.distance(phi, dx=1.0 / n, order=order)
                times.append(time.perf_counter() - t0)
            err = float(np.abs(out[inside] - d[inside]).max())
            rows.append({"method": f"scikit-fmm order {order}", "h": 1.0 / n, "nodes": int(inside.sum()),
                         "linf": err, "seconds": statistics.median(times)})
    return rows


def _timed(fn, repeat):
    """Median wall and CPU seconds of ``fn()`` over ``repeat`` calls, and the last result."""
    walls, cpus, out = [], [], None
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return statistics.median(walls), statistics.median(cpus), out


def _fmm_reference(base, n, repeat):
    """scikit-fmm order 2 on an n x n grid given the exact signed distance: wall, CPU, error."""
    import skfmm

    from continuum.exact_distance import exact_distance

    c = (np.arange(-2, n + 2) + 0.5) / n
    x, y = np.meshgrid(c, c, indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel()])
    inside = base.contains(pts).reshape(len(c), len(c))
    d = exact_distance(base, pts, "l2").reshape(inside.shape)
    phi = np.where(inside, d, -d)
    wall, cpu, out = _timed(lambda: skfmm.distance(phi, dx=1.0 / n, order=2), repeat)
    return wall, cpu, float(np.abs(out[inside] - d[inside]).max())


def _tol_run(args) -> int:
    import importlib.util
    import os
    import warnings

    import meshes
    from continuum.fem_error import fem_errors
    from continuum.solve import solve

    warnings.filterwarnings("ignore", message="Named boundaries")
    from continuum.warmup import warm_up

    base = meshes.parse_base(args.spec)
    warm_up("hopf-lax", args.norm)  # numba kernels compiled or loaded, scikit-fem imported
    solve(base, args.norm, tol=1e-2, cache=False)
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    # A fresh base per run: the exact ridge networks the first mesh embeds are kept per base
    # object, and a user's first solve computes them.
    wall, cpu, sol = _timed(lambda: solve(meshes.parse_base(args.spec), args.norm, tol=args.tol, cache=False, align=args.align),
                            args.repeat)
    err = fem_errors(sol, base)["linf"]
    print(f"tolerance FEM {args.spec} {args.norm} T={args.tol:g}{'' if args.align else ' (unaligned)'}: estimate {sol.info['estimate']:.3e}, "
          f"true {err:.3e}, {sol.nodes} nodes, {len(sol.info['levels'])} levels: {wall:.3f} s wall, "
          f"{cpu:.3f} s CPU (meshing from scratch included; last run's meshing {sol.info['seconds_mesh']:.3f} s)")
    fine = [x["nodes"] for x in sol.info["levels"]]
    print(f"fine nodes summed over the levels: {sum(fine) / fine[-1]:.1f} x the last level's {fine[-1]}")
    if importlib.util.find_spec("skfmm") is None:
        print("scikit-fmm is not installed (pip install '.[bench]'): no grid comparison")
    else:
        fwall, fcpu, ferr = _fmm_reference(base, args.grid, args.repeat)
        what = "" if args.norm == "l2" else " (Euclidean distance: a time reference only for l1)"
        print(f"scikit-fmm order 2, {args.grid}^2, exact signed distance given{what}: error {ferr:.3e}, "
              f"{fwall:.3f} s wall, {fcpu:.3f} s CPU")
        print(f"tolerance FEM / scikit-fmm: {wall / fwall:.2f} wall, {cpu / fcpu:.2f} CPU (same run)")
    tols = [float(x) for x in args.fit_tols.split(",") if x]
    if len(tols) >= 4:
        rows = []
        for tol in tols:
            _, c, s = _timed(lambda: solve(meshes.parse_base(args.spec), args.norm, tol=tol, cache=False, align=args.align), 1)
            rows.append((s.nodes, c, s.seconds - s.info["seconds_mesh"]))
            print(f"  T={tol:g}: {s.nodes} nodes, {c:.3f} s CPU, {rows[-1][2]:.3f} s wall after meshing", flush=True)
        nodes, cpus, walls = np.array(rows, dtype=float).T
        if np.ptp(np.log(nodes)) < np.log(2):
            print(f"cost growth: the nodes vary less than 2x over {args.fit_tols} (every tolerance met on about "
                  f"the same mesh): no exponent to fit (--no-align fits the refinement loop's)")
            print(f"load average after: {os.getloadavg()[0]:.2f}")
            return 0
        p = np.polyfit(np.log(nodes), np.log(cpus), 1)[0]
        q = np.polyfit(np.log(nodes), np.log(walls), 1)[0]
        print(f"cost growth over {len(tols)} tolerances {args.fit_tols}: CPU time ~ nodes^{p:.2f} "
              f"(meshing included), wall time after meshing ~ nodes^{q:.2f}")
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("spec", nargs="?", default="vicsek:3")
    ap.add_argument("--norm", choices=("l2", "l1"), default="l2")
    ap.add_argument("--levels", type=int, default=5)
    ap.add_argument("--h0", type=float, default=0.05)
    ap.add_argument("--methods", default="heat,hopf-lax,lp,viscosity")
    ap.add_argument("--lp-max-nodes", "--lp-max-dofs", dest="lp_max_nodes", type=int, default=40_000, help="skip lp above this (its cost is superlinear)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=None, help="folder for bench_continuum.md / .png (default: print only)")
    ap.add_argument("--tol", type=float, default=None, help="time the tolerance-driven FEM against scikit-fmm")
    ap.add_argument("--no-align", dest="align", action="store_false",
                    help="with --tol: the first mesh without the kinks known from the polygon (continuum.kink_lines)")
    ap.add_argument("--grid", type=int, default=1024, help="scikit-fmm grid N for --tol (default 1024)")
    ap.add_argument("--fit-tols", default="4e-3,2e-3,1e-3,4e-4,2e-4",
                    help="with --tol: tolerances whose CPU time against nodes gives the cost growth ('' skips)")
    args = ap.parse_args(argv)
    if args.tol is not None:
        return _tol_run(args)

    import meshes
    from continuum.convergence import fitted_orders, plot_error_vs_time
    from continuum.fem_error import fem_errors
    from continuum.solve import solve

    base = meshes.parse_base(args.spec)
    methods = [m for m in args.methods.split(",") if m and not (m == "heat" and args.norm == "l1")]
    hs = [args.h0 / 2**i for i in range(args.levels)]
    rows = []
    for h in hs:
        mesh = meshes.mesh(base, h)
        for method in methods:
            if method == "lp" and mesh.p.shape[1] > args.lp_max_nodes:
                continue
            times, sol = [], None
            for _ in range(args.repeat if mesh.p.shape[1] < 20_000 else 1):
                sol = solve(mesh, args.norm, 1.0, method)
                times.append(sol.seconds)
            err = fem_errors(sol, base)
            rows.append({"method": method, "h": h, "nodes": sol.nodes, "linf": err["linf"], "l2": err["l2"],
                         "ridge_hausdorff": float("nan"), "seconds": statistics.median(times)})
            print(f"{method:10s} h={h:.4g} nodes={sol.nodes:7d} linf={err['linf']:.3e} {rows[-1]['seconds']:.3f} s",
                  file=sys.stderr, flush=True)
    fmm = _fmm_rows(base, hs, args.repeat) if args.norm == "l2" else []
    if args.norm == "l1":
        print("scikit-fmm computes Euclidean distances only: no grid curve for l1", file=sys.stderr)
    lines = [f"## {args.spec}, norm {args.norm}: L∞ error against time", "",
             "| method | h | nodes / cells | L∞ | seconds |", "|---|---|---|---|---|"]
    for r in rows + fmm:
        lines.append(f"| {r['method']} | {r['h']:.4g} | {r['nodes']} | {r['linf']:.3e} | {r['seconds']:.4f} |")
    lines += ["", "| method | L∞ order in h |", "|---|---|"]
    for m, fit in fitted_orders(rows + [dict(r, l2=np.nan, ridge_hausdorff=np.nan) for r in fmm]).items():
        lines.append(f"| {m} | {fit['linf']:.2f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        from pathlib import Path

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "bench_continuum.md").write_text(text)
        extra = {}
        for m in dict.fromkeys(r["method"] for r in fmm):
            sel = [r for r in fmm if r["method"] == m]
            extra[m] = (np.array([r["seconds"] for r in sel]), np.array([r["linf"] for r in sel]))
        plot_error_vs_time(rows, out / "bench_continuum.png", f"{args.spec} ({args.norm})", extra=extra)
    return 0


if __name__ == "__main__":
    sys.exit(main())
