"""Grain moves per second of the rolling-grain kernel (one core).

The reference case of issue 3: minkowski:2 at L = 160, z_c = 2, down-side, centre source,
4e6 grains. Run: ``python3 run.py bench lattice [--grains G] [--binary] [--neighbours 8]``.
The first (compiling) call is excluded: a 1000-grain warm-up runs first.
"""

from __future__ import annotations

import argparse
import time

import lattice
import meshes


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--spec", default="minkowski:2")
    p.add_argument("--size", type=int, default=160)
    p.add_argument("--zc", type=int, default=2)
    p.add_argument("--grains", type=int, default=4_000_000)
    p.add_argument("--move", default="down-side")
    p.add_argument("--source", default="centre")
    p.add_argument("--neighbours", type=int, default=4)
    p.add_argument("--binary", action="store_true", help="Head-Rodgers with the paper's z, mix 0.5")
    a = p.parse_args(argv)
    mask = lattice.rasterise(meshes.parse_base(a.spec), a.size)
    kw = dict(source=a.source, move=a.move, neighbours=a.neighbours, seed=1)

    def go(g):
        if a.binary:
            return lattice.run_binary(mask, lattice.PAPER_Z, 0.5, stop=f"grains={g}", **kw)
        return lattice.run(mask, a.zc, stop=f"grains={g}", **kw)

    go(1000)
    t, c = time.perf_counter(), time.process_time()
    r = go(a.grains)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    full = lattice.full_pile(mask, max(lattice.PAPER_Z) if a.binary else a.zc, a.neighbours)
    print(f"{a.spec} L={a.size} z_c={a.zc} {a.move} {a.source} nb={a.neighbours} binary={a.binary}: "
          f"{r.grains_dropped:.3g} grains, {r.moves:.4g} moves in {r.seconds:.2f} s kernel ({wall:.2f} s wall)")
    # On a shared machine the CPU-time figure is the one-core speed; the wall figure includes waiting.
    print(f"  {r.moves / r.seconds / 1e6:.1f} M moves/s wall, {r.moves / cpu / 1e6:.1f} M moves per CPU second, "
          f"{r.moves_per_grain:.1f} moves/grain, "
          f"volume {r.volume / full.sum():.1%} of the full pile, footprint {r.footprint / mask.sum():.1%}, "
          f"first contact at {r.first_contact}")


if __name__ == "__main__":
    main()
