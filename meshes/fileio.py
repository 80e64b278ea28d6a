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
from meshes.validate import make_base

__all__ = ["load_base", "read_rings"]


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


def _read_csv(text: str, where: str):
    rows = []
    for k, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        parts = [p for p in line.replace(",", " ").replace(";", " ").split()]
        if len(parts) != 2:
            raise InputError(f"{where}, line {k}: expected two columns x, y, got {len(parts)}")
        try:
            rows.append((float(parts[0]), float(parts[1])))
        except ValueError:
            if not rows:  # a header line
                continue
            raise InputError(f"{where}, line {k}: not a number in {line!r}") from None
    if not rows:
        raise InputError(f"{where}: no vertices found")
    return np.array(rows), []


def read_rings(path) -> tuple[np.ndarray, list[np.ndarray]]:
    """Read ``(shell, holes)`` from a WKT, GeoJSON or CSV file (no validation yet)."""
    import shapely
    import shapely.geometry
    import shapely.wkt

    p = Path(path)
    where = f"file {str(path)!r}"
    try:
        text = p.read_text()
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
        if obj.get("type") == "FeatureCollection":
            feats = obj.get("features", [])
            if len(feats) != 1:
                raise InputError(f"{where}: expected one feature, got {len(feats)}")
            obj = feats[0]
        if obj.get("type") == "Feature":
            obj = obj.get("geometry") or {}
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
    finite = all(np.isfinite(r).all() for r in rings)
    if finite and all(np.array_equal(r, np.rint(r)) for r in rings) and max(np.abs(r).max() for r in rings) < 2**30:
        rings = [np.rint(r).astype(np.int64) for r in rings]
    return make_base(rings[0], rings[1:], name=name or f"file:{path}")
