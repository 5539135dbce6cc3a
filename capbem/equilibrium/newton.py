"""Capillary equilibrium on one discretisation: the Newton loop on (a, b, p0).

The unknowns are the contact radius a, the meniscus radius b = a (1 + delta)
and the Laplace pressure p0; the penetration c and the pressure p(r) follow
from the linear contact step (:mod:`capbem.bem.operator`). The equations are

* Laplace (1.2):  p0 h(b) = 2 K cos(theta)   [+ K/b with the azimuthal term]
* volume  (1.6):  2 pi int_a^b r h(r) dr = V
* load    (1.7):  2 pi int_0^b r p(r) dr = Q

with the gap h(r) = f(r) - f(a) + u(r) - u(a) (1.1). The control fixes some
of (a, delta or gamma, p0, V, Q); Newton runs on the rest, in logarithms so
that a, b - a and p0 stay positive. At fixed (a, b) every quantity is affine
in p0, which gives the p0 column of the Jacobian exactly; the a and b columns
are forward differences. The step is damped by backtracking on the residual.
"""

from dataclasses import dataclass, field
import math
from typing import NamedTuple

import numpy as np

from capbem.bem.operator import contact_operator
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.model.meniscus import gap, laplace_ratio, rigid_volume
from capbem.equilibrium.steps import all_finite, broyden, finite, jacobian_by_differences, line_search, newton_step, norm

__all__ = ["Affine", "State", "Evaluator", "solve_state"]

_RECENT = 4  # affine evaluations an Evaluator keeps


class Affine(NamedTuple):
    """Gap at b, meniscus volume and load at fixed (a, delta): X = X0 + p0 X1.

    A named tuple (immutable, and cheaper to build than a frozen dataclass: one per evaluation)."""

    h0: float
    h1: float
    v0: float
    v1: float
    response: object
    h_mag: tuple = (0.0, 0.0)
    v_mag: tuple = (0.0, 0.0)

    def conditioning(self, p0):
        """Sum of the magnitudes of the terms of h(b) and of V over their values.

        Rounding in the residuals of (1.2) and (1.6) is eps times these.
        """
        h = abs(self.h0 + p0 * self.h1)
        v = abs(self.v0 + p0 * self.v1)
        kh = (self.h_mag[0] + p0 * self.h_mag[1]) / h if h > 0 else 1.0
        kv = (self.v_mag[0] + p0 * self.v_mag[1]) / v if v > 0 else 1.0
        return max(1.0, kh, kv)


@dataclass(frozen=True)
class State:
    """A converged equilibrium on one discretisation (dimensionless)."""

    a: float
    b: float
    p0: float
    c: float
    q: float
    q_dry: float
    volume: float
    h_b: float
    iterations: int
    history: tuple
    response: object = field(repr=False)
    operator: object = field(repr=False, compare=False)
    jacobian: object = field(default=None, repr=False, compare=False)
    delta: float = math.nan  # b/a - 1 as Newton converged it (b = a (1 + delta) rounds it)
    # the largest log-component of the Newton step declined at the stop (solve_state's xtol): the relative
    # distance of a, delta and p0 from the root, to first order; 0 where Newton ran to its rounding floor
    step_left: float = 0.0

    def start(self):
        """The Newton start (a, delta, p0) at this state: its own delta, so that a solve continued on the same
        evaluator finds the state's evaluation kept, which one recomputed from b can miss in the last bit."""
        return self.a, self.delta if math.isfinite(self.delta) else self.b / self.a - 1.0, self.p0

    @property
    def gamma(self):
        return self.a / self.b if self.b > 0 else 0.0

    @property
    def fa(self):
        """Adhesion force (3.1): dry load at the same a minus the load."""
        return self.q_dry - self.q


class Evaluator:
    """Residuals of (1.2), (1.6), (1.7) on one ring basis, with its factorised operator."""

    def __init__(self, problem, basis):
        self.problem = problem
        self.basis = basis
        self.op = contact_operator(basis)
        self._recent = {}
        self._f_a = (None, None)

    def affine(self, a, delta):
        """Gap at b and meniscus volume at (a, b = a (1 + delta)), affine in p0.

        The last few are kept: a solve continued from its own result, and the
        stability slope at the converged state, ask for the same (a, delta) again.
        """
        key = (a, delta)
        aff = self._recent.get(key)
        if aff is None:
            aff = self._affine(a, delta)
            if len(self._recent) >= _RECENT:
                del self._recent[next(iter(self._recent))]
            self._recent[key] = aff
        return aff

    def _profile_at(self, a):
        """f(a), kept for the last a: a solve at fixed contact radius asks for it at every step."""
        if self._f_a[0] != a:
            self._f_a = (a, float(self.problem.profile(a)))
        return self._f_a[1]

    def _affine(self, a, delta):
        prob = self.problem
        prof = prob.profile
        if a >= prof.r_max:
            raise NoEquilibrium(f"the contact radius {a:.6g} reaches the edge of the punch profile "
                                f"(r_max = {prof.r_max:.6g})")
        if not prob.effects.meniscus:
            return Affine(0.0, 0.0, 0.0, 0.0, self.op.solve(prof, a))
        gamma = 1.0 / (1.0 + delta)
        beta = 1.0 + delta
        b = a * beta
        if b >= prof.r_max:
            raise NoEquilibrium(
                f"the meniscus (b = {b:.6g}) reaches the edge of the punch profile (r_max = {prof.r_max:.6g})"
            )
        if not prob.effects.outer_deformation:
            f_a = self._profile_at(a)
            df = float(gap(prof, a, b, f_a=f_a))
            vf = rigid_volume(prob, a, b, f_a=f_a)
            # the rigid gap f(b) - f(a) and volume 2 pi int r (f - f(a)) dr are differences of terms of size
            # f(a): a narrow meniscus on a high contact (b/a - 1 = 4e-8 at f(a) = 3.6) rounds them at eps f(a)/h
            mags = ((abs(df) + 2.0 * abs(f_a), 0.0), (abs(vf) + 2.0 * math.pi * abs(f_a) * (b * b - a * a), 0.0))
            return Affine(df, 0.0, vf, 0.0, self.op.solve(prof, a, gamma), *mags)
        # the response, the b-row terms and the rigid gap and volume in one compiled call
        resp, t = self.op.meniscus_solve(prof, a, beta)
        f_a, df, vf = t.f_a, t.rigid_gap, t.rigid_volume
        # u(b) - u(a), each part affine in p0
        row_dry, row_p = t.row_dry, t.row_p
        du_dry = a * row_dry
        du_p = a * (row_p - t.edge_p)
        # int_a^b r (u - u(a)) dr by reciprocity; u(a) = c - f(a) from the edge collocation
        rec_dry, rec_p, S = t.rec_dry, t.rec_p, t.self_work
        ua_dry = resp.c_dry - f_a
        ua_p = resp.c_p
        ring = 0.5 * (b * b - a * a)
        iu_dry = a ** 3 * rec_dry - ua_dry * ring
        iu_p = a ** 3 * (rec_p - S) - ua_p * ring
        # magnitudes of the terms, for the rounding floor of the residuals
        h_mag = (abs(df) + a * abs(row_dry) + abs(ua_dry), abs(du_p) + abs(ua_p))
        t_dry = a ** 3 * abs(rec_dry) + abs(ua_dry * ring)
        t_p = a ** 3 * (abs(rec_p) + abs(S)) + abs(ua_p * ring)
        v_mag = (abs(vf) + 2.0 * math.pi * t_dry, 2.0 * math.pi * t_p)
        return Affine(df + du_dry, du_p, vf + 2.0 * math.pi * iu_dry, 2.0 * math.pi * iu_p, resp, h_mag, v_mag)

    @property
    def ratio_equations(self):
        """How many of the residuals, first in order, are ratios minus 1 (Laplace, volume)."""
        prob = self.problem
        return int(prob.effects.meniscus) * (1 + int(prob.V is not None))

    def residual_list(self, a, delta, p0, aff=None):
        """Relative residuals of the equations the control uses, as a list of floats (Newton's loop and the
        stability slopes work on plain floats), and the affine data."""
        prob = self.problem
        aff = aff or self.affine(a, delta)
        res = []
        if prob.effects.meniscus:
            res.append(laplace_ratio(prob, a * (1.0 + delta), p0, aff.h0 + p0 * aff.h1) - 1.0)
            if prob.V is not None:
                res.append((aff.v0 + p0 * aff.v1) / prob.V - 1.0)
        if prob.control == "Q":
            q = aff.response.q(p0)
            scale = abs(prob.value) + abs(aff.response.q_dry) + abs(p0 * math.pi * (a * (1 + delta)) ** 2)
            res.append((q - prob.value) / scale)
        return res, aff


def _free_names(problem):
    names = []
    if problem.control == "Q":
        names.append("a")
    if problem.control == "gamma":
        names.append("a")
    if problem.effects.meniscus:
        if problem.control in ("alpha", "Q"):
            names.append("delta")
        if problem.P0 is None:
            names.append("p0")
    return names


def _log_start(problem, names, a0, delta0, p00):
    """The fixed unknowns and the logarithms of the free ones at the start."""
    if problem.control == "alpha":
        a0 = problem.value
    elif problem.control == "gamma":
        delta0 = 1.0 / problem.value - 1.0
    start = {"a": a0, "delta": delta0, "p0": p00 if problem.P0 is None else problem.P0}
    bad = [k for k in names if not 0.0 < start[k] < math.inf]
    if bad:
        raise ConvergenceError(f"the Newton start has no positive finite {', '.join(bad)}: the liquid or the "
                               "load is beyond what double precision resolves")
    fixed = [start[k] for k in ("a", "delta", "p0")]
    return fixed, [math.log(start[k]) for k in names]


def _unpacker(names, fixed):
    """The map x (the logarithms of the free unknowns ``names``) -> (a, delta, p0), the others from ``fixed``."""
    slots = [("a", "delta", "p0").index(n) for n in names]

    def unpack(x):
        vals = list(fixed)
        for k, v in zip(slots, x):
            vals[k] = math.exp(v)
        return vals[0], vals[1], vals[2]

    return unpack


def _evaluate(evaluator, unknowns, tol, aff=None):
    """Residuals (a list), affine data and the rounding floor of the residuals at (a, delta, p0).

    Extreme inputs can overflow here; the caller (:func:`solve_state`, which silences numpy's
    floating-point warnings for the whole loop) tests the result for finiteness and turns a
    non-finite one into a named error.
    """
    a, d, p0 = unknowns
    r, aff = evaluator.residual_list(a, d, p0, aff)
    # Newton runs on the logarithms of the ratios of (1.2) and (1.6), which are
    # nearly linear in the log-unknowns far from the solution (log p0 enters
    # Laplace's law exactly linearly); a ratio at or below 0 is no state
    for k in range(evaluator.ratio_equations):
        r[k] = math.log1p(r[k]) if r[k] > -1.0 else math.inf
    # rounding in the residuals scales with the cancellation in h(b) and V
    floor = tol * aff.conditioning(p0)
    return r, aff, floor


def solve_state(problem, evaluator, a0, delta0, p00, tol=1e-13, max_iter=60, jacobian=None, xtol=0.0):
    """Damped Newton from (a0, delta0, p00) on the free unknowns of ``problem``.

    It stops where the residuals reach ``tol`` times their rounding floor, or, with ``xtol`` > 0,
    where the next step would move no log-unknown by more than ``xtol``: the iterate then lies
    about that step from the root (relative), the step being -J^-1 r.

    Returns a :class:`State`; raises ConvergenceError (with the residual
    history and the last iterate) or NoEquilibrium.
    """
    # one errstate for the loop (entering one costs as much as a tenth of an evaluation)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return _newton(problem, evaluator, a0, delta0, p00, tol, max_iter, jacobian, xtol)


def _newton(problem, evaluator, a0, delta0, p00, tol, max_iter, jacobian, xtol):
    """The loop of :func:`solve_state`, with numpy's floating-point warnings off."""
    names = _free_names(problem)
    fixed, x = _log_start(problem, names, a0, delta0, p00)
    unpack = _unpacker(names, fixed)
    history = []

    def evaluate(xv, aff=None, unknowns=None):
        try:
            return _evaluate(evaluator, unknowns or unpack(xv), tol, aff)
        except ArithmeticError:  # Python floats overflow with an exception rather than to inf
            return [math.inf] * len(names), aff, math.inf

    def failure(message):
        a, d, p0 = unpack(x)
        last = {"a": a, "b": a * (1 + d), "p0": p0}
        return ConvergenceError(message, history, {k: v for k, v in last.items() if math.isfinite(v)})

    # the first evaluation at the start itself, which exp(log(.)) can miss in the last bit: a solve continued
    # from a state on the same evaluator then finds the state's evaluation kept
    r, aff, floor = evaluate(x, unknowns=tuple(fixed))
    if not finite(r, floor):
        raise failure("the residuals at the start are not finite: the liquid or the load is beyond what "
                      "double precision resolves")
    history.append(tuple(map(float, r)))
    it = 0
    step_left = 0.0
    # a Jacobian from a nearby solve (the previous degree) starts the chord iteration
    J = jacobian.tolist() if jacobian is not None and np.shape(jacobian) == (len(r), len(names)) else None
    last_J = J
    while names and max(map(abs, r)) > floor:
        if it >= max_iter:
            raise failure(f"Newton did not converge in {max_iter} iterations; try more rings, "
                          "a continuation start from a nearby state, or the contact-radius control")
        it += 1
        fresh = J is None
        if fresh:
            J = jacobian_by_differences(evaluate, x, r, aff, names, aff.conditioning(unpack(x)[2]))
        step = newton_step(J, r)
        if step is None:
            raise failure("singular Newton Jacobian")
        size = max(map(abs, step))
        if size <= xtol:
            it -= 1  # no step taken: the iterate is within xtol of the root
            last_J = J
            step_left = size
            break
        norm0 = norm(r)
        ok, xn, rn, affn, floor_n = line_search(evaluate, x, step, norm0)
        if not ok and not fresh:
            J = None  # a stale Jacobian misled the step: retry with a fresh one
            continue
        if not ok:
            if norm0 < 1e3 * floor:
                break  # stalled at the rounding floor of the residuals
            raise failure("Newton line search failed; the state may be beyond a turning point: "
                          "trace the curve with sweep or solve at a given contact radius")
        last_J = J
        if norm(rn) > 0.1 * norm0:
            J = None  # slow contraction: refresh the Jacobian
        else:
            J = broyden(J, [u - v for u, v in zip(xn, x)], [u - v for u, v in zip(rn, r)])
        x, r, aff, floor = xn, rn, affn, floor_n
        history.append(tuple(map(float, r)))
    state = _state(problem, evaluator, unpack(x), aff, it, history,
                   None if last_J is None else np.array(last_J, dtype=float), step_left)
    if state is None:
        raise failure("the converged state is not finite: the liquid or the load is beyond what "
                      "double precision resolves")
    return state


def _state(problem, evaluator, unknowns, aff, iterations, history, jacobian, step_left=0.0):
    """The State at converged unknowns; None when one of its values overflows (called inside
    :func:`solve_state`'s errstate)."""
    a, d, p0 = unknowns
    resp = aff.response
    c, q, volume, h_b = resp.c(p0), resp.q(p0), aff.v0 + p0 * aff.v1, aff.h0 + p0 * aff.h1
    if not all_finite((c, q, resp.q_dry, volume, h_b)):
        return None
    return State(
        a=a,
        b=a * (1.0 + d) if problem.effects.meniscus else a,
        p0=p0,
        c=c,
        q=q,
        q_dry=resp.q_dry,
        volume=volume,
        h_b=h_b,
        iterations=iterations,
        history=tuple(history),
        response=resp,
        operator=evaluator.op,
        jacobian=jacobian,
        delta=d if problem.effects.meniscus else 0.0,
        step_left=step_left,
    )
