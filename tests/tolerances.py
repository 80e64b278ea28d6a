"""Tolerances shared by the tests; each one says where it comes from.

Keep them tight: a tolerance is a claim about the numerics, not a margin for luck.
"""

#: Round-off of coordinates of size O(1) after a few arithmetic operations (double precision).
ROUNDOFF = 1e-12

# --- continuum: exact references ---------------------------------------------------------

#: Exact l2 distance against shapely (GEOS): same closed form, different operation order;
#: the issue asks for agreement to 1e-12 on coordinates of size O(1).
EXACT_VS_SHAPELY = 1e-12
