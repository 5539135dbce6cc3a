"""The final solve at a root of a control, with the control's error carried into the radius.

A load root (``loadroots.equilibria_at_load``) or an approach root
(``approach``) is located on one discretisation; :func:`root_solution` solves
it again on its own mesh, moves it onto the control's value there, and turns
the control's error estimate into the estimate of a, and the errors at fixed a
together with the shift of a into the estimates of everything that moves with a.
"""

import dataclasses
import math

import numpy as np

from capbem.errors import ConvergenceError
from capbem.equilibrium.ladder import QUANTITIES, _floored, derivatives_at, level_estimates, rechecked, solve_at

__all__ = ["root_solution", "located_estimates"]

_TARGET_STEPS = 6  # Newton steps in a onto the control's value (load or approach), at most


def root_solution(problem, sol, stable, control="Q", stiffness=None):
    """The final solve at a root of a control, with the error of a propagated from the control's.

    At a fixed load the contact radius is found from q(a) = Q, so an error dq
    in the load shifts it by da = -dq / (dq/da), and every other quantity X by
    (dX/da) da on top of its own error at fixed a, signed (:func:`_combined_estimates`);
    the slopes come from implicit differentiation on the root's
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
        if max(est.values()) <= tol or problem.numerics.degree is not None or _rounding_floor(prob, full):
            break  # met, or an explicit degree, or rounding limits the state at fixed a: no tighter tol helps
        # a flat curve amplifies the control's error into the radius: tighten, but not below the
        # ladder's accuracy floor (2e-13), which no solve can meet; past it the larger estimate stands
        tighter = max(prob.numerics.tol * 0.5 * tol / max(est.values()), 1e-12)
        if tighter >= prob.numerics.tol:
            break
        tight = prob.replace(numerics=dataclasses.replace(prob.numerics, tol=tighter))
        try:
            finer = solve_at(tight, full.start(), check=False, stability=False)
            prob, full, est = _onto_target(problem, tight, finer, control, stiffness)
        except ConvergenceError:
            break  # the ladder cannot meet the tighter tol on this mesh (by degree 28): the larger estimate stands
    residuals, est = rechecked(prob, full.state, est)
    est = _floored(est, _rounding_floor(prob, full))
    # the tol the estimate is to meet (Solution.tol, tol_met) is the caller's, not the tightened one it was solved to
    asked = prob.replace(numerics=dataclasses.replace(prob.numerics, tol=tol))
    return dataclasses.replace(full, stable=stable, error_estimate=est, residuals=residuals, problem=asked)


def _rounding_floor(prob, full):
    """What double precision resolves of the state at fixed a, where the ladder answered short of its tol
    (``ladder._rounding_limited``: every estimate of ``full`` then stands at that floor), else 0. The
    propagated estimates of what moves with a come from the levels, below it: the floor holds under them."""
    floor = max(full.error_estimate.values())
    return floor if prob.numerics.degree is None and floor >= prob.numerics.tol else 0.0


def located_estimates(sol, est, da, known=None):
    """The error estimates ``est`` of ``sol`` with its contact radius located to ``da`` (relative) besides.

    An extremum (the pull-off, a fold of a force curve) is located by a search, not fixed by a control:
    a radius off by da moves each quantity X that moves with a by |dX/da| da a, on top of its
    estimate, and a itself by da. The slopes are those of a root (:func:`_slopes`; ``known`` as there).
    """
    slopes = _slopes(sol.problem, sol, {} if known is None else known)
    est = dict(est)
    est["a"] = est.get("a", 0.0) + da
    scales = dict(zip(QUANTITIES, sol.error_scales()))
    for name, slope in slopes.items():
        est[name] = est[name] + abs(slope) * da * sol.a / max(scales[name], 1e-300)
    return est


def _onto_target(problem, prob, full, control, stiffness):
    """(prob, full, estimate) with the root moved onto the control's value on the final mesh.

    A root is searched on other discretisations than the final solve's (a load
    root on the mesh of the bracket's end, an approach root on each trial's
    own), so on the final solve's own mesh the control Z misses its value by up
    to the discretisation error, and an approach root by the search's
    tolerance besides. A Newton step in a, with the slope dZ/da of that
    discretisation, removes the miss to second order; the step's solve keeps
    the mesh. Near a fold the slope is small and one step is not enough: more
    follow while the miss exceeds a tenth of the estimate of Z and halves.
    """
    weights = _weights(control, stiffness)
    miss = _control(full, weights)[0] - problem.value
    best = (abs(miss), prob, full)
    known = {}  # the slopes of the solutions seen: the last one's serve _propagate too
    for _ in range(_TARGET_STEPS):
        slope = _control_slope(_derivatives(full, known), weights) if miss != 0.0 else math.nan
        if not (math.isfinite(slope) and slope != 0.0):
            break
        step = prob.replace(value=full.a - miss / slope)
        moved = solve_at(step, full.start(), check=False, stability=False, jacobian=full.state.jacobian,
                         mesh=full.mesh)
        last, miss = miss, _control(moved, weights)[0] - problem.value
        # a step that crossed the root brackets it: from a start between the two roots of a fold the
        # step lands beyond one, farther off, and the steps from there close in on it monotonically
        # (Z is convex there); a step that neither crossed nor shrank the miss ends the walk
        crossed = miss * last < 0.0
        if abs(miss) > abs(last) and not crossed:
            break
        prob, full = step, moved
        if abs(miss) < best[0]:
            best = (abs(miss), prob, full)
        if abs(miss) <= 0.1 * _control(full, weights)[1] or (abs(miss) > 0.5 * abs(last) and not crossed):
            break
    left, prob, full = best
    est = _propagate(prob, full, control, stiffness, known)
    if left == 0.0:
        return prob, full, est
    # the miss the walk left is an error of a besides the discretisation's (near a fold a walk can stop
    # short): carried into a and what moves with it, as a located radius is
    slope = abs(_control_slope(_slopes(prob, full, known), weights))
    return prob, full, located_estimates(full, est, left / (slope * full.a) if slope > 0 else math.inf, known)


def _derivatives(sol, known):
    """``ladder.derivatives_at(sol)``, once per solution (three evaluations each): ``known`` keeps them."""
    if id(sol) not in known:
        known[id(sol)] = (sol, derivatives_at(sol))  # the solution is kept, so that its id stays its own
    return known[id(sol)][1]


def _control(sol, weights):
    """The control's value at a solution, and its absolute error from the solution's estimates."""
    values = np.array([getattr(sol, n) for n in QUANTITIES])
    errors = np.array(list(sol.absolute_errors().values()))
    return float(weights @ values), float(np.abs(weights) @ errors)


def _control_slope(slopes, weights):
    """dZ/da from the slopes d/da of b, p0, c, q, F_a."""
    return sum(w * slopes[n] for n, w in zip(QUANTITIES, weights) if w)


def _weights(control, stiffness):
    """The control Z as a combination of the quantities: Z = weights . (a, b, p0, c, q, F_a)."""
    w = np.zeros(len(QUANTITIES))
    if control == "Q":
        w[QUANTITIES.index("q")] = 1.0
        return w
    w[QUANTITIES.index("c")] = 1.0
    if stiffness is not None:
        w[QUANTITIES.index("q")] = 1.0 / stiffness
    return w


def _propagate(prob, full, control="Q", stiffness=None, known=None):
    """The error estimate of a root of the control: the control's error carried into a, and on into the rest.

    ``known``: slopes already computed (:func:`_derivatives`).
    """
    slopes = _slopes(prob, full, {} if known is None else known)
    weights = _weights(control, stiffness)
    scales = full.error_scales()
    dz = _control(full, weights)[1]
    slope = _control_slope(slopes, weights)
    da = dz / abs(slope) if slope != 0 else math.inf
    est = dict(full.error_estimate)
    est["a"] = da / full.a
    # the controlled quantity keeps its own estimate; the others move with a
    held = {"Q": "q", "C": "c" if stiffness is None else None}[control]
    moving = [n for n in slopes if n != held]
    combined = _combined_estimates(full.levels, scales, weights, slopes, moving)
    if combined is not None:
        est.update(combined)
        return est
    # no levels to combine (a solution without them, unresolved slopes): the error at fixed a and the
    # shift of a, taken as if they added up;
    # q is relative to the magnitudes of its dry and capillary parts, as in the solver (it crosses 0)
    scale_q = scales[QUANTITIES.index("q")]
    for name in moving:
        dx = abs(slopes[name]) * da
        scale = scale_q if name == "q" else abs(getattr(full, name))
        est[name] = max(est[name], dx / max(scale, 1e-300))
    return est


def _combined_estimates(levels, scales, weights, slopes, moving):
    """Relative error estimates at a root of Z = weights . x of the quantities ``moving``, from the levels.

    The levels are at the root's fixed a, where the discretisation errs by dX in
    each quantity and by dZ in the control; the root then lies off by
    da = -dZ / (dZ/da), and X by dX - s_X dZ with s_X = (dX/da) / (dZ/da),
    signed: the two parts cancel where the discretisation moves the state
    along the curve. That is the error of Y = X - s_X Z, measured as the ladder
    measures a level (``ladder.level_estimates``: against the finer level),
    relative to the scale of X. None where the levels cannot say: a solution
    that keeps none, or slopes not finite.
    """
    per_a = np.array([1.0] + [slopes[n] for n in QUANTITIES[1:]])  # d/da of each quantity
    zslope = float(weights @ per_a)
    if len(levels) < 2 or not (np.all(np.isfinite(per_a)) and math.isfinite(zslope) and zslope != 0.0):
        return None
    x = np.asarray(levels, dtype=float)
    idx = [QUANTITIES.index(n) for n in moving]
    z = x @ weights
    y = x[:, idx] - np.outer(z, per_a[idx] / zslope)
    est = level_estimates(np.column_stack([y, z]), np.append(scales[idx], np.abs(weights) @ scales))
    return {n: float(e) for n, e in zip(moving, est[:-1])}


def _slopes(prob, full, known):
    """d/da of b, p0, c, q and F_a along the curve at a root, on its own discretisation.

    By implicit differentiation on the root's level; where that does not
    resolve (no meniscus, a singular system), the difference quotient of two
    solves on the root's mesh, so that no mesh change enters the slope.
    """
    slopes = _derivatives(full, known)
    if all(math.isfinite(v) for v in slopes.values()):
        return slopes
    h = 1e-5 * full.a
    near = dict(check=False, stability=False, jacobian=full.state.jacobian, mesh=full.mesh)
    lo = solve_at(prob.replace(value=full.a - h), full.start(), **near)
    hi = solve_at(prob.replace(value=full.a + h), full.start(), **near)
    return {name: (getattr(hi, name) - getattr(lo, name)) / (2 * h) for name in slopes}
