"""Property tests over random valid power-law scenes (hypothesis, bounded).

Safe range: n in {1, 2, 3}, K and V in [1e-5, 1e-3], contact radii from 0.2
to 2 times the meniscus scale b0. The tolerances: the Newton residual floor
(1e-13 relative, times the conditioning of h(b) and V) for the equations the
solve enforces, and the discretisation level for the collocation residual.
"""

import math

from hypothesis import given, settings, strategies as st

from capbem.equilibrium.continuation import default_range

from capbem.equilibrium.loadroots import equilibria_at_load
from capbem.model.problem import Effects, Problem
from capbem.model.profiles import PowerProfile
from capbem.equilibrium.ladder import gamma_start, initial_state, solve_at

SETTINGS = settings(max_examples=12, deadline=None, derandomize=True)
ns = st.sampled_from([1, 2, 3])
logs = st.floats(min_value=-5.0, max_value=-3.0)
fracs = st.floats(min_value=0.2, max_value=2.0)


def at_alpha(n, K, V, frac, effects=None):
    prob = Problem(PowerProfile(n), "Q", 0.0, K=K, V=V, effects=effects or Effects())
    b0 = default_range(prob)[0] * 1e3
    alpha = frac * b0
    p = prob.replace(control="alpha", value=alpha)
    return p, solve_at(p, initial_state(p, alpha))


@SETTINGS
@given(ns, logs, logs, fracs)
def test_equations_hold_and_volume_is_conserved(n, lk, lv, frac):
    K, V = 10 ** lk, 10 ** lv
    prob, sol = at_alpha(n, K, V, frac)
    res = sol.residuals
    assert res["laplace"] < 1e-10 and res["load"] < 1e-8 and res["edge"] < 1e-12
    assert res["volume"] < 1e-10 and abs(sol.volume / V - 1) < 1e-10
    assert res["contact"] < 1e-6  # collocation residual between nodes, at tol = 1e-8
    assert max(sol.error_estimate.values()) <= prob.numerics.tol


@settings(max_examples=6, deadline=None, derandomize=True)
@given(ns, logs, fracs)
def test_load_round_trip_returns_the_same_branch(n, lk, frac):
    prob, sol = at_alpha(n, 10 ** lk, 1e-4, frac)
    roots = equilibria_at_load(prob.replace(control="Q", value=sol.q))
    match = min(roots, key=lambda s: abs(s.a - sol.a))
    assert abs(match.a / sol.a - 1) < 1e-6
    assert match.stable == sol.stable


@settings(max_examples=6, deadline=None, derandomize=True)
@given(ns, st.floats(min_value=0.0, max_value=1e-3), st.floats(min_value=1e-5, max_value=1e-3))
def test_larger_load_gives_larger_contact_on_the_stable_branch(n, Q1, dQ):
    prob = Problem(PowerProfile(n), "Q", Q1, K=1e-4, V=1e-4)
    a1 = max(s.a for s in equilibria_at_load(prob) if s.stable)
    a2 = max(s.a for s in equilibria_at_load(prob.replace(value=Q1 + dQ)) if s.stable)
    assert a2 > a1


@settings(max_examples=6, deadline=None, derandomize=True)
@given(ns, st.floats(min_value=0.1, max_value=0.9), logs, st.floats(min_value=1.1, max_value=10.0))
def test_more_liquid_at_fixed_gamma_lowers_the_laplace_pressure(n, gamma, lv, ratio):
    out = []
    for V in (10 ** lv, ratio * 10 ** lv):
        prob = Problem(PowerProfile(n), "gamma", gamma, K=1e-4, V=V)
        out.append(solve_at(prob, gamma_start(prob)).p0)
    assert out[1] < out[0]


@settings(max_examples=6, deadline=None, derandomize=True)
@given(logs, logs, fracs, fracs)
def test_simplified_laplace_pressure_is_independent_of_the_load_for_n1(lk, lv, f1, f2):
    simple = Effects(outer_deformation=False)
    p1 = at_alpha(1, 10 ** lk, 10 ** lv, f1, simple)[1].p0
    p2 = at_alpha(1, 10 ** lk, 10 ** lv, f2, simple)[1].p0
    # (2.21)-(2.22) for n = 1: P0 = 2K / sqrt(2V/pi) whatever alpha (and so Q)
    ref = 2 * 10 ** lk / math.sqrt(2 * 10 ** lv / math.pi)
    assert abs(p1 / ref - 1) < 1e-12 and abs(p2 / ref - 1) < 1e-12


entries = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.sampled_from([2, 3]), st.lists(entries, min_size=12, max_size=12))
def test_newtons_step_solve_agrees_with_lapack(n, values):
    # steps.gauss_solve (partial pivoting, compiled with the Newton loop) against numpy's LAPACK gesv, to
    # the rounding that the conditioning allows; None where the matrix is singular in floating point, or a
    # non-finite y where a subnormal pivot overflows it (hypothesis found [[2, 1.1e-308, 0], [0, 0, 1],
    # [1, 0, 0]] -> [inf, -inf, 0]): the Newton step rejects both alike, and both only for cond >= 1e12
    import numpy as np

    from capbem.equilibrium.steps import all_finite, gauss_solve

    J = [values[i * n:(i + 1) * n] for i in range(n)]
    b = values[9:9 + n]
    y = gauss_solve(J, b)
    A = np.array(J)
    cond = np.linalg.cond(A)
    if y is None or not all_finite(y):
        assert not cond < 1e12
        return
    if cond < 1e8:
        ref = np.linalg.solve(A, np.array(b))
        assert np.allclose(y, ref, rtol=0.0, atol=50 * cond * 2.2e-16 * max(1.0, np.max(np.abs(ref))))
    # partial pivoting is backward stable in norm (Higham 2002, thm 9.5, growth <= 2**(n-1)): the residual
    # within rounding of ||J|| ||y|| + ||b||
    yv, bv = np.array(y), np.array(b)
    scale = np.linalg.norm(A, np.inf) * np.max(np.abs(yv)) + np.max(np.abs(bv))
    assert np.max(np.abs(A @ yv - bv)) <= 50 * 2.2e-16 * scale
