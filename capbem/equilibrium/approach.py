"""The force-approach curve: the separated bridge and the contact branch as one curve.

One parameter s runs along the whole curve: s = b - b_touch <= 0 on the
bridge (a = 0, traced in the meniscus radius b) and s = a >= 0 on the contact
branch (traced in the contact radius, as every load curve is). Both meet at
s = 0, the touch-down, where the lifted surface touches the apex; there the
contact branch starts at a = 0+ with the same c, q, b and p0.

A control is a function Z(s) along the curve: the approach Z = c, or, for a
punch on a spring of dimensionless stiffness k whose base is at Z, Z = c + q/k
(the spring force k (Z - c) balances the load q). The equilibria at a given
Z are the roots of Z(s) = Z, and with the energy E = W(a, c) + k (Z - c)**2 / 2
an equilibrium is stable where dZ/ds > 0: its Hessian determinant is
-W_ac (dq/ds + k dc/ds), and -W_ac > 0 on both branches (a deep contact and a
long bridge are stable under approach control). Stability therefore changes
only at the extrema of Z(s), the folds, where the punch jumps. k -> infinity
is approach control (dc/ds > 0), k -> 0 load control (dq/ds > 0, the sign
the load curves of :mod:`capbem.equilibrium.continuation` use).
"""

from dataclasses import dataclass, field
import math

import numpy as np

from capbem.calculus.roots import find_root
from capbem.errors import NoEquilibrium
from capbem.equilibrium.bridge import bridge_at_radius, bridge_errors, bridge_estimate, touchdown
from capbem.equilibrium.continuation import solve_at_radius
from capbem.equilibrium.folds import curve_folds, position
from capbem.equilibrium.rootsolve import root_solution
from capbem.equilibrium.ladder import Solution
from capbem.model.meniscus import start as meniscus_start

__all__ = ["CurvePoint", "ApproachCurve", "trace_approach", "equilibria_at_position", "equilibria_at_approach",
           "as_solution", "rupture_distance", "state_on_piece"]


@dataclass(frozen=True)
class CurvePoint:
    """One equilibrium on the force-approach curve, dimensionless."""

    s: float
    branch: str  # "bridge" or "contact"
    a: float
    b: float
    p0: float
    c: float
    q: float
    volume: float
    h_b: float
    # relative estimates, as a solve's: a contact point's solve's, a bridge point's its rounding (bridge_estimate)
    error_estimate: dict = field(default_factory=dict, compare=False)
    solution: object = field(default=None, repr=False, compare=False)
    # absolute error estimates (a, b, p0, c, q, ...): a contact point's at its contact radius (its relative
    # error_estimate times the scales it is relative to), a bridge point's the rounding of its closed forms
    errors: dict = field(default_factory=dict, compare=False)

    @property
    def thin_gap_ratio(self):
        """h(b)/b, which the thin-gap Laplace law (1.2) assumes small."""
        return self.h_b / self.b if self.b > 0 else 0.0

    def position(self, stiffness=None):
        """The control Z: the approach c, or the spring's base position c + q/k."""
        return position(self.c, self.q, stiffness)


def rupture_distance(problem):
    """The separation at which a pendular bridge of volume V breaks, Lian, Thornton & Adams (1993).

    D_rup = (1 + theta/2) V**(1/3), theta in radians; None for a fixed Laplace
    pressure, whose bridge ends where its meniscus radius vanishes.
    """
    if problem.V is None:
        return None
    theta = math.acos(min(1.0, max(-1.0, problem.cos_theta)))
    return (1.0 + 0.5 * theta) * problem.V ** (1.0 / 3.0)


def _bridge_point(problem, b, b_touch):
    st = bridge_at_radius(problem, b, whole_lift=True)  # without outer deformation: meets the simplified contact
    errors = bridge_errors(problem, st)
    return CurvePoint(s=b - b_touch, branch="bridge", a=0.0, b=st.b, p0=st.p0, c=st.c, q=st.q, volume=st.volume,
                      h_b=st.h_b, error_estimate=bridge_estimate(st, errors), solution=st, errors=errors)


def _contact_point(problem, a, seed=None):
    return _point_of(solve_at_radius(problem, a, _seed_start(seed, a) if seed is not None else None))


def _seed_start(seed, a):
    """The start (a, b/a - 1, p0) at contact radius a from the nearby contact state ``seed``: its width b - a.

    Toward the touch-down b tends to b_touch while b/a - 1 grows as 1/a: the seed's b/a - 1 at 1e-3 of its
    radius (the touch-down's probe) put b 1e3 times short, where the simplified gap of a steep punch (n = 3 to
    5.7) is 1e-18 to 1e-27 of what Laplace's law needs; its ratio minus 1 rounded to -1, with no logarithm
    ("the residuals at the start are not finite", 5 of 360 hunt draws). Deeper in, the width narrows.
    """
    return meniscus_start(a, a + (seed.b - seed.a), seed.p0)


def _point_of(sol):
    """The contact CurvePoint of a Solution."""
    return CurvePoint(s=sol.a, branch="contact", a=sol.a, b=sol.b, p0=sol.p0, c=sol.c, q=sol.q,
                      volume=sol.volume, h_b=sol.state.h_b, error_estimate=sol.error_estimate, solution=sol,
                      errors=sol.absolute_errors())


@dataclass(frozen=True)
class ApproachCurve:
    """The traced curve, ascending in s, with its folds for one control.

    ``points`` are CurvePoints ascending in s; ``folds`` the refined extrema of
    Z(s) (ascending in s); ``touch`` the touch-down point; ``s_min`` the start
    of the curve (the rupture of a fixed-volume bridge, or b -> 0 at a fixed
    Laplace pressure); ``stiffness`` the spring (None: approach control).
    """

    problem: object
    points: tuple
    folds: tuple
    touch: object
    stiffness: object = None
    ruptured_at: object = None
    # (problem, a, seed) -> contact CurvePoint; None: a fresh BEM solve (a fit may pass an interpolant)
    contact_at: object = field(default=None, repr=False, compare=False)

    def position(self, pt):
        return pt.position(self.stiffness)

    def solved_point(self, sol):
        """The contact CurvePoint of a BEM Solution (a located extremum's)."""
        return _point_of(sol)

    def nodes(self):
        """Points and folds together, ascending in s: the ends of the monotone pieces of Z (a point that is
        also a fold, the touch-down at a corner of Z, once)."""
        folds = {id(f) for f in self.folds}
        return sorted([p for p in self.points if id(p) not in folds] + list(self.folds), key=lambda p: p.s)

    def point_at(self, s, seed=None):
        """A fresh solve at the curve parameter s."""
        if s <= 0:
            return _bridge_point(self.problem, self.touch.b + s, self.touch.b)
        return (self.contact_at or _contact_point)(self.problem, s, seed)

    def stable_between(self, p, q):
        """Whether the monotone piece between nodes p and q (p.s < q.s) is stable: Z rises along s."""
        return bool(self.position(q) > self.position(p))

    def pieces(self):
        """The monotone pieces of Z(s): (nodes, stable), split at the folds, ascending in s."""
        nodes = self.nodes()
        cuts = [0] + [i for i, p in enumerate(nodes) if any(p is f for f in self.folds)] + [len(nodes) - 1]
        out = []
        for i, j in zip(cuts[:-1], cuts[1:]):
            if j > i:
                out.append((tuple(nodes[i:j + 1]), self.stable_between(nodes[i], nodes[j])))
        return out


def _bridge_points(problem, touch, samples=400):
    """Bridge points from the rupture (fixed V) or a vanishing meniscus (fixed P0) to the touch-down."""
    d_rup = rupture_distance(problem)
    b_t = touch.b
    # dense near the touch-down, where c and q change fastest with b, and on to b -> 0 (to 1e-9 b_t), where a
    # fixed-P0 bridge starts at the Kelvin gap: the first grid alone stopped at 0.04 b_t, short of it by f(b)
    grid = b_t * (1.0 - np.geomspace(1e-7, 1.0, samples)[:-1])
    grid = np.concatenate([grid, np.geomspace(grid[-1], 1e-9 * b_t, 60)[1:]])
    pts = []
    for b in grid:
        try:
            pt = _bridge_point(problem, float(b), b_t)
        except NoEquilibrium:
            break
        pts.append(pt)
        if d_rup is not None and pt.c < -d_rup:
            break
    pts = pts[::-1]
    ruptured = None
    if d_rup is not None and len(pts) > 1 and pts[0].c < -d_rup:
        ruptured = _rupture_point(problem, pts[0], pts[1], d_rup, b_t)
        pts = [ruptured] + pts[1:]
    return pts, ruptured


def _thinned(points, count):
    """About ``count`` of the points, evenly spaced in arc length of the normalised (c, q) curve."""
    if len(points) <= count:
        return list(points)
    c = np.array([p.c for p in points])
    q = np.array([p.q for p in points])
    span = lambda x: (x - x.min()) / max(np.ptp(x), 1e-300)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(span(c)), np.diff(span(q))))])
    keep = sorted({int(np.searchsorted(arc, t)) for t in np.linspace(0.0, arc[-1], count)} | {0, len(points) - 1})
    return [points[i] for i in keep if i < len(points)]


def _rupture_point(problem, outer, inner, d_rup, b_t):
    b = find_root(lambda x: bridge_at_radius(problem, x, whole_lift=True).c + d_rup, outer.b, inner.b, xtol=1e-15 * inner.b)
    return _bridge_point(problem, b, b_t)


def _contact_points(problem, touch, z_hi, stiffness, samples, contact_at=_contact_point):
    """Contact points from a vanishing contact until the control rises past z_hi beyond its minimum."""
    a = 1e-4 * touch.b
    ratio = 10.0 ** (1.0 / max(4, samples // 6))
    pts, seed = [], None
    rmax = problem.profile.r_max
    while True:
        pt = contact_at(problem, a, seed)
        seed = pt.solution
        pts.append(pt)
        z = [p.position(stiffness) for p in pts]
        # a deep contact is stable: Z(a) has at most one minimum, and past it only rises
        if len(pts) > 3 and z[-1] > z_hi and z[-1] > z[-2] and len(pts) - 1 > int(np.argmin(z)) + 1:
            return pts
        a *= ratio
        if a >= 0.5 * rmax or len(pts) > 40 * samples:
            raise NoEquilibrium(f"the position {z_hi:.6g} is not reached before the contact radius "
                                f"reaches {a:.6g} (profile r_max = {rmax:.6g}; contact states are traced to "
                                "half of it): a smaller approach, or a profile that extends further")


def _refined(problem, pts, stiffness, samples, contact_at=_contact_point):
    """The contact points with more inserted where Z or q moves by more than 1/samples of its span."""
    z = np.array([p.position(stiffness) for p in pts])
    q = np.array([p.q for p in pts])
    steps = np.maximum(np.abs(np.diff(z)) / max(np.ptp(z), 1e-300), np.abs(np.diff(q)) / max(np.ptp(q), 1e-300))
    out = [pts[0]]
    for k, step in enumerate(steps):
        extra = min(int(math.ceil(step * samples)) - 1, 30)
        for a in np.geomspace(pts[k].a, pts[k + 1].a, extra + 2)[1:-1]:
            out.append(contact_at(problem, float(a), out[-1].solution))
        out.append(pts[k + 1])
    return out


def trace_approach(problem, z_hi, stiffness=None, samples=60, contact_at=None):
    """The force-approach curve from its far end up to where the control Z passes z_hi, folds refined.

    The bridge is walked densely in b (it is explicit) and thinned to about
    ``samples`` points after its folds are found; the contact branch is
    traced in a, ``samples // 6`` points per decade. ``contact_at(problem, a,
    seed)`` gives a contact CurvePoint instead of a fresh solve (None: solve).
    """
    touch_state = touchdown(problem, whole_lift=True)
    touch = _bridge_point(problem, touch_state.b, touch_state.b)
    bridge, ruptured = _bridge_points(problem, touch)
    at = contact_at or _contact_point
    contact = _refined(problem, _contact_points(problem, touch, z_hi, stiffness, samples, at), stiffness, samples, at)
    dense = tuple(bridge[:-1]) + (touch,) + tuple(contact)
    curve = ApproachCurve(problem, dense, (), touch, stiffness, ruptured, contact_at)
    folds = curve_folds(curve, dense)
    kept = tuple(_thinned(bridge[:-1], samples)) + (touch,) + tuple(contact)
    return ApproachCurve(problem, kept, folds, touch, stiffness, ruptured, contact_at)


def equilibria_at_approach(problem, samples=60):
    """Every equilibrium at the approach (or spring base position) ``problem.value``, ascending in s.

    Returns Solutions: a bridge as a Solution with a = 0 and F_a = -q (its dry
    load is 0); each flagged stable under the problem's control. A contact
    state is re-solved with its residuals re-checked and the error of its
    approach propagated into a (as a load control propagates the load's).
    """
    curve = trace_approach(problem, problem.value, problem.stiffness, samples)
    return [as_solution(problem, pt, stable) for pt, stable in equilibria_at_position(curve, problem.value)]


def as_solution(problem, pt, stable):
    """A CurvePoint as a Solution, flagged with its stability under the approach or spring control."""
    if pt.branch == "contact":
        return root_solution(problem, pt.solution, stable, "C", problem.stiffness)
    return Solution(a=0.0, b=pt.b, p0=pt.p0, c=pt.c, q=pt.q, fa=-pt.q, volume=pt.volume, stable=stable,
                    error_estimate=dict(pt.error_estimate), residuals={}, rings=0, degree=0, iterations=0, history=(),
                    state=pt.solution, problem=problem)


def state_on_piece(curve, p, q, target, xtol=None):
    """The state where Z = target between nodes p and q of one monotone stretch of the curve.

    A fresh root in s: on the bridge (s <= 0) Z is explicit in b, in contact each
    evaluation is a solve seeded from the bracketing contact node; the nodes' own
    Z values bracket it, so the ends cost no solve. When a node is the root itself
    to rounding (its Z on the target's side of the bracket), the re-solved end is
    the answer. ``xtol`` (default 1e-14 |s|) is the root's tolerance in s.
    """
    (p, zp), (q, zq) = sorted(((p, curve.position(p) - target), (q, curve.position(q) - target)),
                              key=lambda item: item[0].s)
    seed = next((n.solution for n in (p, q) if n.branch == "contact"), None)
    solved = {}

    def g(s):
        if s not in solved:
            solved[s] = curve.point_at(s, seed)
        return curve.position(solved[s]) - target

    if zp == 0.0 or zq == 0.0 or (zp > 0) == (zq > 0):
        zp, zq = g(p.s), g(q.s)
        if zp == 0.0 or zq == 0.0 or (zp > 0) == (zq > 0):
            return solved[p.s] if abs(zp) <= abs(zq) else solved[q.s]
    xtol = 1e-14 * max(abs(p.s), abs(q.s), 1e-300) if xtol is None else xtol
    s = find_root(g, p.s, q.s, xtol=xtol, fa=zp, fb=zq)
    return solved[s] if s in solved else curve.point_at(s, seed)


def equilibria_at_position(curve, target, nodes=None):
    """Every equilibrium at control value ``target``, ascending in s, each as (CurvePoint, stable).

    ``nodes`` (ascending in s) restricts the search to part of the curve, e.g. one monotone piece.
    """
    nodes = curve.nodes() if nodes is None else list(nodes)
    found = []
    for p, q in zip(nodes[:-1], nodes[1:]):
        zp, zq = curve.position(p) - target, curve.position(q) - target
        if zp == 0.0:
            found.append((p, curve.stable_between(p, q)))
        elif zp * zq < 0:
            found.append((state_on_piece(curve, p, q, target), curve.stable_between(p, q)))
    if nodes and curve.position(nodes[-1]) == target:
        found.append((nodes[-1], curve.stable_between(nodes[-2], nodes[-1])))
    if not found:
        raise NoEquilibrium(f"no equilibrium at position {target:.6g} on the traced curve "
                            f"[{curve.position(nodes[0]):.6g}, {curve.position(nodes[-1]):.6g}]")
    return found
