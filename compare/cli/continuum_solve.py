"""``sandpile continuum solve SPEC --h H | --tol T ...``: one FEM pile, its errors and ridges, written to DIR."""

from __future__ import annotations

import sys

from compare.cli._args import _parsed, angle_deg, check_mesh_options, nonneg_int, output_dir, positive_float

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
    p.add_argument("--out", type=output_dir, required=True, metavar="DIR", help="output folder (replaced atomically)")


def register(subparsers) -> None:
    p = subparsers.add_parser("solve", help="solve on a Gmsh mesh; writes DIR/solution.vtu, ridges.geojson, metrics.json",
                              description="Mesh the base, solve the critical-slope pile, extract ridges, and "
                              "measure errors against the exact distance.")
    add_fem_options(p)
    size = p.add_mutually_exclusive_group(required=True)
    size.add_argument("--h", type=positive_float, metavar="H",
                      help="target mesh edge length in base units (the longer side is 1)")
    size.add_argument("--tol", type=tolerance, metavar="T",
                      help="target L-infinity error of h/k: mesh coarsely, refine where the two-level estimate "
                      "says, stop when the estimate is below T (hopf-lax only)")
    p.add_argument("--k", type=positive_float, default=1.0, metavar="K", help="slope k = tan(theta) (default 1)")
    p.add_argument("--method", choices=("heat", "hopf-lax", "lp", "viscosity"), default="hopf-lax", metavar="METHOD",
                   help="hopf-lax (default, fastest) | lp (exact maximal pile) | viscosity | heat (l2 only)")
    p.add_argument("--adapt", type=nonneg_int, default=0, metavar="N",
                   help="N steps of adaptive refinement of marked elements after the first solve (default 0)")
    p.set_defaults(func=run)


def run(args) -> int:
    import time

    import numpy as np

    import meshes
    from compare.cli._io import atomic_dir, write_json
    from continuum.fem_error import fem_errors, ridge_hausdorff
    from continuum.fem_ridges import fem_ridges
    from continuum.io import write_ridges_geojson, write_solution_vtu
    from continuum.solve import solve

    if args.method == "heat" and args.norm != "l2":  # refused before meshing, like every other bad option
        raise meshes.InputError("the heat method computes the Euclidean distance only: use norm l2")
    if args.tol is not None and (args.method != "hopf-lax" or args.adapt or args.refine):
        raise meshes.InputError("--tol refines by itself with hopf-lax: it takes no --method other than hopf-lax, "
                                "--adapt or --refine")
    base = meshes.parse_base(args.spec)
    t0 = time.perf_counter()
    if args.tol is not None:
        print(f"continuum solve: {base.name} to L-infinity tolerance {args.tol:g}", file=sys.stderr, flush=True)
        sol = solve(base, args.norm, args.k, tol=args.tol,
                    progress=lambda line: print(f"continuum solve: {line}", file=sys.stderr, flush=True))
        t_mesh = sol.info["seconds_mesh"]
    else:
        check_mesh_options(base, args.h, args.refine)
        print(f"continuum solve: meshing {base.name} at h={args.h:g}", file=sys.stderr, flush=True)
        mesh = meshes.mesh(base, args.h, refine=args.refine)
        t_mesh = time.perf_counter() - t0
        sol = solve(mesh, args.norm, args.k, args.method)
        if args.adapt:
            from continuum.adapt import adapt

            sol = adapt(sol, steps=args.adapt)[-1]
    seconds = time.perf_counter() - t0
    print(f"continuum solve: {sol.method} on {sol.dofs} nodes in {seconds:.2f} s", file=sys.stderr, flush=True)
    err = fem_errors(sol, base)
    ridges = fem_ridges(sol, args.angle)
    rh = ridge_hausdorff(ridges, base, args.norm, args.angle, step=(args.h or sol.p1.h_max) / 4)
    from continuum.exact_distance import exact_distance

    nodal_error = sol.h - args.k * exact_distance(base, sol.mesh.p.T, args.norm)
    metrics = {"spec": args.spec, "base": base.name, "norm": args.norm, "k": args.k, "method": sol.method,
               "h": args.h, "tol": args.tol, "refine": bool(args.refine), "adapt_steps": int(args.adapt),
               "dofs": sol.dofs,
               "elements": int(sol.mesh.t.shape[1]), "linf": err["linf"], "l2": err["l2"],
               "ridge_hausdorff": rh, "ridge_angle_deg": args.angle, "n_ridges": len(ridges.ridges),
               "n_junctions": len(ridges.junctions), "n_endpoints": len(ridges.endpoints),
               "max_slope_over_k": float(sol.slope().max() / sol.k), "seconds": seconds,
               "seconds_solve": sol.seconds - (t_mesh if args.tol is not None else 0.0),
               "seconds_mesh": t_mesh, "solver": sol.info}
    if args.tol is not None:
        metrics["estimate"] = sol.info["estimate"] * args.k  # in height units, like linf
    with atomic_dir(args.out) as tmp:
        write_solution_vtu(tmp / "solution.vtu", sol, error=nodal_error)
        write_ridges_geojson(tmp / "ridges.geojson", ridges, {"spec": args.spec, "norm": args.norm, "k": args.k})
        write_json(tmp / "metrics.json", metrics)
    print(f"continuum solve: linf {err['linf']:.3e}, l2 {err['l2']:.3e}, ridge Hausdorff {rh:.3e} -> {args.out}",
          file=sys.stderr)
    return 0 if np.isfinite(err["linf"]) else 1
