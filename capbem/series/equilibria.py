"""The series solution of Goryacheva & Makhovskaya (PMM 63(1), 1999), corrected.

Punch f = r**(2n), integer n >= 1, in the paper's dimensionless variables of
section 2 with A = 1: lengths in L = A**(-1/(2n-1)), pressures in
p* = pi E / (1 - nu**2), loads in p* L**2, volumes in L**3 and the surface
tension K = sigma / (p* L). alpha = a, beta = b, gamma = a / b, rho = r / a.

Every formula here was audited against independent quadrature of (1.1)-(1.7);
where the printed formula is wrong the corrected one is used and the equation
number carries "corrected". See docs/errata.md.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import optimize, special

from capbem.series import terms as _s
from capbem.errors import ConvergenceError, NoEquilibrium

__all__ = [
    "APPROACHES", "AnalyticState",
    "pressure", "displacement", "penetration", "load", "dry_load", "gap",
    "laplace_coefficients", "laplace_pressure", "volume",
    "simplified_laplace_pressure", "simplified_beta", "adhesion_force",
    "solve_gamma", "solve_alpha", "solve_load", "pulloff", "trace",
]

APPROACHES = ("exact", "simplified")


def _gamma(gamma):
    g = np.asarray(gamma, dtype=float)
    if np.any(~(g >= 0.0) | ~(g < 1.0)):
        raise ValueError(f"gamma = a/b must lie in [0, 1), got {gamma}")
    return g


def pressure(rho, n, alpha, gamma, P0):
    """Contact pressure P(rho) = p / p*, (2.12) corrected, on the whole surface.

    P = alpha**(2n-1) / pi**2 kappa**2 sqrt(1 - rho**2) sum_k e_k rho**(2(n-k))
        - P0 (1 - (2/pi) arctan(gamma sqrt((1 - rho**2) / (1 - gamma**2))))
    for rho <= 1 (the printed arctan argument has rho for gamma), -P0 on the
    meniscus 1 < rho <= 1/gamma and 0 beyond.

    Parameters
    ----------
    rho : array_like
        r / a.
    n : int
        Punch exponent, f = r**(2n).
    alpha, gamma, P0 : float
        Contact radius a, ratio a/b, Laplace pressure p0 / p*.
    """
    n = _s.check_n(n)
    kappa, _, _, e = _s.coefficients(n)
    g = float(_gamma(gamma))
    rho = np.asarray(rho, dtype=float)
    x2 = np.minimum(rho * rho, 1.0)
    sq = np.sqrt(1.0 - x2)
    shtaerman = alpha ** (2 * n - 1) / np.pi**2 * kappa**2 * sq * _s.even_poly(e, x2)
    # 1 - (2/pi) arctan(z) = (2/pi) arctan(1/z): no cancellation as z -> 0
    meniscus = (2.0 / np.pi) * np.arctan2(math.sqrt((1.0 - g) * (1.0 + g)), g * sq)
    out = np.where(rho <= 1.0, shtaerman - P0 * meniscus, 0.0)
    outer = np.inf if g == 0.0 else 1.0 / g
    return np.where((rho > 1.0) & (rho <= outer), -P0, out)


def penetration(n, alpha, gamma, P0):
    """Punch penetration C, (2.14): kappa alpha**2n - 2 pi P0 beta sqrt(1 - gamma**2)."""
    n = _s.check_n(n)
    kappa = _s.coefficients(n)[0]
    g = _gamma(gamma)
    # beta sqrt(1 - gamma**2) = sqrt(b**2 - a**2) = alpha sqrt(1 - g**2) / g
    return kappa * alpha ** (2 * n) - 2.0 * np.pi * P0 * alpha * np.sqrt((1.0 - g) * (1.0 + g)) / g


def displacement(rho, n, alpha, gamma, P0):
    """Surface displacement U(rho) = u / L, (2.13) corrected, for any rho >= 0.

    For rho > 1:
    U = (2/pi)(C - (alpha rho)**2n) arcsin(1/rho)
        + (2/pi) alpha**2n sqrt(rho**2 - 1) sum_k c_k rho**(2(n-k)) + U_P0
    (printed with (beta rho)**2n for alpha**2n = (beta gamma)**2n), where
    U_P0 = -4 P0 beta [E(gamma rho) - E(arcsin(1/rho), gamma rho)] on the meniscus
    and -4 P0 alpha rho {E(k) - E(arcsin gamma, k) - (1 - k**2)[K(k) - F(arcsin gamma, k)]},
    k = 1/(gamma rho), beyond it (elliptic integrals of modulus k). Inside the
    contact U = C - (alpha rho)**2n, (1.3).
    """
    n = _s.check_n(n)
    kappa = _s.coefficients(n)[0]
    g = float(_gamma(gamma))
    if g == 0.0:
        raise ValueError("the displacement needs gamma > 0 (a contact)")
    beta = alpha / g
    C = float(penetration(n, alpha, g, P0))
    rho = np.asarray(rho, dtype=float)
    r = np.maximum(rho, 1.0)
    asin = np.arcsin(1.0 / r)
    # (2/pi)(C arcsin(1/rho) - kappa alpha**2n I_n(rho)) is the first two terms of (2.13)
    shape = (2.0 / np.pi) * (C * asin - kappa * alpha ** (2 * n) * _s.outer_moment(n, r))
    on = r <= 1.0 / g
    m_on = np.minimum((g * r) ** 2, 1.0)
    u_on = -4.0 * P0 * beta * (special.ellipe(m_on) - special.ellipeinc(np.where(on, asin, 0.0), m_on))
    # on the meniscus the outer branch is unused: give it a harmless modulus
    m_off = np.where(on, 0.0, np.minimum(1.0 / (g * r) ** 2, 1.0))
    phi = math.asin(g)
    u_off = -4.0 * P0 * alpha * r * (special.ellipe(m_off) - special.ellipeinc(phi, m_off)
                                     - (1.0 - m_off) * (special.ellipk(m_off) - special.ellipkinc(phi, m_off)))
    outside = shape + np.where(on, u_on, u_off)
    return np.where(rho <= 1.0, C - (alpha * rho) ** (2 * n), outside)


def dry_load(n, alpha):
    """Shtaerman's load without meniscus, (2.15) at P0 = 0: 4 n lam alpha**(2n+1) / pi."""
    n = _s.check_n(n)
    lam = _s.coefficients(n)[1]
    return 4.0 * n * lam * np.asarray(alpha, dtype=float) ** (2 * n + 1) / np.pi


def adhesion_force(n, beta, gamma, P0):
    """Capillary adhesion force F_a = Q_dry(alpha) - Q, (3.2).

    F_a = P0 beta**2 (pi - 2 arcsin gamma + 2 gamma sqrt(1 - gamma**2)),
    written with pi - 2 arcsin gamma = 2 arccos gamma. n only validates.
    """
    _s.check_n(n)
    g = _gamma(gamma)
    return P0 * beta**2 * 2.0 * (np.arccos(g) + g * np.sqrt((1.0 - g) * (1.0 + g)))


def load(n, alpha, gamma, P0):
    """Load Q = q / (p* L**2), (2.15): Q_dry(alpha) - F_a."""
    g = _gamma(gamma)
    if np.any(g == 0):
        raise ValueError("the load needs gamma > 0; at gamma = 0 use -adhesion_force")
    return dry_load(n, alpha) - adhesion_force(n, alpha / g, g, P0)


def gap(rho, n, alpha, gamma, P0):
    """Gap H(rho) = h / L, (1.1) via (2.18) corrected, for rho >= 1 (0 inside).

    On the meniscus 1 <= rho <= 1/gamma:
    H = ((alpha rho)**2n - C)(1 - (2/pi) arcsin(1/rho))
        + (2/pi) alpha**2n sqrt(rho**2 - 1) sum_k c_k rho**(2(n-k))
        - 4 P0 beta [E(gamma rho) - E(arcsin(1/rho), gamma rho)]
    with C of (2.14). As printed, (2.18) has rho**2n for (alpha rho)**2n and
    for alpha**2n, the wrong sign of the P0 part of C and of the elliptic term.
    Beyond the meniscus H = f(r) - f(a) + U(r) - U(a) from (2.13).
    """
    n = _s.check_n(n)
    _, _, c, _ = _s.coefficients(n)
    g = float(_gamma(gamma))
    beta = alpha / g
    C = float(penetration(n, alpha, g, P0))
    rho = np.asarray(rho, dtype=float)
    r = np.clip(rho, 1.0, 1.0 / g)
    sq = np.sqrt((r - 1.0) * (r + 1.0))
    m = np.minimum((g * r) ** 2, 1.0)
    on = ((alpha * r) ** (2 * n) - C) * (2.0 / np.pi) * np.arccos(1.0 / r) \
        + (2.0 / np.pi) * alpha ** (2 * n) * sq * _s.even_poly(c, r * r) \
        - 4.0 * P0 * beta * (special.ellipe(m) - special.ellipeinc(np.arcsin(1.0 / r), m))
    out = np.where(rho < 1.0, 0.0, on)
    beyond = rho > 1.0 / g
    if np.any(beyond):
        rb = np.where(beyond, rho, 1.0 / g)
        far = (alpha * rb) ** (2 * n) - C + displacement(rb, n, alpha, g, P0)
        out = np.where(beyond, far, out)
    return out


def laplace_coefficients(n, beta, gamma):
    """B1, B2 of (2.19): H(b) = 2 B2 - 2 B1 P0.

    B1 = 2 beta (1 - gamma + phi sqrt(1 - gamma**2)) < 0,
    B2 = beta**2n / pi {(kappa gamma**2n - 1) phi + sqrt(1 - gamma**2) sum_k c_k gamma**(2k-1)} > 0,
    phi = arcsin gamma - pi/2 (confirmed as printed; evaluated without
    cancellation near gamma = 1, see capbem._series).
    """
    n = _s.check_n(n)
    g = _gamma(gamma)
    return beta * _s.gap_pressure(g), beta ** (2 * n) * _s.gap_shape(n, g)


def laplace_pressure(n, beta, gamma, K):
    """Laplace pressure P0 = 2K / H(b), (1.2) solved as the root (2.19).

    B1 P0**2 - B2 P0 + K = 0; the printed root (B2 - sqrt(B2**2 - 4 B1 K)) / (2 B1)
    is the branch with P0 -> 0 as K -> 0 (the other root is negative since
    B1 < 0). Written as 2K / (B2 + sqrt(B2**2 - 4 B1 K)), exact as K -> 0.
    """
    B1, B2 = laplace_coefficients(n, beta, gamma)
    return 2.0 * K / (B2 + np.sqrt(B2 * B2 - 4.0 * B1 * K))


def volume(n, beta, gamma, P0):
    """Meniscus volume V = v / L**3, (1.6) via (2.20) corrected.

    V = 2 beta**(2n+2) W - (4 pi / 3) P0 beta**3 G with
    W = lam (2n-1) gamma**(2n+1) s + s/(n+1) sum_{k=0}^n (2k)!!/(2k+1)!! gamma**(2k+1)
        + (kappa gamma**2n - 1/(n+1)) phi,
    G = 4 - 3 gamma - gamma**3 + 3 phi s, s = sqrt(1 - gamma**2)
    (printed with gamma**(2n+2) in the first term of W).
    """
    n = _s.check_n(n)
    g = _gamma(gamma)
    return 2.0 * beta ** (2 * n + 2) * _s.volume_shape(n, g) - (4.0 * np.pi / 3.0) * P0 * beta**3 * _s.volume_pressure(g)


def simplified_laplace_pressure(n, beta, gamma, K):
    """P0 of the simplified approach, (2.21): 2K / (beta**2n (1 - gamma**2n))."""
    n = _s.check_n(n)
    return 2.0 * K / (beta ** (2 * n) * _s.one_minus_power(n, _gamma(gamma)))


def simplified_beta(n, gamma, V):
    """beta of the simplified approach, (2.22): [V (n+1) / (pi D)]**(1/(2n+2)), D = 1 - (n+1) gamma**2n + n gamma**(2n+2)."""
    n = _s.check_n(n)
    return (V * (n + 1) / (np.pi * _s.simplified_shape(n, _gamma(gamma)))) ** (1.0 / (2 * n + 2))


# ----------------------------------------------------------------------------
# Solvers at fixed K and V.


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


def _check(n, K, V, approach):
    n = _s.check_n(n)
    if approach not in APPROACHES:
        raise ValueError(f"approach must be one of {APPROACHES}, got {approach!r}")
    if not (K > 0 and math.isfinite(K)):
        raise ValueError(f"K must be positive, got {K}")
    if not (V > 0 and math.isfinite(V)):
        raise ValueError(f"V must be positive, got {V}")
    return n


def _brent(fun, lo, hi, xtol=1e-15):
    return optimize.brentq(fun, lo, hi, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=300)


def _exact_parts(n, K, V, g):
    """gamma-functions of (2.19)-(2.20), the volume V(log beta) and a bracket with V(lo) <= V <= V(hi)."""
    W, G, b1, b2 = _s.volume_shape(n, g), _s.volume_pressure(g), _s.gap_pressure(g), _s.gap_shape(n, g)

    def vol(logb):
        b = np.exp(logb)
        B1, B2 = b * b1, b ** (2 * n) * b2
        P0 = 2.0 * K / (B2 + np.sqrt(B2 * B2 - 4.0 * B1 * K))
        return 2.0 * b ** (2 * n + 2) * W - (4.0 * np.pi / 3.0) * P0 * b**3 * G

    # both volume terms are >= 0 (G <= 0) and P0 <= sqrt(K / -B1)
    hi = np.log(V / (2.0 * W)) / (2 * n + 2)
    c = (4.0 * np.pi / 3.0) * -G * np.sqrt(K / -b1)
    lo2 = np.where(c > 0, 0.4 * np.log(V / (2.0 * np.maximum(c, 1e-300))), hi)
    lo = np.minimum(np.log(V / (4.0 * W)) / (2 * n + 2), lo2) - 1.0
    return vol, lo, hi + 1e-12


def _beta(n, K, V, gamma, approach):
    """beta(gamma) at fixed K, V: (2.22), or (2.20) with (2.19) (V is increasing in beta).

    A scalar gamma uses brentq in log beta, an array a vectorised bisection
    run to the last bit (the solver grids).
    """
    g = np.asarray(gamma, dtype=float)
    if approach == "simplified":
        return simplified_beta(n, g, V)
    vol, lo, hi = _exact_parts(n, K, V, g)
    if g.ndim == 0:
        return math.exp(_brent(lambda x: float(vol(x)) - V, float(lo), float(hi)))
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        big = vol(mid) > V
        hi, lo = np.where(big, mid, hi), np.where(big, lo, mid)
    return np.exp(0.5 * (lo + hi))


def _fields(n, K, V, gamma, approach):
    """(alpha, beta, P0, Q) along the curve, vectorised in gamma."""
    g = np.asarray(gamma, dtype=float)
    beta = _beta(n, K, V, g, approach)
    P0 = (laplace_pressure if approach == "exact" else simplified_laplace_pressure)(n, beta, g, K)
    alpha = g * beta
    Q = dry_load(n, alpha) - adhesion_force(n, beta, g, P0)
    return alpha, beta, P0, Q


def _state(n, K, V, gamma, approach):
    g = float(gamma)
    alpha, beta, P0, Q = (float(x) for x in _fields(n, K, V, g, approach))
    h = 1e-5 * min(g, 1.0 - g)
    a2, _, _, q2 = _fields(n, K, V, np.array([g - h, g + h]), approach)
    slope = float((q2[1] - q2[0]) / (a2[1] - a2[0]))
    return AnalyticState(n=n, K=K, V=V, approach=approach, alpha=alpha, beta=beta, gamma=g, P0=P0, Q=Q,
                         C=float(penetration(n, alpha, g, P0)), Fa=float(adhesion_force(n, beta, g, P0)),
                         dQ_dalpha=slope, stable=bool(slope > 0))


def solve_gamma(gamma, n, K, V, approach="exact"):
    """The equilibrium at a given gamma = a/b: beta from the volume relation, then (2.12)-(2.15), (3.2).

    Exact approach: (2.20) with P0 of (2.19); simplified: (2.22), (2.21).
    """
    n = _check(n, K, V, approach)
    if not 0.0 < gamma < 1.0:
        raise ValueError(f"gamma must lie in (0, 1), got {gamma}")
    return _state(n, K, V, gamma, approach)


# Curves are traced and solved in t = logit(gamma): log-spaced toward gamma = 0 and
# in log(1 - gamma) toward 1, so brentq and the minimiser resolve both ends.
_T = np.linspace(special.logit(1e-9), special.logit(1.0 - 1e-10), 800)
_GRID = special.expit(_T)


def solve_alpha(alpha, n, K, V, approach="exact"):
    """The equilibrium at a given contact radius alpha (gamma by brentq on gamma beta(gamma) = alpha)."""
    n = _check(n, K, V, approach)
    if not (alpha > 0 and math.isfinite(alpha)):
        raise ValueError(f"alpha must be positive, got {alpha}")
    a = _fields(n, K, V, _GRID, approach)[0]
    d = np.log(a) - math.log(alpha)
    idx = np.nonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0]
    if idx.size == 0:
        raise ConvergenceError(f"alpha={alpha:.6g} lies outside the traced range "
                               f"[{a[0]:.6g}, {a[-1]:.6g}] of gamma in [{_GRID[0]:.1e}, 1 - {1 - _GRID[-1]:.1e}]")
    i = idx[0]
    fun = lambda t: math.log(float(_fields(n, K, V, special.expit(t), approach)[0])) - math.log(alpha)
    return _state(n, K, V, special.expit(_brent(fun, _T[i], _T[i + 1])), approach)


def _noise(n, K, V, gamma, approach):
    """(Q, rounding level of Q) along gamma: Q = Q_dry - F_a loses digits when the two nearly cancel."""
    alpha, beta, P0, Q = _fields(n, K, V, gamma, approach)
    return Q, 1e-12 * (dry_load(n, alpha) + adhesion_force(n, beta, gamma, P0))


def _extrema(n, K, V, approach):
    """Solver grid with the refined interior extrema of Q(gamma) inserted, Q on it, its noise level and Q(gamma)."""
    q, tol = _noise(n, K, V, _GRID, approach)
    fun = lambda t: float(_fields(n, K, V, special.expit(t), approach)[3])
    extra = []
    for i in range(1, q.size - 1):
        left, right = q[i - 1] - q[i], q[i + 1] - q[i]
        for sign in (1.0, -1.0):
            # a local minimum (sign 1) or maximum (sign -1) standing clear of rounding noise
            if sign * left >= 0 and sign * right >= 0 and max(sign * left, sign * right) > 10.0 * tol[i]:
                res = optimize.minimize_scalar(lambda t: sign * fun(t), bounds=(_T[i - 1], _T[i + 1]),
                                               method="bounded", options={"xatol": 1e-14})
                extra.append(res.x)
    tgrid = np.union1d(_T, extra)
    q, tol = _noise(n, K, V, special.expit(tgrid), approach)
    return tgrid, q, tol, fun


def pulloff(n, K, V, approach="exact"):
    """The pull-off state: the minimum of Q along the curve at fixed K and V.

    Returns the AnalyticState at the minimum; its Q is the pull-off force.
    When Q(gamma) has no interior minimum (e.g. the simplified approach for
    n > 1) the minimum is the limit gamma -> 0, where F_a = -Q; the state at
    the smallest traced gamma (1e-9) is returned.
    """
    n = _check(n, K, V, approach)
    tgrid, q, tol, _ = _extrema(n, K, V, approach)
    i = int(np.argmin(q))
    if q[0] - q[i] <= 10.0 * tol[0]:
        i = 0
    return _state(n, K, V, special.expit(tgrid[i]), approach)


def solve_load(Q, n, K, V, approach="exact"):
    """All equilibria at a given load Q, sorted by alpha, each flagged stable (dQ/dalpha > 0) or not.

    Raises NoEquilibrium (with .pulloff) for a load beyond pull-off.
    """
    n = _check(n, K, V, approach)
    if not math.isfinite(Q):
        raise ValueError(f"Q must be finite, got {Q}")
    tgrid, q, tol, fun = _extrema(n, K, V, approach)
    qmin = float(np.min(q))
    if Q < qmin:
        raise NoEquilibrium(f"load Q={Q:.6g} is beyond pull-off: the most tensile load with an "
                            f"equilibrium is {qmin:.6g} (n={n}, K={K:g}, V={V:g}, {approach})", pulloff=qmin)
    d = q - Q
    states = [_state(n, K, V, special.expit(tgrid[i]), approach) for i in np.nonzero(d == 0)[0]]
    for i in np.nonzero(d[:-1] * d[1:] < 0)[0]:
        if max(abs(d[i]), abs(d[i + 1])) < tol[i]:
            continue  # a sign change of rounding noise on a flat stretch of the curve
        t = _brent(lambda t: fun(t) - Q, tgrid[i], tgrid[i + 1])
        states.append(_state(n, K, V, special.expit(t), approach))
    if not states:
        raise ConvergenceError(f"Q={Q:.6g} lies above the traced range (max {q[-1]:.6g} at gamma = 1 - {1 - _GRID[-1]:.0e})")
    return sorted(states, key=lambda s: s.alpha)


def trace(n, K, V, approach="exact", gamma=None):
    """The load curve at fixed K, V as arrays over gamma (default: the solver grid).

    Returns a dict of numpy arrays gamma, alpha, beta, P0, Q, C, Fa, ordered by gamma.
    """
    n = _check(n, K, V, approach)
    g = _GRID if gamma is None else _gamma(gamma)
    alpha, beta, P0, Q = _fields(n, K, V, g, approach)
    return {"gamma": np.asarray(g), "alpha": alpha, "beta": beta, "P0": P0, "Q": Q,
            "C": penetration(n, alpha, g, P0), "Fa": adhesion_force(n, beta, g, P0)}
