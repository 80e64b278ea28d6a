"""Similarity and box-counting dimensions of the perimeters."""

import math

import pytest
from numpy.testing import assert_allclose

import meshes

#: The issue's agreement criterion between the measured box-counting and the similarity
#: dimension; the fit over 2^-2 .. 2 shortest edges lands within 0.01-0.03 on these bases.
BOX_DIM_TOL = 0.05


@pytest.mark.parametrize("n", [4, 8, 13])
def test_box_count_of_square_is_exact(n):
    # Offset grid: each unit side meets n + 1 cells, corners shared: 4 n cells.
    assert meshes.box_count(meshes.parse_base("square"), 1 / n) == 4 * n


@pytest.mark.parametrize("spec", ["vicsek:5", "minkowski:4", "koch:5"])
def test_box_dimension_matches_similarity_dimension(spec):
    base = meshes.parse_base(spec)
    fit = meshes.box_counting_dimension(base)
    assert fit.eps.max() == 0.25 and fit.eps.min() < 0.01  # the stated range: 1/4 .. 2 shortest edges
    assert abs(fit.dimension - base.similarity_dimension) < BOX_DIM_TOL


@pytest.mark.parametrize("spec", ["square", "disk", "convex:12:3"])
def test_box_dimension_of_smooth_bases_is_one(spec):
    fit = meshes.box_counting_dimension(spec)
    assert abs(fit.dimension - 1.0) < BOX_DIM_TOL


def test_similarity_dimensions():
    assert_allclose(meshes.parse_base("vicsek:2").similarity_dimension, math.log(5) / math.log(3), rtol=1e-15)
    assert_allclose(meshes.parse_base("minkowski:1").similarity_dimension, 1.5, rtol=1e-14)
    assert_allclose(meshes.parse_base("koch:1").similarity_dimension, math.log(4) / math.log(3), rtol=1e-14)
    assert_allclose(meshes.parse_base("koch-quadratic:1").similarity_dimension, math.log(5) / math.log(3),
                    rtol=1e-14)
    # Non-uniform ratios: 3 (1/3)^D + 2 b^D = 1 (checked by substitution, the root is unique).
    for b in (0.1, 0.2, 0.3):
        d = meshes.generator_similarity_dimension(meshes.families.koch_quadratic_generator(b))
        assert_allclose(3 * (1 / 3) ** d + 2 * b**d, 1.0, rtol=1e-13)
    assert meshes.parse_base("square").similarity_dimension is None


def test_box_dimension_bad_range():
    with pytest.raises(meshes.InputError, match="need 0 < eps_min < eps_max"):
        meshes.box_counting_dimension("square", eps_max=0.1, eps_min=0.2)
