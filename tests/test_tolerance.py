"""The tolerance-driven FEM: the true error is below T and within a factor 3 of the estimate.

``continuum.solve(base, tol=T)`` returns the pile on an adaptively refined mesh with
``info["estimate"]``; the true L-infinity error (``fem_errors``, against the exact distance)
is only used here, to check it. The claim tested: true <= T, and 1/3 <= estimate / true <= 3
(ESTIMATE_RATIO), on the hard cases of tests/test_hard_cases.py and on bases of every family,
for T in {1e-2, 1e-3, 4e-4}. The default suite runs a fast subset; the full table is ``slow``.
"""

import json
import warnings

import numpy as np
import pytest

import meshes
from compare.cli import main
from continuum import _fem_kernels as K
from continuum.exact_distance import exact_distance
from continuum.fem_error import fem_errors
from continuum.hopf_lax import hopf_lax_ordered
from continuum.kink_lines import JUNCTION_MERGE
from continuum.p1 import P1Mesh
from continuum.solve import solve
from meshes.errors import InputError
from test_hard_cases import dumbbell
from tolerances import ROUNDOFF

#: The issue's claim: the estimate is within a factor 3 of the true error, either way.
ESTIMATE_RATIO = 3.0


def _slit():
    w = 5e-7
    return meshes.make_base(np.array([[0, 0], [1, 0], [1, 1], [0.5 + w, 1], [0.5 + w, 0.3], [0.5 - w, 0.3],
                                      [0.5 - w, 1], [0, 1]]), name="slit")


def _frame():
    return meshes.make_base(np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]),
                            [np.array([[0.3, 0.3], [0.7, 0.3], [0.7, 0.7], [0.3, 0.7]])], name="frame")


def _star():
    ang = np.arange(16) * np.pi / 8
    r = np.where(np.arange(16) % 2 == 0, 1.0, 0.5)
    return meshes.make_base(np.column_stack([r * np.cos(ang), r * np.sin(ang)]), name="star")


HARD = {"dumbbell": dumbbell, "slit": _slit, "frame": _frame, "star": _star}
FAMILIES = ("square", "disk:64", "convex:9:3", "lshape", "vicsek:2", "vicsek:3", "minkowski:2", "koch:2")


def base_of(name):
    return HARD[name]() if name in HARD else meshes.parse_base(name)


#: An estimate at or below this bounds round-off and the rounding of the embedded lines
#: (twice the merge radius, continuum.kink_lines), not a discretisation error: the pile is
#: exact to it (every aligned l1 row; square, disk:64 and convex:9:3 in l2), and the claim is
#: then true <= estimate, not a ratio.
EXACT_ESTIMATE = 2 * JUNCTION_MERGE


def check(name, norm, tol, align=True):
    """Solve ``name`` to ``tol``; assert the claim; return the table row."""
    base = base_of(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sol = solve(base, norm, tol=tol, align=align)
    true = fem_errors(sol, base)["linf"]
    est = sol.info["estimate"]
    row = {"base": name, "norm": norm, "tol": tol, "align": align, "estimate": est, "linf": true,
           "nodes": sol.nodes, "seconds": sol.seconds}
    assert true <= tol, row
    if est <= EXACT_ESTIMATE:
        assert true <= est, row
    else:
        assert 1 / ESTIMATE_RATIO <= est / true <= ESTIMATE_RATIO, row
    return row


@pytest.mark.parametrize("name,norm,tol,align", [
    ("square", "l2", 1e-3, True), ("lshape", "l2", 1e-3, True), ("lshape", "l1", 1e-2, True),
    ("vicsek:2", "l2", 1e-2, True), ("frame", "l2", 1e-2, True), ("star", "l1", 1e-2, True),
    ("vicsek:3", "l1", 1e-2, True), ("dumbbell", "l2", 1e-2, True), ("koch:2", "l2", 1e-3, True),
    ("lshape", "l2", 1e-3, False), ("vicsek:2", "l1", 1e-2, False), ("frame", "l1", 1e-2, False)])
def test_true_error_below_tolerance_and_estimate_within_3(name, norm, tol, align):
    check(name, norm, tol, align)


#: Rows of the unaligned table (align=False) where the claim fails today (measured; strict
#: xfail, so a fix shows). The 64 spokes of the polygonal disk focus at its centre: where they
#: are closer than the mesh size every element adds a chord error, carried inwards, and the
#: marking refines where the sum shows, not where it is made (continuum/tolerance.py,
#: "Focusing characteristics"): the estimate stays above T at 1e6 fine nodes, an honest
#: SolverError. Aligned, the spokes are mesh edges and the pile is exact.
UNALIGNED_FAILURES = {
    ("disk:64", "l2", 1e-3): "focusing centre: not reached within max_nodes",
    ("disk:64", "l2", 4e-4): "focusing centre: not reached within max_nodes",
}


@pytest.mark.slow
@pytest.mark.parametrize("tol", [1e-2, 1e-3, 4e-4])
@pytest.mark.parametrize("norm", ["l2", "l1"])
@pytest.mark.parametrize("name", list(HARD) + list(FAMILIES))
def test_reliability_table(name, norm, tol):
    check(name, norm, tol)


@pytest.mark.slow
@pytest.mark.parametrize("tol", [1e-2, 1e-3, 4e-4])
@pytest.mark.parametrize("norm", ["l2", "l1"])
@pytest.mark.parametrize("name", list(HARD) + list(FAMILIES))
def test_reliability_table_unaligned(request, name, norm, tol):
    from continuum.errors import SolverError

    reason = UNALIGNED_FAILURES.get((name, norm, tol))
    if reason:
        request.applymarker(pytest.mark.xfail(strict=True, reason=reason, raises=(AssertionError, SolverError)))
    check(name, norm, tol, align=False)


def test_k_scales_heights_and_estimate(lshape):
    base = lshape
    a = solve(base, "l2", 1.0, tol=1e-2)
    b = solve(base, "l2", 3.0, tol=1e-2)
    np.testing.assert_allclose(b.h, 3.0 * a.h, rtol=0, atol=ROUNDOFF)
    assert b.info["estimate"] == a.info["estimate"]  # the estimate is of h / k
    assert b.seconds > 0 and b.info["levels"][-1]["estimate"] == b.info["estimate"]


def test_bad_tolerance_and_mixed_arguments(square):
    base = square
    for tol in (0.0, -1e-3, 1.5, float("nan")):
        with pytest.raises(InputError, match="tolerance"):
            solve(base, tol=tol)
    with pytest.raises(InputError, match="needs h="):
        solve(base)  # a base takes h= or tol=
    with pytest.raises(InputError, match="not both"):
        solve(base, h=0.1, tol=1e-2)
    with pytest.raises(InputError, match="expected a base"):
        solve(meshes.mesh(base, 0.5), tol=1e-2)  # a mesh takes no tol
    with pytest.raises(InputError, match="hopf-lax"):
        solve(base, method="lp", tol=1e-2)


def test_max_nodes_stops_with_the_estimate(lshape):
    from continuum.errors import SolverError

    with pytest.raises(SolverError, match="not reached within 5,000 nodes"):
        solve(lshape, tol=1e-4, max_nodes=5_000)


# --- the ordered solver ------------------------------------------------------------------


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_ordered_solver_reaches_the_sweeps_fixed_point(rng, norm, lshape):
    # A jittered tensor mesh (obtuse elements, so the ordered pass alone is not the fixed
    # point) and a Gmsh mesh refined red-green: the same fixed point as value-ordered sweeps.
    import skfem

    x = np.linspace(0, 1, 17)
    m = skfem.MeshTri.init_tensor(x, x)
    p = m.p.copy()
    inner = (p[0] > 0) & (p[0] < 1) & (p[1] > 0) & (p[1] < 1)
    p[:, inner] += rng.uniform(-0.015, 0.015, size=(2, int(inner.sum())))
    g = meshes.mesh(lshape, 0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g = g.refined(np.arange(0, g.t.shape[1], 3))
    for mesh in (skfem.MeshTri(p, m.t), g):
        ref = solve(mesh, norm, method="hopf-lax")
        u, info = hopf_lax_ordered(mesh.p, mesh.t, ref.p1.boundary, norm)
        # Both stop when no node drops by more than 1e-13: the fixed point to that tolerance.
        np.testing.assert_allclose(u, ref.h, rtol=0, atol=1e-12)
    assert info["corrections"] > 0  # the obtuse elements did need the corrections


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_ordered_pass_is_an_upper_bound(norm, lshape):
    # The pass alone is a supersolution: above the fixed point at every node (strictly at
    # some: red-green refinement leaves right angles, where the update is not causal).
    mesh = meshes.mesh(lshape, 0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = mesh.refined(np.arange(0, mesh.t.shape[1], 3))
    fixed = P1Mesh.from_mesh(mesh).boundary
    n = mesh.p.shape[1]
    tri = np.ascontiguousarray(mesh.t, dtype=np.int64)
    ptr, pair = K.node_pair_csr(tri, n)
    h = np.full(n, np.inf)
    K.ordered_upper(h, np.ascontiguousarray(mesh.p), ptr, pair, fixed, K.NORM_L1 if norm == "l1" else 0)
    u, _ = hopf_lax_ordered(mesh.p, mesh.t, fixed, norm)
    assert np.all(h >= u - ROUNDOFF) and (h > u + 1e-9).any()


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_corner_sources_remove_the_cone_overestimate(norm, lshape):
    # Without sources the scheme lies above k d in the reflex corner's cone (0.22 h on lshape at
    # h = 0.05, l2); with the corner as a source it can only go down, and the cone is exact.
    base = lshape
    mesh = meshes.mesh(base, 0.05)
    fixed = P1Mesh.from_mesh(mesh).boundary
    plain, _ = hopf_lax_ordered(mesh.p, mesh.t, fixed, norm)
    src, _ = hopf_lax_ordered(mesh.p, mesh.t, fixed, norm, sources=base.reflex_vertices)
    d = exact_distance(base, mesh.p.T, norm)
    assert np.all(src <= plain + ROUNDOFF)
    x, y = mesh.p
    c = np.hypot(x - 0.5, y - 0.5) if norm == "l2" else np.abs(x - 0.5) + np.abs(y - 0.5)
    cone = (x <= 0.5) & (y <= 0.5) & (c <= d + ROUNDOFF)  # the corner (0.5, 0.5) is a nearest point
    assert (plain - d)[cone].max() > 0.2 * 0.05  # measured 0.225 h (l2), 0.25 h (l1)
    # Nothing above k d is left in the cone; in l2 the cone is exact. (In l1 the corner is one
    # of several nearest points on much of it, and the crests there still pull nodes below.)
    assert (src - d)[cone].max() <= ROUNDOFF
    if norm == "l2":
        np.testing.assert_allclose(src[cone], d[cone], rtol=0, atol=ROUNDOFF)


# --- the CLI -----------------------------------------------------------------------------


def test_cli_tol_writes_estimate_true_error_nodes_seconds(tmp_path):
    out = tmp_path / "o"
    assert main(["continuum", "solve", "lshape", "--tol", "1e-2", "--k", "2", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["tol"] == 1e-2 and m["h"] is None
    # estimate and linf are both in height units (k = 2); the claim holds for them too.
    assert m["linf"] <= 2 * 1e-2 and 1 / ESTIMATE_RATIO <= m["estimate"] / m["linf"] <= ESTIMATE_RATIO
    assert m["nodes"] > 0 and m["seconds"] >= m["mesh_seconds"] > 0 and m["solver"]["levels"]
    assert m["align"] is True and m["solver"]["lines_moved"] <= JUNCTION_MERGE


def test_cli_no_align_gives_the_scheme_alone(tmp_path):
    # lshape l1: aligned, its kinks are mesh edges and the pile is exact at level 0; unaligned
    # (valleys and axis crests only) the ridge from the reflex corner cuts elements.
    runs = {}
    for flag in ([], ["--no-align"]):
        out = tmp_path / ("a" if not flag else "b")
        assert main(["continuum", "solve", "lshape", "--norm", "l1", "--tol", "1e-2", *flag, "--out", str(out)]) == 0
        runs[bool(flag)] = json.loads((out / "metrics.json").read_text())
    assert runs[False]["align"] and not runs[True]["align"]
    exact, plain = runs[False], runs[True]
    assert exact["linf"] <= exact["estimate"] <= EXACT_ESTIMATE < 1e-2 / ESTIMATE_RATIO <= plain["linf"]


def test_cli_tolerance_not_reached_is_one_line_not_a_bug(tmp_path, capsys, monkeypatch):
    from continuum import tolerance

    # The node limit of a real run is 1e6; a small one gives the same refusal in a second.
    real = tolerance.solve_to_tolerance
    monkeypatch.setattr(tolerance, "solve_to_tolerance", lambda *a, **kw: real(*a, **kw, max_nodes=5000))
    out = tmp_path / "o"
    rc = main(["continuum", "solve", "lshape", "--tol", "1e-4", "--no-align", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and "not reached within 5,000 nodes" in err[-1] and "a bug?" not in err[-1], err
    assert not out.exists()


@pytest.mark.parametrize("argv,msg", [
    (["--tol", "0"], "expected a tolerance"),
    (["--tol", "abc"], "expected a tolerance"),
    (["--tol", "1e-2", "--h", "0.1"], "not allowed with"),
    (["--tol", "1e-2", "--method", "lp"], "takes no --method"),
    (["--tol", "1e-2", "--adapt", "2"], "takes no --method"),
    ([], "one of the arguments --h --tol is required"),
    (["--h", "0.1", "--no-align"], "applies to --tol only"),
])
def test_cli_tol_bad_input_exit_2_one_line(tmp_path, capsys, argv, msg):
    out = tmp_path / "o"
    try:
        rc = main(["continuum", "solve", "lshape", *argv, "--out", str(out)])
    except SystemExit as exc:
        rc = exc.code
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and msg in err[0], err
    assert not out.exists()


# --- where the plain Hopf-Lax solution lies relative to k d -------------------------------

#: Measured max (HL - d) / h, l2, plain scheme: lshape 0.225 (h = 0.05), 0.31 (h = 0.02); frame
#: 0.24, vicsek:2 0.21 (h = 0.02). Bound: the largest x 1.2.
HL_ABOVE_OVER_H = 0.37


@pytest.mark.parametrize("name,h", [("lshape", 0.05), ("lshape", 0.02), ("frame", 0.025), ("vicsek:2", 0.02)])
def test_hopf_lax_lies_above_kd_only_in_reflex_corner_cones(name, h):
    # The docs once said the Hopf-Lax pile lies below k d. It does not: in the cone of a reflex
    # corner c (where c is a nearest boundary point, d = |x - c|) the chord above the convex cone
    # is carried along the rays, and the pile lies above k d there. More than 2h away from
    # every such cone it lies below k d to round-off (l2).
    base = base_of(name)
    mesh = meshes.mesh(base, h)
    sol = solve(mesh, "l2")
    d = exact_distance(base, mesh.p.T, "l2")
    e = sol.h - d
    rv = np.asarray(base.reflex_vertices, dtype=float)
    dc = np.hypot(mesh.p[0][:, None] - rv[:, 0], mesh.p[1][:, None] - rv[:, 1]).min(axis=1)
    in_cone = dc <= d + ROUNDOFF
    assert e.max() > 0.1 * h and in_cone[np.argmax(e)]
    assert e.max() <= HL_ABOVE_OVER_H * h
    far = dc > d + 2 * h
    assert far.sum() > 0.3 * far.size and e[far].max() <= ROUNDOFF


def test_previous_level_is_no_upper_bound_for_the_next(square):
    # Why each level starts from the ordered pass and not from the last level: interpolated onto
    # the refined mesh, the coarse pile lies below the fine one across the ridges (the chord
    # under a concave kink; measured 3.9e-3 on square at h = 0.0125), and the monotone
    # iteration, which only descends, could not climb back.
    from continuum import bisection

    m = meshes.mesh(square, 0.05)
    p, t = bisection.start(m.p, m.t)
    for _ in range(2):
        p, t = bisection.refine_marked(p, t, np.arange(t.shape[1]))
    b = bisection.boundary(p, t)
    u, _ = hopf_lax_ordered(p, t, b["boundary_nodes"], "l2")
    pf, tf, fixed_f = bisection.uniform(p, t, b)
    uf, _ = hopf_lax_ordered(pf, tf, fixed_f, "l2")
    interp = np.concatenate([u, u[b["edges"]].mean(axis=0)])
    assert (uf - interp).max() > 1e-3


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_estimate_kernel_matches_its_naive_twin(norm, lshape):
    # A partially refined Gmsh mesh (green and blue elements too), the two solutions of the
    # loop, and a perturbed pair (slopes below and above 1, so both sides of every deficit).
    import naive
    from continuum import _estimate_kernels as E
    from continuum import bisection

    m = meshes.mesh(lshape, 0.1)
    p, t = bisection.start(m.p, m.t)
    p, t = bisection.refine_marked(p, t, np.arange(0, t.shape[1], 4))
    b = bisection.boundary(p, t)
    pf, tf, fixed_f = bisection.uniform(p, t, b)
    u, _ = hopf_lax_ordered(p, t, b["boundary_nodes"], norm)
    uf, _ = hopf_lax_ordered(pf, tf, fixed_f, norm)
    rng = np.random.default_rng(3)
    code = K.NORM_L1 if norm == "l1" else K.NORM_L2
    for a, c in ((u, uf), (u * rng.uniform(0.5, 1.5, u.size), uf * rng.uniform(0.5, 1.5, uf.size))):
        got = E.two_level_estimate(p, pf, t, b["edges"], b["t2e"], a, c, code)
        want = naive.two_level_estimate(p, t, b["edges"], a, c, norm)
        for g, w in zip(got, want):
            np.testing.assert_allclose(g, w, rtol=0, atol=ROUNDOFF)
        assert (want[1] > 0).any() and (want[2] > 0).any() and (want[0] > 0).any()


@pytest.mark.parametrize("norm", ["l2", "l1"])
@pytest.mark.parametrize("spec", ["vicsek:2", "lshape", "koch:2", "slit"])
def test_nearest_source_kernel_matches_brute_force(norm, spec, rng):
    # Points inside and far outside the sources' box (the search must stop with the grid:
    # the slit's two corners 1e-6 apart make cells of 1e-6, a million cells from the points),
    # and exactly on sources; one source (lshape) has a zero-size grid.
    import naive

    src = np.ascontiguousarray(np.asarray(base_of(spec).reflex_vertices, dtype=float).reshape(-1, 2))
    pts = np.concatenate([rng.uniform(-1.0, 2.0, (2, 400)), src.T], axis=1)
    got = K.nearest_distance(np.ascontiguousarray(pts), src, K.NORM_L1 if norm == "l1" else K.NORM_L2)
    np.testing.assert_allclose(got, naive.nearest_distance(pts, src, norm), rtol=0, atol=ROUNDOFF)
    assert np.all(got[-len(src):] == 0.0)
