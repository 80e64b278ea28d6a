"""The sweep runner on real local dask clusters: determinism across worker counts, resume, failures."""

import shutil

import dask
import distributed  # noqa: F401 - loads its config defaults before dask.config.set below (see clients)
import numpy as np
import pytest
from numpy.testing import assert_allclose

import lattice
from compare.cli import main
from compare.sweep import connect, parse_plan, read_table, run_sweep
from compare.sweep.tasks import RESULT, run_task
from meshes import parse_base
from meshes.errors import InputError
from stand_in_kinds import KINDS

PLAN = {"seed": 11, "noise": [{"n": [1, 5, 50], "seeds": 4}, {"n": 7, "mode": "raise", "seeds": 2}]}


@pytest.fixture(scope="module")
def clients():
    # allowed-failures=0: a task that kills its worker is reported at once instead of being retried
    # three times on fresh workers (the scheduler of a LocalCluster lives in this process).
    # distributed is imported first: otherwise leaving config.set would delete its whole
    # "distributed" section, defaults included, for every later test.
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with connect(workers=1) as c1, connect(workers=2) as c2:
            yield {1: c1, 2: c2}


def _serial(plan, out):
    """The naive twin of the runner: every task in this process, in plan order."""
    tasks = out / "tasks"
    tasks.mkdir(parents=True)
    from compare.sweep.table import write_table

    recs = [run_task(t.record(), tasks, KINDS[t.kind].run) for t in plan.tasks]
    write_table(recs, out / "results.csv")
    return recs


def test_identical_tables_for_one_and_two_workers(clients, tmp_path):
    plan = parse_plan(PLAN, KINDS)
    r1 = run_sweep(plan, tmp_path / "w1", client=clients[1], kinds=KINDS, progress=False)
    r2 = run_sweep(plan, tmp_path / "w2", client=clients[2], kinds=KINDS, progress=False)
    _serial(plan, tmp_path / "serial")
    t1, t2 = r1.table.read_bytes(), r2.table.read_bytes()
    assert t1 == t2 == (tmp_path / "serial" / "results.csv").read_bytes()
    assert (r1.out / "summary.csv").read_bytes() == (r2.out / "summary.csv").read_bytes()
    assert (r1.ran, r1.skipped, r1.failed) == (len(plan), 0, 2)
    rows = read_table(r1.table)
    assert len(rows) == 14 and sum(r["status"] == "failed" for r in rows) == 2
    for row in rows:  # each task's seed drives its own draws, whichever worker ran it
        if row["status"] == "ok":
            x = np.random.default_rng(row["seed"]).standard_normal(row["n"])
            assert row["mean"] == float(x.mean())
            assert_allclose(np.load(r2.out / "tasks" / row["id"] / "draws.npy"), x, rtol=0, atol=0)
        else:
            assert row["error"] == "RuntimeError: deliberate failure for n=7"


def test_resume_skips_finished_and_redoes_half_finished(clients, tmp_path):
    plan = parse_plan(PLAN, KINDS)
    ref = run_sweep(plan, tmp_path / "ref", client=clients[2], kinds=KINDS, progress=False)
    out = tmp_path / "resumed"
    run_sweep(plan, out, client=clients[2], kinds=KINDS, progress=False)
    ok = [t for t in plan.tasks if t.params["mode"] == "ok"]
    tasks = out / "tasks"
    # Simulate a kill at three moments: a task folder never renamed (a .partial), a task
    # folder gone, and a folder whose result.json was truncated.
    shutil.move(tasks / ok[0].id, tasks / f".{ok[0].id}.x1y2.partial")
    shutil.rmtree(tasks / ok[1].id)
    (tasks / ok[2].id / RESULT).write_text('{"status": "o')
    (out / "results.csv").unlink()
    res = run_sweep(plan, out, client=clients[2], kinds=KINDS, progress=False)
    # Redone: the three damaged tasks and the two failed ones (failures are retried).
    assert (res.ran, res.skipped, res.failed) == (5, len(plan) - 5, 2)
    assert res.table.read_bytes() == ref.table.read_bytes()
    assert not list(tasks.glob(".*"))
    again = run_sweep(plan, out, client=clients[1], kinds=KINDS, progress=False)
    assert (again.ran, again.skipped) == (2, len(plan) - 2)


def test_a_worker_crash_is_recorded_and_the_sweep_goes_on(clients, tmp_path):
    plan = parse_plan({"seed": 1, "noise": [{"n": [2, 3], "seeds": 2}, {"n": 4, "mode": "die"}]}, KINDS)
    res = run_sweep(plan, tmp_path / "s", client=clients[2], kinds=KINDS, progress=False)
    rows = read_table(res.table)
    dead = [r for r in rows if r["mode"] == "die"]
    assert len(dead) == 1 and dead[0]["status"] == "failed" and "KilledWorker" in dead[0]["error"]
    assert sum(r["status"] == "ok" for r in rows) == 4


def test_an_existing_scheduler_by_address(clients, tmp_path, monkeypatch):
    import compare.sweep.runner as runner

    plan = parse_plan(PLAN, KINDS)
    ref = run_sweep(plan, tmp_path / "ref", client=clients[1], kinds=KINDS, progress=False)
    res = run_sweep(plan, tmp_path / "s", scheduler=clients[2].scheduler.address, kinds=KINDS, progress=False)
    assert res.table.read_bytes() == ref.table.read_bytes()
    # Nobody listens on port 1: refused as bad input, and nothing is written.
    monkeypatch.setattr(runner, "CONNECT_TIMEOUT", "1s")
    with pytest.raises(InputError, match="cannot reach the dask scheduler at 'tcp://127.0.0.1:1'"):
        run_sweep(plan, tmp_path / "none", scheduler="tcp://127.0.0.1:1", kinds=KINDS, progress=False)
    assert not (tmp_path / "none").exists()


def test_output_folder_checks_write_nothing(tmp_path):
    plan = parse_plan(PLAN, KINDS)
    f = tmp_path / "afile"
    f.write_text("x")
    with pytest.raises(InputError, match="is an existing file"):
        run_sweep(plan, f, kinds=KINDS, progress=False)
    d = tmp_path / "other"
    d.mkdir()
    (d / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="holds no sweep"):
        run_sweep(plan, d, kinds=KINDS, progress=False)
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["afile", "notes.txt", "other"]


def test_cli_pile_sweep_matches_full_pile(tmp_path, capsys):
    plan = tmp_path / "plan.toml"
    plan.write_text('name = "piles"\n[[pile]]\nbase = ["square", "vicsek:2"]\nsize = 27\nz_c = [1, 3]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(plan), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    rows = read_table(out / "results.csv")
    assert len(rows) == 4
    for row in rows:
        h = lattice.full_pile(lattice.rasterise(parse_base(row["base"]), 27), row["z_c"])
        assert row["volume"] == int(h.sum()) and row["h_max"] == int(h.max()) and row["status"] == "ok"
        assert (np.load(out / "tasks" / row["id"] / "height.npy") == h).all()
    assert "4 tasks (0 skipped, 4 run, 0 failed)" in capsys.readouterr().out
    # a second call resumes: nothing to run, so no cluster is started
    assert main(["sweep", str(plan), "--out", str(out), "--quiet"]) == 0
    assert "4 tasks (4 skipped, 0 run, 0 failed)" in capsys.readouterr().out
    # A task that fails at run time (the raster of vicsek:2 falls apart at L = 4): recorded,
    # the others run, exit code 1; a re-run retries only the failed one.
    plan.write_text('name = "piles"\n[[pile]]\nbase = ["square", "vicsek:2"]\nsize = [4, 27]\nz_c = [1, 3]\n')
    assert main(["sweep", str(plan), "--out", str(out), "--workers", "1", "--quiet"]) == 1
    assert "8 tasks (4 skipped, 4 run, 2 failed)" in capsys.readouterr().out
    failed = [r for r in read_table(out / "results.csv") if r["status"] == "failed"]
    assert [(r["base"], r["size"]) for r in failed] == [("vicsek:2", 4)] * 2
    assert all(r["error"].startswith("InputError: size 4 too small for base 'vicsek:2'") for r in failed)


def test_lattice_tasks_identical_for_one_and_two_workers(clients, tmp_path, vicsek2, lshape):
    from compare.sweep import KINDS as BUILTIN

    plan = parse_plan({"seed": 3, "lattice": [{"base": "vicsek:2", "size": 27, "z_c": [1, 2], "seeds": 3}],
                       "binary": [{"base": "lshape", "size": 16, "mix": [0.25, 0.75], "seeds": 2}],
                       "pile": [{"base": "vicsek:2", "size": 27, "z_c": [1, 2]}]}, BUILTIN)
    r1 = run_sweep(plan, tmp_path / "w1", client=clients[1], kinds=BUILTIN, progress=False)
    r2 = run_sweep(plan, tmp_path / "w2", client=clients[2], kinds=BUILTIN, progress=False)
    assert r1.failed == 0 and r1.table.read_bytes() == r2.table.read_bytes()
    base = vicsek2
    rows = [r for r in read_table(r1.table) if r["kind"] == "lattice"]
    assert len(rows) == 6 and len({r["seed"] for r in rows}) == 6
    for row in rows:  # the sweep adds nothing to a run: same as calling lattice.run with the task's seed
        ref = lattice.run(base, row["z_c"], size=27, seed=row["seed"])
        assert row["active_perimeter_fraction"] == ref.active_perimeter_fraction
        assert row["moves"] == ref.moves and row["volume"] == ref.volume
        assert (np.load(r2.out / "tasks" / row["id"] / "height.npy") == ref.height).all()
    rows = [r for r in read_table(r1.table) if r["kind"] == "binary"]
    assert len(rows) == 4
    for row in rows:
        ref = lattice.run_binary(lshape, [5, 4, 3, 3], row["mix"], size=16, seed=row["seed"])
        assert row["species1_fraction"] == ref.metrics()["species1_fraction"] and row["moves"] == ref.moves
        assert (np.load(r1.out / "tasks" / row["id"] / "top_species.npy") == ref.top_species).all()


def test_continuum_tasks_match_a_direct_solve(clients, tmp_path, disk):
    import continuum
    from compare.sweep import KINDS as BUILTIN

    plan = parse_plan({"continuum": [{"base": "disk", "level": [0, 1, 2], "h0": 0.2}]}, BUILTIN)
    res = run_sweep(plan, tmp_path / "c", client=clients[2], kinds=BUILTIN, progress=False)
    assert res.failed == 0
    rows = read_table(res.table)
    base = disk
    for row in rows:
        m = __import__("meshes").mesh(base, 0.2 * 0.5 ** row["level"])
        sol = continuum.solve(m, "l2", 1.0, "hopf-lax")
        err = np.abs(sol.h - continuum.exact_distance(base, m.p.T, "l2"))
        # linf_nodes is the nodal maximum; linf also samples edge midpoints and centroids, so it is larger
        assert row["linf_nodes"] == float(err.max()) and row["nodes"] == m.p.shape[1]
        assert row["linf"] >= row["linf_nodes"]
    (fit,) = read_table(res.out / "orders.csv")
    logs = np.log([[r["mesh_h"], r["linf"]] for r in rows])
    assert_allclose(fit["order"], np.polyfit(logs[:, 0], logs[:, 1], 1)[0], rtol=1e-12)
    assert fit["points"] == 3 and "level" not in fit


def test_local_clusters_listen_on_loopback_only(clients):
    import psutil

    me = psutil.Process()
    procs = [me, *me.children(recursive=True)]
    listening = [c.laddr for p in procs for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN]
    assert listening and all(a.ip == "127.0.0.1" for a in listening), listening


def test_cli_dry_run_lists_tasks_and_writes_nothing(tmp_path, capsys):
    plan = tmp_path / "plan.toml"
    plan.write_text('[[lattice]]\nbase = "square"\nsize = [8, 16]\nz_c = 2\nseeds = 3\n'
                    '[[pile]]\nbase = "lshape"\nsize = 8\nz_c = [1, 2]\n')
    assert main(["sweep", str(plan), "--out", str(tmp_path / "out"), "--dry-run"]) == 0
    out, err = capsys.readouterr()
    ids = out.split()
    assert len(ids) == 8 and ids == sorted(ids) and sum(i.startswith("lattice_") for i in ids) == 6
    assert "8 tasks (6 lattice, 2 pile); 0 finished" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.toml"]


def test_a_second_sweep_on_a_busy_folder_is_refused(clients, tmp_path):
    import fcntl

    plan = parse_plan(PLAN, KINDS)
    out = tmp_path / "busy"
    run_sweep(plan, out, client=clients[1], kinds=KINDS, progress=False)
    (out / "tasks" / plan.tasks[0].id / RESULT).unlink()  # so that there is work to do
    with open(out / ".sweep.lock", "a+") as held:  # another sweep holds the lock (created: none is left behind)
        fcntl.flock(held.fileno(), fcntl.LOCK_EX)
        with pytest.raises(InputError, match="in use by another running sweep"):
            run_sweep(plan, out, client=clients[1], kinds=KINDS, progress=False)
    res = run_sweep(plan, out, client=clients[1], kinds=KINDS, progress=False)  # released: runs
    assert res.ran == 3  # the damaged task and the two failing ones


@pytest.mark.parametrize("older, why", [({"source": "center"}, "source 'center', before the 'centre' rename"),
                                        ({"neighbours": 8}, "8 neighbours, before the corner rule")])
def test_a_sweep_folder_of_an_older_version_is_refused_not_run_again(clients, tmp_path, older, why):
    import dataclasses

    from compare.sweep import KINDS as BUILTIN

    # The older version's ids: the source spelt center (its default), or 8-neighbour tasks without
    # the corner rule's revision in their identity.
    old_kinds = {k: dataclasses.replace(v, revision=None) for k, v in BUILTIN.items()}
    group = {"base": "square", "size": 8, "z_c": [1, 2], "stop": "grains=50"}
    out = tmp_path / "s"
    old = parse_plan({"seed": 3, "lattice": [{**group, **older}]}, old_kinds)
    run_sweep(old, out, client=clients[1], kinds=old_kinds, progress=False)
    new = parse_plan({"seed": 3, "lattice": [{**group, **({"neighbours": 8} if "neighbours" in older else {})}]},
                     BUILTIN)
    assert not {t.id for t in new.tasks} & {t.id for t in old.tasks}
    before = sorted(p.name for p in (out / "tasks").iterdir())
    with pytest.raises(InputError, match=f"2 finished tasks in .*sweep.json.*{why}.*new --out"):
        run_sweep(new, out, client=clients[1], progress=False)
    assert sorted(p.name for p in (out / "tasks").iterdir()) == before  # nothing run again
