"""Tolerances shared by the tests; each one says where it comes from.

Keep them tight: a tolerance is a claim about the numerics, not a margin for luck.
"""

#: Round-off of coordinates of size O(1) after a few arithmetic operations (double precision).
ROUNDOFF = 1e-12
