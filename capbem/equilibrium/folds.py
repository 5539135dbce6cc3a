"""The folds and extrema of a force-approach curve (:mod:`capbem.equilibrium.approach`), located between its points.

A fold is an extremum of the control Z(s) (:func:`position`) along the curve, where the punch jumps; a
retract's pull-off away from a fold is the least load q(s) between sampled points (:func:`load_minimum`).
Both are bracketed by Brent's minimiser and located by the fit of :mod:`capbem.calculus.extremum`: a
contact point by ``continuation.located_extremum`` on its own mesh with its estimate, a bridge point on its
explicit values. Sign changes of Z within the points' errors are rounding, no folds. The functions take
the curve (an ``approach.ApproachCurve``: its points, ``point_at``, ``position`` and ``solved_point``) and
import nothing of approach.py.
"""

import numpy as np

from capbem.calculus.extremum import FIT_STEP, fitted_extremum
from capbem.calculus.roots import minimise
from capbem.errors import ConvergenceError
from capbem.equilibrium.continuation import located_extremum
from capbem.equilibrium.solution import QUANTITIES, Solution

__all__ = ["position", "position_error", "curve_folds", "load_minimum"]


def _fold(curve, left, mid, right, maximum):
    """Refine an extremum of Z(s) bracketed by three neighbouring points.

    Brent's minimiser on Z brackets it to FIT_STEP of s (it could not go below ~sqrt(eps): Z is flat
    there); the fit of :func:`_fitted_extremum` then locates it to the accuracy of Z.
    """
    c_index, q_index = QUANTITIES.index("c"), QUANTITIES.index("q")
    return _refined_extremum(curve, left, mid, right, -1.0 if maximum else 1.0, curve.position,
                             lambda v: position(v[c_index], v[q_index], curve.stiffness))


def load_minimum(curve, left, mid, right):
    """The least load q between ``left`` and ``right``, neighbours on one branch of the least sampled ``mid``.

    A retract that does not end at a fold reads its pull-off at this interior minimum of q(s); the sampled
    point alone errs by the spacing squared, far beyond its estimate (2 points against 200: 5e-2 of q).
    Located as a fold is (:func:`_refined_extremum`); a CurvePoint.
    """
    q_index = QUANTITIES.index("q")
    return _refined_extremum(curve, left, mid, right, 1.0, lambda p: p.q, lambda v: v[q_index])


def _refined_extremum(curve, left, mid, right, sign, of_point, of_values):
    """The extremum of ``of_point`` (a CurvePoint's value; ``of_values`` the same of a level's quantities)
    between left and right: the minimum of sign times it."""
    seed = mid.solution if mid.branch == "contact" else None

    def value(s):
        return sign * of_point(curve.point_at(s, seed))

    # the minimiser only brackets the extremum for the fit, whose stencil spans +-4 FIT_STEP of the radius
    s, _ = minimise(value, left.s, right.s, xatol=FIT_STEP * max(_radius(left), _radius(right)))
    pt = curve.point_at(s, seed)
    try:
        return _fitted_extremum(curve, pt, seed, of_point, of_values)
    except ConvergenceError:
        if pt.branch != "bridge":
            raise
        depth = max(abs(of_point(left) - of_point(pt)), abs(of_point(right) - of_point(pt))) / abs(of_point(pt))
        raise ConvergenceError(
            f"the separated bridge has an extremum near b = {pt.b:.3g} ({pt.b / curve.touch.b:.1e} of the "
            f"touch-down's meniscus radius) only {depth:.1e} of its value deep: double precision cannot locate "
            "it, as the fit of its explicit values over +-4 x 5e-4 of b sees them flat to rounding; no tol "
            "changes this: the extremum belongs to the scene's bridge, and only a change of the scene moves it") from None


def _fitted_extremum(curve, pt, seed, of_point, of_values):
    """The extremum near ``pt``, located by :func:`capbem.calculus.extremum.fitted_extremum`.

    A BEM contact point: by ``continuation.located_extremum`` on its own mesh at the degree it answered
    at, with the estimate of the extremum's state measured against the finer level's. A bridge point
    (explicit, to rounding) or an interpolated contact state (a fit's, ``contact_at``): on its own
    values, with no estimate to add.
    """
    sol = pt.solution
    if pt.branch == "bridge" or not isinstance(sol, Solution) or curve.contact_at is not None:
        s, _, _ = fitted_extremum(lambda x: (of_point(curve.point_at(x, seed)), None), pt.s, FIT_STEP * _radius(pt))
        return curve.point_at(s, seed)
    near = dict(jacobian=sol.state.jacobian, mesh=sol.mesh)
    return curve.solved_point(located_extremum(curve.problem, of_values, pt.s, False, sol.start(), near, sol.degree))


def _radius(pt):
    """The scale of s at a point: its meniscus radius on the bridge (|s| = b_t - b is not, as b -> 0), a in contact."""
    return pt.b if pt.branch == "bridge" else abs(pt.s)


def position(c, q, stiffness):
    """The control Z of (c, q): the approach c, or the spring's base position c + q/k."""
    return c if stiffness is None else c + q / stiffness


def curve_folds(curve, pts):
    """The refined extrema of Z(s) over the sampled points."""
    z = np.array([curve.position(p) for p in pts])
    folds = []
    for i in range(1, len(pts) - 1):
        three, z3 = pts[i - 1:i + 2], z[i - 1:i + 2]
        if (z[i] - z[i - 1]) * (z[i + 1] - z[i]) < 0 and not _rounding_wiggle(curve, three, z3):
            fold = _sampled_fold(curve, three, z3)
            folds += [fold] if fold is not None else []
    return tuple(folds)


def _sampled_fold(curve, three, z):
    """The fold bracketed by three sampled points; None where the fit finds no extremum and the steps of Z lie
    within the points' errors: contact points on their own meshes differ by up to their estimates, and at a
    vanishing contact Z moves by less (3e-14 of Z, hunt draw final1 #59, a ConvergenceError before)."""
    at_touch = three[1].s == 0.0
    try:
        return (_touch_fold if at_touch else _fold)(curve, *three, maximum=z[1] > z[0])
    except ConvergenceError:
        if not _within_errors(curve, three, z):
            raise
        return None


def _rounding_wiggle(curve, three, z):
    """Whether an extremum of Z among three bridge points is rounding: a step within their errors.

    The bridge is explicit, its errors its rounding (bridge_errors); toward b -> 0 (to 1e-9 b_t) Z moves by
    less, and its wiggles are no folds. Contact points are left to the fit first (:func:`_sampled_fold`).
    """
    return all(p.branch == "bridge" and p.s != 0.0 for p in three) and _within_errors(curve, three, z)


def position_error(curve, pt):
    """The absolute error of the control Z at a CurvePoint: its c's, and its q's over the spring. A point that
    carries no absolute errors (a fit's interpolated contact state, whose estimate is the interpolant's
    relative one) has 0: it is then one state with another only to the rounding of Z."""
    if not pt.errors:
        return 0.0
    k = curve.stiffness
    return pt.errors["c"] + (pt.errors["q"] / k if k else 0.0)


def _within_errors(curve, three, z):
    """Whether a step of Z between the three points ``three`` (values z) lies within the points' errors."""
    err = [position_error(curve, p) for p in three]
    return min(abs(z[1] - z[0]) - err[0] - err[1], abs(z[2] - z[1]) - err[1] - err[2]) <= 0.0


def _touch_fold(curve, left, touch, right, maximum):
    """The extremum of Z bracketed by the touch-down's neighbours: on the bridge, in contact, or the touch-down.

    Z(s) has a corner at s = 0: on the bridge it moves linearly in b, in contact as a**2 (the rise f(a) of the
    contact disk). Where both sides move away from the touch-down's Z in the extremum's direction the
    touch-down itself is the extremum; a fit across the corner found none ("no extremum within 4 steps").
    """
    sign = -1.0 if maximum else 1.0
    value = lambda pt: sign * curve.position(pt)
    v_t = value(touch)
    inner_bridge = curve.point_at(-1e-3 * abs(left.s))
    inner_contact = curve.point_at(1e-3 * right.s, right.solution if right.branch == "contact" else None)
    if value(inner_bridge) < v_t:
        return _fold(curve, left, inner_bridge, touch, maximum)
    if value(inner_contact) < v_t:
        return _fold(curve, touch, inner_contact, right, maximum)
    return touch
