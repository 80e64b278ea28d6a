"""The finite-element routes: kernels against their naive twins, feasibility, exact cases, orders."""

import numpy as np
import pytest
import skfem
from numpy.testing import assert_allclose

import naive
from continuum import _fem_kernels as K
from continuum import _p1_kernels, _queue_kernels
from continuum.errors import SolverError
from continuum.p1 import P1Mesh
from continuum.solve import solve
from meshes.errors import InputError

NORMS = ("l1", "l2")


def square_tensor(n):
    """Unit square, n x n cells each cut by the same diagonal (ridges cross elements)."""
    x = np.linspace(0, 1, n + 1)
    return skfem.MeshTri.init_tensor(x, x)


def square_distance(p, norm):
    # On the square the nearest side is the same in both norms.
    return np.minimum(np.minimum(p[0], 1 - p[0]), np.minimum(p[1], 1 - p[1]))


@pytest.mark.parametrize("norm", NORMS)
def test_edge_min_matches_naive_minimisation(rng, norm):
    code = K.NORM_L1 if norm == "l1" else K.NORM_L2
    for _ in range(300):
        hj, hl = rng.uniform(0, 1, 2)
        v, e = rng.normal(size=2), rng.normal(size=2)
        if rng.random() < 0.2:
            e[rng.integers(2)] = 0.0  # axis-parallel edges: the l1 breakpoints degenerate
        got = K.edge_min(hj, hl, v[0], v[1], e[0], e[1], code)
        # Golden section to a 1e-21 bracket on a function of slope <= |e| + 2: only round-off differs.
        assert_allclose(got, naive.edge_min(hj, hl, v, e, norm), rtol=0, atol=1e-13)


@pytest.mark.parametrize("norm", NORMS)
def test_hopf_lax_sweeps_match_naive_jacobi(rng, norm):
    m = skfem.MeshTri.init_circle(2)
    p = m.p.copy()
    inner = ~np.isin(np.arange(p.shape[1]), m.boundary_nodes())
    p[:, inner] += rng.uniform(-0.05, 0.05, (2, inner.sum()))
    m = skfem.MeshTri(p, m.t)
    p1 = P1Mesh.from_mesh(m)
    sol = solve(m, norm, method="hopf-lax")
    ref = naive.hopf_lax(m.p, m.t, p1.boundary, norm)
    # Same fixed point, reached in different orders: round-off of O(1) values only.
    assert_allclose(sol.h, ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["hopf-lax", "lp"])
@pytest.mark.parametrize("norm", NORMS)
def test_exact_on_square_with_aligned_diagonals(method, norm):
    # init_sqsymmetric's diagonals contain the ridges: k*d is P1 on it, and both schemes
    # reproduce it (up to the cone solver's 1e-8 tolerance for lp/l2).
    m = skfem.MeshTri.init_sqsymmetric().refined(3)
    sol = solve(m, norm, k=0.7, method=method)
    assert_allclose(sol.h, 0.7 * square_distance(m.p, norm), rtol=0, atol=1e-7)


@pytest.mark.parametrize("norm", NORMS)
def test_maximal_pile_is_feasible_and_below_hopf_lax(rng, norm):
    m = skfem.MeshTri.init_tensor(np.linspace(0, 1, 13), np.linspace(0, 1, 9))
    p = m.p.copy()
    inner = ~np.isin(np.arange(p.shape[1]), m.boundary_nodes())
    p[:, inner] += rng.uniform(-0.02, 0.02, (2, inner.sum()))
    m = skfem.MeshTri(p, m.t)
    lp = solve(m, norm, k=2.0, method="lp")
    hl = solve(m, norm, k=2.0, method="hopf-lax")
    # Interior-point tolerance 1e-8 (relative to the O(1) objective) bounds the violation.
    assert lp.slope().max() <= 2.0 * (1 + 1e-6)
    # Comparison principle: the maximal pile is a subsolution of the Hopf-Lax scheme.
    assert np.all(lp.h <= hl.h + 1e-6)
    # Every admissible pile lies below k * d (d in the dual metric of the slope bound).
    d = square_distance(m.p, norm)  # the nodes stay inside the square (moved < 0.02, spacing 1/12)
    assert np.all(lp.h <= 2.0 * d + 1e-6)


def _order(hs, errs):
    return np.polyfit(np.log(hs), np.log(errs), 1)[0]


@pytest.mark.parametrize("method", ["hopf-lax", "viscosity"])
def test_first_order_on_square_l2(method):
    hs, errs = [], []
    for n in (8, 16, 32, 64):
        m = square_tensor(n)
        sol = solve(m, "l2", method=method)
        errs.append(np.abs(sol.h - square_distance(m.p, "l2")).max())
        hs.append(1.0 / n)
    # Ridges cut through elements: the nodal error is O(h), nothing better (the kink).
    assert abs(_order(hs, errs) - 1.0) < 0.1


def test_k_scales_every_route():
    m = square_tensor(8)
    for method in ("hopf-lax", "lp", "viscosity"):
        a, b = solve(m, "l2", 1.0, method), solve(m, "l2", 1e3, method)
        assert_allclose(b.h, 1e3 * a.h, rtol=1e-14, atol=0)


def test_non_convergence_is_an_error():
    with pytest.raises(SolverError, match="did not converge"):
        solve(square_tensor(32), "l2", method="hopf-lax", max_sweeps=1)
    with pytest.raises(SolverError, match="Newton did not converge"):
        solve(square_tensor(16), "l2", method="viscosity", max_newton=1)


@pytest.mark.parametrize("kwargs, match", [
    ({"norm": "linf"}, "norm"), ({"method": "fmm"}, "method"), ({"k": 0.0}, "slope k"),
    ({"k": float("nan")}, "slope k")])
def test_bad_input(kwargs, match):
    with pytest.raises(InputError, match=match):
        solve(square_tensor(2), **{"norm": "l2", **kwargs})


def test_degenerate_element_is_named():
    p = np.array([[0, 1, 0, 0.5], [0, 0, 1, 0.5]], dtype=float)
    t = np.array([[0, 1, 3], [1, 2, 3], [0, 1, 2]]).T
    with pytest.raises(InputError, match="degenerate element 1"):
        P1Mesh.from_mesh(skfem.MeshTri(p, t))


def test_heat_method_is_euclidean_only_and_converges_slowly():
    with pytest.raises(InputError, match="Euclidean"):
        solve(square_tensor(4), "l1", method="heat")
    errs = []
    for n in (16, 32, 64):
        m = square_tensor(n)
        errs.append(np.abs(solve(m, "l2", method="heat").h - square_distance(m.p, "l2")).max())
    # t = h^2: the error falls, slower than first order (measured slope 0.5-0.7 in h), and
    # stays above the Hopf-Lax error on the same mesh.
    order = _order([1 / 16, 1 / 32, 1 / 64], errs)
    assert 0.3 < order < 1.0, errs
    assert errs[-1] > np.abs(solve(square_tensor(64), "l2").h - square_distance(square_tensor(64).p, "l2")).max()


def lattice_mesh(base, sub=1):
    """Integer-grid cells inside an integer base, each (subdivided ``sub`` times) cut by both diagonals."""
    n = base.integer.denominator * sub
    c = (np.arange(n) + 0.5) / n
    x, y = np.meshgrid(c, c, indexing="ij")
    inside = base.contains(np.stack([x, y], axis=-1))
    i, j = np.nonzero(inside)
    corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
    key = {}
    pts = []

    def node(a, b):
        out = np.empty(len(a), dtype=np.int64)
        for q, (u, v) in enumerate(zip(a, b)):
            out[q] = key.setdefault((u, v), len(key))
        return out

    cc = [node(2 * a, 2 * b) for a, b in corners]
    ctr = node(2 * i + 1, 2 * j + 1)
    tris = np.concatenate([np.stack([cc[r], cc[(r + 1) % 4], ctr]) for r in range(4)], axis=1)
    pts = np.array(list(key.keys()), dtype=float).T / (2 * n)
    return skfem.MeshTri(pts, tris)


@pytest.mark.parametrize("spec", ["square", "vicsek:2"])
def test_l1_pile_is_exact_on_a_lattice_aligned_mesh(spec):
    # On these bases every ridge of the l1 pile is a diagonal of the integer grid and every
    # valley a grid line, so the pile is P1 on the grid's cells cut by both diagonals and the
    # schemes reproduce it: the slow L-infinity convergence of l1 on Gmsh meshes comes from
    # valleys cutting elements, not from the schemes. (Not so on lshape: the ridge between
    # the reflex corner's region and a side has slope 1/2 there.)
    import meshes
    from continuum.fem_error import fem_errors

    base = meshes.parse_base(spec)
    m = lattice_mesh(base, sub=2)
    for method in ("hopf-lax", "lp"):
        err = fem_errors(solve(m, "l1", method=method), base)
        # Round-off (hopf-lax) or the LP solver's 1e-9 feasibility tolerance (lp).
        assert err["linf"] < 1e-8, (method, err)


def test_node_pair_csr_matches_naive(rng):
    m = skfem.MeshTri.init_circle(2)
    tri = np.ascontiguousarray(m.t[:, rng.permutation(m.t.shape[1])], dtype=np.int64)
    ptr, pair = K.node_pair_csr(tri, m.p.shape[1])
    ref = naive.node_pairs(tri, m.p.shape[1])
    assert [list(map(tuple, pair[ptr[i]:ptr[i + 1]])) for i in range(m.p.shape[1])] == ref


def test_sorted_finite_matches_naive(rng):
    # Smooth values, many exact ties (zeros, a repeated level), a crowded bucket, infinities.
    for h in (rng.uniform(0, 1, 500), np.zeros(7), np.full(4, np.inf), np.array([], dtype=float)):
        h = h.copy()
        if h.size == 500:
            h[rng.integers(0, 500, 60)] = 0.0
            h[rng.integers(0, 500, 60)] = 0.25
            h[rng.integers(0, 500, 30)] = np.inf
            h[:100] = 0.5 + 1e-9 * rng.uniform(size=100)  # one bucket of 100: the merge-sort branch
        np.testing.assert_array_equal(_queue_kernels.sorted_finite(h), naive.sorted_finite(h))


def test_p1_geometry_matches_naive(rng):
    m = skfem.MeshTri.init_circle(2)
    p = m.p + rng.uniform(-0.02, 0.02, m.p.shape)
    t = np.ascontiguousarray(m.t, dtype=np.int64)
    grads, areas, bad = _p1_kernels.p1_geometry(p, t)
    ref = naive.p1_geometry(p, t)
    # The same floating-point operations in the same order: equal to the bit.
    np.testing.assert_array_equal(grads, ref[0])
    np.testing.assert_array_equal(areas, ref[1])
    assert bad == ref[2] == -1
    p[:, t[2, 5]] = 0.5 * (p[:, t[0, 5]] + p[:, t[1, 5]])  # element 5 flat
    assert _p1_kernels.p1_geometry(p, t)[2] == naive.p1_geometry(p, t)[2] == 5


def test_p1_gradients_match_naive(rng):
    m = skfem.MeshTri.init_circle(2)
    p1 = P1Mesh.from_mesh(m)
    h = rng.uniform(size=m.p.shape[1])
    # The same products summed in the same order: equal to the bit; a linear h has its own gradient.
    np.testing.assert_array_equal(p1.element_gradients(h), naive.p1_gradients(h, p1.tri, p1.grads))
    assert_allclose(p1.element_gradients(2 * m.p[0] - 3 * m.p[1]), np.tile([2.0, -3.0], (p1.n_elements, 1)), atol=1e-12)
    with pytest.raises(InputError, match="nodal values"):
        p1.element_gradients(h[:-1])
