"""The plans under examples/ show the effect their comments claim; run here small (fewer seeds and
levels, the same bases, sizes and stop rules), task by task without a cluster."""

import tomllib
from pathlib import Path

import numpy as np

from compare.sweep import KINDS, parse_plan
from compare.sweep.stats import convergence_orders
from compare.sweep.tasks import run_task
from tolerances import FEM_ORDER_TOL

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _run_small(name, tmp_path, seeds=None, levels=None):
    data = tomllib.loads((EXAMPLES / name).read_text())
    for group in data.get("lattice", []):
        group["seeds"] = seeds
    for group in data.get("continuum", []):
        group["level"] = levels
    plan = parse_plan(data, KINDS, source=name)
    return [run_task(t.record(), tmp_path, KINDS[t.kind].run) for t in plan.tasks]


def _by_zc(records):
    out = {}
    for r in records:
        assert r["status"] == "ok", r["error"]
        out.setdefault(r["params"]["z_c"], []).append(r["observables"]["active_perimeter_fraction"])
    return {z: (np.mean(v), np.std(v, ddof=1)) for z, v in sorted(out.items())}


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.toml")) == ["convergence.toml", "screening.toml", "steady_state.toml"]


def test_screening_example_shows_screening(tmp_path):
    f = _by_zc(_run_small("screening.toml", tmp_path, seeds=3))
    means = [m for m, _ in f.values()]
    # Claimed (20 seeds): 0.084 -> 0.050, every step down. The fall, 0.034, is over ten times the
    # seed-to-seed s.d. (<= 0.003), so three seeds must show it: strictly decreasing, by > 0.02 overall.
    assert all(a > b for a, b in zip(means, means[1:]))
    assert means[0] - means[-1] > 0.02


def test_steady_state_example_is_flat(tmp_path):
    f = _by_zc(_run_small("steady_state.toml", tmp_path, seeds=3))
    means = np.array([m for m, _ in f.values()])
    sd = max(s for _, s in f.values())
    # Claimed flat: every z_c within the seed scatter of the others (measured s.d. 0.003 at 20
    # seeds). Four s.d. of three seeds allows chance, yet a fall like the screening one (0.034) fails.
    assert np.ptp(means) < max(4 * sd, 0.01)
    assert np.ptp(means) < 0.5 * 0.034


def test_convergence_example_is_first_order(tmp_path):
    recs = _run_small("convergence.toml", tmp_path, levels=[0, 1, 2])
    assert all(r["status"] == "ok" for r in recs)
    fits = convergence_orders([{**r, "kind": "continuum"} for r in recs])
    assert {f["params"]["base"] for f in fits} == {"square", "lshape"}
    for f in fits:
        assert abs(f["order"] - 1.0) < FEM_ORDER_TOL, f
