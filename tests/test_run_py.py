"""run.py, the set-up-and-run entry point: its commands map to the right programs (set-up not run here)."""

import importlib.util
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _run_py(monkeypatch):
    spec = importlib.util.spec_from_file_location("run_py", ROOT / "run.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    calls = []
    monkeypatch.setattr(mod, "ensure_env", lambda: calls.append("ensure_env"))
    monkeypatch.setattr(mod, "_run", lambda args, cwd=None: calls.append((args, cwd)) or 0)
    return mod, calls


def test_bench_runs_the_benchmark_with_the_projects_python_in_the_callers_folder(monkeypatch):
    mod, calls = _run_py(monkeypatch)
    assert mod.main(["bench", "lattice", "--grains", "1000"]) == 0
    (args, cwd), = [c for c in calls if c != "ensure_env"]
    assert args == [str(mod.PYTHON), str(ROOT / "benchmarks" / "bench_lattice.py"), "--grains", "1000"]
    assert cwd is None and calls[0] == "ensure_env"


def test_bench_refuses_an_unknown_name_before_any_set_up(monkeypatch):
    r = subprocess.run([sys.executable, str(ROOT / "run.py"), "bench", "nope"], capture_output=True, text=True)
    names = ", ".join(sorted(f.stem.removeprefix("bench_") for f in (ROOT / "benchmarks").glob("bench_*.py")))
    assert r.returncode == 2 and f"expected one of {names}" in r.stderr, r.stderr
    mod, calls = _run_py(monkeypatch)
    assert mod.main(["bench"]) == 2 and calls == []


def test_an_interrupt_of_the_wrapper_alone_stops_the_child_and_returns_its_code():
    # Ctrl-C reaches the whole process group; a signal sent to run.py alone is passed on, and
    # the wrapper returns the child's exit code instead of a traceback of its own.
    import os
    import signal
    import time

    child = "import sys, time\ntry:\n    time.sleep(60)\nexcept KeyboardInterrupt:\n    print('child stopped', file=sys.stderr); sys.exit(130)"
    wrapper = ("import importlib.util, sys\n"
               f"spec = importlib.util.spec_from_file_location('run_py', {str(ROOT / 'run.py')!r})\n"
               "mod = importlib.util.module_from_spec(spec); spec.loader.exec_module(mod)\n"
               f"sys.exit(mod._run([sys.executable, '-c', {child!r}], None))")
    proc = subprocess.Popen([sys.executable, "-c", wrapper], stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)  # both interpreters started
    os.kill(proc.pid, signal.SIGINT)
    err = proc.communicate(timeout=30)[1]
    assert proc.returncode == 130 and "child stopped" in err and "Traceback" not in err, err
