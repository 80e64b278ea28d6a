"""Triangle meshes of a base through the Gmsh Python API, cached as ``.msh`` 4.1 files.

The mesh is taken from the API (float64 nodes, exact), not read back from the file Gmsh writes
(16 significant digits); a cache entry keeps those arrays beside its ``.msh``
(:func:`meshes.msh.store_cached`), so a cached mesh is the one meshed, bit for bit.

Size control: a uniform target edge length ``h`` everywhere (``Mesh.MeshSizeMax``; sizes from
points, curvature and boundary are switched off, so a small boundary edge does not spread),
optionally refined near the reflex corners and near extra points or polylines (the hook for
ridges) with a Gmsh ``Distance`` + ``Threshold`` field:

.. math::

    s(d) = \\begin{cases} h_\\min & d \\le r_0 \\\\
    h_\\min + (h - h_\\min)\\,\\dfrac{d - r_0}{r_1 - r_0} & r_0 < d < r_1 \\\\
    h & d \\ge r_1 \\end{cases}

with :math:`d` the distance to the nearest refinement target. Every polygon edge is a mesh
edge, so the boundary nodes lie on the polygon exactly (to round-off). Polylines passed as
``embed`` (e.g. the l1 valleys) become interior mesh edges (``gmsh.model.mesh.embed``; noded
and snapped by :mod:`meshes.embed`).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import threading
from pathlib import Path

import numpy as np

from meshes.base import Base
from meshes.cache import cache_dir, cache_key
from meshes.coerce import as_base
from meshes.embed import embedded_segments, snap_to_segments
from meshes.errors import GeometryError, InputError
from meshes.msh import load_cached, packaged_mesh, read_msh, store_cached, tri_mesh
from meshes.quality import MIN_ANGLE_WARN, DegenerateMeshWarning, warn_degenerate

__all__ = ["MAX_BOUNDARY_VERTICES", "MAX_ELEMENTS", "MIN_ANGLE_WARN", "DegenerateMeshWarning", "mesh", "mesh_file",
           "packaged_mesh", "read_msh", "warn_degenerate"]

#: Refuse requests whose estimated element count exceeds this (a typo in ``h`` must not hang).
MAX_ELEMENTS = 5_000_000

# The Gmsh API is one global state per process.
_LOCK = threading.Lock()

#: Every polygon edge is a mesh edge and a Gmsh curve of its own, and meshing time grows with
#: their number whatever h is: measured on disk:N at h = 0.05 (2 shared cores), 2.0, 3.2, 7.3
#: and 17 s at N = 2,500 ... 20,000, about 7.3e-5 s * N^1.25. Refuse beyond about a minute.
MAX_BOUNDARY_VERTICES = 50_000


def _check_boundary(base: Base) -> None:
    """Refuse a base with more boundary vertices than Gmsh meshes in about a minute."""
    n = base.n_vertices
    if n > MAX_BOUNDARY_VERTICES:
        raise InputError(f"mesh: {base.name!r} has {n:,} boundary vertices (each a mesh edge): meshing would take "
                         f"about {7.3e-5 * n ** 1.25:,.0f} s (measured growth n^1.25), more than the limit of "
                         f"{MAX_BOUNDARY_VERTICES:,} vertices: use a lower level or fewer sides")


def _check_h(h, what: str) -> float:
    try:
        v = float(h)
    except (TypeError, ValueError):
        raise InputError(f"mesh: {what} must be a number, got {h!r}") from None
    if not (np.isfinite(v) and v > 0):
        raise InputError(f"mesh: {what} must be positive and finite, got {h!r}")
    return v


def _options(base: Base, h, refine, h_min, radius, points, curves, embed=None) -> dict:
    _check_boundary(base)
    h = _check_h(h, "h")
    if h > 1:
        raise InputError(f"mesh: h = {h:g} exceeds the base's size 1 (bounding box longer side)")
    targets = []
    if refine:
        targets.append(np.asarray(base.reflex_vertices, dtype=float).reshape(-1, 2))
    hm = h / 8 if h_min is None else _check_h(h_min, "h_min")
    if hm > h:
        raise InputError(f"mesh: h_min = {hm:g} must not exceed h = {h:g}")
    if points is not None:
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or not np.isfinite(pts).all():
            raise InputError(f"mesh: refinement points must be a finite (k, 2) array, got shape {pts.shape}")
        targets.append(pts)
    for k, c in enumerate(curves or ()):
        c = np.asarray(c, dtype=float)
        if c.ndim != 2 or c.shape[1] != 2 or len(c) < 2 or not np.isfinite(c).all():
            raise InputError(f"mesh: refinement curve {k} must be a finite (n >= 2, 2) polyline")
        # Sample at h_min / 2 so the distance to the samples is the distance to the curve
        # within h_min / 4: far below the size the field prescribes there.
        seg = np.diff(c, axis=0)
        n = np.maximum(1, np.ceil(np.hypot(*seg.T) / (hm / 2)).astype(int))
        samples = [c[i] + seg[i] * (np.arange(n[i])[:, None] / n[i]) for i in range(len(seg))]
        targets.append(np.vstack([*samples, c[-1:]]))
    targets = np.vstack(targets) if targets else np.empty((0, 2))
    r0 = 2 * hm if radius is None else _check_h(radius[0], "radius[0]")
    # Ramp from h_min to h with slope 1/3: neighbouring triangles differ by a few percent in size.
    r1 = r0 + 3 * (h - hm) if radius is None else _check_h(radius[1], "radius[1]")
    if r1 <= r0:
        raise InputError(f"mesh: refinement radii must increase, got {r0:g} and {r1:g}")
    refined = len(targets) > 0
    est = 2.0 * base.area / (np.sqrt(3) / 2 * h * h)
    if refined:
        est += len(targets) * 2.0 * np.pi * r1**2 / (np.sqrt(3) / 2 * hm * hm)
    est += 2 * base.n_vertices
    if est > MAX_ELEMENTS:
        raise InputError(f"mesh: about {est:,.0f} triangles requested, more than {MAX_ELEMENTS:,}: use a larger h or h_min")
    return {
        "h": h,
        "refined": refined,
        "h_min": hm if refined else None,
        "radius": [r0, r1] if refined else None,
        "targets": targets,
        **({"embed": embedded_segments(base, embed)} if embed is not None else {}),
    }


def _geometry(base: Base, opt: dict):
    """The base as Gmsh geometry: ``(surface, ring_lines, embedded lines, refinement point tags)``.

    One geometry point per location: at a pinch the rings that touch share it, so the pinch is
    one mesh node on both sides. Embedded segments and refinement targets reuse these points too.
    """
    import gmsh

    geo = gmsh.model.geo
    h = opt["h"]
    segs = opt.get("embed", np.empty((0, 2, 2)))
    xy = np.vstack([*base.rings, segs.reshape(-1, 2)])
    # Locations in order of first appearance (as complex numbers: 0.0 == -0.0, as for floats),
    # one geometry point each.
    _, first, where = np.unique(xy[:, 0] + 1j * xy[:, 1], return_index=True, return_inverse=True)
    order = np.argsort(first)
    tags = np.empty(len(first), dtype=np.int64)
    tags[order] = [geo.addPoint(x, y, 0.0, h) for x, y in xy[first[order]].tolist()]
    tag_of = tags[where.ravel()].tolist()
    loops, ring_lines, start = [], [], 0
    for ring in base.rings:
        pts = tag_of[start:start + len(ring)]
        start += len(ring)
        lines = [geo.addLine(a, b) for a, b in zip(pts, pts[1:] + pts[:1])]
        loops.append(geo.addCurveLoop(lines))
        ring_lines.append(lines)
    surface = geo.addPlaneSurface(loops)
    embedded = [geo.addLine(a, b) for a, b in zip(tag_of[start::2], tag_of[start + 1::2])]
    target_tags = []
    if opt["refined"]:
        # Targets that are polygon vertices (or embedded points) reuse their geometry point; the
        # others get a new point each.
        point_tag = dict(zip(map(tuple, xy[first].tolist()), tags.tolist()))
        for x, y in opt["targets"]:
            tag = point_tag.get((float(x), float(y)))
            target_tags.append(tag if tag is not None else geo.addPoint(float(x), float(y), 0.0, h))
    return surface, ring_lines, embedded, target_tags


def _size_options(opt: dict, target_tags) -> None:
    """Uniform size ``h`` (no size from points, curvature or boundary) and, when refined, the
    Distance + Threshold background field of the module docstring."""
    import gmsh

    h = opt["h"]
    opt_set = gmsh.option.setNumber
    opt_set("Mesh.MeshSizeMax", h)
    opt_set("Mesh.MeshSizeFromPoints", 0)
    opt_set("Mesh.MeshSizeFromCurvature", 0)
    opt_set("Mesh.MeshSizeExtendFromBoundary", 0)
    opt_set("Mesh.Algorithm", 6)  # Frontal-Delaunay: the best angles of Gmsh's 2-D algorithms
    opt_set("Mesh.MshFileVersion", 4.1)
    opt_set("Mesh.Binary", 0)
    opt_set("Mesh.SaveAll", 0)
    if opt["refined"]:
        field = gmsh.model.mesh.field
        dist = field.add("Distance")
        field.setNumbers(dist, "PointsList", target_tags)
        thr = field.add("Threshold")
        field.setNumber(thr, "InField", dist)
        field.setNumber(thr, "SizeMin", opt["h_min"])
        field.setNumber(thr, "SizeMax", h)
        field.setNumber(thr, "DistMin", opt["radius"][0])
        field.setNumber(thr, "DistMax", opt["radius"][1])
        field.setAsBackgroundMesh(thr)


def _generate(base: Base) -> None:
    """Mesh the surface; a Gmsh error (raised, or only logged) becomes a :class:`GeometryError`."""
    import gmsh

    try:
        gmsh.model.mesh.generate(2)
    except Exception as exc:  # Gmsh raises a bare Exception carrying its last error
        log = [m for m in gmsh.logger.get() if m.startswith("Error")]
        raise GeometryError(f"Gmsh failed to mesh {base.name!r}: {log[-1] if log else exc}") from None
    errors = [m for m in gmsh.logger.get() if m.startswith("Error")]
    if errors:
        raise GeometryError(f"Gmsh failed to mesh {base.name!r}: {errors[-1]}")


def _gmsh_build(base: Base, opt: dict, path: Path | None):
    """Mesh with Gmsh; write the ``.msh`` to ``path`` unless None; return the mesh as arrays
    (:func:`_api_arrays`)."""
    import gmsh

    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        # Errors and warnings only: an info line per curve (thousands with embedded ridges)
        # costs time to log and to fetch (_generate reads the errors).
        gmsh.option.setNumber("General.Verbosity", 2)
        gmsh.logger.start()
        gmsh.model.add("base")
        surface, ring_lines, embedded, target_tags = _geometry(base, opt)
        gmsh.model.geo.synchronize()
        if embedded:
            gmsh.model.mesh.embed(1, embedded, 2, surface)
        gmsh.model.addPhysicalGroup(2, [surface], name="domain")
        for k, lines in enumerate(ring_lines):
            gmsh.model.addPhysicalGroup(1, lines, tag=k + 1, name="shell" if k == 0 else f"hole{k - 1}")
        _size_options(opt, target_tags)
        _generate(base)
        if path is not None:
            tmp = path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}.tmp.msh")
            try:
                gmsh.write(str(tmp))
                os.replace(tmp, path)  # atomic: concurrent requests for one key never see half a file
            finally:
                tmp.unlink(missing_ok=True)  # after an error or an interrupt, no half file stays
        return _api_arrays(ring_lines, embedded)
    finally:
        gmsh.logger.stop()
        gmsh.finalize()


def _api_arrays(ring_lines, embedded):
    """The mesh from the Gmsh API, in the order of a written ``.msh`` (nodes by entity, then
    tag): ``(p, t, groups, on_curve, curve)``, where ``groups`` holds each ring's boundary lines
    (as node index pairs) and node ``on_curve[j]`` lies inside embedded curve ``curve[j]``.

    The API's float64 coordinates are exact: no 16-digit round trip through a file.
    """
    import gmsh

    tags, coord, _ = gmsh.model.mesh.getNodes()
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags] = np.arange(len(tags))
    p = coord.reshape(-1, 3)[:, :2].copy()
    t = index[gmsh.model.mesh.getElementsByType(2)[1]].reshape(-1, 3)
    groups = {}
    for k, lines in enumerate(ring_lines):
        ends = [gmsh.model.mesh.getElementsByType(1, c)[1] for c in lines]
        groups["shell" if k == 0 else f"hole{k - 1}"] = index[np.concatenate(ends)].reshape(-1, 2)
    # The nodes inside each embedded curve (its ends are geometry points, exact already).
    inside = [gmsh.model.mesh.getNodes(1, c, includeBoundary=False)[0] for c in embedded]
    on_curve = index[np.concatenate([np.asarray(x, dtype=np.int64) for x in inside] + [np.empty(0, np.int64)])]
    curve = np.repeat(np.arange(len(inside), dtype=np.int64), [len(x) for x in inside])
    return p, t, groups, on_curve, curve


def _check(base: Base, mt, path: Path | None) -> None:
    """Refuse a mesh that does not tile the base (Gmsh can drop a region and only warn)."""
    from meshes.quality import triangle_areas

    area = float(triangle_areas(mt).sum())
    # Triangle areas sum the polygon's area up to round-off of O(n_elements) additions.
    if not np.isclose(area, base.area, rtol=1e-9, atol=0):
        if path is not None:
            path.unlink(missing_ok=True)
        raise GeometryError(
            f"Gmsh produced an incomplete mesh of {base.name!r}: area {area:.12g} instead of {base.area:.12g}"
        )


def _snap_vertices(base: Base, p: np.ndarray) -> np.ndarray:
    """Nodes within a few ulps of a polygon vertex, put on it (exact corners matter downstream:
    reflex corners, integer forms). Gmsh copies its geometry points into the mesh, so this
    only guards against a Gmsh that would not."""
    from scipy.spatial import cKDTree

    verts = np.vstack(base.rings)
    d, i = cKDTree(verts).query(p, distance_upper_bound=1e-13)
    hit = np.isfinite(d)
    if not hit.any():
        return p
    p = p.copy()
    p[hit] = verts[i[hit]]
    return p


def _mesh(base: Base, h, refine, h_min, radius, points, curves, cache: bool, embed=None, file: bool = True):
    """``(path, MeshTri)``: from the cache, or meshed, checked and stored. Uncached, the
    ``.msh`` goes to a fresh temporary folder if ``file``, else nowhere (``path`` None)."""
    if not isinstance(base, Base):
        raise InputError(f"mesh: expected a meshes.Base, got {type(base).__name__}")
    opt = _options(base, h, refine, h_min, radius, points, curves, embed)
    segs = opt.get("embed", np.empty((0, 2, 2)))
    path = None
    if cache:
        folder = cache_dir()
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"mesh cache folder {str(folder)!r} cannot be created ({exc.strerror})") from None
        path = folder / f"{cache_key(base, opt)}.msh"
        mt = load_cached(path)
        if mt is not None:  # else missing or damaged (e.g. a disk filled up): mesh again
            return path, mt
    elif file:
        path = Path(tempfile.mkdtemp(prefix="sandpile-mesh-")) / "mesh.msh"
    try:
        with _LOCK:
            p, t, groups, on_curve, curve = _gmsh_build(base, opt, path)
        mt = tri_mesh(snap_to_segments(_snap_vertices(base, p), on_curve, curve, segs), t, groups)
        _check(base, mt, path)
        if cache:
            store_cached(path, mt)
    except BaseException:
        if not cache and path is not None:  # errors and interrupts included: no temporary folder outlives a failed request
            shutil.rmtree(path.parent, ignore_errors=True)
        raise
    return path, mt


def mesh_file(base: Base, h, refine: bool = False, *, h_min=None, radius=None, points=None, curves=None,
              cache: bool = True, embed=None) -> Path:
    """Mesh ``base`` (or find it in the cache) and return the ``.msh`` path.

    Parameters are those of :func:`mesh`. With ``cache=False`` the file goes to a fresh
    temporary folder that the caller owns.
    """
    base = as_base(base)
    return _mesh(base, h, refine, h_min, radius, points, curves, cache, embed)[0]


def mesh(base: Base, h, refine: bool = False, *, h_min=None, radius=None, points=None, curves=None,
         cache: bool = True, embed=None):
    """A triangle mesh of ``base`` as a ``skfem.MeshTri`` with boundary facets tagged.

    Parameters
    ----------
    base : meshes.Base, spec str or shapely.Polygon (see :func:`meshes.as_base`)
    h : float
        Target edge length away from refinement (in the base's normalised units).
    refine : bool
        Refine near the reflex corners (``base.reflex_vertices``).
    h_min : float, optional
        Edge length at the refinement targets; default ``h / 8``.
    radius : (float, float), optional
        :math:`(r_0, r_1)` of the size ramp; default :math:`r_0 = 2 h_\\min`,
        :math:`r_1 = r_0 + 3 (h - h_\\min)` (size slope 1/3).
    points : array_like, shape (k, 2), optional
        Extra refinement points (refined whatever ``refine`` says).
    curves : sequence of array_like (n, 2), optional
        Extra refinement polylines, e.g. ridges; sampled at ``h_min / 2``.
    cache : bool
        Reuse / store the ``.msh`` (and the exact mesh beside it) in
        :func:`meshes.cache.cache_dir`, keyed by the vertices and all the options above (the
        embedded segments included).
    embed : sequence of array_like (n, 2), optional
        Polylines in the closed base (e.g. the l1 valleys, which start at reflex corners) to
        make mesh edges: noded at their crossings (:func:`meshes.embed.embedded_segments`),
        embedded in the surface (``gmsh.model.mesh.embed``); nodes on them are put exactly on
        them. They are interior edges: the boundary tags do not change.

    Returns
    -------
    skfem.MeshTri
        Boundaries ``"boundary"``, ``"shell"`` and ``"hole<k>"``. A mesh whose smallest angle
        is below :data:`MIN_ANGLE_WARN` degrees comes with a :class:`DegenerateMeshWarning`.

    Raises
    ------
    InputError
        Bad ``h``, refinement or embedding options, or too many elements requested.
    GeometryError
        Gmsh failed, its mesh does not tile the base, or an embedded line leaves the base.
    """
    base = as_base(base)
    mt = _mesh(base, h, refine, h_min, radius, points, curves, cache, embed, file=False)[1]
    warn_degenerate(base, mt)
    return mt
