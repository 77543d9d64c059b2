"""Robustness maps: a base run swept over a grid of its parameters (``hic sweep``)."""
