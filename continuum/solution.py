"""The result of every finite-element route: a P1 pile on its mesh (:class:`FemSolution`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from continuum.p1 import P1Mesh

__all__ = ["FemSolution"]


@dataclass(frozen=True, eq=False)
class FemSolution:
    """A pile on a P1 mesh.

    Attributes
    ----------
    mesh : skfem.MeshTri
    h : ndarray, shape (n_nodes,)
        Nodal heights (0 on boundary nodes).
    grad : ndarray, shape (n_elements, 2)
        The constant gradient of h on each element.
    norm, method : str
    k : float
    seconds : float
        Wall time of the solve (mesh preparation included, meshing not); with ``tol``, the
        whole wall time (meshing, every level, every solve).
    info : dict
        Solver details (iterations, sweeps, status).
    geometry : P1Mesh, optional
        The mesh's P1 arrays, kept so that ridges and refinement do not recompute them.
    """

    mesh: object
    h: np.ndarray
    grad: np.ndarray
    norm: str
    k: float
    method: str
    seconds: float
    info: dict = field(default_factory=dict)
    geometry: P1Mesh | None = field(default=None, repr=False)

    @property
    def nodes(self) -> int:
        """Mesh nodes (P1: one unknown per node; the project says nodes, never dofs)."""
        return int(self.h.size)

    @property
    def p1(self) -> P1Mesh:
        return self.geometry if self.geometry is not None else P1Mesh.from_mesh(self.mesh)

    def slope(self) -> np.ndarray:
        """The gradient's norm on each element (Euclidean for ``l2``, max-norm for ``l1``)."""
        g = self.grad
        return np.abs(g).max(axis=1) if self.norm == "l1" else np.hypot(g[:, 0], g[:, 1])
