"""Slow, obviously correct twins of the library, one per API function, and hand-built test bases."""

from .compare import ridge_sites
from .continuum import edge_min, exact_distance, hopf_lax, nearest_distance, seg_dist, two_level_estimate
from .lattice import ORDER, SplitMix64, full_pile, passable, perimeter_sinks, rasterise, run
from .meshes import (
    annulus,
    area,
    bow,
    diamond,
    dumbbell,
    integer_base,
    lshape,
    minkowski,
    rect,
    regular_polygon,
    spike,
    square,
    square_with_hole,
    triangle,
    vicsek,
)

__all__ = [
    "ORDER",
    "SplitMix64",
    "annulus",
    "area",
    "bow",
    "diamond",
    "dumbbell",
    "edge_min",
    "exact_distance",
    "full_pile",
    "hopf_lax",
    "integer_base",
    "lshape",
    "minkowski",
    "nearest_distance",
    "passable",
    "perimeter_sinks",
    "rasterise",
    "rect",
    "regular_polygon",
    "ridge_sites",
    "run",
    "seg_dist",
    "spike",
    "square",
    "square_with_hole",
    "triangle",
    "two_level_estimate",
    "vicsek",
]
