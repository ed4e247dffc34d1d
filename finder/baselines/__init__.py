"""Comparison policies and ablations on the same interfaces as Finder."""
