"""``sandpile continuum exact SPEC --norm l2|l1 --grid N --out DIR``: the exact references on a grid.

Writes DIR/fields.npz (``x``, ``y`` and ``distance[i, j]`` at ``(x[i], y[j])``, the centres
of an N x N grid over the unit square, NaN off the base), DIR/ridges.geojson (the exact ridge
network with its junctions, end points and the valleys), DIR/distance.png (the distance, the ridges, the perimeter) and
DIR/summary.json.
"""

from __future__ import annotations

import argparse
import sys

from compare.cli._args import add_out_dir, positive_float

__all__ = ["register", "run"]

_MAX_GRID = 8192


def _grid(s: str) -> int:
    try:
        v = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {s!r}") from None
    if not 1 <= v <= _MAX_GRID:
        raise argparse.ArgumentTypeError(f"grid must be between 1 and {_MAX_GRID}, got {v}")
    return v


def _nonneg(s: str) -> float:
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {s!r}") from None
    if not (0 <= v < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {s!r}")
    return v


def _min_angle(s: str) -> float:
    v = _nonneg(s)
    if v >= 180:
        raise argparse.ArgumentTypeError(f"expected an angle in degrees in [0, 180), got {s!r}")
    return v


#: Exact ridges grow about as n^1.4 with the vertex count n (22 s at 50,000 vertices, issue 10's
#: measurement): beyond this many vertices the ridges would take more than about a minute.
MAX_RIDGE_VERTICES = 100_000


def _check_ridge_vertices(base) -> None:
    from meshes.errors import InputError

    n = base.n_vertices
    if n > MAX_RIDGE_VERTICES:
        raise InputError(f"{base.name!r} has {n:,} vertices: its exact ridges would take about "
                         f"{22 * (n / 50_000) ** 1.4:,.0f} s (growth n^1.4, 22 s at 50,000), more than the limit of "
                         f"{MAX_RIDGE_VERTICES:,} vertices: simplify the polygon")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "exact", help="exact distance on a grid and the exact ridge network; writes DIR/fields.npz, ridges.geojson, distance.png",
        description="Sample the exact boundary distance (closed form per segment) at the centres of an N x N grid "
        "over the unit square and write the exact ridge network (l2: segment Voronoi diagram; l1: concave kinks).")
    p.add_argument("spec", metavar="SPEC",
                   help="the base: square, lshape, vicsek:3, minkowski:3, file:PATH, ... ('sandpile bases list')")
    p.add_argument("--norm", choices=("l2", "l1"), default="l2",
                   help="l2 (default): Euclidean distance; l1: taxicab distance (the 4-neighbour lattice's limit)")
    p.add_argument("--grid", type=_grid, default=512, metavar="N", help=f"grid cells per side of the unit square, 1 .. {_MAX_GRID} (default 512)")
    p.add_argument("--k", type=positive_float, default=1.0, metavar="K",
                   help="slope k = tan(theta) for the ridge heights (default 1)")
    p.add_argument("--min-angle", type=_min_angle, default=0.0, metavar="DEG",
                   help="drop ridges across which grad d turns by at most DEG degrees (default 0: keep all)")
    add_out_dir(p, "output folder (created; an earlier output of this command is replaced)", required=True)
    p.set_defaults(func=run)


def run(args) -> int:
    import time

    import numpy as np
    import shapely

    import meshes
    from compare.outputs import atomic_dir, write_json
    from compare.views import plot_distance
    from continuum.exact_distance import exact_distance
    from continuum.exact_ridges import exact_ridges
    from continuum.geojson import network_nodes, write_geojson
    from continuum.valleys import valleys

    t_start = time.perf_counter()
    base = meshes.parse_base(args.spec)
    _check_ridge_vertices(base)
    n = args.grid
    c = (np.arange(n) + 0.5) / n
    X, Y = np.meshgrid(c, c, indexing="ij")
    print(f"continuum exact: {base.name}, {args.norm} distance at {n}x{n} points", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    d = exact_distance(base, np.stack([X, Y], axis=-1), args.norm)
    poly = base.to_shapely()
    shapely.prepare(poly)
    on = shapely.intersects_xy(poly, X, Y)  # the closed base: boundary points have d = 0
    d = np.where(on, d, np.nan)
    t_dist = time.perf_counter() - t0
    print(f"continuum exact: ridges ({args.norm})", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    ridges = exact_ridges(base, args.norm, min_angle=np.radians(args.min_angle))
    vs = valleys(base, args.norm)
    t_ridges = time.perf_counter() - t0
    junctions, endpoints = network_nodes(ridges)
    with atomic_dir(args.out, args.command_name, args.overwrite) as tmp:
        np.savez_compressed(tmp / "fields.npz", x=c, y=c, distance=d)
        plot_distance(tmp / "distance.png", base, c, c, d, ridges,
                      f"{base.name}: exact {args.norm} distance on a {n}x{n} grid, exact ridges")
        write_geojson(tmp / "ridges.geojson", ridges, k=args.k, valleys=vs,
                      properties={"base": base.name, "norm": args.norm, "k": args.k})
        write_json(tmp / "summary.json", {
            "base": base.name, "norm": args.norm, "grid": n, "k": args.k, "min_angle_deg": args.min_angle,
            "points_on_base": int(on.sum()), "max_distance": float(np.nanmax(d)) if on.any() else None,
            "ridges": len(ridges), "ridge_length": float(sum(r.length for r in ridges)),
            "junctions": len(junctions), "endpoints": len(endpoints), "valleys": len(vs),
            "distance_seconds": t_dist, "ridges_seconds": t_ridges, "seconds": time.perf_counter() - t_start,
        })
    print(f"continuum exact: {len(ridges)} ridges, {len(vs)} valleys -> {args.out}", file=sys.stderr)
    return 0
