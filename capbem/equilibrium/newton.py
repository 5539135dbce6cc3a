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
The loop and its evaluations run compiled (:mod:`capbem.equilibrium.newton_kernel`);
this module validates the start, and turns the kernel's status into a State or
a named error.
"""

from dataclasses import dataclass, field
import math
from typing import NamedTuple

import numpy as np

from capbem.bem.kernels import DEFORMED_GAP, DRY, RIGID_GAP
from capbem.bem.operator import LinearResponse, contact_operator
from capbem.errors import ConvergenceError
from capbem.equilibrium import newton_kernel as kernel
from capbem.equilibrium.steps import all_finite
from capbem.model.meniscus import contact_at_edge, meniscus_at_edge, more_room

__all__ = ["Affine", "State", "Evaluator", "solve_state"]

_RECENT = 4  # affine evaluations an Evaluator keeps


class Affine(NamedTuple):
    """Gap at b, meniscus volume and load at fixed (a, delta): X = X0 + p0 X1.

    A named tuple (immutable, and cheaper to build than a frozen dataclass: one per evaluation).
    ``data`` holds the same numbers as the kernel's array (:data:`newton_kernel.AFFINE_SIZE`),
    with h_mag and v_mag, the magnitudes of the terms of h(b) and of V, whose sum over their
    values is the conditioning of the residuals of (1.2) and (1.6)."""

    h0: float
    h1: float
    v0: float
    v1: float
    response: object
    h_mag: tuple = (0.0, 0.0)
    v_mag: tuple = (0.0, 0.0)
    data: object = None

    def conditioning(self, p0):
        """Sum of the magnitudes of the terms of h(b) and of V over their values (at least 1): rounding in
        the residuals of (1.2) and (1.6) is eps times it (the kernel's, which sets Newton's floor)."""
        return kernel.conditioning(self.data, float(p0))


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


_CONTROLS = {"alpha": kernel.ALPHA, "gamma": kernel.GAMMA, "Q": kernel.LOAD}


class Evaluator:
    """Residuals of (1.2), (1.6), (1.7) on one ring basis, with its factorised operator."""

    def __init__(self, problem, basis):
        self.problem = problem
        self.basis = basis
        self.op = contact_operator(basis)
        self._recent = {}
        self.evaluations = 0  # of the meniscus equations, in the kernel and from Python (benchmarks count them)
        eff = problem.effects
        which = DRY if not eff.meniscus else (DEFORMED_GAP if eff.outer_deformation else RIGID_GAP)
        nan = math.nan
        self._prob = np.array([problem.K, problem.cos_theta, nan if problem.V is None else problem.V,
                               nan if problem.P0 is None else problem.P0,
                               problem.value if problem.control == "Q" else 0.0, problem.profile.r_max], dtype=float)
        self._flags = np.array([which, bool(eff.azimuthal_curvature), _CONTROLS.get(problem.control, kernel.ALPHA),
                                problem.V is not None, problem.P0 is not None], dtype=np.int64)
        self._kernel = (*self.op.kernel_arrays(), tuple(problem.profile.compiled), self._prob, self._flags)

    def affine(self, a, delta):
        """Gap at b and meniscus volume at (a, b = a (1 + delta)), affine in p0.

        The last few are kept: a solve continued from its own result, and the
        stability slope at the converged state, ask for the same (a, delta) again.
        """
        key = (a, delta)
        aff = self._recent.get(key)
        if aff is None:
            out = kernel.newton_run(*self._kernel, np.array([a, delta, 0.0]), _NO_FREE, _NO_X, 0.0, -1, 0.0, _NO_J,
                                    _NO_X)
            self.evaluations += out[8]
            _raise_at_edge(self.problem, out[0], out[1])
            aff = self._keep(a, delta, out[6], out[7])
        return aff

    def _keep(self, a, delta, sol, data):
        """The Affine of a kernel evaluation at (a, delta), kept among the last few."""
        aff = _affine_of(self.problem, a, delta, sol, data)
        if len(self._recent) >= _RECENT:
            del self._recent[next(iter(self._recent))]
        self._recent[(a, delta)] = aff
        return aff

    def residual_list(self, a, delta, p0, aff=None):
        """Relative residuals of the equations the control uses, as a list of floats (the stability
        slopes work on plain floats), and the affine data."""
        aff = aff or self.affine(a, delta)
        return kernel.residual_values(self._prob, self._flags, a, delta, p0, aff.data).tolist(), aff


_NO_FREE = np.zeros(0, dtype=np.int64)
_NO_X = np.zeros(0)
_NO_J = np.zeros((0, 0))


def _affine_of(problem, a, delta, sol, data):
    """The Affine (with its LinearResponse) of the kernel's evaluation (sol, data) at (a, delta)."""
    d = data.tolist()
    dry = not problem.effects.meniscus
    resp = LinearResponse(a, 0.0 if dry else 1.0 / (1.0 + delta), sol[:-1, 0], sol[:-1, 1], d[8], d[9], d[10], d[11])
    return Affine(d[0], d[1], d[2], d[3], resp, (d[4], d[5]), (d[6], d[7]), data)


def _raise_at_edge(problem, status, vals):
    """NoEquilibrium where the kernel's evaluation reached the edge of the punch profile."""
    if status == kernel.CONTACT_AT_EDGE:
        raise contact_at_edge(problem, vals[0])
    if status == kernel.MENISCUS_AT_EDGE:
        raise meniscus_at_edge(problem, vals[0] * (1.0 + vals[1]))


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


def solve_state(problem, evaluator, a0, delta0, p00, tol=1e-13, max_iter=60, jacobian=None, xtol=0.0):
    """Damped Newton from (a0, delta0, p00) on the free unknowns of ``problem``.

    It stops where the residuals reach ``tol`` times their rounding floor, or, with ``xtol`` > 0,
    where the next step would move no log-unknown by more than ``xtol``: the iterate then lies
    about that step from the root (relative), the step being -J^-1 r. A Jacobian from a nearby
    solve (the previous degree) starts the chord iteration.

    Returns a :class:`State`; raises ConvergenceError (with the residual
    history and the last iterate) or NoEquilibrium.
    """
    names = _free_names(problem)
    fixed, x = _log_start(problem, names, a0, delta0, p00)
    free = np.array([("a", "delta", "p0").index(n) for n in names], dtype=np.int64)
    J0 = _NO_J if jacobian is None else np.ascontiguousarray(jacobian, dtype=float)
    # a solve continued from a state on the same evaluator finds the state's evaluation kept (State.start)
    kept = evaluator._recent.get((fixed[0], fixed[1]))
    status, vals, it, step_left, hist, J, sol, data, count = kernel.newton_run(
        *evaluator._kernel, np.array(fixed, dtype=float), free, np.array(x, dtype=float), float(tol), int(max_iter),
        float(xtol), J0, _NO_X if kept is None else kept.data)
    evaluator.evaluations += count
    _raise_at_edge(problem, status, vals)
    a, d, p0 = vals.tolist()
    history = [tuple(row) for row in hist.tolist()]
    if status != kernel.OK:
        last = {"a": a, "b": a * (1 + d), "p0": p0}
        raise ConvergenceError(_FAILURES[status].format(max_iter=max_iter) + _near_end(problem, last["b"]), history,
                               {k: v for k, v in last.items() if math.isfinite(v)})
    aff = kept if sol.shape[0] == 0 else evaluator._keep(a, d, sol, data)
    state = _state(problem, evaluator, (a, d, p0), aff, it, history, J if J.size else None, step_left)
    if state is None:
        raise ConvergenceError("the converged state is not finite: the liquid or the load is beyond what "
                               "double precision resolves", history, {"a": a, "b": a * (1 + d), "p0": p0})
    return state


_FAILURES = {
    kernel.MAX_ITER: "Newton did not converge in {max_iter} iterations; try more rings, a continuation start from a "
                     "nearby state, or the contact-radius control",
    kernel.SINGULAR: "singular Newton Jacobian",
    kernel.LINE_SEARCH: "Newton line search failed; the state may be beyond a turning point: trace the curve with "
                        "sweep or solve at a given contact radius",
    kernel.START_NOT_FINITE: "the residuals at the start are not finite: the liquid or the load is beyond what "
                             "double precision resolves",
}


_NEAR_END = 1e-3  # a failed iterate's meniscus within this fraction of r_max of the profile's end


def _near_end(problem, b):
    """A hint for a failure whose last iterate's meniscus b lies at the profile's end: where the liquid
    needs more room than the profile has, Newton stalls there (a sphere of R = 0.5 at a = 0.2758 holding at
    most V = 0.0662 of V = 0.0723 stalled at b = 0.499951). Not a NoEquilibrium: the stall proves no bound."""
    rmax = problem.profile.r_max
    if not (problem.effects.meniscus and math.isfinite(rmax) and math.isfinite(b) and b >= (1.0 - _NEAR_END) * rmax):
        return ""
    return (f"; the last iterate's meniscus b = {b:.6g} lies at the profile's end (r_max = {rmax:.6g}), so the liquid "
            f"may need more room than the profile has: {more_room(problem)}")


def _state(problem, evaluator, unknowns, aff, iterations, history, jacobian, step_left=0.0):
    """The State at converged unknowns; None when one of its values overflows."""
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
