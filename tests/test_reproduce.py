"""``sandpile reproduce``: every section on a tiny configuration; no work done twice."""

import collections
import importlib
import json

import numpy as np
import pytest

import lattice
import meshes
from compare import claims
from compare.cli import main
from compare.reproduce import FULL, QUICK, SECTIONS, Config, Study, reproduce

TINY = Config(
    paper_base="vicsek:2",
    fig1=(("square", "square", 32), ("vicsek:2", "vicsek:2", 27)),
    ridge_sizes={"lshape": (16, 32)},
    fig5=(("vicsek:2", 27), ("lshape", 16)),
    height_sizes={"lshape": (16, 32, 48, 64)},
    height_maps=(("disk", 32),),
    outflow_sizes={"square": (16,), "vicsek:2": (27,)},
    outflow_bins={"square": 16, "vicsek:2": 18},
    cone=(("square", 21),),
    screening=(("vicsek:2", 27), ("minkowski:2", 52)), screening_zcs=(1, 4), screening_grains=(1, 4),
    screening_seeds=(0, 1),
    segregation=(("vicsek:2", 27, "centre"),), binary_seeds=(0, 1), binary_grains_per_site=5.0,
    growth=("vicsek:2", 27, 2.0, 4),
    convergence=(Study("square", "l2", 2, methods=("hopf-lax",)), Study("square", "l1", 2, methods=("hopf-lax",))),
    fig6_bases=("vicsek:2",),
)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """One tiny run, every call of rasterise / full_pile / exact_ridges / run / mesh counted by its arguments."""
    out = tmp_path_factory.mktemp("reproduce")
    calls = collections.Counter()
    mp = pytest.MonkeyPatch()
    er = importlib.import_module("continuum.exact_ridges")

    def key(a):
        if isinstance(a, np.ndarray):
            return (a.shape, hash(a.tobytes()))
        return getattr(a, "name", a) if not isinstance(a, (list, dict)) else str(a)

    def counting(name, fn):
        def wrapped(*args, **kw):
            calls[(name, *map(key, args), *sorted((k, key(v)) for k, v in kw.items()))] += 1
            return fn(*args, **kw)
        return wrapped

    # The library calls them through the package (lattice.rasterise) or the defining module.
    for mod, name in ((lattice, "rasterise"), (lattice, "full_pile"), (lattice, "run"), (lattice, "run_binary"),
                      (er, "exact_ridges"), (meshes, "mesh")):
        mp.setattr(mod, name, counting(name, getattr(mod, name)))
    import continuum

    mp.setattr(continuum, "exact_ridges", er.exact_ridges)
    try:
        s = reproduce(out, config=TINY, progress=False, background=False)
    finally:
        mp.undo()
    return out, s, calls


def test_tiny_writes_every_figure_and_section(tiny):
    out, s, _ = tiny
    summary = json.loads((out / "summary.json").read_text())
    assert summary["mode"] == "custom"  # neither QUICK nor FULL: the label says so
    report = (out / "report.md").read_text()
    names = [n for key, *_ in SECTIONS for n in summary["figures"][key]]
    assert {"fig1_bases.png", "fig2_pile3d.png", "fig5_fractal_ridges.png", "fig6_binary.png", "screening.png",
            "outflow.png", "heights_disk.png", "growth.gif", "convergence.png", "convergence.csv"} <= set(names)
    for n in names:
        assert (out / n).stat().st_size > 0, n
        if not n.endswith(".csv"):
            assert f"]({n})" in report, n
    assert [k for k, *_ in SECTIONS] == [k for k in summary["seconds"] if k not in ("finish", "total")]


def test_tiny_numbers_meet_their_claims(tiny):
    _, s, _ = tiny
    # lshape is lattice-aligned at 16 and 32: the ridge tolerance of compare.claims.
    assert all(r["ridge_hausdorff"] <= claims.RIDGE_HALF_DIAGONAL for r in s["ridge_convergence"])
    assert all(r["rain_is_full_pile"] for r in s["fig5"])
    down = [r for r in s["screening"]["cone"] if r["move"] == "down"]
    assert down and all(r["cone_linf"] <= claims.CONE_DOWN_EXCESS for r in down)
    st = s["screening"]["studies"][0]
    assert np.shape(st["active_fraction"]) == (2, 2) and np.all(np.isfinite(st["active_fraction_std"]))
    g = s["growth"]
    assert g["frames"] == 5 and g["zcs"] == [1, 4] and g["bytes"] > 0  # 4 frames + the end state


def test_tiny_claims_are_judged_with_numbers(tiny):
    out, s, _ = tiny
    got = {(c["claim"], c["base"]): c for c in s["claims"]}
    assert {c.key for c in claims.CLAIMS} == {k for k, _ in got}
    seg = got[("segregation", "vicsek:2")]
    row = s["segregation"][0]
    assert seg["holds"] == bool(row["contrast"] > 0 and row["p_t"] < claims.SIGNIFICANCE)
    assert row["p_flip"] >= 2 / 2**2  # two seeds: the sign-flip test cannot go lower
    # The lattice-aligned vicsek:2 rain pile: a branched network within the bound (the Figure 5 claim).
    assert got[("ridges", "vicsek:2")]["holds"] is True
    report = (out / "report.md").read_text()
    for c in s["claims"]:
        assert c["evidence"] in report


def test_no_work_done_twice(tiny):
    *_, calls = tiny
    twice = {k: n for k, n in calls.items() if n > 1 and k[0] in ("rasterise", "exact_ridges", "run", "run_binary",
                                                                   "mesh")}
    assert not twice, twice
    # The l1 and l2 studies of the square mesh the same sizes: each Gmsh mesh is built once.
    assert sum(n for k, n in calls.items() if k[0] == "mesh") == 2
    # full_pile: once per (mask, z_c) from compare; every lattice.run calls it twice itself
    # (its slope invariant, lattice.automaton), which this counts too.
    runs = sum(n for k, n in calls.items() if k[0] in ("run", "run_binary"))
    fp = collections.Counter({k: n for k, n in calls.items() if k[0] == "full_pile"})
    assert sum(fp.values()) <= len(fp) + 2 * runs


def _without_timings(x):
    """The summary without what depends on the machine's speed (every key ending in ``seconds``)."""
    if isinstance(x, dict):
        return {k: _without_timings(v) for k, v in x.items() if not str(k).endswith("seconds")}
    if isinstance(x, (list, tuple)):
        return [_without_timings(v) for v in x]
    return x


def test_the_background_process_changes_no_number_and_no_figure(tiny, tmp_path):
    out, s, _ = tiny  # run with background=False
    s2 = reproduce(tmp_path, config=TINY, progress=False, background=True)
    a, b = (json.loads((d / "summary.json").read_text()) for d in (out, tmp_path))
    assert _without_timings(a) == _without_timings(b)
    assert set(s2["background_seconds"]) == {k for k, *_ in SECTIONS}
    for key, *_ in SECTIONS:
        assert s2["background_seconds"][key] <= s2["cpu_seconds"][key] + s2["seconds"]["total"]
        for name in s["figures"][key]:
            if not name.startswith("convergence."):  # they hold the measured solve times
                assert (out / name).read_bytes() == (tmp_path / name).read_bytes(), name


def test_configs_are_complete_and_aligned():
    for cfg in (QUICK, FULL):
        assert cfg.paper_base == "koch-quadratic:3" and cfg.fig5[0][0] == cfg.paper_base
        assert cfg.paper_base in cfg.fig6_bases and cfg.growth[0] == cfg.paper_base
        assert set(cfg.outflow_sizes) == set(cfg.outflow_bins)
        assert list(cfg.screening_grains) == sorted(cfg.screening_grains)
        # The ridge claims (Hausdorff <= half a diagonal) need L a multiple of the denominator.
        for spec, sizes in cfg.ridge_sizes.items():
            if spec == "koch-quadratic:3":
                continue  # the paper's base: checked once it builds (issue 9)
            b = meshes.parse_base(spec)
            if b.integer is not None:
                assert all(L % int(b.integer.denominator) == 0 for L in sizes), (spec, sizes)


@pytest.mark.slow
def test_reproduce_quick_cli(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "--quick"]) == 0
    s = json.loads((tmp_path / "out" / "reproduce" / "summary.json").read_text())
    assert s["mode"] == "quick" and s["paper_base"] == "koch-quadratic:3"
    assert {c["base"] for c in s["claims"]} >= {"koch-quadratic:3", "vicsek:3", "minkowski:2"}

