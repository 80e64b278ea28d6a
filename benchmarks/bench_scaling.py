"""Cost growth of every stage: time at four or more sizes and the fitted exponent of each.

    python benchmarks/bench_scaling.py [--quick]

Each stage is timed in CPU seconds (median of ``--repeat`` runs for runs under a second, after
a warm-up run at the smallest size so JIT compilation is excluded) at growing sizes n, and the exponent p of t ~ n^p is the
least-squares slope of log t against log n. Stages and their size n:

* parse + validate (vertices): ``meshes.parse_base("vicsek:k")``, k = 3..6;
* rasterise (L): ``lattice.rasterise(vicsek:4, L)``;
* full pile (L): ``lattice.full_pile`` on that raster;
* lattice run to first contact (L): ``lattice.run(vicsek:3 raster, 2, stop="first-contact")``,
  centre source; grains and moves are fitted too (time = moves / speed);
* exact distance (points): ``continuum.exact_distance(minkowski:3, n uniform points)``, n from
  1e5, the index (candidate lists) built by the warm-up, as it is cached per base;
* exact ridges l2 and l1 (vertices): ``continuum.exact_ridges`` on vicsek:3..6 (l1: 2..5);
* Gmsh mesh (elements): ``meshes.mesh(vicsek:3, h, cache=False)``, h = 0.02 / 2^k;
* FEM solve hopf-lax (nodes): ``continuum.solve(mesh, "l2", method="hopf-lax")`` on those meshes.

The machine this runs on may be shared: CPU time (not wall time) and each stage's sizes back to
back keep the exponents load-robust; the exponent of the last two sizes is the asymptotic one
(small sizes carry fixed costs) and a stage whose last-pair exponent exceeds the expected one by
more than 0.25 is flagged.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def _median(fn, repeat):
    # CPU seconds of this process (all its threads), not wall time: on a shared machine the
    # wall time of a stage swings with the load, its CPU time much less. Runs under a second
    # are repeated and the median kept.
    ts = []
    out = None
    while True:
        t = time.process_time()
        out = fn()
        ts.append(time.process_time() - t)
        if len(ts) >= repeat or ts[0] > 1.0:
            return float(np.median(ts)), out


def _fit(n, t):
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def _stages(quick):
    import lattice
    import meshes
    from continuum import exact_distance, exact_ridges, solve

    v3 = meshes.parse_base("vicsek:3")
    v4 = meshes.parse_base("vicsek:4")
    mk3 = meshes.parse_base("minkowski:3")
    rng = np.random.default_rng(0)
    masks = {}

    def raster(L):
        masks[L] = lattice.rasterise(v4, L)
        return masks[L]

    def first_contact(L):
        r = lattice.run(lattice.rasterise(v3, L), 2, source="centre", stop="first-contact", seed=1)
        return {"grains": r.grains_dropped, "moves": r.moves}

    def ridges(spec, norm):
        return lambda n: exact_ridges(meshes.parse_base(spec.format(n)), norm)

    Ls = [256, 512, 1024, 2048] if quick else [1024, 2048, 4096, 8192]
    hs = [0.04, 0.02, 0.01, 0.005] if quick else [0.02, 0.01, 0.005, 0.0025]
    meshes_by_h = {}

    def mesh(h):
        meshes_by_h[h] = meshes.mesh(v3, h, cache=False)
        return meshes_by_h[h]

    # name, size label, sizes, run(size) -> object, size of the run (n), expected exponent, why,
    # and the size of the warm-up run (default the smallest)
    return [
        ("parse + validate", "vertices", [3, 4, 5, 6], lambda k: meshes.parse_base(f"vicsek:{k}"),
         lambda k, b: len(b.segments), 1.0, "one pass over the vertices (union on the integer lattice)"),
        ("rasterise", "L", Ls, raster, lambda L, m: L, 2.0, "scanline: L rows x (segments + L sites)"),
        ("full pile", "L", Ls, lambda L: lattice.full_pile(masks[L], 2), lambda L, h: L, 2.0, "two chamfer passes"),
        ("lattice run to first contact", "L", [216, 432, 864, 1728] if quick else [432, 864, 1728, 3456],
         first_contact,
         lambda L, r: L, None, "grains ~ L^3 (volume of the pile) times moves per grain"),
        ("exact distance", "points", [10**5, 3 * 10**5, 10**6, 4 * 10**6],
         lambda n: exact_distance(mk3, rng.random((n, 2)), "l2"), lambda n, d: n, 1.0, "2-6 segments per point"),
        ("exact ridges l2", "vertices", [3, 4, 5] + ([] if quick else [6]), ridges("vicsek:{}", "l2"),
         lambda k, r: len(meshes.parse_base(f"vicsek:{k}").segments), 1.0,
         "Voronoi diagram n log n, then per-edge work"),
        ("exact ridges l1", "vertices", [2, 3, 4, 5], ridges("vicsek:{}", "l1"),
         lambda k, r: len(meshes.parse_base(f"vicsek:{k}").segments), 1.0, "per-vertex and per-edge work"),
        ("Gmsh mesh", "elements", hs, mesh, lambda h, m: m.t.shape[1], 1.0, "Delaunay n log n"),
        ("FEM solve hopf-lax", "nodes", hs, lambda h: solve(meshes_by_h[h], "l2", method="hopf-lax"),
         lambda h, s: meshes_by_h[h].p.shape[1], 1.0, "ideal: a sweep per node times a bounded sweep count"),
    ]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="smaller sizes (about a minute)")
    args = ap.parse_args(argv)
    t_all = time.perf_counter()
    print("| stage | size n | sizes | seconds | exponent (all sizes) | exponent (last two) | expected | note |")
    print("|---|---|---|---|---|---|---|---|")
    flagged = []
    for name, label, sizes, run, size_of, expected, why in _stages(args.quick):
        run(sizes[0])  # warm-up: compilation, caches (exact distance: its candidate lists too)
        ns, ts, extra = [], [], {}
        for s in sizes:
            t, out = _median(lambda: run(s), args.repeat)
            ns.append(size_of(s, out))
            ts.append(t)
            if isinstance(out, dict):
                for k, v in out.items():
                    extra.setdefault(k, []).append(v)
        p = _fit(ns, ts)
        p_last = _fit(ns[-2:], ts[-2:])
        note = why
        for k, v in extra.items():
            note += f"; {k} ~ n^{_fit(ns, v):.2f}"
        if name == "lattice run to first contact":
            expected = _fit(ns, extra["moves"])  # time is moves / speed: the speed must not fall
        # Small sizes carry fixed costs (imports, thread starts): the last pair is the asymptote.
        flag = " (faster than expected)" if p_last > expected + 0.25 else ""
        if flag:
            flagged.append(name)
        print(f"| {name} | {label} | {', '.join(f'{n:,}' for n in ns)} | "
              f"{', '.join(f'{t:.3g}' for t in ts)} | {p:.2f} | {p_last:.2f}{flag} | {expected:.2f} | {note} |")
    print(f"\nflagged: {', '.join(flagged) or 'none'}; total {time.perf_counter() - t_all:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
