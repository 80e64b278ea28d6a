"""Tolerances shared by the tests; each one says where it comes from.

Keep them tight: a tolerance is a claim about the numerics, not a margin for luck.
"""

#: Round-off of coordinates of size O(1) after a few arithmetic operations (double precision).
ROUNDOFF = 1e-12

#: Gmsh writes node coordinates with 16 significant digits: a coordinate in [0, 1) comes back
#: from a ``.msh`` file within half a unit of its 16th digit (5e-17) plus the parse's rounding
#: (half an ulp, <= 2**-54).
MSH_DIGITS = 5e-17 + 2.0**-54

# --- continuum: exact references ---------------------------------------------------------

#: Exact l2 distance against shapely (GEOS): same closed form, different operation order;
#: the issue asks for agreement to 1e-12 on coordinates of size O(1).
EXACT_VS_SHAPELY = 1e-12

#: A float-only base is rounded to the 2**-28 grid for Boost's Voronoi diagram
#: (``continuum.ridges_l2.FLOAT_GRID``), so each vertex moves by delta <= 2**-29 (coordinates in
#: [0, 1]). Distance is 1-Lipschitz in the boundary (Hausdorff), so at a point of a rounded ridge
#: the distance to its nearer feature in the unrounded base and d itself are both within delta
#: of the rounded distance: within 2 delta of each other.
FLOAT_GRID_RIDGE_DISTANCE = 2 * 2.0**-29 + ROUNDOFF

# --- continuum: finite elements ----------------------------------------------------------

#: Fitted convergence orders over four Gmsh meshes (h halved each time): on unstructured
#: meshes the least-squares slope wanders by about +-0.15 from one mesh family to the next
#: (measured 0.95-1.15 for hopf-lax, l2, on square and lshape); 0.25 allows that and still
#: tells order 1 from orders 1/2 and 2.
FEM_ORDER_TOL = 0.25

# compare -------------------------------------------------------------------------------------
#: Lattice ridge sites vs exact l1 ridges on a lattice-aligned base, in lattice spacings: the
#: pile is exactly the half-site-grown polygon's l1 surface at the centres, so every ridge point
#: is within half a site diagonal of a ridge site (sqrt(2)/2), plus 1/16 for sampling the
#: polylines a/8 apart.
RIDGE_HALF_DIAGONAL = 2**0.5 / 2 + 1 / 16

#: FEM ridge points vs an exact crest, in longest mesh edges: the marked facets form a band up to
#: two edges wide around the crest (the scheme smears the kink over about two element rows), so
#: the thinned chain lies within two edges of it.
FEM_RIDGE_BAND = 2.0
