"""``sandpile mesh SPEC --h H [--refine] --out mesh.msh``: a Gmsh triangle mesh of a base."""

from __future__ import annotations

import os
import shutil
import sys
import time
from pathlib import Path

from compare.cli._args import add_out_file, check_mesh_options, positive_float

__all__ = ["register", "run"]



def register(subparsers) -> None:
    p = subparsers.add_parser("mesh", help="mesh a base with Gmsh; write a .msh 4.1 file",
                              description="Triangle mesh of a base (cached by base and options); prints the "
                              "element count and quality.")
    p.add_argument("spec", metavar="SPEC", help="the base, e.g. vicsek:4 ('sandpile bases list')")
    p.add_argument("--h", type=positive_float, required=True, metavar="H", help="target edge length in base units (the longer side is 1)")
    p.add_argument("--refine", action="store_true", help="refine near the reflex corners")
    p.add_argument("--h-min", type=positive_float, default=None, metavar="H", help="edge length at the reflex corners, with --refine (default H/8)")
    add_out_file(p, ".msh", "output .msh file (Gmsh 4.1)", required=True, metavar="MSH")
    p.set_defaults(func=run)


def _pinch_nodes(mesh, pinches):
    """How many pinches are one mesh node with triangles of both wedges on it, and the smallest
    triangle angle at those nodes (degrees).

    A node's wedges are the connected components of its link (the edge opposite the node in
    each of its triangles): one at a boundary vertex, two at a pinch shared by both sides.
    """
    import numpy as np
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    p, tri = mesh.p.T, mesh.t.T
    shared, angles = 0, [180.0]
    for x in pinches:
        nodes = np.flatnonzero(np.hypot(*(p - x).T) < 1e-12)
        if len(nodes) != 1:
            continue
        around = tri[(tri == nodes[0]).any(axis=1)]
        link = np.array([[v for v in t if v != nodes[0]] for t in around])
        ids, pairs = np.unique(link, return_inverse=True)
        pairs = pairs.reshape(-1, 2)
        g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(ids), len(ids)))
        shared += connected_components(g, directed=False)[0] >= 2
        a = p[around]
        for k in range(3):
            u, v = a[:, (k + 1) % 3] - a[:, k], a[:, (k + 2) % 3] - a[:, k]
            cos = (u * v).sum(1) / np.hypot(*u.T) / np.hypot(*v.T)
            angles.append(np.degrees(np.arccos(np.clip(cos, -1, 1))).min())
    return shared, min(angles)


def run(args) -> int:
    import meshes

    out = Path(args.out)
    if out.suffix.lower() != ".msh":
        raise meshes.InputError(f"--out {args.out!r}: expected a .msh file name")
    if out.is_dir():
        raise meshes.InputError(f"--out {args.out!r} is a folder")
    if args.h_min is not None and not args.refine:
        raise meshes.InputError("--h-min sets the size at the reflex corners: add --refine")
    base = meshes.parse_base(args.spec)
    check_mesh_options(base, args.h, args.refine, args.h_min)
    print(f"meshing {base.name} ({base.n_vertices} vertices) at h = {args.h:g}"
          + (" with corner refinement" if args.refine else "") + " ...", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    path = meshes.mesh_file(base, args.h, args.refine, h_min=args.h_min)
    from meshes.gmsh_mesh import warn_degenerate

    mt = meshes.read_msh(path)
    q = meshes.mesh_quality(mt)
    warn_degenerate(base, mt)  # one line on stderr with the angle (the CLI prints warnings so)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.partial")
    shutil.copyfile(path, tmp)
    os.replace(tmp, out)
    print(f"done in {time.perf_counter() - t0:.2f} s", file=sys.stderr)
    print(f"elements   {q['n_elements']}")
    print(f"nodes      {q['n_nodes']}")
    print(f"min angle  {q['min_angle']:.2f} deg")
    print(f"max angle  {q['max_angle']:.2f} deg")
    print(f"edge       {q['h_min']:.4g} .. {q['h_max']:.4g} (longest edge per triangle)")
    print(f"area       {q['area']:.10g} (polygon {base.area:.10g}, relative difference "
          f"{abs(q['area'] - base.area) / base.area:.1e})")
    if len(base.pinches):
        shared, angle = _pinch_nodes(mt, base.pinches)
        print(f"pinches    {shared} of {len(base.pinches)} are one mesh node shared by both sides; "
              f"min angle there {angle:.2f} deg")
    print(f"written    {out}")
    return 0
