"""The rolling-grain automaton of Vandewalle and D'hulst: single species and binary."""

__all__ = []
