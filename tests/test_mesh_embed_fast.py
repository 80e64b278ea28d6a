"""The fast paths of embedded meshing against their slow twins (``tests/naive/meshes.py``): the
noding of the lines, the snapping of nodes onto them, the mesh taken from the Gmsh API rather
than read back from its ``.msh`` file, the cache's exact copy, and ridge ends near a vertex."""

import shutil

import numpy as np
import pytest
import shapely

import continuum
import meshes
from meshes import gmsh_mesh
from meshes.embed import VERTEX_SNAP, embedded_segments, snap_to_segments
from naive import meshes as naive
from tolerances import MSH_DIGITS, ROUNDOFF


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SANDPILE_CACHE", str(tmp_path / "cache"))


def _straight_l2_ridges(base):
    return [r.points for r in continuum.exact_ridges(base, "l2") if r.features[0].kind == r.features[1].kind]


def _cases():
    lshape = meshes.parse_base("lshape")
    vicsek2 = meshes.parse_base("vicsek:2")
    return {
        # crossing lines, one through a line's end, one through the reflex vertex (split there)
        "lshape": (lshape, [[[0.1, 0.2], [0.3, 0.2]], [[0.2, 0.1], [0.2, 0.3]], [[0.2, 0.3], [0.2, 0.4]],
                            [[0.25, 0.75], [0.75, 0.25]], [[0.1, 0.1], [0.4, 0.4], [0.4, 0.45]]]),
        "vicsek:2 l2": (vicsek2, _straight_l2_ridges(vicsek2)),
        "vicsek:2 l1": (vicsek2, [v.points for v in continuum.l1_valleys(vicsek2)] + continuum.axis_crests(vicsek2)),
    }


@pytest.mark.parametrize("case", ["lshape", "vicsek:2 l2", "vicsek:2 l1"])
def test_noding_equals_the_per_segment_twin(case):
    base, lines = _cases()[case]
    fast = embedded_segments(base, lines)
    assert np.array_equal(fast, naive.embedded_segments(base, lines, vertex_snap=VERTEX_SNAP))
    if case == "lshape":  # the diagonal through the reflex vertex (1/2, 1/2) is two segments
        assert ((fast == 0.5).all(axis=-1)).any(axis=-1).sum() == 2


@pytest.mark.parametrize("case", ["lshape", "vicsek:2 l2"])
def test_snapping_by_classification_equals_snapping_by_distance(case):
    base, lines = _cases()[case]
    opt = gmsh_mesh._options(base, 0.05, False, None, None, None, None, lines)
    with gmsh_mesh._LOCK:
        p, t, groups, on_curve, curve = gmsh_mesh._gmsh_build(base, opt, None)
    fast = snap_to_segments(p, on_curve, curve, opt["embed"])
    slow = naive.snap_to_segments(p, opt["embed"])
    assert len(on_curve) > 0
    # The same nodes move, to the same place up to the order of a dot product's two terms.
    assert np.array_equal((fast != p).any(axis=1), (slow != p).any(axis=1))
    assert np.abs(fast - slow).max() <= 2.0**-53


@pytest.mark.parametrize("case", ["lshape", "vicsek:2 l2"])
def test_api_mesh_equals_the_msh_file_read_back(case):
    base, lines = _cases()[case]
    m = meshes.mesh(base, 0.05, embed=lines, cache=False)
    path = gmsh_mesh.mesh_file(base, 0.05, embed=lines, cache=False)
    try:
        f = meshes.read_msh(path)
    finally:  # an uncached mesh_file's folder is the caller's
        shutil.rmtree(path.parent)
    segs = embedded_segments(base, lines)
    # What the old route did to the file's 16 digits: corners and segment nodes snapped.
    pf = naive.snap_to_segments(gmsh_mesh._snap_vertices(base, f.p.T), segs)
    assert np.array_equal(m.t, f.t) and m.boundaries.keys() == f.boundaries.keys()
    assert all(np.array_equal(m.boundaries[k], f.boundaries[k]) for k in m.boundaries)
    # Unsnapped nodes differ by the file's rounding; snapped ones by that, carried through the
    # projection (1-Lipschitz in l2: sqrt(2) in max norm), plus its roundings (a + t d: two
    # roundings of half an ulp < 2**-54 each, in either route).
    snapped = shapely.distance(shapely.multilinestrings(segs), shapely.points(pf)) <= ROUNDOFF
    err = np.abs(m.p.T - pf).max(axis=1)
    assert snapped.any() and err[~snapped].max() <= MSH_DIGITS
    assert err[snapped].max() <= np.sqrt(2) * MSH_DIGITS + 4 * 2.0**-54
    verts = np.vstack(base.rings)
    at_vertex = (m.p.T[:, None] == verts[None]).all(axis=-1).any(axis=1)
    assert at_vertex.sum() >= len(np.unique(verts, axis=0)) and np.array_equal(m.p.T[at_vertex], pf[at_vertex])
    for a, b in segs:  # axis-parallel segments: their nodes' fixed coordinate is exact both ways
        for axis in (0, 1):
            if a[axis] == b[axis]:
                on = (m.p[axis] == a[axis]) & (np.minimum(a, b)[1 - axis] <= m.p[1 - axis]) \
                    & (m.p[1 - axis] <= np.maximum(a, b)[1 - axis])
                assert on.sum() >= 2 and (pf[on, axis] == a[axis]).all()


def test_a_cached_mesh_is_the_meshed_one_bit_for_bit(lshape):
    lines = _cases()["lshape"][1]
    fresh = meshes.mesh(lshape, 0.1, embed=lines, cache=False)
    first = meshes.mesh(lshape, 0.1, embed=lines)
    path = gmsh_mesh.mesh_file(lshape, 0.1, embed=lines)
    again = meshes.mesh(lshape, 0.1, embed=lines)
    for m in (first, again):
        assert np.array_equal(m.p, fresh.p) and np.array_equal(m.t, fresh.t)
        assert m.boundaries.keys() == fresh.boundaries.keys()
        assert all(np.array_equal(m.boundaries[k], fresh.boundaries[k]) for k in m.boundaries)
    side = path.with_suffix(".npz")
    assert side.exists() and path.read_text().startswith("$MeshFormat\n4.1 ")
    side.write_bytes(b"garbage")  # a damaged exact copy: meshed again, both files rewritten
    assert np.array_equal(meshes.mesh(lshape, 0.1, embed=lines).p, fresh.p)
    assert side.read_bytes()[:2] == b"PK"


@pytest.mark.filterwarnings("ignore::meshes.gmsh_mesh.DegenerateMeshWarning")
def test_ridge_ends_near_a_vertex_are_snapped_onto_it():
    # exact_ridges works on a grid of step 2**-28: the spokes of disk:64 end up to 2**-29 off
    # their vertices (some outside the base). (The mesh is degenerate for another reason: the
    # spokes' inner ends cluster within 1e-7 of the centre.)
    base = meshes.parse_base("disk:64")
    lines = _straight_l2_ridges(base)
    verts = np.vstack(base.rings)
    ends = np.array([c[k] for c in lines for k in (0, -1)])
    gap = np.hypot(*(ends[:, None] - verts[None]).transpose(2, 0, 1)).min(axis=0)  # per vertex
    assert len(verts) == 64 and gap.max() <= VERTEX_SNAP and (gap > 1e-10).sum() > 32
    with pytest.raises(ValueError, match="leaves the base"):  # the old radius refused them
        naive.embedded_segments(base, lines)
    m = meshes.mesh(base, 0.05, embed=lines, cache=False)
    segs = embedded_segments(base, lines)
    assert np.array_equal(segs, naive.embedded_segments(base, lines, vertex_snap=VERTEX_SNAP))
    # Every vertex is one mesh node, a segment end, with no other node near it.
    d = np.hypot(*(m.p.T[:, None] - verts[None]).transpose(2, 0, 1))
    assert ((d == 0).sum(axis=0) == 1).all() and not ((d > 0) & (d < 1e-3)).any()
    assert (np.hypot(*(segs.reshape(-1, 2)[:, None] - verts[None]).transpose(2, 0, 1)) == 0).any(axis=0).all()
    # A line that really leaves the base (by 10 snap radii) is still refused.
    centre = verts.mean(axis=0)
    away = verts[0] + 10 * VERTEX_SNAP * (verts[0] - centre) / np.hypot(*(verts[0] - centre))
    with pytest.raises(meshes.GeometryError, match="embedded line 0 leaves the base"):
        meshes.mesh(base, 0.05, embed=[np.array([away, centre])], cache=False)


@pytest.mark.parametrize("spec", ["square", "vicsek:2", "koch-quadratic:2"])
def test_facets_are_skfems(spec):
    import skfem

    from meshes.msh import facets

    m = meshes.mesh(meshes.parse_base(spec), 0.05, cache=False)
    ref = skfem.MeshTri(m.p, m.t)  # builds its own, on first use
    f, t2f = facets(m.t)
    assert np.array_equal(f, ref.facets) and np.array_equal(t2f, ref.t2f)
    assert np.array_equal(m.boundaries["boundary"], ref.boundary_facets()) and np.array_equal(m.facets, ref.facets)
