"""Ensemble statistics over replicates, and the screening plot (active perimeter vs z_c).

For every group of tasks that differ only in their replicate, and every scalar observable
``x`` with :math:`n` successful values :math:`x_1, \\dots, x_n`:

.. math::

    \\bar x = \\frac1n \\sum_i x_i, \\qquad
    s = \\Big(\\frac1{n-1} \\sum_i (x_i - \\bar x)^2\\Big)^{1/2}, \\qquad
    \\mathrm{sem} = s / \\sqrt n,

with ``s`` and ``sem`` left empty when :math:`n < 2` (no spread can be estimated).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from compare.sweep.table import write_table

__all__ = ["convergence_orders", "plot_ensemble", "summarise", "write_orders", "write_summary"]


def _numeric(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def summarise(records: list[dict]) -> list[dict]:
    """Mean, standard deviation and standard error over replicates of every numeric observable.

    Parameters
    ----------
    records : list of dict
        Task records (``result.json`` contents); failed tasks only count in ``n_failed``.

    Returns
    -------
    list of dict
        One dict per group, sorted by kind then parameters: ``kind``, ``params``, ``n``,
        ``n_failed`` and ``stats = {name: {"mean", "std", "sem"}}`` (``std``/``sem`` ``None``
        when ``n < 2``). Booleans count as 0/1, so their mean is a fraction.
    """
    groups: dict[str, dict] = {}
    for rec in records:
        key = json.dumps([rec["kind"], rec["params"]], sort_keys=True)
        g = groups.setdefault(key, {"kind": rec["kind"], "params": rec["params"], "values": {}, "n": 0, "n_failed": 0})
        if rec.get("status") != "ok":
            g["n_failed"] += 1
            continue
        g["n"] += 1
        for k, v in rec.get("observables", {}).items():
            if isinstance(v, bool):
                v = float(v)
            if _numeric(v):
                g["values"].setdefault(k, []).append(float(v))
    out = []
    for key in sorted(groups):
        g = groups[key]
        stats = {}
        for k, vals in sorted(g["values"].items()):
            x = np.asarray(vals)
            n = x.size
            std = float(np.std(x, ddof=1)) if n > 1 else None
            stats[k] = {"mean": float(np.mean(x)), "std": std, "sem": std / math.sqrt(n) if n > 1 else None, "n": n}
        out.append({"kind": g["kind"], "params": g["params"], "n": g["n"], "n_failed": g["n_failed"], "stats": stats})
    return out


def write_summary(records: list[dict], path: str | os.PathLike) -> list[dict]:
    """Write :func:`summarise` as a CSV (``<obs>_mean``, ``<obs>_std``, ``<obs>_sem`` columns)."""
    groups = summarise(records)
    flat = []
    for i, g in enumerate(groups):
        obs = {"n": g["n"], "n_failed": g["n_failed"]}
        for k, s in g["stats"].items():
            obs.update({f"{k}_mean": s["mean"], f"{k}_std": s["std"], f"{k}_sem": s["sem"]})
        flat.append({"id": f"{i:05d}", "kind": g["kind"], "params": g["params"], "observables": obs})
    write_table(flat, path)
    return groups


#: Errors at or below this are round-off of O(1) heights (the scheme was exact there): they
#: carry no convergence rate and are left out of the fits.
ROUNDOFF_FLOOR = 1e-12


def convergence_orders(records: list[dict], *, x: str = "mesh_h", y: str = "linf", over: str = "level",
                       kind: str = "continuum", floor: float = ROUNDOFF_FLOOR) -> list[dict]:
    r"""Fitted convergence order of ``y`` in ``x`` for every group of tasks differing only in ``over``.

    The order :math:`p` is the least-squares slope of :math:`\log y` against :math:`\log x`
    (:math:`y \approx C x^p`) over the points with :math:`y >` ``floor``; groups with fewer
    than two such points are left out.

    Returns
    -------
    list of dict
        ``{"params": ..., "order": p, "constant": C, "points": n}``, sorted by parameters.
    """
    from continuum.convergence import fit_order

    groups: dict[str, dict] = {}
    for rec in records:
        if rec.get("kind") != kind or rec.get("status") != "ok":
            continue
        obs = rec.get("observables", {})
        xv, yv = obs.get(x), obs.get(y)
        if not (_numeric(xv) and _numeric(yv) and xv > 0 and yv > floor):
            continue
        params = {k: v for k, v in rec["params"].items() if k != over}
        g = groups.setdefault(json.dumps(params, sort_keys=True), {"params": params, "pts": []})
        g["pts"].append((float(xv), float(yv)))
    out = []
    for key in sorted(groups):
        pts = np.asarray(sorted(groups[key]["pts"]))
        if len(pts) < 2 or np.ptp(pts[:, 0]) == 0:
            continue
        p, c = fit_order(pts[:, 0], pts[:, 1])
        out.append({"params": groups[key]["params"], "order": p, "constant": c,
                    "points": int(len(pts))})
    return out


def write_orders(records: list[dict], path: str | os.PathLike) -> list[dict]:
    """Write :func:`convergence_orders` (defaults: ``linf`` against ``mesh_h`` over ``level``)
    as a CSV, when there is any fit to write; returns the fits."""
    fits = convergence_orders(records)
    if fits:
        flat = [{"id": f"{i:05d}", "kind": "continuum", "params": f["params"],
                 "observables": {"order": f["order"], "constant": f["constant"], "points": f["points"]}}
                for i, f in enumerate(fits)]
        write_table(flat, path)
    return fits


def plot_ensemble(records: list[dict], path: str | os.PathLike, *, y: str = "active_perimeter_fraction",
                   x: str = "z_c", kind: str = "lattice", title: str | None = None) -> Path:
    """Plot the ensemble mean of ``y`` against ``x`` with error bars, one curve per other setting.

    Error bars are one standard deviation over replicates (the spread of single runs, what
    the paper's single-run claim has to be read against); the legend gives ``n`` runs per point.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = [g for g in summarise([r for r in records if r["kind"] == kind])
              if y in g["stats"] and x in g["params"]]
    if not groups:
        raise ValueError(f"no successful {kind!r} task has observable {y!r} and parameter {x!r}")
    # Curves are labelled by the parameters that differ between them; the shared ones go in the title.
    keys = sorted({k for g in groups for k in g["params"]} - {x})
    varying = [k for k in keys if len({repr(g["params"].get(k)) for g in groups}) > 1]
    shared = {k: groups[0]["params"].get(k) for k in keys if k not in varying}
    curves: dict[str, list] = {}
    for g in groups:
        label = ", ".join(f"{k}={g['params'].get(k)}" for k in varying) or kind
        s = g["stats"][y]
        curves.setdefault(label, []).append((g["params"][x], s["mean"], s["std"] or 0.0, s["n"]))
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for label, pts in sorted(curves.items()):
        pts.sort()
        xs, ms, ss, ns = zip(*pts)
        n = f"{min(ns)}" if min(ns) == max(ns) else f"{min(ns)}..{max(ns)}"
        ax.errorbar(xs, ms, yerr=ss, marker="o", capsize=3, label=f"{label} ({n} runs per point)")
    ax.xaxis.get_major_locator().set_params(integer=True)
    shown = ", ".join(f"{k}={shared[k]}" for k in ("base", "size", "source", "stop", "move") if k in shared)
    ax.set_xlabel(x)
    ax.set_ylabel(f"{y} (mean ± 1 s.d. over seeds)")
    ax.set_title(title or f"{y} against {x}\n{shown}", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
