r"""The one mapping between a lattice of size L and the continuum pile, and its half-site offset.

Conventions (used by every comparison of this package):

* lattice spacing :math:`a = 1/L` in base units (the bounding box's longer side is 1);
* site ``(i, j)`` (``i`` along x) has centre :math:`c_{ij} = ((i+\tfrac12)a, (j+\tfrac12)a)`;
* one grain is :math:`a` high, so a lattice height of :math:`n` grains is the continuum height
  :math:`n a`, and :math:`z_c` (grains per site) plays :math:`k = \tan\theta`;
* the continuum pile the 4-neighbour automaton converges to is :math:`k\,d_1` (``l1`` norm).

The half-site offset. Sinks are the sites whose centres are *off* the base, so the sink ring
lies half a site outside the polygon, not on it. Exactly: the taxicab distance (in sites) from
a base site to the nearest sink is the scaled :math:`\ell_1` distance from its centre to the
boundary of the sink centres' hull,

.. math:: n_{ij} = L\, d_1\bigl(c_{ij}, \partial(\Omega \oplus Q_{a/2})\bigr), \qquad
          Q_{a/2} = [-a/2, a/2]^2 ,

whenever the polygon's vertices lie on the lattice's cell corners (an axis-aligned base whose
integer denominator divides L): the sink centres are then exactly the lattice points outside
:math:`\Omega \oplus Q_{a/2}`, a polygon whose vertices are sink centres. Next to an edge
this is :math:`L d_1(c_{ij}, \partial\Omega) + 1/2`; in the wedge of a reflex corner, where
the nearest sink is diagonal, it is :math:`L d_1 + 1`. Hence ``full_pile`` equals
:math:`z_c (L d_1 + 1/2)` exactly wherever the nearest :math:`\ell_1` feature is an edge.
"""

from __future__ import annotations

import numpy as np

from meshes.base import Base
from meshes.coerce import as_base
from meshes.errors import InputError

__all__ = [
    "grain_height",
    "is_lattice_aligned",
    "offset_base",
    "site_centres",
    "spacing",
    "to_continuum",
    "to_grains",
]


def _size(size) -> int:
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
        raise InputError(f"lattice size must be a positive integer, got {size!r}")
    return int(size)


def spacing(size: int) -> float:
    """Lattice spacing :math:`a = 1/L` in base units."""
    return 1.0 / _size(size)


def grain_height(size: int) -> float:
    """Continuum height of one grain, :math:`a = 1/L` (so :math:`z_c` plays :math:`\\tan\\theta`)."""
    return spacing(size)


def site_centres(size: int, shape: tuple[int, int] | None = None) -> np.ndarray:
    r"""Centres of all sites, shape ``(L, M, 2)``: ``out[i, j] = ((i+1/2)/L, (j+1/2)/L)``.

    Parameters
    ----------
    size : int
        L, the sites along the bounding box's longer side.
    shape : (int, int), optional
        The mask's shape when it is not ``(L, L)``.
    """
    L = _size(size)
    nx, ny = shape if shape is not None else (L, L)
    x = (np.arange(nx) + 0.5) / L
    y = (np.arange(ny) + 0.5) / L
    return np.stack(np.meshgrid(x, y, indexing="ij"), axis=-1)


def to_continuum(height, size: int) -> np.ndarray:
    """Lattice heights (grains) as continuum heights: ``height * a``."""
    return np.asarray(height, dtype=float) * spacing(size)


def to_grains(height, size: int) -> np.ndarray:
    """Continuum heights in grains: ``height / a``."""
    return np.asarray(height, dtype=float) * _size(size)


def is_lattice_aligned(base: Base, size: int) -> bool:
    """True when the base's integer form has axis-parallel edges only (:func:`meshes.grid_mesh.grid_aligned`)
    and its vertices lie on the L-lattice's cell corners (L a multiple of the denominator)."""
    from meshes.grid_mesh import grid_aligned

    return bool(grid_aligned(base) and _size(size) % int(base.integer.denominator) == 0)


def offset_base(base: Base, size: int) -> Base:
    r"""The base grown by the square :math:`Q_{a/2}`: the hull of the sink centres' complement.

    The Minkowski sum :math:`\Omega \oplus Q_{a/2}` is built exactly as the union of the base
    with every edge swept by the square (the convex hull of the edge's ends moved to the four
    corners of :math:`Q_{a/2}`). On axis-aligned bases it moves every edge out by :math:`a/2`
    and every corner diagonally by :math:`(\pm a/2, \pm a/2)`.

    Returns
    -------
    meshes.Base
        Named ``"<name>+Q"``, in the same coordinates (not renormalised), without integer form.
    """
    base = as_base(base)
    import shapely

    r = 0.5 * spacing(size)
    corners = np.array([[-r, -r], [r, -r], [r, r], [-r, r]])
    pieces = [base.to_shapely()]
    for a, b in base.segments:
        pts = np.concatenate([a + corners, b + corners])
        pieces.append(shapely.MultiPoint(pts).convex_hull)
    grown = shapely.union_all(pieces)
    grown = shapely.set_precision(grown, 0.0)
    if grown.geom_type != "Polygon":
        raise InputError(f"offset of {base.name!r} by half a site of L={size} is not one polygon")
    grown = shapely.geometry.polygon.orient(shapely.simplify(grown, 0.0), sign=1.0)
    shell = np.asarray(grown.exterior.coords)[:-1]
    holes = tuple(np.asarray(h.coords)[:-1] for h in grown.interiors)
    return Base(name=f"{base.name}+Q", shell=shell, holes=holes)
