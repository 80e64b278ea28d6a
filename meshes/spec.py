"""Spec strings (``"vicsek:3"``, ``"rect:2:1"``, ``"file:base.wkt"``) naming a base everywhere."""

from __future__ import annotations

from dataclasses import dataclass

from meshes import families
from meshes.base import Base
from meshes.errors import InputError
from meshes.fileio import load_base

__all__ = ["FAMILIES", "Family", "parse_base"]


@dataclass(frozen=True)
class Family:
    """One named family: its spec syntax, a one-line description, and an example spec."""

    name: str
    syntax: str
    description: str
    example: str


FAMILIES: tuple[Family, ...] = (
    Family("convex", "convex:N:SEED", "random convex N-gon (vertices on a circle), reproducible from SEED",
           "convex:7:1"),
    Family("disk", "disk[:N]", "regular N-gon, default N = 128", "disk:64"),
    Family("file", "file:PATH", "polygon from a WKT, GeoJSON or two-column CSV file", "file:base.wkt"),
    Family("koch", "koch:L", "triangular Koch snowflake, D = ln4/ln3", "koch:3"),
    Family("koch-quadratic", "koch-quadratic:L[:BUMP]",
           "5-segment quadratic Koch island, D = ln5/ln3, middle third raised by BUMP (default 1/3, negative "
           "inward); koch-quadratic:3 is the paper's Figure 1d base (72 holes, touching at points)",
           "koch-quadratic:3"),
    Family("lshape", "lshape", "L-shaped domain, one reflex corner", "lshape"),
    Family("minkowski", "minkowski:L", "8-segment quadratic Koch island (Minkowski sausage), D = 3/2",
           "minkowski:2"),
    Family("rect", "rect:W:H", "W x H rectangle", "rect:2:1"),
    Family("square", "square", "unit square", "square"),
    Family("vicsek", "vicsek:L", "Vicsek cross, D = ln5/ln3, area (5/9)^L of its bounding square", "vicsek:3"),
)

_BY_NAME = {f.name: f for f in FAMILIES}


def _int(text: str, what: str, spec: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise InputError(f"base spec {spec!r}: {what} must be an integer, got {text!r}") from None


def _num(text: str, what: str, spec: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"base spec {spec!r}: {what} must be a number, got {text!r}") from None
    return int(v) if v.is_integer() and "." not in text and "e" not in text.lower() else v


def _nargs(parts: list[str], lo: int, hi: int, spec: str) -> None:
    n = len(parts) - 1
    if not lo <= n <= hi:
        fam = _BY_NAME[parts[0]]
        raise InputError(f"base spec {spec!r}: expected {fam.syntax}")


def parse_base(spec: str) -> Base:
    """Build the base a spec string names.

    Parameters
    ----------
    spec : str
        One of ``square``, ``rect:W:H``, ``disk[:N]``, ``lshape``, ``convex:N:SEED``,
        ``vicsek:L``, ``koch-quadratic:L[:BUMP]``, ``minkowski:L``, ``koch:L``, ``file:PATH``
        (see :data:`FAMILIES`).

    Returns
    -------
    Base
        Validated and normalised; ``base.name == spec`` for the built-in families.

    Raises
    ------
    InputError
        An unknown family or malformed parameters; :class:`GeometryError` for an invalid polygon.

    Examples
    --------
    >>> parse_base("vicsek:2").n_vertices
    44
    """
    if not isinstance(spec, str) or not spec.strip():
        raise InputError(f"base spec must be a non-empty string, got {spec!r}")
    spec = spec.strip()
    if spec.startswith("file:"):
        path = spec[len("file:"):]
        if not path:
            raise InputError(f"base spec {spec!r}: expected file:PATH")
        return load_base(path, name=spec)
    parts = spec.split(":")
    fam = parts[0]
    if fam not in _BY_NAME:
        known = ", ".join(f.syntax for f in FAMILIES)
        raise InputError(f"base spec {spec!r}: unknown family {fam!r}; known: {known}")
    if fam in ("square", "lshape"):
        _nargs(parts, 0, 0, spec)
        base = families.square() if fam == "square" else families.lshape()
    elif fam == "rect":
        _nargs(parts, 2, 2, spec)
        base = families.rect(_num(parts[1], "W", spec), _num(parts[2], "H", spec))
    elif fam == "disk":
        _nargs(parts, 0, 1, spec)
        base = families.disk(_int(parts[1], "N", spec)) if len(parts) > 1 else families.disk()
    elif fam == "convex":
        _nargs(parts, 2, 2, spec)
        base = families.convex(_int(parts[1], "N", spec), _int(parts[2], "SEED", spec))
    elif fam == "koch-quadratic":
        _nargs(parts, 1, 2, spec)
        level = _int(parts[1], "L", spec)
        base = families.koch_quadratic(level, parts[2]) if len(parts) > 2 else families.koch_quadratic(level)
    else:  # the one-level fractal families
        _nargs(parts, 1, 1, spec)
        base = getattr(families, fam)(_int(parts[1], "L", spec))
    return _renamed(base, spec)


def _renamed(base: Base, spec: str) -> Base:
    if base.name == spec:
        return base
    from dataclasses import replace

    return replace(base, name=spec)
