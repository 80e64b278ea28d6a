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
    monkeypatch.setattr(mod.subprocess, "run", lambda args, cwd=None: calls.append((args, cwd)) or
                        subprocess.CompletedProcess(args, 0))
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
