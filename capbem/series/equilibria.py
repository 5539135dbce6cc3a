"""Equilibria of the series solution at fixed K and V: solved at gamma, alpha or Q, pull-off and curves.

At fixed K, V every gamma = a/b in (0, 1) fixes one state: beta from the
volume relation ((2.20) with P0 of (2.19), or (2.22) in the simplified
approach), then P0, Q, C and F_a from ``relations``. The solvers below invert
that map along a grid in gamma; variables and units as in ``relations``.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import special

from capbem.calculus.extremum import FIT_STEP, fitted_extremum
from capbem.calculus.roots import find_root, minimise
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.series import terms
from capbem.series.relations import (
    adhesion_force, dry_load, laplace_pressure, laplace_root, penetration,
    simplified_beta, simplified_laplace_pressure, volume_of,
)

__all__ = ["APPROACHES", "AnalyticState", "solve_gamma", "solve_alpha", "solve_load", "pulloff", "trace"]

APPROACHES = ("exact", "simplified")

# Curves are traced and solved in t = logit(gamma): log-spaced toward gamma = 0 and
# in log(1 - gamma) toward 1, so the root finder and the minimiser resolve both ends.
_T_GRID = np.linspace(special.logit(1e-9), special.logit(1.0 - 1e-10), 800)
_GAMMA_GRID = special.expit(_T_GRID)


@dataclass(frozen=True)
class AnalyticState:
    """One equilibrium of the series solution.

    alpha, beta, gamma : contact radius a, meniscus radius b, a/b.
    P0, Q, C, Fa : Laplace pressure (2.19)/(2.21), load (2.15), penetration (2.14), adhesion force (3.2).
    dQ_dalpha : slope of the load curve at fixed K, V; stable means dQ/dalpha > 0.
    """

    n: int
    K: float
    V: float
    approach: str
    alpha: float
    beta: float
    gamma: float
    P0: float
    Q: float
    C: float
    Fa: float
    dQ_dalpha: float
    stable: bool

    def to_dict(self):
        return asdict(self)


def _check_inputs(n, K, V, approach):
    """n as an int; ValueError for an unknown approach or a K or V that is not positive and finite."""
    n = terms.check_n(n)
    if approach not in APPROACHES:
        raise ValueError(f"approach must be one of {APPROACHES}, got {approach!r}")
    if not (K > 0 and math.isfinite(K)):
        raise ValueError(f"K must be positive, got {K}")
    if not (V > 0 and math.isfinite(V)):
        raise ValueError(f"V must be positive, got {V}")
    return n


def _exact_log_beta(n, K, V, W, G, b1, b2):
    """log beta with volume V at one gamma: (2.20) with P0 of (2.19), given its gamma-functions W, G, b1, b2.

    V(beta) increases with beta; its two terms are >= 0 (G <= 0) and
    P0 <= sqrt(K / -B1), which brackets the root.
    """
    def volume_excess(log_beta):
        beta = math.exp(log_beta)
        P0 = laplace_root(beta * b1, beta ** (2 * n) * b2, K)
        return float(volume_of(n, beta, P0, W, G)) - V

    hi = math.log(V / (2.0 * W)) / (2 * n + 2)
    c = (4.0 * math.pi / 3.0) * -G * math.sqrt(K / -b1)
    lo = 0.4 * math.log(V / (2.0 * c)) if c > 0 else hi
    lo = min(math.log(V / (4.0 * W)) / (2 * n + 2), lo) - 1.0
    return find_root(volume_excess, lo, hi + 1e-12)


def _beta(n, K, V, gamma, approach):
    """beta(gamma) at fixed K, V: (2.22), or (2.20) with (2.19) solved gamma by gamma."""
    g = np.asarray(gamma, dtype=float)
    if approach == "simplified":
        return simplified_beta(n, g, V)
    shapes = terms.volume_shape(n, g), terms.volume_pressure(g), terms.gap_pressure(g), terms.gap_shape(n, g)
    log_beta = [_exact_log_beta(n, K, V, *map(float, s)) for s in zip(*(np.ravel(f) for f in shapes))]
    return np.exp(np.reshape(log_beta, g.shape))


def _curve(n, K, V, gamma, approach):
    """(alpha, beta, P0, Q) at fixed K, V, vectorised in gamma."""
    g = np.asarray(gamma, dtype=float)
    beta = _beta(n, K, V, g, approach)
    P0 = (laplace_pressure if approach == "exact" else simplified_laplace_pressure)(n, beta, g, K)
    alpha = g * beta
    Q = dry_load(n, alpha) - adhesion_force(n, beta, g, P0)
    return alpha, beta, P0, Q


def _state_at(n, K, V, gamma, approach):
    """The AnalyticState at gamma, its slope dQ/dalpha by central differences in gamma."""
    g = float(gamma)
    alpha, beta, P0, Q = (float(x) for x in _curve(n, K, V, g, approach))
    h = 1e-5 * min(g, 1.0 - g)
    a2, _, _, q2 = _curve(n, K, V, np.array([g - h, g + h]), approach)
    slope = float((q2[1] - q2[0]) / (a2[1] - a2[0]))
    return AnalyticState(n=n, K=K, V=V, approach=approach, alpha=alpha, beta=beta, gamma=g, P0=P0, Q=Q,
                         C=float(penetration(n, alpha, g, P0)), Fa=float(adhesion_force(n, beta, g, P0)),
                         dQ_dalpha=slope, stable=bool(slope > 0))


def solve_gamma(gamma, n, K, V, approach="exact"):
    """The equilibrium at a given gamma = a/b: beta from the volume relation, then (2.12)-(2.15), (3.2).

    Exact approach: (2.20) with P0 of (2.19); simplified: (2.22), (2.21).
    """
    n = _check_inputs(n, K, V, approach)
    if not 0.0 < gamma < 1.0:
        raise ValueError(f"gamma must lie in (0, 1), got {gamma}")
    return _state_at(n, K, V, gamma, approach)


def solve_alpha(alpha, n, K, V, approach="exact"):
    """The equilibrium at a given contact radius alpha: the root in t = logit(gamma) of alpha(t) = alpha."""
    n = _check_inputs(n, K, V, approach)
    if not (alpha > 0 and math.isfinite(alpha)):
        raise ValueError(f"alpha must be positive, got {alpha}")
    a = _curve(n, K, V, _GAMMA_GRID, approach)[0]
    d = np.log(a) - math.log(alpha)
    idx = np.nonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0]
    if idx.size == 0:
        raise ConvergenceError(f"alpha={alpha:.6g} lies outside the traced range [{a[0]:.6g}, {a[-1]:.6g}] "
                               f"of gamma in [{_GAMMA_GRID[0]:.1e}, 1 - {1 - _GAMMA_GRID[-1]:.1e}]")
    i = idx[0]
    log_alpha_excess = lambda t: math.log(float(_curve(n, K, V, special.expit(t), approach)[0])) - math.log(alpha)
    return _state_at(n, K, V, special.expit(find_root(log_alpha_excess, _T_GRID[i], _T_GRID[i + 1])), approach)


def _load_and_rounding(n, K, V, gamma, approach):
    """(Q, rounding level of Q) along gamma: Q = Q_dry - F_a loses digits when the two nearly cancel."""
    alpha, beta, P0, Q = _curve(n, K, V, gamma, approach)
    return Q, 1e-12 * (dry_load(n, alpha) + adhesion_force(n, beta, gamma, P0))


def _grid_with_extrema(n, K, V, approach):
    """(t grid with the interior extrema of Q(t) inserted, Q on it, its rounding level, Q(t))."""
    q, tol = _load_and_rounding(n, K, V, _GAMMA_GRID, approach)
    load_at = lambda t: float(_curve(n, K, V, special.expit(t), approach)[3])
    extrema = []
    for i in range(1, q.size - 1):
        left, right = q[i - 1] - q[i], q[i + 1] - q[i]
        for sign in (1.0, -1.0):
            # a local minimum (sign 1) or maximum (sign -1) standing clear of rounding noise
            if sign * left >= 0 and sign * right >= 0 and max(sign * left, sign * right) > 10.0 * tol[i]:
                t, _ = minimise(lambda t: sign * load_at(t), _T_GRID[i - 1], _T_GRID[i + 1], xatol=1e-14)
                # the minimiser stops ~sqrt(eps) from the extremum, where Q is flat: the fit locates it
                extrema.append(fitted_extremum(lambda x: (load_at(x), None), t, FIT_STEP)[0])
    t_grid = np.union1d(_T_GRID, extrema)
    q, tol = _load_and_rounding(n, K, V, special.expit(t_grid), approach)
    return t_grid, q, tol, load_at


def pulloff(n, K, V, approach="exact"):
    """The pull-off state: the minimum of Q along the curve at fixed K and V.

    Returns the AnalyticState at the minimum; its Q is the pull-off force.
    When Q(gamma) has no interior minimum (e.g. the simplified approach for
    n > 1) the minimum is the limit gamma -> 0, where F_a = -Q; the state at
    the smallest traced gamma (1e-9) is returned.
    """
    n = _check_inputs(n, K, V, approach)
    t_grid, q, tol, _ = _grid_with_extrema(n, K, V, approach)
    i = int(np.argmin(q))
    if q[0] - q[i] <= 10.0 * tol[0]:
        i = 0
    return _state_at(n, K, V, special.expit(t_grid[i]), approach)


def solve_load(Q, n, K, V, approach="exact"):
    """All equilibria at a given load Q, sorted by alpha, each flagged stable (dQ/dalpha > 0) or not.

    Raises NoEquilibrium (with .pulloff) for a load beyond pull-off.
    """
    n = _check_inputs(n, K, V, approach)
    if not math.isfinite(Q):
        raise ValueError(f"Q must be finite, got {Q}")
    t_grid, q, tol, load_at = _grid_with_extrema(n, K, V, approach)
    q_min = float(np.min(q))
    if Q < q_min:
        raise NoEquilibrium(f"load Q={Q:.6g} is beyond pull-off: the most tensile load with an "
                            f"equilibrium is {q_min:.6g} (n={n}, K={K:g}, V={V:g}, {approach})", pulloff=q_min)
    d = q - Q
    states = [_state_at(n, K, V, special.expit(t_grid[i]), approach) for i in np.nonzero(d == 0)[0]]
    for i in np.nonzero(d[:-1] * d[1:] < 0)[0]:
        if max(abs(d[i]), abs(d[i + 1])) < tol[i]:
            continue  # a sign change of rounding noise on a flat stretch of the curve
        t = find_root(lambda t: load_at(t) - Q, t_grid[i], t_grid[i + 1])
        states.append(_state_at(n, K, V, special.expit(t), approach))
    if not states:
        raise ConvergenceError(f"Q={Q:.6g} lies above the traced range "
                               f"(max {q[-1]:.6g} at gamma = 1 - {1 - _GAMMA_GRID[-1]:.0e})")
    return sorted(states, key=lambda s: s.alpha)


def trace(n, K, V, approach="exact", gamma=None):
    """The load curve at fixed K, V as arrays over gamma (default: the solver grid).

    Returns a dict of numpy arrays gamma, alpha, beta, P0, Q, C, Fa, ordered by gamma.
    """
    n = _check_inputs(n, K, V, approach)
    g = _GAMMA_GRID if gamma is None else terms.check_gamma(gamma)
    alpha, beta, P0, Q = _curve(n, K, V, g, approach)
    return {"gamma": np.asarray(g), "alpha": alpha, "beta": beta, "P0": P0, "Q": Q,
            "C": penetration(n, alpha, g, P0), "Fa": adhesion_force(n, beta, g, P0)}
