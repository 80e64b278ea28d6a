"""The exact fast path: the largest stable pile on a mask, in O(sites)."""

from __future__ import annotations

import math

import numpy as np

from lattice import _kernels
from meshes.errors import InputError

__all__ = ["check_zc", "diagonal_threshold", "full_pile", "full_pile_padded", "pad"]


def check_zc(z_c, what: str = "z_c") -> int:
    """``z_c`` as a positive int, else :class:`~meshes.errors.InputError`."""
    if isinstance(z_c, bool):
        raise InputError(f"{what} must be a positive integer, got {z_c!r}")
    if isinstance(z_c, (float, np.floating)) and float(z_c).is_integer():
        z_c = int(z_c)
    if not isinstance(z_c, (int, np.integer)) or z_c <= 0:
        raise InputError(f"{what} must be a positive integer, got {z_c!r}")
    return int(z_c)


def diagonal_threshold(z: int) -> int:
    r"""The integer diagonal threshold :math:`\lfloor z\sqrt 2\rfloor` (exact, ``isqrt(2 z^2)``).

    Heights are integers, so the diagonal rule :math:`\Delta h \le z\sqrt2` is the same as
    :math:`\Delta h \le \lfloor z\sqrt2\rfloor`.
    """
    return math.isqrt(2 * int(z) * int(z))


def pad(mask: np.ndarray) -> np.ndarray:
    """A (L+2, L+2) uint8 sink grid: 1 on sinks (off-base sites and the border ring)."""
    m = np.asarray(mask, dtype=bool)
    sink = np.ones((m.shape[0] + 2, m.shape[1] + 2), np.uint8)
    sink[1:-1, 1:-1] = ~m
    return sink


def _check_mask(mask) -> np.ndarray:
    from lattice.masks import as_mask

    return as_mask(mask)


def full_pile(mask: np.ndarray, z_c: int, neighbours: int = 4) -> np.ndarray:
    r"""The largest stable pile on ``mask``: :math:`h = z_c\,d`, ``d`` the lattice distance to a sink.

    Every reachable state satisfies :math:`h_p - h_q \le w_{pq}` for neighbours ``p, q``
    (sinks at 0), with :math:`w = z_c` on orthogonal steps and, for ``neighbours=8``,
    :math:`w = \lfloor z_c\sqrt2\rfloor` on diagonal steps. So

    .. math:: h_p \le F_p = \min_{\text{paths } p \to \text{sink}} \sum w ,

    and ``F`` itself is stable and maximal. For 4 neighbours ``F = z_c`` times the taxicab
    distance to the nearest off-base site (the lattice outside the mask counts as sinks).
    Computed by a two-pass chamfer scan, O(sites). The chamfer also takes the diagonal steps
    the automaton lacks (through a corner point, :func:`lattice.masks.steps_grid`): harmless,
    as both ends of such a step have a sink as axis neighbour, so ``F <= z_c`` there already.

    Parameters
    ----------
    mask : ndarray of bool or of 0/1 integers, shape (L, M)
        True (1) on the base (``lattice.rasterise``).
    z_c : int
        Critical height difference, a positive integer.
    neighbours : {4, 8}

    Returns
    -------
    ndarray of int32, shape (L, M)
        Zero off the base.
    """
    out = full_pile_padded(mask, z_c, neighbours)
    n, m = out.shape[0] - 2, out.shape[1] - 2
    return _kernels.unpad_in_place(out)[: n * m].reshape(n, m)


def full_pile_padded(mask: np.ndarray, z_c: int, neighbours: int = 4) -> np.ndarray:
    """:func:`full_pile` on the padded (L+2, M+2) grid (0 on the sink ring), without the copy."""
    m = _check_mask(mask)
    z = check_zc(z_c)
    if neighbours not in (4, 8):
        raise InputError(f"neighbours must be 4 or 8, got {neighbours!r}")
    b = diagonal_threshold(z) if neighbours == 8 else 2 * z
    # int32 heights (4 bytes a site, not 8): the kernel sums in int64 and caps at ``big``.
    big = np.iinfo(np.int32).max
    out = np.empty((m.shape[0] + 2, m.shape[1] + 2), np.int32)
    _kernels.chamfer(pad(m), z, b, big, out)
    if out.max(initial=0) >= big:
        raise InputError(f"full pile overflows int32 heights (z_c={z}, lattice {m.shape})")
    return out
