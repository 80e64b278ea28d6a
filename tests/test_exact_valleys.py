"""Valleys (reflex corners and their wedges) and the GeoJSON export of the ridge network."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import naive
from continuum.exact_distance import exact_distance
from continuum.exact_ridges import exact_ridges
from continuum.geojson import network_nodes, ridges_to_geojson, write_geojson
from continuum.valleys import valleys
from meshes import InputError
from tolerances import ROUNDOFF


def test_lshape_valley_is_the_reflex_corner_with_a_quadrant_wedge():
    for norm in ("l2", "l1"):
        (v,) = valleys(naive.lshape(), norm)
        assert_allclose(v.point, [0.5, 0.5], atol=0)
        assert v.vertex == 3
        assert_allclose(v.opening, np.pi / 2, rtol=ROUNDOFF)
        assert_allclose(v.bisector, [-np.sqrt(0.5), -np.sqrt(0.5)], rtol=ROUNDOFF)
        assert_allclose(v.wedge, [[-1, 0], [0, -1]], atol=ROUNDOFF)


def test_convex_bases_have_no_valleys_and_holes_do():
    assert valleys(naive.square()) == []
    assert valleys(naive.regular_polygon(9)) == []
    # Every corner of a hole is reflex for the base around it.
    vs = valleys(naive.square_with_hole())
    assert sorted(v.vertex for v in vs) == [4, 5, 6, 7]
    assert_allclose([v.opening for v in vs], np.pi / 2, rtol=ROUNDOFF)


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_wedge_is_where_the_corner_is_nearest(rng, norm):
    # Inside the l2 wedge the distance is the distance to the corner (a cone), so h falls
    # into the valley from every direction of the wedge; just outside, a side is nearer.
    base = naive.minkowski(2)
    ord_ = {"l2": 2, "l1": 1}[norm]
    for v in valleys(base, norm)[::7]:
        ang = np.arctan2(*v.wedge[0][::-1]) + rng.uniform(0.05, 0.95, 20) * v.opening
        r = rng.uniform(1e-3, 5e-3, 20)  # within the shortest side's length of the corner
        p = v.point + r[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
        assert_allclose(exact_distance(base, p, norm), np.linalg.norm(p - v.point, ord=ord_, axis=1),
                        rtol=0, atol=ROUNDOFF)


def test_minkowski_valleys_count_matches_turns():
    base = naive.minkowski(2)
    assert len(valleys(base)) == len(base.reflex_vertices)
    with pytest.raises(InputError, match="norm"):
        valleys(base, "linf")


def test_geojson_round_trip(tmp_path):
    base = naive.lshape()
    ridges = exact_ridges(base)
    junctions, endpoints = network_nodes(ridges)
    # L-shape (l2): junctions at the two arm centres and on the diagonal; ends at the 5
    # convex corners.
    assert len(junctions) == 3 and len(endpoints) == 5
    write_geojson(tmp_path / "r.geojson", ridges, k=2.0, valleys=valleys(base), properties={"base": "lshape"})
    doc = json.loads((tmp_path / "r.geojson").read_text())
    assert doc == json.loads(json.dumps(ridges_to_geojson(ridges, 2.0, valleys(base), {"base": "lshape"})))
    kinds = [f["properties"]["kind"] for f in doc["features"]]
    assert kinds.count("ridge") == len(ridges) and kinds.count("valley") == 1
    for f, r in zip(doc["features"], ridges):
        assert_allclose(f["geometry"]["coordinates"], r.points, rtol=0, atol=0)
        assert_allclose(f["properties"]["heights"], 2.0 * r.distance, rtol=0, atol=0)
        assert [tuple(x) for x in f["properties"]["features"]] == [tuple(x) for x in r.features]


def test_network_nodes_of_a_float_polygon():
    # disk:64 is a float base (rounded to the 2**-28 grid for Boost): one ridge end per
    # corner, however the centre's 64-fold vertex was split by the rounding.
    import meshes

    base = meshes.parse_base("disk:64")
    junctions, endpoints = network_nodes(exact_ridges(base, "l2"))
    assert len(endpoints) == 64
    assert np.abs(exact_distance(base, endpoints, "l2")).max() < 2.0**-28
    assert len(junctions) >= 1
