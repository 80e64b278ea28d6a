"""continuum.polylines: the one sampler, strong-parts filter and Hausdorff distance of ridge networks."""

import numpy as np
import pytest
import shapely
from numpy.testing import assert_allclose

from continuum.exact_ridges import Feature, Ridge
from continuum.polylines import hausdorff, polyline_points, sample_polylines, strong_parts
from meshes.errors import InputError
from tolerances import ROUNDOFF


def _random_polyline(rng, n):
    return np.cumsum(rng.normal(size=(n, 2)), axis=0)


def test_samples_cover_every_point_within_half_a_step(rng):
    lines = [_random_polyline(rng, 7), _random_polyline(rng, 3), np.array([[0.0, 0.0]])]
    step = 0.13
    pts, w = sample_polylines(lines, step)
    assert_allclose(w.sum(), sum(shapely.LineString(p).length for p in lines[:2]) + step, rtol=ROUNDOFF)
    # Every point of the polylines (densely sampled by shapely) is within step / 2 of a sample,
    # and every sample lies on a polyline.
    dense = np.concatenate([shapely.get_coordinates(shapely.segmentize(shapely.LineString(p), step / 50))
                            for p in lines[:2]])
    gap = np.min(np.hypot(*(dense[:, None, :] - pts[None, :, :]).transpose(2, 0, 1)), axis=1)
    assert gap.max() <= step / 2 + ROUNDOFF
    on = shapely.distance(shapely.points(pts), shapely.MultiLineString(lines[:2]))
    assert on[:-1].max() <= ROUNDOFF  # the last sample is the point ridge


def test_hausdorff_within_half_a_step_of_shapely(rng):
    step = 0.05
    for _ in range(5):
        a, b = [_random_polyline(rng, 5)], [_random_polyline(rng, 4), _random_polyline(rng, 3)]
        # Independent reference: GEOS's discrete Hausdorff on a fine densification.
        want = shapely.hausdorff_distance(shapely.MultiLineString(a), shapely.MultiLineString(b), densify=0.001)
        assert abs(hausdorff(a, b, step) - want) <= step / 2 + 0.001
    assert hausdorff([], a, step) == np.inf


def test_strong_parts_cut_runs_and_the_threshold_rule():
    pts = np.column_stack([np.arange(6.0), np.zeros(6)])
    ang = np.array([0.1, np.pi / 4, np.pi / 4, 0.1, np.pi / 2, 0.0])
    r = Ridge(pts, (Feature("segment", 0), Feature("segment", 1)), np.zeros(6), ang, "l1")
    incl = strong_parts([r], np.pi / 4)
    assert [p[:, 0].tolist() for p in incl] == [[1.0, 2.0], [4.0]]
    excl = strong_parts([r], np.pi / 4, inclusive=False)
    assert [p[:, 0].tolist() for p in excl] == [[4.0]]
    plain = strong_parts([pts], 10.0)  # no angles: kept whole
    assert len(plain) == 1 and np.array_equal(plain[0], pts)


def test_bad_polylines():
    with pytest.raises(InputError, match="shape"):
        polyline_points(np.zeros((3, 3)))
    with pytest.raises(InputError, match="positive"):
        sample_polylines([np.zeros((2, 2))], 0.0)
    assert_allclose(polyline_points({"points": [[0, 1], [2, 3]]}), [[0, 1], [2, 3]])
