"""Figures and the claims report of the paper, regenerated from nsbench results.

Every figure is a pure function from a tidy results DataFrame (nsbench.results.tables.load) to a
matplotlib Figure plus the table of plotted numbers.
"""
