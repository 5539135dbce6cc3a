"""Calculus in one variable: the package's one root finder and minimiser, and its quadrature rules.

Owns Brent's bracketed root finder and minimiser (``roots``), the location of an
extremum to the accuracy of its values by a polynomial fit (``extremum``), and
the fixed Gauss-Legendre and tanh-sinh rules on [0, 1] (``quadrature``), and the one set of numba
options every compiled kernel of capbem uses (``jit``). It is the bottom
layer with ``capbem.errors``: it imports nothing else from capbem, and every
other layer takes its root finding and its rules from here.
"""
