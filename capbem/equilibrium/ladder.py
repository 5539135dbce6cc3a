"""Tolerance-driven BEM solves of one dimensionless problem.

A solve runs the Newton loop of :mod:`capbem.equilibrium.newton` on a sequence of
discretisations of rising polynomial degree on one graded mesh. The pressure
converges geometrically in the degree (the basis carries the edge
singularity, the mesh grading the nearby singularity at r = b), so with three
successive levels x_{k-2}, x_{k-1}, x_k the error of x_k is estimated as
|x_k - x_{k-1}| times the contraction per level (the geometric tail, Aitken),
reported with a safety factor 2. The contraction is one for the discretisation,
shared by a, b, p0, c, q and F_a (see :func:`_tail_estimates`). The sequence
stops when this estimate is below ``tol`` for all of them.

A piecewise profile (a table's spline) converges so only when every one of its
breakpoints in the contact sits on a ring edge, as the graded mesh puts them
(:func:`_mesh`); where that mesh leaves one inside a ring (beyond its cap) the
levels converge algebraically and erratically, and the estimate takes no credit
for contraction (:func:`_geometric`).
"""

from dataclasses import dataclass, field
import math

import numpy as np

from capbem.bem.basis import RingBasis
from capbem.bem.mesh import contact_mesh, unresolved
from capbem.equilibrium.newton import Evaluator, solve_state
from capbem.equilibrium.residuals import check_residuals
from capbem.equilibrium.stability import curve_derivatives, is_stable
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.model import meniscus

__all__ = ["Solution", "QUANTITIES", "DEGREES", "solve_at", "initial_state", "gamma_start", "mesh_delta",
           "derivatives_at", "level_estimates"]

QUANTITIES = ("a", "b", "p0", "c", "q", "fa")
DEGREES = (2, 4, 6, 8, 10, 12, 14, 16, 20, 24, 28, 32)
# the geometric-tail estimate with the shared rate runs up to ~3 times below the true error
# (each quantity of the rows of benchmarks/accuracy_vs_time.py, against the series); reported x2
_SAFETY = 2.0
_BAND = 10.0  # the estimate promises the true error within this factor, over and under
_FLOOR = 2e-13  # Newton stops at relative residuals ~1e-13 (times the conditioning): the accuracy floor
_LOCATE = 1e-7  # residual floor, relative, of the solve that only locates the state for its mesh


@dataclass(frozen=True)
class Solution:
    """One equilibrium, dimensionless (lengths in L, pressures in p*, forces in p* L**2).

    error_estimate holds relative error estimates per quantity; residuals the
    relative residuals re-evaluated on a finer set of points than the solve
    used, keyed contact (1.3), edge (1.4), load (1.7), laplace (1.2) and
    volume (1.6) (:func:`capbem.equilibrium.residuals.check_residuals`). The
    fields p(r), u(r), h(r) are read through the methods below (BEM solutions
    only: a series solution carries no operator in ``state``). ``levels`` holds
    the ladder's values (a, b, p0, c, q, F_a) from which the estimate was taken,
    the last of them this solution's (:func:`level_estimates` turns them into
    the estimate): the tail of three or more levels, coarsest first, or, where
    the lowest level answers, the next level and then the lowest; empty for the
    two levels of an explicit degree below 4 and a solution not from the ladder.
    ``geometric`` is False where the solve's own mesh leaves a breakpoint of the
    profile inside a ring, so that the levels take no credit for contraction.
    """

    a: float
    b: float
    p0: float
    c: float
    q: float
    fa: float
    volume: float
    stable: bool | None
    error_estimate: dict
    residuals: dict
    rings: int
    degree: int
    iterations: int
    history: tuple
    state: object = field(repr=False, compare=False)
    problem: object = field(default=None, repr=False, compare=False)
    levels: tuple = field(default=(), repr=False, compare=False)
    geometric: bool = field(default=True, repr=False, compare=False)

    @property
    def gamma(self):
        return self.a / self.b if self.b > 0 else 0.0

    def values(self):
        return {k: getattr(self, k) for k in QUANTITIES}

    def pressure(self, r):
        """Total contact pressure p1 - p0 at radii r in [0, a] (units of L), in p*."""
        st = self.state
        return st.operator.pressure(st.response, self.p0, r)

    def dry_pressure(self, r):
        """The dry part p1_dry of the contact pressure, at the same a, at radii r in [0, a]."""
        st = self.state
        return st.operator.basis.pressure(st.response.coef_dry, np.asarray(r, dtype=float) / self.a)

    def displacement(self, r):
        """Surface displacement u(r) at any radii r (units of L)."""
        st = self.state
        return st.operator.displacement(st.response, self.p0, r)

    def gap(self, r):
        """The gap h(r) (1.1) at radii r in [a, b]: f(r) - f(a) without the outer deformation."""
        prob = self.problem
        if not prob.effects.outer_deformation:
            return meniscus.gap(prob.profile, self.a, r)
        u_a = float(self.displacement(np.array([self.a]))[0])
        return meniscus.gap(prob.profile, self.a, r, self.displacement(r), u_a)

    def start(self):
        """The Newton start (a, delta, p0) at this solution, for a solve nearby."""
        return meniscus.start(self.a, self.b, self.p0)

    @property
    def mesh(self):
        """The ring mesh of the solve (BEM solutions), to share with nearby solves (:func:`solve_at`)."""
        return self.state.operator.basis.mesh

    def error_scales(self):
        """Magnitudes of a, b, p0, c, q, F_a against which their errors are relative."""
        return _error_scales(self.state)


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


def _levels(problem):
    num = problem.numerics
    if num.degree is not None:
        d = num.degree
        # two coarser companions give the error estimate of an explicit discretisation;
        # below degree 4 a finer companion does, and the solution stays at degree d
        return ((d - 4, d - 2, d) if d >= 4 else (d + 2, d)), True
    return DEGREES, False


def _error_scales(state):
    """Magnitudes against which the errors are relative.

    q and c are sums of a dry part and a capillary part that can cancel
    (q crosses zero along every curve), so their errors are measured against
    the sum of the magnitudes of the two parts.
    """
    r = state.response
    p0 = state.p0
    return np.array([
        abs(state.a),
        abs(state.b),
        abs(state.p0),
        abs(r.c_dry) + abs(p0 * r.c_p),
        abs(r.q_dry) + abs(p0 * r.q_p),
        abs(state.fa),
    ])


def level_estimates(levels, scales, factor=_SAFETY, geometric=True):
    """Relative error estimates of the last of ``levels`` (each an array of quantities), as the ladder gives them.

    From three or more levels the geometric tail (:func:`_tail_estimates`), or,
    where they do not converge geometrically (not ``geometric``), twice the
    larger of their last two differences: no credit for contraction, and none
    for one chance agreement of an erratic sequence. From two, their
    difference times ``factor`` (_SAFETY where the coarser level answers,
    measured against the next).
    """
    scales = np.maximum(scales, 1e-300)
    if len(levels) >= 3 and geometric:
        return _tail_estimates(levels, scales)
    if len(levels) >= 3:
        last = np.maximum(np.abs(levels[-1] - levels[-2]), np.abs(levels[-2] - levels[-3]))
        return np.maximum(_SAFETY * last / scales, _FLOOR)
    return np.maximum(factor * np.abs(levels[-1] - levels[-2]) / scales, _FLOOR)


def _tail_estimates(values, scales):
    """Geometric-tail error estimates of the newest of three levels, relative, one per quantity.

    Every quantity is a functional of one discretised pressure, so the levels
    contract at one rate: the median over the quantities of their own ratios
    |x_k - x_{k-1}| / |x_{k-1} - x_{k-2}|. A single quantity's ratio is a poor
    measure of it: a pre-asymptotic lowest level makes it too large, and an error
    that changes sign between levels makes its middle level agree with the newest
    by chance, and the ratio far too small (an under-estimate, a wrong answer).
    A quantity whose own ratio lies more than the factor the estimate promises
    (_BAND) below the shared rate does not follow the tail: it takes no credit for
    contraction, and its estimate is its last difference.
    """
    x2, x1, x0 = values[-3:]
    scales = np.maximum(scales, 1e-300)
    d1 = np.abs(x0 - x1) / scales
    d2 = np.abs(x1 - x2) / scales
    with np.errstate(divide="ignore", invalid="ignore"):
        own = np.minimum(d1 / d2, 1.0)
    resolved = (d1 > _FLOOR) & (d2 > 0)
    rate = float(np.median(own[resolved])) if resolved.any() else None
    est = np.empty(len(d1))
    for i, (last, own_i) in enumerate(zip(d1, own)):
        if d2[i] <= _FLOOR:
            est[i] = max(last, _FLOOR)
            continue
        r = own_i if rate is None else rate
        est[i] = max(_SAFETY * last * (1.0 if own_i < r / _BAND else r), _FLOOR)
    return est


def _estimates(problem, values, scales, factor=1.0, geometric=True):
    """Relative error estimates per quantity from the last two or three levels (:func:`level_estimates`).

    From two, the difference of the last value from the other, times ``factor``.
    """
    est = dict(zip(QUANTITIES, (float(e) for e in level_estimates(values, scales, factor, geometric))))
    if problem.control == "alpha":
        est["a"] = 0.0
    if not problem.effects.meniscus:
        est["b"] = est["a"]
        est["p0"] = 0.0
    return est


def _geometric(problem, mesh, a, given):
    """Whether the levels on ``mesh`` at contact radius a converge geometrically (take credit for contraction).

    Not where a breakpoint of the profile in (0, a) lies inside a ring
    (:func:`capbem.bem.mesh.unresolved`) of a mesh built for this state. A mesh
    ``given`` by a search is taken as it is: it cannot follow the breakpoints,
    which move with a in units of a, and it only locates a state that is then
    solved again on its own mesh.
    """
    knots = problem.profile.breakpoints(0.0, a)
    return given or not knots.size or not unresolved(mesh.edges, knots / a).size


def _climb(problem, start, jacobian=None, mesh=None):
    """The degree ladder from ``start``: (evaluator, state, error estimate, Newton iterations, levels).

    Stops at the first level whose estimate meets the tolerance, or at the
    last level of an explicit degree. A tolerance that the lowest level already
    meets, measured against the next one (twice their difference), is answered
    by the lowest level: its error is measured directly, where a tail estimate
    of the finer level would exceed its true error many times over. The levels
    returned are those of the tail estimate (see :class:`Solution`), else empty.
    """
    tol = problem.numerics.tol
    degrees, explicit = _levels(problem)
    given = mesh is not None
    values = []
    total_it = 0
    coarse = None
    for k, deg in enumerate(degrees):
        if k == 0:
            ev, state, mesh, total_it = _first_level(problem, deg, start, jacobian, mesh)
        else:
            ev = _evaluator(problem, mesh, deg)
            state = solve_state(problem, ev, a0, d0, p00, max_iter=problem.numerics.max_iter,
                                jacobian=state.jacobian)
            total_it += state.iterations
        a0, d0, p00 = meniscus.start(state.a, state.b, state.p0)
        values.append(np.array([state.a, state.b, state.p0, state.c, state.q, state.fa]))
        if len(values) < 2:
            coarse = (ev, state)
            continue
        if len(values) == 2 and not explicit:
            with np.errstate(over="ignore", invalid="ignore"):
                est = _estimates(problem, values[::-1], _error_scales(coarse[1]), _SAFETY)
            if all(math.isfinite(e) for e in est.values()) and max(est.values()) < tol:
                return coarse[0], coarse[1], est, total_it, (values[1], values[0])
        geometric = _geometric(problem, mesh, state.a, given)
        with np.errstate(over="ignore", invalid="ignore"):
            est = _estimates(problem, values, _error_scales(state), geometric=geometric)
        if not all(math.isfinite(e) for e in est.values()):
            raise ConvergenceError("the error estimate is not finite: the state is beyond what double "
                                   "precision resolves", state.history)
        if (explicit and k == len(degrees) - 1) or (not explicit and len(values) >= 3 and max(est.values()) < tol):
            return ev, state, est, total_it, tuple(values) if len(values) >= 3 else ()
    remedy = "loosen tol or give rings" if geometric else "the mesh leaves breakpoints of the profile inside " \
        "rings, so that the levels converge only algebraically: loosen tol"
    raise ConvergenceError(
        f"the error estimate {max(est.values()):.2e} did not reach tol = {tol:g} by degree "
        f"{degrees[-1]}; {remedy}",
        state.history,
        {"a": state.a, "b": state.b, "p0": state.p0},
    )


def _mesh(problem, a, b):
    """The ring mesh graded to the state (a, b), with edges on the profile's breakpoints in the contact.

    It has the scene's ring count if it gives one (more where the breakpoints need them).
    """
    return contact_mesh(problem.numerics.rings, mesh_delta(problem, a, b), origin_layers=_origin_layers(problem),
                        breakpoints=problem.profile.breakpoints(0.0, a) / a)


def derivatives_at(sol):
    """d/da of b, p0, c, q and F_a along the curve at fixed liquid at a contact-radius solve, on its own discretisation.

    Implicit differentiation on the converged level (a few affine evaluations,
    not the two solves of a difference quotient); NaN where unresolved.
    """
    return curve_derivatives(sol.problem, _evaluator(sol.problem, sol.mesh, sol.degree), sol.state)


def _evaluator(problem, mesh, degree):
    return Evaluator(problem, RingBasis(mesh, degree, weighted=True))


def _first_level(problem, degree, start, jacobian=None, mesh=None):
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
        state = solve_state(problem, ev, a0, d0, p00, max_iter=max_iter, jacobian=jacobian)
        return ev, state, mesh, state.iterations
    ev = _evaluator(problem, _mesh(problem, a0, a0 * (1 + d0)), degree)
    located = solve_state(problem, ev, a0, d0, p00, tol=_LOCATE, max_iter=max_iter, jacobian=jacobian)
    mesh = _mesh(problem, located.a, located.b)
    if mesh != ev.basis.mesh:
        ev = _evaluator(problem, mesh, degree)
    state = solve_state(problem, ev, *meniscus.start(located.a, located.b, located.p0 or p00), max_iter=max_iter,
                        jacobian=located.jacobian)
    return ev, state, mesh, located.iterations + state.iterations


def solve_at(problem, start, check=True, stability=True, jacobian=None, mesh=None):
    """Solve ``problem`` (alpha, gamma or Q control) from ``start`` = (a, delta, p0).

    ``jacobian``, the Newton Jacobian of a nearby solve (``Solution.state.jacobian``),
    starts the first level's iteration in place of finite differences. ``mesh``
    (``Solution.mesh`` of a nearby solve) fixes the ring mesh instead of grading
    it to this state: the solves inside a root search or a difference quotient
    then share one discretisation, and its factorised operators.

    Returns a :class:`Solution` whose error estimate meets ``problem.numerics.tol``
    (or, with an explicit degree, the estimate of that discretisation).
    """
    if problem.control == "Q" and not problem.effects.meniscus and problem.value <= 0:
        raise NoEquilibrium(
            f"a dry smooth punch carries no tensile load (Q = {problem.value:g}); the pull-off force is 0",
            pulloff=0.0,
        )
    ev, state, est, iterations, levels = _climb(problem, start, jacobian, mesh)
    stable = is_stable(problem, ev, state) if stability else None
    residuals = check_residuals(problem, state) if check else {}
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
        geometric=_geometric(problem, ev.basis.mesh, state.a, mesh is not None),
    )
