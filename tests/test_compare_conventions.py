"""The lattice <-> continuum mapping and the half-site offset between sinks and the polygon."""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import continuum
import lattice
import meshes
from compare import conventions as cv
import naive
from tolerances import ROUNDOFF


def test_site_centres_and_units():
    c = cv.site_centres(4)
    assert c.shape == (4, 4, 2)
    assert_allclose(c[1, 2], [1.5 / 4, 2.5 / 4], rtol=0, atol=ROUNDOFF)
    assert cv.spacing(8) == cv.grain_height(8) == 0.125
    assert_allclose(cv.to_continuum(cv.to_grains(0.3, 10), 10), 0.3, rtol=ROUNDOFF)


@pytest.mark.parametrize("spec,L", [("square", 12), ("lshape", 16), ("vicsek:2", 27), ("rect:2:1", 20)])
@pytest.mark.parametrize("z_c", [1, 3])
def test_full_pile_is_the_offset_polygons_l1_distance(spec, L, z_c):
    base = meshes.parse_base(spec)
    assert cv.is_lattice_aligned(base, L)
    mask = lattice.rasterise(base, L)
    h = lattice.full_pile(mask, z_c)
    c = cv.site_centres(L)
    grown = continuum.exact_distance(cv.offset_base(base, L), c[mask], "l1")
    # Exact up to round-off: L*d is a half-integer sum of O(L) terms of size 1/L.
    assert_allclose(h[mask], z_c * L * grown, rtol=0, atol=L * ROUNDOFF)
    # Next to an edge the offset is half a site; in a reflex wedge (nearest sink diagonal) one site.
    off = h[mask] / z_c - L * continuum.exact_distance(base, c[mask], "l1")
    values = np.unique(np.round(off, 9))
    assert set(values) <= {0.5, 1.0}
    assert (1.0 in values) == (len(base.reflex_vertices) > 0)


def test_offset_against_naive_twins(lshape):
    # Same statement, with the slow twins only (exact raster, Dijkstra distance, loop over segments).
    L = 8
    mask = naive.rasterise(lshape, L)
    assert_array_equal(mask, lattice.rasterise(lshape, L))
    n = naive.full_pile(mask, 1)
    d = naive.exact_distance(cv.offset_base(lshape, L), cv.site_centres(L)[mask], "l1")
    assert_allclose(n[mask], L * d, rtol=0, atol=L * ROUNDOFF)


def test_oblique_base_pile_never_below_the_l1_surface(disk):
    # A path of sites to a sink centre (outside) crosses the boundary, so n >= L d_1: no offset
    # can be negative, whatever the orientation of the edges.
    base = disk
    L = 48
    assert not cv.is_lattice_aligned(base, L)
    mask = lattice.rasterise(base, L)
    n = lattice.full_pile(mask, 1)[mask]
    d = continuum.exact_distance(base, cv.site_centres(L)[mask], "l1")
    assert (n - L * d).min() >= -L * ROUNDOFF
