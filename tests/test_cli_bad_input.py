"""The bad-input catalogue of the whole CLI: exit code 2, one line naming the problem, nothing written.

Each case runs ``main(argv)`` in an empty working folder holding only the fixture files
below, with the mesh cache pointed inside it; afterwards the folder must be exactly as
before (no output folder, no checkpoint, no cache entry), stdout empty, and stderr one
line ``sandpile ...: error: ...`` containing the words that name the problem.
"""

import pytest

from compare.cli import COMMANDS, main

FILES = {
    "notpoly.txt": "hello world\nthis is not a polygon\n",
    "bowtie.csv": "0 0\n1 1\n1 0\n0 1\n",
    "twopts.csv": "0 0\n1 0\n",
    "afile": "an ordinary file where an output folder is expected\n",
    "good.toml": '[[lattice]]\nbase = "square"\nsize = 8\nz_c = 1\n',
    "broken.toml": "[[lattice]\n",
    "unknown_top.toml": 'colour = 1\n[[lattice]]\nbase = "square"\nsize = 8\nz_c = 1\n',
    "unknown_group.toml": '[[lattice]]\nbase = "square"\nsize = 8\nz_c = 1\nspeed = 3\n',
    "unknown_kind.toml": '[[avalanche]]\nbase = "square"\n',
    "zc.toml": '[[lattice]]\nbase = "square"\nsize = 8\nz_c = 2.5\n',
    "size0.toml": '[[pile]]\nbase = "square"\nsize = 0\nz_c = 1\n',
    "sizeneg.toml": '[[lattice]]\nbase = "square"\nsize = -3\nz_c = 1\n',
    "family.toml": '[[lattice]]\nbase = "blob:3"\nsize = 8\nz_c = 1\n',
    "planfile.toml": '[[continuum]]\nbase = "file:missing.csv"\n',
    "nanpoint.toml": '[[lattice]]\nbase = "square"\nsize = 8\nz_c = 1\nsource = "point:nan,0.5"\n',
    "hugesize.toml": '[[lattice]]\nbase = "square"\nsize = 100000\nz_c = 1\n',
    "binary.csv": b"\x00\x01\x02\xff\xfe",
    "h0.toml": '[[continuum]]\nbase = "square"\nh0 = 2\n',
    "notes/": None,
    "notes/mine.txt": "someone's notes\n",
    # issue 10: unbounded work on accepted inputs, each now refused up front with its numbers
    "seeds.toml": '[[lattice]]\nbase = "square"\nsize = 8\nz_c = 1\nseeds = 1000000\n',
    "cross.toml": '[[lattice]]\nbase = "square"\nz_c = 1\nseeds = 20000\nsize = [' + ", ".join(
        str(v) for v in range(8, 1008)) + "]\n",
    "huge.csv": 40 * 2**20,  # a sparse file of 40 MiB: refused by its size, never read
    "huge.toml": 2 * 2**20,
}

# (argv, words the message must contain). Grouped by the problem.
CASES = [
    # malformed spec strings
    ("bases show vicsek:", ["vicsek:", "integer"]),
    ("bases show vicsek:x", ["vicsek:x", "integer"]),
    ("bases show rect:1", ["rect:1", "rect:W:H"]),
    ("bases show disk:0", ["disk", "sides"]),
    ("mesh vicsek:-1 --h 0.1 --out m.msh", ["vicsek", "level", "-1"]),
    ("lattice run convex:5 --size 8 --zc 2 --out o", ["convex:5"]),
    # unknown families
    ("bases show blob:3", ["unknown family 'blob'"]),
    ("mesh blob:3 --h 0.1 --out m.msh", ["unknown family 'blob'"]),
    ("lattice run blob:3 --size 8 --zc 2 --out o", ["unknown family 'blob'"]),
    ("lattice full blob:3 --size 8 --zc 2 --out o", ["unknown family 'blob'"]),
    ("continuum solve blob:3 --h 0.1 --out o", ["unknown family 'blob'"]),
    ("continuum exact blob:3 --out o", ["unknown family 'blob'"]),
    ("compare blob:3 --size 8 --zc 2 --out o", ["unknown family 'blob'"]),
    # negative or zero sizes
    ("lattice run square --size 0 --zc 2 --out o", ["--size", "positive integer", "'0'"]),
    ("lattice run square --size -5 --zc 2 --out o", ["--size", "'-5'"]),
    ("lattice full square --size 0 --zc 2 --out o", ["--size", "'0'"]),
    ("mesh square --h 0 --out m.msh", ["--h", "positive", "'0'"]),
    ("mesh square --h -1 --out m.msh", ["--h", "'-1'"]),
    ("continuum solve square --h 0 --out o", ["--h", "positive", "'0'"]),
    ("continuum convergence square --h0 0 --out o", ["--h0", "'0'"]),
    ("continuum convergence square --levels 0 --out o", ["--levels", "0"]),
    ("continuum exact square --grid 0 --out o", ["grid", "0"]),
    ("compare square --size 0 --zc 2 --out o", ["--size", "0"]),
    ("sweep good.toml --out o --workers 0", ["--workers", "'0'"]),
    ("sweep size0.toml --out o", ["pile[0].size", "positive integer", "0"]),
    ("sweep sizeneg.toml --out o", ["lattice[0].size", "-3"]),
    # z_c not an integer (or not positive)
    ("lattice run square --size 8 --zc 2.5 --out o", ["--zc", "'2.5'"]),
    ("lattice run square --size 8 --zc two --out o", ["--zc", "'two'"]),
    ("lattice run square --size 8 --zc 0 --out o", ["z_c", "positive integer", "0"]),
    ("lattice full square --size 8 --zc 1.5 --out o", ["--zc", "'1.5'"]),
    ("compare square --size 8 --zc 2.5 --out o", ["--zc", "'2.5'"]),
    ("sweep zc.toml --out o", ["lattice[0].z_c", "positive integer", "2.5"]),
    # other bad values
    ("lattice run square --size 8 --zc 2 --stop forever --out o", ["stop", "'forever'"]),
    ("lattice run square --size 8 --zc 2 --source nowhere --out o", ["source", "'nowhere'"]),
    ("continuum solve square --h 0.1 --k -1 --out o", ["--k", "'-1'"]),
    ("continuum convergence square --method magic --out o", ["--method", "'magic'"]),
    ("continuum convergence square --method hopf-lax, --out o", ["--method", "'hopf-lax,'"]),
    ("continuum convergence square --levels 50 --out o", ["--levels", "at most 8"]),
    ("continuum convergence square --h0 5 --out o", ["--h0", "<= 1"]),
    ("continuum convergence square --lp-max-nodes 0 --out o", ["--lp-max-nodes", "'0'"]),
    ("continuum convergence square --norm l1 --method heat --out o", ["heat", "l2"]),
    ("continuum convergence disk --mesh grid --out o", ["grid", "disk"]),
    # files that do not exist or are not polygons
    ("bases show file:missing.csv", ["missing.csv"]),
    ("lattice run file:missing.csv --size 8 --zc 2 --out o", ["missing.csv"]),
    ("bases show file:notpoly.txt", ["notpoly.txt", "two columns"]),
    ("continuum exact file:notpoly.txt --out o", ["notpoly.txt"]),
    ("bases show file:bowtie.csv", ["intersects itself"]),
    ("mesh file:bowtie.csv --h 0.1 --out m.msh", ["intersects itself"]),
    ("bases show file:twopts.csv", ["3 distinct vertices"]),
    ("sweep planfile.toml --out o", ["continuum[0].base", "missing.csv"]),
    ("sweep family.toml --out o", ["lattice[0].base", "unknown family 'blob'"]),
    # plans: missing, broken, unknown keys
    ("sweep missing.toml --out o", ["missing.toml", "no such file"]),
    ("sweep broken.toml --out o", ["broken.toml", "not valid TOML"]),
    ("sweep unknown_top.toml --out o", ["unknown key 'colour'"]),
    ("sweep unknown_group.toml --out o", ["lattice[0]", "unknown key 'speed'"]),
    ("sweep unknown_kind.toml --out o", ["unknown key 'avalanche'"]),
    ("sweep good.toml --out o --scheduler nonsense", ["scheduler", "nonsense"]),
    # an output folder that is a file
    ("sweep good.toml --out afile", ["afile", "existing file"]),
    ("lattice full square --size 8 --zc 2 --out afile", ["afile", "existing file"]),
    ("compare square --size 8 --zc 2 --out afile", ["afile", "existing file"]),
    ("lattice run square --size 8 --zc 2 --out afile", ["afile", "existing file"]),
    ("continuum solve square --h 0.2 --out afile", ["afile", "existing file"]),
    ("continuum convergence square --levels 1 --h0 0.2 --method hopf-lax --out afile", ["afile", "existing file"]),
    ("continuum exact square --grid 16 --out afile", ["afile", "existing file"]),
    ("reproduce --quick --out afile", ["afile", "existing file"]),
    # unknown subcommands and options
    ("frobnicate", ["invalid choice", "frobnicate"]),
    ("lattice run square --size 8 --zc 2 --out o --bogus", ["unrecognized", "--bogus"]),
    ("reproduce --bogus", ["unrecognized", "--bogus"]),
    # found by hand (README/UX review): refused up front, before any progress line or output
    ("lattice run square --size 8 --zc 2 --source point:nan,0.5 --out o", ["point:nan,0.5", "finite"]),
    ("lattice run square --size 100000 --zc 2 --out o", ["100,000", "GB available"]),
    ("sweep hugesize.toml --out o", ["lattice[0].size", "GB available"]),
    ("sweep nanpoint.toml --out o", ["lattice[0].source", "finite"]),
    ("sweep h0.toml --out o", ["continuum[0].h0", "exceeds"]),
    ("lattice run square --size 8 --zc 2 --mix 0.5 --out o", ["--mix", "--species 2"]),
    ("lattice run square --size 8 --zc 2 --species 2 --out o", ["--zc", "--species 2"]),
    ("lattice run square --size 8 --zc 2 --checkpoint-every 0 --out o", ["--checkpoint-every", "'0'"]),
    ("lattice run square --size 8 --zc 2 --max-seconds -1 --out o", ["--max-seconds", "'-1'"]),
    ("mesh square --h 0.1 --h-min 0.5 --refine --out m.msh", ["h_min", "0.5"]),
    ("mesh square --h 1e-6 --out m.msh", ["triangles", "larger h"]),
    ("bases show square --out x.txt", ["x.txt", ".png"]),
    ("continuum solve square --h 0.1 --method heat --norm l1 --out o", ["heat", "l2"]),
    ("continuum solve square --h 0.1 --method fmm --out o", ["--method", "'fmm'", "hopf-lax, lp"]),
    ("continuum solve square --h 0.1 --angle 200 --out o", ["--angle", "'200'"]),
    ("continuum solve square --h 0.1 --adapt -1 --out o", ["--adapt", "'-1'"]),
    ("continuum solve square --h 5 --out o", ["h = 5", "exceeds"]),
    ("continuum exact square --k 0 --out o", ["--k", "'0'"]),
    ("compare square --size 8 --zc 2 --seed -1 --out o", ["--seed", "'-1'"]),
    ("lattice run square --size 8 --stop first-contact --window 5 --out o", ["--window", "steady"]),
    ("mesh square --h 0.1 --h-min 0.01 --out m.msh", ["--h-min", "--refine"]),
    ("continuum exact square --grid 16 --min-angle 200 --out o", ["--min-angle", "'200'"]),
    ("bases show file:binary.csv", ["binary.csv", "not a text file"]),
    ("lattice run square --size 8 --zc 2 --out afile/sub", ["afile", "is a file, not a folder"]),
    ("compare square --size 8 --zc 2 --out afile/sub", ["afile", "is a file, not a folder"]),
    ("sweep good.toml --out afile/sub", ["afile", "is a file, not a folder"]),
    ("reproduce --quick --out afile/sub", ["afile", "is a file, not a folder"]),
    ("continuum exact square --grid 16 --out afile/sub", ["afile", "is a file, not a folder"]),
    ("mesh square --h 0.1 --out afile/m.msh", ["afile", "is a file, not a folder"]),
    ("bases show square --out afile/x.png", ["afile", "is a file, not a folder"]),
    # an output folder that is someone else's non-empty folder (sweeps only write into their own)
    ("sweep good.toml --out notes", ["notes", "not empty", "holds no sweep"]),
    # issue 10, item 3: every resource bounded before work starts, the refusal giving estimate and limit
    ("bases show file:/dev/zero", ["/dev/zero", "limit 33,554,432 bytes"]),
    ("bases show file:huge.csv", ["huge.csv", "41,943,040 bytes", "limit"]),
    ("lattice run file:huge.csv --size 8 --zc 2 --out o", ["huge.csv", "limit"]),
    ("sweep seeds.toml --out o", ["1,000,000 tasks", "limit 50,000"]),
    ("sweep seeds.toml --out o --dry-run", ["1,000,000 tasks", "limit 50,000"]),
    ("sweep cross.toml --out o --dry-run", ["20,000,000 tasks", "limit 50,000"]),
    ("sweep huge.toml --out o", ["huge.toml", "limit 1,048,576 bytes"]),
    ("lattice run square --size 16 --batch 1000000000 --out o", ["batch 1,000,000,000", "moves", "limit"]),
    ("mesh vicsek:7 --h 0.1 --out m.msh", ["125,004 boundary vertices", "about", "limit of 50,000"]),
    ("mesh disk:100000 --h 0.05 --out m.msh", ["100,000 boundary vertices", "limit of 50,000"]),
    ("continuum solve disk:100000 --h 0.05 --out o", ["100,000 boundary vertices", "limit"]),
    ("continuum exact disk:120000 --grid 16 --out o", ["120,000 vertices", "ridges", "about", "limit of 100,000"]),
    ("compare square --zc 1000000 --out o", ["outflow run", "45,760,086,016 grains", "limit 1,000,000,000"]),
    ("continuum solve lshape --h 0.1 --adapt 30 --out o", ["--adapt 30", "elements after step", "limit 2,000,000"]),
    ("compare square --size 8 --zc 2 --max-seconds 0 --out o", ["--max-seconds", "'0'"]),
    ("reproduce --quick --max-seconds -1 --out o", ["--max-seconds", "'-1'"]),
    # issue 10, item 5: write errors are one line before any work
    ("lattice full square --size 8 --zc 2 --out /proc/x", ["/proc/x", "cannot be written"]),
    ("lattice full square --size 8 --zc 2 --out /sys/x", ["/sys/x", "cannot be written"]),
    ("lattice full square --size 8 --zc 2 --out " + "n" * 300, ["--out", "File name too long"]),
    ("lattice run square --size 8 --zc 2 --out " + "n" * 240, ["240 bytes long", "limit here"]),
    ("mesh square --h 0.1 --out /proc/x.msh", ["/proc/x.msh", "cannot be written"]),
    ("sweep good.toml --out /proc/x", ["/proc/x", "cannot be written"]),
    ("continuum exact square --grid 8 --out /sys/x", ["/sys/x", "cannot be written"]),
]


def _snapshot(root):
    return sorted((str(p.relative_to(root)), p.stat().st_size, p.stat().st_mtime_ns) for p in root.rglob("*"))


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    for name, text in FILES.items():
        if text is None:
            (tmp_path / name).mkdir()
        elif isinstance(text, int):  # a sparse file of that many bytes (zeros)
            with open(tmp_path / name, "wb") as f:
                f.truncate(text)
        elif isinstance(text, bytes):
            (tmp_path / name).write_bytes(text)
        else:
            (tmp_path / name).write_text(text)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("SANDPILE_CACHE", str(tmp_path / "cache"))
    return tmp_path


def _argv(case) -> str:
    return case.values[0] if hasattr(case, "values") else case[0]


@pytest.mark.parametrize("argv, words", CASES, ids=[None if hasattr(c, "values") else c[0] for c in CASES])
def test_bad_input(workdir, capsys, argv, words):
    before = _snapshot(workdir)
    args = argv.split()
    try:
        rc = main(args)
    except SystemExit as exc:  # argparse errors exit through the parser
        rc = exc.code
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1, f"not one line: {err!r}"
    assert lines[0].startswith("sandpile") and "error:" in lines[0], lines[0]
    for w in words:
        assert w.lower() in lines[0].lower(), f"{w!r} not in {lines[0]!r}"
    assert out == ""
    assert _snapshot(workdir) == before, "something was written"


def test_the_catalogue_covers_every_subcommand():
    covered = {_argv(c).split()[0] for c in CASES}
    assert set(COMMANDS) <= covered, f"no bad-input case for {sorted(set(COMMANDS) - covered)}"


def _one_line(capsys, rc, want_rc, words):
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert rc == want_rc, err
    assert len(lines) == 1 and lines[0].startswith("sandpile"), err
    for w in words:
        assert w.lower() in lines[0].lower(), f"{w!r} not in {lines[0]!r}"
    return out


def test_a_bad_matplotlib_backend_is_one_line_before_any_work(workdir, capsys, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "nonsense")
    before = _snapshot(workdir)
    _one_line(capsys, main("lattice full square --size 8 --zc 2 --out o".split()), 2, ["MPLBACKEND", "'nonsense'"])
    assert _snapshot(workdir) == before



def test_a_bad_matplotlib_backend_leaves_matplotlib_importable(tmp_path):
    # In a fresh interpreter, where the check is matplotlib's first import: after the refusal,
    # the same process still imports and uses matplotlib (a half-failed import used not to).
    import subprocess
    import sys

    code = ("import os; from compare.cli import main; os.environ['MPLBACKEND'] = 'nonsense'; "
            "assert main('lattice full square --size 8 --zc 2 --out o'.split()) == 2; "
            "del os.environ['MPLBACKEND']; import matplotlib.pyplot as plt; plt.figure(); print('ok')")
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0 and res.stdout.strip() == "ok", res.stderr[-2000:]


def test_a_file_with_too_many_vertices_is_refused(workdir, capsys):
    import meshes

    n = meshes.MAX_VERTICES + 1
    (workdir / "many.csv").write_text("".join(f"{i} {i * i % 7}\n" for i in range(n)))
    _one_line(capsys, main(["bases", "show", "file:many.csv"]), 2, [f"{n:,} vertices", "limit"])


def test_a_closed_pipe_is_a_quiet_exit(tmp_path):
    import subprocess
    import sys

    cli = [sys.executable, "-c", "import sys; from compare.cli import main; sys.exit(main(sys.argv[1:]))"]
    # 'bases list' prints many lines: with stdout closed at once every print hits a broken pipe
    proc = subprocess.Popen(cli + ["bases", "show", "vicsek:3"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            cwd=tmp_path)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) in (0, 141) and err == "", err


def test_an_unexpected_exception_is_one_line_exit_1(workdir, capsys, monkeypatch):
    from compare.cli import bases

    def boom(args):
        raise ZeroDivisionError("deliberate")

    monkeypatch.setattr(bases, "run", boom)
    _one_line(capsys, main(["bases", "list"]), 1, ["ZeroDivisionError", "deliberate", "SANDPILE_TRACEBACK"])


def test_a_disk_error_at_the_end_is_one_line_exit_1(workdir, capsys, monkeypatch):
    import errno

    from compare import outputs

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device", "o/fields.npz")

    monkeypatch.setattr(outputs, "write_json", full)
    _one_line(capsys, main("lattice full square --size 8 --zc 2 --out o".split()), 1, ["No space left", "fields.npz"])
    assert not (workdir / "o").exists()


def test_max_seconds_stops_a_comparison_with_one_line_and_nothing_written(workdir, capsys):
    # L = 128 takes seconds, far beyond the budget on any machine; the stop comes at 0.3 s.
    rc = main("compare square --size 128 --zc 2 --max-seconds 0.3 --out o".split())
    out, err = capsys.readouterr()
    last = err.strip().splitlines()[-1]
    assert rc == 1 and last == "sandpile compare: error: stopped by --max-seconds 0.3 before the end; nothing was written"
    assert not (workdir / "o").exists() and not list(workdir.glob(".o.*"))


@pytest.mark.parametrize("spec, h, steps", [("lshape", 0.2, 6), ("square", 0.1, 3), ("vicsek:2", 0.1, 3), ("koch:2", 0.1, 3),
                                            ("vicsek:2", 0.05, 2)])
def test_the_adapt_estimate_bounds_the_elements_it_allows(spec, h, steps):
    """The up-front estimate of --adapt is an upper bound of what refinement really builds."""
    import numpy as np

    import meshes
    from compare.cli.continuum_solve import ADAPT_GROWTH, FIRST_MESH_FACTOR
    from continuum.adapt import adapt
    from continuum.solve import solve

    base = meshes.parse_base(spec)
    est = FIRST_MESH_FACTOR * (2.0 * base.area / (np.sqrt(3) / 2 * h * h) + 2 * base.n_vertices)
    sols = adapt(solve(meshes.mesh(base, h), "l2", 1.0, "hopf-lax"), steps=steps)
    assert sols[0].mesh.t.shape[1] <= est
    for i, s in enumerate(sols[1:]):
        est *= ADAPT_GROWTH[min(i, len(ADAPT_GROWTH) - 1)]
        assert s.mesh.t.shape[1] <= est, (spec, i + 1, s.mesh.t.shape[1], est)


def test_the_time_budget_never_interrupts_an_import(tmp_path, monkeypatch):
    """A budget that runs out during an import stops the command after it, never half-way.

    Python leaves the modules a failed import had loaded in place; stopping one half-way broke
    matplotlib for the next command run in the same process."""
    import sys
    import time

    from compare.cli import _args

    (tmp_path / "slow_module_for_budget.py").write_text(
        "import time\ntime.sleep(0.3)\nDONE = True\n\n\ndef wait():\n    time.sleep(5)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    t0 = time.perf_counter()
    with pytest.raises(_args.OutOfTime):
        with _args.time_budget(0.05):
            import slow_module_for_budget

            slow_module_for_budget.wait()
    assert sys.modules["slow_module_for_budget"].DONE
    assert time.perf_counter() - t0 < 2  # stopped soon after the import, not at the end of wait()
    sys.modules.pop("slow_module_for_budget")
