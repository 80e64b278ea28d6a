"""Cross-checks of the lattice automaton against the continuum, and the CLI."""

__all__ = []
