"""The l1 valley lines (``continuum.l1_kinks``) and meshes that have them as edges."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import meshes
from continuum.convergence import convergence_study, fitted_orders
from continuum.exact_distance import exact_distance
from continuum.l1_kinks import END_TOL, axis_crests, l1_valleys
from tolerances import FEM_ORDER_TOL, ROUNDOFF


def _notch():
    # A convex hexagon with one reflex notch whose sides are oblique, one of them at 45 degrees.
    return meshes.make_base(np.array([[0, 0], [1, 0.1], [0.9, 0.8], [0.55, 0.45], [0.3, 0.9], [0, 0.6]]),
                            name="notch")


def test_lshape_valleys_closed_form(lshape):
    # The reflex corner (1/2, 1/2); the valleys continue its sides, x = 1/2 down and y = 1/2
    # left, until the bottom (left) side is as near as the corner: t = 1/2 - t, t = 1/4.
    vs = l1_valleys(lshape)
    assert len(vs) == 2
    ends = sorted(tuple(v.points[1]) for v in vs)
    assert_allclose(ends, [(0.25, 0.5), (0.5, 0.25)], rtol=0, atol=END_TOL)
    for v in vs:
        assert (v.corner == [0.5, 0.5]).all() and v.vertex == 3
        assert_allclose(v.length, 0.25, rtol=0, atol=END_TOL)
    assert axis_crests(lshape) == []  # its axis crests are flat (y = 1/4 in the arm)


@pytest.mark.parametrize("base", [meshes.parse_base("koch:2"), _notch(), meshes.parse_base("vicsek:2")],
                         ids=["koch:2", "notch", "vicsek:2"])
def test_valleys_are_convex_kinks_while_the_corner_is_nearest(base):
    vs = l1_valleys(base)
    assert len(vs) >= len(base.reflex_vertices)  # at least one valley per reflex corner
    kinked = 0
    for v in vs:
        u, c, T = v.direction, v.corner, v.length
        # On the valley the corner is the nearest feature: d1 = t exactly (round-off) ...
        t = T * np.array([0.2, 0.5, 0.8])
        p = c + t[:, None] * u
        assert_allclose(exact_distance(base, p, "l1"), t, rtol=0, atol=ROUNDOFF)
        # ... and just past the end it is not: t - d1 has grown past round-off. The end is
        # where equality stops, within the bisection's END_TOL (rate of growth >= 0.1 here).
        past = c + (T + 100 * END_TOL) * u
        assert (T + 100 * END_TOL) - exact_distance(base, past[None], "l1")[0] > 10 * END_TOL - ROUNDOFF
        # A convex kink across the line: second difference >= 0 (d1 is piecewise affine, so
        # exactly eps * jump), at eps well inside the pieces (1e-3 T).
        n = np.array([-u[1], u[0]])
        eps = 1e-3 * T
        d = [exact_distance(base, p + s * eps * n, "l1") for s in (-1, 0, 1)]
        second = (d[0] + d[2] - 2 * d[1]) / eps
        assert (second >= -ROUNDOFF / eps).all()
        kinked += bool((second > 1e-3).all())
    # Every valley kinks except the rays along which a 45-degree side ties (the notch has one).
    assert kinked >= len(vs) - 1


def test_notch_has_the_valley_the_rounded_wedge_misses():
    # The notch's 45-degree side rounds to x in continuum.valleys; the ray straight down from
    # the corner is a valley too (the cone |x - c|_1 against the side's (1, -1) slope).
    # Down the ray c - (0, t) from c = (0.55, 0.45) the corner is at l1 distance t and the bottom
    # side y = x / 10 at (0.45 - t) - 0.055 (its l1 distance is vertical: slope 1/10 < 1); the
    # valley ends where they tie, t = (0.45 - 0.055) / 2. The other sides are farther there.
    (down,) = [v for v in l1_valleys(_notch()) if (v.direction == [0, -1]).all()]
    assert_allclose(down.length, (0.45 - 0.055) / 2, rtol=0, atol=ROUNDOFF)
    end = down.points[-1]
    assert_allclose(exact_distance(_notch(), end, "l1"), down.length, rtol=0, atol=ROUNDOFF)


def test_valley_meshes_converge_at_first_order_on_lshape(lshape):
    # Measured (5 levels, h = 0.1 ... 0.00625, hopf-lax, l1): gmsh 0.66, gmsh-valleys 0.97.
    # Order 1 within the Gmsh meshes' scatter FEM_ORDER_TOL, and the plain Gmsh mesh outside it.
    base = lshape
    kw = dict(norm="l1", methods=("hopf-lax",), levels=5, h0=0.1, ridges=False)
    plain = convergence_study(base, mesh="gmsh", **kw)
    valley = convergence_study(base, mesh="gmsh-valleys", **kw)
    o_plain, o_valley = (fitted_orders(r)["hopf-lax"]["linf"] for r in (plain, valley))
    assert o_valley >= 1 - FEM_ORDER_TOL, o_valley
    assert o_plain < 1 - FEM_ORDER_TOL, o_plain
    # First order: the finest error is half a mesh size or less (measured 0.55 h) and below
    # half the plain mesh's (measured 3.4e-3 against 8.4e-3).
    assert valley[-1]["linf"] <= 0.6 * valley[-1]["h"]
    assert valley[-1]["linf"] < 0.5 * plain[-1]["linf"]


def test_kink_meshes_converge_at_first_order_on_the_notch():
    # The oblique notch: its axis crest y = 0.6 (from the convex corner (0, 0.6), rising at the
    # full slope) is an l1 characteristic too, so the valleys alone are not enough. Measured
    # (5 levels, h = 0.1 ... 0.00625): gmsh 0.58, gmsh-valleys 0.73, gmsh-kinks 0.89.
    rows = convergence_study(_notch(), "l1", ("hopf-lax",), 5, 0.1, ridges=False, mesh="gmsh-kinks")
    assert fitted_orders(rows)["hopf-lax"]["linf"] >= 1 - FEM_ORDER_TOL
    assert rows[-1]["linf"] <= 0.7 * rows[-1]["h"]  # measured 0.66 h (gmsh: 1.9 h)
    with pytest.raises(meshes.InputError, match="mesher"):
        convergence_study(_notch(), "l1", ("hopf-lax",), 1, 0.1, mesh="gmsh-kinks", mesher=meshes.mesh)


def test_cli_convergence_gmsh_valleys(tmp_path, lshape):
    import csv

    from compare.cli import main

    out = tmp_path / "conv"
    assert main(["continuum", "convergence", "lshape", "--norm", "l1", "--method", "hopf-lax", "--levels", "1",
                 "--mesh", "gmsh-valleys", "--out", str(out)]) == 0
    assert "l1 valleys embedded" in (out / "convergence.md").read_text()
    # The CLI's row is the library's study on the same mesh (default h0 = 0.1): same nodes, same error.
    (ref,) = convergence_study(lshape, "l1", ("hopf-lax",), 1, 0.1, ridges=False, mesh="gmsh-valleys")
    with open(out / "convergence.csv") as fh:
        (row,) = csv.DictReader(fh)
    assert int(row["nodes"]) == ref["nodes"]
    # The CSV writes floats as %.6e: 7 significant digits, a relative rounding of at most 5e-7.
    assert_allclose([float(row["h"]), float(row["linf"])], [ref["h"], ref["linf"]], rtol=5e-7, atol=0)


def test_dumbbell_neck_strip_crests_are_added():
    # The exact ridge network's grid steps over the 1e-3 strip behind each mouth of the neck:
    # there the two corners' cones meet on the mid-line y = 1/2, d1 = t + w/2 at distance t
    # from the mouth, until the far side x = 0 (resp. 1) is as near: t + w/2 = a - t, the end
    # at x = a - t = (a + w/2)/2 for the left mouth x = a = 0.45 (and mirrored).
    from test_hard_cases import dumbbell

    w, a = 1e-3, 0.45
    base = dumbbell(w)
    crests = [np.sort(c, axis=0) for c in axis_crests(base) if np.all(c[:, 1] == 0.5)]
    end = (a + w / 2) / 2
    want = [np.array([[end, 0.5], [a, 0.5]]), np.array([[1 - a, 0.5], [1 - end, 0.5]])]
    assert len(crests) == 2
    for c, ref in zip(sorted(crests, key=lambda c: c[0, 0]), want):
        np.testing.assert_allclose(c, ref, rtol=0, atol=1e-9)
    # On the left crest d1 is the cone's, and lower just off it (a crest, not a flat).
    x = np.linspace(end + 1e-3, a - 1e-3, 7)
    on = exact_distance(base, np.column_stack([x, np.full_like(x, 0.5)]), "l1")
    np.testing.assert_allclose(on, a - x + w / 2, rtol=0, atol=1e-12)
    off = exact_distance(base, np.column_stack([x, np.full_like(x, 0.5 + w / 4)]), "l1")
    assert np.all(off < on - w / 8)


def test_strip_crest_dedup_test_equals_the_scalar_twin(rng):
    from continuum.l1_kinks import SNAP, _on_segments
    from naive.continuum import on_segment

    segs = rng.random((30, 2, 2))
    segs[::3, :, 0] = segs[::3, :1, 0]  # some axis-parallel, as the crests are
    s = rng.random((40, 1))
    k = rng.integers(0, len(segs), 40)
    x = segs[k, 0] + s * (segs[k, 1] - segs[k, 0])  # on a segment (to round-off) ...
    x[::2] += rng.choice([-1, 1], (20, 2)) * rng.choice([0.5, 2.0], (20, 1)) * SNAP  # ... or just off it
    x = np.vstack([x, rng.random((40, 2))])
    fast = _on_segments(x, segs)
    assert fast.any() and not fast.all()
    assert all(fast[i, j] == on_segment(x[i], segs[j], SNAP) for i in range(len(x)) for j in range(len(segs)))


def test_axis_crests_take_the_callers_valleys(vicsek2):
    vs = l1_valleys(vicsek2)
    given, own = axis_crests(vicsek2, valleys=vs), axis_crests(vicsek2)
    assert len(given) == len(own) > 0 and all(np.array_equal(a, b) for a, b in zip(given, own))
