"""Triangle meshes (``skfem.MeshTri`` with named boundaries) from node and element arrays: those
of the Gmsh API, of a ``.msh`` file, or of the mesh cache's exact copy of one.

One constructor, :func:`tri_mesh`, serves all three, so a mesh read from a file and one taken
from the API differ only in what the file rounds (Gmsh writes 16 significant digits).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import threading
import zipfile
from pathlib import Path

import numpy as np

from meshes.errors import InputError

__all__ = ["facets", "load_cached", "packaged_mesh", "read_msh", "store_cached", "tri_mesh"]


def tri_mesh(p: np.ndarray, t: np.ndarray, groups: dict):
    """A ``skfem.MeshTri`` from nodes ``p`` (n, 2), triangles ``t`` (m, 3) and boundary line
    groups ``{name: (k, 2) node indices}``.

    Unused nodes are dropped (an orphan node would make the stiffness matrix singular), keeping
    the others in order. Boundaries: ``"boundary"`` (every boundary facet) and each group's
    lines that are boundary facets (a group with none is left out), sorted.
    """
    import skfem

    used, t_new = np.unique(t, return_inverse=True)
    t_new = t_new.reshape(t.shape)
    mt = skfem.MeshTri(np.ascontiguousarray(p[used].T), np.ascontiguousarray(t_new.T, dtype=np.int64))
    mt._facets, mt._t2f = facets(mt.t)  # skfem would build the same, slower, on first use
    bf = np.flatnonzero(np.bincount(mt._t2f.ravel(), minlength=mt._facets.shape[1]) == 1).astype(np.int32)
    bounds = {"boundary": bf}
    if groups:
        remap = -np.ones(len(p), dtype=np.int64)
        remap[used] = np.arange(len(used))
        n = np.int64(len(used))
        ends = np.sort(mt.facets[:, bf], axis=0)
        key = ends[0] * n + ends[1]
        order = np.argsort(key)
        for name in sorted(groups):
            e = np.sort(remap[np.asarray(groups[name], dtype=np.int64).reshape(-1, 2)], axis=1)
            ek = np.where(e[:, 0] >= 0, e[:, 0] * n + e[:, 1], -1)  # a line on a dropped node is no facet
            pos = np.minimum(np.searchsorted(key, ek, sorter=order), max(len(key) - 1, 0))
            hit = (key[order[pos]] == ek) if len(key) else np.zeros(len(ek), dtype=bool)
            if hit.any():
                bounds[name] = np.sort(bf[order[pos[hit]]])
    out = mt.with_boundaries(bounds)
    # with_boundaries copies the mesh without the facets built from the same t: hand them over
    # (skfem builds them lazily, under these names) rather than build them again.
    for cached in ("_facets", "_t2f"):
        if hasattr(mt, cached) and not hasattr(out, cached):
            setattr(out, cached, getattr(mt, cached))
    return out


def facets(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """skfem's facets of triangles ``t`` (3, nt) and its element-to-facet map: the sorted node
    pairs of the edges (0, 1), (1, 2), (0, 2) of each triangle, numbered in lexicographic order
    (``skfem.Mesh.build_entities``), found as one integer key per pair rather than by rows."""
    pairs = np.sort(np.hstack([t[[0, 1]], t[[1, 2]], t[[0, 2]]]), axis=0)
    n = np.int64(t.max()) + 1 if t.size else np.int64(1)
    keys, inverse = np.unique(pairs[0] * n + pairs[1], return_inverse=True)
    return np.ascontiguousarray(np.stack([keys // n, keys % n]).astype(t.dtype)), inverse.reshape(3, t.shape[1])


def read_msh(path):
    """Read a Gmsh file as a ``skfem.MeshTri`` with named boundaries.

    Only 'triangle' cells are kept and unused nodes dropped (an orphan node would make the
    stiffness matrix singular). Boundaries: ``"boundary"`` (every boundary facet) and, when
    the file has physical line groups named so, ``"shell"`` and ``"hole0"``, ``"hole1"``, ...
    """
    import meshio.gmsh

    try:
        # The Gmsh reader itself: meshio.read would try other formats on failure and exit.
        with contextlib.redirect_stdout(io.StringIO()):  # meshio prints a stray newline
            m = meshio.gmsh.read(str(path))
    except Exception as exc:  # meshio raises ReadError and assorted parser errors
        raise InputError(f"mesh file {str(path)!r} cannot be read: {exc}") from None
    tri = [c.data for c in m.cells if c.type == "triangle"]
    if not tri:
        raise InputError(f"mesh file {str(path)!r} has no triangles")
    names = {int(tag): name for name, (tag, dim) in m.field_data.items() if dim == 1} if m.field_data else {}
    phys = m.cell_data.get("gmsh:physical")
    groups: dict[str, list] = {}
    if names and phys is not None:
        for block, tags in zip(m.cells, phys):
            if block.type == "line":
                for tag in np.unique(tags):
                    if int(tag) in names:
                        groups.setdefault(names[int(tag)], []).append(block.data[tags == tag])
    groups = {k: np.vstack(v) for k, v in groups.items()}
    return tri_mesh(m.points[:, :2], np.vstack(tri), groups)


def _sidecar(path: Path) -> Path:
    return path.with_suffix(".npz")


def store_cached(path: Path, mt) -> None:
    """Store ``mt`` beside the cache's ``.msh`` file ``path`` (``.npz``: its exact arrays and
    the SHA-256 of the ``.msh``), atomically."""
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    arrays = {"p": mt.p, "t": mt.t, "msh_sha256": np.array(digest)}
    arrays.update({f"boundary:{k}": v for k, v in mt.boundaries.items()})
    side = _sidecar(path)
    tmp = side.with_name(f".{side.name}.{os.getpid()}.{threading.get_ident()}.tmp.npz")
    try:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
        os.replace(tmp, side)
    finally:
        tmp.unlink(missing_ok=True)


def load_cached(path: Path):
    """The mesh :func:`store_cached` stored for ``path``, or None when either file is missing,
    damaged, or the ``.msh`` is not the one it was stored with."""
    import skfem

    try:
        with np.load(_sidecar(path)) as z:
            p, t, digest = z["p"], z["t"], str(z["msh_sha256"])
            bounds = {k.split(":", 1)[1]: z[k] for k in z.files if k.startswith("boundary:")}
        if hashlib.sha256(path.read_bytes()).hexdigest() != digest:
            return None
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None
    return skfem.MeshTri(p, t).with_boundaries(bounds)


def packaged_mesh(name: str):
    """One of the small meshes committed in ``meshes/data/`` (``"vicsek2_h0.05"``, ...), as a ``MeshTri``."""
    from importlib import resources

    ref = resources.files("meshes") / "data" / f"{name}.msh"
    if not ref.is_file():
        known = sorted(p.name[:-4] for p in (resources.files("meshes") / "data").iterdir() if p.name.endswith(".msh"))
        raise InputError(f"no packaged mesh {name!r}; known: {', '.join(known)}")
    with resources.as_file(ref) as path:
        return read_msh(path)
