"""Stability of an equilibrium at fixed liquid: the sign of dq/da along the load curve, and the slopes of the curve."""

import math

import numpy as np

__all__ = ["is_stable", "curve_derivatives"]

_MOVING = ("b", "p0", "c", "q", "fa")  # the quantities that move with a along a curve


def is_stable(problem, evaluator, state):
    """Whether dq/da > 0 along the curve at fixed liquid (True for a dry contact).

    None when the slope cannot be resolved: a singular F_x, or values beyond
    double precision.
    """
    if not problem.effects.meniscus:
        return True
    slope = curve_derivatives(problem, evaluator, state)["q"]
    return bool(slope > 0) if math.isfinite(slope) else None


def curve_derivatives(problem, evaluator, state):
    """d/da of b, p0, c, q and F_a along the curve at fixed liquid, on the evaluator's discretisation.

    Implicit differentiation: with x the free meniscus unknowns (log delta,
    and log p0 under the volume control) and F(a, x) = 0 the equations (1.2)
    [and (1.6)], dx/d(log a) = -F_x^{-1} F_a, and a quantity X moves by
    X_a + X_x dx/d(log a). F_x and the a-derivatives are forward differences on
    the converged state: two extra linear solves. NaN where unresolved (a
    singular F_x, values beyond double precision, no meniscus).
    """
    if problem.effects.meniscus:
        try:
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                return _derivatives(problem, evaluator, state)
        except (ArithmeticError, np.linalg.LinAlgError):
            pass
    return dict.fromkeys(_MOVING, math.nan)


def _derivatives(problem, evaluator, state):
    a, d, p0 = state.start()
    h = 1e-7

    def loads(aff):
        # c, q and the dry load q_dry of an affine evaluation
        r = aff.response
        return np.array([r.c(p0), r.q(p0), r.q_dry])

    f0, aff0 = evaluator.residuals(a, d, p0)
    x0 = loads(aff0)
    fa, affa = evaluator.residuals(a * (1 + h), d, p0)
    fd, affd = evaluator.residuals(a, d * (1 + h), p0)
    cols = [(fd - f0) / h]
    xx = [(loads(affd) - x0) / h]
    if problem.P0 is None:
        cols.append((evaluator.residuals(a, d, p0 * (1 + h), aff0)[0] - f0) / h)
        r = aff0.response
        xx.append(np.array([r.c_p, r.q_p, 0.0]) * p0)  # exact: every load is affine in p0
    Fx = np.column_stack(cols)
    rhs = -(fa - f0) / h
    if not (np.all(np.isfinite(Fx)) and np.all(np.isfinite(rhs))):
        return dict.fromkeys(_MOVING, math.nan)
    dx = np.linalg.solve(Fx, rhs)
    dc, dq, dq_dry = (loads(affa) - x0) / h + np.column_stack(xx) @ dx
    dlog_p0 = float(dx[1]) if problem.P0 is None else 0.0
    # per unit a, not log a; b = a (1 + delta)
    return {"b": (state.b + a * d * float(dx[0])) / a, "p0": p0 * dlog_p0 / a, "c": dc / a, "q": dq / a,
            "fa": (dq_dry - dq) / a}
