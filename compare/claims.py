r"""Tolerances and the paper's claims, in one place: the report formats them, the tests import them.

Tolerances (each a claim about the numerics, derived where it is defined):

* :data:`RIDGE_HALF_DIAGONAL` — lattice ridge sites against the exact :math:`\ell_1` ridges on
  a lattice-aligned base: the pile is exactly the half-site-grown polygon's :math:`\ell_1`
  surface at the centres, so each ridge point is within half a site diagonal of a ridge site,
  plus 1/16 for sampling the polylines :math:`a/8` apart.
* :data:`RIDGE_KNIGHT` — minkowski:2, whose weak crests along knight directions are marked
  every other column: :math:`\sqrt5` plus the sampling. It is also the bound the fractal
  bases' ridge claim uses, with :data:`RIDGE_RECALL_MIN`: on koch-quadratic:3 (L = 159) the
  largest gap, 2.06 spacings, sits at the ends of short diagonal ridges where the integer pile
  has a one-site plateau (no strict maximum), recall 0.96.
* :data:`FEM_RIDGE_SLOPE_HALF` — FEM ridges on the grid mesh of a base with slope-1/2 crests
  (lshape), which cross the cells: one more spacing.
* :data:`OUTFLOW_CORRELATION`, :data:`OUTFLOW_KS` — outflow bounds of ``tests/test_compare_outflow.py``.
* :data:`CONE_DOWN_EXCESS` — with ``down`` moves the pile at first contact is the inscribed
  cone plus at most one grain per site.

The paper's claims (Vandewalle & D'hulst) are :class:`Claim` records; :func:`evaluate_claims`
reads the ``reproduce`` summary and says, per base, whether each holds, with the numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import sqrt

__all__ = [
    "ALL_PERIMETER",
    "CLAIMS",
    "CONE_DOWN_EXCESS",
    "FEM_RIDGE_SLOPE_HALF",
    "OUTFLOW_CORRELATION",
    "OUTFLOW_KS",
    "RIDGE_HALF_DIAGONAL",
    "RIDGE_KNIGHT",
    "RIDGE_RECALL_MIN",
    "SIGNIFICANCE",
    "Claim",
    "evaluate_claims",
]

RIDGE_HALF_DIAGONAL = sqrt(2) / 2 + 1 / 16
RIDGE_KNIGHT = sqrt(5) + 1 / 16
#: Recall (within one spacing) the fractal bases' ridge claim asks for: minkowski:2 measured 0.94 at L = 52.
RIDGE_RECALL_MIN = 0.9
FEM_RIDGE_SLOPE_HALF = sqrt(2) / 2 + 1 + 1 / 16
#: (base, bins per base unit, L) -> lower bound of the outflow correlation (counting noise only).
OUTFLOW_CORRELATION = {("square", 8, 32): 0.97, ("lshape", 8, 32): 0.9, ("vicsek:2", 9, 54): 0.97}
OUTFLOW_KS = 0.035
CONE_DOWN_EXCESS = 1
#: Two-sided level of the t-test over seeds (:func:`compare.segregation.sign_test`).
SIGNIFICANCE = 0.05
#: "The whole perimeter participates": at least this fraction of the perimeter sinks received grains.
ALL_PERIMETER = 0.9


@dataclass(frozen=True)
class Claim:
    """A statement of the paper, where it is made, and how the summary tests it."""

    key: str
    paper: str
    where: str
    test: str


CLAIMS = (
    Claim("screening", "with a high repose angle only a limited part of the fractal perimeter participates to the "
          "dissipation; with a low one the whole perimeter does", "section 2",
          "active perimeter fraction of a centre-fed pile at fixed sand per site falls from the lowest to the "
          "highest z_c by more than twice its standard error over seeds"),
    Claim("whole_perimeter", "with a low repose angle the pile is large and the whole fractal perimeter "
          "participates", "section 2",
          f"at the lowest z_c the active perimeter fraction is at least {ALL_PERIMETER}"),
    Claim("fig5_reach", "the network of ridges of Figure 5 is calculated with a low value (z_c = 2) in order to "
          "reach all parts of the perimeter", "section 3, Figure 5",
          f"a centre source at z_c = 2 reaches at least {ALL_PERIMETER} of the perimeter sinks"),
    Claim("ridges", "the simulated structures show valleys and ridges, hierarchically distributed, as the "
          "experimental piles", "section 3, Figure 5",
          "the lattice ridge network of the rain pile is branched (junctions > 1) and lies within "
          f"{RIDGE_KNIGHT:.2f} spacings of the exact l1 ridges (Hausdorff), precision 1 and recall >= "
          f"{RIDGE_RECALL_MIN} at one spacing"),
    Claim("segregation", "a phase segregation is clearly observed at proximity of the holes, i.e. near the "
          "valleys: valleys dark (the steeper species 1), ridges white", "sections 2-3, Figures 3 and 6",
          f"species-1 top fraction near the valleys exceeds the one near the ridges (contrast > 0), with a "
          f"two-sided t-test p-value over seeds below {SIGNIFICANCE} (the sign-flip p-value beside it)"),
)


def _screening(summary, base):
    for st in summary.get("screening", {}).get("studies", ()):
        if st["base"] == base:
            return st
    return None


def _check_screening(summary, base):
    import numpy as np

    st = _screening(summary, base)
    if st is None:
        return None, "not measured"
    n = len(st["seeds"])
    lo, hi = st["active_fraction"][0][-1], st["active_fraction"][-1][-1]
    slo, shi = st["active_fraction_std"][0][-1], st["active_fraction_std"][-1][-1]
    se = float(np.sqrt((slo**2 + shi**2) / n)) if n > 1 else float("nan")
    g = st["grains_per_site"][-1]
    ev = (f"{g:g} grains/site, L={st['size']}: active fraction {lo:.3f} ± {slo:.3f} at z_c={st['zcs'][0]}, "
          f"{hi:.3f} ± {shi:.3f} at z_c={st['zcs'][-1]} ({n} seeds)")
    if not np.isfinite(se):
        return None, ev + "; one seed, no spread"
    return bool(lo - hi > 2 * se), ev + f"; drop {lo - hi:.3f} vs 2 s.e. {2 * se:.3f}"


def _check_whole(summary, base):
    st = _screening(summary, base)
    if st is None:
        return None, "not measured"
    f = st["active_fraction"][0][-1]
    return bool(f >= ALL_PERIMETER), (f"z_c={st['zcs'][0]}, {st['grains_per_site'][-1]:g} grains/site: "
                                      f"active fraction {f:.3f}")


def _fig5(summary, base):
    return next((r for r in summary.get("fig5", ()) if r["base"] == base), None)


def _check_fig5(summary, base):
    r = _fig5(summary, base)
    if r is None:
        return None, "not measured"
    f = r["centre_active_perimeter_fraction"]
    return bool(f >= ALL_PERIMETER), (f"L={r['L']}, {r['centre_grains']} grains at the centre: active fraction "
                                      f"{f:.3f}, footprint {r['centre_footprint_fraction']:.3f} of the base "
                                      f"(rain: {r['rain_active_perimeter_fraction']:.3f})")


def _check_ridges(summary, base):
    r = _fig5(summary, base)
    if r is None:
        return None, "not measured"
    ok = (r["ridge_hausdorff"] <= RIDGE_KNIGHT and r["ridge_precision"] >= 1.0 and r["ridge_recall"] >= RIDGE_RECALL_MIN
          and r["lattice_junctions"] > 1)
    return bool(ok), (f"L={r['L']}: Hausdorff {r['ridge_hausdorff']:.3f} spacings, precision "
                      f"{r['ridge_precision']:.3f}, recall {r['ridge_recall']:.3f}, junctions "
                      f"{r['lattice_junctions']} (exact {r['continuum_junctions']})")


def _check_segregation(summary, base):
    r = next((r for r in summary.get("segregation", ()) if r["base"] == base and r["source"] == "centre"), None)
    if r is None:
        return None, "not measured"
    ev = (f"L={r['L']}, centre source: valley {r['valley']:.3f} ± {r['valley_std']:.3f}, ridge {r['ridge']:.3f} ± "
          f"{r['ridge_std']:.3f}, contrast {r['contrast']:.3f} ± {r['contrast_std']:.3f}, t {r['t']:.2f}, "
          f"p_t {r['p_t']:.2g}, p_flip {r['p_flip']:.3f} ({r['seeds']} seeds)")
    rain = next((q for q in summary.get("segregation", ()) if q["base"] == base and q["source"] == "rain"), None)
    if rain is not None:  # the paper feeds the centre; rain beside it, not part of the test
        ev += f"; under rain: contrast {rain['contrast']:.3f} ± {rain['contrast_std']:.3f}"
    ev += f"; species-1 fraction over all covered sites {r['all_covered']:.3f}" if "all_covered" in r else ""
    if r["seeds"] < 2:
        return None, ev + "; fewer than two seeds covered both regions"
    return bool(r["contrast"] > 0 and r["p_t"] < SIGNIFICANCE), ev


_CHECKS = {"screening": _check_screening, "whole_perimeter": _check_whole, "fig5_reach": _check_fig5,
           "ridges": _check_ridges, "segregation": _check_segregation}


def evaluate_claims(summary: dict, bases=None) -> list[dict]:
    """Each claim of :data:`CLAIMS` on each base: ``holds`` (True, False, or None when not decidable) and the numbers.

    ``bases`` defaults to the paper's base, then every other base the summary measured.
    """
    if bases is None:
        seen = [summary.get("paper_base")]
        for r in list(summary.get("fig5", ())) + list(summary.get("segregation", ())):
            seen.append(r["base"])
        for st in summary.get("screening", {}).get("studies", ()):
            seen.append(st["base"])
        bases = [b for b in dict.fromkeys(seen) if b]
    out = []
    for c in CLAIMS:
        for b in bases:
            holds, ev = _CHECKS[c.key](summary, b)
            if ev != "not measured":
                out.append({"claim": c.key, "base": b, "holds": holds, "evidence": ev})
    return out
