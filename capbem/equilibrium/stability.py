"""Stability of an equilibrium at fixed liquid: the sign of dq/da along the load curve."""

import math

import numpy as np

__all__ = ["is_stable", "load_slope"]


def is_stable(problem, evaluator, state):
    """Whether dq/da > 0 along the curve at fixed liquid (True for a dry contact).

    None when the slope cannot be resolved: a singular F_x, or values beyond
    double precision.
    """
    if not problem.effects.meniscus:
        return True
    slope = load_slope(problem, evaluator, state)
    return bool(slope > 0) if math.isfinite(slope) else None


def load_slope(problem, evaluator, state):
    """dq/da along the curve at fixed liquid, on the evaluator's discretisation; NaN when unresolved.

    ``problem`` is the contact-radius control of the state (its equations are
    those of the liquid alone).
    """
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return _slope(problem, evaluator, state) / state.a
    except (ArithmeticError, np.linalg.LinAlgError):
        return math.nan


def _slope(problem, evaluator, state):
    """dq/d(log a) along the curve at fixed liquid, by implicit differentiation.

    With x the free meniscus unknowns (log delta, and log p0 under the volume
    control) and F(a, x) = 0 the equations (1.2) [and (1.6)], the slope is
    q_a - q_x F_x^{-1} F_a, derivatives in log a. F_x and the a-derivatives
    are forward differences on the converged state: two extra linear solves.
    """
    a, p0 = state.a, state.p0
    d = state.b / a - 1.0
    h = 1e-7
    f0, aff0 = evaluator.residuals(a, d, p0)
    q0 = aff0.response.q(p0)
    fa, affa = evaluator.residuals(a * (1 + h), d, p0)
    cols = [(evaluator.residuals(a, d * (1 + h), p0)[0] - f0) / h]
    qx = [(evaluator.affine(a, d * (1 + h)).response.q(p0) - q0) / h]
    if problem.P0 is None:
        cols.append((evaluator.residuals(a, d, p0 * (1 + h), aff0)[0] - f0) / h)
        qx.append(aff0.response.q_p * p0)
    Fx = np.column_stack(cols)
    rhs = -(fa - f0) / h
    if not (np.all(np.isfinite(Fx)) and np.all(np.isfinite(rhs))):
        return math.nan
    dx = np.linalg.solve(Fx, rhs)
    return (affa.response.q(p0) - q0) / h + float(np.dot(qx, dx))
