"""Docs that run: every ```python block of the README and of docs/*.md executes as written."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCKS = [(doc, code) for doc in DOCS for code in re.findall(r"```python\n(.*?)```", doc.read_text(), flags=re.S)]


def test_docs_have_examples():
    assert len(BLOCKS) >= 4


def test_readme_is_short():
    # the README is the entry point; the reference lives in docs/
    assert len((ROOT / "README.md").read_text()) <= 12_000


@pytest.mark.parametrize("doc,code", BLOCKS, ids=[f"{d.stem}{i}" for i, (d, _) in enumerate(BLOCKS)])
def test_doc_example_runs(doc, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples may write out/...; keep them out of the repo
    monkeypatch.setenv("MPLBACKEND", "Agg")
    # run as a script would be: blocks that start worker processes guard on __main__
    exec(compile(code, str(doc), "exec"), {"__name__": "__main__"})
