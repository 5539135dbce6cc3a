"""Where a meniscus on the deformed gap begins to push: the onset of p0 = 0 along a load curve.

Every quantity is affine in p0 at fixed (a, b) (``Evaluator.affine``), so at p0 = 0 the gap is the dry
contact's deformed gap. :func:`deformed_onset` finds the contact radius where the meniscus that holds
the volume on that gap reaches Laplace's h(b) = 2 b cos(theta) (1.2) with the azimuthal term, beyond
which the liquid would push; :mod:`capbem.equilibrium.continuation` reports it as a PushingMeniscus.
"""

import math

from capbem.calculus.roots import bracketed_root
from capbem.errors import ConvergenceError
from capbem.equilibrium.ladder import _evaluator, _levels, _mesh
from capbem.model.meniscus import laplace_ratio

__all__ = ["deformed_onset"]

_WIDEN = 12  # widenings of the bracket of a meniscus radius on the dry gap (factors e**2 in b/a - 1)
_WHAT = "the onset of a pushing meniscus"  # what a failed root search names


def deformed_onset(problem, last, a):
    """The contact radius in (last.a, a] where the meniscus on the deformed gap begins to push; None unless
    (1.2) at p0 = 0 says it pulls at last.a and pushes at a.

    Every quantity is affine in p0 at fixed (a, b) (``Evaluator.affine``), so at p0 = 0 the gap is the dry
    contact's: the state there solves the volume (1.6) and Laplace's h(b) = 2 b cos(theta) on that gap, a
    root in a (:func:`_onset_on`). Solved on the last point's mesh, then on the mesh graded to the onset,
    degree by degree from the last point's until one is measured within tol by the next (twice their
    difference, as the ladder measures a level); an explicit degree is measured by d + 2.
    """
    onset = _onset_on(_evaluator(problem, last.mesh, last.degree), last, a)
    if onset is None:
        return None
    degrees, explicit = _levels(problem, last.degree)
    mesh = _mesh(problem, onset[0], onset[0] * (1.0 + onset[1]))
    found = [_onset_on(_evaluator(problem, mesh, degrees[0]), last, a)]
    for d in degrees[1:]:
        found.append(_onset_on(_evaluator(problem, mesh, d), last, a))
        if None in found[-2:]:
            return None
        if explicit or abs(found[-1][0] - found[-2][0]) <= 0.5 * problem.numerics.tol * found[-2][0]:
            return found[-1 if explicit else -2][0]
    raise ConvergenceError(f"the onset of the pushing meniscus near a = {onset[0]:.6g} did not converge in the "
                           f"degree by {degrees[-1]}")


def _onset_on(ev, last, a):
    """(a, b/a - 1) of the state at p0 = 0 in (last.a, a] on the discretisation of ``ev``; None without a
    sign change of log(h(b) / (2 b cos(theta))) (< 0: it pulls)."""
    problem, deltas = ev.problem, [last.state.delta]

    def push(log_a):
        r = math.exp(log_a)
        deltas.append(_dry_delta(ev, r, deltas[-1]))
        h_b = ev.affine(r, deltas[-1]).h0
        return math.log(laplace_ratio(problem, r * (1.0 + deltas[-1]), 0.0, h_b)) if h_b > 0 else -math.inf

    lo, hi = math.log(last.a), math.log(a)
    f_lo, f_hi = push(lo), push(hi)
    if not f_lo < 0 <= f_hi:
        return None
    onset = math.exp(bracketed_root(push, lo, hi, _WHAT, xtol=1e-13, fa=f_lo, fb=f_hi))
    return onset, _dry_delta(ev, onset, deltas[-1])


def _dry_delta(ev, a, d0):
    """b/a - 1 of the meniscus that holds the volume on the dry contact's gap at a (the volume rises with b),
    searched in log(b/a - 1) from d0 outward by factors e**2."""
    def excess(x):
        v = ev.affine(a, math.exp(x)).v0
        return math.log(v / ev.problem.V) if v > 0 else -math.inf

    lo, hi = math.log(d0) - 0.5, math.log(d0) + 0.5
    f_lo, f_hi = excess(lo), excess(hi)
    for _ in range(_WIDEN):
        if f_lo <= 0 <= f_hi:
            return math.exp(bracketed_root(excess, lo, hi, _WHAT, xtol=1e-13, fa=f_lo, fb=f_hi))
        if f_lo > 0:
            lo, hi, f_hi = lo - 2.0, lo, f_lo
            f_lo = excess(lo)
        else:
            lo, hi, f_lo = hi, hi + 2.0, f_hi
            f_hi = excess(hi)
    raise ConvergenceError(f"no meniscus radius holds V = {ev.problem.V:.6g} on the dry gap at a = {a:.6g}")
