"""Plots: the only modules that import matplotlib, each through the one guard :func:`pyplot` here.

Owns the paper's figures (``figures``), the load-curve plot of ``capbem
sweep`` (``curveplot``), the force-distance plot (``forceplot``), the
quantity-sweep plot (``sweepplot``), the rough-surface force-separation plot
(``roughplot``) and the regime-map plots (``mapplot``): each approach its own
line style, a legend that names every line, units on the axes.
"""

from capbem.apps.output import NO_MATPLOTLIB, MissingDependency

__all__ = ["pyplot"]


def pyplot():
    """matplotlib.pyplot on the Agg backend; MissingDependency(NO_MATPLOTLIB) without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise MissingDependency(NO_MATPLOTLIB) from None
    return plt
