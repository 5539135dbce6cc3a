"""Tolerance-driven BEM solves of one dimensionless problem.

A solve runs the Newton loop of :mod:`capbem.equilibrium.newton` on a sequence of
discretisations of rising polynomial degree on one graded mesh. The pressure
converges geometrically in the degree (the basis carries the edge
singularity, the mesh grading the nearby singularity at r = b). The error of a
level x_{k-1} is measured against the next, x_k: twice |x_k - x_{k-1}|. Where
the error contracts by r <= 1/2 from one level to the next, this lies between
2 (1 - r) and 2 (1 + r) times the true error of x_{k-1}: a bound, and within
x3 of it. The ladder stops at the first level so measured below ``tol`` for
a, b, p0, c, q and F_a, and answers with that level; the finer one only
measures it. (An estimate of the finer level from the rate of contraction
would need that rate, which the low levels do not show: from degree 2 to 4
the error often falls 1000x where the next levels fall 30x, and such a tail
estimate left 38 quantities of 6650 random stops above tol and 174 under a
tenth of their error; ``benchmarks/estimate_replay.py``.)
"""

import math

import numpy as np

from capbem.bem.basis import RingBasis
from capbem.bem.mesh import contact_mesh, unresolved
from capbem.equilibrium.newton import Evaluator, solve_state
from capbem.equilibrium.residuals import check_residuals, floor_spread, recheck_spread
from capbem.equilibrium.solution import QUANTITIES, Solution, error_scales
from capbem.equilibrium.stability import curve_derivatives, is_stable
from capbem.errors import CapbemError, ConvergenceError, NoEquilibrium
from capbem.model import meniscus

__all__ = ["Solution", "QUANTITIES", "DEGREES", "solve_at", "initial_state", "gamma_start", "solve_gamma",
           "mesh_delta", "derivatives_at", "level_estimates", "rechecked"]

DEGREES = (2, 4, 6, 8, 10, 12, 14, 16, 20, 24, 28, 32)
_SAFETY = 2.0  # a level's error is twice its difference from the next level
_FLOOR = 2e-13  # Newton stops at relative residuals ~1e-13 (times the conditioning): the accuracy floor
_NEWTON_TOL = 1e-13  # that relative residual: solve_state's tol, which the ladder's solves keep
# The solve that only locates the state for its mesh stops at this relative residual floor, or where its
# next step is below _LOCATE_STEP: the mesh is graded to the located delta binned to half octaves
_LOCATE = 1e-7
_LOCATE_STEP = 1e-4
# An unpolished ladder (solve_at(polish=False)) stops each level's Newton this fraction of tol from its root
_NEWTON_SHARE = 1e-4
# The mesh is graded to delta rounded down onto this many values per octave: a finer grading than the
# state's (never coarser), and one that the nearby states of a curve, a search or a map share, with
# their assembled operators, which depend on the mesh and the degree alone.
_MESH_BINS = 2


def mesh_delta(problem, a, b):
    """Relative distance from the contact edge to the nearest singularity of the effective punch."""
    deltas = []
    if problem.effects.meniscus and b > a:
        deltas.append(b / a - 1.0)
    rmax = problem.profile.r_max
    if math.isfinite(rmax):
        deltas.append(rmax / a - 1.0)
    return min(deltas) if deltas else None


def _origin_layers(problem):
    return 0 if problem.profile.smooth_in_r2 else 6


def initial_state(problem, a):
    """(a, delta, p0) of the simplified approach at contact radius a: the Newton start."""
    if not problem.effects.meniscus:
        return meniscus.start(a, a, 0.0)
    return meniscus.start(a, *meniscus.simplified_geometry(problem, a))


def gamma_start(problem):
    """(a, delta, p0) of the simplified approach at fixed gamma = a/b (rigid gap)."""
    a, p0 = meniscus.simplified_contact_radius(problem, problem.value)
    return meniscus.start(a, a / problem.value, p0)


_GAMMA_SCAN = 40  # contact radii, log-spaced over meniscus.gamma_contact_range, of the deformed-gap scan


def solve_gamma(problem):
    """The gamma control: the ladder from the rigid-gap start (:func:`gamma_start`). Where Newton fails
    there, a scan of the deformed gap's Laplace ratio over the contact radii decides: no sign change of
    ratio - 1 at any of _GAMMA_SCAN radii is no equilibrium (as the rigid start decides by its bracket's
    ends); otherwise the failure stands. With the azimuthal term a tiny contact's deformed gap grows as a
    (the meniscus load's own displacement) where the rigid one grows as a**2, so the ratio can be
    scale-free and have no root the rigid start's root suggested (hunt-edges draw 3:34: 1565 to 1967)."""
    try:
        return solve_at(problem, gamma_start(problem), polish=False)
    except ConvergenceError as exc:
        why = _no_deformed_gamma_root(problem)
        if why is None:
            raise
        raise NoEquilibrium(why) from exc


def _no_deformed_gamma_root(problem):
    """Why no contact radius fits the gamma control on the deformed gap (the scan's range of the Laplace
    ratio), or None where ratio - 1 changes sign among the scan's radii (or no radius evaluates)."""
    g = problem.value
    lo, hi = meniscus.gamma_contact_range(problem, g)
    ratios = []
    for a in np.geomspace(lo, hi, _GAMMA_SCAN):
        b = a / g
        try:
            aff = _evaluator(problem, _mesh(problem, a, b), DEGREES[0]).affine(a, b / a - 1.0)
        except CapbemError:
            continue
        # the volume fixes p0 where it is given (affine in p0), else the Laplace pressure is P0
        p0 = problem.P0 if problem.P0 is not None else (problem.V - aff.v0) / aff.v1
        ratio = meniscus.laplace_ratio(problem, b, p0, aff.h0 + p0 * aff.h1)
        if math.isfinite(ratio):
            ratios.append(ratio)
    if not ratios or min(ratios) <= 1.0 <= max(ratios):
        return None
    return (f"no contact radius fits gamma = {g} with the deformed gap: the Laplace ratio (p0 + K/b) h(b) / "
            f"(2 K cos theta) stays between {min(ratios):.4g} and {max(ratios):.4g} at {len(ratios)} contact radii "
            f"from {lo:.3g} to {hi:.3g} (the rigid gap's start found one); "
            + ("a larger gamma (a narrower meniscus)" if min(ratios) > 1.0 else "a smaller gamma (a wider meniscus)")
            + ", or another liquid (its P0 or contact angle)")


def _levels(problem, first_degree=None):
    """(the degrees of the ladder, whether the degree is explicit); a tolerance-driven ladder from
    ``first_degree`` (one of DEGREES but the last) when it is given."""
    num = problem.numerics
    if num.degree is not None:
        d = num.degree
        # a finer companion measures the error of an explicit discretisation; the solution stays at degree d
        return (d + 2, d), True
    if first_degree in DEGREES[:-1]:
        return DEGREES[DEGREES.index(first_degree):], False
    return DEGREES, False


def level_estimates(levels, scales):
    """Relative error estimates of the last of ``levels`` (arrays of the quantities), measured by the others.

    Twice its largest difference from them (_SAFETY), relative to ``scales``, and not below the accuracy
    floor. The ladder measures a level by the next finer one, and, where the levels converge erratically
    (:func:`_erratic`), by the coarser one before it too: no credit then for one chance agreement.
    """
    *others, answer = levels
    scales = np.maximum(scales, 1e-300)
    diff = np.max([np.abs(answer - o) for o in others], axis=0)
    return np.maximum(_SAFETY * diff / scales, _FLOOR)


def rechecked(problem, state, est):
    """(residuals, estimates): the residual re-check of ``state``, and ``est`` with none below twice the
    spread those residuals leave in the unknowns (residuals.recheck_spread).

    A quantity the control fixes (estimate exactly 0) stays exact. Where the levels resolve the state the
    spread lies far below the estimates (1e-14 to 4e-12 on the benchmark rows); where the finer level
    accepted the coarser root below the residuals' rounding, it is the only measure (a 1.4e-5-wide
    meniscus on a table punch: 2e-13 from the levels, 4e-7 from the re-check, 5e-7 true).
    """
    residuals, floor = _recheck_floor(problem, state)
    return residuals, _floored(est, floor)


def _recheck_floor(problem, state):
    """(residuals, twice the spread they leave in the unknowns): the re-check's floor under the estimates."""
    residuals = check_residuals(problem, state)
    return residuals, _SAFETY * recheck_spread(problem, state, residuals)


def _floored(est, floor):
    """``est`` with none below ``floor``; a quantity the control fixes (estimate exactly 0) stays exact."""
    return {k: (max(v, floor) if v > 0 else v) for k, v in est.items()}


def _rounding_limited(problem, ev, state, est):
    """``est`` floored by what double precision resolves of ``state``, where that floor is at or above every
    estimate of the levels; else None. The ladder's last resort, at its finest level.

    The floor is twice the larger of the re-check's spread (:func:`rechecked`) and the spread of Newton's
    own stopping floor (``residuals.floor_spread``: _NEWTON_TOL times the conditioning of h(b) and V, on
    ``ev``), which, unlike the residuals Newton happened to stop at, moves smoothly with the state. On a
    very thin meniscus both stand far above the level differences, which wander around the rounding of
    h(b): below tol at one state and just above at its neighbour. The answer is then as resolved as it can
    be, and its estimate says how far (above tol: flagged). Where a level estimate stands above the floor,
    the discretisation has not converged, and the ladder raises; so it does for a tol below the accuracy
    floor _FLOOR, which no state meets (an unreachable request, not a state short of it).
    """
    if problem.numerics.tol < _FLOOR:
        return None
    newton = _NEWTON_TOL * ev.affine(state.a, state.delta).conditioning(state.p0)
    floor = max(_recheck_floor(problem, state)[1], _SAFETY * floor_spread(state, newton))
    return _floored(est, floor) if floor >= max(est.values()) else None


def _estimates(problem, values, scales, step_left=0.0):
    """Relative error estimates per quantity of the last of two levels, measured against the other.

    ``step_left``: the largest Newton step the levels declined (``State.step_left``). A level stopped
    that far from its root can agree with the other level to the last bit (the finer one declines its
    first step) while both miss the root by about that much: its difference sees none of it, so
    twice the step is added (the unknowns' relative error, which the derived quantities inherit).
    """
    newton = _SAFETY * step_left
    est = dict(zip(QUANTITIES, (float(e) + newton for e in level_estimates(values, scales))))
    if problem.control == "alpha":
        est["a"] = 0.0
    if not problem.effects.meniscus:
        est["b"] = est["a"]
        est["p0"] = 0.0
    return est


def _erratic(problem, mesh, a):
    """Whether the levels on ``mesh`` at contact radius a converge erratically: a breakpoint of the
    profile in (0, a) lies inside a ring (beyond the mesh's cap on them; :func:`_mesh`)."""
    knots = problem.profile.breakpoints(0.0, a)
    return bool(knots.size and unresolved(mesh.edges, knots / a).size)


def _climb(problem, start, jacobian=None, mesh=None, polish=True, first_degree=None):
    """The degree ladder from ``start``: (evaluator, state, error estimate, Newton iterations, levels).

    Stops at the first level whose error, measured against the next level,
    meets the tolerance, and answers with it; an explicit degree d is measured
    against d + 2 (solved first, so that the mesh is located at the finer
    level's accuracy). On its own mesh, a ladder whose levels converge
    erratically measures a level by the one before it too. The levels returned
    are those that measured the answer, then the answer (see :class:`Solution`).
    A mesh given by a search is taken as it is: it cannot follow breakpoints,
    which move with a in units of a, and only locates a state solved again.
    Without ``polish`` a tolerance-driven ladder solves each level to within
    _NEWTON_SHARE tol of its root instead of to its rounding floor.
    """
    tol = problem.numerics.tol
    degrees, explicit = _levels(problem, first_degree)
    given = mesh is not None
    xtol = 0.0 if polish or explicit else _NEWTON_SHARE * tol
    values = []
    lefts = []  # each level's State.step_left
    total_it = 0
    prev = est = None
    mesh_given = mesh
    for k, deg in enumerate(degrees):
        if k == 0:
            ev, state, mesh, total_it = _first_level(problem, deg, start, jacobian, mesh, xtol)
        else:
            ev = _evaluator(problem, mesh, deg)
            state = solve_state(problem, ev, a0, d0, p00, max_iter=problem.numerics.max_iter,
                                jacobian=state.jacobian, xtol=xtol)
            total_it += state.iterations
        a0, d0, p00 = state.start()
        values.append(np.array([state.a, state.b, state.p0, state.c, state.q, state.fa]))
        lefts.append(state.step_left)
        if prev is not None:
            # the answer and the levels that measure it
            if explicit:
                (answer_ev, answer), pair = (ev, state), values[-2:]
            else:
                (answer_ev, answer), pair = prev, values[:-3:-1]
                if not given and _erratic(problem, mesh, answer.a):
                    if k < 2:
                        prev = (ev, state)
                        continue
                    pair = (values[-1], values[-3], values[-2])
            with np.errstate(over="ignore", invalid="ignore"):
                est = _estimates(problem, pair, error_scales(answer), max(lefts[-len(pair):]))
            if not all(math.isfinite(e) for e in est.values()):
                raise ConvergenceError("the error estimate is not finite: the state is beyond what double "
                                       "precision resolves", state.history)
            if explicit or max(est.values()) < tol:
                return answer_ev, answer, est, total_it, tuple(pair)
        prev = (ev, state)
    if est is None:
        # an erratic ladder from the last but one degree (a curve's neighbour answered there) has no third level
        # to measure by: climb from the lowest (an UnboundLocalError on est before)
        return _climb(problem, start, jacobian, mesh_given, polish)
    limited = _rounding_limited(problem, answer_ev, answer, est)
    if limited is not None:
        return answer_ev, answer, limited, total_it, tuple(pair)
    remedy = ("the mesh leaves breakpoints of the profile inside rings, so that the levels converge only "
              "algebraically: loosen tol") if not given and _erratic(problem, mesh, state.a) else \
        "loosen tol or give rings"
    raise ConvergenceError(
        f"the error estimate {max(est.values()):.2e} did not reach tol = {tol:g} by degree "
        f"{degrees[-2]}; {remedy}",
        state.history,
        {"a": state.a, "b": state.b, "p0": state.p0},
    )


def _mesh(problem, a, b):
    """The ring mesh graded to the state (a, b) (to its delta binned, :data:`_MESH_BINS`), with edges on
    the profile's breakpoints in the contact.

    It has the scene's ring count if it gives one (more where the breakpoints need them). A piecewise
    profile (a table's spline) converges geometrically in the degree only with every breakpoint in the
    contact on a ring edge; past the mesh's cap on them the levels converge algebraically and erratically.
    """
    return contact_mesh(problem.numerics.rings, _binned(mesh_delta(problem, a, b)),
                        origin_layers=_origin_layers(problem), breakpoints=problem.profile.breakpoints(0.0, a) / a)


def _binned(delta):
    """delta rounded down to a power of 2**(1/_MESH_BINS) (None and 0 as they are)."""
    if delta is None or not 0.0 < delta < math.inf:
        return delta
    return 2.0 ** (math.floor(math.log2(delta) * _MESH_BINS) / _MESH_BINS)


def derivatives_at(sol):
    """d/da of b, p0, c, q and F_a along the curve at fixed liquid at a contact-radius solve, on its own discretisation.

    Implicit differentiation on the converged level (a few affine evaluations,
    not the two solves of a difference quotient); NaN where unresolved.
    """
    return curve_derivatives(sol.problem, _evaluator(sol.problem, sol.mesh, sol.degree), sol.state)


def _evaluator(problem, mesh, degree):
    return Evaluator(problem, RingBasis(mesh, degree, weighted=True))


def _first_level(problem, degree, start, jacobian=None, mesh=None, xtol=0.0):
    """The lowest level: (evaluator, state, mesh, Newton iterations).

    Without a given ``mesh`` the state is first located loosely on the mesh of
    the start, then solved fully on the mesh of the located state: the mesh
    follows the state, not the start, so that a solve is a function of the
    problem alone, and the start's mesh is not solved to the last digit when it
    is to be replaced.
    """
    max_iter = problem.numerics.max_iter
    a0, d0, p00 = start
    if mesh is not None:
        ev = _evaluator(problem, mesh, degree)
        state = solve_state(problem, ev, a0, d0, p00, max_iter=max_iter, jacobian=jacobian, xtol=xtol)
        return ev, state, mesh, state.iterations
    ev = _evaluator(problem, _mesh(problem, a0, a0 * (1 + d0)), degree)
    located = solve_state(problem, ev, a0, d0, p00, tol=_LOCATE, max_iter=max_iter, jacobian=jacobian,
                          xtol=_LOCATE_STEP)
    mesh = _mesh(problem, located.a, located.b)
    if mesh != ev.basis.mesh:
        ev = _evaluator(problem, mesh, degree)
    a1, d1, p01 = located.start()
    state = solve_state(problem, ev, a1, d1, p01 or p00, max_iter=max_iter,
                        jacobian=located.jacobian, xtol=xtol)
    return ev, state, mesh, located.iterations + state.iterations


def solve_at(problem, start, check=True, stability=True, jacobian=None, mesh=None, polish=True,
             first_degree=None):
    """Solve ``problem`` (alpha, gamma or Q control) from ``start`` = (a, delta, p0).

    ``jacobian``, the Newton Jacobian of a nearby solve (``Solution.state.jacobian``),
    starts the first level's iteration in place of finite differences. ``mesh``
    (``Solution.mesh`` of a nearby solve) fixes the ring mesh instead of grading
    it to this state: the solves inside a root search or a difference quotient
    then share one discretisation, and its factorised operators.
    ``polish=False`` lets a tolerance-driven solve stop each level's Newton
    iteration _NEWTON_SHARE tol from its root (its answer then differs from a
    polished one by about that much) instead of at its rounding floor: for a
    solve that is an answer in itself. A search that compares nearby solves
    (a minimiser, a difference quotient) needs them polished, smooth in their
    parameter to rounding. ``first_degree`` starts the ladder there instead of at
    the lowest degree: a curve's point at the degree its neighbour answered at,
    which the lower levels would not have met tol for either.

    Returns a :class:`Solution` whose error estimate meets ``problem.numerics.tol``
    (or, with an explicit degree, the estimate of that discretisation). The residual re-check
    (``check``) can raise it above tol where the levels agree below the rounding of the residuals
    (:func:`rechecked`): the estimate then says how far double precision resolves the state.
    """
    if problem.control == "Q" and not problem.effects.meniscus and problem.value <= 0:
        raise NoEquilibrium(
            f"a dry smooth punch carries no tensile load (Q = {problem.value:g}); the pull-off force is 0",
            pulloff=0.0,
        )
    ev, state, est, iterations, levels = _climb(problem, start, jacobian, mesh, polish, first_degree)
    stable = is_stable(problem, ev, state) if stability else None
    residuals, est = rechecked(problem, state, est) if check else ({}, est)
    return Solution(
        a=state.a,
        b=state.b,
        p0=state.p0,
        c=state.c,
        q=state.q,
        fa=state.fa,
        volume=state.volume,
        stable=stable,
        error_estimate=est,
        residuals=residuals,
        rings=ev.basis.mesh.rings,
        degree=ev.basis.degree,
        iterations=iterations,
        history=state.history,
        state=state,
        problem=problem,
        levels=levels,
    )
