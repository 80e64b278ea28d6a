"""Lattice fields as VTK ImageData (``.vti``, the VTK XML format ParaView opens): one cell per site.

The image is the padded ``(L+2) x (M+2)`` lattice, sinks beyond the lattice included (the base touches
its bounding box, so grains leave there too): cell ``(i+1, j+1)`` is site ``(i, j)`` and covers
``[i a, (i+1) a] x [j a, (j+1) a]``, ``a = 1/L``, so the origin is ``(-a, -a, 0)``. Arrays are cell
data, written little-endian, base64 "binary" with a UInt64 byte-count header (VTK file formats,
"XML File Formats": ImageData, DataArray format="binary").
"""

from __future__ import annotations

import base64
import os
from pathlib import Path

import numpy as np

from meshes.errors import InputError

__all__ = ["VTK_TYPES", "fields_of", "write_vti"]

#: numpy dtype -> VTK DataArray type.
VTK_TYPES = {np.dtype(np.int8): "Int8", np.dtype(np.uint8): "UInt8", np.dtype(np.int16): "Int16",
             np.dtype(np.uint16): "UInt16", np.dtype(np.int32): "Int32", np.dtype(np.uint32): "UInt32",
             np.dtype(np.int64): "Int64", np.dtype(np.uint64): "UInt64", np.dtype(np.float32): "Float32",
             np.dtype(np.float64): "Float64"}


#: Bytes encoded per base64 call: a multiple of 3, so the pieces join into the one-shot encoding.
_CHUNK = 3 * 2**18


def _write_encoded(fh, a: np.ndarray) -> None:
    """Write ``a`` (x fastest) as base64 of a UInt64 byte count followed by the little-endian data.

    Streamed a column at a time: encoding the whole array at once held about 45 bytes a site
    (the bytes, their base64, the joined document) on top of the run's own arrays."""
    le = a.dtype.newbyteorder("<")
    pending = np.uint64(a.size * a.dtype.itemsize).astype("<u8").tobytes()
    for j in range(a.shape[1]):
        pending += np.ascontiguousarray(a[:, j], dtype=le).tobytes()
        if len(pending) >= _CHUNK:
            cut = len(pending) - len(pending) % 3
            fh.write(base64.b64encode(pending[:cut]))
            pending = pending[cut:]
    fh.write(base64.b64encode(pending))


def write_vti(path: str | os.PathLike, cells: dict, spacing: float, origin=(0.0, 0.0)) -> Path:
    """Write 2-D arrays ``cells[name][i, j]`` (``i`` along x, one shape) as the cell data of a VTK image.

    Parameters
    ----------
    path : path-like
        The ``.vti`` file; written beside itself and renamed into place.
    cells : dict of str to ndarray, shape (nx, ny)
        Bool arrays are written as UInt8 (0/1).
    spacing : float
        Cell side (the lattice spacing ``a``).
    origin : (float, float)
        Lower-left corner of cell ``(0, 0)``.
    """
    arrays = {k: np.asarray(v) for k, v in cells.items()}
    shapes = {a.shape for a in arrays.values()}
    if not arrays or len(shapes) != 1 or len(next(iter(shapes))) != 2:
        raise InputError(f"write_vti needs 2-D arrays of one shape, got {sorted(shapes)}")
    nx, ny = next(iter(shapes))
    head = ['<?xml version="1.0"?>',
            '<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
            f'  <ImageData WholeExtent="0 {nx} 0 {ny} 0 0" Origin="{origin[0]!r} {origin[1]!r} 0" '
            f'Spacing="{spacing!r} {spacing!r} {spacing!r}">',
            f'    <Piece Extent="0 {nx} 0 {ny} 0 0">', "      <CellData>", ""]
    for name, a in arrays.items():
        if a.dtype != bool and a.dtype not in VTK_TYPES:
            raise InputError(f"write_vti: array {name!r} has type {a.dtype}, not one VTK stores")
    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.partial")
    try:
        with open(tmp, "wb") as fh:
            fh.write("\n".join(head).encode())
            for name, a in arrays.items():
                a = a.view(np.uint8) if a.dtype == bool else a
                fh.write(f'        <DataArray type="{VTK_TYPES[a.dtype]}" Name="{name}" NumberOfComponents="1" '
                         f'format="binary">'.encode())
                _write_encoded(fh, a)
                fh.write(b"</DataArray>\n")
            fh.write("\n".join(["      </CellData>", "    </Piece>", "  </ImageData>", "</VTKFile>", ""]).encode())
        os.replace(tmp, p)
    finally:
        tmp.unlink(missing_ok=True)
    return p


def fields_of(height, mask, outflow=None, top_species=None) -> dict:
    """The padded ``(L+2, M+2)`` cell arrays of a lattice pile for :func:`write_vti`: ``height``,
    ``mask`` (1 on base sites), ``outflow`` (grains lost on each sink, padded already) and
    ``top_species`` (0 bare, 1 or 2; binary runs)."""
    def pad(a):
        return np.pad(np.asarray(a), 1)

    out = {"height": pad(height).astype(np.int32), "mask": pad(mask).astype(np.uint8)}
    if outflow is not None:
        out["outflow"] = np.asarray(outflow, np.int64)
        if out["outflow"].shape != out["height"].shape:
            raise InputError(f"outflow {out['outflow'].shape} must be the padded {out['height'].shape}")
    if top_species is not None:
        out["top_species"] = pad(top_species).astype(np.uint8)
    return out
