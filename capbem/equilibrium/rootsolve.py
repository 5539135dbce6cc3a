"""The final solve at a root of a control, with the control's error carried into the radius.

A load root (``continuation.equilibria_at_load``) or an approach root
(``approach``) is located on one discretisation; :func:`root_solution` solves
it again on its own mesh, moves it onto the control's value there, and turns
the control's error estimate into the estimates of a and of everything that
moves with a.
"""

import dataclasses
import math

from capbem.equilibrium.ladder import QUANTITIES, derivatives_at, solve_at
from capbem.equilibrium.residuals import check_residuals

__all__ = ["root_solution"]

_TARGET_STEPS = 4  # Newton steps in a onto the load, at most


def root_solution(problem, sol, stable, control="Q", stiffness=None):
    """The final solve at a root of a control, with the error of a propagated from the control's.

    At a fixed load the contact radius is found from q(a) = Q, so an error dq
    in the load shifts it by da = dq / (dq/da), and every other quantity X by
    (dX/da) da; the slopes come from implicit differentiation on the root's
    discretisation (``ladder.derivatives_at``). The same holds
    for the approach control ("C": Z = c, or c + q/k on a spring of
    dimensionless ``stiffness``). The final solve re-checks the residuals.
    """
    prob = problem.replace(control="alpha", value=sol.a, stiffness=None)
    # only the solve returned is re-checked: the others are replaced
    full = solve_at(prob, sol.start(), check=False, stability=False)
    prob, full, est = _onto_target(problem, prob, full, control, stiffness)
    tol = problem.numerics.tol
    for _ in range(3):
        if max(est.values()) <= tol or problem.numerics.degree is not None:
            break
        # a flat curve amplifies the control's error into the radius: tighten, but not below the
        # ladder's accuracy floor (2e-13), which no solve can meet; past it the larger estimate stands
        tighter = max(prob.numerics.tol * 0.5 * tol / max(est.values()), 1e-12)
        if tighter >= prob.numerics.tol:
            break
        prob = prob.replace(numerics=dataclasses.replace(prob.numerics, tol=tighter))
        full = solve_at(prob, full.start(), check=False, stability=False)
        prob, full, est = _onto_target(problem, prob, full, control, stiffness)
    return dataclasses.replace(full, stable=stable, error_estimate=est, residuals=check_residuals(prob, full.state))


def _onto_target(problem, prob, full, control, stiffness):
    """(prob, full, estimate) with a load control's root moved onto the load on the final mesh.

    A load root is searched on the mesh of the bracket's end (one discretisation
    for the whole search), so on the final solve's own mesh q misses Q by up to
    the discretisation error. A Newton step in a, with the slope dq/da of that
    discretisation, removes the miss to second order; the step's solve keeps
    the mesh. Near a fold the slope is small and one step is not enough: more
    follow while the miss exceeds a tenth of the estimate of q and halves.
    Approach roots are searched on their own meshes.
    """
    if control == "Q":
        scale_q = full.error_scales()[QUANTITIES.index("q")]
        miss = full.q - problem.value
        for _ in range(_TARGET_STEPS):
            slope = derivatives_at(full)["q"] if miss != 0.0 else math.nan
            if not (math.isfinite(slope) and slope != 0.0):
                break
            step = prob.replace(value=full.a - miss / slope)
            moved = solve_at(step, full.start(), check=False, stability=False, jacobian=full.state.jacobian,
                             mesh=full.mesh)
            last, miss = miss, moved.q - problem.value
            if abs(miss) > abs(last):
                break  # the step overshot: the root before it is the nearer
            prob, full = step, moved
            if abs(miss) <= 0.1 * full.error_estimate["q"] * scale_q or abs(miss) > 0.5 * abs(last):
                break
    return prob, full, _propagate(prob, full, control, stiffness)


def _control(sol, control, stiffness):
    """The control's value at a solution, and its absolute error from the solution's estimates."""
    scales = dict(zip(QUANTITIES, sol.error_scales()))
    dq = sol.error_estimate["q"] * scales["q"]
    if control == "Q":
        return sol.q, dq
    dc = sol.error_estimate["c"] * scales["c"]
    if stiffness is None:
        return sol.c, dc
    return sol.c + sol.q / stiffness, dc + dq / stiffness


def _propagate(prob, full, control="Q", stiffness=None):
    """The error estimate of a root of the control: the control's error carried into a, and on into the rest."""
    slopes = _slopes(prob, full)
    _, dz = _control(full, control, stiffness)
    slope = slopes["q"] if control == "Q" else slopes["c"] + (0.0 if stiffness is None else slopes["q"] / stiffness)
    da = dz / abs(slope) if slope != 0 else math.inf
    est = dict(full.error_estimate)
    est["a"] = da / full.a
    # the controlled quantity keeps its own estimate; the others move with a
    held = {"Q": "q", "C": "c" if stiffness is None else None}[control]
    # q is relative to the magnitudes of its dry and capillary parts, as in the solver (it crosses 0)
    scale_q = full.error_scales()[QUANTITIES.index("q")]
    for name in (n for n in slopes if n != held):
        dx = abs(slopes[name]) * da
        scale = scale_q if name == "q" else abs(getattr(full, name))
        est[name] = max(est[name], dx / max(scale, 1e-300))
    return est


def _slopes(prob, full):
    """d/da of b, p0, c, q and F_a along the curve at a root, on its own discretisation.

    By implicit differentiation on the root's level; where that does not
    resolve (no meniscus, a singular system), the difference quotient of two
    solves on the root's mesh, so that no mesh change enters the slope.
    """
    slopes = derivatives_at(full)
    if all(math.isfinite(v) for v in slopes.values()):
        return slopes
    h = 1e-5 * full.a
    near = dict(check=False, stability=False, jacobian=full.state.jacobian, mesh=full.mesh)
    lo = solve_at(prob.replace(value=full.a - h), full.start(), **near)
    hi = solve_at(prob.replace(value=full.a + h), full.start(), **near)
    return {name: (getattr(hi, name) - getattr(lo, name)) / (2 * h) for name in slopes}
