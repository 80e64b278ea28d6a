"""Running a plan on dask.distributed: resumable, failure-tolerant, one table at the end.

Output folder layout::

    OUT/sweep.json     the plan's name, root seed and task list (written first)
    OUT/tasks/<id>/    one folder per finished task (see :mod:`compare.sweep.tasks`)
    OUT/results.csv    one row per task of the plan, sorted by id (written last)
    OUT/summary.csv    mean and spread over replicates (see :mod:`compare.sweep.stats`)
    OUT/orders.csv     fitted convergence orders of continuum tasks over mesh levels (if any)

A re-run on the same folder skips tasks whose folder records success, deletes half-written
``.partial`` folders and runs everything else again (failed tasks included). Workers write
task folders themselves, so with a remote scheduler ``OUT`` must be on a file system the
workers share, at the same path.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import shutil
import sys
import tempfile
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

from compare.outputs import write_json
from compare.sweep.plan import OLD_VALUES, Plan, same_task
from compare.sweep.table import write_table
from compare.sweep.tasks import finish, is_finished, read_result, run_task
from meshes.errors import InputError

__all__ = ["ClusterError", "SweepResult", "connect", "prepare_out", "run_sweep"]

#: How long to try reaching a ``--scheduler`` before giving up (bad input, exit code 2).
CONNECT_TIMEOUT = "10s"
#: The marker file of a sweep folder; a non-empty folder without it is never written into.
MARKER = "sweep.json"
#: Held (flock) by the sweep running in a folder, so a second one is refused instead of
#: deleting the first one's half-written task folders. The kernel drops it when a sweep dies.
LOCK = ".sweep.lock"


class ClusterError(RuntimeError):
    """The dask cluster failed (did not start, or lost its connection): the sweep did not run."""


@dataclass
class SweepResult:
    """What a sweep did: the records of every task and how many ran, were skipped or failed."""

    out: Path
    records: list[dict]
    ran: int
    skipped: int
    failed: int

    @property
    def table(self) -> Path:
        return self.out / "results.csv"


def prepare_out(out: str | os.PathLike) -> Path:
    """Check that ``out`` can hold a sweep (absent, empty, or an earlier sweep's folder).

    Nothing is created here, so bad input leaves the file system untouched.
    """
    out = Path(out).absolute()
    if out.exists() and not out.is_dir():
        raise InputError(f"output folder {str(out)!r} is an existing file")
    if out.is_dir() and any(p.name != LOCK for p in out.iterdir()) and not (out / MARKER).is_file():
        raise InputError(f"output folder {str(out)!r} is not empty and holds no sweep ({MARKER} missing)")
    return out


@contextlib.contextmanager
def connect(scheduler: str | None = None, workers: int = 1):
    """A dask client: to ``scheduler`` (an address such as ``tcp://host:8786``) or to a new
    local cluster of ``workers`` single-threaded processes bound to 127.0.0.1."""
    import dask
    from distributed import Client, LocalCluster

    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)  # failures surface as exceptions: one line
    if scheduler:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the dask scheduler at {scheduler!r}: {exc}") from None
        try:
            yield client
        finally:
            client.close()
        return
    if not isinstance(workers, int) or workers < 1:
        raise InputError(f"--workers must be a positive integer, got {workers!r}")
    # worker-saturation 1: a worker holds only the task it runs, so a task that kills its
    # worker takes no queued bystander down with it (tasks are long; prefetching buys nothing).
    # No dashboard; the scheduler's remaining HTTP routes (health) on a free port of 127.0.0.1.
    # The workers' scratch space in a folder of our own, deleted with the cluster (dask's default,
    # $TMPDIR/dask-scratch-space, outlives every sweep).
    scratch = tempfile.mkdtemp(prefix="sandpile-dask-")
    try:
        with dask.config.set({"distributed.scheduler.worker-saturation": 1.0, "temporary-directory": scratch}):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address=None, silence_logs=logging.CRITICAL, local_directory=scratch,
                                   scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
        client = Client(cluster)
    except Exception as exc:  # a cluster that cannot start is a failed sweep, not a traceback
        shutil.rmtree(scratch, ignore_errors=True)
        raise ClusterError(f"the local dask cluster of {workers} workers did not start: "
                           f"{type(exc).__name__}: {' '.join(str(exc).split())}") from None
    try:
        yield client
    finally:
        client.close()
        cluster.close()
        shutil.rmtree(scratch, ignore_errors=True)


class _Progress:
    def __init__(self, name: str, total: int, enabled: bool):
        self.name, self.total, self.enabled = name, total, enabled
        self.done = self.failed = 0
        self.last = 0.0
        self.t0 = time.monotonic()

    def step(self, ok: bool):
        self.done += 1
        self.failed += not ok
        now = time.monotonic()
        if self.enabled and (now - self.last > 1.0 or self.done == self.total):
            self.last = now
            # the mean task time so far times the tasks left (tasks of one plan are alike)
            left = self.total - self.done
            eta = f", ETA {(now - self.t0) / self.done * left:.0f} s" if left else ""
            print(f"sweep {self.name}: {self.done}/{self.total} tasks run, {self.failed} failed{eta}",
                  file=sys.stderr, flush=True)


def _lock(out: Path):
    """Take the folder's lock file (flock), refusing when another sweep holds it.

    The file is deleted by :func:`_unlock`; a sweep that opened it just before it was deleted
    would hold a lock on a dead file, so after locking the file must still be the one at the path.
    """
    import fcntl

    for _ in range(5):
        f = open(out / LOCK, "a+")
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            raise InputError(f"output folder {str(out)!r} is in use by another running sweep") from None
        try:
            if os.stat(out / LOCK).st_ino == os.fstat(f.fileno()).st_ino:
                return f
        except FileNotFoundError:
            pass
        f.close()  # deleted by a sweep finishing meanwhile: take the new one
    raise InputError(f"output folder {str(out)!r}: cannot take its lock {LOCK}")


def _unlock(out: Path, f) -> None:
    """Delete the lock file, then release it (in that order: nobody locks a file about to vanish)."""
    try:
        (out / LOCK).unlink(missing_ok=True)
    finally:
        f.close()


def _refuse_older_tasks(out: Path, plan: Plan) -> None:
    """Refuse a sweep folder holding finished tasks of ``plan`` under the ids an older version gave
    them (an old spelling, an earlier model): this version would run them again beside the old
    ones, with other seeds, and leave the old ones out of the table."""
    try:
        stored = json.loads((out / MARKER).read_text())["tasks"]
        stored = [(str(t["id"]), t["kind"], dict(t["params"]), t["replicate"]) for t in stored]
    except (OSError, ValueError, KeyError, TypeError):
        return  # no earlier sweep, or one this check cannot read: nothing to compare
    ids = {t.id for t in plan.tasks}
    mine = {same_task(t.kind, t.params, t.replicate) for t in plan.tasks}
    # A file: base's content enters its id: the same parameters over an edited file are a new task.
    old = [(tid, params) for tid, kind, params, rep in stored
           if tid not in ids and not any(isinstance(v, str) and v.startswith("file:") for v in params.values())
           and same_task(kind, params, rep) in mine and is_finished(out / "tasks", tid)]
    if not old:
        return
    tid, params = old[0]
    spelt = [f"{k} {v!r}, before the {OLD_VALUES[k][v]!r} rename" for k, v in params.items()
             if isinstance(v, str) and v in OLD_VALUES.get(k, {})]
    why = spelt[0] if spelt else "8 neighbours, before the corner rule" if params.get("neighbours") == 8 else \
        "another version's ids"
    raise InputError(f"sweep folder {str(out)!r}: {len(old)} finished tasks in {MARKER} (e.g. {tid}) are this plan's "
                     f"under the ids an older version gave them ({why}); this version gives them other ids and seeds "
                     "and would run them again beside the old ones: finish the sweep with the version that started it, "
                     "or use a new --out")


def _clean_partials(tasks_dir: Path):
    for p in tasks_dir.glob(".*.partial"):
        shutil.rmtree(p, ignore_errors=True)


def run_sweep(plan: Plan, out: str | os.PathLike, *, scheduler: str | None = None, workers: int = 1,
              client=None, kinds: dict | None = None, progress: bool = True) -> SweepResult:
    """Run every unfinished task of ``plan`` and write the results table.

    Parameters
    ----------
    plan : Plan
        From :func:`compare.sweep.plan.load_plan`.
    out : path
        The sweep folder (created; an earlier sweep's folder is resumed).
    scheduler : str, optional
        Address of a running dask scheduler; by default a local cluster is started.
    workers : int
        Worker processes of the local cluster.
    client : distributed.Client, optional
        An existing client (tests reuse one cluster); overrides ``scheduler`` and ``workers``.
    kinds : dict, optional
        Task kinds by name; the built-in kinds by default.
    progress : bool
        Print a progress line on stderr.

    Returns
    -------
    SweepResult
    """
    if kinds is None:
        from compare.sweep.builtin import KINDS as kinds
    out = prepare_out(out)
    _refuse_older_tasks(out, plan)
    tasks_dir = out / "tasks"
    pending = [t for t in plan.tasks if not is_finished(tasks_dir, t.id)]
    skipped = len(plan) - len(pending)

    lock = []

    def start():
        # Written only once the cluster is reachable: a bad --scheduler leaves nothing behind.
        out.mkdir(parents=True, exist_ok=True)
        lock.append(_lock(out))
        tasks_dir.mkdir(parents=True, exist_ok=True)
        write_json(out / MARKER, {"name": plan.name, "seed": plan.seed, "n_tasks": len(plan),
                                  "tasks": [t.record() for t in plan.tasks]})
        _clean_partials(tasks_dir)
        if progress:
            print(f"sweep {plan.name}: {len(plan)} tasks, {skipped} already finished", file=sys.stderr, flush=True)

    try:
        if pending:
            # a worker beyond the task count would only start, idle and stop
            ctx = contextlib.nullcontext(client) if client is not None else connect(scheduler,
                                                                                    min(workers, len(pending)))
            try:
                with ctx as c:
                    start()
                    _run_pending(c, pending, tasks_dir, kinds, _Progress(plan.name, len(pending), progress))
            except Exception as exc:
                if type(exc).__module__.split(".")[0] not in ("distributed", "tornado"):
                    raise
                raise ClusterError(f"the dask cluster failed: {type(exc).__name__}: "
                                   f"{' '.join(str(exc).split())}; finished tasks are kept (run again to "
                                   "resume)") from None
        else:
            start()
        records = [read_result(tasks_dir / t.id) for t in plan.tasks]
        write_table(records, out / "results.csv")
        from compare.sweep.stats import write_orders, write_summary

        write_summary(records, out / "summary.csv")
        write_orders(records, out / "orders.csv")
    finally:  # errors and interrupts included: no lock file outlives its sweep
        for f in lock:
            _unlock(out, f)
    return SweepResult(out, records, ran=len(pending), skipped=skipped,
                       failed=sum(r["status"] != "ok" for r in records))


def _run_pending(client, pending, tasks_dir: Path, kinds: dict, bar: _Progress):
    from distributed import as_completed

    futures = {}
    run = uuid.uuid4().hex[:8]  # keys unique per run: a scheduler may serve several sweeps at once
    for t in pending:
        fut = client.submit(run_task, t.record(), str(tasks_dir), kinds[t.kind].run, key=f"sweep-{run}-{t.id}",
                            pure=False)
        futures[fut] = t
    for fut in as_completed(list(futures)):
        t = futures[fut]
        try:
            rec = fut.result()
        except Exception as exc:  # the worker died (KilledWorker) or the task could not run at all
            msg = " ".join(str(exc).split()) or "(no message)"
            rec = finish(tasks_dir, dict(t.record(), status="failed", observables={},
                                         error=f"{type(exc).__name__}: {msg}", traceback="", elapsed_s=0.0))
        fut.release()
        bar.step(rec["status"] == "ok")
