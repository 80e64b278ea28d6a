"""``sandpile sweep PLAN.toml --out DIR [--scheduler ADDRESS] [--workers N]``: run a plan on dask."""

from __future__ import annotations

import sys

from compare.cli._args import output_dir, positive_int

__all__ = ["register", "run"]



def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="run every task of a TOML plan on dask (resumable)",
        description="Run every task of a TOML plan on dask.distributed; re-running on the same --out "
        "resumes (finished tasks are skipped). Writes DIR/results.csv, DIR/summary.csv, DIR/tasks/<id>/ "
        "and, for lattice plans, DIR/screening.png. Exit code 1 when some task failed.",
    )
    p.add_argument("plan", metavar="PLAN.toml", help="the plan file (TOML; see docs/sweep.md)")
    p.add_argument("--out", type=output_dir, required=True, metavar="DIR", help="the sweep folder (created, or resumed)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running dask scheduler (e.g. tcp://10.0.0.1:8786); default: a local cluster")
    p.add_argument("--workers", type=positive_int, default=2, metavar="N",
                   help="worker processes of the local cluster (default 2; ignored with --scheduler)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--dry-run", action="store_true",
                   help="validate the plan and list its tasks (and which are finished in DIR); run nothing")
    p.set_defaults(func=run)


def cores() -> int:
    """The cores this process may run on."""
    import os

    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def run(args) -> int:
    from compare.sweep.plan import load_plan
    from compare.sweep.runner import ClusterError, prepare_out, run_sweep
    from compare.sweep.stats import plot_ensemble

    plan = load_plan(args.plan)
    out = prepare_out(args.out)  # fail on a bad folder before any cluster starts
    if args.dry_run:
        from collections import Counter

        from compare.sweep.tasks import is_finished

        done = sum(is_finished(out / "tasks", t.id) for t in plan.tasks)
        for t in plan.tasks:
            print(t.id)
        kinds = ", ".join(f"{n} {k}" for k, n in sorted(Counter(t.kind for t in plan.tasks).items()))
        print(f"sweep {plan.name}: {len(plan)} tasks ({kinds}); {done} finished in {args.out}", file=sys.stderr)
        return 0
    if args.scheduler is None and args.workers > cores():
        # more single-threaded workers than cores only slow each other down (and crowd the scheduler)
        print(f"sandpile sweep: note: --workers {args.workers} capped to {cores()}, the cores of this machine",
              file=sys.stderr)
        args.workers = cores()
    try:
        res = run_sweep(plan, args.out, scheduler=args.scheduler, workers=args.workers, progress=not args.quiet)
    except ClusterError as exc:
        print(f"sandpile sweep: error: {exc}", file=sys.stderr)
        return 1
    try:
        png = plot_ensemble(res.records, res.out / "screening.png")
        print(f"sweep {plan.name}: screening plot {png}", file=sys.stderr)
    except ValueError:
        pass  # no lattice task with an active perimeter fraction: nothing to plot
    print(f"sweep {plan.name}: {len(plan)} tasks ({res.skipped} skipped, {res.ran} run, {res.failed} failed); "
          f"table {res.table}")
    return 1 if res.failed else 0
