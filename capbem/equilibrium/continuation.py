"""The load curve q(a) at fixed liquid: tracing, its pull-off, and the bracketing curve of a load control.

The curve is parametrised by the contact radius a, which increases
monotonically along it, so the turning point of q (the pull-off force, where
dq/da = 0) is passed without any special treatment. Each point is a
tolerance-driven solve warm-started from its neighbour. The roots at a load
on such a curve are :mod:`capbem.equilibrium.loadroots`'.
"""

import dataclasses
from dataclasses import dataclass
import math

import numpy as np

from capbem.calculus.extremum import FIT_STEP, fitted_extremum
from capbem.calculus.roots import minimise
from capbem.errors import CapbemError, ConvergenceError, NoEquilibrium, PushingMeniscus
from capbem.equilibrium.ladder import QUANTITIES, initial_state, level_estimates, solve_at
from capbem.equilibrium.pushing import deformed_onset
from capbem.equilibrium.rootsolve import located_estimates
from capbem.model.meniscus import pushing_onset, start as meniscus_start

__all__ = ["Trace", "trace", "solve_at_radius", "find_pulloff", "bracketing_curve", "refine_pulloff",
           "default_range", "located_extremum", "unturned"]

_STRIDE = 2  # a load control's bracketing curve traces every other point of its grid first
# How far toward a bounded profile's end (a sphere's R, a table's last r) a curve is extended: the last
# stretch is traced too (an extension by 4x that would pass the end stopped short of it, leaving a sphere's
# curve at R/4 to R/2), and a meniscus that reaches the end there ends the curve as no equilibrium
_REACH = 0.95
# A pull-off at vanishing contact is the a -> 0 limit: a is divided by this until q settles (at most _SHRINKS times)
_SHRINK, _SHRINKS = 4.0, 12


@dataclass(frozen=True)
class Trace:
    """A traced load curve, ascending in a.

    complete is False when the trace stopped early; ``message`` says why and
    ``solutions`` holds the part traced.
    """

    solutions: tuple
    pulloff: object
    complete: bool = True
    message: str = ""
    pulloff_at_vanishing_contact: bool = False
    error: object = None
    pulloff_refined: bool = True
    # whether a refined pull-off's radius is located (located_extremum) or only its load is refined
    pulloff_located: bool = True


def solve_at_radius(problem, a, start=None, stability=False, jacobian=None, mesh=None, polish=True,
                    first_degree=None):
    """The equilibrium of ``problem``'s liquid at contact radius a, from ``start`` = (a', delta, p0) if given.

    ``jacobian`` and ``mesh``: those of a nearby solve, to start from and to share; ``polish`` and
    ``first_degree`` as in :func:`solve_at`.
    """
    prob = problem.replace(control="alpha", value=a, stiffness=None)
    if start is None or (prob.effects.meniscus and a * (1.0 + start[1]) >= prob.profile.r_max):
        # a start whose meniscus lies at or past the profile's end (a seed's b/a - 1 carried to a larger radius,
        # a secant in log delta that overshoots) says nothing of the state: Newton's first evaluation refused it
        # as no equilibrium, and traces stopped where a fresh solve answers. The simplified approach's start at
        # a knows the end (it raises NoEquilibrium where no rigid meniscus fits within it)
        start = initial_state(prob, a)
    else:
        start = (a, start[1], start[2])
    return solve_at(prob, start, check=False, stability=stability, jacobian=jacobian, mesh=mesh, polish=polish,
                    first_degree=first_degree)


def predicted_start(sols, a):
    """The start (a, delta, p0) at contact radius a from the solutions before it on a curve.

    Linear in log a through the last two (log delta and log p0): the secant
    predictor of a continuation, which starts Newton much nearer than the last
    solution alone; from one solution, its own start.
    """
    if len(sols) < 2 or not sols[-1].problem.effects.meniscus:
        return _kept_start(sols[-1], a) if sols else None
    s0, s1 = sols[-2], sols[-1]
    x0, x1 = s0.start(), s1.start()
    if not (s0.a > 0 and s1.a > s0.a and min(x0[1:] + x1[1:]) > 0):
        return x1
    t = math.log(a / s1.a) / math.log(s1.a / s0.a)
    delta, p0 = (math.exp(math.log(v1) + t * (math.log(v1) - math.log(v0))) for v0, v1 in zip(x0[1:], x1[1:]))
    return a, delta, p0


def _kept_start(sol, a):
    """The start at a from one solution: its own (a, b/a - 1, p0), unless b/a - 1 at the new a would put b
    past the profile's end; then its b and p0 (a linear grid's first step from a small contact, x2.3, put b
    past a small sphere's end, and the trace stopped there as no equilibrium)."""
    start = sol.start()
    if sol.problem.effects.meniscus and a * (1.0 + start[1]) >= sol.problem.profile.r_max and sol.b > a:
        return meniscus_start(a, sol.b, sol.p0)
    return start


def default_range(problem):
    """A contact-radius range from a vanishing contact to well past pull-off.

    The scale is the meniscus radius b0 of the simplified approach at a tiny
    contact; the range spans 1e-3 b0 to 5 b0 and is extended by ``trace``
    where a load control needs more.
    """
    tiny = 1e-9
    prob = problem.replace(control="alpha", value=tiny)
    b0 = initial_state(prob, tiny)
    b0 = tiny * (1 + b0[1])
    # the curve cannot leave the profile: stop where the meniscus would reach its edge
    return 1e-3 * b0, min(5.0 * b0, 0.5 * problem.profile.r_max)


def trace(problem, lo=None, hi=None, points=60, stability=True, grid=None, refine=True, stride=1):
    """Trace q(a) on a geometric grid of ``points`` contact radii in [lo, hi].

    ``grid`` gives the contact radii explicitly instead. Without an upper
    bound (hi and grid both None) the range is extended until the load rises
    past its minimum, so that the pull-off found is a true turning point.
    Returns a :class:`Trace`; a failed point ends the trace with
    ``complete = False`` and the part traced (its ``error`` a PushingMeniscus
    where the meniscus of a rigid gap begins to push before it: :func:`_pushing`). ``refine=False`` leaves the
    pull-off at the lowest traced point (``pulloff_refined`` False), for a
    caller that refines it only when it needs it. ``stride`` traces only
    every stride-th point of the grid and of its extensions (and their last).
    """
    auto = grid is None and hi is None
    lo_default = grid is None and lo is None  # a range of the caller's own says where the pull-off is sought
    if grid is not None:
        lo, hi = float(np.min(grid)), float(np.max(grid))
    elif lo is None or hi is None:
        dlo, dhi = default_range(problem)
        lo = dlo if lo is None else lo
        hi = dhi if hi is None else hi
    if not (0 < lo < hi):
        raise ValueError(f"contact-radius range must satisfy 0 < lo < hi, got [{lo}, {hi}]")
    alphas = _strided(list(np.geomspace(lo, hi, points) if grid is None else np.sort(np.asarray(grid, dtype=float))),
                      stride)
    sols = []
    prev = None
    extensions = 0
    i = 0
    while i < len(alphas):
        a = alphas[i]
        i += 1
        try:
            # a point of the curve is an answer; the searches on it (the pull-off) solve theirs polished.
            # Its ladder starts at the degree its neighbour answered at
            sol = solve_at_radius(problem, float(a), predicted_start(sols, float(a)), stability=stability,
                                  jacobian=prev and prev.state.jacobian, polish=False,
                                  first_degree=prev and prev.degree)
        except CapbemError as exc:
            return _broken(problem, sols, a, exc, lo_default and refine)
        sols.append(sol)
        prev = sol
        if i == len(alphas) and auto and len(sols) > 1 and sols[-1].q <= min(s.q for s in sols[:-1]) \
                and extensions < 8 and a < _REACH * problem.profile.r_max:
            # the load still falls at the end of the range: go on to the turning point
            top = min(4.0 * a, _REACH * problem.profile.r_max)
            alphas += _strided(list(np.geomspace(a, top, max(6, points // 4) + 1)), stride)[1:]
            extensions += 1
    pull, vanishing = _pulloff_from(problem, sols, refine)
    if vanishing and lo_default and refine:
        pull = _vanishing_limit(problem, pull)
    return Trace(tuple(sols), pull, True, "", vanishing, pulloff_refined=refine)


def _vanishing_limit(problem, sol):
    """The pull-off at vanishing contact, the a -> 0 limit of q: solves at a / 4, a / 16, ... until q settles.

    The smallest traced radius (1e-3 b0) still carries the contact's own load, which falls as a**(2n+1)
    (Hertz: (4/3) E* a**3 / R): 0.6 % of the pull-off of a stiff 1 um tip in a 1 um meniscus, far above tol.
    The last change of q, twice, is added to its estimate; a solve that fails, or a load that rises again,
    ends the walk at the lowest load found.
    """
    iq, stable = QUANTITIES.index("q"), sol.stable
    tol, change = problem.numerics.tol, math.inf
    for _ in range(_SHRINKS):
        try:
            nxt = solve_at_radius(problem, sol.a / _SHRINK, meniscus_start(sol.a / _SHRINK, sol.b, sol.p0))
        except CapbemError:
            break
        if nxt.q > sol.q:  # settled where the rise lies within the two solves' own errors
            if nxt.q - sol.q <= (nxt.error_estimate["q"] + sol.error_estimate["q"]) * sol.error_scales()[iq]:
                change = nxt.q - sol.q
            break
        change, sol = sol.q - nxt.q, nxt
        if 2.0 * change <= tol * sol.error_scales()[iq]:  # the estimate below takes twice the change
            break
    est = dict(sol.error_estimate)
    est["q"] = max(est["q"], 2.0 * change / sol.error_scales()[iq]) if math.isfinite(change) else est["q"]
    return dataclasses.replace(sol, stable=stable, error_estimate=est)


def _strided(alphas, stride):
    """Every stride-th of the contact radii, from the first, and the last."""
    return alphas[::stride] + alphas[-1:] if (len(alphas) - 1) % stride else alphas[::stride]


def _broken(problem, sols, a, exc, limit=False):
    """The part of a trace done before a point failed, with its best pull-off estimate: at vanishing contact
    said so (and with ``limit``, the a -> 0 limit, :func:`_vanishing_limit`), as on a complete trace."""
    exc = _pushing(problem, sols, a, exc) or exc
    message = f"trace stopped at a = {a:.6g}: {exc}"
    pull, vanishing = None, False
    if sols:
        try:
            pull, vanishing = _pulloff_from(problem, sols)
        except CapbemError as inner:
            message += f"; refining its pull-off failed too: {inner}"
    if vanishing and limit:
        pull = _vanishing_limit(problem, pull)
    return Trace(tuple(sols), pull, False, message, vanishing, error=exc)


def _pushing(problem, sols, a, exc):
    """The PushingMeniscus of a curve whose point at a failed because its meniscus pushes there; else None.

    Newton met p0 -> 0, where log p0 has no root, and blamed a turning point. The onset is the state at
    p0 = 0 between the last point and a: on a rigid gap :func:`capbem.model.meniscus.pushing_onset`, on a
    deformed one :func:`capbem.equilibrium.pushing.deformed_onset` (the rigid gap's sign does not decide it: there b moves with p0).
    """
    eff = problem.effects
    if isinstance(exc, NoEquilibrium) or not sols or not eff.meniscus or not eff.azimuthal_curvature \
            or problem.V is None:
        return None
    try:
        onset = deformed_onset(problem, sols[-1], a) if eff.outer_deformation else \
            pushing_onset(problem, sols[-1].a, a)
    except CapbemError:
        return None
    if onset is None:
        return None
    try:  # at p0 = 0 the load is the dry one
        load = solve_at_radius(problem.replace(effects=dataclasses.replace(eff, meniscus=False)), onset).q
    except CapbemError:
        load = None
    at = "" if load is None else f" (Q = {load:.6g}, the dry load at p0 = 0)"
    gap = "on the gap of the dry contact's deformed surface" if eff.outer_deformation else "on the rigid gap"
    err = PushingMeniscus(
        f"the liquid pushes instead of pulling from a = {onset:.6g}{at} on, where the curve ends: the meniscus "
        f"of V = {problem.V:.6g} {gap} reaches h(b) = 2 b cos(theta) there (cos(theta) = "
        f"{problem.cos_theta:.6g}), its Laplace pressure p0 falls to 0, and the model needs p0 > 0 (the last "
        f"point traced, a = {sols[-1].a:.6g}, has p0 = {sols[-1].p0:.6g}, Q = {sols[-1].q:.6g}); a larger "
        "cos(theta), a smaller volume or azimuthal_curvature = false reach further", onset, load)
    err.__cause__ = exc
    return err


def _pulloff_from(problem, sols, refine=True, locate=True):
    """Refine the minimum of q over the traced points; (Solution, at_vanishing_contact).

    ``locate=False`` refines the load alone, for a search that needs only the pull-off force (the roots
    at a load): Brent's minimiser, whose radius is ~sqrt(eps) from the minimum, where q is flat to
    rounding; that radius is not located, and the estimates of a and of what moves with it are
    infinite.
    """
    if not sols:
        return None, False
    q = np.array([s.q for s in sols])
    i = int(np.argmin(q))
    if i == 0:
        return sols[0], True
    if i == len(sols) - 1 or not refine:
        return sols[i], False
    lo, hi = sols[i - 1].a, sols[i + 1].a
    seed = sols[i].start()
    near = dict(jacobian=sols[i].state.jacobian, mesh=sols[i].mesh)  # the search shares one discretisation

    last = []

    def load(log_a):
        last[:] = [solve_at_radius(problem, math.exp(log_a), seed, **near)]
        return last[0].q

    if not locate:
        best, _ = minimise(load, math.log(lo), math.log(hi), xatol=1e-7)
        sol = solve_at_radius(problem, math.exp(best), seed)
        unresolved = {k: (v if k == "q" else math.inf) for k, v in sol.error_estimate.items()}
        return dataclasses.replace(sol, stable=None, error_estimate=unresolved), False
    # the minimiser only brackets the minimum for the fit, whose stencil spans +-4 FIT_STEP
    best, _ = minimise(load, math.log(lo), math.log(hi), xatol=FIT_STEP)
    degree = last[0].degree
    q_index = QUANTITIES.index("q")
    sol = located_extremum(problem, lambda v: v[q_index], best, True, seed, near, degree)
    return dataclasses.replace(sol, stable=None), False


def located_extremum(problem, control, x0, in_log, seed, near, degree):
    """The extremum of ``control`` along the curve near x = x0, located on one discretisation: a Solution.

    ``control(values)`` maps the quantities (a, b, p0, c, q, F_a) to the function whose extremum is
    sought (q at the pull-off, the control Z at a fold); x is log a (``in_log``) or a. On the mesh of
    ``near`` at the explicit ``degree`` every solve gives that level and the finer one that measures
    it, and :func:`capbem.calculus.extremum.fitted_extremum` locates the extremum of each. The answer
    is the degree's state at its own extremum; its estimate is the ladder's measure of one level by
    the next (``ladder.level_estimates``) taken between the two levels' extremum states, signed as
    the discretisation moves them, with the fit's floor carried into every quantity that moves with a
    (``rootsolve.located_estimates``).
    """
    fixed = problem.replace(numerics=dataclasses.replace(problem.numerics, degree=degree))
    radius = math.exp if in_log else float

    def solve(x):
        return solve_at_radius(fixed, radius(x), seed, **near)

    def controls(x):
        sol = solve(x)
        return control(sol.levels[-1]), control(sol.levels[0])

    x, x_fine, floor = fitted_extremum(controls, x0, FIT_STEP if in_log else FIT_STEP * abs(x0))
    sol = solve(x)
    finer = np.asarray(solve(x_fine).levels[0], dtype=float)  # the finer level at its own extremum
    answer = np.asarray(sol.levels[-1], dtype=float)
    est = dict(zip(QUANTITIES, map(float, level_estimates((finer, answer), sol.error_scales()))))
    est = located_estimates(sol, est, floor if in_log else floor / x)
    # judged by the caller's tol (Solution.tol), not the explicit degree it was located at
    return dataclasses.replace(sol, error_estimate=est, levels=(tuple(finer), tuple(answer)), problem=problem)


def unturned(problem, curve):
    """Why the minimum of a complete ``curve`` at its last radius is no pull-off: its load still falls there,
    and where that radius is the end of what a bounded profile allows (_REACH of r_max), that bound."""
    a, rmax = curve.solutions[-1].a, problem.profile.r_max
    text = "the load still falls at the end of the traced range"
    if a >= 0.5 * _REACH * rmax:
        text += (f" (a = {a / rmax:.3g} of the profile's end r_max, as far as a curve is traced): the pull-off lies "
                 "beyond what the profile allows; a profile that extends further (a larger sphere, a table with "
                 "rows beyond it) or a stiffer solid")
    return text


def find_pulloff(problem, lo=None, hi=None, points=40):
    """The pull-off force: the minimum load along the curve, with its state."""
    curve = trace(problem, lo, hi, points, stability=False)
    if curve.pulloff is None:
        raise ConvergenceError(curve.message or "the load curve could not be traced")
    return curve


def bracketing_curve(problem, points=24, retrace=True):
    """The curve that brackets the equilibria at loads up to ``problem.value``.

    Traced at a looser tolerance (max(tol, 1e-4)): it only brackets the roots;
    they, and the pull-off when a load comes near it, are refined at the full
    tolerance by :func:`equilibria_at_load` (a root just beyond a piece, where
    the load lies within a traced load's error, is accepted: :func:`_load_margin`).
    Extended to the right until the load exceeds ``problem.value``. Only every other point of the grid is
    traced: a piece between two points holds at most one root unless it holds
    the minimum, and the pieces beside the lowest point are what
    :func:`equilibria_at_load` refines. A curve that breaks off is traced again
    on the full grid, whose shorter steps may pass where the longer failed
    (``retrace=False``: returned as it broke off).

    The curve traced to a larger load begins with the points of the one traced
    to a smaller load (its segments do not depend on the load), so one curve can
    serve the loads below its own.
    """
    num = problem.numerics
    coarse = problem.replace(numerics=dataclasses.replace(num, tol=max(num.tol, 1e-4)))
    curve = _bracketing(coarse, problem.value, points, _STRIDE)
    if not curve.complete and retrace:
        curve = _bracketing(coarse, problem.value, points, 1)
    return curve


def _bracketing(coarse, Q, points, stride):
    """The bracketing curve of :func:`bracketing_curve` on every stride-th point of its grid."""
    lo = default_range(coarse)[0]
    curve = _toward_vanishing(coarse, trace(coarse, lo, None, points, stability=False, refine=False,
                                            stride=stride), Q, stride)
    hi = curve.solutions[-1].a if curve.solutions else lo
    while (curve.complete and curve.solutions and curve.solutions[-1].q < Q and hi < 1e8 * lo
           and hi < _REACH * coarse.profile.r_max):
        lo2, hi = hi, min(hi * 4.0, _REACH * coarse.profile.r_max)
        more = trace(coarse, lo2, hi, max(8, points // 4), stability=False, refine=False, stride=stride)
        curve = Trace(curve.solutions + more.solutions[1:], curve.pulloff, more.complete, more.message,
                      curve.pulloff_at_vanishing_contact, more.error, curve.pulloff_refined)
    return curve


def _toward_vanishing(coarse, curve, Q, stride):
    """``curve`` extended below its first radius while its load still falls toward a -> 0 and lies above Q.

    Its first radius, 1e-3 b0, is not small where b0 is large (at 99.9999 % RH on a 20 nm tip b0 = 162 L:
    the contact there carries +4.4e-8 N), and a load between q there and the a -> 0 limit was 'beyond
    pull-off'. Each extension spans a factor 64 below, where the contact's load is 64**3 times smaller.
    """
    for _ in range(_SHRINKS // 3):
        sols = curve.solutions
        if not (curve.complete and curve.pulloff_at_vanishing_contact and len(sols) > 1 and Q < sols[0].q):
            break
        less = trace(coarse, sols[0].a / _SHRINK ** 3, sols[0].a, 8, stability=False, refine=False, stride=stride)
        if not less.complete:
            break
        sols = less.solutions[:-1] + sols
        pull, vanishing = _pulloff_from(coarse, sols, refine=False)
        curve = dataclasses.replace(curve, solutions=sols, pulloff=pull, pulloff_at_vanishing_contact=vanishing)
    return curve


def refine_pulloff(problem, curve, locate=True):
    """The curve with its pull-off re-located at the tolerance of ``problem`` (if it was coarser).

    ``locate=False``: its load refined alone (:func:`_pulloff_from`), for the roots at a load, which
    need no more; a curve whose pull-off is reported needs it located.
    """
    pull = curve.pulloff
    # refined at this tolerance already: its location's floor (located_extremum) may keep the estimate of
    # a above a tight tol, which another refinement would not change
    refined_here = (pull is not None and pull.problem is not None
                    and pull.problem.numerics.tol <= problem.numerics.tol)
    if pull is None or curve.pulloff_at_vanishing_contact or (
            curve.pulloff_refined and (curve.pulloff_located or not locate)
            and (refined_here or max(pull.error_estimate.values(), default=0.0) <= problem.numerics.tol)):
        return curve
    sols = list(curve.solutions)
    i = min(range(len(sols)), key=lambda k: abs(sols[k].a - pull.a))
    return dataclasses.replace(curve, pulloff=_pulloff_from(problem, sols[max(i - 1, 0):i + 2], locate=locate)[0],
                               pulloff_refined=True, pulloff_located=locate)
