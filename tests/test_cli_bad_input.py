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
    ("continuum convergence square --lp-max-dofs 0 --out o", ["--lp-max-dofs", "'0'"]),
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
]


def _snapshot(root):
    return sorted((str(p.relative_to(root)), p.stat().st_size, p.stat().st_mtime_ns) for p in root.rglob("*"))


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    for name, text in FILES.items():
        if text is None:
            (tmp_path / name).mkdir()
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
