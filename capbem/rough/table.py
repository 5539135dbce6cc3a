"""The single-asperity law of capbem, tabulated once in paper units and interpolated.

A summit is the punch f = r**2 (PowerProfile(1.0): R = L/2) at a fixed
Laplace pressure P0 (Kelvin). Its law q(C) under approach control is the
**retract branch**: the stable equilibrium the summit holds after it has been
pressed in and is pulled back (the largest curve parameter s among the stable
equilibria at C, :mod:`capbem.equilibrium.approach`). That is the branch of
maximum adhesion; with a fold on the contact branch (a soft solid) the retract
branch is the contact piece from the minimum of C(a) upward and the bridge
below it. The bridge ends at its fold (fixed P0: near b = 2 P0, c = -(h_K + 4 P0**2)
for n = 1), below which the summit carries nothing.

Each piece (bridge: from its lower end to the touch-down; contact: from its
lower end up) is interpolated by a not-a-knot cubic spline in u = sqrt(C - C_lo),
C_lo the piece's lower end. The square root removes the singularities of both
ends: at a fold C - C_lo ~ (b - b_fold)**2, at the touch-down C - C_t ~ a**2 with
q - q_t ~ a**3 (Hertz-like), so q, a and b are smooth functions of u. Nodes come
from solves at given b (explicit, :func:`capbem.equilibrium.bridge.bridge_at_radius`)
or a (:func:`capbem.equilibrium.continuation.solve_at_radius`); the table measures
its own error with fresh solves at the midpoints (in s) of every interval and
bisects the intervals whose error exceeds ``tol``, until every midpoint is
within it. The error is relative to max(|q|, |q_touch|), the adhesion scale,
because q crosses zero on the contact branch.
"""

from dataclasses import dataclass
import math

import numpy as np
from scipy.interpolate import CubicSpline

from capbem.calculus.roots import minimise
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.equilibrium.bridge import bridge_at_radius, touchdown
from capbem.equilibrium.continuation import solve_at_radius

__all__ = ["Piece", "LawTable", "build_table"]


@dataclass(frozen=True)
class Piece:
    """One smooth piece of the law: nodes (s, C, q, a, b) ascending in C, splines in u = sqrt(C - c_lo)."""

    branch: str
    s: np.ndarray
    c: np.ndarray
    q: np.ndarray
    a: np.ndarray
    b: np.ndarray

    @property
    def c_lo(self):
        return float(self.c[0])

    @property
    def c_hi(self):
        return float(self.c[-1])

    def splines(self):
        """One not-a-knot CubicSpline in u of the columns (q, a, b): one interval search per evaluation."""
        if np.any(np.diff(self.c) <= 0):
            raise NoEquilibrium(f"the {self.branch} piece of this summit's retract branch is not monotone in the "
                                "approach (a soft solid, whose law has more stable branches): it is not tabulated")
        u = np.sqrt(np.maximum(self.c - self.c[0], 0.0))
        return CubicSpline(u, np.column_stack((self.q, self.a, self.b)))


class LawTable:
    """The tabulated law: ``evaluate(C)`` -> (q, a, b) arrays, zero below ``c_lo``.

    ``error`` is the largest measured relative error at the midpoints,
    ``nodes`` the number of solves in the table, ``midpoints`` the number of
    fresh solves that measured it.
    """

    def __init__(self, pieces, q_scale, error, midpoints, c_max):
        self.pieces = tuple(pieces)
        self.q_scale = q_scale
        self.error = error
        self.midpoints = midpoints
        self.c_max = c_max
        self._splines = [p.splines() for p in self.pieces]

    @property
    def nodes(self):
        return sum(len(p.s) for p in self.pieces)

    @property
    def c_lo(self):
        return self.pieces[0].c_lo

    @property
    def c_touch(self):
        """Where contact begins on the retract branch (the lower end of the contact piece)."""
        return next(p.c_lo for p in self.pieces if p.branch == "contact")

    @property
    def breaks(self):
        """The lower ends of the pieces: where the law is not smooth in C."""
        return tuple(p.c_lo for p in self.pieces)

    def evaluate(self, c):
        """(q, a, b) at approaches ``c`` (paper units), zero below ``c_lo``; C > c_max is refused."""
        c = np.asarray(c, dtype=float)
        if np.any(c > self.c_max * (1 + 1e-12)):
            raise ValueError(f"approach {float(np.max(c)):.6g} beyond the table's end {self.c_max:.6g}")
        out = np.zeros(c.shape + (3,))
        for k, (piece, spl) in enumerate(zip(self.pieces, self._splines)):
            hi = self.pieces[k + 1].c_lo if k + 1 < len(self.pieces) else math.inf
            m = (c >= piece.c_lo) & (c < hi)
            if np.any(m):
                out[m] = spl(np.sqrt(c[m] - piece.c_lo))
        return out[..., 0], out[..., 1], out[..., 2]

    def evaluate_sorted(self, c):
        """As :meth:`evaluate` for ascending ``c``: each piece is a contiguous slice, found by bisection."""
        c = np.asarray(c, dtype=float)
        if c.size and c[-1] > self.c_max * (1 + 1e-12):
            raise ValueError(f"approach {float(c[-1]):.6g} beyond the table's end {self.c_max:.6g}")
        out = np.zeros((c.size, 3))
        ends = np.searchsorted(c, [p.c_lo for p in self.pieces] + [math.inf], side="left")
        for k, (piece, spl) in enumerate(zip(self.pieces, self._splines)):
            i0, i1 = int(ends[k]), int(ends[k + 1])
            if i1 > i0:
                out[i0:i1] = spl(np.sqrt(c[i0:i1] - piece.c_lo))
        return out[:, 0], out[:, 1], out[:, 2]


def _bridge_node(problem, b):
    st = bridge_at_radius(problem, b)
    return (b, st.c, st.q, 0.0, st.b)


def _contact_node(problem, a, seed=None):
    sol = solve_at_radius(problem, a, seed.start() if seed is not None else None)
    return (a, sol.c, sol.q, sol.a, sol.b), sol


def _bridge_range(problem, b_t):
    """(b_lo, b_hi) of the stable bridge: from its fold (or b -> 0) to the touch-down or its first maximum of C."""
    grid = b_t * np.geomspace(1e-9, 1.0, 400)
    cs = []
    for b in grid:
        try:
            cs.append(bridge_at_radius(problem, float(b)).c)
        except NoEquilibrium:
            cs.append(math.nan)
    cs = np.array(cs)
    ok = np.isfinite(cs)
    i0 = int(np.argmax(ok))
    i = i0 + int(np.nanargmin(cs[i0:]))
    if 0 < i < len(grid) - 1 and i > i0:
        b_lo, _ = minimise(lambda b: bridge_at_radius(problem, b).c, grid[i - 1], grid[i + 1],
                           xatol=1e-12 * grid[i + 1])
    else:
        b_lo = grid[i]
    steps = np.diff(cs[i:])
    if np.any(steps[np.isfinite(steps)] < -1e-12 * np.nanmax(np.abs(cs))):
        raise NoEquilibrium("the bridge of this summit folds before it touches down (a very soft solid): "
                            "its retract branch is not tabulated")
    return float(b_lo), b_t


def _contact_start(problem, b_t, a_hi):
    """The contact radius where C(a) is least (1e-4 b_t when C rises from the touch-down)."""
    grid = np.geomspace(1e-4 * b_t, a_hi, 60)
    seed, cs = None, []
    for a in grid:
        (_, c, _, _, _), seed = _contact_node(problem, float(a), seed)
        cs.append(c)
    i = int(np.argmin(cs))
    if i == 0:
        return float(grid[0]), False
    if i == len(grid) - 1:
        raise NoEquilibrium(f"the contact branch of this summit (K = {problem.K:.6g}, P0 = {problem.P0:.6g}) still "
                            f"falls in approach at a = {grid[-1]:.6g}, the end of its search (a very soft solid): "
                            "its retract branch is not tabulated")
    a_m, _ = minimise(lambda a: _contact_node(problem, a)[0][1], grid[max(i - 1, 0)], grid[i + 1],
                      xatol=1e-10 * grid[i + 1])
    return float(a_m), True


def _contact_top(problem, a0, c_max):
    """A contact radius whose approach passes c_max."""
    a, seed = a0, None
    while True:
        node, seed = _contact_node(problem, a, seed)
        if node[1] > c_max:
            return a
        a *= 1.5
        if a > 0.5 * problem.profile.r_max:
            raise NoEquilibrium(f"the approach {c_max:.6g} is not reached on the contact branch")


def _nodes(problem, branch, s_grid):
    out, seed = [], None
    for s in s_grid:
        if branch == "bridge":
            out.append(_bridge_node(problem, float(s)))
        else:
            node, seed = _contact_node(problem, float(s), seed)
            out.append(node)
    return out


def _piece(branch, nodes):
    arr = np.array(sorted(nodes, key=lambda n: n[0]))
    return Piece(branch, *(arr[:, k].copy() for k in range(5)))


def _refine(problem, branch, nodes, q_scale, tol, max_rounds=12):
    """Bisect intervals (in s) until the spline's error at every midpoint is below tol; (piece, error, count)."""
    count = 0
    for _ in range(max_rounds):
        piece = _piece(branch, nodes)
        spline = piece.splines()
        s = piece.s
        mids = np.where(s[:-1] > 0, np.sqrt(np.abs(s[:-1] * s[1:])), 0.5 * (s[:-1] + s[1:]))
        fresh = _nodes(problem, branch, mids)
        count += len(fresh)
        c = np.array([n[1] for n in fresh])
        q = np.array([n[2] for n in fresh])
        err = np.abs(spline(np.sqrt(np.maximum(c - piece.c_lo, 0.0)))[:, 0] - q) / np.maximum(np.abs(q), q_scale)
        bad = err > tol
        if not np.any(bad):
            return piece, float(np.max(err)), count
        nodes = nodes + [n for n, b in zip(fresh, bad) if b]
    raise ConvergenceError(f"the {branch} table did not reach {tol:g} after {max_rounds} bisections "
                           f"(worst midpoint error {float(np.max(err)):.3g})")


def build_table(problem, c_max, tol=1e-6, nodes=24):
    """The retract-branch law q(C) of ``problem`` (power n = 1, fixed P0) from its lower end up to ``c_max``.

    ``tol`` bounds the measured midpoint error of q relative to max(|q|, |q_touch|).
    """
    if problem.P0 is None:
        raise ValueError("the asperity law is tabulated at a fixed Laplace pressure (Kelvin)")
    touch = touchdown(problem)
    b_lo, b_t = _bridge_range(problem, touch.b)
    q_scale = abs(touch.q)
    a0, folded = _contact_start(problem, b_t, max(10 * b_t, 1e-3))
    a_hi = _contact_top(problem, a0, c_max)
    # bridge nodes dense toward both ends (the fold and the touch-down)
    t = 0.5 - 0.5 * np.cos(np.linspace(0.0, math.pi, nodes))
    bridge, e1, m1 = _refine(problem, "bridge", _nodes(problem, "bridge", b_lo + (b_t - b_lo) * t), q_scale, tol)
    # a = 0+ (C - C(0) ~ a**2 is below rounding at 1e-6 b_t); the simplified contact starts below the
    # rigid touch-down C = 0, so the retract branch leaves it there for the bridge
    grid = np.geomspace(a0, a_hi, 2 * nodes) if folded else np.r_[1e-6 * b_t, np.geomspace(1e-3 * b_t, a_hi, 2 * nodes)]
    contact, e2, m2 = _refine(problem, "contact", _nodes(problem, "contact", grid), q_scale, tol)
    if starts_below_touchdown(bridge, contact):
        bridge = _cut_bridge(problem, bridge, contact.c_lo, q_scale, tol)
    return LawTable((bridge, contact), q_scale, max(e1, e2), m1 + m2, contact.c_hi)


def starts_below_touchdown(bridge, contact):
    """Whether the contact piece starts below the bridge's end beyond rounding: the retract branch then cuts the bridge."""
    return contact.c_lo < bridge.c_hi - 1e-12 * abs(bridge.c_hi)


def _cut_bridge(problem, bridge, c_cut, q_scale, tol):
    """The bridge piece below c_cut (the retract branch leaves the contact there)."""
    from capbem.calculus.roots import find_root

    if c_cut <= bridge.c_lo:
        raise NoEquilibrium(f"the contact branch of this summit starts at C = {c_cut:.6g}, below its bridge's lower "
                            f"end C = {bridge.c_lo:.6g} (a very soft solid): its retract branch is not tabulated")
    try:
        b_cut = find_root(lambda b: bridge_at_radius(problem, b).c - c_cut, bridge.s[0], bridge.s[-1],
                          xtol=1e-15 * bridge.s[-1])
    except ValueError:
        raise NoEquilibrium(f"the contact branch of this summit starts at C = {c_cut:.6g}, where its bridge "
                            f"(C from {bridge.c_lo:.6g} to {bridge.c_hi:.6g}) does not cross it (a soft solid): its "
                            "retract branch is not tabulated") from None
    keep = [tuple(row) for row in np.column_stack([bridge.s, bridge.c, bridge.q, bridge.a, bridge.b])
            if row[0] < b_cut]
    piece, _, _ = _refine(problem, "bridge", keep + [_bridge_node(problem, b_cut)], q_scale, tol)
    return piece
