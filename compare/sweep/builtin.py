"""The built-in task kinds a plan may name: ``pile``, ``lattice``, ``binary`` and ``continuum``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from compare.sweep.kinds import (
    Kind,
    Param,
    base_spec,
    boolean,
    choice,
    fraction,
    non_negative_int,
    positive_float,
    positive_int,
)
from meshes.errors import InputError

__all__ = ["KINDS", "run_binary", "run_continuum", "run_lattice", "run_pile"]

#: Observables of ``LatticeResult.metrics()`` that are wall-clock timings: kept out of the
#: table, which must depend on the plan only (the record's ``elapsed_s`` has the time).
TIMINGS = ("kernel_seconds", "moves_per_second")
#: Seconds between checkpoints of a lattice task (a killed sweep resumes a task from its last one).
CHECKPOINT_EVERY = 20.0


def _where(where, check, *args):
    """``check(*args)``, its error prefixed with the plan location: the library's own rule, checked
    before anything runs."""
    try:
        return check(*args)
    except InputError as e:
        raise InputError(f"{where}: {e}") from None


def _source(value, where):
    from lattice.sources import source_point

    _where(where, source_point, value)
    return value


def _stop(value, where):
    from lattice.automaton import parse_stop

    _where(where, parse_stop, value)
    return value


def _mesh_h0(value, where):
    h0 = positive_float(value, where)
    if h0 > 1:
        raise InputError(f"{where}: mesh size {h0:g} exceeds the base's size 1 (bounding box longer side)")
    return h0


def _lattice_size(value, where):
    from lattice.memory import check_memory

    L = positive_int(value, where)
    _where(where, check_memory, L, "run")
    return L


def _zmatrix(value, where):
    if not isinstance(value, list) or len(value) != 4:
        raise InputError(f"{where}: expected 4 positive integers [z11, z12, z21, z22], got {value!r}")
    return [positive_int(v, f"{where}[{i}]") for i, v in enumerate(value)]


def run_pile(params: dict, seed, folder: Path, scratch: Path) -> dict:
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


def _lattice_files(res, folder: Path):
    np.save(folder / "height.npy", res.height)
    np.save(folder / "outflow.npy", res.outflow)
    if res.series:
        np.savez(folder / "series.npz", **res.series)
    if res.top_species is not None:
        np.save(folder / "top_species.npy", res.top_species)


def _lattice_options(params: dict, seed, scratch: Path) -> dict:
    # The checkpoint lives in the task's scratch folder, which survives a kill: a redone task
    # resumes from it (lattice.run checks that it belongs to the same parameters).
    ckpt = scratch / "checkpoint.npz"
    return dict(size=params["size"], source=params["source"], move=params["move"], neighbours=params["neighbours"],
                batch=params["batch"], stop=params["stop"], window=params["window"], max_moves=params["max_moves"],
                seed=seed, checkpoint=ckpt, checkpoint_every=params["checkpoint_every"])


def _metrics(res) -> dict:
    return {k: v for k, v in res.metrics().items() if k not in TIMINGS}


def run_lattice(params: dict, seed: int, folder: Path, scratch: Path) -> dict:
    """One single-species rolling-grain run, ``lattice.run``, seeded with the task's seed.

    Writes ``height.npy``, ``outflow.npy`` (padded) and ``series.npz``; observables are
    ``LatticeResult.metrics()`` without the timings (among them ``active_perimeter_fraction``).
    """
    import lattice
    from meshes import parse_base

    res = lattice.run(parse_base(params["base"]), params["z_c"], **_lattice_options(params, seed, scratch))
    _lattice_files(res, folder)
    return _metrics(res)


def run_binary(params: dict, seed: int, folder: Path, scratch: Path) -> dict:
    """One binary (Head-Rodgers) run, ``lattice.run_binary``; also writes ``top_species.npy``."""
    import lattice
    from meshes import parse_base

    res = lattice.run_binary(parse_base(params["base"]), params["z"], params["mix"],
                             **_lattice_options(params, seed, scratch))
    _lattice_files(res, folder)
    return _metrics(res)


def run_continuum(params: dict, seed, folder: Path, scratch: Path) -> dict:
    r"""One FEM solve of :math:`\|\nabla h\| = k` on a Gmsh mesh of size :math:`h_0 2^{-\text{level}}`.

    Writes ``h.npy`` (nodal heights) and ``nodes.npy``; observables: ``mesh_h``, ``nodes``,
    ``elements``, and the errors against the exact :math:`k\,d(x)` of
    :func:`continuum.fem_errors` (the one definition shared with ``continuum solve`` and
    ``convergence``): ``linf`` (nodes, edge midpoints, centroids), ``linf_nodes`` (nodes
    only), ``l2``.
    """
    import continuum
    import meshes

    base = meshes.parse_base(params["base"])
    h = params["h0"] * 0.5 ** params["level"]
    m = meshes.mesh(base, h, refine=params["refine"])
    sol = continuum.solve(m, params["norm"], params["k"], params["method"])
    nodes = np.asarray(m.p.T)
    err = continuum.fem_errors(sol, base)
    np.save(folder / "h.npy", sol.h)
    np.save(folder / "nodes.npy", nodes)
    return {"mesh_h": h, "nodes": int(nodes.shape[0]), "elements": int(m.t.shape[1]),
            "linf": err["linf"], "linf_nodes": err["linf_nodes"], "l2": err["l2"]}


def _lattice_params(**extra) -> dict:
    return {
        "base": Param(base_spec, axis=True, doc="base spec(s), e.g. 'vicsek:2'"),
        "size": Param(_lattice_size, axis=True, doc="lattice size(s) L"),
        **extra,
        "source": Param(_source, default="centre", axis=True, doc="centre, rain or point:X,Y"),
        "move": Param(choice("down-side", "down"), default="down-side", axis=True),
        "neighbours": Param(choice(4, 8), default=4, axis=True),
        "batch": Param(positive_int, default=1, axis=True, doc="grains per drop (the paper's N)"),
        "stop": Param(_stop, default="steady", axis=True, doc="steady, first-contact, budget or grains=G"),
        "window": Param(positive_int, default=None, doc="steady window in grains (default: base sites)"),
        "max_moves": Param(positive_int, default=None, doc="move budget"),
        "checkpoint_every": Param(positive_float, default=CHECKPOINT_EVERY, doc="seconds between checkpoints"),
    }


def _corner_rule(params: dict) -> int | None:
    """Revision 2 of the 8-neighbour automaton: a diagonal step needs one of its axis sites on the base."""
    return 2 if params["neighbours"] == 8 else None


_LATTICE = Kind(
    name="lattice",
    params=_lattice_params(z_c=Param(positive_int, axis=True, doc="critical height difference(s)")),
    run=run_lattice,
    doc="a single-species rolling-grain run (lattice.run)",
    label=("base", "size", "z_c", "source"),
    revision=_corner_rule,
)

_BINARY = Kind(
    name="binary",
    params=_lattice_params(
        z=Param(_zmatrix, default=[5, 4, 3, 3], doc="[z11, z12, z21, z22]"),
        mix=Param(fraction, default=0.5, axis=True, doc="probability of species 1"),
    ),
    run=run_binary,
    doc="a binary Head-Rodgers run (lattice.run_binary)",
    label=("base", "size", "mix"),
    revision=_corner_rule,
)

_CONTINUUM = Kind(
    name="continuum",
    params={
        "base": Param(base_spec, axis=True, doc="base spec(s)"),
        "level": Param(non_negative_int, default=0, axis=True, doc="mesh level: h = h0 / 2**level"),
        "h0": Param(_mesh_h0, default=0.1, doc="mesh size at level 0 (at most 1)"),
        "method": Param(choice("hopf-lax", "lp", "viscosity"), default="hopf-lax", axis=True),
        "norm": Param(choice("l2", "l1"), default="l2", axis=True),
        "k": Param(positive_float, default=1.0, doc="the slope bound tan(theta)"),
        "refine": Param(boolean, default=False, doc="refine the mesh at reflex corners"),
    },
    run=run_continuum,
    random=False,
    doc="one FEM solve against the exact distance (continuum.solve)",
    label=("base", "method", "norm", "level"),
)

_PILE = Kind(
    name="pile",
    params={
        "base": Param(base_spec, axis=True, doc="base spec(s), e.g. 'vicsek:2'"),
        "size": Param(_lattice_size, axis=True, doc="lattice size(s) L"),
        "z_c": Param(positive_int, axis=True, doc="critical height difference(s)"),
        "neighbours": Param(choice(4, 8), default=4, axis=True, doc="4 or 8"),
    },
    run=run_pile,
    random=False,
    doc="the exact largest stable pile (lattice.full_pile)",
    label=("base", "size", "z_c"),
)

#: Kinds by name, in the order plans list them.
KINDS: dict[str, Kind] = {"binary": _BINARY, "continuum": _CONTINUUM, "lattice": _LATTICE, "pile": _PILE}
