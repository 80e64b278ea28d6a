"""The pictures the commands write beside their numbers: lattice top views, the FEM pile, the exact distance.

Every height map has the base's perimeter drawn on it and every categorical image a legend;
arrays indexed ``[i, j]`` with ``i`` along x are drawn transposed with ``origin="lower"`` (x to the
right, y up). The format follows the file name's suffix (:data:`FORMATS`).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

__all__ = ["FORMATS", "TOP_COLOURS", "draw_perimeter", "plot_distance", "plot_pile", "plot_top", "save"]

#: Picture formats accepted wherever a picture is written: raster PNG, vector SVG and PDF.
FORMATS = (".png", ".svg", ".pdf")

#: Colours of the binary top view: (label, colour) per code 0 off base, 1 bare base, 2 species 1, 3 species 2.
TOP_COLOURS = (("off the base (sink)", "0.55"), ("bare base", "white"), ("species 1 on top", "#5b3a1a"),
               ("species 2 on top", "#f0e0b0"))


def _figure(figsize):
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, dpi=120, layout="constrained")


def save(fig, path: str | os.PathLike) -> None:
    """Save ``fig`` in the format of ``path``'s suffix (one of :data:`FORMATS`)."""
    p = Path(path)
    if p.suffix.lower() not in FORMATS:
        from meshes.errors import InputError

        raise InputError(f"picture {str(p)!r}: expected a name ending in {', '.join(FORMATS)}")
    from compare.figures import save_png_or_other

    save_png_or_other(fig, p)


def draw_perimeter(ax, base, color: str = "k", lw: float = 1.0, label: str | None = "perimeter") -> None:
    """The base's rings as closed lines (shell and holes), labelled once for a legend."""
    for n, r in enumerate(base.rings):
        c = np.vstack([r, r[:1]])
        ax.plot(c[:, 0], c[:, 1], color=color, lw=lw, label=label if n == 0 else None)


def _legend_below(ax, handles=None):
    handles = handles if handles is not None else ax.get_legend_handles_labels()[0]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=7, frameon=False,
              ncol=min(3, len(handles)))


def _extent(shape, size):
    return (0, shape[0] / size, 0, shape[1] / size)


#: Sites drawn along a side of a top view at most (the rest is finer than the picture's pixels).
PLOT_SITES = 640


def plot_top(path, base, height, mask, top_species=None, title: str = "") -> None:
    """Top view of a lattice pile: heights (a colour bar), or the top species (a legend), with the perimeter.

    ``height``, ``mask`` and ``top_species`` are ``[i, j]`` arrays of an ``L x L`` lattice over the
    unit box; ``top_species`` is 0 (bare), 1 or 2.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    mask = np.asarray(mask, bool)
    size = max(mask.shape)
    ext = _extent(mask.shape, size)
    # The axes are about 540 pixels wide: every k-th site (views, no copy) draws the same picture
    # as all of them, without matplotlib's float64 copies of a full-size field (memory per site).
    k = max(1, -(-size // PLOT_SITES))
    height, mask = np.asarray(height)[::k, ::k], mask[::k, ::k]
    top_species = None if top_species is None else np.asarray(top_species)[::k, ::k]
    fig = _figure((6.4, 5.6))
    ax = fig.add_subplot()
    if top_species is None:
        ax.set_facecolor(TOP_COLOURS[0][1])
        im = ax.imshow(np.ma.masked_where(~mask, height).T, origin="lower", extent=ext, cmap="viridis",
                       interpolation="nearest")
        fig.colorbar(im, ax=ax, shrink=0.8, label="height (grains)")
        handles = [Patch(facecolor=TOP_COLOURS[0][1], label=TOP_COLOURS[0][0])]
    else:
        code = np.where(mask, np.asarray(top_species).astype(int) + 1, 0)
        ax.imshow(code.T, origin="lower", extent=ext, interpolation="nearest", vmin=0, vmax=3,
                  cmap=ListedColormap([c for _, c in TOP_COLOURS]))
        handles = [Patch(facecolor=c, edgecolor="0.3", lw=0.5, label=lab) for lab, c in TOP_COLOURS]
    draw_perimeter(ax, base, color="tab:red", lw=0.9)
    handles += ax.get_legend_handles_labels()[0]
    _legend_below(ax, handles)
    ax.set_xlim(-0.01, ext[1] + 0.01)
    ax.set_ylim(-0.01, ext[3] + 0.01)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=8)
    ax.set_xlabel("x (base units)")
    ax.set_ylabel("y (base units)")
    save(fig, path)


def _finish_map(fig, ax, base, title: str, path) -> None:
    """Perimeter, legend below, equal axes, title, save: how every map of a base ends."""
    draw_perimeter(ax, base, lw=1.0)
    _legend_below(ax)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=8)
    save(fig, path)


def plot_pile(path, sol, base, ridges=None, title: str = "") -> None:
    """A FEM pile: nodal heights on the triangles (colour bar), the FEM ridges, the mesh outline, the perimeter."""
    fig = _figure((6.4, 5.6))
    ax = fig.add_subplot()
    p, t = sol.mesh.p, sol.mesh.t
    tc = ax.tripcolor(p[0], p[1], t.T, sol.h, shading="gouraud", cmap="YlOrBr")
    fig.colorbar(tc, ax=ax, shrink=0.8, label=f"height h (base units), k = {sol.k:g}")
    ax.triplot(p[0], p[1], t.T, color="0.35", lw=0.15, alpha=0.6)
    ax.plot([], [], color="0.35", lw=0.6, label=f"mesh ({sol.nodes} nodes, {t.shape[1]} elements)")
    for n, r in enumerate(ridges.ridges if ridges is not None else ()):
        ax.plot(r.points[:, 0], r.points[:, 1], color="tab:blue", lw=1.2, label="FEM ridges" if n == 0 else None)
    _finish_map(fig, ax, base, title, path)


def plot_distance(path, base, x, y, distance, ridges=(), title: str = "") -> None:
    """The exact distance ``distance[i, j]`` at ``(x[i], y[j])`` (NaN off the base), exact ridges, perimeter."""
    fig = _figure((6.4, 5.6))
    ax = fig.add_subplot()
    d = np.ma.masked_invalid(np.asarray(distance, float)).T
    dx = x[1] - x[0] if len(x) > 1 else 1.0
    ext = (x[0] - dx / 2, x[-1] + dx / 2, y[0] - dx / 2, y[-1] + dx / 2)
    im = ax.imshow(d, origin="lower", extent=ext, cmap="YlOrBr", interpolation="nearest")
    fig.colorbar(im, ax=ax, shrink=0.8, label="distance to the boundary (base units)")
    for n, r in enumerate(ridges):
        ax.plot(r.points[:, 0], r.points[:, 1], color="tab:blue", lw=0.8, label="exact ridges" if n == 0 else None)
    _finish_map(fig, ax, base, title, path)
