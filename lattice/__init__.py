"""The rolling-grain automaton of Vandewalle and D'hulst: single species and binary."""

from lattice.full import diagonal_threshold, full_pile
from lattice.raster import rasterise

__all__ = ["diagonal_threshold", "full_pile", "rasterise"]
