r"""Heights: the lattice maximal pile against the continuum :math:`\ell_1` and :math:`\ell_2` surfaces.

All differences are in grains, at the site centres (see :mod:`compare.conventions`):

.. math:: \delta_1 = h - z_c L\, d_1(c), \qquad \delta_2 = h - z_c L\, d_2(c).

:math:`\delta_1` is :math:`z_c/2` (edges) or :math:`z_c` (reflex wedges) exactly on a
lattice-aligned base, and :math:`O(1)` grains in general, i.e. :math:`O(1/L)` in continuum
height units: the order is fitted over sizes. The :math:`\ell_2` excess
:math:`\delta_2 - \delta_1 = z_c L (d_1 - d_2) \ge 0` is the systematic difference between
the automaton and isotropic sand; it vanishes wherever the Euclidean-nearest boundary point is
inside an axis-parallel edge (there :math:`d_1 = d_2`), so it lives in the wedges of reflex
corners (nearest point a reflex vertex) and next to oblique edges, where it grows linearly
with depth. Each site is classified by its Euclidean-nearest boundary feature to show it.
"""

from __future__ import annotations

import numpy as np

from meshes.errors import InputError

__all__ = ["REGIONS", "classify_sites", "height_comparison", "height_convergence"]

#: Site classes by the Euclidean-nearest boundary feature (codes 0..3 of :func:`classify_sites`).
REGIONS = ("axis edge", "reflex wedge", "oblique edge", "convex vertex")

# A nearest point within this fraction of a segment's length of its end is the end vertex.
_AT_VERTEX = 1e-9


def classify_sites(base, points) -> np.ndarray:
    """Region code (index into :data:`REGIONS`) of each point by its Euclidean-nearest feature."""
    from continuum import nearest_segment

    pts = np.asarray(points, dtype=float)
    _, k = nearest_segment(base, pts, "l2")
    seg = base.segments[k]
    a, b = seg[..., 0, :], seg[..., 1, :]
    d = b - a
    t = np.einsum("...i,...i->...", pts - a, d) / np.einsum("...i,...i->...", d, d)
    oblique = (d[..., 0] != 0) & (d[..., 1] != 0)
    vert = np.where((t <= 0.5)[..., None], a, b)
    at_vertex = (t <= _AT_VERTEX) | (t >= 1 - _AT_VERTEX)
    reflex = base.reflex_vertices
    is_reflex = np.zeros(pts.shape[:-1], bool)
    if len(reflex):
        # Exactly a reflex vertex, looked up (sorted) rather than compared with all of them:
        # a fractal has hundreds. A point as a complex number is equal iff both coordinates are.
        def key(xy):
            z = np.empty(xy.shape[:-1], complex)
            z.real, z.imag = xy[..., 0], xy[..., 1]
            return z

        is_reflex[at_vertex] = np.isin(key(vert[at_vertex]), key(np.asarray(reflex, float)))
    code = np.where(oblique, 2, 0)
    code = np.where(at_vertex & ~is_reflex & ~oblique, 3, code)
    return np.where(is_reflex, 1, code).astype(np.int8)


def height_comparison(lat, z_c: int, height=None) -> dict:
    """Compare a lattice pile (default: the exact maximal pile) with :math:`z_c d_1` and :math:`z_c d_2`.

    Parameters
    ----------
    lat : compare.Lattice
        The base and its lattice (mask, centres, exact distances, built once).
    z_c : int
    height : ndarray, optional
        A lattice pile (grains) on ``lat.mask``; default ``lat.full_pile(z_c)``.

    Returns
    -------
    dict
        Scalars ``height_linf_l1``, ``height_linf_l1_offset`` (after the half-site shift),
        ``height_linf_l2``, ``height_mean_l2``, ``l2_excess_in_wedges_and_oblique`` (fraction of
        the excess's sum located there; NaN when there is no excess), ``l2_excess_max_axis`` (largest excess on axis-edge
        sites), per-region maxima ``l2_excess_max_<region>``; and maps ``delta_l1``,
        ``delta_l2``, ``region`` (NaN / -1 off the base), ``mask``, ``height``.
    """
    mask = lat.mask
    if height is None:
        height = lat.full_pile(z_c)
    h = np.asarray(height, dtype=float)
    if h.shape != mask.shape:
        raise InputError(f"height {h.shape} and mask {mask.shape} differ in shape")
    L, size = float(lat.size), lat.size
    hv = h[mask]
    e1 = hv - z_c * L * lat.distance_l1
    e2 = hv - z_c * L * lat.distance_l2
    excess = e2 - e1
    reg = lat.region
    out = {
        "size": int(size),
        "z_c": int(z_c),
        "height_linf_l1": float(np.abs(e1).max()),
        "height_linf_l1_offset": float(np.abs(e1 - 0.5 * z_c).max()),
        "height_linf_l2": float(np.abs(e2).max()),
        "height_mean_l2": float(np.abs(e2).mean()),
    }
    total = float(excess.sum())
    # No excess anywhere (e.g. the square, d_1 = d_2 at every centre): the fraction is undefined,
    # NaN, not a pass-looking 1.
    out["l2_excess_in_wedges_and_oblique"] = (float(excess[(reg == 1) | (reg == 2)].sum() / total) if total > 0
                                              else float("nan"))
    for code, name in enumerate(REGIONS):
        sel = reg == code
        out[f"l2_excess_max_{name.replace(' ', '_')}"] = float(excess[sel].max()) if sel.any() else 0.0
        out[f"sites_{name.replace(' ', '_')}"] = int(sel.sum())
    out["l2_excess_max_axis"] = out["l2_excess_max_axis_edge"]

    out["delta_l1"] = lat.on_base(e1, np.nan)
    out["delta_l2"] = lat.on_base(e2, np.nan)
    out["region"] = lat.on_base(reg, np.int8(-1))
    out["mask"] = mask
    out["height"] = np.asarray(height)
    return out


def height_convergence(lattices, z_c: int) -> dict:
    """Continuum-unit errors :math:`\\max|h a - z_c d_1|` of the full pile over ``lattices``, and the order.

    ``lattices``: :class:`compare.Lattice` values of one base at several sizes.

    Returns
    -------
    dict
        ``sizes``, ``spacing``, ``linf_l1`` (continuum height units), ``linf_l1_grains``,
        ``order`` (fitted slope of log error against log spacing; 1 is :math:`O(1/L)`).
    """
    from continuum.convergence import fit_order

    sizes = [lat.size for lat in lattices]
    g = [height_comparison(lat, z_c)["height_linf_l1"] for lat in lattices]
    a = [1.0 / s for s in sizes]
    err = [gi * ai for gi, ai in zip(g, a)]
    return {"sizes": sizes, "spacing": a, "linf_l1": err, "linf_l1_grains": g, "order": fit_order(a, err)[0]}
