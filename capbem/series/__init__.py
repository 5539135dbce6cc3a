"""The paper's analytic solution (2.12)-(2.22) for f = A r**2n, corrected (docs/errata.md).

Owns the series coefficients and shape integrals (``terms``) and the pure
functions built on them: fields, Laplace pressure, volume, the exact and the
simplified equilibria at gamma, alpha or Q, pull-off and traced curves
(``equilibria``). It sits beside the BEM, never inside it: it may import
``capbem.calculus`` and ``capbem.errors`` only, and no BEM module imports it.
"""

from capbem.series.equilibria import (
    AnalyticState, adhesion_force, displacement, dry_load, gap, laplace_coefficients, laplace_pressure,
    load, penetration, pressure, pulloff, simplified_beta, simplified_laplace_pressure, solve_alpha,
    solve_gamma, solve_load, trace, volume,
)

__all__ = [
    "AnalyticState", "adhesion_force", "displacement", "dry_load", "gap", "laplace_coefficients",
    "laplace_pressure", "load", "penetration", "pressure", "pulloff", "simplified_beta",
    "simplified_laplace_pressure", "solve_alpha", "solve_gamma", "solve_load", "trace", "volume",
]
