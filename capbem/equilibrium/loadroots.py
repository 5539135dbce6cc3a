"""Every equilibrium at a load, from a traced load curve (:mod:`capbem.equilibrium.continuation`).

A load control is answered from a bracketing curve: the curve is cut at its
extrema into monotone pieces, and in each piece that straddles the load one
root is found by Newton at the load (Brent's method on a where Newton leaves
the piece); the piece's slope gives the stability flag.
"""

import math

from capbem.calculus.roots import bracketed_root
from capbem.errors import CapbemError, ConvergenceError, NoEquilibrium, PushingMeniscus
from capbem.equilibrium.continuation import bracketing_curve, refine_pulloff, solve_at_radius
from capbem.equilibrium.ladder import QUANTITIES, solve_at
from capbem.equilibrium.rootsolve import root_solution

__all__ = ["equilibria_at_load", "near_pulloff"]


def equilibria_at_load(problem, curve=None, points=24):
    """Every equilibrium at the load ``problem.value``, ascending in a.

    ``curve`` (from :func:`bracketing_curve`) can be shared by several loads.
    Raises NoEquilibrium with the pull-off force when the load is more
    tensile than pull-off.
    """
    Q = problem.value
    if curve is None:
        curve = bracketing_curve(problem, points)
    if near_pulloff(curve, Q):
        # near the pull-off its coarse value decides: refine it at the full tolerance (its load: the roots
        # need no more, and the curve is not returned)
        curve = refine_pulloff(problem, curve, locate=False)
    sols = list(curve.solutions)
    if not sols:
        if curve.error is not None:
            raise curve.error
        raise ConvergenceError(curve.message or "the load curve could not be traced")
    if not curve.complete and sols[-1].q < Q and not _ends_below(curve.error, Q):
        raise ConvergenceError(f"the load curve broke off before it reached Q = {Q:.6g}, so equilibria "
                               f"may be missing: {curve.message}")
    pull = curve.pulloff
    if pull is not None and Q < pull.q:
        raise NoEquilibrium(
            f"the load Q = {Q:.6g} is beyond pull-off: no equilibrium below Q = {pull.q:.6g}",
            pulloff=pull.q,
        )
    # monotone pieces: split the grid at the refined pull-off point
    nodes = sols
    if pull is not None and not curve.pulloff_at_vanishing_contact and sols[0].a < pull.a < sols[-1].a \
            and not any(sol is pull for sol in sols):
        nodes = sorted(sols + [pull], key=lambda s: s.a)
    found = []
    for k, (s0, s1) in enumerate(zip(nodes[:-1], nodes[1:])):
        f0, f1 = s0.q - Q, s1.q - Q
        if f0 == 0.0:
            found.append((s0, s1.q > s0.q))
            continue
        if f0 * f1 > 0:
            continue
        # the third point of the start's parabola lies beyond the lower end, toward a fold
        j = k + 2 if s1.q < s0.q else k - 1
        s2 = nodes[j] if 0 <= j < len(nodes) else None
        found.append((_root_between(problem, s0, s1, Q, s2), s1.q > s0.q))
    if nodes[-1].q == Q:
        found.append((nodes[-1], True))
    if not found:
        if not curve.complete and isinstance(curve.error, NoEquilibrium):
            raise NoEquilibrium(f"no equilibrium at Q = {Q:.6g}: the load curve ends early ({curve.message})")
        if not curve.complete:
            raise ConvergenceError(f"no equilibrium found at Q = {Q:.6g} on the traced part: {curve.message}")
        raise NoEquilibrium(_above_the_curve(problem, sols, Q))
    out = [root_solution(problem, sol, stable) for sol, stable in found]
    return sorted(out, key=lambda s: s.a)


def _above_the_curve(problem, sols, Q):
    """The message of a load that a complete curve does not reach; where the curve ends at a bounded profile's
    end (as far as a curve is traced), what it carries there and what to change."""
    text = f"no equilibrium at Q = {Q:.6g} within a in [{sols[0].a:.3g}, {sols[-1].a:.3g}]"
    top, rmax = max(sols, key=lambda s: s.q), problem.profile.r_max
    if Q > top.q and sols[-1].a >= 0.5 * rmax:
        text += (f": the largest load traced is Q = {top.q:.6g} (a = {top.a:.3g}), where the curve reaches "
                 f"{sols[-1].a / rmax:.3g} of the profile's end (r_max = {rmax:.6g}); a smaller load, or a profile "
                 "that extends further")
    return text


def _ends_below(error, Q):
    """Whether a curve stopped by ``error`` holds no equilibrium at Q above its traced loads.

    A NoEquilibrium ends the curve where it stopped. A pushing meniscus ends it at its onset, which the
    trace may not have reached: below the onset's load (the dry load at p0 = 0) the part not traced may
    hold equilibria, above it none, since a pulling meniscus only lowers the load below the dry load at
    its radius, and the dry load rises with the radius.
    """
    if isinstance(error, PushingMeniscus):
        return error.load is not None and Q > error.load
    return isinstance(error, NoEquilibrium)


def near_pulloff(curve, Q):
    """Whether the load Q comes near the lowest load of the curve, where only the refined pull-off decides.

    An unrefined pull-off is the lowest traced point i; the true minimum lies
    between its neighbours and below it. A load above q_i crosses each of
    the pieces [i - 1, i] and [i, i + 1] at most once, with a sign change at
    its ends, wherever the minimum is; below q_i both roots can lie in one
    piece, or none exist. The margin, 1e-3 of the scale of q, is far above the
    error of the traced loads.
    """
    pull = curve.pulloff
    if pull is None:
        return False
    return Q < pull.q + 1e-3 * max(abs(pull.q), pull.error_scales()[QUANTITIES.index("q")])


def _root_between(problem, s0, s1, Q, s2=None):
    """The solve at load Q between two points of the curve whose loads straddle it.

    Newton at the load itself, on the mesh of the end whose load lies nearer Q
    (:func:`_nearer_end`): one solve where a root search takes many. It starts
    where the parabola of q through s0, s1 (and s2, when given) meets Q, and
    again, if that lands on another root, at the end with the higher load: past
    a fold the root lies on that end's branch. A root that Newton misses both
    times is searched for by Brent's method on log a instead.
    """
    # the search shares one discretisation
    near = dict(check=False, stability=False, mesh=_nearer_end(s0, s1, Q).mesh)
    lo, hi = s0.a - _load_margin(s0, s0, s1), s1.a + _load_margin(s1, s0, s1)
    for start in (_interpolated_start(s0, s1, Q, s2), max(s0, s1, key=lambda s: s.q).start()):
        try:
            sol = solve_at(problem, start, **near)
        except CapbemError:
            continue
        if lo <= sol.a <= hi:
            return sol
    return _brent_between(problem, s0, s1, Q)


def _nearer_end(s0, s1, Q):
    """The end of a piece whose load lies nearer Q: the end whose sign of q - Q a change of discretisation
    can flip. Its own mesh keeps it (a refined pull-off 2e-10 below a load whose other end is 1e-4 above
    it: on that other end's mesh the pull-off's radius lay above the load, and Brent found no sign change)."""
    return s0 if abs(s0.q - Q) <= abs(s1.q - Q) else s1


def _load_margin(end, s0, s1):
    """How far beyond ``end`` of the piece [s0, s1] its root may lie: the end's load error over the piece's slope.

    The curve is traced coarser than the roots are solved; a load within an end's error of the end's load
    has a sign there that the coarse value may get wrong, and the root then lies just beyond that end, on
    this piece's branch (the piece beyond shows no sign change, so nothing is counted twice). At most a
    tenth of the piece.
    """
    slope = abs(s1.q - s0.q) / (s1.a - s0.a)
    err = 2.0 * end.error_estimate["q"] * end.error_scales()[QUANTITIES.index("q")]
    return min(err / slope, 0.1 * (s1.a - s0.a)) if slope > 0 else 0.0


def _interpolated_start(s0, s1, Q, s2=None):
    """The start (a, delta, p0) where q meets Q between s0 and s1, interpolated in log a.

    With a third point s2 of the curve, q is the parabola through the three,
    which follows the curve into a fold that a secant would cut across;
    delta and p0 are linear between s0 and s1.
    """
    x0, x1 = s0.start(), s1.start()
    if not min(x0 + x1) > 0:
        return x0
    l0, l1 = math.log(s0.a), math.log(s1.a)
    t = (Q - s0.q) / (s1.q - s0.q)
    if s2 is not None and s2.a > 0:
        t = _parabola_root((0.0, 1.0, (math.log(s2.a) - l0) / (l1 - l0)), (s0.q, s1.q, s2.q), Q, t)
    return tuple(math.exp((1 - t) * math.log(v0) + t * math.log(v1)) for v0, v1 in zip(x0, x1))


def _parabola_root(t, q, Q, fallback):
    """The root in [0, 1] of the parabola through the points (t_k, q_k) minus Q; ``fallback`` if none."""
    t0, t1, t2 = t
    c0, c1, c2 = q
    d01, d12 = (c1 - c0) / (t1 - t0), (c2 - c1) / (t2 - t1)
    A = (d12 - d01) / (t2 - t0)
    B = d01 - A * (t0 + t1)
    C = c0 - Q - t0 * (d01 - A * t1)
    if A == 0.0:
        return fallback
    disc = B * B - 4 * A * C
    if not disc >= 0:
        return fallback
    roots = [(-B + sgn * math.sqrt(disc)) / (2 * A) for sgn in (1.0, -1.0)]
    inside = [r for r in roots if 0.0 <= r <= 1.0]
    return inside[0] if len(inside) == 1 else fallback


def _brent_between(problem, s0, s1, Q):
    """The root of q(a) = Q between s0 and s1 by Brent's method on log a, on the nearer end's mesh."""
    base = _nearer_end(s0, s1, Q)
    seed = base.start()
    near = dict(jacobian=base.state.jacobian, mesh=base.mesh)  # the search shares one discretisation

    def g(log_a):
        return solve_at_radius(problem, math.exp(log_a), seed, **near).q - Q

    # the ends' loads are the curve's: the far end, solved again on the near end's mesh, may lie where that
    # mesh does not resolve it (a narrow meniscus at tol 1e-12, 2e-3 of a wide, on a mesh graded to 1e-1);
    # a failure means the solves lost the sign change of the curve, or Brent stalled
    la = bracketed_root(g, math.log(s0.a), math.log(s1.a), f"the equilibrium at Q = {Q:.6g} between a = {s0.a:.6g} "
                        f"and {s1.a:.6g}", xtol=1e-14, fa=s0.q - Q, fb=s1.q - Q)
    return solve_at_radius(problem, math.exp(la), seed, **near)
