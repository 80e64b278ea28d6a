"""The API takes what users have: every public function taking a base takes a Base, a spec string
or a shapely Polygon with the same result; lattice functions take 0/1 integer masks; ``solve``
takes a mesh (skfem, meshio, P1Mesh) or a base with ``h=``; anything else is an InputError."""

import meshio
import numpy as np
import pytest
import shapely
from numpy.testing import assert_allclose, assert_array_equal

import compare
import continuum
import lattice
import meshes
from continuum.adapt import adaptive_vs_uniform
from continuum.convergence import convergence_study
from meshes import InputError

# The L-shape as a user draws it: integer corners, in a 2 x 2 box, clockwise, closed.
LSHAPE_POLYGON = shapely.Polygon([(0, 0), (0, 2), (1, 2), (1, 1), (2, 1), (2, 0), (0, 0)])
PTS = np.array([[0.25, 0.25], [0.1, 0.8], [0.7, 0.3], [0.45, 0.45]])


def _inputs():
    return {"Base": meshes.parse_base("lshape"), "spec": "lshape", "Polygon": LSHAPE_POLYGON}


# function name -> (call with a base, the part of the result that must not depend on the input type)
BASE_FUNCTIONS = {
    "meshes.box_count": (lambda b: meshes.box_count(b, 1 / 8), lambda r: r),
    "meshes.box_counting_dimension": (lambda b: meshes.box_counting_dimension(b, 1 / 4, 1 / 16),
                                      lambda r: r.dimension),
    "meshes.mesh": (lambda b: meshes.mesh(b, 0.25), lambda r: _by_node(r.p, r.p)),
    "meshes.grid_mesh": (lambda b: meshes.grid_mesh(b, 4), lambda r: (r.p, r.t)),
    "lattice.rasterise": (lambda b: lattice.rasterise(b, 8), lambda r: r),
    "lattice.run": (lambda b: lattice.run(b, 2, size=8, stop="first-contact"), lambda r: r.height),
    "lattice.run_binary": (lambda b: lattice.run_binary(b, size=8, stop="grains=50"), lambda r: r.top_species),
    "continuum.exact_distance": (lambda b: continuum.exact_distance(b, PTS), lambda r: r),
    "continuum.nearest_segment": (lambda b: continuum.nearest_segment(b, PTS, "l1"), lambda r: r[0]),
    "continuum.exact_ridges": (lambda b: continuum.exact_ridges(b, "l2"),
                               lambda r: np.concatenate([x.points for x in r])),
    "continuum.valleys": (lambda b: continuum.valleys(b, "l1"), lambda r: [v.point for v in r]),
    "continuum.l1_valleys": (lambda b: continuum.l1_valleys(b), lambda r: [v.points for v in r]),
    "continuum.axis_crests": (lambda b: continuum.axis_crests(b), lambda r: r),
    "continuum.solve": (lambda b: continuum.solve(b, h=0.25), lambda r: _by_node(r.mesh.p, r.h)),
    "compare.offset_base": (lambda b: compare.offset_base(b, 8), lambda r: r.shell),
    # the comparisons take a compare.Lattice, which takes the base in any of these forms
    "compare.Lattice": (lambda b: compare.Lattice(b, 8), lambda r: (r.mask, r.full_pile(2))),
    "compare.height_comparison": (lambda b: compare.height_comparison(compare.Lattice(b, 8), 2),
                                  lambda r: r["height_linf_l1"]),
    "compare.height_convergence": (lambda b: compare.height_convergence([compare.Lattice(b, 8), compare.Lattice(b, 16)], 2),
                                   lambda r: r["linf_l1"]),
    "compare.ridge_comparison": (lambda b: compare.ridge_comparison(compare.Lattice(b, 8), 2, norms=("l1",)),
                                 lambda r: (r["ridge_mask"], r["ridge_hausdorff"], r["ridge_recall"])),
    "compare.cone_comparison": (lambda b: compare.cone_comparison(compare.Lattice(b, 8), 2), lambda r: r["cone"]),
    "compare.screening_study": (lambda b: compare.screening_study(compare.Lattice(b, 8), (1,), (1,)),
                                lambda r: r["active_fraction"]),
    "compare.steady_outflow": (lambda b: compare.steady_outflow(compare.Lattice(b, 8), 2, grains_per_site=2),
                               lambda r: (r[0], r[1].height)),
}

# Too slow to run thrice here (each is run whole elsewhere); the coercion at their top is checked
# by the refusal of a wrong type, which only as_base raises with this message.
REFUSE_ONLY = {
    "compare.compare_base": lambda b: compare.compare_base(compare.Lattice(b, 8), 2),
    "compare.segregation_study": lambda b: compare.segregation_study(compare.Lattice(b, 8)),
    "compare.outflow_comparison": lambda b: compare.outflow_comparison(compare.Lattice(b, 8), np.zeros((10, 10))),
    "continuum.convergence_study": lambda b: convergence_study(b, levels=1),
    "continuum.adaptive_vs_uniform": lambda b: adaptive_vs_uniform(b),
    "meshes.mesh_file": lambda b: meshes.mesh_file(b, 0.25),
}


def _by_node(p, values):
    """Values in the order of the sorted node coordinates: a polygon starting at another vertex
    is meshed with the same nodes, numbered otherwise."""
    return np.asarray(values).T[np.lexsort(np.round(p, 12))]


def _same(a, b):
    if isinstance(a, (tuple, list)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            _same(x, y)
    else:
        assert_allclose(np.asarray(a, float), np.asarray(b, float), rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", sorted(BASE_FUNCTIONS))
def test_every_base_function_takes_a_spec_and_a_polygon(name):
    call, part = BASE_FUNCTIONS[name]
    got = {kind: part(call(obj)) for kind, obj in _inputs().items()}
    _same(got["spec"], got["Base"])
    _same(got["Polygon"], got["Base"])


@pytest.mark.parametrize("name", sorted(BASE_FUNCTIONS) + sorted(REFUSE_ONLY))
def test_every_base_function_refuses_other_types_clearly(name):
    call = BASE_FUNCTIONS[name][0] if name in BASE_FUNCTIONS else REFUSE_ONLY[name]
    with pytest.raises(InputError, match="expected a"):
        call(12345)


def test_as_base_reads_a_path_as_a_base_file(tmp_path):
    meshes.write_base("vicsek:2", tmp_path / "v.wkt")
    b = meshes.as_base(tmp_path / "v.wkt")
    assert_allclose(b.shell, meshes.parse_base("vicsek:2").shell, rtol=0, atol=0)


def test_as_base_keeps_an_integer_polygon_exact_and_refuses_multipolygons():
    b = meshes.as_base(LSHAPE_POLYGON)
    assert b.integer is not None and b.area == 0.75
    assert meshes.as_base(b) is b
    with pytest.raises(meshes.GeometryError):  # a bow tie is not a base: make_base says why
        meshes.as_base(shapely.Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]))
    two = shapely.MultiPolygon([shapely.box(0, 0, 1, 1), shapely.box(2, 0, 3, 1)])
    with pytest.raises(InputError, match="MultiPolygon"):
        meshes.as_base(two)
    float_poly = shapely.Polygon([(0, 0), (0.5, 0), (0.5, 0.3), (0, 0.3)])
    assert meshes.as_base(float_poly).integer is None
    assert_allclose(meshes.as_base(float_poly).bounds, (0, 0, 1, 0.6), rtol=0, atol=1e-15)


@pytest.mark.parametrize("name, call", [
    ("full_pile", lambda m: lattice.full_pile(m, 2)),
    ("run", lambda m: lattice.run(m, 2, stop="first-contact").height),
    ("centre_site", lambda m: lattice.centre_site(m)),
    ("perimeter_sinks", lambda m: lattice.perimeter_sinks(m)),
    ("parse_source", lambda m: lattice.parse_source("point:0.3,0.3", m)),
    ("ridge_sites", lambda m: compare.ridge_sites(lattice.full_pile(m, 2), m, 2)),
])
def test_lattice_functions_take_integer_masks(name, call):
    m = lattice.rasterise("lshape", 8)
    _same(call(m.astype(np.int64)), call(m))
    _same(call(m.astype(np.uint8).tolist() if name == "run" else m.astype(np.uint8)), call(m))
    bad = m.astype(np.int64) * 2
    with pytest.raises(InputError, match="only 0 and 1"):
        call(bad)
    with pytest.raises(InputError, match="bool or 0/1 integer"):
        call(m.astype(float))


def test_solve_takes_meshes_of_every_kind_and_a_base_with_h():
    m = meshes.mesh(meshes.parse_base("lshape"), 0.25)
    ref = continuum.solve(m).h
    mm = meshio.Mesh(np.c_[m.p.T, np.zeros(m.p.shape[1]), ], [("vertex", np.array([[0]])), ("triangle", m.t.T)])
    assert_array_equal(continuum.solve(mm).h, ref)
    assert_array_equal(continuum.solve(continuum.P1Mesh.from_mesh(m)).h, ref)
    assert_array_equal(continuum.solve("lshape", h=0.25).h, ref)  # meshes.mesh is deterministic
    with pytest.raises(InputError, match="needs h="):
        continuum.solve("lshape")
    with pytest.raises(InputError, match="for a base"):
        continuum.solve(m, h=0.25)
    with pytest.raises(InputError, match="no triangle"):
        continuum.solve(meshio.Mesh(np.zeros((2, 3)), [("line", np.array([[0, 1]]))]))
    with pytest.raises(InputError, match="expected a triangle mesh"):
        continuum.solve(np.zeros((3, 3)))


def test_make_base_takes_a_shapely_polygon():
    # it said "vertices are not numbers" once; now the polygon's rings are the base's, holes and
    # integer form included
    holed = shapely.Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (1, 2), (2, 2), (2, 1)]])
    b = meshes.make_base(holed)
    assert b.integer is not None and len(b.holes) == 1 and b.area == (16 - 1) / 16
    assert_array_equal(b.shell, meshes.make_base(np.array([(0, 0), (4, 0), (4, 4), (0, 4)]), [
        np.array([(1, 1), (1, 2), (2, 2), (2, 1)])]).shell)
    with pytest.raises(InputError, match="carries its holes"):
        meshes.make_base(holed, [np.array([(1, 1), (1, 2), (2, 2)])])
