"""Load check of the sweep runner: >= 200 small lattice tasks on a local cluster, worker memory.

    python3 run.py bench sweep_load [--tasks 240] [--workers 2] [--rounds 4] [--size 27]

The tasks (vicsek:2 at L = 27, z_c = 1..3, many seeds) run in ``--rounds`` successive sweeps
on one cluster; after each round the script prints every worker's resident set size (RSS,
psutil) and peak RSS (``ru_maxrss``). A leak shows as RSS growing round after round; the
start figures are taken after the cluster is up and the kernels are compiled (one warm-up task).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path


def _worker_memory():
    import resource

    import psutil

    return {"rss_mb": psutil.Process().memory_info().rss / 2**20,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**10}


def _report(client, label: str) -> dict:
    mem = client.run(_worker_memory)
    rss = [m["rss_mb"] for m in mem.values()]
    peak = [m["peak_mb"] for m in mem.values()]
    print(f"{label:>12}: worker RSS {', '.join(f'{v:.0f}' for v in rss)} MB; "
          f"peak {', '.join(f'{v:.0f}' for v in peak)} MB", flush=True)
    return {"rss": rss, "peak": peak}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", type=int, default=240)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--size", type=int, default=27)
    ap.add_argument("--out", default=None, help="keep the sweep folders here (default: a temporary folder)")
    args = ap.parse_args(argv)

    from compare.sweep import KINDS, connect, parse_plan, run_sweep

    per_round = math.ceil(args.tasks / args.rounds)
    seeds_per = math.ceil(per_round / 3)
    root = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    with connect(workers=args.workers) as client:
        warm = parse_plan({"lattice": [{"base": "vicsek:2", "size": args.size, "z_c": 1}]}, KINDS)
        run_sweep(warm, root / "warm", client=client, progress=False)
        start = _report(client, "start")
        total, t0 = 0, time.perf_counter()
        for r in range(args.rounds):
            plan = parse_plan({"seed": r, "lattice": [{"base": "vicsek:2", "size": args.size, "z_c": [1, 2, 3],
                                                        "seeds": seeds_per}]}, KINDS)
            t1 = time.perf_counter()
            res = run_sweep(plan, root / f"round{r}", client=client, progress=False)
            total += len(plan)
            end = _report(client, f"round {r + 1}")
            print(f"{'':>12}  {len(plan)} tasks in {time.perf_counter() - t1:.1f} s, {res.failed} failed", flush=True)
        wall = time.perf_counter() - t0
    print(f"{total} tasks on {args.workers} workers in {wall:.1f} s ({total / wall:.1f} tasks/s); "
          f"RSS start {max(start['rss']):.0f} MB -> end {max(end['rss']):.0f} MB; "
          f"peak start {max(start['peak']):.0f} MB -> end {max(end['peak']):.0f} MB; folders in {root}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
