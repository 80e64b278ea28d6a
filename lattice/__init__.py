"""The rolling-grain automaton of Vandewalle and D'hulst: single species and binary."""

from lattice.automaton import PAPER_Z, run, run_binary
from lattice.full import diagonal_threshold, full_pile
from lattice.masks import as_mask
from lattice.raster import rasterise
from lattice.result import LatticeResult, perimeter_sinks
from lattice.sources import centre_site, parse_source
from lattice.vtk import write_vti

__all__ = [
    "LatticeResult",
    "PAPER_Z",
    "as_mask",
    "centre_site",
    "diagonal_threshold",
    "full_pile",
    "parse_source",
    "perimeter_sinks",
    "rasterise",
    "run",
    "run_binary",
    "write_vti",
]
