"""Cross-checks of the lattice automaton against the continuum, and the CLI."""

from compare.conventions import offset_base, site_centres, spacing, to_continuum, to_grains
from compare.heights import height_comparison, height_convergence
from compare.lattice_ridges import ridge_sites, skeleton_counts
from compare.outflow import outflow_comparison, steady_outflow
from compare.report import compare_base
from compare.ridges import ridge_comparison, ridge_metrics
from compare.screening import cone_comparison, inscribed_cone, screening_study
from compare.segregation import segregation_study

__all__ = [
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
    "screening_study",
    "segregation_study",
    "site_centres",
    "skeleton_counts",
    "spacing",
    "steady_outflow",
    "to_continuum",
    "to_grains",
]
