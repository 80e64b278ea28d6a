"""The built-in task kinds a plan may name: ``pile`` (the exact full pile), ``lattice``, ``continuum``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from compare.sweep.kinds import Kind, Param, base_spec, choice, positive_int

__all__ = ["KINDS", "run_pile"]


def run_pile(params: dict, seed, folder: Path) -> dict:
    """The largest stable pile ``lattice.full_pile`` on the rasterised base (deterministic).

    Writes ``height.npy``; observables: ``sites`` on the base, ``volume`` (grains),
    ``h_max`` and ``mean_distance`` :math:`= \\sum h / (z_c L N_\\text{sites})`, the mean
    lattice distance to the boundary in base units (taxicab for 4 neighbours).
    """
    import lattice
    from meshes import parse_base

    base = parse_base(params["base"])
    L, z = params["size"], params["z_c"]
    mask = lattice.rasterise(base, L)
    h = lattice.full_pile(mask, z, neighbours=params["neighbours"])
    np.save(folder / "height.npy", h)
    sites = int(mask.sum())
    volume = int(h.sum(dtype=np.int64))
    return {"sites": sites, "volume": volume, "h_max": int(h.max()), "mean_distance": volume / (z * L * sites)}


_PILE = Kind(
    name="pile",
    params={
        "base": Param(base_spec, axis=True, doc="base spec(s), e.g. 'vicsek:2'"),
        "size": Param(positive_int, axis=True, doc="lattice size(s) L"),
        "z_c": Param(positive_int, axis=True, doc="critical height difference(s)"),
        "neighbours": Param(choice(4, 8), default=4, axis=True, doc="4 or 8"),
    },
    run=run_pile,
    random=False,
    doc="the exact largest stable pile (lattice.full_pile)",
    label=("base", "size", "z_c"),
)

#: Kinds by name, in the order plans list them.
KINDS: dict[str, Kind] = {"pile": _PILE}
