"""The ``sandpile`` command line: ``main(argv=None)`` dispatching to one module per subcommand."""

from __future__ import annotations

import argparse
import importlib
import sys

from compare.outputs import check_out_dir, check_out_file, project_version
from meshes.errors import InputError

__all__ = ["main"]

#: Subcommand modules of this package; each defines ``register(subparsers)``, which adds its
#: parser and sets ``func`` to a callable ``func(args) -> int``. Heavy imports live inside ``func``.
COMMANDS = ("bases", "compare", "continuum", "lattice", "mesh", "reproduce", "sweep")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str):  # noqa: D102 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sandpile", description="Sandpiles on fractal bases: the rolling-grain lattice automaton, "
                     "the continuum critical-slope pile, and their cross-checks. 'sandpile SUB --help' for one command.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {project_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser,
                                metavar="{" + ",".join(COMMANDS) + "}")
    for name in COMMANDS:
        importlib.import_module(f"compare.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 success, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    # the same prefix as argparse's own errors: "sandpile lattice run: error: ..."
    name = " ".join(filter(None, ("sandpile", args.command, getattr(args, f"{args.command}_command", None))))
    args.command_name = name.removeprefix("sandpile ")
    try:
        # an existing --out that is not this command's own earlier output is refused before any work
        if getattr(args, "out_kind", None) == "dir" and args.out is not None:
            check_out_dir(args.out, args.command_name, args.overwrite)
        elif getattr(args, "out_kind", None) == "file" and args.out is not None:
            check_out_file(args.out, args.overwrite)
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return 130
