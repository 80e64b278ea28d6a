"""The ``sandpile`` command line: ``main(argv=None)`` dispatching to one module per subcommand."""

from __future__ import annotations

import argparse
import contextlib
import errno
import importlib
import io
import os
import signal
import sys
import warnings

from compare.cli._args import OutOfTime, check_writable, time_budget
from compare.outputs import check_out_dir, check_out_file, project_version
from meshes.errors import InputError

__all__ = ["main"]

#: Subcommand modules of this package; each defines ``register(subparsers)``, which adds its
#: parser and sets ``func`` to a callable ``func(args) -> int``. Heavy imports live inside ``func``.
COMMANDS = ("bases", "compare", "continuum", "lattice", "mesh", "reproduce", "sweep")

#: Operating-system errors a user fixes by giving another path (exit 2, like bad input).
_PATH_ERRNOS = {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENAMETOOLONG, errno.ENOENT, errno.ENOTDIR,
                errno.EISDIR, errno.EEXIST, errno.EXDEV}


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


@contextlib.contextmanager
def _sigterm_raises():
    """SIGTERM raises KeyboardInterrupt (as SIGINT does), so both end in the same clean-up."""

    def handler(signum, frame):
        exc = KeyboardInterrupt("terminated (SIGTERM)")
        exc.signum = signum
        raise exc

    try:
        old = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


@contextlib.contextmanager
def _one_line_warnings(name: str):
    """Warnings from the library as one line each: ``sandpile mesh: warning: ...``."""
    old = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"{name}: warning: {' '.join(str(message).split())}", file=sys.stderr)

    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = old


def _check_backend() -> None:
    """Refuse an invalid ``MPLBACKEND`` before any work (matplotlib would raise on import, after it)."""
    name = os.environ.get("MPLBACKEND")
    if not name:
        return
    # matplotlib's first import reads MPLBACKEND and raises half-way on a bad one, which leaves
    # its submodules loaded and breaks every later import in the same process: import it
    # without the variable, then validate the name.
    del os.environ["MPLBACKEND"]
    try:
        from matplotlib import rcsetup
    finally:
        os.environ["MPLBACKEND"] = name
    try:
        rcsetup.validate_backend(name)
    except ValueError:
        raise InputError(f"MPLBACKEND={name!r} is not a matplotlib backend: unset it (the CLI writes "
                         "files with Agg)") from None


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so the interpreter's final flush stays quiet."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError, io.UnsupportedOperation):  # pytest's capture has no real fd
        pass


def _os_error(name: str, exc: OSError) -> int:
    """One line for an operating-system error: exit 2 when the user's path is the problem, else 1."""
    where = f" {exc.filename!r}" if exc.filename else ""
    why = exc.strerror or str(exc)
    print(f"{name}: error: cannot write or read{where}: {why}", file=sys.stderr)
    return 2 if exc.errno in _PATH_ERRNOS else 1


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code.

    0 success, 1 a failure that is not the input's fault (a task failed, the disk filled up,
    a bug: one line, ``SANDPILE_TRACEBACK=1`` shows the traceback), 2 bad input, 130 an
    interrupt (SIGINT; 143 SIGTERM), 141 a closed pipe on stdout (as a process killed by SIGPIPE).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    # the same prefix as argparse's own errors: "sandpile lattice run: error: ..."
    name = " ".join(filter(None, ("sandpile", args.command, getattr(args, f"{args.command}_command", None))))
    args.command_name = name.removeprefix("sandpile ")
    args.argv = list(sys.argv[1:] if argv is None else argv)  # to print the exact command that resumes a run
    try:
        with _sigterm_raises(), _one_line_warnings(name):
            _check_backend()
            # an existing --out that is not this command's own earlier output is refused before any work
            if getattr(args, "out_kind", None) == "dir" and args.out is not None:
                check_out_dir(args.out, args.command_name, args.overwrite)
            elif getattr(args, "out_kind", None) == "file" and args.out is not None:
                check_out_file(args.out, args.overwrite)
            if getattr(args, "out", None) is not None:
                check_writable(args.out)
            with time_budget(getattr(args, "budget", None)):
                return int(args.func(args) or 0)
    except OutOfTime as exc:
        print(f"{name}: error: stopped by --max-seconds {exc.args[0]:g} before the end; nothing was written",
              file=sys.stderr)
        return 1
    except InputError as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        # a fresh line: a progress line ending in "\r" may be on the terminal
        print(f"\n{name}: interrupted{': ' + str(exc) if str(exc) else ''}", file=sys.stderr)
        return 128 + getattr(exc, "signum", signal.SIGINT)
    except BrokenPipeError:
        _quiet_stdout()
        return 141
    except OSError as exc:
        return _os_error(name, exc)
    except Exception as exc:
        if os.environ.get("SANDPILE_TRACEBACK"):
            raise
        msg = " ".join(str(exc).split()) or "(no message)"
        # A solver that says why it stopped (a tolerance not reached within the node limit) is an
        # answer, not a bug. Its module is loaded if it raised: no import of continuum here.
        solver = sys.modules.get("continuum.errors")
        if solver is not None and isinstance(exc, solver.SolverError):
            print(f"{name}: error: {msg}", file=sys.stderr)
            return 1
        print(f"{name}: error: {type(exc).__name__}: {msg} (a bug? SANDPILE_TRACEBACK=1 shows where)",
              file=sys.stderr)
        return 1
