"""``sandpile compare SPEC --size L --zc Z --out DIR``: the lattice against the continuum on one base."""

from __future__ import annotations

from compare.cli._args import add_budget, add_out_dir, nonneg_int

__all__ = ["register", "run"]


def register(subparsers) -> None:
    p = subparsers.add_parser("compare", help="compare the lattice pile with the continuum on one base",
                              description="Every lattice-against-continuum comparison for one base (heights, "
                              "ridges, FEM ridges, outflow): writes DIR/metrics.json, DIR/report.md and figures. "
                              "Progress on stderr.")
    p.add_argument("spec", metavar="SPEC",
                   help="the base: square, lshape, vicsek:2, minkowski:2, disk:64, ... ('sandpile bases list')")
    p.add_argument("--size", type=int, default=64, metavar="L",
                   help="lattice sites along the longer side, >= 4 (default 64)")
    p.add_argument("--zc", "--z-c", dest="zc", type=int, default=2, metavar="Z",
                   help="critical slope z_c in grains per site, a positive integer (default 2)")
    p.add_argument("--seed", type=nonneg_int, default=0, metavar="S", help="seed of the rain run (outflow) (default 0)")
    add_out_dir(p, "output folder (created; an earlier output of this command is replaced)", required=True)
    add_budget(p, "the comparison")
    p.set_defaults(func=run)


#: The most grains the outflow run may need (at least one move each: about 12 s at 85 M moves/s
#: in the best case, realistically minutes); a larger z_c or size is refused before any work.
MAX_OUTFLOW_GRAINS = 10**9


def _check_outflow_grains(base, size: int, z: int) -> None:
    """Refuse a comparison whose rain run cannot end: it fills the full pile, then loses a window."""
    import numpy as np

    import lattice
    from meshes.errors import InputError

    mask = lattice.rasterise(base, size)
    vol = int(lattice.full_pile(mask, z).sum(dtype=np.int64))
    need = vol + 21 * int(mask.sum())  # the window, then 20 grains per site of outflow (compare_base's default)
    if need > MAX_OUTFLOW_GRAINS:
        raise InputError(f"the outflow run needs at least {need:,} grains (the full pile at z_c = {z:,}, L = {size} "
                         f"holds {vol:,}), more than the limit {MAX_OUTFLOW_GRAINS:,}: lower --zc or --size")


def run(args) -> int:
    import sys

    import meshes
    from compare.compare_base import compare_base
    from compare.lattice_value import Lattice
    from compare.outputs import atomic_dir
    from lattice.full import check_zc
    from meshes.errors import InputError

    base = meshes.parse_base(args.spec)
    if args.size < 4:
        raise InputError(f"--size must be an integer >= 4, got {args.size}")
    z = check_zc(args.zc, "--zc")
    _check_outflow_grains(base, args.size, z)
    lat = Lattice(base, args.size)
    lat.mask  # a size too small for the base is refused here, before any output folder exists
    with atomic_dir(args.out, args.command_name, args.overwrite) as tmp:
        m = compare_base(lat, z, seed=args.seed, out_dir=tmp, progress=True)
    print(f"sandpile compare: {base.name} L={args.size} z_c={z}: height_linf_l1 {m['height_linf_l1']:.3g} grains, "
          f"ridge_hausdorff {m['ridge_hausdorff']:.3g} spacings, ridge_precision {m['ridge_precision']:.3f}, "
          f"ridge_recall {m['ridge_recall']:.3f}, outflow_correlation {m['outflow_correlation']:.3f} "
          f"(bins 1/{round(1 / m['bin_length'])} base units); "
          f"wrote {args.out}/metrics.json, report.md", file=sys.stderr)
    return 0
