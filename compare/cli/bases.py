"""``sandpile bases list|show``: the named families, and one base's numbers and picture."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from compare.cli._args import add_command, add_group, output_file
from compare.outputs import check_out_file
from compare.views import FORMATS
from meshes.export import BASE_FORMATS

#: What ``bases show --out`` writes: a picture, or the polygon itself.
_SUFFIXES = FORMATS + BASE_FORMATS

__all__ = ["register", "run"]


def register(subparsers) -> None:
    sub = add_group(subparsers, "bases", "list the base families, or show one base",
                    "The named families of bases and their properties.", ("list", "show"))
    add_command(sub, "list", run, "the families and their spec syntax",
                "Every base family with its spec syntax (SPEC of every other command) and an example.")
    sh = add_command(sub, "show", run, "print a base's numbers; draw or export it with --out",
                     "Print vertex counts, area, perimeter, reflex corners and dimensions; with "
                     "--out X.png|.svg|.pdf draw the polygon with its reflex corners marked, with "
                     "--out X.geojson|.wkt export the polygon (base units; 'file:X' reads it back).")
    sh.add_argument("spec", metavar="SPEC", help="the base, e.g. vicsek:3, minkowski:2, koch-quadratic:3:1/4, file:PATH")
    sh.add_argument("--out", metavar="FILE",
                    help="a picture (.png, .svg, .pdf) or the polygon (.geojson, .wkt) of the base")
    sh.add_argument("--overwrite", action="store_true", help="replace an existing --out file")


def _describe(base) -> list[str]:
    from meshes import box_counting_dimension

    fit = box_counting_dimension(base)
    straight = base.n_vertices - len(base.reflex_vertices) - len(base.convex_vertices)
    lines = [
        f"base            {base.name}",
        f"vertices        {base.n_vertices} ({len(base.reflex_vertices)} reflex, {len(base.convex_vertices)} convex"
        + (f", {straight} straight at pinches)" if straight else ")"),
        f"holes           {len(base.holes)}",
        f"pinches         {len(base.pinches)}" + ("" if not len(base.pinches) else
                                                " (points where the rings touch; holes closed off by touching)"),
        f"bounding box    {base.bounds[2]:.6g} x {base.bounds[3]:.6g} (longer side 1, lower-left at 0)",
        f"area            {base.area:.10g}",
        f"perimeter       {base.perimeter:.10g}",
        "similarity dim  " + ("-" if base.similarity_dimension is None else f"{base.similarity_dimension:.6f}"),
        f"box-count dim   {fit.describe()}",
        "integer form    " + ("none" if base.integer is None else f"denominator {base.integer.denominator}"),
    ]
    lines += [f"repair          {r}" for r in base.repairs]
    return lines


def _draw(base, out: Path) -> None:
    from matplotlib.figure import Figure
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MPath
    import numpy as np

    fig = Figure(figsize=(6.4, 6.4), dpi=150, layout="constrained")
    ax = fig.add_subplot()
    verts, codes = [], []
    for r in base.rings:
        verts += [*r, r[0]]
        codes += [MPath.MOVETO] + [MPath.LINETO] * (len(r) - 1) + [MPath.CLOSEPOLY]
    ax.add_patch(PathPatch(MPath(np.array(verts), codes), facecolor="#f2d9a6", edgecolor="#5b3a12",
                           linewidth=0.6 if base.n_vertices > 2000 else 1.0))
    rv = base.reflex_vertices
    if len(rv):
        size = float(np.clip(200 / np.sqrt(len(rv)), 1, 25))  # marker area in pt^2: smaller when crowded
        ax.scatter(rv[:, 0], rv[:, 1], s=size, color="#c0392b", zorder=3, linewidths=0,
                   label=f"reflex corners ({len(rv)})")
        ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    x0, y0, x1, y1 = base.bounds
    pad = 0.03
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    dim = "" if base.similarity_dimension is None else f", D = {base.similarity_dimension:.4f}"
    ax.set_title(f"{base.name}: {base.n_vertices} vertices, area {base.area:.4g}{dim}", fontsize=10)
    ax.tick_params(labelsize=8)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.partial")
    try:
        fig.savefig(tmp, format=out.suffix.lower()[1:])
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)


def run(args) -> int:
    import meshes

    if args.bases_command == "list":
        width = max(len(f.syntax) for f in meshes.FAMILIES)
        for f in meshes.FAMILIES:
            print(f"{f.syntax:<{width}}  {f.description}  (e.g. {f.example})")
        return 0
    out = Path(args.out) if args.out else None
    if out is not None:  # checked before anything is printed
        if out.suffix.lower() not in _SUFFIXES:
            raise meshes.InputError(f"--out {args.out!r}: expected a file name ending in {', '.join(_SUFFIXES)}")
        if out.is_dir():
            raise meshes.InputError(f"--out {args.out!r} is a folder")
        try:
            output_file(out.suffix.lower())(args.out)  # not below an existing file
        except argparse.ArgumentTypeError as exc:
            raise meshes.InputError(f"--out: {exc}") from None
        check_out_file(out, args.overwrite)  # someone's file of that name is never replaced silently
    base = meshes.parse_base(args.spec)
    print("\n".join(_describe(base)))
    if out is not None and out.suffix.lower() in BASE_FORMATS:
        out.parent.mkdir(parents=True, exist_ok=True)
        meshes.write_base(base, out)
        print(f"polygon         {out} (base units, not WGS84)")
    elif out is not None:
        _draw(base, out)
        print(f"picture         {out}")
    return 0
