"""``sandpile continuum convergence SPEC --levels N ...``: error against h and time, every method."""

from __future__ import annotations

import argparse
import sys

from compare.cli._args import positive_float
from compare.cli.continuum_solve import add_fem_options

__all__ = ["register", "run"]


def _methods(s: str) -> tuple[str, ...]:
    from continuum.solve import METHODS

    out = tuple(m.strip() for m in s.split(",") if m.strip())
    bad = [m for m in out if m not in METHODS]
    if not out or bad:
        raise argparse.ArgumentTypeError(f"methods must be a comma list of {', '.join(METHODS)}, got {s!r}")
    return out


def register(subparsers) -> None:
    p = subparsers.add_parser("convergence", help="halve h level by level; writes DIR/convergence.csv, .md, .png",
                              description="Halve h level by level and measure L-infinity, L2 and ridge errors "
                              "against the exact references, and wall time, for every method.")
    add_fem_options(p)
    p.add_argument("--method", type=_methods, default=None,
                   help="comma list of heat, hopf-lax, lp, viscosity (default all that apply to the norm)")
    p.add_argument("--levels", type=int, default=5, help="number of meshes (default 5)")
    p.add_argument("--h0", type=positive_float, default=0.1, help="coarsest target edge length (default 0.1)")
    p.add_argument("--k", type=positive_float, default=1.0)
    p.add_argument("--mesh", choices=("gmsh", "gmsh-valleys", "gmsh-kinks", "grid"), default="gmsh",
                   help="gmsh: unstructured (default); gmsh-valleys: the same with the l1 valleys (axis lines "
                   "from the reflex corners) as mesh edges; gmsh-kinks: valleys and axis-parallel l1 crests; grid: the integer grid's cells cut by both diagonals "
                   "(integer, axis-parallel bases; h is rounded down to 1/n, n a multiple of the denominator)")
    p.add_argument("--lp-max-dofs", type=int, default=10_000, metavar="N",
                   help="no lp rows on meshes with more than N nodes (its cost is superlinear; default 10000)")
    p.set_defaults(func=run)


def run(args) -> int:
    import csv

    import meshes
    from compare.cli._io import atomic_dir, write_json
    from continuum.convergence import COLUMNS, convergence_study, fitted_orders, markdown_table, plot_error_vs_time
    from meshes.errors import InputError

    if args.levels < 1:
        raise InputError(f"--levels must be >= 1, got {args.levels}")
    from continuum.solve import METHODS

    if args.method is None:
        args.method = tuple(m for m in METHODS if not (m == "heat" and args.norm == "l1"))
    base = meshes.parse_base(args.spec)
    print(f"continuum convergence: {base.name}, {args.norm}, {', '.join(args.method)}, {args.levels} levels",
          file=sys.stderr, flush=True)
    rows = convergence_study(base, args.norm, args.method, args.levels, args.h0, args.refine, args.k,
                             args.angle, progress=True, max_dofs={"lp": args.lp_max_dofs}, mesh=args.mesh)
    title = f"{args.spec}, norm {args.norm}, k = {args.k:g}" + (", refined at reflex corners" if args.refine else "")
    title += {"grid": ", grid mesh (cells cut by both diagonals)",
              "gmsh-valleys": ", l1 valleys embedded as mesh edges",
              "gmsh-kinks": ", l1 valleys and axis-parallel crests embedded as mesh edges"}.get(args.mesh, "")
    with atomic_dir(args.out) as tmp:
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
