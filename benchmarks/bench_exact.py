"""Speed and accuracy of the exact references (run by hand: ``python3 run.py bench exact``).

* ``exact_distance``: 1e6 uniform points in the unit square against minkowski:3, in each norm,
  on one thread and on all threads, beside brute force (every point against every segment)
  and shapely; the l2 values are compared with shapely's on all points.
* ``exact_distance`` against scipy's ``distance_transform_edt`` on vicsek:3 and minkowski:3:
  the cell centres of a 1024² grid over the unit square padded by 8 cells a side (1040², so
  the grid extends past the base) and 1e6 scattered points over the same square, timed beside
  the EDT of that raster (``distance_transform_edt`` in every norm: the raster's l2 transform
  is the reference speed), with the ring search of the bucket grid alone (the method before
  the candidate lists) and the one-off build of the lists (cached per base and norm, wall s).
  The ratios to the EDT are of CPU seconds.
* ``exact_ridges``: wall time and size of the l2 and l1 networks of a few bases.

Timings are medians of ``--repeat`` runs after one warm-up (compilation excluded); the exact
distance runs on all numba threads, the EDT on one (scipy's is serial), each EDT run in turn with a
query run so that their ratio compares the same machine load. CPU seconds (all
threads) are printed beside the wall time: on a shared machine they are the load-robust figure.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np
import shapely
from scipy import ndimage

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


def _median_wall_cpu(fns, repeat):
    """Median (wall s, CPU s) of each function, run in turn ``repeat`` times after a warm-up,
    so that a ratio of two compares runs under the same machine load."""
    for fn in fns:
        fn()
    wall, cpu = np.zeros((repeat, len(fns))), np.zeros((repeat, len(fns)))
    for r in range(repeat):
        for k, fn in enumerate(fns):
            t, c = time.perf_counter(), time.process_time()
            fn()
            wall[r, k], cpu[r, k] = time.perf_counter() - t, time.process_time() - c
    return list(zip(np.median(wall, axis=0).tolist(), np.median(cpu, axis=0).tolist()))


def _vs_edt(repeat, specs=("vicsek:3", "minkowski:3"), n=1024, pad=8):
    print(f"# exact_distance against scipy's EDT: {n + 2 * pad}² cell centres and 1e6 scattered points")
    print(f"(ratios of CPU seconds; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores at the start)\n")
    print("| base | norm | points | lists s (cpu s) | ring search s (cpu s) | EDT s (cpu s) | lists / EDT | "
          "ring / EDT | list build s | candidates per cell |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    c = (np.arange(-pad, n + pad) + 0.5) / n
    grid = np.stack(np.meshgrid(c, c, indexing="ij"), axis=-1).reshape(-1, 2)
    scattered = np.random.default_rng(1).uniform(c[0], c[-1], size=(1_000_000, 2))
    for spec in specs:
        base = meshes.parse_base(spec)
        inside = base.contains(grid).reshape(len(c), len(c))
        for norm in ("l2", "l1", "linf"):
            code = _kernels.NORM_CODES[norm]
            SegmentIndex(base.segments).candidates(code)  # compile
            idx = SegmentIndex(base.segments)
            t0 = time.perf_counter()
            lists = idx.candidates(code)
            tb = time.perf_counter() - t0
            per_cell = len(lists[-1]) / lists[3] ** 2
            for name, pts in (("grid", grid), ("scattered", scattered)):
                out, arg = np.empty(len(pts)), np.empty(len(pts), dtype=np.int64)
                te, tl = _median_wall_cpu([lambda: ndimage.distance_transform_edt(inside),
                                           lambda: idx.query(pts, norm)], repeat)
                tr, = _median_wall_cpu([lambda: _kernels.query(code, pts, *idx._bucket(), out, arg)], repeat)
                assert np.array_equal(out, idx.query(pts, norm)[0]), "lists and ring search differ"
                print(f"| {spec} | {norm} | {name} | {tl[0]:.3f} ({tl[1]:.3f}) | {tr[0]:.3f} ({tr[1]:.3f}) | "
                      f"{te[0]:.3f} ({te[1]:.3f}) | {tl[1] / te[1]:.2f} | {tr[1] / te[1]:.2f} | {tb:.3f} | "
                      f"{per_cell:.2f} |")
    print()


def _minkowski_unmerged(level: int) -> meshes.Base:
    # The island as 4 * 8**level unit steps (collinear steps not merged), as in the issue's
    # "2,048 segments" for level 3: the tests' hand-built twin of meshes.minkowski.
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    import naive

    return dataclasses.replace(naive.minkowski(level), name=f"minkowski:{level} (unmerged)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only-edt", action="store_true", help="only the comparison with scipy's EDT")
    args = ap.parse_args(argv)
    _vs_edt(max(args.repeat, 5))
    if args.only_edt:
        return 0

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
