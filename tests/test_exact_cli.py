"""``sandpile continuum exact``: files, NaN off the base, agreement with the library, bad input."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from compare.cli import main
from continuum.exact_distance import exact_distance
from continuum.exact_ridges import exact_ridges


def _main(argv):
    return main(argv)


@pytest.mark.parametrize("norm", ["l2", "l1"])
def test_exact_command_writes_fields_and_ridges(tmp_path, norm, lshape):
    out = tmp_path / "lshape"
    assert _main(["continuum", "exact", "lshape", "--norm", norm, "--grid", "40", "--out", str(out)]) == 0
    f = np.load(out / "fields.npz")
    x, y, d = f["x"], f["y"], f["distance"]
    assert_allclose(x, (np.arange(40) + 0.5) / 40, rtol=0, atol=0)
    assert d.shape == (40, 40)
    base = lshape
    X, Y = np.meshgrid(x, y, indexing="ij")
    inside = base.contains(np.stack([X, Y], -1))
    assert np.isnan(d[~inside]).all() and not np.isnan(d[inside]).any()
    assert_allclose(d[inside], exact_distance(base, np.stack([X, Y], -1)[inside], norm), rtol=0, atol=0)
    doc = json.loads((out / "ridges.geojson").read_text())
    assert doc["properties"]["norm"] == norm
    n_ridges = len(exact_ridges(base, norm))
    assert sum(f["properties"]["kind"] == "ridge" for f in doc["features"]) == n_ridges
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ridges"] == n_ridges and summary["valleys"] == len(base.reflex_vertices)


def test_exact_command_bad_input(tmp_path, capsys):
    assert _main(["continuum", "exact", "nonsense:3", "--out", str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()
    with pytest.raises(SystemExit) as e:
        _main(["continuum", "exact", "square", "--grid", "0", "--out", str(tmp_path / "y")])
    assert e.value.code == 2
