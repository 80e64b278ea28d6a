"""Shared fixtures: a seeded generator, strict floating point, the slow marker."""

import numpy as np
import pytest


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
