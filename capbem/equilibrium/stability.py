"""Stability of an equilibrium at fixed liquid: the sign of dq/da along the load curve, and the slopes of the curve."""

from itertools import chain
import math

import numpy as np

from capbem.equilibrium.steps import all_finite, gauss_solve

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
        except ArithmeticError:
            pass
    return dict.fromkeys(_MOVING, math.nan)


def _derivatives(problem, evaluator, state):
    # on plain floats, as Newton's loop: numpy's per-call cost would exceed the arithmetic on these few values
    a, d, p0 = state.start()
    h = 1e-7

    def loads(aff):
        # c, q and the dry load q_dry of an affine evaluation
        r = aff.response
        return r.c(p0), r.q(p0), r.q_dry

    def quotient(xs, x0s):
        return [(x - x0) / h for x, x0 in zip(xs, x0s)]

    f0, aff0 = evaluator.residual_list(a, d, p0)
    x0 = loads(aff0)
    fa, affa = evaluator.residual_list(a * (1 + h), d, p0)
    fd, affd = evaluator.residual_list(a, d * (1 + h), p0)
    cols = [quotient(fd, f0)]
    xx = [quotient(loads(affd), x0)]
    if problem.P0 is None:
        cols.append(quotient(evaluator.residual_list(a, d, p0 * (1 + h), aff0)[0], f0))
        r = aff0.response
        xx.append([r.c_p * p0, r.q_p * p0, 0.0])  # exact: every load is affine in p0
    Fx = [list(row) for row in zip(*cols)]
    rhs = [-v for v in quotient(fa, f0)]
    dx = gauss_solve(Fx, rhs) if all_finite(chain(rhs, *Fx)) else None
    if dx is None or not all_finite(dx):
        return dict.fromkeys(_MOVING, math.nan)
    dc, dq, dq_dry = (v + sum(col[i] * x for col, x in zip(xx, dx)) for i, v in enumerate(quotient(loads(affa), x0)))
    dlog_p0 = dx[1] if problem.P0 is None else 0.0
    # per unit a, not log a; b = a (1 + delta)
    return {"b": (state.b + a * d * dx[0]) / a, "p0": p0 * dlog_p0 / a, "c": dc / a, "q": dq / a,
            "fa": (dq_dry - dq) / a}
