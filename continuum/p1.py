"""P1 geometry of a triangle mesh: basis gradients, areas, adjacency, boundary nodes, checks."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from continuum._p1_kernels import p1_geometry, p1_gradients
from meshes.errors import InputError

__all__ = ["NORMS", "P1Mesh", "check_norm", "node_elements"]

#: The two slope bounds: ``l2`` bounds the Euclidean norm of the gradient, ``l1`` bounds
#: ``max(|h_x|, |h_y|)`` (its dual unit ball is the l1 ball, so ``h = k * l1-distance``).
NORMS = ("l1", "l2")


def node_elements(tri: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR node -> (element, local index) of a (3, n_elements) connectivity."""
    ne = tri.shape[1]
    nodes = tri.ravel()  # row-major: local index r, element e -> r * ne + e
    order = np.argsort(nodes, kind="stable")
    ptr = np.zeros(n_nodes + 1, dtype=np.int64)
    np.cumsum(np.bincount(nodes, minlength=n_nodes), out=ptr[1:])
    return ptr, (order % ne).astype(np.int64), (order // ne).astype(np.int64)


def check_norm(norm: str) -> str:
    if norm not in NORMS:
        raise InputError(f"norm {norm!r} is not one of {', '.join(NORMS)}")
    return norm


@dataclass(frozen=True, eq=False)
class P1Mesh:
    """Arrays of a ``skfem.MeshTri`` that every P1 route needs, computed once.

    Attributes
    ----------
    mesh : skfem.MeshTri
    tri : ndarray of int64, shape (3, n_elements)
    grads : ndarray, shape (n_elements, 3, 2)
        ``grads[e, r]`` is the gradient of the hat function of node ``tri[r, e]`` on element ``e``.
    areas : ndarray, shape (n_elements,)
    """

    mesh: object
    tri: np.ndarray
    grads: np.ndarray
    areas: np.ndarray

    @classmethod
    def from_mesh(cls, mesh) -> "P1Mesh":
        """Validate ``mesh`` (finite coordinates, no degenerate element) and compute its arrays."""
        p = np.asarray(mesh.p, dtype=float)
        t = np.asarray(mesh.t, dtype=np.int64)
        if p.ndim != 2 or p.shape[0] != 2 or t.ndim != 2 or t.shape[0] != 3:
            raise InputError(f"expected a 2-D triangle mesh, got points {p.shape} and cells {t.shape}")
        if t.shape[1] == 0:
            raise InputError("the mesh has no elements")
        if not np.all(np.isfinite(p)):
            raise InputError("the mesh has non-finite node coordinates")
        if t.min() < 0 or t.max() >= p.shape[1]:  # the kernel does not check its indices
            raise InputError(f"element node indices must lie in [0, {p.shape[1]}), got [{t.min()}, {t.max()}]")
        grads, areas, bad = p1_geometry(np.ascontiguousarray(p), np.ascontiguousarray(t))
        # An element whose area is below round-off of its edge lengths has no usable gradient.
        if bad >= 0:
            raise InputError(f"degenerate element {bad} (area {areas[bad]:.3g}) at {p[:, t[0, bad]].tolist()}")
        return cls(mesh=mesh, tri=t, grads=grads, areas=areas)

    @property
    def n_nodes(self) -> int:
        return int(self.mesh.p.shape[1])

    @property
    def n_elements(self) -> int:
        return int(self.tri.shape[1])

    @cached_property
    def boundary(self) -> np.ndarray:
        """Boolean mask of nodes on a boundary facet (an edge of only one element)."""
        t = self.tri
        a = np.concatenate([t[0], t[1], t[2]])
        b = np.concatenate([t[1], t[2], t[0]])
        # Each edge keyed by its sorted node pair; a key seen once is a boundary edge. (Faster
        # than skfem's boundary_nodes on 1e6 elements: 0.5 s against 5 s.)
        key = np.minimum(a, b) * self.n_nodes + np.maximum(a, b)
        uniq, count = np.unique(key, return_counts=True)
        once = uniq[count == 1]
        mask = np.zeros(self.n_nodes, dtype=bool)
        mask[once // self.n_nodes] = True
        mask[once % self.n_nodes] = True
        return mask

    @cached_property
    def lumped_mass(self) -> np.ndarray:
        r""":math:`w_i = \int \varphi_i = \sum_{T \ni i} |T| / 3`, so :math:`\int h = w \cdot h`."""
        return np.bincount(self.tri.ravel(), weights=np.tile(self.areas / 3, 3), minlength=self.n_nodes)

    @cached_property
    def node_elements(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """CSR node -> (element, local index): ``ptr`` (n+1,), ``elem``, ``local``."""
        return node_elements(self.tri, self.n_nodes)

    @cached_property
    def h_max(self) -> float:
        """Longest edge of the mesh."""
        p, t = self.mesh.p, self.tri
        return float(max(np.hypot(*(p[:, t[a]] - p[:, t[b]])).max() for a, b in ((0, 1), (1, 2), (2, 0))))

    def gradient_matrix(self) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """Sparse ``Gx, Gy`` (n_elements x n_nodes) mapping nodal values to element gradients."""
        rows = np.tile(np.arange(self.n_elements), 3)
        cols = self.tri.ravel()
        shape = (self.n_elements, self.n_nodes)
        gx = sp.csr_matrix((self.grads[:, :, 0].T.ravel(), (rows, cols)), shape=shape)
        gy = sp.csr_matrix((self.grads[:, :, 1].T.ravel(), (rows, cols)), shape=shape)
        return gx, gy

    def element_gradients(self, h: np.ndarray) -> np.ndarray:
        """Gradient of the P1 function with nodal values ``h`` on each element, shape (n_elements, 2)."""
        h = np.ascontiguousarray(h, dtype=float)
        if h.shape != (self.n_nodes,):
            raise InputError(f"expected {self.n_nodes} nodal values, got shape {h.shape}")
        return p1_gradients(h, np.ascontiguousarray(self.tri), self.grads)
