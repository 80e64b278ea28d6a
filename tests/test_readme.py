"""Docs that run: every ```python block of the README executes as written."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_has_examples():
    assert len(BLOCKS) >= 4


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_readme_example_runs(code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples may write out/...; keep them out of the repo
    monkeypatch.setenv("MPLBACKEND", "Agg")
    # run as a script would be: blocks that start worker processes guard on __main__
    exec(compile(code, str(README), "exec"), {"__name__": "__main__"})
