"""Running one task into its own folder, which appears only when the task is complete.

Layout under the sweep's ``tasks/`` folder::

    <id>/result.json        complete: status "ok" or "failed", observables or error
    <id>/...                the task's own files
    .<id>.<random>.partial  a task being written (or one killed mid-way: deleted on resume)
    .<id>.work/             scratch that survives a kill (checkpoints), deleted on completion

The folder is written as ``.partial`` and renamed into place with ``os.replace`` (atomic on
one file system), so a folder named ``<id>`` with a ``result.json`` is a finished task.
"""

from __future__ import annotations

import json
import math
import numbers
import os
import shutil
import tempfile
import time
import traceback
from pathlib import Path

from compare.outputs import write_json

__all__ = ["RESULT", "finish", "is_finished", "read_result", "run_task", "scratch_dir"]

#: The file whose presence in ``tasks/<id>/`` marks a complete task.
RESULT = "result.json"


def read_result(folder: str | os.PathLike) -> dict | None:
    """The record of a finished task folder, or ``None`` when it is missing or unreadable."""
    try:
        return json.loads((Path(folder) / RESULT).read_text())
    except (OSError, ValueError):
        return None


def is_finished(tasks_dir: str | os.PathLike, task_id: str) -> bool:
    """Whether ``tasks_dir/task_id`` holds a successful result."""
    rec = read_result(Path(tasks_dir) / task_id)
    return rec is not None and rec.get("status") == "ok"


def scratch_dir(tasks_dir: str | os.PathLike, task_id: str) -> Path:
    """The task's scratch folder, kept across kills for checkpoints (created on demand)."""
    p = Path(tasks_dir) / f".{task_id}.work"
    p.mkdir(parents=True, exist_ok=True)
    return p


def _scalar(name: str, value):
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"observable {name!r} is not finite: {v}")
        return v
    raise TypeError(f"observable {name!r} is not a scalar: {type(value).__name__}")


def _partial(tasks_dir: Path, task_id: str) -> Path:
    return Path(tempfile.mkdtemp(prefix=f".{task_id}.", suffix=".partial", dir=tasks_dir))


def finish(tasks_dir: str | os.PathLike, record: dict, folder: Path | None = None) -> dict:
    """Write ``record`` as ``result.json`` into ``folder`` (a fresh partial folder by default)
    and rename it to ``tasks_dir/<id>``, replacing an older record; scratch is then deleted."""
    tasks_dir = Path(tasks_dir)
    tid = record["id"]
    tmp = folder if folder is not None else _partial(tasks_dir, tid)
    try:
        record["files"] = sorted(p.name for p in tmp.iterdir())
        write_json(tmp / RESULT, record)
        final = tasks_dir / tid
        if final.exists():
            shutil.rmtree(final)
        os.replace(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    shutil.rmtree(tasks_dir / f".{tid}.work", ignore_errors=True)
    return record


def run_task(task: dict, tasks_dir: str | os.PathLike, func) -> dict:
    """Run one task with ``func(params, seed, folder, scratch)`` and record it; a task's error
    is recorded, not raised.

    Parameters
    ----------
    task : dict
        :meth:`compare.sweep.plan.Task.record` of the task.
    tasks_dir : path
        The sweep's ``tasks/`` folder (shared by the client and every worker).
    func : callable
        The kind's run function (see :class:`compare.sweep.kinds.Kind`): it returns a dict of
        scalar observables, may write files into ``folder`` and checkpoints into ``scratch``.

    Returns
    -------
    dict
        The record written to ``result.json``: the task, ``status`` ("ok" or "failed"),
        ``observables``, ``error`` (one line; empty when ok), ``traceback`` and ``elapsed_s``.
    """
    tasks_dir = Path(tasks_dir)
    t0 = time.perf_counter()
    tmp = _partial(tasks_dir, task["id"])
    try:
        obs = func(dict(task["params"]), task["seed"], tmp, scratch_dir(tasks_dir, task["id"]))
        obs = {k: _scalar(k, v) for k, v in sorted(dict(obs).items())}
        record = dict(task, status="ok", observables=obs, error="", traceback="")
    except Exception as exc:  # a task's failure is data: record it and let the sweep go on
        shutil.rmtree(tmp, ignore_errors=True)
        tmp = _partial(tasks_dir, task["id"])
        msg = " ".join(str(exc).split()) or "(no message)"
        record = dict(task, status="failed", observables={}, error=f"{type(exc).__name__}: {msg}",
                      traceback=traceback.format_exc())
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    record["elapsed_s"] = time.perf_counter() - t0
    return finish(tasks_dir, record, tmp)
