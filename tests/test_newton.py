"""The compiled Newton loop (equilibrium/newton_kernel.py) through newton.solve_state: its stops map to the
named errors with the residual history and the last iterate, and its converged state satisfies the
equations it was asked to solve, checked outside the kernel."""

import math

import numpy as np
import pytest

from capbem.bem.basis import RingBasis
from capbem.bem.mesh import contact_mesh
from capbem.equilibrium.ladder import initial_state
from capbem.equilibrium.newton import Evaluator, solve_state
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.model.problem import Effects, Problem
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile, TableProfile

import naive


def _evaluator(prob, delta=0.35, degree=4):
    return Evaluator(prob, RingBasis(contact_mesh(None, delta), degree, weighted=True))


def test_an_iteration_cap_raises_with_the_history_and_the_last_iterate():
    # the benchmark solve takes 4 iterations from the simplified start (its history has 5 rows): a cap of 1 stops
    # it after one step, with the start's and that step's residuals
    prob = Problem(PowerProfile(2), "alpha", 0.13, K=1e-4, V=1e-4)
    ev = _evaluator(prob)
    full = solve_state(prob, ev, *initial_state(prob, 0.13))
    assert full.iterations >= 2
    with pytest.raises(ConvergenceError, match="did not converge in 1 iterations") as info:
        solve_state(prob, ev, *initial_state(prob, 0.13), max_iter=1)
    exc = info.value
    assert len(exc.history) == 2 and exc.history[0] == full.history[0]
    assert set(exc.last) == {"a", "b", "p0"} and exc.last["a"] == 0.13


def test_a_start_whose_residuals_overflow_is_named():
    # p0 = 1e300 makes the Laplace ratio p0 h(b) / (2 K cos theta) overflow to inf: no state to start from
    prob = Problem(PowerProfile(2), "alpha", 0.13, K=1e-4, V=1e-4)
    a, d, _ = initial_state(prob, 0.13)
    with pytest.raises(ConvergenceError, match="residuals at the start are not finite"):
        solve_state(prob, _evaluator(prob), a, d, 1e300)


def test_a_meniscus_beyond_the_sphere_is_no_equilibrium():
    # b = a (1 + delta) = 0.2 * 6 = 1.2 lies beyond the sphere's radius 1: the kernel's edge status
    prob = Problem(SphereProfile(1.0), "alpha", 0.2, K=1e-3, V=1e-3)
    with pytest.raises(NoEquilibrium, match=r"the meniscus \(b = 1\.2\) reaches the edge of the punch profile"):
        solve_state(prob, _evaluator(prob), 0.2, 5.0, 1.0)


@pytest.mark.parametrize("effects", [Effects(), Effects(outer_deformation=False), Effects(azimuthal_curvature=True)])
def test_the_converged_state_satisfies_laplace_and_the_volume(effects):
    # reference: Laplace's law (1.2) written out here, (p0 [+ K/b]) h(b) = 2 K cos(theta), on the state's own
    # h(b), and the volume: the state's (the kernel's reciprocity sum) to the rounding floor, and, on the
    # rigid gap, scipy's quad of 2 pi r (r**4 - a**4) and the gap b**4 - a**4; the load q = q_dry + p0 q_p
    # of the response the state carries
    prob = Problem(PowerProfile(2), "alpha", 0.13, K=1e-4, V=1e-4, effects=effects)
    st = solve_state(prob, _evaluator(prob), *initial_state(prob, 0.13))
    pressure = st.p0 + (1e-4 / st.b if effects.azimuthal_curvature else 0.0)
    assert pressure * st.h_b / (2 * 1e-4) == pytest.approx(1.0, abs=1e-11)
    assert st.volume == pytest.approx(1e-4, rel=1e-11)
    if not effects.outer_deformation:
        assert naive.rigid_volume(lambda r: r ** 4, st.a, st.b) == pytest.approx(1e-4, rel=1e-11)
        assert st.h_b == pytest.approx(st.b ** 4 - st.a ** 4, rel=1e-13)
    assert st.q == pytest.approx(st.response.q_dry + st.p0 * st.response.q_p, rel=1e-14)
    assert math.isfinite(st.c)  # on the rigid gap the simplified start is the state itself: 0 iterations


def test_a_newton_step_past_the_end_of_a_table_is_no_equilibrium():
    # hunt-edges sweep draw 1:5: at a = 0.999 of a table's end the deformed meniscus of the Laplace pressure needs
    # b = 0.4899, past the end (0.4887): Newton's steps lead there, the kernel refused each trial past it and the
    # line search failed, "the state may be beyond a turning point" (a ConvergenceError). Reference: the same f
    # = r**2 + r**4/2 unbounded (PolynomialProfile; the 8-row spline meets it to 1e-4 of f there) puts b at
    # 0.48990 > r_max, 1.2e-3 beyond it
    r_max, a = 0.48865666235670463, 0.48816800569434793
    r = np.linspace(0.0, r_max, 8)
    liquid = dict(K=2.049971842161033e-06, cos_theta=0.5, P0=0.009219451638382281)
    prob = Problem(TableProfile(tuple(r), tuple(r ** 2 + 0.5 * r ** 4)), "alpha", a, **liquid)
    with pytest.raises(NoEquilibrium, match=r"reaches the edge of the punch profile \(r_max = 0\.488657\): the "
                                            r"liquid needs more room .*a larger Laplace pressure"):
        solve_state(prob, _evaluator(prob, delta=4e-3), *initial_state(prob, a))
    unbounded = Problem(PolynomialProfile(((1.0, 2.0), (0.5, 4.0))), "alpha", a, **liquid)
    st = solve_state(unbounded, _evaluator(unbounded, delta=4e-3), *initial_state(unbounded, a))
    assert st.b > r_max + 1e-3


def test_a_stall_at_the_profiles_end_says_the_liquid_may_need_more_room():
    # hunt-edges: a sphere of R = 0.5 at a = 0.2758 holds at most V = 0.0662 in a Laplace-consistent deformed
    # meniscus (the helper's scan of b up to 0.4999), less than the V = 0.0723 asked: Newton stalls with b at
    # 0.99990 of R, and "line search failed; ... turning point" alone sent the user to trace a curve. The
    # message now says where the iterate is and what to change; a ConvergenceError still (the stall proves
    # no bound). The same contact with V = 0.06 converges inside the sphere.
    from capbem.equilibrium.ladder import solve_at

    prob = Problem(SphereProfile(0.5), "alpha", 0.2758, K=0.0097, V=0.0723)
    with pytest.raises(ConvergenceError, match=r"line search failed.*meniscus b = 0\.499\d+ lies at the profile's "
                                               r"end \(r_max = 0\.5\).*a smaller volume") as info:
        solve_at(prob, initial_state(prob, 0.2758))
    assert info.value.last["b"] > 0.999 * 0.5
    fits = prob.replace(V=0.06)
    assert solve_at(fits, initial_state(fits, 0.2758)).b < 0.999 * 0.5
