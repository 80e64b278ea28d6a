"""The l1 FEM pile on lattice-aligned meshes (``meshes.grid_mesh``): ridges and convergence."""

import csv

import numpy as np
import pytest

import lattice
import meshes
from compare.lattice_ridges import ridge_sites
from compare import Lattice
from compare.ridges import fem_mesh_kind, fem_ridge_comparison
from continuum.convergence import convergence_study, fitted_orders
from tolerances import RIDGE_HALF_DIAGONAL, ROUNDOFF


def lattice_ridges(base, L):
    mask = lattice.rasterise(base, L)
    return ridge_sites(lattice.full_pile(mask, 2), mask)


def on_grid_edges(polys, L):
    """Every vertex a grid node (corner or cell centre, in (1/2L) Z) and every segment a grid
    line or cell diagonal (or a chain of them: axis-parallel or at 45 degrees)."""
    for p in polys:
        q = p * 2 * L
        if not np.allclose(q, np.rint(q), rtol=0, atol=ROUNDOFF * 2 * L):
            return False
        d = np.abs(np.diff(np.rint(q), axis=0))
        if not ((d[:, 0] == 0) | (d[:, 1] == 0) | (d[:, 0] == d[:, 1])).all():
            return False
    return True


@pytest.mark.parametrize("spec, L", [("square", 32), ("square", 64), ("vicsek:2", 54), ("vicsek:2", 108),
                                     ("vicsek:3", 162)])
def test_grid_fem_ridges_meet_the_lattice_ridges(spec, L):
    base = meshes.parse_base(spec)
    f = fem_ridge_comparison(Lattice(base, L), lattice_ridges(base, L))
    assert f["fem_mesh"] == "grid"
    assert on_grid_edges(f["fem_ridges"], L)
    # On these meshes the l1 pile is P1 (every kink is a grid line or diagonal at n = L, L/D
    # even), so the FEM ridges are the exact l1 ridges, and the lattice ridge sites lie within
    # half a site diagonal of those (tests/test_compare_ridges.py), plus a/16 sampling.
    # (Gmsh meshes of h = a: 3.0 / 5.6 spacings on vicsek:2 at L = 54 / 108, 3.0 on vicsek:3 at 162.)
    assert f["fem_ridge_hausdorff"] <= RIDGE_HALF_DIAGONAL, f["fem_ridge_hausdorff"]
    assert f["fem_ridge_precision"] == 1.0 and f["fem_ridge_recall"] == 1.0


@pytest.mark.parametrize("L", [32, 64, 128])
def test_grid_fem_ridges_on_lshape(L, lshape):
    # The crests between the reflex corner's wedge and the far sides have slope 1/2: they cross
    # the cells instead of running along their edges, so the FEM crest is a chain of edges of
    # the cells it crosses, within one cell of the exact one: sqrt(2)/2 + 1 (+1/16 sampling).
    base = lshape
    f = fem_ridge_comparison(Lattice(base, L), lattice_ridges(base, L))
    assert f["fem_mesh"] == "grid" and on_grid_edges(f["fem_ridges"], L)
    assert f["fem_ridge_hausdorff"] <= RIDGE_HALF_DIAGONAL + 1
    assert f["fem_ridge_precision"] >= 0.98 and f["fem_ridge_recall"] == 1.0


@pytest.mark.parametrize("L", [104, 208])
def test_grid_fem_ridges_on_minkowski_half_cells(L, minkowski2):
    # Lattice sites are within sqrt(5) + 1/16 spacings of the exact l1 ridges both ways (weak
    # knight-direction crests, tests/test_compare_ridges.py); on cells of side a/2 the FEM crests
    # are within one such cell diagonal, sqrt(2)/2 spacings, of the exact ones (where they cross
    # the cells; exact where they are cell edges). Triangle inequality: sqrt(5) + 1/16 + sqrt(2)/2.
    # Measured 2.06 at both L, and on cells of side a too (5.16, 2.97 with fem_ridges' reach=0);
    # Gmsh 6.88, 9.07 (7.1, 10.6).
    base = minkowski2
    f = fem_ridge_comparison(Lattice(base, L), lattice_ridges(base, L), grid_sub=2)
    assert f["fem_mesh"] == "grid" and f["fem_nodes"] == meshes.grid_mesh(base, 2 * L).p.shape[1]
    assert f["fem_ridge_hausdorff"] <= np.sqrt(5) + 1 / 16 + np.sqrt(2) / 2
    assert f["fem_ridge_precision"] >= 0.95 and f["fem_ridge_recall"] >= 0.95


def test_mesh_choice(vicsek2, square):
    assert fem_mesh_kind(vicsek2, 54) == "grid"
    assert fem_mesh_kind(vicsek2, 64) == "gmsh"  # not a multiple of 9
    assert fem_mesh_kind(vicsek2, 54, "l2") == "gmsh"
    assert fem_mesh_kind(meshes.parse_base("disk:32"), 64) == "gmsh"
    base = square
    f = fem_ridge_comparison(Lattice(base, 16), lattice_ridges(base, 16), mesh="gmsh")
    assert f["fem_mesh"] == "gmsh"
    with pytest.raises(meshes.InputError, match="mesh must be"):
        fem_ridge_comparison(Lattice(base, 16), lattice_ridges(base, 16), mesh="fine")
    with pytest.raises(meshes.InputError, match="grid_sub"):
        fem_ridge_comparison(Lattice(base, 16), lattice_ridges(base, 16), grid_sub=0)


def test_l1_convergence_grid_against_gmsh(lshape, vicsek2):
    # lshape, hopf-lax: on the grid the only kinks cutting cells are the slope-1/2 crests, and
    # nothing propagates from a crest, so the error is first order (measured exactly h/2, fitted
    # 1.00); on Gmsh meshes the valleys cut elements too and the fitted order drops to ~0.66.
    base = lshape
    rows = convergence_study(base, "l1", ("hopf-lax",), 4, 0.1, ridges=False, mesh="grid")
    # The claim is exact: linf = h/2 at every level (the grid is structured, no mesh noise), to
    # round-off of O(1) heights; so the fitted order is 1 to round-off too.
    for r in rows:
        assert abs(r["linf"] - r["h"] / 2) <= ROUNDOFF, r
    grid = fitted_orders(rows)
    assert abs(grid["hopf-lax"]["linf"] - 1.0) < 1e-9
    # vicsek:2: every kink on the grid from n = 2D on: round-off at every level.
    rows = convergence_study(vicsek2, "l1", ("hopf-lax",), 3, 0.1, ridges=False, mesh="grid")
    assert [r["h"] for r in rows] == [1 / 18, 1 / 36, 1 / 72]
    assert max(r["linf"] for r in rows) <= ROUNDOFF
    with pytest.raises(meshes.InputError, match="integer form"):
        convergence_study(meshes.parse_base("disk:16"), "l1", ("hopf-lax",), 1, 0.1, mesh="grid")
    with pytest.raises(meshes.InputError, match="refine"):
        convergence_study(base, "l1", ("hopf-lax",), 1, 0.1, refine=True, mesh="grid")


def test_cli_convergence_grid(tmp_path, capsys):
    from compare.cli import main

    out = tmp_path / "conv"
    assert main(["continuum", "convergence", "square", "--norm", "l1", "--method", "hopf-lax", "--levels", "2",
                 "--mesh", "grid", "--out", str(out)]) == 0
    with open(out / "convergence.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["h"]) for r in rows] == [0.1, 0.05]
    assert max(float(r["linf"]) for r in rows) <= ROUNDOFF  # the square's l1 pile is P1 on the grid
    assert "grid mesh" in (out / "convergence.md").read_text()
    assert main(["continuum", "convergence", "disk", "--mesh", "grid", "--out", str(tmp_path / "x")]) == 2
    assert "integer form" in capsys.readouterr().err.strip().splitlines()[-1]


@pytest.mark.parametrize("h", [0.025, 0.0125, 0.00625])
def test_gmsh_l1_error_sits_on_the_valleys(h, lshape):
    # Why l1 converges at ~0.6 on Gmsh meshes (README, continuum): the pile kinks convexly on
    # the axis lines x = 1/2, y = 1/2 through lshape's reflex corner (valleys, which are
    # characteristics), a P1 chord over a convex kink lies above it, and the scheme carries that
    # overestimate down the valley. So the largest error is an overestimate on a node of a
    # valley line (within one element, h, of it).
    from continuum import exact_distance, solve

    base = lshape
    m = meshes.mesh(base, h)
    e = solve(m, "l1").h - exact_distance(base, m.p.T, "l1")
    k = np.argmax(np.abs(e))
    x, y = m.p[:, k]
    assert e[k] > 0
    assert (abs(x - 0.5) <= h and y <= 0.5) or (abs(y - 0.5) <= h and x <= 0.5), (x, y)
