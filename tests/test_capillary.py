"""The capillary BEM solver against independent routes.

* the paper's series, corrected and audited (capbem.analytic, docs/errata.md):
  imported here only, never by the solve path;
* for n = 1, the Maugis-Dugdale relations (Maugis 1992, eqs. for P, delta and
  the gap condition) with sigma0 = p0 and w = 2 sigma, which every state on the
  Laplace condition must satisfy whatever its volume;
* the simplified approach in closed form, (2.21)-(2.22), re-derived in
  docs/errata.md;
* self-convergence for profiles with no closed form.
"""

import math
import re

import numpy as np
import pytest

from capbem.series import equilibria as analytic
from capbem.api.run import bem_solutions
from capbem.equilibrium.continuation import find_pulloff, trace, unturned
from capbem.equilibrium.loadroots import equilibria_at_load
from capbem.errors import NoEquilibrium
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile, TableProfile
from capbem.equilibrium.ladder import gamma_start, initial_state, solve_at

K, V = 1e-4, 1e-4


def bem(n, control, value, profile=None, **kw):
    num = kw.pop("numerics", Numerics())
    prob = Problem(profile or PowerProfile(n), control, value, K=kw.pop("K", K), V=kw.pop("V", V), numerics=num, **kw)
    return prob, solve_at(prob, initial_state(prob, value) if control == "alpha" else None)


def scales(sol):
    r = sol.state.response
    return {
        "b": sol.b,
        "p0": sol.p0,
        "c": abs(r.c_dry) + abs(sol.p0 * r.c_p),
        "q": abs(r.q_dry) + abs(sol.p0 * r.q_p),
        "fa": abs(sol.fa),
    }


def series_values(st):
    return {"b": st.beta, "p0": st.P0, "c": st.C, "q": st.Q, "fa": st.Fa}


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("alpha", [0.01, 0.08, 0.3])
def test_agrees_with_series_within_its_own_estimate(n, alpha):
    prob = Problem(PowerProfile(n), "alpha", alpha, K=K, V=V)
    sol = solve_at(prob, initial_state(prob, alpha))
    ref = series_values(analytic.solve_alpha(alpha, n, K, V))
    sc = scales(sol)
    for name, value in ref.items():
        true = abs(getattr(sol, name) - value) / sc[name]
        # 1e-12: the Newton residual tolerance (1e-13) times the conditioning of h(b) and V
        assert true <= max(sol.error_estimate[name], 1e-12), name
    assert max(sol.error_estimate.values()) < 1e-6  # default tol is 1e-8
    assert max(sol.residuals.values()) < 1e-6


def maugis(sol):
    """Residuals of the Maugis-Dugdale relations for a paraboloid R = 1/2, E* = 1/pi."""
    Es, R, w, s0 = 1 / math.pi, 0.5, 2 * K, sol.p0
    Kc = 4 * Es / 3
    m = sol.b / sol.a
    A = sol.a * (Kc / (math.pi * w * R * R)) ** (1 / 3)
    lam = 2 * s0 * (R / (math.pi * w * Kc * Kc)) ** (1 / 3)
    asec, sq = math.acos(1 / m), math.sqrt(m * m - 1)
    gap = lam * A * A / 2 * (sq + (m * m - 2) * asec) + 4 * lam * lam * A / 3 * (sq * asec - m + 1)
    P = (A ** 3 - lam * A * A * (sq + m * m * asec)) * math.pi * w * R
    d = (A * A - 4 / 3 * A * lam * sq) / (16 * Es ** 2 / (9 * math.pi ** 2 * w * w * R)) ** (1 / 3)
    return gap - 1.0, P, d


@pytest.mark.parametrize("alpha", [0.02, 0.1, 0.2])
def test_maugis_dugdale_relations_hold_for_n1(alpha):
    _, sol = bem(1, "alpha", alpha)
    gap, P, d = maugis(sol)
    sc = scales(sol)
    assert abs(gap) < 1e-8
    assert abs(P - sol.q) / sc["q"] < 1e-8
    assert abs(d - sol.c) / sc["c"] < 1e-8


def test_laplace_pressure_control_is_maugis_dugdale():
    # p0 fixed (Kelvin-like): b follows from (1.2); the state obeys Maugis 1992
    prob = Problem(PowerProfile(1), "alpha", 0.1, K=K, P0=0.03)
    sol = solve_at(prob, initial_state(prob, 0.1))
    gap, P, d = maugis(sol)
    assert sol.p0 == 0.03
    assert abs(gap) < 1e-8
    assert abs(P - sol.q) / scales(sol)["q"] < 1e-8


@pytest.mark.parametrize("n", [1, 2, 3])
def test_pulloff_matches_series(n):
    prob = Problem(PowerProfile(n), "Q", 0.0, K=K, V=V)
    curve = trace(prob, points=30, stability=False)
    ref = analytic.pulloff(n, K, V)
    assert curve.pulloff.q == pytest.approx(ref.Q, rel=1e-7)
    # q is flat at its minimum: both locate it by a fit of q near the minimiser's location
    # (calculus.extremum), the BEM's with the error of its radius in its estimate, carried into b. The
    # two agree with a sextic through degree-20 BEM loads to 1e-11 (series) and within the estimate
    # (BEM); without the fit the radii were 1e-9 to 7e-9 apart, beyond a zero estimate of a
    est = curve.pulloff.error_estimate
    for name, value, series in (("a", curve.pulloff.a, ref.alpha), ("b", curve.pulloff.b, ref.beta)):
        true = abs(value / series - 1.0)
        assert true <= est[name] + 1e-10  # 1e-10: the series' own fit, 1e-11 measured
        assert est[name] <= 10.0 * true + 1e-10  # and not far above; the fit's floor ~2e-11 to 1e-10


def test_a_pulloff_refined_for_its_load_alone_says_so_and_is_located_when_asked():
    # equilibria_at_load refines only the pull-off's load (its roots need no more): its radius, Brent's,
    # is not located, and every estimate but q's is infinite. A caller that reports it locates it, with a
    # finite estimate that the series' pull-off meets (test_pulloff_matches_series)
    from capbem.equilibrium.continuation import bracketing_curve, refine_pulloff

    prob = Problem(PowerProfile(2), "Q", 0.0, K=K, V=V)
    coarse = bracketing_curve(prob)
    loaded = refine_pulloff(prob, coarse, locate=False)
    est = loaded.pulloff.error_estimate
    assert math.isinf(est["a"]) and math.isinf(est["c"]) and est["q"] <= prob.numerics.tol
    assert refine_pulloff(prob, loaded, locate=False) is loaded  # refined at this tol: not again
    located = refine_pulloff(prob, loaded)
    ref = analytic.pulloff(2, K, V)
    assert abs(located.pulloff.a / ref.alpha - 1.0) <= located.pulloff.error_estimate["a"] + 1e-10
    # the two loads: each within its estimate (<= tol of q's scale, |q_dry| + |p0 q_p|, a few |q| here)
    assert located.pulloff.q == pytest.approx(loaded.pulloff.q, rel=10 * prob.numerics.tol)


@pytest.mark.parametrize("n", [1, 2])
def test_both_roots_in_the_non_unique_range(n):
    ref_pull = analytic.pulloff(n, K, V)
    Q = 0.8 * ref_pull.Q
    prob = Problem(PowerProfile(n), "Q", Q, K=K, V=V)
    sols = equilibria_at_load(prob)
    refs = analytic.solve_load(Q, n, K, V)
    assert len(sols) == len(refs) == 2
    assert [s.stable for s in sols] == [False, True] == [r.stable for r in refs]
    for s, r in zip(sols, refs):
        assert s.a == pytest.approx(r.alpha, rel=1e-7)
        assert s.q == pytest.approx(Q, rel=1e-8)


@pytest.mark.parametrize("n, fraction", [(1, 0.9999), (2, 0.9999), (2, 0.999)])
def test_roots_near_the_fold_meet_their_estimates(n, fraction):
    # near pull-off q is flat in a, so the final mesh's miss of the load moves a far: one Newton
    # step onto the load left a 100-600 times its estimate here at tol 1e-4
    Q = fraction * analytic.pulloff(n, K, V).Q
    sols = equilibria_at_load(Problem(PowerProfile(n), "Q", Q, K=K, V=V, numerics=Numerics(tol=1e-4)))
    refs = analytic.solve_load(Q, n, K, V)
    assert len(sols) == len(refs) == 2
    for s, r in zip(sols, refs):
        assert abs(s.a / r.alpha - 1) <= s.error_estimate["a"]
        assert abs(s.b / r.beta - 1) <= s.error_estimate["b"]


def test_load_beyond_pulloff_raises_with_the_pulloff_force():
    ref = analytic.pulloff(1, K, V)
    prob = Problem(PowerProfile(1), "Q", 1.5 * ref.Q, K=K, V=V)
    with pytest.raises(NoEquilibrium) as info:
        equilibria_at_load(prob)
    assert info.value.pulloff == pytest.approx(ref.Q, rel=1e-6)
    assert "pull-off" in str(info.value)


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("alpha", [0.02, 0.1])
def test_simplified_approach_reproduces_2_21_and_2_22(n, alpha):
    simple = Effects(outer_deformation=False)
    prob = Problem(PowerProfile(n), "alpha", alpha, K=K, V=V, effects=simple)
    sol = solve_at(prob, initial_state(prob, alpha))
    g = sol.a / sol.b
    # (2.22): V = pi b^(2n+2) (1 - (n+1) g^(2n) + n g^(2n+2)) / (n+1); (2.21): P0 = 2K / (b^2n (1 - g^2n))
    assert math.pi * sol.b ** (2 * n + 2) * (1 - (n + 1) * g ** (2 * n) + n * g ** (2 * n + 2)) / (n + 1) == pytest.approx(V, rel=1e-12)
    assert sol.p0 == pytest.approx(2 * K / (sol.b ** (2 * n) * (1 - g ** (2 * n))), rel=1e-12)
    ref = analytic.solve_alpha(alpha, n, K, V, approach="simplified")
    # the series of (2.21)-(2.22) against the BEM's q: within the solve's own estimate, which meets its tol
    est = sol.error_estimate["q"]
    assert est <= prob.numerics.tol
    assert sol.q == pytest.approx(ref.Q, abs=est * scales(sol)["q"])


@pytest.mark.parametrize("liquid", [{"V": 1e-4}, {"P0": 1e-2}])
def test_a_table_punch_under_load_starts_where_its_spline_rounds_the_gap_away(liquid):
    # a sphere R = 1.5 sampled at 21 rows: within 1e-14 of a = 1e-9 the spline rounds f(b) - f(a) below 0.
    # Session 8's start in log delta began its bracket there and stopped with a ConvergenceError (found by an
    # audit in session 9; 1b03490 solved it). References: the start's own equation (the rigid volume, or
    # Laplace's law, at the start's b) and the SphereProfile's root, 4.4e-7 away (measured: the spline's
    # interpolation error), so within 1e-5
    from capbem.api.run import bem_solutions
    from capbem.model.meniscus import rigid_laplace_pressure, rigid_volume, simplified_geometry
    from capbem.model.profiles import TableProfile

    r = np.linspace(0.0, 1.0, 21)
    table = TableProfile(tuple(r), tuple(1.5 - np.sqrt(1.5 ** 2 - r * r)))
    problem = Problem(table, "Q", 0.0, K=1e-4, **liquid)
    b, _ = simplified_geometry(problem, 1e-9)
    met = rigid_volume(problem, 1e-9, b) / 1e-4 if "V" in liquid else rigid_laplace_pressure(problem, 1e-9, b) / 1e-2
    assert abs(met - 1.0) < 1e-10
    (sol,) = bem_solutions(problem)
    (ref,) = bem_solutions(Problem(SphereProfile(1.5), "Q", 0.0, K=1e-4, **liquid))
    assert abs(sol.a / ref.a - 1.0) < 1e-5


def test_a_wide_gap_under_the_azimuthal_term_starts_and_solves():
    # at a fixed Laplace pressure with the azimuthal term K/b, a wide rigid gap takes 2 K cos / h - K/b below 0:
    # the start's bracket met a NaN there and stopped with a ConvergenceError (an audit of session 9 found 11
    # such random cases). Reference: a degree-20 solve at the same radius on the answer's mesh (a convergence
    # study; the audit measured est/true = 1.96 here)
    from capbem.api.run import bem_solutions
    from capbem.equilibrium.continuation import solve_at_radius

    problem = Problem(PolynomialProfile(((1.0, 2.0), (2.0, 4.0))), "alpha", 0.7889498814262242, K=4.5578375830971714e-05,
                      P0=0.050665311233514934, effects=Effects(azimuthal_curvature=True), numerics=Numerics(tol=1e-6))
    (sol,) = bem_solutions(problem)
    ref = solve_at_radius(problem.replace(numerics=Numerics(degree=20)), sol.a, sol.start(), mesh=sol.mesh)
    scales = dict(zip(("a", "b", "p0", "c", "q", "fa"), ref.error_scales()))
    for name in ("b", "c", "q", "fa"):
        true = abs(getattr(sol, name) - getattr(ref, name)) / scales[name]
        assert true <= sol.error_estimate[name] <= 10.0 * true + 1e-13


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("alpha,volume", [(1e-4, 1e-6), (1e-3, 1e-4), (0.03, 1e-4), (0.3, 1e-2), (0.3, 1e-7)])
def test_the_simplified_start_meets_2_22_and_2_21(n, alpha, volume):
    # the rigid-gap meniscus radius that starts every solve, from narrow (b/a - 1 ~ 1e-3) to wide (~2e3):
    # (2.22) gives its volume, (2.21) its Laplace pressure, in closed form (docs/errata.md)
    from capbem.model.meniscus import simplified_geometry

    prob = Problem(PowerProfile(n), "alpha", alpha, K=K, V=volume)
    b, p0 = simplified_geometry(prob, alpha)
    g = alpha / b
    closed = math.pi * b ** (2 * n + 2) * (1 - (n + 1) * g ** (2 * n) + n * g ** (2 * n + 2)) / (n + 1)
    # the start is located to 1e-12 in log(b/a - 1), and log V moves at most 2n + 2 times as fast
    assert closed == pytest.approx(volume, rel=(2 * n + 2) * 1e-12 + 1e-13)
    assert p0 == pytest.approx(2 * K / (b ** (2 * n) * (1 - g ** (2 * n))), rel=1e-12)
    fixed = Problem(PowerProfile(n), "alpha", alpha, K=K, V=None, P0=p0)
    assert simplified_geometry(fixed, alpha)[0] == pytest.approx(b, rel=1e-11)


def test_gamma_control_matches_alpha_control():
    ref = analytic.solve_alpha(0.1, 2, K, V)
    prob = Problem(PowerProfile(2), "gamma", ref.gamma, K=K, V=V)
    sol = solve_at(prob, gamma_start(prob))
    assert sol.a == pytest.approx(0.1, rel=1e-8)


def test_azimuthal_curvature_lowers_the_suction():
    _, plain = bem(1, "alpha", 0.1)
    prob = Problem(PowerProfile(1), "alpha", 0.1, K=K, V=V, effects=Effects(azimuthal_curvature=True))
    sol = solve_at(prob, initial_state(prob, 0.1))
    assert sol.p0 < plain.p0
    assert sol.residuals["laplace"] < 1e-10


@pytest.mark.parametrize(
    "profile",
    [SphereProfile(0.5), PolynomialProfile(((1.0, 3.0),)), PolynomialProfile(((1.0, 2.0), (2.0, 4.0)))],
    ids=["sphere", "r^3", "r^2+2r^4"],
)
def test_arbitrary_profiles_converge(profile):
    prob = Problem(profile, "alpha", 0.08, K=K, V=V)
    sol = solve_at(prob, initial_state(prob, 0.08))
    assert max(sol.residuals.values()) < 1e-6
    # self-convergence in the degree against a much finer solve
    fine = solve_at(prob.replace(numerics=Numerics(degree=24)), initial_state(prob, 0.08))
    errs = []
    degrees = [2, 4, 6, 8]
    for d in degrees:
        s = solve_at(prob.replace(numerics=Numerics(degree=d)), initial_state(prob, 0.08), check=False)
        errs.append(abs(s.q - fine.q) / scales(fine)["q"])
    rate = -np.polyfit(degrees, np.log10(errs), 1)[0]
    assert rate > 0.6  # decades per degree; measured 0.86 (sphere), 1.09 (r^3), 0.86 (r^2 + 2 r^4)
    assert errs[-1] < 1e-6


def test_trace_passes_the_turning_point():
    prob = Problem(PowerProfile(1), "Q", 0.0, K=K, V=V)
    curve = trace(prob, points=25)
    assert curve.complete
    q = np.array([s.q for s in curve.solutions])
    flags = [s.stable for s in curve.solutions]
    i = int(np.argmin(q))
    assert 0 < i < len(q) - 1
    assert not any(flags[: i - 1]) and all(flags[i + 1:])


@pytest.mark.parametrize("point", [6, 10])
def test_a_load_within_the_bracketing_error_of_a_traced_point_is_still_found(point):
    # the bracketing curve is traced coarser than the roots are solved: a load between a traced point's
    # coarse load and its full-tolerance load has the wrong sign there, and its root lies just beyond
    # the piece that brackets it (once a ConvergenceError: "find_root needs f(a) and f(b) of opposite
    # signs"). Reference: the corrected series' roots (capbem.series solve_load).
    from capbem.equilibrium.continuation import bracketing_curve, solve_at_radius

    n = 2
    prob = Problem(PowerProfile(n), "Q", 0.0, K=K, V=V, numerics=Numerics(tol=1e-10))
    curve = bracketing_curve(prob.replace(value=abs(analytic.pulloff(n, K, V).Q)))
    traced = curve.solutions[point]
    full = solve_at_radius(prob, traced.a)
    assert traced.q != full.q
    Q = 0.5 * (traced.q + full.q)
    sols = equilibria_at_load(prob.replace(value=Q))
    refs = analytic.solve_load(Q, n, K, V)
    assert len(sols) == len(refs)
    for sol, ref in zip(sols, refs):
        assert abs(sol.a - ref.alpha) <= max(sol.error_estimate["a"], 1e-12) * sol.a


@pytest.mark.parametrize("xtol", [1e-6, 1e-9])
def test_newton_stopped_at_a_step_lies_within_about_that_step_of_the_root(xtol):
    """solve_state(xtol): the iterate it returns differs from the one polished to the rounding floor, on the
    same discretisation, by at most about the step it declined (first order: the step is -J^-1 r), and
    that step is below xtol. Reference: the polished Newton solve itself (xtol = 0)."""
    from capbem.bem.basis import RingBasis
    from capbem.bem.mesh import contact_mesh
    from capbem.equilibrium.newton import Evaluator, solve_state

    prob = Problem(PowerProfile(2), "alpha", 0.13, K=1e-4, V=1e-4)
    ev = Evaluator(prob, RingBasis(contact_mesh(None, 0.35), 4, weighted=True))
    start = initial_state(prob, 0.13)
    polished = solve_state(prob, ev, *start)
    stopped = solve_state(prob, ev, *start, xtol=xtol)
    assert polished.step_left == 0.0 and 0.0 < stopped.step_left <= xtol
    assert stopped.iterations < polished.iterations
    for name in ("b", "p0"):
        miss = abs(getattr(stopped, name) / getattr(polished, name) - 1)
        assert miss <= 3 * stopped.step_left, (name, miss, stopped.step_left)


PUSHING = [
    (PolynomialProfile(((5.018282149834413, 2.0), (1.0, 4.0))), "alpha", 0.0013814793691395422, 0.028610047765196073,
     0.007120456198809024, 0.22065273213937198, True),
    (SphereProfile(0.08830109403530641), "Q", 0.0, 2.1073168403784817e-06, 7.520634421304446e-06,
     0.0025290330785232807, False),
]


@pytest.mark.parametrize("profile,control,value,K_,V_,cos_theta,outer", PUSHING, ids=["alpha", "Q"])
def test_a_meniscus_that_pushes_is_no_equilibrium_named_by_its_curvatures(profile, control, value, K_, V_,
                                                                           cos_theta, outer):
    # under the azimuthal term a wide rigid gap, h(b) > 2 b cos(theta), takes p0 = 2 K cos/h - K/b below 0
    # (drawn by a hunt of extreme cases: small cos(theta), large V): the start's Newton met log p0 of a
    # negative p0 and stopped with a ConvergenceError blaming double precision. Reference: (1.2) in closed
    # form at the rigid-gap meniscus radius, whose two curvatures the message names.
    from capbem.api.run import bem_solutions
    from capbem.model.meniscus import gap

    problem = Problem(profile, control, value, K=K_, V=V_, cos_theta=cos_theta,
                      effects=Effects(outer_deformation=outer, azimuthal_curvature=True), numerics=Numerics(tol=1e-6))
    with pytest.raises(NoEquilibrium, match="pushes instead of pulling") as err:
        bem_solutions(problem)
    b = float(str(err.value).split("(b = ")[1].split(",")[0])
    a = float(str(err.value).split(" at a = ")[1].split(":")[0])
    assert 2.0 * K_ * cos_theta / float(gap(profile, a, b)) < K_ / b


def _rigid_power_pressure(n, a, K, V, cos_theta):
    """(1.2) with the azimuthal term at the rigid-gap meniscus of f = r^(2n): b from the volume's closed form
    2 pi [(b^(2n+2) - a^(2n+2)) / (2n+2) - a^(2n) (b^2 - a^2) / 2] = V by scipy's brentq."""
    from scipy.optimize import brentq

    def volume(b):
        rise = (b ** (2 * n + 2) - a ** (2 * n + 2)) / (2 * n + 2) - a ** (2 * n) * (b * b - a * a) / 2
        return 2 * math.pi * rise - V

    b = brentq(volume, a, a + 1.0, xtol=1e-15, rtol=1e-15)
    return 2 * K * cos_theta / (b ** (2 * n) - a ** (2 * n)) - K / b


def test_a_load_curve_into_a_pushing_meniscus_stops_naming_it_where_it_begins():
    # a load curve whose p0 falls to 0 (an ad hoc hunt: n = 5.997, cos(theta) = 0.002828) stopped with the
    # Newton failure "the state may be beyond a turning point", and a load beyond it with a ConvergenceError.
    # Reference: the sign of (1.2) at the rigid-gap meniscus of the volume, in closed form (_rigid_power_pressure)
    from capbem.equilibrium.continuation import bracketing_curve
    from capbem.errors import ConvergenceError, PushingMeniscus

    n, liquid = 5.997, dict(K=8.434e-4, V=2.124e-4, cos_theta=0.002828)
    prob = Problem(PowerProfile(n), "Q", 0.2202, effects=Effects(outer_deformation=False, azimuthal_curvature=True),
                   numerics=Numerics(tol=1e-4), **liquid)
    curve = trace(prob.replace(control="alpha", value=0.1), stability=False)
    err, last = curve.error, curve.solutions[-1]
    assert not curve.complete and isinstance(err, PushingMeniscus), curve.message
    assert "pushes instead of pulling" in curve.message and "turning point" not in curve.message
    stop = float(curve.message.split("stopped at a = ")[1].split(":")[0])
    assert last.a < err.radius < stop

    def pressure(a):
        return _rigid_power_pressure(n, a, **liquid)

    assert pressure(last.a) == pytest.approx(last.p0, rel=1e-6)  # the rigid gap: b and p0 are the volume's
    assert pressure(err.radius * (1 - 1e-6)) > 0 > pressure(err.radius * (1 + 1e-6)) and pressure(stop) < 0
    # at p0 = 0 the load is the dry one, which a pulling meniscus lowers: above every point traced
    assert max(s.state.q_dry for s in curve.solutions) < err.load
    with pytest.raises(NoEquilibrium, match="pushes instead of pulling"):
        equilibria_at_load(prob)
    # between the last load traced and the onset's the untraced part may hold equilibria: not a NoEquilibrium
    coarse = bracketing_curve(prob)
    assert isinstance(coarse.error, PushingMeniscus) and coarse.solutions[-1].q < coarse.error.load
    between = prob.replace(value=0.5 * (coarse.solutions[-1].q + coarse.error.load))
    with pytest.raises(ConvergenceError, match="pushes instead of pulling"):
        equilibria_at_load(between, curve=coarse)


def test_a_load_curve_into_a_pushing_meniscus_on_the_deformed_gap_names_it_where_it_begins():
    # the same hunt's liquid with the outer deformation on (the default) still stopped with Newton's "the state
    # may be beyond a turning point" at a = 0.789, the last point (a = 0.683) at p0 = 1.7e-5.
    # Reference: the limit of the traced p0(a) -> 0: tolerance-driven solves at fixed a on their own meshes
    # (Newton on log p0, not the onset's search at p0 = 0), a cubic through four of them 1e-3 a to 4e-3 a
    # below the onset, its root. Both sides meet tol in a: the onset by its degree ladder; the reference's
    # p0 within tol relative (2.7e-6 to 1.1e-5, moving the root by < 3e-11 / (dp0/da = 4e-3)) and its
    # extrapolation, O(h^4) over h = 4e-3 a (3e-10 at tol 1e-4 and 1e-7). So they agree within 2 tol.
    from capbem.equilibrium.continuation import solve_at_radius
    from capbem.errors import PushingMeniscus
    from capbem.model.meniscus import pushing_onset

    tol = 1e-6
    prob = Problem(PowerProfile(5.997), "Q", 0.2202, effects=Effects(azimuthal_curvature=True),
                   numerics=Numerics(tol=tol), K=8.434e-4, V=2.124e-4, cos_theta=0.002828)
    assert prob.effects.outer_deformation
    curve = trace(prob.replace(control="alpha", value=0.1), stability=False)
    err, last = curve.error, curve.solutions[-1]
    assert not curve.complete and isinstance(err, PushingMeniscus), curve.message
    assert "deformed" in curve.message and "turning point" not in curve.message
    stop = float(curve.message.split("stopped at a = ")[1].split(":")[0])
    assert last.a < err.radius < stop and last.p0 > 0
    # the rigid gap's onset lies before the last point, which still pulls: it does not decide the deformed gap
    assert pushing_onset(prob, 0.1, last.a) < last.a
    radii = [err.radius * (1.0 - k * 1e-3) for k in (1, 2, 3, 4)]
    p0 = [solve_at_radius(prob, a, last.start()).p0 for a in radii]
    assert all(p > 0 for p in p0)
    roots = np.roots(np.polyfit(radii, p0, 3))
    limit = [r.real for r in roots if abs(r.imag) < 1e-12 and abs(r.real - err.radius) < 1e-2 * err.radius]
    assert len(limit) == 1 and limit[0] == pytest.approx(err.radius, rel=2 * tol)
    # at p0 = 0 the load is the dry one, which a pulling meniscus lowers: above every point traced
    assert max(s.state.q_dry for s in curve.solutions) < err.load
    with pytest.raises(NoEquilibrium, match="pushes instead of pulling"):
        equilibria_at_load(prob)


@pytest.mark.parametrize("alpha", [0.82, 0.85])
def test_a_thin_meniscus_on_a_wide_contact_solves(alpha):
    # n = 3.72, V = 1.7e-8 on a contact of a = 0.8 (b/a - 1 = 3.5e-5; a hunt of extreme draws, under a load
    # control): the volume is the difference of reciprocity terms 2e5 times larger, noisy at 3e-8, and the
    # Jacobian's difference step of 1e-7 made its volume row 10x off, so Newton's line search failed.
    # Reference: a degree-20 solve at the same radius on the answer's mesh (a convergence study).
    from capbem.api.run import bem_solutions
    from capbem.equilibrium.continuation import solve_at_radius

    problem = Problem(PowerProfile(3.7238431189156174), "alpha", alpha, K=0.0005444977823592591,
                      V=1.7195074115080007e-08, numerics=Numerics(tol=1e-4))
    (sol,) = bem_solutions(problem)
    ref = solve_at_radius(problem.replace(numerics=Numerics(degree=20)), sol.a, sol.start(), mesh=sol.mesh)
    scales = dict(zip(("a", "b", "p0", "c", "q", "fa"), ref.error_scales()))
    for name in ("b", "p0", "c", "q", "fa"):
        true = abs(getattr(sol, name) - getattr(ref, name)) / scales[name]
        # within 10x under (p0 at 0.82: 1.8x), over the noise of both solves (1e-10)
        assert true <= 10.0 * max(sol.error_estimate[name], 1e-11) and sol.error_estimate[name] <= 1e-4, \
            (name, true, sol.error_estimate[name])


def test_a_kelvin_gap_far_below_the_contact_height_solves_without_the_outer_deformation():
    # n = 1, P0 fixed with the Kelvin gap 2 K cos / P0 = 8.5e-8 under a load Q = 5.8 (a = 1.9, f(a) = 3.6; a hunt
    # of extreme draws): the rigid gap f(b) - f(a) rounds at eps f(a) / h(b) = 1e-8, which the residuals' floor
    # left out (conditioning 1 without the outer deformation), so Newton's line search failed at the rounding.
    # Reference: the rigid gap in closed form, f(b) - f(a) = b^2 - a^2 = h_K.
    from capbem.api.run import bem_solutions

    K_, P0, cos_theta = 2.716386087856979e-08, 0.539530667300462, 0.8479849194125016
    problem = Problem(PowerProfile(1), "Q", 5.811102794347372, K=K_, P0=P0, cos_theta=cos_theta,
                      effects=Effects(outer_deformation=False), numerics=Numerics(tol=1e-6))
    (sol,) = bem_solutions(problem)
    h_k = 2.0 * K_ * cos_theta / P0
    delta = math.sqrt(1.0 + h_k / sol.a ** 2) - 1.0
    assert abs((sol.b / sol.a - 1.0) / delta - 1.0) < 1e-6
    assert abs(sol.q / problem.value - 1.0) < 1e-6


def test_a_load_on_a_sphere_finds_its_contact_past_a_quarter_of_the_radius():
    # reference: Segedin (1957), the exact rigid sphere R on a half-space (E* = 1/pi, tests/test_dry.py):
    # at a = 0.6 R the dry load is Q; a meniscus with K = 1e-6 at P0 = 1e-3 adds F_a ~ 1e-4 (0.4 % of Q),
    # so the root lies just above a = 0.3. Before, the bracketing curve stopped at its first range (0.223)
    # because one more extension by 4x would have passed the sphere's end, and the load was "no equilibrium"
    R, a = 0.5, 0.3
    ln = math.log((R + a) / (R - a))
    Q = ((a * a + R * R) / 2 * ln - a * R) / math.pi
    (sol,) = equilibria_at_load(Problem(SphereProfile(R), "Q", Q, K=1e-6, P0=1e-3, numerics=Numerics(tol=1e-8)))
    assert sol.stable and sol.q == pytest.approx(Q, rel=1e-8)
    assert a < sol.a < a * 1.003 and 0 < sol.fa < 4e-3 * Q


def test_a_sphere_pulloff_past_a_quarter_of_the_radius_is_a_turning_point():
    # reference: JKR's pull-off force -(3/2) pi w R, w = 2 K (the Maugis-Dugdale limit of a large P0, here
    # P0 = 5, on a paraboloid; the sphere and the finite P0 lower it a little: 0.927 of it). Before, the trace
    # stopped at its first range (a = 0.141) because one more extension by 4x would have passed the sphere's
    # end, and its last point was reported as the pull-off: 0.746 of JKR
    curve = find_pulloff(Problem(SphereProfile(0.5), "alpha", 1.0, K=2e-3, P0=5.0, numerics=Numerics(tol=1e-8)))
    pull = curve.pulloff
    assert curve.complete and pull.a < curve.solutions[-1].a
    assert 0.9 < pull.q / (-1.5 * math.pi * 2e-3) < 1.0


def test_a_pulloff_at_vanishing_contact_is_the_limit_of_the_rigid_sphere():
    # reference: the rigid sphere, -4 pi R K cos(theta) (Israelachvili, eq. 17.22; R = 1/2 for f = r**2), which
    # a stiff tip (the hunt's 1 um tip on E = 540 GPa, hexadecane at 99.5 % RH) meets to 1e-7 as a -> 0.
    # Before, the pull-off was the load at the smallest traced radius (1e-3 b0), whose contact still
    # carried its Hertz load: 0.58 % above the limit, with an estimate of 2e-13
    K, P0, cos = 6.718681523263164e-09, 2.410656630628116e-08, 0.5
    curve = find_pulloff(Problem(PowerProfile(1), "alpha", 1.0, K=K, P0=P0, cos_theta=cos,
                                 numerics=Numerics(tol=1e-10)))
    pull, rigid = curve.pulloff, -4 * math.pi * 0.5 * K * cos
    assert curve.pulloff_at_vanishing_contact and pull.a < 1e-3 * curve.solutions[0].a
    assert pull.q == pytest.approx(rigid, rel=1e-6)
    assert abs(pull.q - rigid) > 1e-9 * abs(rigid)  # elastic: not the rigid value itself


def test_a_linear_contact_radius_grid_on_a_small_sphere_traces_past_its_first_step():
    # the hunt's 7 nm sphere (glycerol, 60 deg, 7.6 % RH) on a linear grid from a/8 to 4a of its pull-off: the
    # first step multiplies a by 2.35, and a start that kept b/a - 1 = 58 put b at 0.51, past the sphere's
    # end (0.5): the trace stopped at its second point as no equilibrium, and its first point was reported as
    # the pull-off (1.1 % short). Reference: the same pull-off on find_pulloff's geometric grid
    prob = Problem(SphereProfile(0.5), "alpha", 1.0, K=0.00039976846860414713, P0=0.0075091524834671455,
                   cos_theta=0.5, numerics=Numerics(tol=1e-10))
    pull = find_pulloff(prob).pulloff
    a = 0.029419985733716642
    curve = trace(prob, grid=np.linspace(a / 8, 4 * a, 24))
    assert curve.complete and len(curve.solutions) == 24
    assert curve.pulloff.q == pytest.approx(pull.q, rel=1e-9)
    assert curve.pulloff.a == pytest.approx(pull.a, rel=1e-6)


def test_a_load_below_the_first_traced_contact_of_a_wide_kelvin_meniscus_is_found():
    # a 20 nm tip in water at 99.99999 % RH (h_K = 2.6e5 L): the bracketing curve began at 1e-3 b0 = 0.51 L,
    # whose contact already carries +1.9e-6 N, and Q = 0 was 'beyond pull-off' with a compressive pull-off.
    # Reference: DMT (Derjaguin-Muller-Toporov), the Hertz load 8 a**3 / (3 pi) of f = r**2 at E* = 1/pi
    # balancing the rigid sphere's adhesion 2 pi K: a = (3 pi**2 K / 4)**(1/3)
    K = 1.675901550757658e-4
    (sol,) = equilibria_at_load(Problem(PowerProfile(1), "Q", 0.0, K=K, P0=1.2772822172765326e-09,
                                        numerics=Numerics(tol=1e-8)))
    assert sol.stable and sol.a == pytest.approx((3 * math.pi ** 2 * K / 4) ** (1 / 3), rel=1e-3)
    pull = find_pulloff(Problem(PowerProfile(1), "alpha", 1.0, K=K, P0=1.2772822172765326e-09)).pulloff
    assert pull.q == pytest.approx(-2 * math.pi * K, rel=1e-6)  # the rigid sphere, 4 pi R K with R = 1/2


def test_a_located_pulloff_is_judged_by_the_asked_tol():
    """The pull-off is located at an explicit degree (continuation.located_extremum), but its Solution.tol
    and above_tol are the caller's (docs/scene.md [numerics], tol_met): before, the explicit degree made
    tol None and the pull-off of every load curve reported tol_met null. Reference: each estimate
    compared with tol directly."""
    from capbem.equilibrium.continuation import find_pulloff

    prob = Problem(PowerProfile(2), "alpha", 0.13, K=1e-4, V=1e-4, numerics=Numerics(tol=1e-6))
    curve = find_pulloff(prob)
    assert curve.pulloff_located
    pull = curve.pulloff
    assert pull.tol == 1e-6
    assert pull.above_tol() == {k: v for k, v in pull.error_estimate.items() if v > 1e-6}


def _table(r_max, rows, f):
    r = np.linspace(0.0, r_max, rows)
    return TableProfile(tuple(r), tuple(f(r)))


_SPHERE_TABLE = lambda R: lambda r: R - np.sqrt(R * R - r * r)  # noqa: E731
_QUARTIC_TABLE = lambda r: r ** 2 + 0.5 * r ** 4  # noqa: E731


@pytest.mark.parametrize("profile, liquid, tol, top, points", [
    # the first point (a = 0.0071, b = 0.066: b/a - 1 = 8.3) seeded the second (a = 0.093) with its b/a - 1,
    # which put b at 0.87, past the table's end (0.353), beyond its own b: the trace stopped at its second point
    (_table(0.3527856369363123, 8, _QUARTIC_TABLE), dict(K=0.00017457479740909135, V=2.920144492917639e-05,
                                                         cos_theta=0.01), 1e-4, 0.999, 5),
    # the secant in log delta through the second and third points put b at 1.430, past the sphere's end (1.416)
    (SphereProfile(1.4157143258623188), dict(K=6.645632668651027e-06, V=0.3216689666333489), 1e-4, 0.999, 5),
])
def test_a_trace_whose_start_puts_the_meniscus_past_the_profile_end_solves_there(profile, liquid, tol, top, points):
    # hunt-edges sweep draws 1:16 and 1:12 (4 of 24 traces on bounded profiles stopped so, "the meniscus reaches
    # the edge of the punch profile", a NoEquilibrium). Reference: each point solved from its own simplified
    # start, which the continuation's start does not enter
    rm = profile.r_max
    prob = Problem(profile, "alpha", 0.5 * rm, numerics=Numerics(tol=tol), **liquid)
    grid = np.linspace(0.02 * rm, top * rm, points)
    curve = trace(prob, grid=grid[:4], stability=False, refine=False)
    assert curve.complete, curve.message
    for sol in curve.solutions:
        fresh = solve_at(prob.replace(value=sol.a), initial_state(prob, sol.a), check=False, stability=False)
        assert sol.b < rm and sol.b == pytest.approx(fresh.b, rel=10 * tol)
        assert sol.q == pytest.approx(fresh.q, rel=10 * tol, abs=10 * tol * fresh.error_scales()[4])


def test_a_gamma_control_on_a_table_starts_where_its_spline_rounds_the_volume_below_zero():
    # hunt-edges draw 1:0: the bracket of the rigid-gap contact radius starts at a = 1e-12, where the table's
    # spline (f(0) = 3e-19, not 0) rounds the volume to -4e-39; its log was a NaN and the solve stopped with
    # "the rigid-gap meniscus at gamma = 0.01 is not finite" (a ConvergenceError). Reference: the contact-radius
    # control at the radius found, whose rigid-gap meniscus radius is searched at fixed a, finds b = a / gamma
    prof = _table(1.410696863222924, 8, _SPHERE_TABLE(2.821393726445848))
    kw = dict(K=0.14662951780716169, V=0.018987662903735374, effects=Effects(outer_deformation=False))
    prob = Problem(prof, "gamma", 0.01, numerics=Numerics(tol=1e-6), **kw)
    sol = solve_at(prob, gamma_start(prob), check=False, stability=False)
    alpha = Problem(prof, "alpha", sol.a, numerics=Numerics(tol=1e-6), **kw)
    assert solve_at(alpha, initial_state(alpha, sol.a)).b == pytest.approx(sol.a / 0.01, rel=1e-9)


def test_a_gamma_control_on_a_small_contact_of_a_table_converges():
    # hunt-edges draw 3:17: gamma = 0.9 at a Laplace pressure puts a at 5.3e-5 on an 8-row table to r = 2.5,
    # where de Boor's rounding of f (1e-9 of f(a), tests/test_shape.py) made the Laplace residual noise at 1e-8,
    # 1e4 above Newton's floor: "Newton line search failed" (ConvergenceError). Reference: the contact-radius
    # control at the radius found, whose rigid-gap meniscus radius is searched at fixed a, finds b = a / gamma
    prof = _table(2.543318606488497, 8, _QUARTIC_TABLE)
    kw = dict(K=6.59359905365092e-07, cos_theta=1e-4, P0=0.20337140777740917,
              effects=Effects(outer_deformation=False, azimuthal_curvature=True), numerics=Numerics(tol=1e-6))
    prob = Problem(prof, "gamma", 0.9, **kw)
    sol = solve_at(prob, gamma_start(prob), check=False, stability=False)
    alpha = Problem(prof, "alpha", sol.a, **kw)
    assert solve_at(alpha, initial_state(alpha, sol.a)).b == pytest.approx(sol.a / 0.9, rel=1e-8)


def test_a_gamma_control_whose_liquid_overfills_a_table_says_what_bounds_it():
    # hunt-edges draw 1:3: at gamma = 0.999 the meniscus of the widest contact the 0.598 table allows
    # (b = a / gamma below its end) holds less than V; the message was "is not finite" (a NaN at the bracket's
    # small end), and before that "no contact radius fits gamma" without what bounds it or what to change
    prof = _table(0.5976634428796205, 8, _SPHERE_TABLE(0.5982617045842047))
    prob = Problem(prof, "gamma", 0.999, K=0.20161144665801062, V=0.000213050528549382)
    with pytest.raises(NoEquilibrium, match=r"r_max = 0\.597663.*a smaller volume, a smaller gamma .*extends further"):
        gamma_start(prob)


def _sphere_volume_to_its_end(R, a):
    """2 pi int_a^R r (f(r) - f(a)) dr for f = R - sqrt(R**2 - r**2), closed form: int r f dr = R r**2 / 2 +
    (R**2 - r**2)**1.5 / 3."""
    w = R * R - a * a
    return 2 * math.pi * (R * w / 2 - w ** 1.5 / 3 - (R - math.sqrt(w)) * w / 2)


@pytest.mark.parametrize("liquid, says", [
    (dict(V=0.2), r"holds V = (\S+) of the liquid's V = 0\.2; a smaller volume, or a profile that extends further"),
    (dict(P0=1e-4), r"narrower than the Laplace gap 2 K cos\(theta\) / P0 = 2 .*; a larger Laplace pressure"),
])
def test_a_liquid_that_overfills_the_sphere_says_how_much_fits(liquid, says):
    # hunt-edges CLI draws (si039: 99.99 % RH on a 5 nm tip, h_K = 18 L): "no meniscus radius fits the liquid at
    # a = 1e-09 with the rigid gap within the profile (r_max = 0.5)", without what the profile holds or what to
    # change. Reference: the sphere's rigid volume out to its end, in closed form (above); the Laplace gap
    # 2 K / P0 = 2 exceeds the sphere's whole height, R = 0.5
    from capbem.model.meniscus import simplified_geometry

    prob = Problem(SphereProfile(0.5), "alpha", 0.1, K=1e-4, **liquid)
    with pytest.raises(NoEquilibrium, match=r"at a = 0\.1 with the rigid gap within the profile \(r_max = 0\.5\): .*"
                       + says) as info:
        simplified_geometry(prob, 0.1)
    if "V" in liquid:
        held = float(re.search(says, str(info.value)).group(1))
        assert held == pytest.approx(_sphere_volume_to_its_end(0.5, 0.1), rel=1e-5)


def test_a_pulloff_beyond_the_sphere_says_the_profile_bounds_it():
    # hunt-edges CLI draw si014: a 5 nm tip on a solid of E = 1e5 Pa at 1 % RH (K = 20.9): the load still falls
    # where the curve reaches 0.95 of the sphere's radius, the end of its trace, and each row of the humidity
    # sweep said "the load still falls at the end of the traced range", without that the profile ends there.
    # Reference: the traced loads themselves, still falling at the last points
    prob = Problem(SphereProfile(0.5), "alpha", 1.0, K=20.855663742761966, P0=1829.9871921412303,
                   numerics=Numerics(tol=1e-6))
    curve = find_pulloff(prob)
    q = [s.q for s in curve.solutions]
    assert curve.complete and q[-1] < q[-2] < q[-3] and curve.pulloff.a == curve.solutions[-1].a
    assert re.search(r"^the load still falls at the end of the traced range \(a = 0\.95 of the profile's end "
                     r"r_max.*a profile that extends further .* or a stiffer solid$", unturned(prob, curve))


def test_a_load_above_what_the_sphere_carries_says_the_profile_bounds_it():
    # hunt-edges CLI draw s000 (seed 2): Q = 0.75 on a sphere of R = 0.5 said "no equilibrium at Q = 0.75 within
    # a in [7.78e-05, 0.475]", not that 0.475 is as far as the curve goes on the sphere. Reference: the dry load
    # of the exact sphere (Segedin 1957), q = E* ((a**2 + R**2) ln((R + a) / (R - a)) - 2 a R) / 2, in the paper's
    # units Q = q / (pi E* L**2): 0.2017 at a = 0.475, far below 0.75; the meniscus only lowers it, a little
    prob = Problem(SphereProfile(0.5), "Q", 0.75, K=6.386859608705636e-05, V=5.7660216731980073e-05,
                   numerics=Numerics(tol=1e-6))
    with pytest.raises(NoEquilibrium, match=r"the largest load traced is Q = (\S+) \(a = 0\.475\), where the curve "
                       r"reaches 0\.95 of the profile's end \(r_max = 0\.5\); a smaller load") as info:
        equilibria_at_load(prob)
    top = float(re.search(r"traced is Q = (\S+) ", str(info.value)).group(1))
    dry = ((0.475 ** 2 + 0.25) * math.log(0.975 / 0.025) - 0.475) / (2 * math.pi)
    assert 0.95 * dry < top < dry


def test_a_gamma_with_no_deformed_state_is_no_equilibrium_naming_the_ratio():
    """hunt-edges draw 3:34: gamma = 0.5 on a 4-row table at a fixed Laplace pressure with the azimuthal
    term. The rigid-gap start finds a root (its ratio grows with a); on the deformed gap, which grows as a
    (the meniscus load's own displacement), the Laplace ratio stays at 1565-2436 for every a, and Newton
    ended "line search failed" (exit 4). Reference: solves at fixed contact radius with this liquid, which
    put every state at gamma = 0.9997 (b/a - 1 = 2.6e-4), nowhere near 0.5."""
    rm = 0.1908277160788851
    r = np.linspace(0.0, rm, 4)
    liquid = dict(K=0.28707881355510034, cos_theta=1e-4, P0=0.19227612114758444,
                  effects=Effects(azimuthal_curvature=True), numerics=Numerics(tol=1e-4))
    prof = TableProfile(tuple(r), tuple(r ** 2 + 0.5 * r ** 4))
    with pytest.raises(NoEquilibrium, match=r"gamma = 0\.5 with the deformed gap: the Laplace ratio .* stays "
                                            r"between 15\d\d and .*a larger gamma"):
        bem_solutions(Problem(prof, "gamma", 0.5, **liquid))
    for a in (1e-4, 1e-2):
        (sol,) = bem_solutions(Problem(prof, "alpha", a, **liquid))
        assert sol.a / sol.b > 0.999
