"""Cross-checks of the lattice automaton against the continuum, and the CLI."""

from compare.compare_base import compare_base
from compare.conventions import offset_base, site_centres, spacing, to_continuum, to_grains
from compare.heights import height_comparison, height_convergence
from compare.lattice_ridges import ridge_sites, skeleton_counts
from compare.lattice_value import Catalogue, Lattice
from compare.outflow import outflow_comparison, steady_outflow
from compare.pieces import run_in_pieces
from compare.ridges import ridge_comparison, ridge_metrics
from compare.screening import cone_comparison, inscribed_cone, screening_study
from compare.segregation import segregation_study, sign_test

__all__ = [
    "Catalogue",
    "Lattice",
    "compare_base",
    "cone_comparison",
    "height_comparison",
    "height_convergence",
    "inscribed_cone",
    "offset_base",
    "outflow_comparison",
    "ridge_comparison",
    "ridge_metrics",
    "ridge_sites",
    "run_in_pieces",
    "screening_study",
    "segregation_study",
    "sign_test",
    "site_centres",
    "skeleton_counts",
    "spacing",
    "steady_outflow",
    "to_continuum",
    "to_grains",
]
