"""``sandpile lattice run|full SPEC ...``: the rolling-grain automaton and its exact full pile."""

from __future__ import annotations

import sys
import time

from compare.cli._args import fraction, nonneg_int, output_dir, positive_float, positive_int

__all__ = ["register", "run"]

#: Sites drawn along a side of top.png at most (its axes are about 540 pixels wide).
_PLOT_SITES = 640


def _common(p):
    p.add_argument("spec", metavar="SPEC",
                   help="the base: square, vicsek:3, minkowski:2, file:PATH, ... ('sandpile bases list')")
    p.add_argument("--size", type=positive_int, required=True, metavar="L", help="lattice sites along the longer side")
    p.add_argument("--neighbours", type=int, choices=(4, 8), default=4,
                   help="4 (the paper) or 8 (diagonals too, threshold floor(z*sqrt 2)) (default 4)")
    p.add_argument("--out", type=output_dir, required=True, metavar="DIR", help="output folder (replaced atomically)")


def register(subparsers) -> None:
    p = subparsers.add_parser("lattice", help="the rolling-grain lattice automaton",
                              description="The rolling-grain automaton (run) and its exact largest pile (full).")
    sub = p.add_subparsers(dest="lattice_command", required=True, parser_class=type(p), metavar="{run,full}")
    r = sub.add_parser("run", help="run the automaton; writes DIR/fields.npz, DIR/metrics.json, DIR/top.png",
                       description="Drop grains and roll them. Progress on stderr. A run killed before it "
                       "finishes resumes from DIR.checkpoint.npz when started again with the same options.")
    _common(r)
    r.add_argument("--zc", type=int, default=None, metavar="Z",
                   help="critical slope z_c in grains per site, single species (default 2)")
    r.add_argument("--source", default="center", help="center | rain | point:X,Y (default center)")
    r.add_argument("--move", default="down-side", help="down-side (default) | down")
    r.add_argument("--species", type=int, choices=(1, 2), default=1,
                   help="1 (default) or 2 (binary, Head-Rodgers; thresholds --z, feed --mix)")
    r.add_argument("--z", default=None, metavar="Z11,Z12,Z21,Z22",
                   help="binary thresholds, --species 2 only (default the paper's 5,4,3,3)")
    r.add_argument("--mix", type=fraction, default=None, metavar="P",
                   help="fraction of species 1 in the feed, --species 2 only (default 0.5)")
    r.add_argument("--batch", type=positive_int, default=1, metavar="N", help="grains dropped at once (default 1)")
    r.add_argument("--stop", default="steady", help="steady | first-contact | grains=G | budget (default steady)")
    r.add_argument("--window", type=int, default=None, metavar="W",
                   help="steady window: consecutive lost grains (default the number of base sites)")
    r.add_argument("--max-moves", type=positive_int, default=None, metavar="M",
                   help="stop after M moves (any stop rule; default no limit)")
    r.add_argument("--max-seconds", type=positive_float, default=None, metavar="T",
                   help="stop after T seconds of rolling (any stop rule; default no limit)")
    r.add_argument("--series-every", type=positive_int, default=None, metavar="K",
                   help="record the time series every K grains (default the number of base sites)")
    r.add_argument("--seed", type=nonneg_int, default=0, metavar="S", help="random seed (default 0)")
    r.add_argument("--checkpoint-every", type=positive_float, default=60.0, metavar="T",
                   help="save DIR.checkpoint.npz every T seconds (default 60)")
    r.add_argument("--quiet", action="store_true", help="no progress line")
    r.set_defaults(func=run)
    f = sub.add_parser("full", help="the exact largest stable pile; writes DIR/fields.npz, metrics.json, top.png",
                       description="The largest stable pile, z_c x the taxicab distance to the nearest sink "
                       "(8 neighbours: steps z_c and floor(z_c sqrt 2)), in O(sites); no randomness. "
                       "DIR/fields.npz holds height and mask.")
    _common(f)
    f.add_argument("--zc", type=int, default=2, metavar="Z",
                   help="critical slope z_c in grains per site (default 2)")
    f.set_defaults(func=run)


def _version():
    import importlib.metadata

    try:
        return importlib.metadata.version("fractal-sandpiles")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - not installed
        return None


def _plot(path, height, mask, top_species, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import ListedColormap

    fig, ax = plt.subplots(figsize=(6, 6), dpi=120)
    ext = (0, mask.shape[0] / max(mask.shape), 0, mask.shape[1] / max(mask.shape))
    # The axes are about 540 pixels wide: every k-th site (views, no copy) draws the same picture as
    # all of them, without matplotlib's float64 copies of a full-size field.
    k = max(1, -(-max(mask.shape) // _PLOT_SITES))
    height, mask = height[::k, ::k], mask[::k, ::k]
    top_species = None if top_species is None else top_species[::k, ::k]
    if top_species is None:
        im = ax.imshow(np.ma.masked_where(~mask, height).T, origin="lower", extent=ext, cmap="viridis",
                       interpolation="nearest")
        fig.colorbar(im, ax=ax, shrink=0.8, label="height (grains)")
    else:
        # Off base grey, bare base white, species 1 dark, species 2 light (as in the paper's Fig. 6).
        code = np.where(mask, top_species.astype(int) + 1, 0)
        ax.imshow(code.T, origin="lower", extent=ext, interpolation="nearest", vmin=0, vmax=3,
                  cmap=ListedColormap(["0.75", "white", "#5b3a1a", "#f0e0b0"]))
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def run(args) -> int:
    import os
    from pathlib import Path

    import numpy as np

    import lattice
    from compare.cli._io import atomic_dir, write_json
    from lattice.memory import check_memory
    from meshes import parse_base
    from meshes.errors import InputError

    if args.lattice_command == "run":  # options of the other model are refused, not silently ignored
        if args.species == 1 and (args.z is not None or args.mix is not None):
            raise InputError(f"{'--z' if args.z is not None else '--mix'} is for the binary pile: add --species 2")
        if args.species == 2 and args.zc is not None:
            raise InputError("--zc is for one species: with --species 2 give the thresholds as --z Z11,Z12,Z21,Z22")
        if args.window is not None and args.stop != "steady":
            raise InputError(f"--window is the steady stop rule's window: it does nothing with --stop {args.stop}")
        args.zc = 2 if args.zc is None else args.zc
        args.z = "5,4,3,3" if args.z is None else args.z
        args.mix = 0.5 if args.mix is None else args.mix
    base = parse_base(args.spec)
    # Before any work: the job's peak memory against what the machine has (a binary run checks
    # again with its species stack once the largest pile is known).
    check_memory(args.size, "full" if args.lattice_command == "full" else "binary" if args.species == 2 else "run")
    mask = lattice.rasterise(base, args.size)
    if args.lattice_command == "full":
        h = lattice.full_pile(mask, args.zc, args.neighbours)
        metrics = {
            "volume": int(h.sum(dtype=np.int64)), "footprint": int(np.count_nonzero(h)), "base_sites": int(mask.sum()),
            "max_height": int(h.max(initial=0)),
            "params": {"base": args.spec, "size": args.size, "z": args.zc, "neighbours": args.neighbours,
                       "kind": "full_pile"},
            "version": _version(),
        }
        with atomic_dir(args.out) as tmp:
            np.savez_compressed(tmp / "fields.npz", height=h, mask=mask)
            write_json(tmp / "metrics.json", metrics)
            _plot(tmp / "top.png", h, mask, None, f"full pile {args.spec}, L={args.size}, z_c={args.zc}")
        print(f"lattice full {args.spec}: volume {metrics['volume']}, max height {metrics['max_height']} -> {args.out}")
        return 0

    out = Path(args.out)
    ckpt = out.with_name(out.name + ".checkpoint.npz")
    t0 = time.perf_counter()
    last = [0.0]

    def progress(dropped, max_grains, reason):
        now = time.perf_counter()
        if args.quiet or (reason is None and now - last[0] < 0.5):
            return
        last[0] = now
        of = f"/{max_grains:.3g}" if max_grains else ""
        end = "\n" if reason else ""
        print(f"\rlattice run: {dropped:.4g}{of} grains, {time.perf_counter() - t0:.1f} s"
              f"{' -> ' + reason if reason else ''}   ", end=end, file=sys.stderr, flush=True)

    kw = dict(size=args.size, source=args.source, move=args.move, neighbours=args.neighbours, batch=args.batch,
              stop=args.stop, window=args.window, max_moves=args.max_moves, max_seconds=args.max_seconds,
              seed=args.seed, series_every=args.series_every, checkpoint=ckpt,
              checkpoint_every=args.checkpoint_every, progress=progress)
    if args.species == 2:
        try:
            z = [int(v) for v in args.z.split(",")]
        except ValueError:
            raise InputError(f"--z {args.z!r}: expected 4 integers z11,z12,z21,z22") from None
        res = lattice.run_binary(base, z, args.mix, **kw)
    else:
        res = lattice.run(base, args.zc, **kw)
    metrics = res.metrics()
    metrics["params"] = {**res.params, "base": args.spec, "size": args.size}
    metrics["seed"] = args.seed
    metrics["version"] = _version()
    with atomic_dir(out) as tmp:
        fields = {"height": res.height, "mask": res.mask, "outflow": res.outflow}
        fields.update({f"series_{k}": v for k, v in res.series.items()})
        if res.top_species is not None:
            fields.update(top_species=res.top_species, stack=res.stack, stack_start=res.stack_start)
            prof = res.species_profile()
            fields.update({f"profile_{k}": v for k, v in prof.items()})
            # The stratification across the middle row of the lattice (0 = empty, else species).
            fields["section_middle_row"] = res.section(res.height.shape[1] // 2)
        np.savez_compressed(tmp / "fields.npz", **fields)
        write_json(tmp / "metrics.json", metrics)
        zdesc = f"z={args.z}, mix={args.mix}" if args.species == 2 else f"z_c={args.zc}"
        _plot(tmp / "top.png", res.height, res.mask, res.top_species,
              f"{args.spec}, L={args.size}, {zdesc}, {args.source}, {args.move}, {res.grains_dropped} grains")
    if ckpt.exists():
        os.remove(ckpt)
    print(f"lattice run {args.spec}: {res.grains_dropped} grains ({res.stop_reason}), volume {res.volume}, "
          f"{metrics['moves_per_second'] or 0:.3g} moves/s -> {args.out}")
    return 0
