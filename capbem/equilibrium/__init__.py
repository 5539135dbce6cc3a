"""Nonlinear equilibria: Newton on (a, b, p0), the degree ladder, stability and continuation.

Owns the residuals of (1.2), (1.6), (1.7) on one discretisation and their
damped Newton loop (``newton``), the ladder of rising degree with its error
estimate and the ``Solution`` it returns (``ladder``), the independent residual
re-check (``residuals``), the sign of dq/da (``stability``), and load curves,
all roots at a load and the pull-off (``continuation``). It may import ``capbem.bem``, ``capbem.model``,
``capbem.calculus`` and ``capbem.errors``, never ``capbem.series``: the BEM
answer must stay independent of the series it is checked against.
"""
