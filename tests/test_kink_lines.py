"""The kink lines of the tolerance route's first mesh: merged junctions, shared axis lines, slivers.

``continuum.kink_lines.kink_lines`` turns the exact ridge constructions (computed on an integer
grid or by bisection, so their junctions miss each other by up to 4e-7) into segments Gmsh can
embed without zero-area slivers; what it moves is bounded by the merge radius and reported.
"""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

import meshes
import naive
from continuum.kink_lines import JUNCTION_MERGE, _cluster_1d, kink_lines
from test_tolerance import base_of


def _ends(segs):
    return np.unique(np.array(segs).reshape(-1, 2), axis=0)


def test_disk_spokes_meet_in_one_point():
    # The 64 spokes of the polygonal disk meet at its centre; on Boost's integer grid their
    # junction is a cluster of Voronoi vertices up to 4e-7 across, merged into one point.
    base = meshes.parse_base("disk:64")
    segs, moved = kink_lines(base, "l2")
    verts = np.vstack(base.rings)
    inner = [e for e in _ends(segs) if not (np.abs(verts - e).max(axis=1) == 0).any()]
    assert len(segs) == 64 and len(inner) == 1
    assert_allclose(inner[0], [0.5, 0.5], rtol=0, atol=JUNCTION_MERGE)
    assert 0 < moved <= JUNCTION_MERGE


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_vertices_stay_exact_and_distinct_in_the_slit(norm):
    # The slit is 1e-6 wide: the radius drops to a quarter of its shortest side, so its two
    # mouth corners stay two points, and an end at a vertex is the vertex exactly.
    base = base_of("slit")
    segs, _ = kink_lines(base, norm)
    verts = np.vstack(base.rings)
    near = [e for e in _ends(segs) if np.abs(verts - e).max(axis=1).min() <= JUNCTION_MERGE]
    assert all((np.abs(verts - e).max(axis=1) == 0).any() for e in near)
    poly = base.to_shapely()
    import shapely

    assert all(poly.covers(shapely.LineString(s)) for s in segs)


@pytest.mark.parametrize("name", ["minkowski:2", "vicsek:3", "dumbbell"])
def test_axis_parallel_lines_share_their_coordinate(name):
    # Valleys, crests and ridges on one line came from different constructions and differed by
    # an ulp (minkowski:2: x = 0.8461538461538461 and 0.846153846153846), which Gmsh meshed as
    # two lines with zero-area elements between them.
    segs = np.array(kink_lines(base_of(name), "l1")[0])
    for axis in (0, 1):
        fixed = segs[segs[:, 0, axis] == segs[:, 1, axis], 0, axis]
        vals = np.unique(fixed)
        assert (np.diff(vals) > JUNCTION_MERGE).all()


@pytest.mark.parametrize("norm", ["l2", "l1"])
@pytest.mark.parametrize("name", ["disk:64", "koch:2", "minkowski:2", "dumbbell", "slit", "star"])
def test_first_mesh_has_no_sliver(name, norm):
    # Unmerged, ends an ulp apart gave zero-area elements (minkowski:2 l1, disk:64 l2). Lines
    # meeting at small angles lower the smallest angle (disk:64: the spokes are 5.6 degrees
    # apart), so the bound is the degenerate threshold or a quarter of the plain mesh's angle
    # where the base itself forces less (the dumbbell's neck, the slit).
    from meshes.quality import MIN_ANGLE_WARN, mesh_quality

    base = base_of(name)
    segs, _ = kink_lines(base, norm)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = mesh_quality(meshes.mesh(base, 0.05, cache=False))["min_angle"]
        embedded = mesh_quality(meshes.mesh(base, 0.05, embed=segs or None, cache=False))["min_angle"]
    assert embedded >= min(MIN_ANGLE_WARN, 0.25 * plain)


def test_cluster_matches_its_naive_twin(rng):
    for _ in range(20):
        centres = rng.uniform(0, 1, 6)
        vals = np.concatenate([c + rng.uniform(-1, 1, rng.integers(1, 5)) * 3e-7 for c in centres])
        vals = rng.permutation(vals)
        n_given = int(rng.integers(0, len(vals)))
        # The mean of at most 20 values of size <= 1 differs between summation orders by at
        # most 20 ulps.
        assert_allclose(_cluster_1d(vals, JUNCTION_MERGE, n_given), naive.cluster_1d(vals, JUNCTION_MERGE, n_given),
                        rtol=0, atol=20 * np.finfo(float).eps)


def test_unaligned_lines_are_the_l1_valleys_and_crests_only():
    base = base_of("lshape")
    assert kink_lines(base, "l2", align=False) == ([], 0.0)
    aligned, _ = kink_lines(base, "l1")
    plain, _ = kink_lines(base, "l1", align=False)
    assert 0 < len(plain) < len(aligned)
