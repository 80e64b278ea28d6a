"""Bases from files: WKT, GeoJSON, or a two-column CSV of shell vertices.

The format is chosen by the extension (``.wkt``, ``.geojson``/``.json``, ``.csv``/``.txt``)
or, for any other extension, by sniffing the text. Integer-valued coordinates keep an exact
integer form.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from meshes.base import Base
from meshes.errors import InputError
from meshes.validate import MAX_VERTICES, make_base

__all__ = ["MAX_COORDINATE", "MAX_FILE_BYTES", "load_base", "read_rings"]

#: Largest coordinate magnitude accepted: squares and products of coordinates stay finite.
MAX_COORDINATE = 1e150
#: The largest base file read: 32 MiB, over 100 bytes per vertex at MAX_VERTICES.
MAX_FILE_BYTES = 32 * 2**20


def _rings_of(geom, where: str):
    if geom.geom_type == "MultiPolygon" and len(geom.geoms) == 1:
        geom = geom.geoms[0]
    if geom.geom_type != "Polygon":
        raise InputError(f"{where}: expected one Polygon, got a {geom.geom_type}")
    if geom.is_empty:
        raise InputError(f"{where}: the polygon is empty")
    shell = np.asarray(geom.exterior.coords)[:, :2]
    holes = [np.asarray(r.coords)[:, :2] for r in geom.interiors]
    return shell, holes


def _number(s: str) -> float | None:
    try:
        return float(s)
    except ValueError:
        return None


def _read_csv(text: str, where: str):
    """Rows ``x, y`` (commas, semicolons or blanks); ``#`` starts a comment.

    Only a first row in which no field is a number is a header (``x,y``); a row that is partly
    numeric (``0,0x``) or any later non-numeric row is an error naming its line, never skipped.
    """
    rows = []
    first = True
    for k, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.replace(",", " ").replace(";", " ").split()
        values = [_number(p) for p in parts]
        if first and all(v is None for v in values):
            first = False
            continue  # the header row
        first = False
        if len(parts) != 2:
            raise InputError(f"{where}, line {k}: expected two columns x, y, got {len(parts)}")
        if any(v is None for v in values):
            raise InputError(f"{where}, line {k}: not a number in {line!r}")
        rows.append((values[0], values[1]))
    if not rows:
        raise InputError(f"{where}: no vertices found")
    return np.array(rows), []


def _geojson_object(obj, where: str) -> dict:
    if not isinstance(obj, dict):
        raise InputError(f"{where}: expected a GeoJSON object, got {type(obj).__name__ if obj is not None else 'null'}")
    return obj


def _check_magnitude(rings, where: str):
    """Refuse coordinates whose squares overflow (distances and areas would be inf)."""
    for r in rings:
        with np.errstate(invalid="ignore"):
            big = np.abs(r[np.isfinite(r)]).max(initial=0.0)
        if big > MAX_COORDINATE:
            raise InputError(f"{where}: coordinate {big:.3g} is too large (limit {MAX_COORDINATE:.0e}: its square overflows)")


def read_rings(path) -> tuple[np.ndarray, list[np.ndarray]]:
    """Read ``(shell, holes)`` from a WKT, GeoJSON or CSV file (no validation yet)."""
    import shapely
    import shapely.geometry
    import shapely.wkt

    p = Path(path)
    where = f"file {str(path)!r}"
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:  # refused by its size before reading
            raise InputError(f"{where}: {size:,} bytes, more than the limit {MAX_FILE_BYTES:,} "
                             f"(a base of {MAX_VERTICES:,} vertices takes a few MB)")
        with open(p, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)  # /dev/zero and pipes report size 0: bound the read itself
        if len(raw) > MAX_FILE_BYTES:
            raise InputError(f"{where}: more than the limit {MAX_FILE_BYTES:,} bytes (a base of {MAX_VERTICES:,} "
                             "vertices takes a few MB)")
        text = raw.decode("utf-8-sig")  # a byte-order mark is not part of the first row
    except OSError as exc:
        raise InputError(f"{where}: cannot be read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise InputError(f"{where}: not a text file (expected WKT, GeoJSON or two-column CSV)") from None
    ext = p.suffix.lower()
    stripped = text.lstrip()
    if ext in (".geojson", ".json") or (ext not in (".wkt", ".csv", ".txt") and stripped.startswith("{")):
        try:
            obj = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputError(f"{where}: invalid JSON ({exc.msg} at line {exc.lineno})") from None
        obj = _geojson_object(obj, where)
        if obj.get("type") == "FeatureCollection":
            feats = obj.get("features")
            if not isinstance(feats, list) or len(feats) != 1:
                n = len(feats) if isinstance(feats, list) else "no list of"
                raise InputError(f"{where}: expected one feature, got {n}")
            obj = _geojson_object(feats[0], where + ", feature 1")
        if obj.get("type") == "Feature":
            obj = _geojson_object(obj.get("geometry"), where + ", geometry")
        try:
            geom = shapely.geometry.shape(obj)
        except Exception as exc:  # shapely raises several types for malformed GeoJSON
            raise InputError(f"{where}: not a GeoJSON geometry ({exc})") from None
        return _rings_of(geom, where)
    if ext == ".wkt" or (ext not in (".csv", ".txt") and stripped[:7].upper() in ("POLYGON", "MULTIPO")):
        try:
            geom = shapely.wkt.loads(text)
        except Exception as exc:  # shapely.errors.WKTReadingError and GEOSException
            raise InputError(f"{where}: invalid WKT ({exc})") from None
        return _rings_of(geom, where)
    return _read_csv(text, where)


def load_base(path, name: str | None = None) -> Base:
    """A validated base from a file (see :func:`read_rings` for the formats).

    Coordinates that are all integers (``1``, ``2.0``) keep an exact :class:`IntegerForm`.
    """
    shell, holes = read_rings(path)
    rings = [shell, *holes]
    n = sum(len(r) for r in rings)
    if n > MAX_VERTICES:
        raise InputError(f"file {str(path)!r}: {n:,} vertices, more than the limit of {MAX_VERTICES:,}: simplify it")
    _check_magnitude(rings, f"file {str(path)!r}")
    finite = all(np.isfinite(r).all() for r in rings)
    if finite and all(np.array_equal(r, np.rint(r)) for r in rings) and max(np.abs(r).max() for r in rings) < 2**30:
        rings = [np.rint(r).astype(np.int64) for r in rings]
    return make_base(rings[0], rings[1:], name=name or f"file:{path}")
