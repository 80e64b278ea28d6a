r"""A lit view of a lattice pile, as a photograph of a sand pile shows it: hillshade and a 3-D surface.

Library: matplotlib (``matplotlib.colors.LightSource`` for the hillshade, ``mpl_toolkits.mplot3d``
for the oblique surface). It is already a dependency, renders headless with the Agg backend, and
a hillshade costs one image whatever the lattice size; pyvista (VTK) would add a large
dependency and an off-screen OpenGL context for one figure. An mplot3d surface draws one polygon
per cell, so it is drawn from a field of at most :data:`SURFACE_SIDE` cells per side; the
hillshade from at most :data:`MAX_SIDE` (``max_side``). Large lattices are downsampled by a
stride first (the pile is read, never copied whole: a strided view, then a small array), and
ridge sites are kept by a block maximum, so a one-site ridge survives the downsampling.

Colours: a single-species pile in sand colours by height, a binary pile by its top species
(species 1 brown, species 2 white, as the paper's Figures 3 and 6), bare base light grey,
off the base dark grey; ridge sites red. Light from the west (azimuth 270 degrees), 35 degrees
above the horizon. Heights in grains, one grain as high as a site is wide, times ``exaggeration``
(default :data:`EXAGGERATION`: a lattice slope of z_c = 2 grains per site would stand at 63
degrees, a photographed sand pile at 30-38).
"""

from __future__ import annotations

import numpy as np

__all__ = ["EXAGGERATION", "MAX_SIDE", "SURFACE_SIDE", "downsample_step", "pile_rgb", "plot_pile3d", "plot_pile3d_panels",
           "write_pile3d"]

#: Largest side (sites) of the field the hillshade is computed on.
MAX_SIDE = 1000
#: Vertical scale of the drawing: 0.35 puts the slope z_c = 2 at 35 degrees, a sand pile's angle of repose.
EXAGGERATION = 0.35
#: Largest side of the field the mplot3d surface is drawn from (one polygon per cell).
SURFACE_SIDE = 120

_SPECIES1 = np.array([0.55, 0.27, 0.07])  # saddlebrown
_SPECIES2 = np.array([0.96, 0.95, 0.92])
_BARE = np.array([0.82, 0.82, 0.82])
_OFF = np.array([0.30, 0.30, 0.30])
_RIDGE = np.array([0.85, 0.1, 0.1])


def downsample_step(shape, max_side: int = MAX_SIDE) -> int:
    """The stride that brings ``shape`` to at most ``max_side`` per side."""
    return max(1, -(-max(shape) // int(max_side)))


def _strided(a, step):
    # The centre site of each step x step block: a view, then one small copy.
    o = step // 2
    return np.ascontiguousarray(np.asarray(a)[o::step, o::step])


def _block_any(a, step):
    a = np.asarray(a, bool)
    if step == 1:
        return a.copy()
    n0, n1 = -(-a.shape[0] // step), -(-a.shape[1] // step)
    out = np.zeros((n0, n1), bool)
    for di in range(step):  # step^2 strided views, no full-size temporary
        for dj in range(step):
            v = a[di::step, dj::step]
            out[: v.shape[0], : v.shape[1]] |= v
    o = step // 2
    return out[: len(range(o, a.shape[0], step)), : len(range(o, a.shape[1], step))]


def pile_rgb(height, mask, *, top_species=None, ridges=None, step: int = 1, exaggeration: float = EXAGGERATION,
             azdeg: float = 270.0, altdeg: float = 35.0) -> tuple[np.ndarray, np.ndarray]:
    """The hillshaded RGB image (rows = y, for ``imshow(origin="lower")``) and the downsampled heights.

    Parameters
    ----------
    height, mask : ndarray, shape (L, M)
        Grains per site and the base, ``[i, j]`` with ``i`` along x (as ``lattice`` returns them).
    top_species : ndarray of uint8, optional
        0 bare, 1, 2: colour by the top grain instead of by height.
    ridges : ndarray of bool, optional
        Ridge sites, drawn red (kept by a block maximum when downsampling).
    step : int
        Stride of the downsampling (:func:`downsample_step`).
    """
    from matplotlib import colormaps
    from matplotlib.colors import LightSource

    h = _strided(height, step).astype(float)
    m = _strided(mask, step).astype(bool)
    if top_species is not None:
        t = _strided(top_species, step)
        rgb = np.where((t == 1)[..., None], _SPECIES1, _SPECIES2)
    else:
        top = max(float(h.max()), 1.0)
        rgb = colormaps["YlOrBr"](0.15 + 0.6 * h / top)[..., :3]
    rgb = np.where((m & (h > 0))[..., None], rgb, np.where(m[..., None], _BARE, _OFF))
    if ridges is not None:
        r = _block_any(ridges, step)[: h.shape[0], : h.shape[1]] & m
    # LightSource reads an image: rows from north to south, columns from west to east. Our arrays
    # are [x, y]: transpose, and flip the rows so that row 0 is the north (largest y).
    ls = LightSource(azdeg=azdeg, altdeg=altdeg)
    shaded = ls.shade_rgb(np.transpose(rgb, (1, 0, 2))[::-1], h.T[::-1], vert_exag=exaggeration, dx=step, dy=step,
                          blend_mode="soft")[::-1]
    if ridges is not None:  # drawn over the shading, so that they read on the dark side too
        shaded = np.where(r.T[..., None], _RIDGE, shaded)
    return shaded, h


def _draw(ax, p, max_side, exaggeration):
    mask = p["mask"]
    step = downsample_step(mask.shape, max_side)
    img, h = pile_rgb(p["height"], mask, top_species=p.get("top_species"), ridges=p.get("ridges"), step=step,
                      exaggeration=exaggeration)
    L = max(mask.shape)
    ax.imshow(img, origin="lower", extent=(0, mask.shape[0] / L, 0, mask.shape[1] / L), interpolation="nearest")
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(p.get("title", ""), fontsize=8)
    return step, h


def _surface(ax, p, exaggeration):
    """Oblique 3-D surface of the pile from a field of at most SURFACE_SIDE per side."""
    mask = p["mask"]
    step = downsample_step(mask.shape, SURFACE_SIDE)
    img, h = pile_rgb(p["height"], mask, top_species=p.get("top_species"), ridges=p.get("ridges"), step=step,
                      exaggeration=exaggeration)
    x, y = np.meshgrid(np.arange(h.shape[0]) * step, np.arange(h.shape[1]) * step, indexing="ij")
    surf = ax.plot_surface(x, y, h * exaggeration, color="k", rstride=1, cstride=1, linewidth=0, antialiased=False,
                           shade=False)
    # Cell (i, j) takes the colour of its corner (i, j), as plot_surface's facecolors would; given as
    # one array here (plot_surface converts a per-cell list one colour at a time: 44k calls here).
    fc = np.transpose(img, (1, 0, 2))[:-1, :-1].reshape(-1, 3)
    surf.set_facecolor(fc)
    surf.set_edgecolor(fc)
    # True proportions (heights times the exaggeration against the base's side), at least 5 %.
    ax.set_box_aspect((1, 1, max(0.05, float(h.max()) * exaggeration / (max(h.shape) * step))))
    ax.view_init(elev=35, azim=-60)
    ax.set_axis_off()
    ax.set_title(p.get("title", "") + " (3-D)", fontsize=8)


def plot_pile3d_panels(path, panels, title: str = "", *, max_side: int = MAX_SIDE,
                       exaggeration: float = EXAGGERATION,
                       surface: bool = True) -> dict:
    """Hillshaded panels side by side (and an oblique 3-D surface of the first), saved to ``path``.

    ``panels``: dicts with ``height``, ``mask`` and optionally ``top_species``, ``ridges``, ``title``.

    Returns
    -------
    dict
        ``step`` (downsampling stride of the first panel), ``shape`` (its drawn field), ``panels``.
    """
    from compare.figures import _finish, _plt

    plt = _plt()
    n = len(panels) + (1 if surface else 0)
    fig = plt.figure(figsize=(4.6 * n, 4.8))
    info = None
    for k, p in enumerate(panels):
        ax = fig.add_subplot(1, n, k + 1 + (1 if surface else 0))
        step, h = _draw(ax, p, max_side, exaggeration)
        if info is None:
            info = {"step": int(step), "shape": [int(h.shape[0]), int(h.shape[1])], "panels": len(panels)}
    if surface:
        _surface(fig.add_subplot(1, n, 1, projection="3d"), panels[0], exaggeration)
    _finish(plt, fig, path, title)
    return info


def plot_pile3d(path, height, mask, *, top_species=None, ridges=None, title: str = "",
                max_side: int = MAX_SIDE) -> dict:
    """One pile: its oblique 3-D surface and its hillshade (``pile3d.png`` of ``sandpile lattice``)."""
    return plot_pile3d_panels(path, [{"height": height, "mask": mask, "top_species": top_species, "ridges": ridges,
                                      "title": title}], max_side=max_side)


def write_pile3d(path, height, mask, *, top_species=None, title: str = "", max_side: int = MAX_SIDE) -> dict:
    """``pile3d.png`` of ``sandpile lattice run|full``: the lit view, with ridge sites on a single-species pile.

    The ridge sites (:func:`compare.lattice_ridges.ridge_sites`) are found on the field that is
    drawn: the whole pile up to ``max_side`` sites per side, else the downsampled one (so the
    memory stays that of a ``max_side``-square field; their positions are then those of the
    coarser pile's crests).
    """
    from compare.lattice_ridges import ridge_sites

    step = downsample_step(np.shape(mask), max_side)
    ridges = None
    if top_species is None:
        if step == 1:
            ridges = ridge_sites(height, mask)
        else:
            hs, ms = _strided(height, step), _strided(mask, step).astype(bool)
            ridges = np.zeros(np.shape(mask), bool)
            o = step // 2
            ridges[o::step, o::step] = ridge_sites(hs, ms)
    return plot_pile3d(path, height, mask, top_species=top_species, ridges=ridges, title=title, max_side=max_side)
