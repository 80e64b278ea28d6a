r"""One lattice of one base, built once: the value every comparison takes.

A :class:`Lattice` holds the base and its size L and computes, on first use and once, what the
comparisons share: the mask (``lattice.rasterise``), the site centres and spacing of
:mod:`compare.conventions`, the exact maximal pile per :math:`z_c` (``lattice.full_pile``), the
perimeter sinks, and the exact :math:`\ell_1` / :math:`\ell_2` distances of the base sites'
centres. Its arrays are read-only, so a comparison cannot change what the next one reads.

:class:`Catalogue` is the cache of one job (``sandpile compare`` or ``reproduce``): one
:class:`meshes.Base` per spec, one :class:`Lattice` per (spec, L), the exact continuum
ridges per (spec, norm), which do not depend on L, and the Gmsh meshes per (spec, h).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from meshes.base import Base
from meshes.errors import InputError

__all__ = ["Catalogue", "Lattice"]


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class Lattice:
    """The L-lattice of a base (sites along the longer side of the bounding box).

    Parameters
    ----------
    base : meshes.Base, str or shapely.Polygon
        A base, a spec for :func:`meshes.parse_base`, or a polygon (see :func:`meshes.as_base`).
    size : int
        L, at least 1 (the raster refuses a size too small for the base, naming where).
    """

    base: Base
    size: int
    _piles: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self):
        from meshes import as_base

        object.__setattr__(self, "base", as_base(self.base))  # a Base, a spec string or a shapely Polygon
        s = self.size
        if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 1:
            raise InputError(f"lattice size must be a positive integer, got {s!r}")
        object.__setattr__(self, "size", int(s))

    @property
    def name(self) -> str:
        return self.base.name

    @property
    def spacing(self) -> float:
        """:math:`a = 1/L` in base units."""
        return 1.0 / self.size

    @cached_property
    def mask(self) -> np.ndarray:
        """Bool (L, L): True on the base sites (``lattice.rasterise``, connectivity checked)."""
        import lattice

        return _frozen(lattice.rasterise(self.base, self.size))

    @cached_property
    def n_sites(self) -> int:
        return int(self.mask.sum())

    @cached_property
    def centres(self) -> np.ndarray:
        """(L, L, 2) centres of all sites, ``((i+1/2)a, (j+1/2)a)``."""
        from compare.conventions import site_centres

        return _frozen(site_centres(self.size, self.mask.shape))

    @cached_property
    def base_centres(self) -> np.ndarray:
        """(n, 2) centres of the base sites, in ``mask`` order (C order of ``[i, j]``)."""
        return _frozen(self.centres[self.mask])

    def full_pile(self, z_c: int) -> np.ndarray:
        """The exact maximal pile :math:`z_c\\,d` (``lattice.full_pile``), once per ``z_c``."""
        import lattice

        z = int(z_c)
        if z not in self._piles:
            self._piles[z] = _frozen(lattice.full_pile(self.mask, z))
        return self._piles[z]

    @cached_property
    def perimeter_sinks(self) -> np.ndarray:
        """Padded (L+2, L+2) bool grid of the sinks next to a base site (4 neighbours)."""
        import lattice

        return _frozen(lattice.perimeter_sinks(self.mask))

    @cached_property
    def distance_l1(self) -> np.ndarray:
        """Exact :math:`d_1` of the base sites' centres to the boundary (base units)."""
        from continuum import exact_distance

        return _frozen(exact_distance(self.base, self.base_centres, "l1"))

    @cached_property
    def distance_l2(self) -> np.ndarray:
        """Exact :math:`d_2` of the base sites' centres to the boundary (base units)."""
        from continuum import exact_distance

        return _frozen(exact_distance(self.base, self.base_centres, "l2"))

    @cached_property
    def region(self) -> np.ndarray:
        """Region code of each base site (:data:`compare.heights.REGIONS`), by its Euclidean-nearest feature."""
        from compare.heights import classify_sites

        return _frozen(classify_sites(self.base, self.base_centres))

    def on_base(self, values, fill) -> np.ndarray:
        """An (L, L) array holding ``values`` (one per base site) on the base and ``fill`` elsewhere."""
        v = np.asarray(values)
        a = np.full(self.mask.shape, fill, dtype=np.result_type(v.dtype, np.min_scalar_type(fill)))
        a[self.mask] = v
        return a

    def run(self, z_c: int, **kw):
        """``lattice.run`` on this lattice's mask (no second raster)."""
        import lattice

        return lattice.run(self.mask, z_c, **kw)

    def run_binary(self, z, mix: float = 0.5, **kw):
        """``lattice.run_binary`` on this lattice's mask."""
        import lattice

        return lattice.run_binary(self.mask, z, mix, **kw)


class Catalogue:
    """The bases, lattices and exact ridges of one job, each built once; and results kept for later steps."""

    def __init__(self):
        self._bases: dict = {}
        self._lattices: dict = {}
        self._ridges: dict = {}
        self._meshes: dict = {}
        self._kept: dict = {}

    def once(self, key, compute):
        """``compute()`` the first time ``key`` is asked for, the kept value after (e.g. a rain run that
        two sections read)."""
        if key not in self._kept:
            self._kept[key] = compute()
        return self._kept[key]

    def keep(self, key: str, value) -> None:
        """Keep a result (e.g. a run) that a later step draws again instead of recomputing it."""
        self._kept[key] = value

    def kept(self, key: str, default=None):
        return self._kept.get(key, {} if default is None else default)

    def base(self, spec) -> Base:
        if isinstance(spec, Base):
            self._bases.setdefault(spec.name, spec)
            return spec
        if spec not in self._bases:
            import meshes

            self._bases[spec] = meshes.parse_base(spec)
        return self._bases[spec]

    def lattice(self, spec, size: int) -> Lattice:
        base = self.base(spec)
        key = (id(base), int(size))
        if key not in self._lattices:
            self._lattices[key] = (base, Lattice(base, int(size)))
        return self._lattices[key][1]

    def ridges(self, spec, norm: str):
        """``continuum.exact_ridges(base, norm)`` (default sampling), once per base and norm."""
        from continuum import exact_ridges

        base = self.base(spec)
        key = (id(base), norm)
        if key not in self._ridges:
            self._ridges[key] = (base, exact_ridges(base, norm))
        return self._ridges[key][1]

    def mesh(self, spec, h: float, refine: bool = False):
        """``meshes.mesh(base, h, refine=refine)``, once per base, h and refine (two convergence
        studies of one base, l1 and l2, mesh the same sizes)."""
        base = self.base(spec)
        key = (id(base), float(h), bool(refine))
        if key not in self._meshes:
            import meshes

            self._meshes[key] = (base, meshes.mesh(base, h, refine=refine))
        return self._meshes[key][1]

    def ridge_pair(self, spec) -> dict:
        return {n: self.ridges(spec, n) for n in ("l1", "l2")}
