"""``sandpile reproduce [--quick] [--out DIR]``: the paper's figures and every agreement number in one folder."""

from __future__ import annotations

from compare.cli._args import add_budget, add_out_dir

__all__ = ["register", "run"]


def register(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="reproduce and extend the paper: figures and report.md",
                              description="The paper's figures on its base koch-quadratic:3 (vicsek:3 beside it), "
                              "its claims tested, and every agreement number with its tolerance in one folder: "
                              "DIR/report.md (open it first), figures, growth.gif, summary.json. About 50 s on 2 "
                              "quiet cores (--quick 5 s), in two processes; the wall time depends on the machine's "
                              "load (report.md lists both per section). Progress on stderr.")
    p.add_argument("--quick", action="store_true", help="small sizes and fewer seeds (about 5 s)")
    add_out_dir(p, "output folder, relative to the current folder (default out/reproduce; an earlier "
                "reproduce output there is replaced)", default="out/reproduce")
    add_budget(p, "the whole reproduction")
    p.set_defaults(func=run)


def run(args) -> int:
    import sys
    from pathlib import Path

    from compare.outputs import atomic_dir
    from compare.reproduce import reproduce

    with atomic_dir(args.out, args.command_name, args.overwrite) as tmp:
        reproduce(Path(tmp), quick=args.quick, progress=True)
    print(f"sandpile reproduce: wrote {Path(args.out) / 'report.md'}", file=sys.stderr)
    return 0
