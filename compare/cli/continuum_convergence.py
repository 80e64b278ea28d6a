"""``sandpile continuum convergence SPEC --levels N ...``: error against h and time, every method."""

from __future__ import annotations

import argparse
import sys

from compare.cli._args import method_names, positive_float, positive_int
from compare.cli.continuum_solve import add_fem_options

__all__ = ["register", "run"]


#: Each level quarters the element size; 8 levels from h0 = 0.1 already mean ~1e7 nodes.
MAX_LEVELS = 8


def _levels(s: str) -> int:
    v = positive_int(s)
    if v > MAX_LEVELS:
        raise argparse.ArgumentTypeError(f"at most {MAX_LEVELS} levels (each has 4x the nodes), got {v}")
    return v


def _h0(s: str) -> float:
    v = positive_float(s)
    if v > 1:
        raise argparse.ArgumentTypeError(f"h0 must be <= 1 (the base's longer side), got {s!r}")
    return v


def register(subparsers) -> None:
    p = subparsers.add_parser("convergence", help="halve h level by level; writes DIR/convergence.csv, .md, .png, levels.pvd",
                              description="Halve h level by level and measure L-infinity, L2 and ridge errors "
                              "against the exact references, and wall time, for every method.")
    add_fem_options(p)
    p.add_argument("--method", type=method_names, default=None,
                   help="comma list of heat, hopf-lax, lp, viscosity (default all that apply to the norm)")
    p.add_argument("--levels", type=_levels, default=5, metavar="N",
                   help=f"number of meshes, h halved each time (default 5, at most {MAX_LEVELS})")
    p.add_argument("--h0", type=_h0, default=0.1, metavar="H",
                   help="coarsest target edge length in base units (default 0.1)")
    p.add_argument("--k", type=positive_float, default=1.0, metavar="K", help="slope tan(theta) (default 1)")
    p.add_argument("--mesh", choices=("gmsh", "gmsh-valleys", "gmsh-kinks", "grid"), default="gmsh",
                   help="gmsh: unstructured (default); gmsh-valleys: the same with the l1 valleys (axis lines "
                   "from the reflex corners) as mesh edges; gmsh-kinks: valleys and axis-parallel l1 crests; grid: the integer grid's cells cut by both diagonals "
                   "(integer, axis-parallel bases; h is rounded down to 1/n, n a multiple of the denominator)")
    p.add_argument("--lp-max-nodes", "--lp-max-dofs", dest="lp_max_nodes", type=positive_int, default=10_000,
                   metavar="N",
                   help="no lp rows on meshes with more than N nodes (its cost is superlinear; default 10000)")
    p.set_defaults(func=run)


def run(args) -> int:
    import csv

    import meshes
    from compare.outputs import atomic_dir, write_json
    from continuum.convergence import COLUMNS, convergence_study, fitted_orders, markdown_table, plot_error_vs_time
    from continuum.io import write_pvd, write_solution_vtu
    from meshes.errors import InputError

    from continuum.solve import METHODS
    from meshes.grid_mesh import grid_aligned

    if args.method is None:
        args.method = tuple(m for m in METHODS if not (m == "heat" and args.norm == "l1"))
    if "heat" in args.method and args.norm == "l1":
        raise InputError("--method heat solves the l2 pile only; use --norm l2 or another method")
    base = meshes.parse_base(args.spec)
    if args.mesh == "grid" and not grid_aligned(base):
        raise InputError(f"--mesh grid needs a base with an integer form and axis-parallel edges; {base.name} is not one")
    print(f"continuum convergence: {base.name}, {args.norm}, {', '.join(args.method)}, {args.levels} levels",
          file=sys.stderr, flush=True)
    title = f"{args.spec}, norm {args.norm}, k = {args.k:g}" + (", refined at reflex corners" if args.refine else "")
    title += {"grid": ", grid mesh (cells cut by both diagonals)",
              "gmsh-valleys": ", l1 valleys embedded as mesh edges",
              "gmsh-kinks": ", l1 valleys and axis-parallel crests embedded as mesh edges"}.get(args.mesh, "")
    with atomic_dir(args.out, args.command_name, args.overwrite) as tmp:
        (tmp / "levels").mkdir()
        series = []

        def keep(level, method, sol):  # each level's pile as VTU, collected in levels.pvd
            name = f"levels/{method}_{level}.vtu"
            write_solution_vtu(tmp / name, sol)
            series.append((level, args.method.index(method), name))

        rows = convergence_study(base, args.norm, args.method, args.levels, args.h0, args.refine, args.k,
                                 args.angle, progress=True, max_nodes={"lp": args.lp_max_nodes}, mesh=args.mesh,
                                 on_solve=keep)
        write_pvd(tmp / "levels.pvd", series)
        with open(tmp / "convergence.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=COLUMNS)
            w.writeheader()
            for r in rows:
                w.writerow({c: (f"{r[c]:.6e}" if isinstance(r[c], float) else r[c]) for c in COLUMNS})
        (tmp / "convergence.md").write_text(markdown_table(rows, title))
        plot_error_vs_time(rows, tmp / "error_vs_time.png", title)
        write_json(tmp / "orders.json", fitted_orders(rows))
    print(markdown_table(rows, title))
    return 0
