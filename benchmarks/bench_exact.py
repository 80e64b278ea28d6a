"""Speed and accuracy of the exact references (run by hand: ``python3 run.py bench exact``).

* ``exact_distance``: 1e6 uniform points in the unit square against minkowski:3, in each norm,
  on one thread and on all threads, beside brute force (every point against every segment)
  and shapely; the l2 values are compared with shapely's on all points.
* ``exact_ridges``: wall time and size of the l2 and l1 networks of a few bases.

Timings are medians of ``--repeat`` runs after one warm-up (compilation excluded).
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np
import shapely

import meshes
from continuum import _kernels
from continuum.exact_distance import SegmentIndex
from continuum.exact_ridges import exact_ridges


def _median_time(fn, repeat):
    fn()
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def _minkowski_unmerged(level: int) -> meshes.Base:
    # The island as 4 * 8**level unit steps (collinear steps not merged), as in the issue's
    # "2,048 segments" for level 3.
    gen = [0, 1, 0, -1, -1, 0, 1, 0]
    dirs = [0]
    for _ in range(level):
        dirs = [d + g for d in dirs for g in gen]
    step = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    pts = [(0, 0)]
    for side in range(4):
        for d in dirs:
            dx, dy = step[(d + side) % 4]
            pts.append((pts[-1][0] + dx, pts[-1][1] + dy))
    p = np.array(pts[:-1], dtype=float)
    p -= p.min(axis=0)
    return meshes.Base(f"minkowski:{level} (unmerged)", p / p.max())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)

    rng = np.random.default_rng(2026)
    pts = rng.random((args.points, 2))
    threads = numba.get_num_threads()
    print(f"# exact_distance: {args.points:.0e} uniform points, {threads} numba threads available\n")
    print("| base | segments | norm | threads | bucket grid s | brute force s (extrapolated) | speed-up |")
    print("|---|---|---|---|---|---|---|")
    for base in (meshes.parse_base("minkowski:3"), _minkowski_unmerged(3)):
        idx = SegmentIndex(base.segments)
        segs = idx.segs
        sub = pts[: max(1, args.points // 50)]
        for norm in ("l2", "l1", "linf"):
            code = _kernels.NORM_CODES[norm]
            for nt in sorted({1, threads}):
                numba.set_num_threads(nt)
                t = _median_time(lambda: idx.query(pts, norm), args.repeat)
                out = np.empty(len(sub))
                arg = np.empty(len(sub), dtype=np.int64)
                tb = _median_time(lambda: _kernels.brute_force(code, sub, segs, out, arg), 1) * len(pts) / len(sub)
                print(f"| {base.name} | {len(segs)} | {norm} | {nt} | {t:.3f} | {tb:.2f} | {tb / t:.0f}x |")
        numba.set_num_threads(threads)
        d, _ = idx.query(pts, "l2")
        t0 = time.perf_counter()
        ref = shapely.distance(shapely.points(pts), base.to_shapely().boundary)
        ts = time.perf_counter() - t0
        print(f"\n{base.name}: max |l2 - shapely| over {len(pts):.0e} points = {np.abs(d - ref).max():.2e} "
              f"(shapely took {ts:.2f} s)\n")

    print("# exact_ridges\n")
    print("| base | norm | ridges | total length | seconds |")
    print("|---|---|---|---|---|")
    exact_ridges(meshes.parse_base("square"), "l1")  # compile
    for spec in ("lshape", "vicsek:3", "vicsek:4", "minkowski:3", "disk", "koch:3"):
        base = meshes.parse_base(spec)
        for norm in ("l2", "l1"):
            t = time.perf_counter()
            r = exact_ridges(base, norm)
            t = time.perf_counter() - t
            print(f"| {spec} | {norm} | {len(r)} | {sum(x.length for x in r):.4f} | {t:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
