"""Write a base's polygon to a file that ``file:PATH`` (and GIS tools) read back: GeoJSON or WKT."""

from __future__ import annotations

import json
import os
from pathlib import Path

from meshes.base import Base
from meshes.coerce import as_base

__all__ = ["BASE_FORMATS", "UNITS_NOTE", "base_to_geojson", "write_base"]

#: File formats of :func:`write_base`, by suffix.
BASE_FORMATS = (".geojson", ".wkt")

#: What every exported coordinate means (GeoJSON readers assume WGS84 longitude/latitude otherwise).
UNITS_NOTE = "base units: the bounding box's longer side is 1, its lower-left corner the origin; not WGS84"


def base_to_geojson(base) -> dict:
    """The base as a GeoJSON ``Feature`` with a ``Polygon`` (shell counter-clockwise, holes clockwise,
    rings closed as RFC 7946 asks) and properties ``name``, ``units``, ``crs`` (None: no geographic CRS)."""
    base = as_base(base)
    rings = [[[float(x), float(y)] for x, y in [*r, r[0]]] for r in base.rings]
    return {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": rings},
            "properties": {"name": base.name, "units": UNITS_NOTE, "crs": None}}


def write_base(base, path: str | os.PathLike) -> Path:
    """Write ``base`` to ``path`` as GeoJSON (``.geojson``) or WKT (``.wkt``), full double precision.

    The file is written beside its target and renamed into place, so no half-written file is left.
    ``meshes.parse_base("file:" + path)`` reads it back to the same polygon (to round-off: the
    normalisation is applied again).
    """
    import shapely

    base: Base = as_base(base)
    p = Path(path)
    ext = p.suffix.lower()
    if ext == ".geojson":
        text = json.dumps(base_to_geojson(base)) + "\n"
    elif ext == ".wkt":
        text = shapely.to_wkt(base.to_shapely(), rounding_precision=-1, trim=True) + "\n"
    else:
        from meshes.errors import InputError

        raise InputError(f"base file {str(p)!r}: expected a name ending in {', '.join(BASE_FORMATS)}")
    tmp = p.with_name(f".{p.name}.{os.getpid()}.partial")
    try:
        tmp.write_text(text)
        os.replace(tmp, p)
    finally:
        tmp.unlink(missing_ok=True)
    return p
