"""Sweep plans: a TOML file naming groups of tasks, validated and expanded into single tasks.

A plan has a root ``seed`` and one array of tables per task kind::

    seed = 20261212
    [[lattice]]
    bases = ["vicsek:2", "square"]   # axis: every value is crossed with every other axis
    size = [54, 81]
    z_c = [1, 2, 3]
    seeds = 10                       # 10 replicates (or a list of replicate labels)

The task's seed comes from ``numpy.random.SeedSequence(seed, spawn_key=...)`` with a spawn key
hashed from the task's identity (kind, parameters, replicate), never from its position in
the plan or the order of completion: adding a group or a worker changes no other task's seed.
A `file:` base also enters the task id through the hash of its normalised polygon, so an
edited file makes new tasks (never skipped as finished). A plan is sized from its axis
lengths before it is expanded: at most MAX_TASKS tasks and MAX_PLAN_BYTES of task list.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import numbers
import os
import re
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from compare.sweep.kinds import Kind
from meshes.errors import InputError

__all__ = ["MAX_PLAN_BYTES", "MAX_TASKS", "OLD_VALUES", "Plan", "Task", "content_digest", "load_plan", "parse_plan",
           "plan_size", "same_task", "task_seed"]

#: Keys of a plan's top level besides the kind names.
TOP_KEYS = ("name", "seed")
#: The most tasks a plan may expand to, and the most bytes its ``sweep.json`` may take: both
#: are checked from the plan's axis lengths before a single task is built.
MAX_TASKS = 50_000
MAX_PLAN_BYTES = 100 * 2**20
#: The largest plan file read (a plan is a few kB; anything near this is a mistake).
MAX_PLAN_FILE_BYTES = 2**20


@dataclass(frozen=True)
class Task:
    """One task of a sweep.

    Attributes
    ----------
    kind : str
    params : dict
        Validated parameters, defaults filled in.
    replicate : int or None
        The replicate label of random kinds.
    seed : int or None
        The integer seed (random kinds), see :func:`task_seed`.
    id : str
        The task's folder name: a readable label and a hash of identity and seed.
    """

    kind: str
    params: dict
    replicate: int | None
    seed: int | None
    id: str

    def record(self) -> dict:
        """The task as plain JSON data."""
        return {"id": self.id, "kind": self.kind, "params": self.params, "replicate": self.replicate, "seed": self.seed}


@dataclass(frozen=True)
class Plan:
    """A validated plan: its name, root seed and tasks (sorted by id, duplicates merged)."""

    name: str
    seed: int
    tasks: tuple[Task, ...]
    source: str

    def __len__(self) -> int:
        return len(self.tasks)


def _identity(kind: str, params: dict, replicate: int | None, revision: int | None = None) -> str:
    ident = {"kind": kind, "params": params, "replicate": replicate}
    if revision is not None:  # absent for a kind's first model, so that its ids stay as they were
        ident["revision"] = revision
    return json.dumps(ident, sort_keys=True, separators=(",", ":"))


#: Parameter values older versions wrote that now have another spelling (the same task).
OLD_VALUES = {"source": {"center": "centre"}}


def same_task(kind: str, params: dict, replicate) -> str:
    """A key equal for the tasks that are the same whatever version named them (old spellings
    mapped, the model revision left out): :func:`compare.sweep.runner.run_sweep` finds with it
    finished tasks an older version gave other ids."""
    params = {k: OLD_VALUES.get(k, {}).get(v, v) if isinstance(v, str) else v for k, v in dict(params).items()}
    return _identity(kind, params, replicate)


def task_seed(root: int, kind: str, params: dict, replicate: int, revision: int | None = None) -> int:
    """The integer seed of one task, a function of the root seed and the task's identity only.

    The spawn key is the SHA-256 digest of the canonical JSON of ``(kind, params, replicate)``
    (and the kind's model ``revision`` when it is not the first)
    cut into eight 32-bit words, so two tasks share a seed only if they are the same task.

    Returns
    -------
    int
        A 64-bit unsigned integer, ``SeedSequence(root, spawn_key=key).generate_state(1, uint64)``.
    """
    digest = hashlib.sha256(_identity(kind, params, replicate, revision).encode()).digest()
    key = tuple(int.from_bytes(digest[i : i + 4], "little") for i in range(0, 32, 4))
    ss = np.random.SeedSequence(root, spawn_key=key)
    return int(ss.generate_state(1, np.uint64)[0])


def _slug(value) -> str:
    s = re.sub(r"[^A-Za-z0-9.+-]+", "-", str(value)).strip("-")
    return s[:24] or "x"


def content_digest(spec: str) -> str:
    """SHA-256 (16 hex digits) of the normalised polygon a ``file:`` spec reads: every ring's
    float64 vertices in order, as the tasks will use them (so an edited file is a new task)."""
    from meshes import parse_base

    h = hashlib.sha256()
    for r in parse_base(spec).rings:
        h.update(np.ascontiguousarray(r, dtype="<f8").tobytes())
        h.update(b"|")
    return h.hexdigest()[:16]


def _contents(params: dict, digests: dict) -> str:
    """The content digests of the ``file:`` bases among ``params`` (``digests`` caches per plan)."""
    out = []
    for k, v in sorted(params.items()):
        if isinstance(v, str) and v.startswith("file:"):
            if v not in digests:
                digests[v] = content_digest(v)
            out.append(f"{k}={digests[v]}")
    return ",".join(out)


def _task_id(kind: Kind, params: dict, replicate, seed, content: str = "") -> str:
    # A file's content enters the id (not the seed): the same spec over an edited file is
    # another task, so a resumed sweep runs it instead of skipping it as finished.
    revision = kind.revision(params) if kind.revision is not None else None
    ident = _identity(kind.name, params, replicate, revision) + f"|seed={seed}" + (f"|content={content}" if content else "")
    h = hashlib.sha256(ident.encode()).hexdigest()[:10]
    parts = [kind.name] + [_slug(params[k]) for k in kind.label if k in params]
    if replicate is not None:
        parts.append(f"r{replicate}")
    return "_".join(parts + [h])


def _values(value, where: str) -> list:
    values = value if isinstance(value, list) else [value]
    if not values:
        raise InputError(f"{where}: empty list")
    return values


def _replicates(value, where: str) -> list[int]:
    if isinstance(value, bool):
        raise InputError(f"{where}: expected a replicate count or a list of labels, got {value!r}")
    if isinstance(value, numbers.Integral):
        if value <= 0:
            raise InputError(f"{where}: expected a positive replicate count, got {value}")
        return list(range(int(value)))
    if isinstance(value, list) and value:
        if not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) and v >= 0 for v in value):
            raise InputError(f"{where}: replicate labels must be non-negative integers, got {value!r}")
        if len(set(value)) != len(value):
            raise InputError(f"{where}: repeated replicate labels in {value!r}")
        return [int(v) for v in value]
    raise InputError(f"{where}: expected a replicate count or a list of labels, got {value!r}")


#: Other spellings of the slope ``z_c`` read as ``z_c`` (with a note on stderr), where the kind has ``z_c``.
SLOPE_ALIASES = ("zc", "z-c", "z")


def _slope_alias(kind: Kind, group: dict, where: str) -> dict:
    if "z_c" not in kind.params:
        return group
    found = [k for k in SLOPE_ALIASES if k in group and k not in kind.params]
    if not found:
        return group
    if len(found) > 1 or "z_c" in group:
        raise InputError(f"{where}: the slope is given twice ({', '.join(['z_c'] * ('z_c' in group) + found)}); "
                         "write it once, as z_c")
    print(f"sweep: {where}: {found[0]!r} read as 'z_c' (the one spelling of the slope)", file=sys.stderr)
    return {("z_c" if k == found[0] else k): v for k, v in group.items()}


def _n_replicates(value, where: str) -> int:
    """The number of replicates ``seeds`` asks for, without building them."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool) and value > 0:
        return int(value)
    return len(_replicates(value, where))  # a list: its length is bounded by the file; errors as usual


def _group_size(kind: Kind, group: dict, where: str) -> int:
    """Tasks the group expands to: the product of its axis lengths and its replicates."""
    n = 1
    alias = next((a for a in SLOPE_ALIASES if a in group and a not in kind.params), None)
    for name, p in kind.params.items():
        key = alias if name == "z_c" and name not in group and alias else name
        if p.axis and key in group:
            n *= len(_values(group[key], f"{where}.{name}"))
    if kind.random:
        n *= _n_replicates(group.get("seeds", 1), f"{where}.seeds")
    return n


def _record_bytes(kind: Kind, group: dict, where: str, root: int) -> int:
    """Bytes of one task's entry in ``sweep.json`` (indented as there), from the group's first task."""
    first = {k: (v[:1] if isinstance(v, list) and kind.params.get(k) and kind.params[k].axis else v)
             for k, v in group.items() if k != "seeds"}
    if kind.random:
        first["seeds"] = 1
    t = _expand_group(kind, first, where, root)[0]
    return len(json.dumps({"tasks": [t.record()]}, indent=2)) - len('{\n  "tasks": [\n  ]\n}') + 2


def plan_size(data: dict, kinds: dict[str, Kind], source: str = "plan", root: int = 0) -> tuple[int, int]:
    """``(tasks, bytes)``: how many tasks a plan expands to (duplicates counted) and about how many
    bytes their list takes in ``sweep.json``, computed from the axis lengths without expanding."""
    n_tasks = n_bytes = 0
    for kname, kind in kinds.items():
        groups = data.get(kname, [])
        groups = [groups] if isinstance(groups, dict) else groups
        if not isinstance(groups, list) or not all(isinstance(g, dict) for g in groups):
            raise InputError(f"{source}: {kname!r} must be a table or an array of tables ([[{kname}]])")
        for i, group in enumerate(groups):
            where = f"{source}: {kname}[{i}]"
            n = _group_size(kind, group, where)
            n_tasks += n
            if n_tasks > MAX_TASKS:
                raise InputError(f"{where}: the plan expands to at least {n_tasks:,} tasks, more than the limit "
                                 f"{MAX_TASKS:,}: use fewer seeds or shorter axes (or split the plan)")
            n_bytes += n * _record_bytes(kind, group, where, root)
    return n_tasks, n_bytes


def _expand_group(kind: Kind, group: dict, where: str, root: int, digests: dict | None = None) -> list[Task]:
    group = _slope_alias(kind, group, where)
    allowed = set(kind.params) | ({"seeds"} if kind.random else set())
    for key in group:
        if key not in allowed:
            raise InputError(f"{where}: unknown key {key!r} (allowed: {', '.join(sorted(allowed))})")
    axes: dict[str, list] = {}
    for name, p in kind.params.items():
        if name not in group:
            if p.required:
                raise InputError(f"{where}: missing key {name!r} ({p.doc})" if p.doc else f"{where}: missing key {name!r}")
            axes[name] = [p.default]
            continue
        raw = group[name]
        if p.axis:
            axes[name] = [p.check(v, f"{where}.{name}") for v in _values(raw, f"{where}.{name}")]
        else:
            axes[name] = [p.check(raw, f"{where}.{name}")]
    reps = _replicates(group.get("seeds", 1), f"{where}.seeds") if kind.random else [None]
    names = list(axes)
    tasks = []
    digests = {} if digests is None else digests
    for combo in itertools.product(*(axes[n] for n in names)):
        params = dict(zip(names, combo))
        content = _contents(params, digests)
        for r in reps:
            revision = kind.revision(params) if kind.revision is not None else None
            seed = task_seed(root, kind.name, params, r, revision) if kind.random else None
            tasks.append(Task(kind.name, params, r, seed, _task_id(kind, params, r, seed, content)))
    return tasks


def parse_plan(data: dict, kinds: dict[str, Kind], source: str = "plan") -> Plan:
    """Validate a plan given as a dict (the parsed TOML) and expand it into tasks.

    Parameters
    ----------
    data : dict
        ``{"seed": int, "name": str, <kind>: [group, ...]}``; a single group may be a table.
    kinds : dict of str to Kind
        The kinds a plan may name.
    source : str
        Where the plan came from, the prefix of every error message.

    Raises
    ------
    InputError
        Unknown or missing keys, bad values, or a plan without tasks.
    """
    for key in data:
        if key not in TOP_KEYS and key not in kinds:
            allowed = ", ".join(sorted([*TOP_KEYS, *kinds]))
            raise InputError(f"{source}: unknown key {key!r} (allowed: {allowed})")
    seed = data.get("seed", 0)
    if not isinstance(seed, numbers.Integral) or isinstance(seed, bool) or seed < 0:
        raise InputError(f"{source}: seed must be a non-negative integer, got {seed!r}")
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str):
        raise InputError(f"{source}: name must be a string, got {name!r}")
    n_tasks, n_bytes = plan_size(data, kinds, source, int(seed))  # before anything is built
    if n_bytes > MAX_PLAN_BYTES:
        raise InputError(f"{source}: the task list of {n_tasks:,} tasks would take about {n_bytes / 2**20:,.0f} MiB in "
                         f"sweep.json, more than the limit {MAX_PLAN_BYTES / 2**20:,.0f} MiB: split the plan")
    tasks: dict[str, Task] = {}
    digests: dict[str, str] = {}
    for kname, kind in kinds.items():
        groups = data.get(kname, [])
        groups = [groups] if isinstance(groups, dict) else groups
        for i, group in enumerate(groups):
            for t in _expand_group(kind, group, f"{source}: {kname}[{i}]", int(seed), digests):
                tasks.setdefault(t.id, t)
    if not tasks:
        raise InputError(f"{source}: the plan has no tasks (add a [[{'|'.join(kinds)}]] group)")
    return Plan(name=name, seed=int(seed), tasks=tuple(sorted(tasks.values(), key=lambda t: t.id)), source=source)


def load_plan(path: str | os.PathLike, kinds: dict[str, Kind] | None = None) -> Plan:
    """Read and validate a TOML plan file (see :func:`parse_plan`); ``kinds`` defaults to the built-in kinds."""
    if kinds is None:
        from compare.sweep.builtin import KINDS as kinds
    p = Path(path)
    if not p.is_file():
        raise InputError(f"plan {str(p)!r}: no such file")
    try:
        with open(p, "rb") as f:
            raw = f.read(MAX_PLAN_FILE_BYTES + 1)
    except OSError as exc:
        raise InputError(f"plan {str(p)!r}: cannot be read ({exc.strerror or exc})") from None
    if len(raw) > MAX_PLAN_FILE_BYTES:
        raise InputError(f"plan {str(p)!r}: larger than the limit {MAX_PLAN_FILE_BYTES:,} bytes (a plan is a few kB)")
    try:
        data = tomllib.loads(raw.decode())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"plan {str(p)!r}: not valid TOML ({str(exc).splitlines()[0]})") from None
    return parse_plan(data, kinds, source=p.name)
