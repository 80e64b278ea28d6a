"""Triangle-mesh quality: angles, edge lengths, element counts, and the warning for a degenerate mesh."""

from __future__ import annotations

import numpy as np

__all__ = ["MIN_ANGLE_WARN", "DegenerateMeshWarning", "element_angles", "element_sizes", "mesh_quality", "triangle_areas",
           "warn_degenerate"]


def _edges(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Edge vectors of each triangle, shape (3, nt, 2): edge k is opposite vertex k."""
    a, b, c = p[:, t[0]].T, p[:, t[1]].T, p[:, t[2]].T
    return np.stack([c - b, a - c, b - a])


def element_sizes(mesh) -> np.ndarray:
    """Longest edge of every triangle, shape (nt,)."""
    e = _edges(mesh.p, mesh.t)
    return np.hypot(e[..., 0], e[..., 1]).max(axis=0)


def element_angles(mesh) -> np.ndarray:
    """Interior angles in degrees, shape (3, nt) (angle k at vertex k)."""
    e = _edges(mesh.p, mesh.t)
    l2 = (e**2).sum(axis=-1)
    # law of cosines, clipped against round-off just outside [-1, 1]
    cos = np.empty_like(l2)
    for k in range(3):
        i, j = (k + 1) % 3, (k + 2) % 3
        cos[k] = (l2[i] + l2[j] - l2[k]) / (2 * np.sqrt(l2[i] * l2[j]))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def triangle_areas(mesh) -> np.ndarray:
    """Area of every triangle, shape (nt,)."""
    e = _edges(mesh.p, mesh.t)
    return 0.5 * np.abs(e[2, :, 0] * (-e[1, :, 1]) - e[2, :, 1] * (-e[1, :, 0]))


def mesh_quality(mesh) -> dict:
    """Summary of a ``skfem.MeshTri``: counts, angle extremes and edge lengths.

    Returns
    -------
    dict
        ``n_elements, n_nodes, n_boundary_facets, min_angle, max_angle`` (degrees),
        ``h_max, h_min`` (longest and shortest element's longest edge) and ``area``.
    """
    ang = element_angles(mesh)
    size = element_sizes(mesh)
    area = triangle_areas(mesh)
    return {
        "n_elements": int(mesh.t.shape[1]),
        "n_nodes": int(mesh.p.shape[1]),
        "n_boundary_facets": int(len(mesh.boundary_facets())),
        "min_angle": float(ang.min()),
        "max_angle": float(ang.max()),
        "h_max": float(size.max()),
        "h_min": float(size.min()),
        "area": float(area.sum()),
    }


#: Below this smallest angle (degrees) a mesh is reported as degenerate: its stiffness matrix's
#: condition grows like 1/angle and errors near the sliver are not to be trusted.
MIN_ANGLE_WARN = 1.0


class DegenerateMeshWarning(UserWarning):
    """A mesh with a near-zero angle (a sliver polygon, a spike or a tiny edge)."""


def warn_degenerate(base, mt) -> float:
    """Warn (:class:`DegenerateMeshWarning`) when the smallest angle of ``mt`` is below
    :data:`MIN_ANGLE_WARN` degrees; returns that angle."""
    import warnings

    a = float(mesh_quality(mt)["min_angle"])
    if a < MIN_ANGLE_WARN:
        warnings.warn(f"the mesh of {base.name!r} is degenerate: minimum angle {a:.2g} degrees (below "
                      f"{MIN_ANGLE_WARN:g}; a sliver, spike or tiny edge of the base): results near it are "
                      "unreliable", DegenerateMeshWarning, stacklevel=3)
    return a
