"""Figures of the comparisons, drawn like the paper's: black perimeter, grey ridges, top views.

Every function draws into a new figure and saves it to ``path`` (PNG, or SVG / PDF by the
suffix); arrays indexed ``[i, j]`` with ``i`` along x are shown with x to the right and y up.
Every height map has the perimeter on it, every categorical image a legend.
"""

from __future__ import annotations

import numpy as np

from continuum.polylines import polyline_points

__all__ = [
    "DPI",
    "PNG_LEVEL",
    "plot_binary",
    "plot_convergence",
    "plot_height_difference",
    "plot_outflow",
    "plot_ridge_overlay",
    "plot_ridge_panels",
    "plot_screening",
    "save_png_or_other",
]

#: Resolution of every figure (dots per inch).
DPI = 150
#: zlib level of the PNGs (the image is opaque, so RGB). Measured on the 13 figures of
#: ``reproduce --quick``: level 1 writes 3 % more bytes than level 3 (1.08 against 1.05 MB) and
#: draws them in 11 % less CPU time (3.0 against 3.4 s, encoding included); level 3 was already as
#: small as matplotlib's RGBA PNGs at level 6.
PNG_LEVEL = 1


_LATTICE_GREY = "0.5"
_CONTINUUM = "tab:red"
_L2 = "tab:blue"


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _finish(plt, fig, path, title=""):
    """Title (if any), tight layout, save at :data:`DPI`, close: every figure ends the same way."""
    from matplotlib.layout_engine import TightLayoutEngine

    if title:
        fig.suptitle(title, fontsize=9)
    bottom = 0.07 if fig.legends else 0  # room for a figure legend below
    # Laid out at the dpi it is drawn at (text measured once, not at two dpi), and once: as the
    # figure's engine (fig.tight_layout) the layout would be run again by savefig.
    fig.set_dpi(DPI)
    # The suptitle's band: the tight layout leaves one by itself, but it places fixed-aspect axes
    # (maps) as if they filled their cells, so their (two-line) titles then run into the
    # suptitle; they get a band of their own. Plots with free aspect get none (it doubled).
    maps = any(ax.get_visible() and ax.get_aspect() != "auto" for ax in fig.axes)
    top = 1 - 0.4 / fig.get_figheight() if title and maps else 1
    TightLayoutEngine(rect=(0, bottom, 1, top)).execute(fig)
    save_png_or_other(fig, path)
    plt.close(fig)


def save_png_or_other(fig, path):
    """Save ``fig`` at its dpi: a PNG drawn once and written as RGB by PIL, other suffixes by savefig.

    One draw: a figure with a layout engine (constrained) is laid out inside it, where savefig
    would lay it out in a draw of its own first.
    """
    from pathlib import Path

    if Path(path).suffix.lower() != ".png":
        fig.savefig(path, dpi=fig.dpi, format=Path(path).suffix.lower()[1:])
        return
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image, PngImagePlugin

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    info = PngImagePlugin.PngInfo()
    info.add_text("Software", f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/")
    Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3]).save(
        path, format="png", compress_level=PNG_LEVEL, dpi=(fig.dpi, fig.dpi), pnginfo=info)


def _perimeter(ax, base, lw=1.2):
    from matplotlib.collections import LineCollection

    return ax.add_collection(LineCollection([np.vstack([r, r[:1]]) for r in base.rings], colors="k",
                                            linewidths=lw))


def _square_axes(ax):
    ax.set_aspect("equal")
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xticks([])
    ax.set_yticks([])


def _sites(ax, ridge_mask, size, color=_LATTICE_GREY):
    L = size
    img = np.ma.masked_where(~ridge_mask.T, np.ones(ridge_mask.T.shape))
    ax.imshow(img, origin="lower", extent=(0, ridge_mask.shape[0] / L, 0, ridge_mask.shape[1] / L),
              cmap=_single(color), vmin=0, vmax=1, interpolation="nearest")


def _single(color):
    from matplotlib.colors import ListedColormap

    return ListedColormap([color])


def _draw_ridge_panel(ax, base, ridge_mask, size, ridges, title, metrics=None, ridges_l2=None, height=None,
                      zoom=None, site_color=_LATTICE_GREY):
    if height is not None:
        h = np.ma.masked_where(np.asarray(height).T <= 0, np.asarray(height, float).T)
        ax.imshow(h, origin="lower", extent=(0, h.shape[1] / size, 0, h.shape[0] / size), cmap="Oranges",
                  interpolation="nearest", alpha=0.6)
    if ridge_mask is not None:
        _sites(ax, ridge_mask, size, site_color)
    from matplotlib.collections import LineCollection

    for rr, color, ls, lw in ((ridges_l2, _L2, ":", 0.9), (ridges, _CONTINUUM, "-", 0.45)):
        pts = [polyline_points(r) for r in rr or ()]
        # One collection per network: a fractal has hundreds of polylines, one Line2D each is slow.
        lines = [p for p in pts if len(p) > 1]
        dots = np.array([p[0] for p in pts if len(p) == 1]).reshape(-1, 2)
        if lines:
            ax.add_collection(LineCollection(lines, colors=color, linewidths=lw, linestyles=ls))
        if len(dots):
            ax.plot(dots[:, 0], dots[:, 1], "o", color=color, ms=3, ls="none")
    _perimeter(ax, base)
    _square_axes(ax)
    if zoom is not None:
        ax.set_xlim(*zoom[0])
        ax.set_ylim(*zoom[1])
    if metrics:
        title += "\n" + ", ".join(f"{k} {v:.2f}" for k, v in metrics.items())
    ax.set_title(title, fontsize=8)


def _ridge_legend(fig, plt, panels):
    """One legend below the figure for the ridge panels' categories (only those drawn)."""
    from matplotlib.patches import Patch

    h = []
    if any(p.get("height") is not None for p in panels):
        h.append(Patch(facecolor="#fdae6b", label="lattice pile (height)"))
    greys = list(dict.fromkeys(p.get("site_color", _LATTICE_GREY) for p in panels if p.get("ridge_mask") is not None))
    if greys:
        label = "lattice ridge sites" + (" (a grey per panel)" if len(greys) > 1 else "")
        h.append(Patch(facecolor=greys[0], label=label))
    h.append(plt.Line2D([], [], color=_CONTINUUM, lw=0.8, label="exact l1 ridges"))
    if any(p.get("ridges_l2") for p in panels):
        h.append(plt.Line2D([], [], color=_L2, lw=0.9, ls=":", label="exact l2 medial axis"))
    h.append(plt.Line2D([], [], color="k", lw=1.2, label="perimeter"))
    fig.legend(handles=h, loc="lower center", ncol=len(h), fontsize=7, frameon=False)


def plot_ridge_overlay(path, base, ridge_mask, size, ridges, title="", metrics=None, ridges_l2=None):
    """One base: lattice ridge sites (grey squares), exact l1 ridges (red), l2 (blue dotted), perimeter black."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.6, 5.6))
    _draw_ridge_panel(ax, base, ridge_mask, size, ridges, title, metrics, ridges_l2)
    _ridge_legend(fig, plt, [{"ridge_mask": ridge_mask, "ridges_l2": ridges_l2}])
    _finish(plt, fig, path)


def plot_ridge_panels(path, panels, suptitle=""):
    """Several bases side by side; ``panels`` is a list of dicts with the arguments of one panel."""
    plt = _plt()
    n = len(panels)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.9))
    for ax, p, letter in zip(np.atleast_1d(axes), panels, "abcdefgh"):
        _draw_ridge_panel(ax, p["base"], p["ridge_mask"], p["size"], p["ridges"], f"({letter}) {p['title']}",
                          p.get("metrics"), p.get("ridges_l2"), p.get("height"), p.get("zoom"),
                          p.get("site_color", _LATTICE_GREY))
    _ridge_legend(fig, plt, panels)
    _finish(plt, fig, path, suptitle)


def plot_height_difference(path, base, comparison, size, title=""):
    """Maps of the lattice pile minus z_c L d_1 and minus z_c L d_2 (grains)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.2))
    ext = (0, comparison["mask"].shape[0] / size, 0, comparison["mask"].shape[1] / size)
    for ax, key, label in zip(axes, ("delta_l1", "delta_l2"), ("h - z_c L d_1", "h - z_c L d_2")):
        d = comparison[key]
        # A light colour map (low values pale) so the black perimeter shows on every site.
        im = ax.imshow(np.ma.masked_invalid(d.T), origin="lower", extent=ext, cmap="YlOrBr", interpolation="nearest")
        _perimeter(ax, base, lw=0.8)
        _square_axes(ax)
        ax.set_facecolor("0.8")
        ax.set_title(f"{label} (grains), max {np.nanmax(np.abs(d)):.2f}", fontsize=9)
        fig.colorbar(im, ax=ax, shrink=0.8)
    from matplotlib.patches import Patch

    fig.legend(handles=[Patch(facecolor="0.8", label="off the base"), plt.Line2D([], [], color="k", lw=0.8,
                                                                                 label="perimeter")],
               loc="lower center", ncol=2, fontsize=7, frameon=False)
    _finish(plt, fig, path, title)


def plot_outflow(path, comparisons, title=""):
    """Outflow fraction per perimeter bin: lattice against the continuum prediction, one row per base."""
    plt = _plt()
    n = len(comparisons)
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.2 * n), squeeze=False)
    for ax, (name, o) in zip(axes[:, 0], comparisons):
        x = o["edges"][:-1]  # bin b is centred at edges[b] (compare.outflow.bin_centres)
        ax.step(x, o["lattice"], where="mid", color="k", lw=0.8, label="lattice (steady rain)")
        ax.step(x, o["continuum"], where="mid", color=_CONTINUUM, lw=0.8, label="continuum (normal rays, corner atoms)")
        bins = f" (bins 1/{round(1 / o['bin_length'])} base units)" if o.get("bin_length") else ""
        ax.set_title(f"{name}: correlation {o['outflow_correlation']:.3f}{bins}, L1 {o['outflow_l1']:.3f}, "
                     f"KS {o['outflow_ks']:.3f}", fontsize=8)
        ax.set_ylabel("fraction per bin", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[-1, 0].set_xlabel("perimeter coordinate s (base units)", fontsize=8)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    _finish(plt, fig, path, title)


def plot_screening(path, studies, cone=None, title=""):
    """Active perimeter fraction and footprint against z_c at fixed sand per site, one line per base.

    ``studies``: :func:`compare.screening.screening_study` results (mean and ``*_std`` over seeds),
    read at their last grains per site, drawn with error bars of one standard deviation.
    ``cone``: a list of ``(label, cone_comparison result)`` sharing one cone, drawn as sections
    through the source.
    """
    plt = _plt()
    fig, axes = plt.subplots(1, 3 if cone else 2, figsize=(12.5 if cone else 8.5, 3.8))
    for st, marker in zip(studies, "osd^v<>"):
        z = np.array(st["zcs"])
        label = f"{st['base']} (L={st['size']})"
        for ax, key in zip(axes[:2], ("active_fraction", "footprint_fraction")):
            m = np.array(st[key])[:, -1]
            e = np.nan_to_num(np.array(st[f"{key}_std"])[:, -1])
            ax.errorbar(z, m, yerr=e, marker=marker, ms=4, capsize=3, lw=1, label=label)
    g = studies[0]["grains_per_site"][-1] if studies else 0
    for ax, lab in zip(axes[:2], ("active perimeter fraction", "footprint / base sites")):
        ax.set_xlabel(f"z_c (centre source, {g:g} grains per base site)", fontsize=8)
        ax.set_ylabel(lab, fontsize=8)
        ax.set_ylim(0, 1.02)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    if cone:
        c = cone[0][1]["cone"]
        i0, j0 = np.unravel_index(int(np.argmax(c)), c.shape)
        # The diagonal through the apex: where the l1 cone (a diamond) and a rounder pile differ most.
        k = np.arange(-min(i0, j0), min(c.shape[0] - i0, c.shape[1] - j0))
        for (label, cc), color in zip(cone, ("k", "tab:green", "tab:purple")):
            axes[2].plot(k, cc["height"][i0 + k, j0 + k], "-", color=color, lw=1, label=label)
        axes[2].plot(k, c[i0 + k, j0 + k], "--", color=_CONTINUUM, lw=1, label="inscribed l1 cone")
        axes[2].set_xlabel("sites along the diagonal through the source", fontsize=8)
        axes[2].set_ylabel("height (grains)", fontsize=8)
        axes[2].legend(fontsize=6, loc="upper left")
        axes[2].tick_params(labelsize=7)
    _finish(plt, fig, path, title)


def plot_binary(path, base, example, size, title=""):
    """Top view of the species (species 1 dark, species 2 white, base grey) and a vertical section."""
    from matplotlib.colors import ListedColormap

    plt = _plt()
    top = example["top_species"].astype(float)
    mask = example["mask"]
    img = np.where(mask, np.where(top == 0, 1, np.where(top == 1, 2, 0)), np.nan)
    cmap = ListedColormap(["white", "0.85", "saddlebrown"])  # species 2, bare base, species 1
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), gridspec_kw={"width_ratios": [1, 1.3]})
    ext = (0, mask.shape[0] / size, 0, mask.shape[1] / size)
    axes[0].set_facecolor("0.3")
    axes[0].imshow(np.ma.masked_invalid(img.T), origin="lower", extent=ext, cmap=cmap, vmin=0, vmax=2,
                   interpolation="nearest")
    _perimeter(axes[0], base, lw=0.8)
    _square_axes(axes[0])
    cov = np.argwhere(np.asarray(example.get("height", top)) > 0)
    if len(cov):
        # Zoom on the pile: its bounding box, doubled about its centre (a centre-fed pile on a
        # fractal base covers a small part of it: the screening).
        lo, hi = cov.min(axis=0) / size, (cov.max(axis=0) + 1) / size
        mid, half = (lo + hi) / 2, np.maximum(hi - lo, 8 / size)
        axes[0].set_xlim(max(-0.02, mid[0] - half.max()), min(1.02, mid[0] + half.max()))
        axes[0].set_ylim(max(-0.02, mid[1] - half.max()), min(1.02, mid[1] + half.max()))
    y = (example["section_row"] + 0.5) / size
    axes[0].axhline(y, color="tab:blue", lw=0.6)
    axes[0].set_title("top view of the top species", fontsize=8)
    from matplotlib.patches import Patch

    fig.legend(handles=[Patch(facecolor="saddlebrown", label="species 1 (steeper, z11, z12; on top)"),
                        Patch(facecolor="white", edgecolor="0.5", lw=0.5, label="species 2"),
                        Patch(facecolor="0.85", label="bare base (no grain)"),
                        Patch(facecolor="0.3", label="off the base / empty"),
                        plt.Line2D([], [], color="k", lw=0.8, label="perimeter"),
                        plt.Line2D([], [], color="tab:blue", lw=0.6, label="row of the section")],
               loc="lower center", ncol=6, fontsize=7, frameon=False)
    sec = example["section"].astype(float)
    simg = np.where(sec == 0, np.nan, np.where(sec == 1, 2, 0))
    axes[1].imshow(np.ma.masked_invalid(simg.T), origin="lower", aspect="auto", cmap=cmap, vmin=0, vmax=2,
                   interpolation="nearest")
    axes[1].set_facecolor("0.3")
    cols = np.flatnonzero((sec > 0).any(axis=1))
    if len(cols):
        axes[1].set_xlim(cols[0] - 3, cols[-1] + 3)
    axes[1].set_xlabel("site i along the blue row", fontsize=8)
    axes[1].set_ylabel("grain layer", fontsize=8)
    axes[1].set_title("vertical section (stratification)", fontsize=8)
    _finish(plt, fig, path, title)


_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def _plain_log_formatter(**kw):
    """Log-axis labels as matplotlib's (10^-2, 6 x 10^-4, the same ones shown) in plain text.

    Unicode superscripts instead of mathtext: mathtext's parser costs about 0.2 s of CPU the first
    time it is used in a process, for a dozen tick labels.
    """
    import re

    from matplotlib.ticker import LogFormatterSciNotation

    class Plain(LogFormatterSciNotation):
        def set_locs(self, locs=None):
            super().set_locs(locs)
            # Within about a decade matplotlib labels 2, 3, 4 and 6 x 10^n; on a panel 3 inches
            # wide 3 and 4 x 10^n run into each other. 2 and 5 keep a label every half decade.
            if self._sublabels is not None and 1 < len(self._sublabels) < 10:
                self._sublabels = {1, 2, 5, 10}

        def __call__(self, x, pos=None):
            s = super().__call__(x, pos)
            m = re.fullmatch(r"\$\\mathdefault\{(.*)\}\$", s)
            if m is None:
                return s
            s = m.group(1).replace("\\times", "\u2009\u00d7\u2009")  # thin spaces, as mathtext sets them
            return re.sub(r"\^\{(-?\d+)\}", lambda e: e.group(1).translate(_SUPERSCRIPT), s)

    return Plain(**kw)


def plot_convergence(path, rows, title=""):
    """L-infinity error against solve time, one panel per study, one line per method (log-log).

    ``rows`` are :func:`continuum.convergence.convergence_study` rows of every study, each with
    ``base`` and ``mesh`` added (a study is one ``(base, norm, mesh)``; missing keys count as one
    study). Times exclude compilation (the study warms every method up first). Each point is
    labelled with its mesh size h at the first and last level.
    """
    plt = _plt()
    studies = list(dict.fromkeys((r.get("base", ""), r["norm"], r.get("mesh", "gmsh")) for r in rows))
    methods = sorted({r["method"] for r in rows})
    colours = {m: f"C{i}" for i, m in enumerate(methods)}
    ncol = min(4, len(studies))
    nrow = -(-len(studies) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.3 * ncol, 2.9 * nrow), squeeze=False)
    for ax, (base, norm, mesh) in zip(axes.ravel(), studies):
        sel = [r for r in rows if (r.get("base", ""), r["norm"], r.get("mesh", "gmsh")) == (base, norm, mesh)]
        for m in methods:
            rr = sorted((r for r in sel if r["method"] == m), key=lambda r: -r["h"])
            if not rr:
                continue
            t = [max(r.get("solve_seconds", r.get("seconds")), 1e-6) for r in rr]
            ax.loglog(t, [r["linf"] for r in rr], "o-", ms=3, color=colours[m], label=m)
            for r, x in ((rr[0], t[0]), (rr[-1], t[-1])):
                ax.annotate(f"h={r['h']:.3g}", (x, r["linf"]), fontsize=5, xytext=(2, 2), textcoords="offset points")
        ax.set_title(f"{base} {norm}, {mesh} mesh".strip(), fontsize=8)
        for axis in (ax.xaxis, ax.yaxis):  # after loglog, which sets the mathtext formatters
            axis.set_major_formatter(_plain_log_formatter())
            axis.set_minor_formatter(_plain_log_formatter(labelOnlyBase=False))
        ax.tick_params(which="both", labelsize=6)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes.ravel()[len(studies):]:
        ax.set_visible(False)
    for ax in axes[-1, :]:
        ax.set_xlabel("solve time (s), compilation excluded", fontsize=7)
    for ax in axes[:, 0]:
        ax.set_ylabel("linf error of h", fontsize=7)
    fig.legend(handles=[plt.Line2D([], [], color=colours[m], marker="o", ms=3, label=m) for m in methods],
               loc="lower center", ncol=len(methods), fontsize=7, frameon=False)
    _finish(plt, fig, path, title)
