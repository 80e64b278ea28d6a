"""Shared fixtures: a seeded generator, strict floating point, deterministic property tests
(hypothesis profiles below), the common bases (the ``slow`` marker is declared in pyproject.toml
and deselected by default).

The bases are built once per session through the spec parser (``meshes.parse_base``), for
tests that use a base as setup; tests of base building call the builders themselves, and
tests that must not depend on the parser use the hand-built ones in ``naive.meshes``.
A ``Base`` is a frozen dataclass: sharing one across tests is safe as long as no test writes
into its arrays.
"""

import os

import numpy as np
import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (CI must not pass or fail by luck);
# HYPOTHESIS_PROFILE=explore draws new ones, for hunting bugs locally.
settings.register_profile("default", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

import meshes


@pytest.fixture(autouse=True)
def _strict_floating_point():
    # Overflow, invalid operations and division by zero are bugs here; underflow is not.
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)


@pytest.fixture
def rng():
    """A generator seeded per test, so failures reproduce."""
    return np.random.default_rng(20261212)


@pytest.fixture(scope="session")
def square():
    """``square``: the unit square."""
    return meshes.parse_base("square")


@pytest.fixture(scope="session")
def lshape():
    """``lshape``: the unit square minus its upper-right quarter."""
    return meshes.parse_base("lshape")


@pytest.fixture(scope="session")
def disk():
    """``disk``: the 128-gon (float only, no integer form)."""
    return meshes.parse_base("disk")


@pytest.fixture(scope="session")
def vicsek2():
    """``vicsek:2``."""
    return meshes.parse_base("vicsek:2")


@pytest.fixture(scope="session")
def vicsek3():
    """``vicsek:3``."""
    return meshes.parse_base("vicsek:3")


@pytest.fixture(scope="session")
def minkowski2():
    """``minkowski:2``."""
    return meshes.parse_base("minkowski:2")


@pytest.fixture(scope="session")
def koch_quadratic2():
    """``koch-quadratic:2``, pinched."""
    return meshes.parse_base("koch-quadratic:2")


@pytest.fixture(scope="session")
def koch_quadratic3():
    """``koch-quadratic:3``: the paper's base, pinched."""
    return meshes.parse_base("koch-quadratic:3")
