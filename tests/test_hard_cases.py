"""Hard cases: each converges within its stated bound with no NaN, or stops naming the cause.

Bounds are in units of the mesh size h (the schemes are first order, error <= C h): the
constants below are the measured ones rounded up by about 30 %, so a regression that loses
the first-order constant (or the order) fails.
"""

import numpy as np
import pytest
import skfem

import meshes
from continuum.errors import SolverError
from continuum.fem_error import fem_errors
from continuum.solve import solve
from meshes.errors import InputError

# Measured linf / h for hopf-lax on the cases below: 0.34 (dumbbell, l2 and l1), 0.47 (1e-6 slit),
# 0.50 (square with a hole, l2), 0.55 (same, l1), 0.44 / 1.45 (16-point star, l2 / l1), 0.50
# (lshape, every k), 0.50 (vicsek:4), 0.58 (minkowski:3). Each fast case asserts its own constant
# (measured x 1.3, rounded up); C_L2 / C_L1 (the largest, x 1.3) bound the unmeasured ones.
# Pinched bases at h = 0.02: 0.48 / 0.78 (a hole's vertex on the shell's edge, l2 / l1), 0.36 /
# 0.66 (two holes touching at a corner), 0.53 / 0.62 (a hole touching the shell's reflex corner).
C_L2 = 0.75
C_L1 = 2.0
C = {"dumbbell": 0.45, "slit": 0.62, "frame-l2": 0.65, "frame-l1": 0.72, "star-l2": 0.57, "star-l1": 1.9,
     "lshape": 0.65, "vertex-on-edge-l2": 0.63, "vertex-on-edge-l1": 1.02, "holes-touching-l2": 0.47,
     "holes-touching-l1": 0.86, "hole-on-shell-l2": 0.69, "hole-on-shell-l1": 0.81}


def _check(base, h, norm="l2", method="hopf-lax", k=1.0, c=None):
    sol = solve(meshes.mesh(base, h), norm, k, method)
    assert np.all(np.isfinite(sol.h)) and np.all(np.isfinite(sol.grad))
    err = fem_errors(sol, base)
    bound = (c if c is not None else C_L1 if norm == "l1" else C_L2) * h * k
    assert err["linf"] <= bound, (base.name, norm, err, bound)
    return sol, err


def dumbbell(neck=1e-3):
    """Two squares joined by a neck 0.1 long and ``neck`` wide."""
    a, b, lo, hi = 0.45, 0.55, 0.5 - neck / 2, 0.5 + neck / 2
    return meshes.make_base(np.array([[0, 0], [a, 0], [a, lo], [b, lo], [b, 0], [1, 0], [1, 1], [b, 1],
                                      [b, hi], [a, hi], [a, 1], [0, 1]]), name="dumbbell")


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_dumbbell_with_a_1e_3_neck(norm):
    sol, _ = _check(dumbbell(), 0.02, norm, c=C["dumbbell"])
    # Inside the neck the pile is at most k * neck / 2: the neck's elements are resolved.
    x, y = sol.mesh.p
    neck = (x > 0.46) & (x < 0.54)
    assert sol.h[neck].max() <= 0.5e-3 * (1 + 1e-9)


def test_boundary_pieces_1e_6_apart():
    # A slit 1e-6 wide from the top side down to y = 0.3: its two sides are 1e-6 apart.
    w = 5e-7
    slit = meshes.make_base(np.array([[0, 0], [1, 0], [1, 1], [0.5 + w, 1], [0.5 + w, 0.3], [0.5 - w, 0.3],
                                      [0.5 - w, 1], [0, 1]]), name="slit")
    sol, _ = _check(slit, 0.02, c=C["slit"])
    assert sol.p1.areas.min() > 0


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_hole_whose_vertices_are_all_reflex(norm):
    # Seen from the domain, every vertex of a convex hole is a reflex corner; the ridge
    # network is a loop around the hole, which thinning must keep.
    from continuum.fem_ridges import fem_ridges

    frame = meshes.make_base(np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]),
                             [np.array([[0.3, 0.3], [0.7, 0.3], [0.7, 0.7], [0.3, 0.7]])], name="frame")
    assert len(frame.reflex_vertices) == 4
    sol, _ = _check(frame, 0.02, norm, c=C[f"frame-{norm}"])
    import networkx as nx

    # The frame is an annulus and its ridge network a deformation retract of it: one independent cycle.
    assert len(nx.cycle_basis(fem_ridges(sol).graph)) == 1


UNIT = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
PINCHED = {
    # a hole's vertex touching the shell inside one of its edges (the edge is split there)
    "vertex-on-edge": lambda: meshes.make_base(UNIT, [np.array([[0.5, 0], [0.7, 0.3], [0.3, 0.3]])]),
    # two holes touching each other at a corner (a bow's waist)
    "holes-touching": lambda: meshes.make_base(UNIT, [np.array([[0.25, 0.25], [0.5, 0.25], [0.5, 0.5], [0.25, 0.5]]),
                                                      np.array([[0.5, 0.5], [0.75, 0.5], [0.75, 0.75], [0.5, 0.75]])]),
    # a hole touching the shell at its reflex corner
    "hole-on-shell": lambda: meshes.make_base(np.array([[0, 0], [1, 0], [1, 0.5], [0.5, 0.5], [0.5, 1], [0, 1.0]]),
                                              [np.array([[0.3, 0.3], [0.5, 0.3], [0.5, 0.5], [0.3, 0.5]])]),
}


@pytest.mark.parametrize("norm", ["l2", "l1"])
@pytest.mark.parametrize("case", PINCHED)
def test_pinched_bases(case, norm):
    base = PINCHED[case]()
    assert len(base.pinches) == 1 and base.to_shapely().is_valid
    sol, _ = _check(base, 0.02, norm, c=C[f"{case}-{norm}"])
    # The pinch is one boundary node, where the pile is 0.
    at = np.flatnonzero(np.hypot(*(sol.mesh.p - base.pinches[0][:, None])) == 0)
    assert len(at) == 1 and sol.h[at[0]] == 0


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_star_with_every_other_vertex_reflex(norm):
    ang = np.arange(16) * np.pi / 8
    r = np.where(np.arange(16) % 2 == 0, 1.0, 0.5)
    star = meshes.make_base(np.column_stack([r * np.cos(ang), r * np.sin(ang)]), name="star")
    assert len(star.reflex_vertices) == 8
    _check(star, 0.02, norm, c=C[f"star-{norm}"])


@pytest.mark.parametrize("k", [1e-3, 1e3])
def test_extreme_slopes_scale_exactly(k, lshape):
    b = lshape
    _, err_k = _check(b, 0.05, "l2", k=k, c=C["lshape"])
    _, err_1 = _check(b, 0.05, "l2", k=1.0, c=C["lshape"])
    # The routes solve k = 1 and scale: errors scale with k to round-off.
    np.testing.assert_allclose(err_k["linf"], k * err_1["linf"], rtol=1e-12)


def test_very_coarse_mesh(square):
    b = square
    m = meshes.mesh(b, 1.0)
    sol = solve(m, "l2")
    assert np.all(np.isfinite(sol.h))
    assert fem_errors(sol, b)["linf"] <= C_L2 * 1.0
    # A mesh without interior nodes has no pile to solve for: a clear error.
    tri = skfem.MeshTri(np.array([[0, 1, 0], [0, 0, 1.0]]), np.array([[0], [1], [2]]))
    with pytest.raises(InputError, match="no interior node"):
        solve(tri, "l2")


def test_sliver_elements():
    # Tensor mesh with one interior node moved to within 1e-9 (relative) of the midpoint of
    # the opposite edge of one of its elements: a sliver of aspect ratio ~1e9, all other
    # elements still valid (the node stays inside its convex star). The monotone scheme stays
    # within its bound; the exactly flat element is refused, by number.
    x = np.linspace(0, 1, 9)
    m = skfem.MeshTri.init_tensor(x, x)
    p = m.p.copy()
    i = int(np.argmin(np.hypot(p[0] - 0.5, p[1] - 0.5)))
    e = int(np.flatnonzero((m.t == i).any(axis=0))[0])
    j, l = [int(v) for v in m.t[:, e] if v != i]
    mid = 0.5 * (p[:, j] + p[:, l])
    p[:, i] = mid + 1e-9 * (m.p[:, i] - mid)
    sliver = skfem.MeshTri(p, m.t)
    d = np.minimum(np.minimum(p[0], 1 - p[0]), np.minimum(p[1], 1 - p[1]))
    for norm, c in (("l2", C_L2), ("l1", C_L1)):
        sol = solve(sliver, norm)
        assert np.all(np.isfinite(sol.h))
        assert np.abs(sol.h - d).max() <= c * 0.125 * np.sqrt(2)  # h = the cells' diagonal
    p[:, i] = mid
    with pytest.raises(InputError, match=f"degenerate element {e} "):
        solve(skfem.MeshTri(p, m.t), "l2")


def test_solver_failures_are_errors(lshape):
    m = meshes.mesh(lshape, 0.05)
    with pytest.raises(SolverError, match="sweeps did not converge"):
        solve(m, "l2", method="hopf-lax", max_sweeps=1)
    with pytest.raises(SolverError, match="Newton"):
        solve(m, "l1", method="viscosity", max_newton=2)


@pytest.mark.slow
def test_vicsek_4():
    _check(meshes.parse_base("vicsek:4"), 0.004)


@pytest.mark.slow
def test_minkowski_3():
    _check(meshes.parse_base("minkowski:3"), 0.004)


@pytest.mark.slow
def test_million_nodes(square):
    # h = 0.0014 on the square: about 5.9e5 nodes, 1.2e6 elements.
    sol, err = _check(square, 0.0014)
    assert sol.nodes > 5e5
