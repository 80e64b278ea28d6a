"""Generic Koch-type construction: an initiator polygon whose every edge is replaced by a generator.

The generator is a polyline from (0, 0) to (1, 0) on the unit segment. Applied to an edge
from :math:`a` to :math:`b` it maps a generator point :math:`(x, y)` to

.. math:: p = a + x\\,(b - a) + y\\,R(b - a), \\qquad R(u, v) = (v, -u),

i.e. positive :math:`y` points to the right of the edge's direction, which is **outward**
for a counter-clockwise initiator. Iterating ``levels`` times gives
``n_initiator * n_generator_segments**levels`` edges.

When the initiator is integer and the generator is rational with common denominator
:math:`q`, the whole construction runs in exact int64 arithmetic on the :math:`q^n` grid
(each level multiplies all coordinates by :math:`q`), which is what keeps fractal bases
exactly simple (see the pitfalls note: float sub-squares miss each other by one rounding).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from meshes.base import Base
from meshes.errors import InputError
from meshes.validate import MAX_INTEGER, check_vertex_budget, make_base

__all__ = ["generator_similarity_dimension", "iterate_generator", "koch_base"]


def _rational(generator) -> tuple[np.ndarray, int] | None:
    """Integer numerators and the common denominator of a generator, or None if not rational."""
    try:
        fr = [[Fraction(c) if not isinstance(c, float) else Fraction(c).limit_denominator(10**6) for c in p]
              for p in generator]
    except (TypeError, ValueError):
        return None
    for p, q in zip(fr, generator):
        for f, c in zip(p, q):
            if isinstance(c, float) and float(f) != c:
                return None
    den = 1
    for p in fr:
        for f in p:
            den = den * f.denominator // np.gcd(den, f.denominator)
    num = np.array([[int(f * den) for f in p] for p in fr], dtype=np.int64)
    return num, int(den)


def _check_generator(generator) -> np.ndarray:
    g = np.asarray(generator, dtype=float)
    if g.ndim != 2 or g.shape[1] != 2 or len(g) < 2:
        raise InputError(f"generator: expected a polyline of shape (k, 2) with k >= 2, got shape {g.shape}")
    if not np.isfinite(g).all():
        raise InputError("generator: NaN or infinite coordinate")
    if not (np.array_equal(g[0], [0.0, 0.0]) and np.array_equal(g[-1], [1.0, 0.0])):
        raise InputError(f"generator: must run from (0, 0) to (1, 0), got {tuple(g[0])} to {tuple(g[-1])}")
    if np.any(np.all(np.diff(g, axis=0) == 0, axis=1)):
        raise InputError("generator: has a zero-length segment")
    return g


def generator_similarity_dimension(generator) -> float:
    """Similarity dimension :math:`D` of a generator: the root of :math:`\\sum_i r_i^D = 1`.

    Parameters
    ----------
    generator : array_like, shape (k, 2)
        Polyline from (0, 0) to (1, 0); :math:`r_i` are its segment lengths.

    Returns
    -------
    float
        :math:`D \\ge 1` (a straight generator has :math:`D = 1`).
    """
    g = _check_generator(generator)
    r = np.hypot(*np.diff(g, axis=0).T)
    if np.any(r >= 1):
        raise InputError("generator: every segment must be shorter than the unit segment for a similarity dimension")
    if len(r) == 1:
        return 1.0
    f = lambda d: float(np.sum(r**d)) - 1.0  # noqa: E731 - decreasing in d
    hi = 2.0
    while f(hi) > 0:
        hi *= 2.0
    from scipy.optimize import brentq  # here: scipy.optimize alone costs 0.3 s to import

    return float(brentq(f, 0.0, hi, xtol=1e-14, rtol=1e-14))


def _step(ring: np.ndarray, gx: np.ndarray, gy: np.ndarray, scale) -> np.ndarray:
    a = ring * scale
    d = np.roll(ring, -1, axis=0) - ring
    rd = np.stack([d[:, 1], -d[:, 0]], axis=1)
    # new points of each edge except its end (the next edge's start)
    pts = a[:, None, :] + gx[None, :-1, None] * d[:, None, :] + gy[None, :-1, None] * rd[:, None, :]
    return pts.reshape(-1, 2)


def iterate_generator(initiator, generator, levels: int, *, what: str | None = None) -> tuple[np.ndarray, int]:
    """Apply a generator to every edge of an initiator ``levels`` times.

    Parameters
    ----------
    initiator : array_like, shape (n, 2)
        Open ring, counter-clockwise for an outward generator. Integers for the exact path.
    generator : array_like, shape (k, 2)
        Polyline from (0, 0) to (1, 0), numbers or ``fractions.Fraction`` / strings like ``"1/3"``.
    levels : int
        Number of iterations, >= 0.
    what : str, optional
        Name used in error messages.

    Returns
    -------
    ring : ndarray, shape (n * (k-1)**levels, 2)
        int64 on the :math:`q^\\text{levels}` grid if exact, else float64.
    denominator : int
        :math:`q^\\text{levels}` for the exact path (ring / denominator is the true geometry in
        the initiator's units), 1 for the float path.
    """
    if isinstance(levels, bool) or not isinstance(levels, (int, np.integer)) or levels < 0:
        raise InputError(f"level must be an integer >= 0, got {levels!r}")
    rat = _rational(generator)
    g = _check_generator([[float(Fraction(c)) if isinstance(c, str) else float(c) for c in p] for p in generator])
    init = np.asarray(initiator)
    nseg = len(g) - 1
    check_vertex_budget(len(init) * nseg**levels, what or f"level {levels} of this construction")
    exact = rat is not None and np.issubdtype(init.dtype, np.integer)
    if exact:
        num, q = rat
        # |new| <= q |old| + 2 (max|gx| + max|gy|) |old| bounds the growth per level
        growth = q + 2 * (int(np.abs(num[:, 0]).max()) + int(np.abs(num[:, 1]).max()))
        if int(np.abs(init).max()) * growth**levels >= MAX_INTEGER:
            exact = False
    if exact:
        ring = init.astype(np.int64)
        gx, gy = num[:, 0], num[:, 1]
        for _ in range(levels):
            ring = _step(ring, gx, gy, q)
        return ring, q**levels
    ring = init.astype(np.float64)
    for _ in range(levels):
        ring = _step(ring, g[:, 0], g[:, 1], 1.0)
    return ring, 1


def koch_base(initiator, generator, levels: int, *, name: str = "koch-type") -> Base:
    """A validated :class:`Base` from a Koch-type construction (see :func:`iterate_generator`).

    The generator's similarity dimension is stored. A result touching itself at isolated
    points is returned in OGC normal form (see :func:`~meshes.validate.make_base`); one that
    crosses or overlaps itself, or falls apart, raises :class:`~meshes.errors.GeometryError`
    naming a point.
    """
    ring, _ = iterate_generator(initiator, generator, levels, what=name)
    g = [[float(Fraction(c)) if isinstance(c, str) else float(c) for c in p] for p in generator]
    dim = generator_similarity_dimension(g)
    return make_base(ring, name=name, similarity_dimension=dim, report_repairs=False)
