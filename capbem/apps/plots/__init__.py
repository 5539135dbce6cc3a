"""Plots: the only modules that import matplotlib, each through the one guard in ``output``.

Owns the paper's figures (``figures``) and the regime-map plots (``mapplot``):
each approach its own line style, a legend that names every line, units on
the axes.
"""
