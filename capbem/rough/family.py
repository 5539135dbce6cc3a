"""The asperity law over its Kelvin parameter: one table for every summit radius, modulus and humidity.

A summit f = r**2 (paper units, L = 2R) at a fixed Laplace pressure P0 sees only
h_K = 2 K cos(theta) / P0 and P0 (the azimuthal curvature is off), and r -> l r,
C -> l**2 C, p -> l p maps its solutions onto solutions
(``tests/test_rough.py::test_the_law_obeys_the_hertz_similarity``). Its law is
therefore a one-parameter family,

    q(C; K, P0) = l**3 Q(C / l**2; m),   l**2 = h_K / H_REF,   m = P0 / sqrt(h_K),

in the Kelvin parameter m, a Tabor parameter (m**2 = 2 mu**3 / pi**2, with
mu**3 = R w**2 / (E***2 h_K**3) and w = 2 sigma cos(theta)). Q is the law of the
reference summit whose Kelvin gap is H_REF.

A :class:`LawFamily` holds Q at nodes m_k, each solved on one shared parameter
grid: the bridge at b = b_lo + t (b_t - b_lo) (from its fold to the touch-down),
the contact at a = g b_t. At fixed t or g the state (C, q / q_t, a, b) is smooth
in ln m, so the law at any m in range is Lagrange interpolation in ln m (the
``STENCIL`` nearest nodes) of those columns and of ln q_t, made into the 1-D
splines of :mod:`capbem.rough.table`. Its error is measured as a 1-D table's
is: at m halfway between neighbouring nodes, fresh solves at the midpoints of
the parameter grid against the interpolated law, relative to max(|q|, |q_t|).
Intervals of ln m whose error exceeds ``tol`` are bisected (a new node), and
the intervals whose stencil changed are measured again.

The family covers laws whose contact branch rises from the touch-down (C(a)
increasing); a node whose contact branch folds (a soft solid, large m) is a
NoEquilibrium naming m.
"""

from dataclasses import dataclass
import math

import numpy as np
from scipy.interpolate import CubicSpline

from capbem.calculus.roots import find_root, minimise
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.equilibrium.bridge import bridge_at_radius, touchdown
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.rough.table import (LawTable, Piece, _bridge_range, _contact_top, _nodes, _refine,
                                starts_below_touchdown)

__all__ = ["H_REF", "STENCIL", "LawFamily", "kelvin_parameter", "reference_problem", "build_family"]

#: The Kelvin gap of the reference summit, paper units (about a nanometre gap under a micrometre summit).
H_REF = 1e-3
#: Nodes of the Lagrange interpolation in ln m.
STENCIL = 8
#: The layout of :meth:`LawFamily.to_arrays` (a stored family of another format is refused).
FORMAT = 1
_SPACING = 0.25  # the starting node spacing in ln m
_FINEST = 1e-3   # bisection stops below this spacing in ln m
_G_FIRST = 1e-6  # the first contact node, a = 1e-6 b_t: C - C(0) ~ a**2 is below rounding there


def kelvin_parameter(K, P0, cos_theta=1.0):
    """(m, l**2): the Kelvin parameter P0 / sqrt(h_K) and the length scale squared h_K / H_REF, paper units."""
    h_k = 2.0 * K * cos_theta / P0
    return P0 / math.sqrt(h_k), h_k / H_REF


def reference_problem(m, outer_deformation=True):
    """The reference summit at Kelvin parameter m: f = r**2, h_K = H_REF, cos(theta) = 1, approach control."""
    P0 = m * math.sqrt(H_REF)
    return Problem(PowerProfile(1.0), "C", 0.0, K=0.5 * P0 * H_REF, P0=P0, cos_theta=1.0,
                   effects=Effects(outer_deformation=outer_deformation), numerics=Numerics(tol=1e-10))


@dataclass(frozen=True)
class Grid:
    """The shared parameter grid: bridge t in [0, 1], contact g = a / b_t (ascending), and the reach c_cap."""

    outer_deformation: bool
    t: np.ndarray
    g: np.ndarray
    c_cap: float

    def problem(self, x):
        return reference_problem(math.exp(x), self.outer_deformation)


@dataclass(frozen=True)
class Node:
    """The reference law at ln m = x on the grid: columns (C - C_fold, q / q_t, a, b) of bridge and contact, ln q_t.

    The approach is kept from the fold's, C_fold, which :meth:`LawFamily.reference_table` solves afresh:
    the splines' coordinate sqrt(C - C_lo) needs C_lo to about 1e-15 (an error d in it moves u by d / 2u).
    """

    x: float
    log_q_t: float
    bridge: np.ndarray
    contact: np.ndarray


def _ends(problem):
    touch = touchdown(problem)
    b_lo, b_t = _bridge_range(problem, touch.b)
    return b_lo, b_t, abs(touch.q)


def _columns(problem, branch, s, q_t):
    rows = np.array(_nodes(problem, branch, s))
    return np.column_stack((rows[:, 1], rows[:, 2] / q_t, rows[:, 3], rows[:, 4]))


def fold(problem, b_guess):
    """(b, C) of the bridge's fold (its least approach) within 1e-3 of b_guess, solved afresh."""
    lo, hi = b_guess * (1 - 1e-3), b_guess * (1 + 1e-3)
    b, c = minimise(lambda v: bridge_at_radius(problem, v).c, lo, hi, xatol=1e-12 * hi)
    if not lo < b < hi:
        raise ConvergenceError(f"the bridge's fold left the bracket [{lo:.6g}, {hi:.6g}] around the interpolated "
                               f"fold radius (Kelvin parameter m = {problem.P0 / math.sqrt(H_REF):.6g})")
    return b, c


def _solve(grid, x, t, g):
    problem = grid.problem(x)
    b_lo, b_t, q_t = _ends(problem)
    c_fold = bridge_at_radius(problem, b_lo).c
    bridge = _columns(problem, "bridge", b_lo + t * (b_t - b_lo), q_t) - [c_fold, 0, 0, 0]
    contact = _columns(problem, "contact", g * b_t, q_t) - [c_fold, 0, 0, 0]
    if np.any(np.diff(contact[:, 0]) <= 0):
        raise NoEquilibrium(f"the contact branch folds at the Kelvin parameter m = {math.exp(x):.6g} (a soft "
                            "solid): the family covers contact branches that rise from the touch-down")
    return q_t, c_fold, bridge, contact


def node_task(grid, x):
    """The node at ln m = x (a task for ``map_tasks``)."""
    q_t, c_fold, bridge, contact = _solve(grid, x, grid.t, grid.g)
    if contact[-1, 0] + c_fold < grid.c_cap:
        raise NoEquilibrium(f"at m = {math.exp(x):.6g} the contact grid ends at C = {contact[-1, 0]:.6g}, "
                            f"short of the reach {grid.c_cap:.6g}")
    return Node(x, math.log(q_t), bridge, contact)


def check_task(family, x):
    """(x, error, solves): the family at ln m = x against fresh solves at the grid's midpoints (a task)."""
    grid = family.grid
    t_mid, g_mid = 0.5 * (grid.t[:-1] + grid.t[1:]), np.sqrt(grid.g[:-1] * grid.g[1:])
    # the midpoints, and two points nearer the fold than the first node
    t_mid = np.r_[grid.t[1] * np.array([1e-4, 1e-2]), t_mid]
    q_t, c_fold, bridge, contact = _solve(grid, x, t_mid, g_mid)
    try:
        table = family.reference_table(math.exp(x))
    except (NoEquilibrium, ConvergenceError):  # the interpolant is too coarse to be a law here: bisect
        return x, math.inf, len(t_mid) + len(g_mid)
    bridge, contact = bridge + [c_fold, 0, 0, 0], contact + [c_fold, 0, 0, 0]
    # on the retract branch: the bridge below the contact's start (the simplified law leaves its bridge
    # there), the contact within the reach
    fresh = np.vstack((bridge[bridge[:, 0] < table.c_touch], contact[contact[:, 0] <= grid.c_cap]))
    c, q = fresh[:, 0], fresh[:, 1] * q_t
    err = np.abs(table.evaluate(c)[0] - q) / np.maximum(np.abs(q), q_t)
    return x, float(np.max(err)), len(t_mid) + len(g_mid)


def _lagrange(xs, x):
    """The Lagrange weights of the nodes xs at x."""
    w = np.ones(len(xs))
    for i in range(len(xs)):
        for j in range(len(xs)):
            if j != i:
                w[i] *= (x - xs[j]) / (xs[i] - xs[j])
    return w


def _cut(piece, c_cut):
    """The bridge piece below c_cut, ended by its point at c_cut (cubic spline of its columns in b)."""
    spline = CubicSpline(piece.s, np.column_stack((piece.c, piece.q, piece.a, piece.b)))
    j = int(np.searchsorted(piece.c, c_cut))
    if j == 0:
        raise NoEquilibrium(f"the contact branch starts at C = {c_cut:.6g}, below its bridge's lower end "
                            f"C = {piece.c_lo:.6g} (a very soft solid): its retract branch is not tabulated")
    s = find_root(lambda v: float(spline(v)[0]) - c_cut, piece.s[j - 1], piece.s[j], xtol=1e-15 * piece.s[j])
    end = spline(s)
    cols = [np.r_[getattr(piece, k)[:j], v] for k, v in zip(("s", "c", "q", "a", "b"), (s, c_cut, *end[1:]))]
    return Piece("bridge", *cols)


class LawFamily:
    """The reference law Q(C; m) over m in [m_lo, m_hi] (module docstring); ``table`` gives a summit's law.

    ``errors`` holds the measured error of every interval between nodes
    (keyed by the interval and the stencil that interpolates it); ``error`` is
    the largest, ``midpoints`` the number of fresh check solves.
    """

    def __init__(self, grid, nodes, errors=None, midpoints=0):
        self.grid = grid
        self.nodes = tuple(sorted(nodes, key=lambda n: n.x))
        self.x = np.array([n.x for n in self.nodes])
        self._bridge = np.stack([n.bridge for n in self.nodes])
        self._contact = np.stack([n.contact for n in self.nodes])
        self._log_q_t = np.array([n.log_q_t for n in self.nodes])
        self.errors = dict(errors or {})
        self.midpoints = midpoints
        self.seconds = 0.0  # the build's wall time, set by whoever timed it

    @property
    def m_lo(self):
        return math.exp(self.x[0])

    @property
    def m_hi(self):
        return math.exp(self.x[-1])

    @property
    def error(self):
        return max(self.errors.values()) if self.errors else math.inf

    def covers(self, m, c_ref):
        return self.m_lo * (1 - 1e-12) <= m <= self.m_hi * (1 + 1e-12) and c_ref <= self.grid.c_cap

    def stencil(self, x):
        """The indices of the STENCIL nodes that interpolate at ln m = x (the nearest, one-sided at the ends)."""
        n = len(self.x)
        i = int(np.searchsorted(self.x, x)) - STENCIL // 2
        i = min(max(i, 0), n - STENCIL)
        return np.arange(i, i + STENCIL)

    def reference_table(self, m):
        """The LawTable of the reference summit at Kelvin parameter m (paper units of that summit)."""
        x = math.log(m)
        if not self.x[0] - 1e-12 <= x <= self.x[-1] + 1e-12:
            raise ValueError(f"the Kelvin parameter {m:.6g} is outside the family's [{self.m_lo:.6g}, {self.m_hi:.6g}]")
        idx = self.stencil(x)
        w = _lagrange(self.x[idx], x)
        q_t = math.exp(float(w @ self._log_q_t[idx]))
        bridge_cols = np.tensordot(w, self._bridge[idx], axes=1)
        b_fold, c_fold = fold(self.grid.problem(x), bridge_cols[0, 3])
        bridge_cols[0, 0], bridge_cols[0, 3] = 0.0, b_fold
        pieces = []
        for branch, cols in (("bridge", bridge_cols), ("contact", np.tensordot(w, self._contact[idx], axes=1))):
            c, q, a, b = cols.T
            pieces.append(Piece(branch, b if branch == "bridge" else a, c_fold + c, q * q_t, a, b))
        bridge, contact = pieces
        if starts_below_touchdown(bridge, contact):
            bridge = _cut(bridge, contact.c_lo)
        return LawTable((bridge, contact), q_t, self.error, self.midpoints, self.grid.c_cap)

    def to_arrays(self):
        """The family as plain arrays (numpy.savez); :meth:`from_arrays` gives it back, bit for bit."""
        keys = list(self.errors)
        return {"format": np.array(FORMAT), "outer_deformation": np.array(self.grid.outer_deformation),
                "t": self.grid.t, "g": self.grid.g, "c_cap": np.array(self.grid.c_cap), "x": self.x,
                "log_q_t": self._log_q_t, "bridge": self._bridge, "contact": self._contact,
                "interval": np.array([k[:2] for k in keys]), "stencil": np.array([k[2] for k in keys]),
                "error": np.array([self.errors[k] for k in keys]), "midpoints": np.array(self.midpoints)}

    @classmethod
    def from_arrays(cls, arrays):
        """The family of :meth:`to_arrays`; a ValueError names what is missing or of another format."""
        missing = {"format", "t", "g", "x", "bridge", "contact", "error"} - set(arrays)
        if missing:
            raise ValueError(f"not a law family: {', '.join(sorted(missing))} missing")
        if int(arrays["format"]) != FORMAT:
            raise ValueError(f"a law family of format {int(arrays['format'])}, this capbem reads format {FORMAT}")
        grid = Grid(bool(arrays["outer_deformation"]), np.array(arrays["t"]), np.array(arrays["g"]),
                    float(arrays["c_cap"]))
        nodes = [Node(float(x), float(lq), np.array(b), np.array(c))
                 for x, lq, b, c in zip(arrays["x"], arrays["log_q_t"], arrays["bridge"], arrays["contact"])]
        errors = {(float(lo), float(hi), tuple(float(v) for v in st)): float(e)
                  for (lo, hi), st, e in zip(arrays["interval"], arrays["stencil"], arrays["error"])}
        return cls(grid, nodes, errors, int(arrays["midpoints"]))

    def table(self, K, P0, cos_theta=1.0):
        """The LawTable of the summit (K, P0, cos theta) in its own paper units, by the similarity."""
        m, l2 = kelvin_parameter(K, P0, cos_theta)
        ref = self.reference_table(m)
        lam = math.sqrt(l2)
        pieces = [Piece(p.branch, lam * p.s, l2 * p.c, lam ** 3 * p.q, lam * p.a, lam * p.b) for p in ref.pieces]
        return LawTable(pieces, lam ** 3 * ref.q_scale, ref.error, ref.midpoints, l2 * ref.c_max)


def _merge(base, extra):
    """base with the points of extra that lie farther than a third of base's local spacing from it."""
    base = np.sort(base)
    out = list(base)
    for v in extra:
        j = int(np.clip(np.searchsorted(base, v), 1, len(base) - 1))
        if min(abs(v - base[j - 1]), abs(base[j] - v)) > (base[j] - base[j - 1]) / 3:
            out.append(v)
    return np.unique(out)


def _end_grid(outer_deformation, m, c_cap, tol):
    """(t, g): the 1-D table's refined parameter grids of the bridge and the contact at m."""
    problem = reference_problem(m, outer_deformation)
    b_lo, b_t, q_t = _ends(problem)
    t0 = 0.5 - 0.5 * np.cos(np.linspace(0.0, math.pi, 24))
    bridge = _refine(problem, "bridge", _nodes(problem, "bridge", b_lo + (b_t - b_lo) * t0), q_t, tol)[0]
    a_hi = _contact_top(problem, 1e-3 * b_t, c_cap)
    a0 = np.r_[_G_FIRST * b_t, np.geomspace(1e-3 * b_t, a_hi, 48)]
    contact = _refine(problem, "contact", _nodes(problem, "contact", a0), q_t, tol)[0]
    return (bridge.s - b_lo) / (b_t - b_lo), contact.s / b_t


def _grid(outer_deformation, m_lo, m_hi, c_cap, tol):
    (t1, g1), (t2, g2) = (_end_grid(outer_deformation, m, c_cap, tol) for m in (m_hi, m_lo))
    g = np.exp(_merge(np.log(g1), np.log(g2)))
    # one node beyond the larger reach: C at a given g differs between the ends
    return Grid(outer_deformation, _merge(t1, t2), np.r_[g, 1.3 * g[-1]], c_cap)


def _serial(task, context, points):
    return [task(context, *p) for p in points]


def _fingerprint(family, lo, hi):
    return (lo, hi, tuple(family.x[family.stencil(0.5 * (lo + hi))]))


def build_family(outer_deformation, m_lo, m_hi, c_cap, tol=1e-6, map_tasks=None, max_rounds=8):
    """The LawFamily over Kelvin parameters [m_lo, m_hi] and reference approaches up to c_cap, error <= tol.

    The parameter grid is the union of the 1-D tables' grids at both ends,
    refined to tol / 4 (the interpolation in ln m takes the rest). Nodes and
    checks run through ``map_tasks(task, context, points)`` (None: here).
    """
    if not 0 < m_lo <= m_hi:
        raise ValueError(f"the Kelvin parameter range [{m_lo:.6g}, {m_hi:.6g}] must be positive and ascending")
    run = map_tasks or _serial
    grid = _grid(outer_deformation, m_lo, m_hi, c_cap, tol / 4)
    x_lo, x_hi = math.log(m_lo), math.log(m_hi)
    # nodes within the range (beyond it the law may not exist); a narrow range gets closer nodes
    widen = max(0.0, 0.5 * (STENCIL * _FINEST - (x_hi - x_lo)))
    x_lo, x_hi = x_lo - widen, x_hi + widen
    n = max(STENCIL, math.ceil((x_hi - x_lo) / _SPACING) + 1)
    nodes = list(run(node_task, grid, [(x,) for x in np.linspace(x_lo, x_hi, n)]))
    errors, solves = {}, 0
    for _ in range(max_rounds):
        family = LawFamily(grid, nodes)
        keys = [_fingerprint(family, lo, hi) for lo, hi in zip(family.x[:-1], family.x[1:])]
        todo = {0.5 * (k[0] + k[1]): k for k in keys if k not in errors}  # each check returns its midpoint
        for x, err, count in run(check_task, family, [(x,) for x in todo]):
            errors[todo[x]] = err
            solves += count
        errors = {k: errors[k] for k in keys}
        bad = [k for k in keys if errors[k] > tol]
        if not bad:
            return LawFamily(grid, nodes, errors, solves)
        if min(k[1] - k[0] for k in bad) < _FINEST:
            break
        nodes += list(run(node_task, grid, [(0.5 * (k[0] + k[1]),) for k in bad]))
    worst = max(errors.values())
    raise ConvergenceError(f"the law family over m in [{m_lo:.6g}, {m_hi:.6g}] did not reach {tol:g} "
                           f"(worst interval error {worst:.3g})")
