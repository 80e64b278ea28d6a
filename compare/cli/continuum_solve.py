"""``sandpile continuum solve SPEC --h H | --tol T ...``: one FEM pile, its errors and ridges, written to DIR."""

from __future__ import annotations

import sys

from compare.cli._args import (_parsed, add_out_dir, angle_deg, check_mesh_options, method_name, nonneg_int,
                              positive_float)

__all__ = ["register", "run"]


def tolerance(s: str) -> float:
    """An L-infinity tolerance in [MIN_TOL, 1) (``continuum.tolerance.MIN_TOL``)."""
    from continuum.tolerance import MIN_TOL

    return _parsed(s, float, lambda v: MIN_TOL <= v < 1, f"a tolerance in [{MIN_TOL:g}, 1)")


def add_fem_options(p) -> None:
    p.add_argument("spec", metavar="SPEC",
                   help="the base: square, lshape, vicsek:3, file:PATH, ... ('sandpile bases list')")
    p.add_argument("--norm", choices=("l2", "l1"), default="l2",
                   help="l2 (default): |grad h| <= k; l1: max(|h_x|, |h_y|) <= k (the 4-neighbour lattice's limit)")
    p.add_argument("--angle", type=angle_deg, default=30.0, metavar="DEG",
                   help="ridge turn threshold in degrees, in (0, 180) (default 30)")
    p.add_argument("--refine", action="store_true", help="Gmsh refinement at the reflex corners")
    add_out_dir(p, "output folder (created; an earlier output of this command is replaced)", required=True)


def register(subparsers) -> None:
    p = subparsers.add_parser("solve", help="solve on a Gmsh mesh; writes DIR/solution.vtu, ridges.geojson, metrics.json, pile.png",
                              description="Mesh the base, solve the critical-slope pile, extract ridges, and "
                              "measure errors against the exact distance.")
    add_fem_options(p)
    size = p.add_mutually_exclusive_group(required=True)
    size.add_argument("--h", type=positive_float, metavar="H",
                      help="target mesh edge length in base units (the longer side is 1)")
    size.add_argument("--tol", type=tolerance, metavar="T",
                      help="target L-infinity error of h/k: mesh coarsely, refine where the two-level estimate "
                      "says, stop when the estimate is below T (hopf-lax only)")
    p.add_argument("--no-align", dest="align", action="store_false",
                   help="with --tol: do not embed the kinks known from the polygon (the exact straight ridges; "
                   "for l1 its ridges, keeping the valleys and axis crests) in the first mesh, so the scheme "
                   "finds them itself")
    p.add_argument("--k", type=positive_float, default=1.0, metavar="K", help="slope k = tan(theta) (default 1)")
    p.add_argument("--method", type=method_name, default="hopf-lax", metavar="METHOD",
                   help="hopf-lax (default, fastest) | lp (exact maximal pile) | viscosity | heat (l2 only)")
    p.add_argument("--adapt", type=nonneg_int, default=0, metavar="N",
                   help="N steps of adaptive refinement of marked elements after the first solve (default 0)")
    p.set_defaults(func=run)


#: Element growth per adaptive step: at most 4 (every element red-refined: a coarse mesh is all
#: marked), then the ridge network, a curve, is what refines and the count about doubles. Largest
#: ratios measured over 6 steps on square, lshape, vicsek:2-3, minkowski:2, disk:64, koch:2 at
#: h = 0.05-0.3: 4.0, 4.0, 3.59, 2.91, 2.70, 2.37 (then falling towards 2).
ADAPT_GROWTH = (4.0, 4.0, 4.0, 3.0, 3.0, 2.5)
FIRST_MESH_FACTOR = 1.3


def _check_adapt(base, h: float, steps: int) -> None:
    """Refuse ``--adapt`` steps whose estimated final mesh exceeds the adaptive limit, before meshing."""
    import numpy as np

    from continuum.adapt import adapt
    from meshes.errors import InputError

    import inspect

    limit = inspect.signature(adapt).parameters["max_elements"].default
    # The mesher's own estimate, times the most it fell short by: measured 1.27 (vicsek:2, h = 0.1;
    # square, lshape, vicsek:2-3, minkowski:2, disk:64, koch:2 at h = 0.1, 0.05, 0.02).
    est = FIRST_MESH_FACTOR * (2.0 * base.area / (np.sqrt(3) / 2 * h * h) + 2 * base.n_vertices)
    n0 = est
    for i in range(steps):
        est *= ADAPT_GROWTH[min(i, len(ADAPT_GROWTH) - 1)]
        if est > limit:
            raise InputError(f"--adapt {steps}: about {est:,.0f} elements after step {i + 1} (from about {n0:,.0f}, "
                             f"growth x{'/'.join(f'{g:g}' for g in ADAPT_GROWTH)} per step as measured), more than "
                             f"the limit {limit:,}: use at most {i} steps or a larger --h")


def run(args) -> int:
    import time

    import numpy as np

    import meshes
    from compare.outputs import atomic_dir, write_json
    from compare.views import plot_pile
    from continuum.fem_error import fem_errors, ridge_hausdorff, slope_summary
    from continuum.fem_ridges import fem_ridges
    from continuum.io import write_pvd, write_ridges_geojson, write_solution_vtu
    from continuum.solve import solve
    from continuum.warmup import warm_up

    if args.method == "heat" and args.norm != "l2":  # refused before meshing, like every other bad option
        raise meshes.InputError("the heat method computes the Euclidean distance only: use norm l2")
    if args.tol is not None and (args.method != "hopf-lax" or args.adapt or args.refine):
        raise meshes.InputError("--tol refines by itself with hopf-lax: it takes no --method other than hopf-lax, "
                                "--adapt or --refine")
    if args.tol is None and not args.align:
        raise meshes.InputError("--no-align applies to --tol only (a --h mesh embeds nothing)")
    t_command = time.perf_counter()
    base = meshes.parse_base(args.spec)
    steps = None
    if args.tol is not None:
        warm_up("hopf-lax", args.norm)  # the tolerance run's seconds exclude numba compilation
        print(f"continuum solve: {base.name} to L-infinity tolerance {args.tol:g}", file=sys.stderr, flush=True)
        sol = solve(base, args.norm, args.k, tol=args.tol, align=args.align,
                    progress=lambda line: print(f"continuum solve: {line}", file=sys.stderr, flush=True))
        t_mesh = sol.info["seconds_mesh"]
    else:
        check_mesh_options(base, args.h, args.refine)
        _check_adapt(base, args.h, args.adapt)
        print(f"continuum solve: meshing {base.name} at h={args.h:g}", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        mesh = meshes.mesh(base, args.h, refine=args.refine)
        t_mesh = time.perf_counter() - t0
        warm_up(args.method, args.norm)  # solve_seconds excludes numba compilation
        sol = solve(mesh, args.norm, args.k, args.method)
        steps = [sol]
        if args.adapt:
            from continuum.adapt import adapt

            steps = adapt(sol, steps=args.adapt)
            sol = steps[-1]
    print(f"continuum solve: {sol.method} on {sol.nodes} nodes in {time.perf_counter() - t_command:.2f} s",
          file=sys.stderr, flush=True)
    err = fem_errors(sol, base)
    ridges = fem_ridges(sol, args.angle)
    rh = ridge_hausdorff(ridges, base, args.norm, args.angle, step=(args.h or sol.p1.h_max) / 4)
    from continuum.exact_distance import exact_distance

    nodal_error = sol.h - args.k * exact_distance(base, sol.mesh.p.T, args.norm)
    metrics = {"spec": args.spec, "base": base.name, "norm": args.norm, "k": args.k, "method": sol.method,
               "h": args.h, "tol": args.tol, "refine": bool(args.refine), "adapt_steps": int(args.adapt), "nodes": sol.nodes,
               "elements": int(sol.mesh.t.shape[1]), "linf": err["linf"], "linf_nodes": err["linf_nodes"],
               "l2": err["l2"],
               "ridge_hausdorff": rh, "ridge_angle_deg": args.angle, "n_ridges": len(ridges.ridges),
               "n_junctions": len(ridges.junctions), "n_endpoints": len(ridges.endpoints),
               **slope_summary(sol), "mesh_seconds": t_mesh, "solver": sol.info,
               # with --tol, sol.seconds is the whole refinement (meshing, every level and solve)
               "solve_seconds": sol.seconds - (t_mesh if args.tol is not None else 0.0)}
    if args.tol is not None:
        metrics["estimate"] = sol.info["estimate"] * args.k  # in height units, like linf
        metrics["align"] = bool(args.align)
    metrics["seconds"] = time.perf_counter() - t_command
    with atomic_dir(args.out, args.command_name, args.overwrite) as tmp:
        write_solution_vtu(tmp / "solution.vtu", sol, error=nodal_error)
        if steps is not None and args.adapt:  # every refinement step, as a series ParaView steps through
            (tmp / "adapt").mkdir()
            for n, s in enumerate(steps):
                write_solution_vtu(tmp / f"adapt/step_{n}.vtu", s)
            write_pvd(tmp / "adapt.pvd", [(n, 0, f"adapt/step_{n}.vtu") for n in range(len(steps))])
        write_ridges_geojson(tmp / "ridges.geojson", ridges, {"spec": args.spec, "norm": args.norm, "k": args.k})
        write_json(tmp / "metrics.json", metrics)
        plot_pile(tmp / "pile.png", sol, base, ridges, f"{args.spec}: {sol.method}, {args.norm}, "
                  + (f"h = {args.h:g}: " if args.h else f"tol = {args.tol:g}{', aligned' if args.align else ''}: ") +
                  f"heights, FEM ridges (> {args.angle:g} deg), mesh; linf {err['linf']:.2e}")
    print(f"continuum solve: linf {err['linf']:.3e} (nodes only: linf_nodes {err['linf_nodes']:.3e}), "
          f"l2 {err['l2']:.3e}, ridge Hausdorff {rh:.3e}; element slope / k: max {metrics['max_slope_over_k']:.3g}, 99th percentile "
          f"{metrics['p99_slope_over_k']:.3g} (P1 elements cut by a ridge exceed k) -> {args.out}", file=sys.stderr)
    return 0 if np.isfinite(err["linf"]) else 1
