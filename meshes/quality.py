"""Triangle-mesh quality: angles, edge lengths, element counts."""

from __future__ import annotations

import numpy as np

__all__ = ["element_angles", "element_sizes", "mesh_quality", "triangle_areas"]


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
