"""The error estimate is honest: below tol, and within a factor 10 of the true error.

True errors against the corrected series (capbem.analytic, audited in
docs/errata.md). benchmarks/accuracy_vs_time.py checks the same on 36 cases.
Below ~1e-12 the true error is rounding, and only the first condition is asked.
"""

import pytest

from capbem.series import equilibria as analytic
from capbem.model.problem import Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.equilibrium.ladder import initial_state, solve_at

K = V = 1e-4
FLOOR = 1e-12


@pytest.mark.parametrize("n,alpha", [(1, 0.1), (2, 0.3), (3, 0.1)])
@pytest.mark.parametrize("tol", [1e-4, 1e-7, 1e-10])
def test_estimate_is_honest(n, alpha, tol):
    prob = Problem(PowerProfile(n), "alpha", alpha, K=K, V=V, numerics=Numerics(tol=tol))
    sol = solve_at(prob, initial_state(prob, alpha), check=False, stability=False)
    ref = analytic.solve_alpha(alpha, n, K, V)
    r = sol.state.response
    scale = {"b": sol.b, "p0": sol.p0, "fa": abs(sol.fa),
             "c": abs(r.c_dry) + abs(sol.p0 * r.c_p), "q": abs(r.q_dry) + abs(sol.p0 * r.q_p)}
    vals = {"b": ref.beta, "p0": ref.P0, "c": ref.C, "q": ref.Q, "fa": ref.Fa}
    true = max(abs(getattr(sol, k) - vals[k]) / scale[k] for k in vals)
    est = max(sol.error_estimate[k] for k in vals)
    assert true <= tol
    assert est <= tol
    if true > FLOOR:
        assert true / 10 <= est <= 10 * true
