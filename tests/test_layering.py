"""Dependencies point one way: meshes <- lattice, continuum <- compare. Checked on the source, by AST."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: What each package may import from the project (besides itself).
ALLOWED = {
    "meshes": set(),
    "lattice": {"meshes"},
    "continuum": {"meshes"},
    "compare": {"meshes", "lattice", "continuum"},
}


def _project_imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        found |= {n.split(".")[0] for n in names} & set(ALLOWED)
    return found


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_imports_point_one_way(package):
    bad = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        extra = _project_imports(path) - ALLOWED[package] - {package}
        if extra:
            bad[str(path.relative_to(ROOT))] = sorted(extra)
    assert not bad, f"imports against the layering: {bad}"


#: Spelled in pieces so this file does not match itself.
MACHINE_PATHS = ("/" + "work/", "/" + "tmp/venv", "/" + "root/")


def test_no_machine_paths_in_the_repo():
    # The repo must not hold a path of the machine it was written on.
    offenders = []
    for path in ROOT.rglob("*"):
        if any(p in {".venv", ".git", "out", ".pytest_cache", "__pycache__"} for p in path.parts) or not path.is_file():
            continue
        if path.suffix in {".py", ".md", ".toml", ".txt", ".cfg", ".json"} or path.name == "run":
            text = path.read_text(errors="ignore")
            if any(marker in text for marker in MACHINE_PATHS):
                offenders.append(str(path.relative_to(ROOT)))
    assert not offenders, offenders
