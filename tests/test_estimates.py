"""The error estimate is honest: below tol, and within a factor 10 of the true error, over and under.

True errors against the corrected series (capbem.analytic, audited in
docs/errata.md). benchmarks/accuracy_vs_time.py checks the same on its 40 rows;
here they are checked quantity by quantity, and on the roots of a load near
pull-off, whose radius carries the estimate of the load alone.
Below ~1e-12 the true error is rounding, and only the first condition is asked.
"""

import dataclasses
import math

import numpy as np
import pytest

from capbem.series import equilibria as analytic
from capbem.bem.basis import RingBasis
from capbem.bem.mesh import contact_mesh
from capbem.equilibrium.loadroots import equilibria_at_load
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.equilibrium.ladder import QUANTITIES, initial_state, solve_at
from capbem.equilibrium.newton import Evaluator, solve_state
from capbem.equilibrium.rootsolve import _combined_estimates

K = V = 1e-4
FLOOR = 1e-12
# the cases of benchmarks/accuracy_vs_time.py (CASES, TOLS)
BENCHMARK = [(n, alpha) for n in (1, 2, 3) for alpha in (0.03, 0.1, 0.3)] + [(2, 0.13)]


def _alpha_errors(n, alpha, tol, K=K, V=V, finer=False, polish=True):
    """(true, estimate) per quantity b, p0, c, q, F_a of a contact-radius solve, true from the series.

    finer=True: (true, estimate, the true error of the finer level that measured the answer).
    polish=False: the solve as `capbem solve` does it, each level's Newton stopped 1e-4 tol from its root.
    """
    prob = Problem(PowerProfile(n), "alpha", alpha, K=K, V=V, numerics=Numerics(tol=tol))
    sol = solve_at(prob, initial_state(prob, alpha), check=False, stability=False, polish=polish)
    ref = analytic.solve_alpha(alpha, n, K, V)
    r = sol.state.response
    scale = {"b": sol.b, "p0": sol.p0, "fa": abs(sol.fa),
             "c": abs(r.c_dry) + abs(sol.p0 * r.c_p), "q": abs(r.q_dry) + abs(sol.p0 * r.q_p)}
    vals = {"b": ref.beta, "p0": ref.P0, "c": ref.C, "q": ref.Q, "fa": ref.Fa}
    out = {k: (abs(getattr(sol, k) - vals[k]) / scale[k], sol.error_estimate[k]) for k in vals}
    if finer:
        level = dict(zip(QUANTITIES, sol.levels[0]))  # the finer level, first of those that measured the answer
        out = {k: te + (abs(level[k] - vals[k]) / scale[k],) for k, te in out.items()}
    return out


def _honest(true, est, finer_true=None):
    """Within x10 of the true error on both sides (a true error at the floor bounds nothing from below).

    Over x10 is allowed where the answer's true error lies below a tenth of the finer level's that
    measured it (``finer_true``): the error crosses zero there, and every level difference is at least
    0.9 of the finer level's error, so every estimate from it is at least 18x the answer's.
    """
    crossing = finer_true is not None and true < finer_true / 10
    return (est <= 10 * true or crossing) and (true <= FLOOR or true / 10 <= est)


@pytest.mark.parametrize("n,alpha", [(1, 0.1), (2, 0.3), (3, 0.1)])
@pytest.mark.parametrize("tol", [1e-4, 1e-7, 1e-10])
def test_estimate_is_honest(n, alpha, tol):
    errors = _alpha_errors(n, alpha, tol)
    true = max(t for t, _ in errors.values())
    est = max(e for _, e in errors.values())
    assert true <= tol
    assert est <= tol
    if true > FLOOR:
        assert true / 10 <= est <= 10 * true


@pytest.mark.parametrize("polish", [True, False])
@pytest.mark.parametrize("n,alpha", BENCHMARK)
@pytest.mark.parametrize("tol", [1e-4, 1e-6, 1e-8, 1e-10])
def test_each_estimate_is_honest_on_the_benchmark_rows(n, alpha, tol, polish):
    # each quantity on its own: a load root carries the estimate of q alone into its radius, so
    # an estimate that is honest only as the largest of the six would not do (n = 2, alpha = 0.13
    # at tol 1e-6 reported 3.2e-8 for a true 2.2e-9 before the rate was shared)
    for name, (true, est, finer_true) in _alpha_errors(n, alpha, tol, finer=True, polish=polish).items():
        assert true <= tol, name
        assert _honest(true, est, finer_true), (name, true, est, finer_true)


# cases of a random sweep (benchmarks/estimate_replay.py) where the error fell ~1000x from degree 2 to 4
# and ~30-50x per level after: an estimate of the finer level from the first rate was up to 100x
# below its error, and above tol (n = 3, alpha = 0.311: 5.9e-9 at tol 1e-9, reported 5.1e-11)
RANDOM_CASES = [(3, 1.0e-5, 9.5e-4, 0.19, 1e-6), (3, 2.25e-5, 7.43e-3, 0.311, 1e-9),
                (3, 4.60e-4, 3.72e-5, 0.0549, 1e-9), (2, 6.99e-4, 2.77e-6, 0.0169, 1e-10)]


@pytest.mark.parametrize("polish", [True, False])
@pytest.mark.parametrize("n,K_,V_,alpha,tol", RANDOM_CASES)
def test_each_estimate_is_honest_where_the_lowest_levels_converge_fastest(n, K_, V_, alpha, tol, polish):
    for name, (true, est, finer_true) in _alpha_errors(n, alpha, tol, K_, V_, finer=True, polish=polish).items():
        assert true <= tol, name
        assert _honest(true, est, finer_true), (name, true, est, finer_true)


@pytest.mark.parametrize("n", [1, 2])
@pytest.mark.parametrize("fraction", [0.999, 0.9999])
@pytest.mark.parametrize("tol", [1e-4, 1e-6])
def test_roots_near_pulloff_are_estimated_within_ten_over_and_under(n, fraction, tol):
    # near the fold dq/da is small, and the radius's estimate is the load's divided by it: for
    # n = 1 at 0.999 pull-off the levels of q agreed by chance, and the stable root's a was
    # reported at 6.3e-12 for a true 3.1e-9. True values: the series (capbem.series solve_load).
    # Each quantity on its own (q is the control): the error at fixed a and the shift of a cancel
    # in c there, so adding their sizes over-estimated c x11-21 (rootsolve._combined_estimates).
    Q = fraction * analytic.pulloff(n, K, V).Q
    sols = equilibria_at_load(Problem(PowerProfile(n), "Q", Q, K=K, V=V, numerics=Numerics(tol=tol)))
    refs = analytic.solve_load(Q, n, K, V)
    assert len(sols) == len(refs) == 2
    for root, (s, r) in enumerate(zip(sols, refs)):
        scale = dict(zip(QUANTITIES, s.error_scales()))
        vals = {"a": r.alpha, "b": r.beta, "p0": r.P0, "c": r.C, "fa": r.Fa}
        for name, v in vals.items():
            true = abs(getattr(s, name) - v) / scale[name]
            assert _honest(true, s.error_estimate[name]), (root, name, true, s.error_estimate[name])


RHO, SCALE = 0.05, 2.0


def _synthetic_levels(x_err, z_err):
    """Two levels at fixed a = 1, (the finer, the answer), whose quantities err by x_err[i] rho^k, the load
    q by z_err rho^k, k = 1 and 0."""
    star = np.array([1.0, 1.5, 0.3, 0.8, 0.4, -0.2])
    err = np.array(x_err, dtype=float)
    err[QUANTITIES.index("q")] = z_err
    return tuple(star + err * RHO ** k for k in (1, 0))


def test_combined_levels_cancel_the_shift_of_the_radius():
    # X_k = X* + A rho^k, q_k = q* + B rho^k: at the root X errs by (A - s B) with s = X'/q' (k = 0),
    # measured as twice the difference from the finer level, 2 |A - s B| (1 - rho).
    # b: s = A/B, an exact cancellation, so the floor (the sum of sizes would give ~|A|);
    # p0: slope 0, its own error; c: s = -A/B, the two parts add; F_a: a partial cancellation.
    A, B, qslope = 1e-3, 4e-3, 0.5
    slopes = {"b": A / B * qslope, "p0": 0.0, "c": -A / B * qslope, "q": qslope, "fa": 0.25 * A / B * qslope}
    weights = np.zeros(len(QUANTITIES))
    weights[QUANTITIES.index("q")] = 1.0
    moving = ["b", "p0", "c", "fa"]
    est = _combined_estimates(_synthetic_levels([0.0, A, A, A, 0.0, A], B), np.full(6, SCALE), weights, slopes,
                              moving)
    per_unit = 2.0 * (1 - RHO) / SCALE
    assert est["b"] == 2e-13
    assert est["p0"] == pytest.approx(A * per_unit, rel=1e-9)
    assert est["c"] == pytest.approx(2 * A * per_unit, rel=1e-9)
    assert est["fa"] == pytest.approx(0.75 * A * per_unit, rel=1e-9)


def test_combined_estimates_need_levels_and_resolved_slopes():
    slopes = dict.fromkeys(("b", "p0", "c", "q", "fa"), 1.0)
    weights = np.eye(len(QUANTITIES))[QUANTITIES.index("q")]
    levels = _synthetic_levels([1e-3] * 6, 1e-3)
    assert _combined_estimates((), np.ones(6), weights, slopes, ["b"]) is None
    assert _combined_estimates(levels, np.ones(6), weights, {**slopes, "c": math.nan}, ["b"]) is None
    assert _combined_estimates(levels, np.ones(6), weights, {**slopes, "q": 0.0}, ["b"]) is None


@pytest.mark.parametrize("n,alpha", [(1, 0.03), (2, 0.3)])
@pytest.mark.parametrize("stiffness", [None, 0.01])
@pytest.mark.parametrize("tol", [1e-4, 1e-6])
def test_approach_roots_are_estimated_within_ten_over_and_under(n, alpha, stiffness, tol):
    # the approach (or the spring's base) at the series state of contact radius alpha; the root is
    # found by a search on trial solves' own meshes, so the final solve had missed its approach by
    # up to the search's tolerance: n = 1, alpha = 0.03 at tol 1e-6 reported a at 7.4e-11 for a true
    # 1.8e-6 before the root was moved onto it. True values: the series (capbem.series solve_alpha).
    from capbem.equilibrium.approach import equilibria_at_approach

    ref = analytic.solve_alpha(alpha, n, K, V)
    z = ref.C + (0.0 if stiffness is None else ref.Q / stiffness)
    extra = {} if stiffness is None else {"stiffness": stiffness}
    sols = equilibria_at_approach(Problem(PowerProfile(n), "C", z, K=K, V=V, numerics=Numerics(tol=tol), **extra))
    s = min((s for s in sols if s.a > 0), key=lambda s: abs(s.a - alpha))
    assert abs(s.a - alpha) < 1e-3 * alpha
    scale = dict(zip(QUANTITIES, s.error_scales()))
    vals = {"a": ref.alpha, "b": ref.beta, "p0": ref.P0, "c": ref.C, "q": ref.Q, "fa": ref.Fa}
    held = "c" if stiffness is None else None
    for name, v in vals.items():
        true = abs(getattr(s, name) - v) / scale[name]
        if name == held or true <= FLOOR:
            continue  # the control keeps its own estimate; below the floor only rounding is left
        assert true <= tol, name
        assert _honest(true, s.error_estimate[name]), (name, true, s.error_estimate[name])


def test_a_root_found_between_a_fold_s_two_roots_is_walked_onto_its_load():
    # the load 3e-5 above the pull-off of n = 3 (K = 1.4e-6, V = 3.9e-5, tol 1e-3; a hunt of extreme draws):
    # the bracketing curve's fold lies on the other side of the load, so both roots were found near the
    # fold, between the final mesh's two roots. The walk onto the load stopped at its first step, which
    # lands beyond the root, farther off: both roots came back 1.4e-8 off the load and 3e-3 off in a,
    # against an estimate of 4e-5. True values: the series (capbem.series solve_load).
    n, K_, V_, Q = 3, 1.3837414926624496e-06, 3.909177118438236e-05, -0.0004861750521591536
    tol = 1e-3
    sols = equilibria_at_load(Problem(PowerProfile(n), "Q", Q, K=K_, V=V_, numerics=Numerics(tol=tol)))
    refs = analytic.solve_load(Q, n, K_, V_)
    assert len(sols) == len(refs) == 2
    for root, (s, r) in enumerate(zip(sols, refs)):
        scale = dict(zip(QUANTITIES, s.error_scales()))
        vals = {"a": r.alpha, "b": r.beta, "p0": r.P0, "c": r.C, "q": r.Q, "fa": r.Fa}
        for name, v in vals.items():
            true = abs(getattr(s, name) - v) / scale[name]
            assert true <= s.error_estimate[name] <= tol, (root, name, true, s.error_estimate[name])


def test_a_load_within_the_pull_offs_error_is_searched_on_the_pull_offs_mesh():
    # n = 1 (K = 2.9e-4, V = 3.2e-8, tol 1e-4; a hunt of extreme draws): the load lies 2e-10 above the refined
    # pull-off, and the piece from the traced point 1e-4 above it to the pull-off was searched on the traced
    # point's mesh, on which the pull-off's radius lies above the load: Brent found no sign change and
    # stopped with a ConvergenceError. True values: the series (capbem.series solve_load).
    n, K_, V_, Q = 1, 0.0002896097044622744, 3.1957570973565405e-08, -0.0013651028910970097
    tol = 1e-4
    sols = equilibria_at_load(Problem(PowerProfile(n), "Q", Q, K=K_, V=V_, numerics=Numerics(tol=tol)))
    refs = analytic.solve_load(Q, n, K_, V_)
    assert len(sols) == len(refs) == 2
    for root, (s, r) in enumerate(zip(sols, refs)):
        true = abs(s.a - r.alpha) / s.a
        assert true <= s.error_estimate["a"] <= tol, (root, true, s.error_estimate["a"])


def test_a_root_whose_tighter_tol_the_ladder_cannot_meet_keeps_its_larger_estimate():
    # 3e-8 of the load above the pull-off (n = 4.59, azimuthal term, tol 1e-8; a hunt of extreme draws), the
    # flat curve amplifies the load's error into a, and root_solution tightens tol to 7e-11, which the ladder
    # does not meet on the root's mesh by degree 28: its ConvergenceError stopped the load control. The
    # documented answer is the larger estimate (root_solution): both roots are returned, each with its
    # estimate. Reference: the outcome class (a degree-20 solve is no better than 4e-7 this near the fold).
    problem = Problem(PowerProfile(4.589523951517216), "Q", -0.14819903663977235, K=0.015183678170292241,
                      V=4.4521741413285664e-07, cos_theta=0.4665005201364788,
                      effects=Effects(azimuthal_curvature=True), numerics=Numerics(tol=1e-8))
    sols = equilibria_at_load(problem)
    assert len(sols) == 2 and sols[0].a < sols[1].a
    for s in sols:
        assert abs(s.q / problem.value - 1.0) < 1e-9
        assert all(math.isfinite(v) and v > 0 for v in s.error_estimate.values())


def test_a_load_root_search_takes_its_ends_loads_from_the_curve():
    # an 801-row table of r^6.4, 1.9e-7 of the load above pull-off (tol 1e-3; a hunt of extreme draws): Brent
    # between a traced point and the refined pull-off solved the far end again on the near end's mesh, which
    # put it on the load's other side (no sign change, a ConvergenceError), or where that mesh does not resolve
    # it at all (a narrow meniscus at tol 1e-12). The ends' loads are the curve's. Reference: the outcome
    # class and the load (q = Q to the root's estimate); two roots, by a contact-radius scan at tol 1e-6
    # (q = -0.1773 at a = 0.45, -0.2387 at 0.6, -0.1746 at 0.75, +0.075 at 0.85): the falling, unstable one
    # below 0.45 and the rising, stable one below 0.75. Until the curve reached 0.95 of the table's end it
    # stopped at a = 0.448 (one more 4x extension would have passed the end), and the stable root was missed.
    from capbem.model.profiles import TableProfile

    r = np.linspace(0.0, 0.8961262590225736, 801)
    table = TableProfile(tuple(r), tuple(r ** (2 * 3.1995081877875413)))
    problem = Problem(table, "Q", -0.17628600919503382, K=0.022677988765684155, V=1.3381603819880688e-05,
                      numerics=Numerics(tol=1e-3))
    sols = equilibria_at_load(problem)
    assert [s.stable for s in sols] == [False, True]
    assert 0.32 < sols[0].a < 0.45 and 0.687 < sols[1].a < 0.75
    for s in sols:
        scale_q = s.error_scales()[QUANTITIES.index("q")]
        assert abs(s.q - problem.value) / scale_q <= s.error_estimate["q"] and max(s.error_estimate.values()) <= 1e-3


def _thin_meniscus():
    """(problem, solution) of a 1.4e-5-wide meniscus on an 11-row table punch r**2 + r**4/2, tol 1e-8."""
    from capbem.model.profiles import TableProfile

    r = np.linspace(0.0, 4.185957344661383, 11)
    prof = TableProfile(tuple(r), tuple(r ** 2 + 0.5 * r ** 4))
    prob = Problem(prof, "alpha", 0.8823244380720069, K=0.0807709360786081, V=6.760443357459873e-08,
                   effects=Effects(outer_deformation=True, azimuthal_curvature=False), numerics=Numerics(tol=1e-8))
    return prob, solve_at(prob, initial_state(prob, prob.value))


def test_a_thin_meniscus_whose_levels_agree_below_the_rounding_takes_the_rechecks_spread():
    """b/a - 1 = 1.4e-5 on an 11-row table (r**2 + r**4/2): the finer level starts at the coarser one's root,
    whose residuals already lie below their rounding floor, so it takes no step and the levels' difference
    is 0 (estimate 2e-13). Reference: the same radius solved at explicit degrees 6 ... 20, each from the
    answer's start and from starts 1e-6 and 1e-4 off it, whose p0 scatter by ~5e-7 (the independent
    measure of what double precision resolves here); the residual re-check's volume misfit (6e-7) sees it
    too. One start alone samples the scatter too narrowly: from it the compiled Newton's solves spread by
    8e-8 only (session 12). Found by session 10's hunt (seed 3, draw 258)."""
    prob, sol = _thin_meniscus()
    assert sol.b / sol.a - 1 < 2e-5
    a, d0, p0 = sol.start()
    starts = [(a, d0 * f, p0 * f) for f in (1.0, 1.0 + 1e-6, 1.0 - 1e-6, 1.0 + 1e-4)]
    scatter = max(abs(solve_at(prob.replace(numerics=Numerics(degree=d)), s).p0 / sol.p0 - 1)
                  for d in (6, 8, 12, 16, 20) for s in starts)
    assert scatter > 1e-8  # the case is what it claims: p0 is resolved to no better than this
    est = sol.error_estimate["p0"]
    assert scatter / 10 <= est <= 10 * scatter, (est, scatter)


def test_a_solution_short_of_tol_names_its_estimates_above_it():
    """Solution.above_tol: the thin meniscus above (its p0 resolved to ~5e-7 only, the scatter over explicit
    degrees) reports its estimates above tol = 1e-8, and a quantity sweep's row flags them; an explicit
    degree sets no target (tol None, nothing above it), nor does a solution without an estimate."""
    from capbem.api.quantity_sweep import _status

    prob, sol = _thin_meniscus()
    assert sol.tol == 1e-8
    above = sol.above_tol()
    assert above == {k: v for k, v in sol.error_estimate.items() if v > 1e-8} and above["p0"] > 1e-7
    assert _status({}, sol).startswith("flag: error estimate above tol = 1e-08 (") and "p0 " in _status({}, sol)
    explicit = solve_at(prob.replace(numerics=Numerics(degree=6)), sol.start())
    assert explicit.tol is None and explicit.above_tol() == {}
    assert dataclasses.replace(sol, error_estimate={}).tol is None
    met = solve_at(prob.replace(V=1e-4), initial_state(prob.replace(V=1e-4), prob.value))
    assert max(met.error_estimate.values()) <= 1e-8 and met.above_tol() == {} and _status({}, met) == "ok"


def test_a_derived_volume_that_the_recheck_does_not_resolve_is_flagged():
    """At a fixed Laplace pressure the volume is derived and has no estimate of its own. On a meniscus of
    b - a = 2e-8 (hunt-edges draw 438: n = 0.75 at a = 0.999999) its reciprocity sum cancels so far that it
    came out 1.8e-16 at tol 1e-6, 1.0e-16 at 1e-8 and -1.0e-15 at degree 20, silently. Reference: the residual
    re-check's direct quadrature of the gap (1.2e-15 at every tol), which disagrees with it 5-fold: the volume
    is flagged above tol with that misfit. A resolved meniscus at the same tol keeps its volume unflagged."""
    thin = Problem(PowerProfile(0.75), "alpha", 0.999999, K=4.082104286035073e-07, cos_theta=0.01,
                   P0=0.31063115775432415, numerics=Numerics(tol=1e-6))
    sol = solve_at(thin, initial_state(thin, thin.value), polish=False)
    assert sol.b - sol.a < 1e-7 and sol.residuals["volume"] > 1.0
    assert sol.above_tol()["volume"] == sol.residuals["volume"]
    wide = Problem(PowerProfile(1.0), "alpha", 0.1, K=1e-4, P0=0.05, numerics=Numerics(tol=1e-6))
    ok = solve_at(wide, initial_state(wide, wide.value))
    assert ok.residuals["volume"] < 1e-10 and "volume" not in ok.above_tol()


def test_a_root_solved_to_a_tighter_tol_is_judged_by_the_asked_one():
    """root_solution tightens tol where a flat q(a) magnifies the load's error; the root's Solution.tol and
    above_tol are still the caller's tol (the definition of tol_met, docs/scene.md [numerics]). Before, the
    tighter tol (2.0e-9) was reported, and an estimate of 2.4e-9 under tol = 1e-8 was flagged above tol
    (a Kelvin scene of the hunt: n = 3, ethanol at 1.3 % RH, just inside its pull-off)."""
    prob = Problem(PowerProfile(3.0), "Q", -1.5480407893000143, K=0.6471432604956792, P0=17.404600201478647,
                   cos_theta=0.7614337002791711, numerics=Numerics(tol=1e-8))
    sols = equilibria_at_load(prob)
    assert len(sols) == 2
    for sol in sols:
        assert sol.tol == 1e-8
        assert sol.above_tol() == {k: v for k, v in sol.error_estimate.items() if v > 1e-8}
    assert max(sols[1].error_estimate.values()) > 2.1e-9  # the case is what it claims: above the tightened tol


# draw 1080 of session 11's humidity hunt: a 0.72 mm cone (E = 3.7 MPa) pressed by 18 mN under hexadecane at
# 17 % RH, theta = 85.8 deg, swept in the cone's radius: b/a - 1 = 4.1e-7. Three neighbouring radii of the
# sweep (its points 3, 4, 5), dimensionless: (Q, K)
THIN_CONE = [(0.0006188477131566354, 1.3700551665519961e-06), (0.0006086903156105919, 1.3587650129219875e-06),
             (0.0005986996355343168, 1.3475678975667169e-06)]


def _tight_load_root(problem, sol, mesh, degree):
    """The state at the load root near ``sol`` on ``mesh`` at ``degree``, by Newton run to 1e-16 of its
    residuals' rounding scale (the solver stops at 1e-13 of it: 1e-6 in the Laplace ratio on this meniscus),
    from the root of the line through q at a (1 - 1e-6), a and a (1 + 1e-6)."""
    at = problem.replace(control="alpha", value=sol.a)
    ev = Evaluator(at, RingBasis(mesh, degree, weighted=True))

    def state(a):
        return solve_state(at.replace(value=a), ev, a, sol.b / sol.a - 1.0, sol.p0, tol=1e-16)

    states = [state(sol.a * (1.0 + f)) for f in (-1e-6, 0.0, 1e-6)]
    slope, q0 = np.polyfit([s.a - sol.a for s in states], [s.q for s in states], 1)
    return state(sol.a + (problem.value - q0) / slope)


def test_neighbouring_thin_menisci_short_of_tol_all_answer_flagged_with_honest_estimates():
    """b/a - 1 = 4e-7: h(b) is a difference of terms 1e7 times larger, so Newton stops at Laplace residuals
    of 1e-6 and the next level, started at that root, takes no step. Each level's difference then wanders
    around 1e-8 in F_a: at point 3 of the sweep one fell below tol = 1e-8 (answered, the re-check's spread
    raising the estimate to 1.9e-6: flagged), at its neighbour 4 none did by degree 28 (ConvergenceError,
    exit 4), 19 of the sweep's 50 points so. Now the ladder's end answers with the floor of what double
    precision resolves (the re-check's spread, Newton's stopping floor: 2e-6, 3e-6) where it stands above
    every level estimate (ladder._rounding_limited): each point is flagged. Reference:
    the root solved again by Newton to 1e-16 of its rounding scale, at degrees 20 and 28 on the answer's mesh
    and at degree 20 on a mesh graded by 0.2 instead of 0.35 (the three agree to 1e-10 in a): the true
    errors (F_a 5e-7, a 9e-9) lie below the estimates (2e-6), and F_a's above tol, so the flag is due."""
    for Q, K_ in THIN_CONE:
        problem = Problem(PowerProfile(1), "Q", Q, K=K_, P0=1.1515919415404996, cos_theta=0.07369651730416558,
                          numerics=Numerics(tol=1e-8))
        (sol,) = equilibria_at_load(problem)
        assert sol.b / sol.a - 1 < 1e-6
        # and the volume, derived at this fixed Laplace pressure: the re-check's direct quadrature differs from
        # the reciprocity sum by 1e-3 (its terms cancel 1e7:1), so it is not resolved to tol either
        assert set(sol.above_tol()) == set(QUANTITIES) | {"volume"} and sol.residuals["volume"] > 1e-4
        scale = dict(zip(QUANTITIES, sol.error_scales()))
        finer = contact_mesh(delta=sol.b / sol.a - 1, ratio=0.2, origin_layers=6)
        for mesh, degree in ((sol.mesh, 20), (sol.mesh, 28), (finer, 20)):
            ref = _tight_load_root(problem, sol, mesh, degree)
            true = {k: abs(getattr(sol, k) - getattr(ref, k)) / scale[k] for k in QUANTITIES}
            assert true["fa"] > 1e-8  # the case is what it claims: F_a is resolved to no better than tol
            for name, err in true.items():
                assert err < sol.error_estimate[name], (Q, degree, name, err, sol.error_estimate[name])


def test_an_erratic_ladder_from_the_last_but_one_degree_climbs_from_the_lowest():
    # hunt-edges sweep draw 9:10: a trace on a 101-row table (a sphere to 0.999 R) passes first_degree = 28, its
    # neighbour's, to the next point; past 0.52 the contact holds more knots than the mesh makes edges, the levels
    # converge erratically and each is measured by the one before it too, which the ladder (28, 32) does not
    # have: an UnboundLocalError. Reference: the same solve from the lowest degree, which meets tol = 1e-4
    from capbem.model.profiles import TableProfile

    R, r_max = 0.8069852669376706, 0.8061782816707329
    r = np.linspace(0.0, r_max, 101)
    prob = Problem(TableProfile(tuple(r), tuple(R - np.sqrt(R * R - r * r))), "alpha", 0.6, K=0.0018732104205860505,
                   cos_theta=1e-4, P0=0.02919466816169499, numerics=Numerics(tol=1e-4))
    start = initial_state(prob, 0.6)
    sol = solve_at(prob, start, check=False, stability=False, polish=False, first_degree=28)
    ref = solve_at(prob, start, check=False, stability=False, polish=False)
    assert max(sol.error_estimate.values()) < 1e-4
    assert sol.b == pytest.approx(ref.b, rel=1e-12) and sol.q == pytest.approx(ref.q, rel=1e-12)
