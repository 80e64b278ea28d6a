"""``sandpile lattice run|full SPEC ...``: the rolling-grain automaton and its exact full pile."""

from __future__ import annotations

import sys
import time

from compare.cli._args import add_command, add_group, add_out_dir, fraction, nonneg_int, positive_float, positive_int

__all__ = ["register", "run"]

#: Sites drawn along a side of top.png at most (its axes are about 540 pixels wide).


def _common(p):
    p.add_argument("spec", metavar="SPEC",
                   help="the base: square, vicsek:3, minkowski:2, file:PATH, ... ('sandpile bases list')")
    p.add_argument("--size", type=positive_int, required=True, metavar="L", help="lattice sites along the longer side")
    p.add_argument("--neighbours", type=int, choices=(4, 8), default=4,
                   help="4 (the paper) or 8 (diagonals too, threshold floor(z*sqrt 2)) (default 4)")
    add_out_dir(p, "output folder (created; an earlier output of this command is replaced)", required=True)


def register(subparsers) -> None:
    sub = add_group(subparsers, "lattice", "the rolling-grain lattice automaton",
                    "The rolling-grain automaton (run) and its exact largest pile (full).", ("run", "full"))
    r = add_command(sub, "run", run, "run the automaton; writes DIR/fields.npz, fields.vti, metrics.json, top.png",
                    "Drop grains and roll them. Progress on stderr. A run killed before it "
                    "finishes resumes from DIR.checkpoint.npz when started again with the same options; "
                    "Ctrl-C and SIGTERM write it first and print the command that resumes.")
    _common(r)
    r.add_argument("--zc", "--z-c", dest="zc", type=int, default=None, metavar="Z",
                   help="critical slope z_c in grains per site, single species (default 2)")
    r.add_argument("--source", default="centre", help="centre | rain | point:X,Y (default centre)")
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
    r.add_argument("--animate", type=positive_int, nargs="?", const=0, default=None, metavar="N",
                   help="also write DIR/growth.gif: the top view every N grains (default N: the number of base "
                   "sites; at most 60 frames, thinned as the run goes on); sets --series-every to N")
    f = add_command(sub, "full", run, "the exact largest stable pile; writes DIR/fields.npz, fields.vti, metrics.json, "
                    "top.png", "The largest stable pile, z_c x the taxicab distance to the nearest sink "
                    "(8 neighbours: steps z_c and floor(z_c sqrt 2)), in O(sites); no randomness. "
                    "DIR/fields.npz holds height and mask.")
    _common(f)
    f.add_argument("--zc", "--z-c", dest="zc", type=int, default=2, metavar="Z",
                   help="critical slope z_c in grains per site (default 2)")


def _steady_note(args, mask) -> str | None:
    """Roughly how many grains a steady run needs, or None for the other stop rules.

    It ends after ``window`` consecutive lost grains, which happens only once the pile has
    (nearly) filled up, to at most the full pile: at least about volume + window grains. Measured
    on the square (centre source and rain, L = 16, 32, 48): 2.0 to 5.7 times that, growing with L.
    """
    import numpy as np

    import lattice

    if args.stop != "steady":
        return None
    try:
        z = args.zc if args.species == 1 else max(int(v) for v in args.z.split(","))
    except ValueError:
        return None  # the run refuses the thresholds with its own message
    vol = int(lattice.full_pile(mask, z, args.neighbours).sum(dtype=np.int64))
    win = args.window if args.window is not None else int(mask.sum())
    return (f"steady state needs at least about {vol + win:,} grains (the full pile's {vol:,} + a window of "
            f"{win:,} lost in a row), typically 2-6 times that")


def _check_model_options(args) -> None:
    """Options of the other model are refused, not silently ignored; then the run's defaults."""
    from meshes.errors import InputError

    if args.species == 1 and (args.z is not None or args.mix is not None):
        raise InputError(f"{'--z' if args.z is not None else '--mix'} is for the binary pile: add --species 2")
    if args.species == 2 and args.zc is not None:
        raise InputError("--zc is for one species: with --species 2 give the thresholds as --z Z11,Z12,Z21,Z22")
    if args.window is not None and args.stop != "steady":
        raise InputError(f"--window is the steady stop rule's window: it does nothing with --stop {args.stop}")
    args.zc = 2 if args.zc is None else args.zc
    args.z = "5,4,3,3" if args.z is None else args.z
    args.mix = 0.5 if args.mix is None else args.mix


def _full(args, base, mask, t_command: float) -> int:
    """``lattice full``: the exact largest pile, its metrics and pictures."""
    import numpy as np

    import lattice
    from compare.outputs import atomic_dir, project_version, write_json
    from compare.pile3d import write_pile3d
    from compare.views import plot_top
    from lattice.vtk import fields_of, write_vti

    h = lattice.full_pile(mask, args.zc, args.neighbours)
    metrics = {
        "volume": int(h.sum(dtype=np.int64)), "footprint": int(np.count_nonzero(h)), "base_sites": int(mask.sum()),
        "max_height": int(h.max(initial=0)),
        "params": {"base": args.spec, "size": args.size, "z_c": args.zc, "neighbours": args.neighbours,
                   "kind": "full_pile"},
        "version": project_version(),
        "seconds": time.perf_counter() - t_command,
    }
    with atomic_dir(args.out, args.command_name, args.overwrite) as tmp:
        np.savez_compressed(tmp / "fields.npz", height=h, mask=mask)
        write_vti(tmp / "fields.vti", fields_of(h, mask), 1.0 / args.size, (-1.0 / args.size,) * 2)
        write_json(tmp / "metrics.json", metrics)
        plot_top(tmp / "top.png", base, h, mask, None, f"full pile {args.spec}, L={args.size}, z_c={args.zc}")
        write_pile3d(tmp / "pile3d.png", h, mask, title=f"full pile {args.spec}, L={args.size}, z_c={args.zc}")
    print(f"lattice full {args.spec}: volume {metrics['volume']}, max height {metrics['max_height']} -> {args.out}")
    return 0


class _Progress:
    """The run's progress line on stderr (at most twice a second), with a budget or an ETA; once
    each, that the checkpoint was resumed and what a steady run needs."""

    def __init__(self, args, ckpt, resumed: bool, note: str | None):
        self.args, self.ckpt, self.resumed, self.note = args, ckpt, resumed, note
        self.pending_resume = resumed
        self.t0 = time.perf_counter()
        self.last = 0.0

    def __call__(self, dropped, max_grains, reason):
        args, now = self.args, time.perf_counter()
        if self.pending_resume:  # the checkpoint was accepted: say so once
            self.pending_resume = False
            print(f"lattice run: resumed from {str(self.ckpt)!r}", file=sys.stderr, flush=True)
        if self.note and not args.quiet:  # the options were accepted: what a steady run needs, once
            print(f"lattice run: {self.note}", file=sys.stderr, flush=True)
            self.note = None
        if args.quiet or (reason is None and now - self.last < 0.5):
            return
        self.last = now
        of = f"/{max_grains:.3g}" if max_grains else ""
        el = now - self.t0
        eta = ""
        if reason is None and args.max_seconds:
            eta = f", budget {args.max_seconds - el:.0f} s left"
        elif reason is None and max_grains and dropped and not self.resumed:
            eta = f", ETA {el * (max_grains - dropped) / dropped:.0f} s"
        end = "\n" if reason else ""
        print(f"\rlattice run: {dropped:.4g}{of} grains, {el:.1f} s{eta}"
              f"{' -> ' + reason if reason else ''}   ", end=end, file=sys.stderr, flush=True)


def _simulate(args, base, mask, ckpt, progress):
    """The automaton, animated or not; an interrupt's message says how to resume."""
    import lattice
    from lattice.checkpoint import Interrupted
    from meshes.errors import InputError

    kw = dict(size=args.size, source=args.source, move=args.move, neighbours=args.neighbours, batch=args.batch,
              stop=args.stop, window=args.window, max_moves=args.max_moves, max_seconds=args.max_seconds,
              seed=args.seed, series_every=args.series_every, checkpoint=ckpt,
              checkpoint_every=args.checkpoint_every, progress=progress)
    z = None
    if args.species == 2:
        try:
            z = [int(v) for v in args.z.split(",")]
        except ValueError:
            raise InputError(f"--z {args.z!r}: expected 4 integers z11,z12,z21,z22") from None
    try:
        if args.animate is not None:
            from compare.growth import animated_run

            every = args.animate or int(mask.sum())
            if args.series_every not in (None, every):
                raise InputError(f"--animate {every} takes its frames at the series samples: --series-every must be "
                                 f"{every} or left out")
            for k in ("size", "series_every", "checkpoint_every"):
                kw.pop(k)
            return animated_run(mask, z if args.species == 2 else args.zc, binary=args.species == 2, mix=args.mix,
                                every=every, **kw)
        if args.species == 2:
            return lattice.run_binary(base, z, args.mix, **kw), None
        return lattice.run(base, args.zc, **kw), None
    except Interrupted as exc:
        import shlex

        cmd = shlex.join(["sandpile", *args.argv]) if getattr(args, "argv", None) else "the same command"
        exc.args = (f"checkpoint {str(ckpt)!r} saved at {exc.grains:,} grains; resume with: {cmd}",)
        raise


def _write_run(args, base, res, rec, t_command: float) -> dict:
    """``lattice run``'s folder: fields (npz, vti), metrics, top view, 3-D view, growth GIF."""
    import numpy as np

    from compare.outputs import atomic_dir, project_version, write_json
    from compare.pile3d import write_pile3d
    from compare.views import plot_top
    from lattice.vtk import fields_of, write_vti

    metrics = res.metrics()
    metrics["params"] = {**res.params, "base": args.spec, "size": args.size}
    metrics["seed"] = args.seed
    metrics["version"] = project_version()
    metrics["seconds"] = time.perf_counter() - t_command  # the whole command; the kernel's is kernel_seconds
    with atomic_dir(args.out, args.command_name, args.overwrite) as tmp:
        fields = {"height": res.height, "mask": res.mask, "outflow": res.outflow}
        fields.update({f"series_{k}": v for k, v in res.series.items()})
        if res.top_species is not None:
            fields.update(top_species=res.top_species, stack=res.stack, stack_start=res.stack_start)
            prof = res.species_profile()
            fields.update({f"profile_{k}": v for k, v in prof.items()})
            # The stratification across the middle row of the lattice (0 = empty, else species).
            fields["section_middle_row"] = res.section(res.height.shape[1] // 2)
        np.savez_compressed(tmp / "fields.npz", **fields)
        write_vti(tmp / "fields.vti", fields_of(res.height, res.mask, res.outflow, res.top_species), 1.0 / args.size,
                  (-1.0 / args.size,) * 2)
        write_json(tmp / "metrics.json", metrics)
        zdesc = f"z={args.z}, mix={args.mix}" if args.species == 2 else f"z_c={args.zc}"
        title = f"{args.spec}, L={args.size}, {zdesc}, {args.source}, {args.move}, {res.grains_dropped} grains"
        plot_top(tmp / "top.png", base, res.height, res.mask, res.top_species, title)
        write_pile3d(tmp / "pile3d.png", res.height, res.mask, top_species=res.top_species, title=title)
        if rec is not None:
            from compare.growth import write_growth_gif

            gif = write_growth_gif(tmp / "growth.gif", [rec], [f"{args.spec}, L={args.size}, {zdesc}"], base)
            metrics["growth_gif"] = gif
            write_json(tmp / "metrics.json", metrics)
    return metrics


def run(args) -> int:
    import os
    from pathlib import Path

    import lattice
    from lattice.memory import check_memory
    from meshes import parse_base

    if args.lattice_command == "run":
        _check_model_options(args)
    t_command = time.perf_counter()
    base = parse_base(args.spec)
    # Before any work: the job's peak memory against what the machine has (a binary run checks
    # again with its species stack once the largest pile is known).
    check_memory(args.size, "full" if args.lattice_command == "full" else "binary" if args.species == 2 else "run")
    mask = lattice.rasterise(base, args.size)
    if args.lattice_command == "full":
        return _full(args, base, mask, t_command)
    out = Path(args.out)
    ckpt = out.with_name(out.name + ".checkpoint.npz")
    progress = _Progress(args, ckpt, ckpt.exists(), _steady_note(args, mask))
    res, rec = _simulate(args, base, mask, ckpt, progress)
    if progress.pending_resume and not args.quiet:  # a finished run's checkpoint: no kernel call, no progress call
        print(f"lattice run: resumed from {str(ckpt)!r} (the run had finished)", file=sys.stderr, flush=True)
    metrics = _write_run(args, base, res, rec, t_command)
    from compare.growth import frames_file

    for done in (ckpt, frames_file(ckpt)):  # the checkpoint and, with --animate, its frames
        if done.exists():
            os.remove(done)
    print(f"lattice run {args.spec}: {res.grains_dropped} grains ({res.stop_reason}), volume {res.volume}, "
          f"{metrics['moves_per_second'] or 0:.3g} moves/s -> {args.out}")
    return 0
