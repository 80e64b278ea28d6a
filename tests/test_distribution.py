"""Guard: the installed import packages are this distribution's, not same-named ones from PyPI."""

import importlib
import importlib.metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("compare", "continuum", "lattice", "meshes")


def test_distribution_is_installed():
    dist = importlib.metadata.distribution("fractal-sandpiles")
    assert dist.metadata["Name"] == "fractal-sandpiles"
    assert dist.entry_points.select(group="console_scripts", name="sandpile")


@pytest.mark.parametrize("name", PACKAGES)
def test_package_comes_from_this_distribution(name):
    owners = importlib.metadata.packages_distributions().get(name, [])
    assert set(owners) == {"fractal-sandpiles"}, f"{name} is provided by {owners}"
    module = importlib.import_module(name)
    assert Path(module.__file__).resolve().is_relative_to(ROOT), module.__file__


@pytest.mark.parametrize("name", PACKAGES)
def test_init_exports_are_sorted(name):
    module = importlib.import_module(name)
    assert list(module.__all__) == sorted(module.__all__)
    assert module.__doc__ and "\n" not in module.__doc__.strip()
