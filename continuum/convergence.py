"""Convergence studies: halve h level by level, measure error and time per method, fit orders."""

from __future__ import annotations

import sys
import time

import numpy as np

from meshes.coerce import as_base
from meshes.errors import InputError

__all__ = ["COLUMNS", "MESHES", "convergence_study", "fit_order", "fitted_orders", "markdown_table", "plot_error_vs_time"]

#: Columns of ``convergence.csv``, one row per method and level.
COLUMNS = ("method", "norm", "h", "nodes", "linf", "linf_nodes", "l2", "ridge_hausdorff", "solve_seconds")
#: Mesh kinds of :func:`convergence_study`.
MESHES = ("gmsh", "gmsh-valleys", "gmsh-kinks", "grid")


def convergence_study(base, norm: str = "l2", methods=("hopf-lax", "lp", "viscosity"), levels: int = 5,
                      h0: float = 0.1, refine: bool = False, k: float = 1.0, angle: float = 30.0,
                      ridges: bool = True, progress: bool = False, mesher=None,
                      max_nodes: dict | None = None, mesh: str = "gmsh", on_solve=None) -> list[dict]:
    """Rows of :data:`COLUMNS` for every method on meshes of size ``h0 / 2**level``.

    Parameters
    ----------
    base : meshes.Base, spec str or shapely.Polygon (see :func:`meshes.as_base`)
    norm : {"l2", "l1"}
    methods : sequence of str
        Routes of :func:`continuum.solve`.
    levels : int
        Number of meshes, ``h = h0, h0/2, ...``.
    h0 : float
        Coarsest target edge length.
    refine : bool
        Gmsh refinement at reflex corners (``meshes.mesh(..., refine=True)``).
    k : float
        Slope; errors are reported for h (so they scale with k).
    angle : float
        Ridge threshold in degrees, for the FEM ridges and the exact ones alike.
    ridges : bool
        Measure the ridge Hausdorff distance (NaN when False).
    progress : bool
        One line per solve on stderr.
    mesher : callable, optional
        ``mesher(base, h, refine) -> skfem.MeshTri``; default :func:`meshes.mesh`.
    max_nodes : dict, optional
        ``{method: n}``: skip that method's rows on meshes with more than n nodes (``lp``'s
        cost grows faster than linearly).
    mesh : {"gmsh", "gmsh-valleys", "gmsh-kinks", "grid"}
        ``"gmsh"``: :func:`meshes.mesh` (or ``mesher``). ``"gmsh-valleys"``: the same with the
        l1 valleys (:func:`continuum.l1_kinks.l1_valleys`) embedded as mesh edges, whatever
        ``norm`` (the l2 pile does not kink there, so it only matters for l1). ``"gmsh-kinks"``:
        the valleys and the axis-parallel l1 crests (:func:`continuum.l1_kinks.axis_crests`),
        the other kinks that run along l1 characteristics. ``"grid"``: :func:`meshes.grid_mesh`,
        the integer grid's cells cut by both diagonals, ``n = n0 * 2**level`` cells per unit
        with ``n0`` the smallest multiple of the base's denominator for which ``1/n0 <= h0``;
        the rows' ``h`` is then the cell side ``1/n``. Needs an integer, axis-parallel base
        and ``refine=False``.
    on_solve : callable, optional
        ``on_solve(level, method, sol)`` after each solve (e.g. to write the level's VTU), so the
        solutions need not be kept in memory.

    Returns
    -------
    list of dict
        ``solve_seconds`` is the solve time (meshing, error measurement and compilation excluded:
        :func:`continuum.warmup.warm_up` runs each method once, untimed, on a tiny mesh first;
        a solve under :data:`FAST_SOLVE` seconds is repeated and the fastest of :data:`REPEATS` counts). ``linf`` and
        ``linf_nodes`` are defined in :mod:`continuum.fem_error`.
    """
    base = as_base(base)
    from continuum.solve import METHODS

    if levels < 1:
        raise InputError(f"levels must be >= 1, got {levels}")
    for m in methods:
        if m not in METHODS:
            raise InputError(f"method {m!r} is not one of {', '.join(METHODS)}")
    sizes, mesher = _sizes_and_mesher(base, mesh, h0, levels, refine, mesher)
    rows = []
    for level, h in enumerate(sizes):
        msh = mesher(base, h, refine)
        for method in methods:
            where = f"  level {level + 1}/{levels} h={h:.4g} {method}"
            if max_nodes and msh.p.shape[1] > max_nodes.get(method, np.inf):
                if progress:
                    print(f"{where}: skipped ({msh.p.shape[1]} nodes > {max_nodes[method]})", file=sys.stderr,
                          flush=True)
                continue
            row, sol = _study_row(base, msh, h, norm, k, method, angle, ridges, on_solve, level)
            rows.append(row)
            if progress:
                print(f"{where}: {sol.nodes} nodes, linf {row['linf']:.3g}, {row['solve_seconds']:.2f} s",
                      file=sys.stderr, flush=True)
    return rows


def _sizes_and_mesher(base, mesh, h0, levels, refine, mesher):
    """The levels' edge lengths and the ``mesher(base, h, refine)`` of a mesh kind (see
    :func:`convergence_study`): kept apart so that the study loop reads the same for all kinds."""
    if mesh not in MESHES:
        raise InputError(f"mesh must be one of {', '.join(MESHES)}, got {mesh!r}")
    import meshes

    sizes = [h0 / 2**level for level in range(levels)]
    if mesh == "grid":
        if refine or mesher is not None:
            raise InputError("mesh='grid' takes neither refine nor mesher (the grid is uniform)")
        if base.integer is None:
            raise InputError(f"mesh='grid' needs a base with an integer form; {base.name!r} has none")
        d = int(base.integer.denominator)
        n0 = d * int(np.ceil(1.0 / (h0 * d) - 1e-9))
        sizes = [1.0 / (n0 * 2**level) for level in range(levels)]

        def mesher(b, h, r):
            return meshes.grid_mesh(b, int(round(1.0 / h)))
    elif mesh in ("gmsh-valleys", "gmsh-kinks"):
        from continuum.l1_kinks import axis_crests, l1_valleys

        if mesher is not None:
            raise InputError(f"mesh={mesh!r} takes no mesher (it calls meshes.mesh with embed=)")
        vs = l1_valleys(base)
        lines = [v.points for v in vs] + (axis_crests(base, valleys=vs) if mesh == "gmsh-kinks" else [])

        def mesher(b, h, r):
            return meshes.mesh(b, h, refine=r, embed=lines)
    elif mesher is None:

        def mesher(b, h, r):
            return meshes.mesh(b, h, refine=r)
    return sizes, mesher


def _study_row(base, msh, h, norm, k, method, angle, ridges, on_solve, level):
    """One solve of the study, timed apart from its warm-up and error measurement: ``(row, sol)``.
    ``on_solve`` sees the solution before its errors are measured."""
    from continuum.fem_error import fem_errors, ridge_hausdorff
    from continuum.fem_ridges import fem_ridges
    from continuum.solve import solve
    from continuum.warmup import warm_up

    warm_up(method, norm)  # compilation is not part of the timing
    sol, seconds = _timed_solve(solve, msh, norm, k, method)
    if on_solve is not None:
        on_solve(level, method, sol)
    err = fem_errors(sol, base)
    rh = float("nan")
    if ridges:
        rh = ridge_hausdorff(fem_ridges(sol, angle), base, norm, angle, step=h / 4)
    row = {"method": method, "norm": norm, "h": h, "nodes": sol.nodes, "linf": err["linf"],
           "linf_nodes": err["linf_nodes"], "l2": err["l2"], "ridge_hausdorff": rh, "solve_seconds": seconds}
    return row, sol


#: Solves faster than this are repeated (up to :data:`REPEATS` times in all) and the fastest
#: counts: on a shared machine a 1 ms solve was measured anywhere between 1.2 and 13.6 ms.
FAST_SOLVE = 0.05
REPEATS = 5


def _timed_solve(solve, msh, norm, k, method):
    best, sol = float("inf"), None
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        sol = solve(msh, norm, k, method)
        best = min(best, time.perf_counter() - t0)
        if best >= FAST_SOLVE:
            break
    return sol, best


def fit_order(h, err) -> tuple[float, float]:
    r"""Least-squares fit of :math:`\log \mathrm{err} = p \log h + \log C`: the order :math:`p` and :math:`C`.

    The one order fit of the project (convergence studies, lattice heights, sweeps, adaptivity).
    Raises :class:`~meshes.errors.InputError` unless there are two or more points, with distinct
    positive ``h`` and positive errors.
    """
    h, err = np.asarray(h, float).ravel(), np.asarray(err, float).ravel()
    if len(h) != len(err) or len(h) < 2 or not (np.all(h > 0) and np.all(err > 0)) or np.ptp(h) == 0:
        raise InputError("an order needs at least two distinct positive sizes with positive errors")
    p, c = np.polyfit(np.log(h), np.log(err), 1)
    return float(p), float(np.exp(c))


def fitted_orders(rows, x: str = "h") -> dict:
    """Per method, the least-squares slope of log(error) against log(``x``) for linf, l2, ridges.

    With ``x = "nodes"`` the slope is negative; an order in h is minus twice it in 2-D.
    """
    out = {}
    for method in dict.fromkeys(r["method"] for r in rows):
        sel = [r for r in rows if r["method"] == method]
        xs = np.array([r[x] for r in sel], dtype=float)
        fit = {}
        for col in ("linf", "linf_nodes", "l2", "ridge_hausdorff"):
            e = np.array([r[col] for r in sel], dtype=float)
            ok = np.isfinite(e) & (e > 0)
            usable = ok.sum() >= 2 and np.ptp(xs[ok]) > 0
            fit[col] = fit_order(xs[ok], e[ok])[0] if usable else float("nan")
        out[method] = fit
    return out


def markdown_table(rows, title: str = "") -> str:
    """The rows and the fitted orders (slope of log error against log h) as markdown."""
    lines = [f"## {title}", ""] if title else []
    lines += ["| method | norm | h | nodes | linf | linf_nodes | L2 | ridge Hausdorff | solve_seconds |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['method']} | {r['norm']} | {r['h']:.4g} | {r['nodes']} | {r['linf']:.3e} | "
                     f"{r['linf_nodes']:.3e} | {r['l2']:.3e} | {r['ridge_hausdorff']:.3e} | {r['solve_seconds']:.3f} |")
    lines += ["", "linf: max error over nodes, edge midpoints and centroids; linf_nodes: over nodes only; "
              "solve_seconds: solve time, compilation excluded (one untimed warm-up solve per method).", "",
              "Fitted orders (slope of log error against log h):", "",
              "| method | linf | linf_nodes | L2 | ridge Hausdorff |", "|---|---|---|---|---|"]
    for method, fit in fitted_orders(rows).items():
        lines.append(f"| {method} | {fit['linf']:.2f} | {fit['linf_nodes']:.2f} | {fit['l2']:.2f} | "
                     f"{fit['ridge_hausdorff']:.2f} |")
    return "\n".join(lines) + "\n"


def plot_error_vs_time(rows, path, title: str = "", extra: dict | None = None) -> None:
    """Log-log plot of the L∞ error against wall time, one line per method.

    ``extra`` maps a label to ``(seconds, errors)`` for curves from outside (e.g. scikit-fmm).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for method in dict.fromkeys(r["method"] for r in rows):
        sel = [r for r in rows if r["method"] == method]
        ax.loglog([max(r["solve_seconds"], 1e-6) for r in sel], [r["linf"] for r in sel], "o-", label=method)
    for label, (sec, err) in (extra or {}).items():
        ax.loglog(np.maximum(sec, 1e-6), err, "s--", label=label)
    ax.set_xlabel("solve time [s], compilation excluded (warm-up solve untimed)")
    ax.set_ylabel("L∞ error of h (linf: nodes, edge midpoints, centroids)")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)  # the format follows the suffix: .png, .svg, .pdf
    plt.close(fig)
