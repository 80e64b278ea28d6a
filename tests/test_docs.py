"""Docs that run: every ```python block of the README and of docs/*.md executes as written, and
every ``print(...)  # expected`` line prints what its comment says.

The comment lists the numbers the print shows, in order, each as precise as it is written: ``0.1714...``
matches any value starting with those digits, ``5.0e-3`` anything that rounds to it; words between
the numbers and remarks in parentheses are for the reader and are not compared. A comment that names no
number is prose.
"""

import builtins
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCKS = [(doc, code) for doc in DOCS for code in re.findall(r"```python\n(.*?)```", doc.read_text(), flags=re.S)]

NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?:\.\.\.)?")
EXPECT = re.compile(r"^(\s*)print\((.*)\)\s*#\s*(.*)$")


def _numbers(text: str) -> list[str]:
    # ignore digits glued to letters (l1, x2, vicsek:3 in prose) by requiring a non-word before
    return [m.group(0) for m in NUMBER.finditer(text) if m.start() == 0 or not (text[m.start() - 1].isalnum() or text[m.start() - 1] in "_:")]


def matches(expected: str, actual: float) -> bool:
    """``actual`` agrees with ``expected`` to the precision ``expected`` is written with."""
    if expected.endswith("..."):
        digits = expected[:-3]
        return f"{actual:.{max(len(digits.split('.')[-1]) if '.' in digits else 0, 0) + 3}f}".startswith(digits) or \
            repr(actual).startswith(digits)
    mant, _, exp = expected.lower().partition("e")
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    half_unit = 0.5 * 10.0 ** (-decimals + (int(exp) if exp else 0))
    return abs(actual - float(expected)) <= half_unit * (1 + 1e-9)


def test_matcher():
    assert matches("0.1714...", 0.17146776) and not matches("0.1714...", 0.1715)
    assert matches("5.0e-3", 0.00504) and not matches("5.0e-3", 0.0056)
    assert matches("2312", 2312) and not matches("2312", 2313)
    assert matches("-0.707", -0.70710678) and not matches("0.707", -0.70710678)
    assert _numbers("2312 nodes, linf 5.0e-3, 7 ridges") == ["2312", "5.0e-3", "7"]


def _checked(code: str) -> tuple[str, int]:
    """``code`` with each commented print replaced by a call that checks its output."""
    lines, n = [], 0
    for line in code.splitlines():
        m = EXPECT.match(line)
        if m and _numbers(re.sub(r"\([^)]*\)", "", m.group(3))):
            lines.append(f"{m.group(1)}__expect({m.group(3)!r}, {m.group(2)})")
            n += 1
        else:
            lines.append(line)
    return "\n".join(lines) + "\n", n


def _expect(comment: str, *args, **kw):
    buf = io.StringIO()
    builtins.print(*args, **kw, file=buf)
    shown = buf.getvalue()
    builtins.print(shown, end="")
    want = _numbers(re.sub(r"\([^)]*\)", "", comment))
    got = [float(v) for v in _numbers(shown)]
    assert len(want) == len(got), f"printed {shown.strip()!r}, the comment says {comment!r}"
    for w, g in zip(want, got):
        assert matches(w, g), f"printed {shown.strip()!r}, the comment says {comment!r} ({g} is not {w})"


def test_docs_have_examples():
    assert len(BLOCKS) >= 4
    assert sum(_checked(code)[1] for _, code in BLOCKS) >= 5  # printed values are checked, not just run


def test_readme_is_short():
    # the README is the entry point; the reference lives in docs/
    assert len((ROOT / "README.md").read_text()) <= 12_000


@pytest.mark.parametrize("doc,code", BLOCKS, ids=[f"{d.stem}{i}" for i, (d, _) in enumerate(BLOCKS)])
def test_doc_example_runs(doc, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples may write out/...; keep them out of the repo
    monkeypatch.setenv("MPLBACKEND", "Agg")
    # run as a script would be: blocks that start worker processes guard on __main__
    exec(compile(_checked(code)[0], str(doc), "exec"), {"__name__": "__main__", "__expect": _expect})


def _commands(parser, prefix=()):
    import argparse

    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield " ".join(prefix), [o for a in parser._actions for o in a.option_strings if o.startswith("--")
                                 and o != "--help"]
        return
    for name, sub in subs[0].choices.items():
        yield from _commands(sub, (*prefix, name))


def test_the_cli_guide_names_every_command_and_option():
    from compare.cli import build_parser

    text = (ROOT / "docs" / "cli.md").read_text()
    missing = [f"{cmd} {opt}".strip() for cmd, opts in _commands(build_parser())
               for opt in ([""] if f"`{cmd}" in text else [f"(command `{cmd}`)"]) + opts
               if opt and (opt.startswith("(") or f"`{opt}" not in text)]
    assert not missing, f"docs/cli.md does not name: {missing}"
