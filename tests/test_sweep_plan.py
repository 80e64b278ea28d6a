"""Sweep plans, seeds, tables, statistics and single tasks (no dask cluster needed)."""

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from compare.sweep import KINDS, load_plan, parse_plan, read_table, summarise, task_seed, write_table
from compare.sweep.tasks import RESULT, is_finished, read_result, run_task
from meshes.errors import InputError
from stand_in_kinds import KINDS as NOISE_KINDS
from stand_in_kinds import noise


def _plan(**group):
    return parse_plan({"seed": 7, "noise": [group]}, NOISE_KINDS, source="p.toml")


def test_expansion_is_the_cross_product_times_replicates():
    plan = _plan(n=[1, 2, 3], mode=["ok", "slow"], seeds=4)
    assert len(plan) == 3 * 2 * 4
    assert len({t.id for t in plan.tasks}) == len(plan)
    assert len({t.seed for t in plan.tasks}) == len(plan)
    assert [t.id for t in plan.tasks] == sorted(t.id for t in plan.tasks)
    assert {t.params["n"] for t in plan.tasks} == {1, 2, 3}


def test_seeds_depend_on_identity_not_position():
    a = _plan(n=[1, 2, 3], seeds=3)
    b = parse_plan({"seed": 7, "noise": [{"n": [3, 1], "seeds": 3}, {"n": 2, "seeds": [2, 0, 1]}, {"n": 3}]},
                   NOISE_KINDS)
    assert {t.id: t.seed for t in a.tasks} == {t.id: t.seed for t in b.tasks}
    t = a.tasks[0]
    assert t.seed == task_seed(7, "noise", t.params, t.replicate)
    # The seed is SeedSequence(root, spawn_key=hash(identity)): a new root changes every seed and id.
    c = parse_plan({"seed": 8, "noise": [{"n": [1, 2, 3], "seeds": 3}]}, NOISE_KINDS)
    assert not {t.seed for t in a.tasks} & {t.seed for t in c.tasks}
    assert not {t.id for t in a.tasks} & {t.id for t in c.tasks}


def test_duplicate_tasks_are_merged():
    plan = parse_plan({"noise": [{"n": [1, 2]}, {"n": 2}]}, NOISE_KINDS)
    # The second group's n = 2 is the first group's task (same identity): one task, not two.
    ref = parse_plan({"noise": [{"n": [1, 2]}]}, NOISE_KINDS)
    assert [(t.id, t.seed, t.params) for t in plan.tasks] == [(t.id, t.seed, t.params) for t in ref.tasks]
    assert sorted(t.params["n"] for t in plan.tasks) == [1, 2]


@pytest.mark.parametrize(
    "data, words",
    [
        ({"noise": [{"n": 1}], "sed": 3}, ["unknown key 'sed'"]),
        ({"noise": [{"n": 1, "colour": "red"}]}, ["noise[0]", "unknown key 'colour'"]),
        ({"noise": [{"mode": "ok"}]}, ["noise[0]", "missing key 'n'"]),
        ({"noise": [{"n": 0}]}, ["noise[0].n", "positive integer"]),
        ({"noise": [{"n": -2}]}, ["noise[0].n", "positive integer"]),
        ({"noise": [{"n": 2.5}]}, ["noise[0].n", "positive integer"]),
        ({"noise": [{"n": True}]}, ["noise[0].n", "positive integer"]),
        ({"noise": [{"n": []}]}, ["noise[0].n", "empty list"]),
        ({"noise": [{"n": 1, "mode": "fast"}]}, ["noise[0].mode", "expected one of"]),
        ({"noise": [{"n": 1, "seeds": 0}]}, ["noise[0].seeds", "positive"]),
        ({"noise": [{"n": 1, "seeds": [1, 1]}]}, ["noise[0].seeds", "repeated"]),
        ({"noise": [{"n": 1}], "seed": -1}, ["seed must be a non-negative integer"]),
        ({"noise": "n=1"}, ["array of tables"]),
        ({"seed": 1}, ["no tasks"]),
    ],
)
def test_bad_plans_name_the_problem(data, words):
    with pytest.raises(InputError) as err:
        parse_plan(data, NOISE_KINDS, source="p.toml")
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith("p.toml")
    for w in words:
        assert w in msg


def test_deterministic_kinds_take_no_seeds():
    with pytest.raises(InputError, match=r"pile\[0\]: unknown key 'seeds'"):
        parse_plan({"pile": [{"base": "square", "size": 8, "z_c": 1, "seeds": 2}]}, KINDS)
    plan = parse_plan({"pile": [{"base": ["square", "lshape"], "size": 8, "z_c": [1, 2]}]}, KINDS)
    assert len(plan) == 4 and all(t.seed is None and t.replicate is None for t in plan.tasks)


def test_base_specs_are_checked_up_front():
    with pytest.raises(InputError, match=r"pile\[0\]\.base: .*unknown family 'blob'"):
        parse_plan({"pile": [{"base": "blob:3", "size": 8, "z_c": 1}]}, KINDS, source="p.toml")


def test_load_plan_errors(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_plan(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[[pile]\nbase = 'square'\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_plan(bad)
    good = tmp_path / "good.toml"
    good.write_text("seed = 3\n[[pile]]\nbase = 'square'\nsize = [4, 8]\nz_c = 2\n")
    plan = load_plan(good)
    assert plan.name == "good" and plan.seed == 3 and len(plan) == 2


def test_table_round_trips_doubles_exactly(tmp_path, rng):
    recs = [{"id": f"t{i}", "kind": "noise", "status": "ok", "replicate": i, "seed": 2**63 + i,
             "params": {"n": i + 1, "base": "vicsek:2"},
             "observables": {"x": float(v), "n": 5, "flag": bool(v > 0)}, "error": ""}
            for i, v in enumerate(rng.standard_normal(20))]
    rows = read_table_after_write(recs, tmp_path / "t.csv")
    assert [r["id"] for r in rows] == sorted(r["id"] for r in recs)
    by_id = {r["id"]: r for r in rows}
    assert [by_id[r["id"]]["x"] for r in recs] == [r["observables"]["x"] for r in recs]  # bit-exact
    assert rows[0]["n_out"] == 5 and rows[0]["n"] == 1  # an observable named like a parameter is renamed
    assert by_id["t3"]["seed"] == 2**63 + 3 and isinstance(by_id["t3"]["flag"], bool)


def read_table_after_write(recs, path):
    write_table(recs, path)
    header = path.read_text().splitlines()[0].split(",")
    assert header[:5] == ["id", "kind", "status", "replicate", "seed"] and header[-1] == "error"
    return read_table(path)


def test_summary_matches_numpy(rng):
    vals = rng.standard_normal((3, 5))
    recs = []
    for g in range(3):
        for r in range(5):
            recs.append({"id": f"{g}-{r}", "kind": "noise", "params": {"n": g}, "replicate": r, "status": "ok",
                         "observables": {"x": float(vals[g, r]), "hit": bool(vals[g, r] > 0), "label": "a"}})
    recs.append({"id": "2-9", "kind": "noise", "params": {"n": 2}, "replicate": 9, "status": "failed",
                 "observables": {}})
    recs.append({"id": "3-0", "kind": "noise", "params": {"n": 3}, "replicate": 0, "status": "ok",
                 "observables": {"x": 1.5}})
    groups = summarise(recs)
    assert [g["params"]["n"] for g in groups] == [0, 1, 2, 3]
    for g in range(3):
        s = groups[g]["stats"]
        # mean/std of 5 doubles: a few ulps of O(1) values
        assert_allclose(s["x"]["mean"], vals[g].mean(), rtol=0, atol=1e-15)
        assert_allclose(s["x"]["std"], vals[g].std(ddof=1), rtol=1e-14)
        assert_allclose(s["x"]["sem"], vals[g].std(ddof=1) / math.sqrt(5), rtol=1e-14)
        assert s["hit"]["mean"] == np.mean(vals[g] > 0)
        assert "label" not in s  # strings are not averaged
    assert groups[2]["n_failed"] == 1 and groups[2]["n"] == 5
    assert groups[3]["stats"]["x"] == {"mean": 1.5, "std": None, "sem": None, "n": 1}


def test_run_task_success_and_failure(tmp_path):
    plan = _plan(n=[4], mode=["ok", "raise"], seeds=1)
    ok, bad = sorted(plan.tasks, key=lambda t: t.params["mode"])
    rec = run_task(ok.record(), tmp_path, noise)
    assert rec["status"] == "ok" and is_finished(tmp_path, ok.id)
    x = np.load(tmp_path / ok.id / "draws.npy")
    assert_allclose(x, np.random.default_rng(ok.seed).standard_normal(4), rtol=0, atol=0)
    assert rec["observables"]["mean"] == float(x.mean())
    assert read_result(tmp_path / ok.id)["files"] == ["draws.npy"]
    rec = run_task(bad.record(), tmp_path, noise)
    assert rec["status"] == "failed" and rec["error"] == "RuntimeError: deliberate failure for n=4"
    assert not is_finished(tmp_path, bad.id)
    assert sorted(p.name for p in (tmp_path / bad.id).iterdir()) == [RESULT]
    assert not list(tmp_path.glob(".*"))  # no partial or scratch folder left behind


def test_run_task_interrupted_leaves_nothing(tmp_path):
    (t,) = _plan(n=3).tasks

    def interrupted(params, seed, folder, scratch):
        (folder / "half.npy").write_bytes(b"12")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_task(t.record(), tmp_path, interrupted)
    # Only the (empty) scratch folder stays, for a resumed task's checkpoints; no partial result.
    assert [p.name for p in tmp_path.iterdir()] == [f".{t.id}.work"]


def test_non_finite_observable_is_a_failure(tmp_path):
    (t,) = _plan(n=3).tasks
    rec = run_task(t.record(), tmp_path, lambda p, s, f, c: {"x": math.inf})
    assert rec["status"] == "failed" and "not finite" in rec["error"]
    assert json.loads((tmp_path / t.id / RESULT).read_text())["status"] == "failed"


def test_convergence_orders_recover_a_power_law(rng):
    from compare.sweep import convergence_orders

    recs = []
    for p_true, method in ((1.0, "hopf-lax"), (0.5, "lp")):
        for level in range(4):
            h = 0.1 * 0.5**level
            recs.append({"id": f"{method}{level}", "kind": "continuum", "status": "ok",
                         "params": {"base": "square", "method": method, "level": level},
                         "observables": {"mesh_h": h, "linf": 3.0 * h**p_true}})
    for level, err in enumerate([0.0, 3e-17, 2e-16]):  # an exact scheme: round-off carries no rate
        recs.append({"id": f"exact{level}", "kind": "continuum", "status": "ok",
                     "params": {"base": "square", "method": "exact", "level": level},
                     "observables": {"mesh_h": 0.1 * 0.5**level, "linf": err}})
    recs.append({"id": "x", "kind": "continuum", "status": "failed", "params": {"base": "square", "method": "lp",
                 "level": 9}, "observables": {}})
    fits = convergence_orders(recs)
    assert [f["params"]["method"] for f in fits] == ["hopf-lax", "lp"]
    # exact power laws: the fit is exact up to the round-off of a few logs of O(1) numbers
    assert_allclose([f["order"] for f in fits], [1.0, 0.5], rtol=0, atol=1e-12)
    assert_allclose([f["constant"] for f in fits], [3.0, 3.0], rtol=1e-12)
    assert all(f["points"] == 4 for f in fits)


def test_screening_plot(tmp_path, rng):
    from compare.sweep import plot_ensemble

    recs = [{"id": f"{b}{z}{r}", "kind": "lattice", "status": "ok", "replicate": r,
             "params": {"base": b, "size": 27, "z_c": z},
             "observables": {"active_perimeter_fraction": float(rng.uniform())}}
            for b in ("vicsek:2", "square") for z in (1, 2, 3) for r in range(4)]
    png = plot_ensemble(recs, tmp_path / "s.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="active_perimeter_fraction"):
        plot_ensemble([r for r in recs if r["kind"] == "pile"], tmp_path / "none.png")
    assert not (tmp_path / "none.png").exists()


@pytest.mark.parametrize("alias", ["zc", "z-c", "z"])
def test_other_spellings_of_the_slope_are_read_as_z_c_with_a_note(alias, capsys):
    plan = parse_plan({"pile": [{"base": "square", "size": 8, alias: [1, 2]}]}, KINDS)
    ref = parse_plan({"pile": [{"base": "square", "size": 8, "z_c": [1, 2]}]}, KINDS)
    assert [t.params for t in plan.tasks] == [t.params for t in ref.tasks]
    assert f"'{alias}' read as 'z_c'" in capsys.readouterr().err
    with pytest.raises(InputError, match="slope is given twice"):
        parse_plan({"pile": [{"base": "square", "size": 8, alias: 1, "z_c": 1}]}, KINDS)
