"""Set up and run fractal-sandpiles on a fresh machine with nothing but Python >= 3.11 and pip.

    python3 run.py reproduce [--quick] [--out DIR]   # the main job (sandpile reproduce)
    python3 run.py test [PYTEST ARGS]                 # the whole test suite
    python3 run.py sandpile ARGS...                   # any CLI command
    python3 run.py bench NAME [ARGS]                  # benchmarks/bench_NAME.py with the project's Python

The first call creates ``.venv`` beside this file and installs the project with its
test extra into it; later calls reinstall only when ``pyproject.toml`` changed.
``reproduce``, ``sandpile`` and ``bench`` work in the current folder (``out/reproduce`` lands there).
"""

import hashlib
import os
import signal
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PYTHON = BIN / ("python.exe" if os.name == "nt" else "python")
STAMP = VENV / ".installed"


def _fingerprint() -> str:
    return hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()


def ensure_env() -> None:
    """Create the virtual environment and install the project if needed."""
    if sys.version_info < (3, 11):
        sys.exit("fractal-sandpiles needs Python >= 3.11, this is " + sys.version.split()[0])
    if not PYTHON.exists():
        print(f"[run.py] creating virtual environment in {VENV.name}/", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    if STAMP.exists() and STAMP.read_text() == _fingerprint():
        return
    print("[run.py] installing fractal-sandpiles and its dependencies (once)", flush=True)
    pip = [str(PYTHON), "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run(pip + ["install", "-e", f"{ROOT}[test]"], check=True)
    STAMP.write_text(_fingerprint())


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in {"reproduce", "test", "sandpile", "bench"}:
        print(__doc__, file=sys.stderr if argv else sys.stdout)  # an unknown command is an error
        return 2
    if argv[0] == "bench":  # checked before any set-up: a typo costs nothing
        names = sorted(p.stem[len("bench_"):] for p in (ROOT / "benchmarks").glob("bench_*.py"))
        if len(argv) < 2 or argv[1] not in names:
            print(f"run.py bench: expected one of {', '.join(names)}", file=sys.stderr)
            return 2
    ensure_env()
    cmd, rest = argv[0], argv[1:]
    if cmd == "test":
        args = [str(PYTHON), "-m", "pytest", *rest]
    elif cmd == "bench":
        args = [str(PYTHON), str(ROOT / "benchmarks" / f"bench_{rest[0]}.py"), *rest[1:]]
    elif cmd == "reproduce":
        args = [str(BIN / "sandpile"), "reproduce", *rest]
    else:
        args = [str(BIN / "sandpile"), *rest]
    # The tests run from the project folder; CLI commands from the caller's, so that relative
    # paths (--out DIR, file:PATH) mean what they say.
    return _run(args, cwd=ROOT if cmd == "test" else None)


def _run(args, cwd) -> int:
    """The child's exit code. Ctrl-C reaches the child too (one process group), which stops
    cleanly and says so; here an interrupt only passes on to the child if it was sent to this
    process alone, and waits for it: no traceback of the wrapper over the child's message."""
    child = subprocess.Popen(args, cwd=cwd)
    while True:
        try:
            return child.wait()
        except KeyboardInterrupt:
            if child.poll() is None:
                child.send_signal(signal.SIGINT)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
