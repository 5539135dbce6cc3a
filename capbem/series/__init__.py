"""The paper's analytic solution (2.12)-(2.22) for f = A r**2n, corrected (docs/errata.md).

Owns the series coefficients and gamma-functions (``terms``), the closed-form
fields and relations of one state: pressure, displacement, gap, penetration,
load, Laplace pressure, volume (``relations``), and the equilibria at fixed K
and V solved at gamma, alpha or Q, pull-off and traced curves
(``equilibria``). It sits beside the BEM, never inside it: it may import
``capbem.calculus`` and ``capbem.errors`` only, and no BEM module imports it.
"""

from capbem.series.equilibria import (
    APPROACHES, AnalyticState, pulloff, solve_alpha, solve_gamma, solve_load, trace,
)
from capbem.series.relations import (
    adhesion_force, displacement, dry_load, gap, laplace_coefficients, laplace_pressure, laplace_root, load,
    penetration, pressure, simplified_beta, simplified_laplace_pressure, volume, volume_of,
)

__all__ = [
    "APPROACHES", "AnalyticState", "adhesion_force", "displacement", "dry_load", "gap", "laplace_coefficients",
    "laplace_pressure", "laplace_root", "load", "penetration", "pressure", "pulloff", "simplified_beta",
    "simplified_laplace_pressure", "solve_alpha", "solve_gamma", "solve_load", "trace", "volume", "volume_of",
]
