"""Fitted orders of the FEM routes against the exact distance (slopes of log error against log h)."""

import pytest

import meshes
from continuum.adapt import adaptive_vs_uniform
from continuum.convergence import convergence_study, fitted_orders

from tolerances import FEM_ORDER_TOL as ORDER_TOL


# (spec, norm, h0, levels, lowest L-infinity order, lowest L2 order), from the measurements
# in the README: l2 is first order where the reflex cones are Euclidean; the l1 metric's
# scheme on unstructured meshes drops to the Bornemann-Rasch bound 1/2 in L-infinity near the
# L's reflex corner (0.66 fitted over 0.1 ... 0.00625, 0.55 over the last two levels), L2
# stays first order. vicsek:3 needs h below its arm width 1/27 before any rate shows.
CASES = [
    ("square", "l2", 0.1, 4, 1.0 - ORDER_TOL, 1.0 - ORDER_TOL),
    ("square", "l1", 0.1, 4, 1.0 - ORDER_TOL, 1.0 - ORDER_TOL),
    ("lshape", "l2", 0.1, 4, 1.0 - ORDER_TOL, 1.0 - ORDER_TOL),
    ("lshape", "l1", 0.1, 4, 0.5, 1.0 - ORDER_TOL),
    ("vicsek:3", "l2", 0.05, 4, 0.5, 1.0 - ORDER_TOL),
    ("vicsek:3", "l1", 0.05, 4, 0.3, 1.0 - ORDER_TOL),
]


@pytest.mark.parametrize("spec, norm, h0, levels, linf_min, l2_min", CASES)
def test_hopf_lax_orders(spec, norm, h0, levels, linf_min, l2_min):
    rows = convergence_study(meshes.parse_base(spec), norm, ("hopf-lax",), levels=levels, h0=h0, ridges=False)
    fit = fitted_orders(rows)["hopf-lax"]
    # Never better than first order in L-infinity: the kink at a ridge cuts elements.
    assert linf_min < fit["linf"] < 1.0 + ORDER_TOL, rows
    assert fit["l2"] > l2_min, rows


def test_maximal_pile_first_order_l2_and_ridges_on_lshape(lshape):
    rows = convergence_study(lshape, "l2", ("lp",), levels=3, h0=0.1)
    fit = fitted_orders(rows)["lp"]
    assert abs(fit["linf"] - 1.0) < ORDER_TOL, rows
    # The ridges are found within O(h): Hausdorff distance first order too.
    assert abs(fit["ridge_hausdorff"] - 1.0) < ORDER_TOL, rows


def test_viscosity_order_at_least_one_half(lshape):
    # Vanishing viscosity with eps ~ h: the classical bound is |u_eps - d| = O(sqrt(eps)),
    # first order only where the solution is smooth; the reflex corner sets the rate.
    rows = convergence_study(lshape, "l2", ("viscosity",), levels=3, h0=0.1, ridges=False)
    fit = fitted_orders(rows)["viscosity"]
    assert 0.5 - 0.1 < fit["linf"] and fit["l2"] > 0.75, rows


def test_adaptive_refinement_beats_uniform(lshape):
    r = adaptive_vs_uniform(lshape, "l2", h0=0.1, steps=5, uniform_levels=3)
    # Uniform refinement: error ~ elements^(-1/2) (first order in h).
    assert abs(r["uniform_slope"] + 0.5) < ORDER_TOL / 2
    # Measured 3-5x fewer elements for the same L-infinity error; 2 is the claim tested.
    assert r["ratio"] > 2.0, r
