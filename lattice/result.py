"""The outcome of a lattice run and the observables derived from it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lattice.masks import DIAGONALS, as_mask, steps_grid

__all__ = ["LatticeResult", "perimeter_sinks"]


def perimeter_sinks(mask: np.ndarray, neighbours: int = 4) -> np.ndarray:
    """Padded (L+2, M+2) bool grid of the sinks a grain can step onto: one step (that exists,
    :func:`lattice.masks.steps_grid`) from a base site."""
    m = np.pad(as_mask(mask), 1)
    near = np.zeros_like(m)
    for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        near |= np.roll(np.roll(m, di, 0), dj, 1)
    if neighbours == 8:
        ok = steps_grid(mask)
        for bit, (di, dj) in enumerate(DIAGONALS, 4):
            near |= np.roll(np.roll(m & (ok >> bit & 1).view(bool), di, 0), dj, 1)
    return near & ~m


@dataclass(eq=False)
class LatticeResult:
    """Final state and metrics of a run.

    Attributes
    ----------
    height : ndarray of int32, shape (L, M)
        Grain counts, ``height[i, j]`` at site centre ``((i+1/2)/L, (j+1/2)/L)``; 0 on sinks.
    mask : ndarray of bool, shape (L, M)
    outflow : ndarray of int64, shape (L+2, M+2)
        Grains lost on each sink, **padded**: ``outflow[i+1, j+1]`` is site ``(i, j)``; the
        outer ring holds the sinks beyond the lattice.
    params : dict
        Everything that defines the run (``z``, ``move``, ``neighbours``, ``source``, ``seed``, ...).
    grains_dropped, grains_lost, moves : int
    first_contact : int or None
        Grains dropped when the first grain was lost (None if none was lost).
    stop_reason : str
        ``"first-contact"``, ``"steady"``, ``"grains"``, ``"moves"`` or ``"seconds"``.
    seconds : float
        Wall time inside the rolling kernel (summed over resumed pieces; ``kernel_seconds`` in
        :meth:`metrics`). Numba caches the compiled kernel on disk, so compilation counts only
        in the very first run on a machine.
    series : dict of ndarray
        Sampled every ``params["series_every"]`` grains: ``grains``, ``volume``, ``footprint``,
        ``lost``, ``moves``.
    top_species, stack, stack_start : ndarray or None
        Binary runs only: species of each column's top grain (0 bare), the flat uint8 stack and
        ``stack_start`` (L, M) such that column ``(i, j)`` bottom to top is
        ``stack[stack_start[i, j] : stack_start[i, j] + height[i, j]]``.
    """

    height: np.ndarray
    mask: np.ndarray
    outflow: np.ndarray
    params: dict
    grains_dropped: int
    grains_lost: int
    moves: int
    first_contact: int | None
    stop_reason: str
    seconds: float
    series: dict = field(default_factory=dict)
    top_species: np.ndarray | None = None
    stack: np.ndarray | None = None
    stack_start: np.ndarray | None = None

    @property
    def grains_on_pile(self) -> int:
        return int(self.height.sum(dtype=np.int64))

    @property
    def volume(self) -> int:
        """Grains on the pile (one grain = one unit of volume)."""
        return self.grains_on_pile

    @property
    def footprint(self) -> int:
        """Number of base sites holding at least one grain."""
        return int(np.count_nonzero(self.height))

    @property
    def active_perimeter_fraction(self) -> float:
        """Fraction of the perimeter sinks (sinks next to a base site) that received outflow."""
        per = perimeter_sinks(self.mask, self.params["neighbours"])
        return float(np.count_nonzero(self.outflow[per]) / max(1, np.count_nonzero(per)))

    @property
    def moves_per_grain(self) -> float:
        return self.moves / max(1, self.grains_dropped)

    def column(self, i: int, j: int) -> np.ndarray:
        """Species of column ``(i, j)`` from bottom to top (binary runs)."""
        s = self.stack_start[i, j]
        return self.stack[s : s + self.height[i, j]]

    def section(self, j: int | None = None, *, i: int | None = None) -> np.ndarray:
        """Vertical section (uint8, 0 = empty) along row ``y = j`` (or column ``x = i``), shape (n, H)."""
        if (i is None) == (j is None):
            raise ValueError("give exactly one of j (a row) or i (a column)")
        sites = [(k, j) for k in range(self.height.shape[0])] if j is not None else [
            (i, k) for k in range(self.height.shape[1])
        ]
        H = max(1, int(max(self.height[s] for s in sites)))
        out = np.zeros((len(sites), H), np.uint8)
        for n, s in enumerate(sites):
            c = self.column(*s)
            out[n, : c.size] = c
        return out

    def species_profile(self) -> dict:
        """Species-1 fraction against the taxicab distance ``d`` (in sites) to the nearest sink.

        Returns ``d``, ``fraction_all`` (all grains of the columns at distance ``d``),
        ``fraction_top`` (top grains of the non-empty columns) and ``grains`` per ``d``.
        """
        from lattice.full import full_pile

        d = full_pile(self.mask, 1, 4)
        n1 = np.zeros(self.height.shape, np.int64)
        idx = self.stack_start.ravel()
        csum = np.concatenate([[0], np.cumsum(self.stack == 1, dtype=np.int64)])
        n1.ravel()[:] = csum[idx + self.height.ravel()] - csum[idx]
        dmax = int(d.max())
        tot = np.bincount(d[self.mask], self.height[self.mask], dmax + 1)
        one = np.bincount(d[self.mask], n1[self.mask], dmax + 1)
        occ = self.mask & (self.height > 0)
        top_n = np.bincount(d[occ], minlength=dmax + 1)
        top_1 = np.bincount(d[occ], (self.top_species[occ] == 1), dmax + 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            fa = np.where(tot > 0, one / np.maximum(tot, 1), np.nan)
            ft = np.where(top_n > 0, top_1 / np.maximum(top_n, 1), np.nan)
        return {"d": np.arange(1, dmax + 1), "fraction_all": fa[1:], "fraction_top": ft[1:], "grains": tot[1:].astype(np.int64)}

    def metrics(self) -> dict:
        """Every scalar observable, JSON-ready."""
        out = {
            "grains_dropped": int(self.grains_dropped),
            "grains_on_pile": self.grains_on_pile,
            "grains_lost": int(self.grains_lost),
            "volume": self.volume,
            "footprint": self.footprint,
            "base_sites": int(self.mask.sum()),
            "footprint_fraction": self.footprint / max(1, int(self.mask.sum())),
            "max_height": int(self.height.max(initial=0)),
            "moves": int(self.moves),
            "moves_per_grain": self.moves_per_grain,
            "first_contact": self.first_contact,
            "active_perimeter_fraction": self.active_perimeter_fraction,
            "stop_reason": self.stop_reason,
            "kernel_seconds": float(self.seconds),
            "moves_per_second": float(self.moves / self.seconds) if self.seconds > 0 else None,
        }
        if self.top_species is not None:
            occ = self.height > 0
            out["top_species1_fraction"] = float((self.top_species[occ] == 1).mean()) if occ.any() else None
            out["species1_fraction"] = float((self.stack_grains() == 1).mean()) if self.grains_on_pile else None
        return out

    def stack_grains(self) -> np.ndarray:
        """All grains on the pile (species), column after column."""
        idx = self.stack_start.ravel()
        hh = self.height.ravel()
        return np.concatenate([self.stack[s : s + n] for s, n in zip(idx, hh) if n]) if self.grains_on_pile else np.zeros(0, np.uint8)
