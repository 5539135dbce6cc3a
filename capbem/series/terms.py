"""The series' coefficients, argument checks and cancellation-free gamma-functions of (2.19)-(2.22).

As gamma = a/b -> 1 the annulus is thin and the bracketed functions of
(2.19)-(2.20) vanish like powers of theta = arccos(gamma) while their printed
terms stay O(theta): W ~ theta**5, G ~ theta**4, B2 ~ theta**3. The closed forms
then lose theta**4, theta**2, theta**2 of relative precision. Each of these
functions is also an integral with a positive integrand (derived in
docs/errata.md), which Gauss quadrature evaluates to machine precision.
"""

import math
import numbers
from functools import lru_cache

import numpy as np
from scipy import special

# Above this gamma the integral forms replace the closed forms.
GAMMA_SWITCH = 0.5


def check_n(n):
    """The exponent n of f = r**(2n) as an int; ValueError unless an integer >= 1."""
    if isinstance(n, bool) or not isinstance(n, numbers.Real):
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    try:
        value = float(n)
    except (TypeError, ValueError):
        raise ValueError(f"n must be an integer >= 1, got {n!r}") from None
    if not (math.isfinite(value) and value.is_integer() and value >= 1):
        raise ValueError(f"the series solution needs an integer n >= 1, got {n!r}")
    return int(value)


def check_gamma(gamma):
    """gamma as a float array; ValueError unless 0 <= gamma < 1."""
    g = np.asarray(gamma, dtype=float)
    if np.any(~(g >= 0.0) | ~(g < 1.0)):
        raise ValueError(f"gamma = a/b must lie in [0, 1), got {gamma}")
    return g


@lru_cache(maxsize=None)
def coefficients(n):
    """Double-factorial ratios of (2.12)-(2.20).

    Returns kappa = (2n)!!/(2n-1)!!, lam = (2n)!!/(2n+1)!!,
    c[k-1] = (2k-2)!!/(2k-1)!! and e[k-1] = (2k-3)!!/(2k-2)!! for k = 1..n.
    Products of ratios avoid overflowing factorials.
    """
    kappa = math.prod(2.0 * j / (2.0 * j - 1.0) for j in range(1, n + 1))
    lam = kappa / (2.0 * n + 1.0)
    c = np.array([math.prod(2.0 * j / (2.0 * j + 1.0) for j in range(1, k)) for k in range(1, n + 1)])
    e = np.array([math.prod((2.0 * j - 1.0) / (2.0 * j) for j in range(1, k)) for k in range(1, n + 1)])
    return kappa, lam, c, e


def outer_moment(n, rho):
    """I_n(rho) = int_0^1 x**2n / sqrt(rho**2 - x**2) dx for rho > 1.

    The closed form after (2.17) subtracts two terms of size rho**2n / rho from
    a result of size 1 / rho; for rho >= 2 the binomial series
    I_n = sum_j (2j-1)!!/(2j)!! rho**(-2j-1) / (2n+2j+1) is used instead.
    """
    _, _, c, _ = coefficients(n)
    rho = np.asarray(rho, dtype=float)
    r = np.maximum(rho, 1.0)
    closed = np.prod([(2.0 * j - 1.0) / (2.0 * j) for j in range(1, n + 1)]) * r ** (2 * n) * (
        np.arcsin(1.0 / r) - np.sqrt((r - 1.0) * (r + 1.0)) * sum(ck * r ** (-2 * k) for k, ck in enumerate(c, 1)))
    x2 = 1.0 / np.maximum(r, 2.0) ** 2
    series, term = np.zeros_like(x2), np.ones_like(x2)
    for j in range(60):
        series = series + term / (2 * n + 2 * j + 1)
        term = term * x2 * (2 * j + 1) / (2 * j + 2)
    return np.where(r >= 2.0, series * np.sqrt(x2), closed)


def even_poly(coef, x2):
    """sum_k coef[k-1] * x2**(n-k), Horner in x2 (coef[0] multiplies the top power)."""
    out = np.zeros_like(x2) + coef[0]
    for ck in coef[1:]:
        out = out * x2 + ck
    return out


@lru_cache(maxsize=None)
def _gauss_jacobi(power, npts):
    """Nodes and weights on [0, 1] for the weight (1 - tau)**power."""
    s, w = special.roots_jacobi(npts, power, 0.0)
    return (1.0 + s) / 2.0, w / 2.0 ** (power + 1.0)


def _annulus_integral(n, gamma, power):
    """int_gamma^1 (x**2n - gamma**2n) (1 - x**2)**power dx by Gauss-Jacobi, power = +-1/2.

    x = gamma + (1 - gamma) tau, x**2n - gamma**2n = (x - gamma) sum_j x**j gamma**(2n-1-j)
    and 1 - x**2 = (1 - gamma)(1 - tau)(1 + x): the weight (1 - tau)**power is
    exact and the rest is analytic on [0, 1], with no cancellation.
    """
    g = np.asarray(gamma, dtype=float)[..., None]
    tau, w = _gauss_jacobi(power, n + 24)
    x = g + (1.0 - g) * tau
    geometric_sum = sum(x**j * g ** (2 * n - 1 - j) for j in range(2 * n))
    integrand = tau * geometric_sum * (1.0 + x) ** power
    return (1.0 - g[..., 0]) ** (power + 2.0) * np.sum(w * integrand, axis=-1)


def volume_shape(n, gamma):
    """W(gamma) of (2.20) corrected (docs/errata.md E8): V = 2 beta**(2n+2) W - (4 pi / 3) P0 beta**3 G.

    W = 2 kappa int_gamma^1 (x**2n - gamma**2n) sqrt(1 - x**2) dx.
    """
    kappa, lam, c, _ = coefficients(n)
    g = np.asarray(gamma, dtype=float)
    s = np.sqrt((1.0 - g) * (1.0 + g))
    theta = np.arccos(g)
    # (2.20), corrected exponent gamma**(2n+1); sum_{k=0}^{n} (2k)!!/(2k+1)!! gamma**(2k+1)
    csum = sum(ck * g ** (2 * k + 1) for k, ck in enumerate(np.append(c, lam)))
    closed = (lam * (2 * n - 1) * g ** (2 * n + 1) * s + s * csum / (n + 1)
              - (kappa * g ** (2 * n) - 1.0 / (n + 1)) * theta)
    far = g > GAMMA_SWITCH
    if not np.any(far):
        return closed
    return np.where(far, 2.0 * kappa * _annulus_integral(n, np.where(far, g, 1.0), 0.5), closed)


def gap_shape(n, gamma):
    """b2(gamma) = B2 / beta**2n of (2.19), = (kappa / pi) int_gamma^1 (x**2n - gamma**2n) / sqrt(1 - x**2) dx."""
    kappa, _, c, _ = coefficients(n)
    g = np.asarray(gamma, dtype=float)
    s = np.sqrt((1.0 - g) * (1.0 + g))
    theta = np.arccos(g)
    csum = sum(ck * g ** (2 * k - 1) for k, ck in enumerate(c, 1))
    closed = (theta * (1.0 - kappa * g ** (2 * n)) + s * csum) / np.pi
    far = g > GAMMA_SWITCH
    if not np.any(far):
        return closed
    return np.where(far, kappa / np.pi * _annulus_integral(n, np.where(far, g, 1.0), -0.5), closed)


def gap_pressure(gamma):
    """b1(gamma) = B1 / beta = 2 (1 - gamma - theta sqrt(1 - gamma**2)) of (2.19); negative on [0, 1)."""
    g = np.asarray(gamma, dtype=float)
    theta = np.arccos(g)
    # 1 - gamma = 2 sin**2(theta/2): both terms O(theta**2), no catastrophic cancellation
    return 2.0 * (2.0 * np.sin(theta / 2.0) ** 2 - theta * np.sin(theta))


def _u_minus_sin(u):
    """u - sin(u), by its Taylor series for |u| < 1 where the difference cancels."""
    u = np.asarray(u, dtype=float)
    small = np.abs(u) < 1.0
    us = np.where(small, u, 0.0)
    series = np.zeros_like(us)
    term = us**3 / 6.0
    for k in range(1, 12):
        series = series + term
        term = -term * us * us / ((2 * k + 2) * (2 * k + 3))
    return np.where(small, series, u - np.sin(u))


@lru_cache(maxsize=None)
def _gauss_legendre(npts):
    """Gauss-Legendre nodes and weights on [0, 1]."""
    s, w = np.polynomial.legendre.leggauss(npts)
    return (1.0 + s) / 2.0, w / 2.0


def volume_pressure(gamma):
    """G(gamma) = 4 - 3 gamma - gamma**3 - 3 theta sqrt(1 - gamma**2) of (2.20); negative on [0, 1).

    G = -(3/2) int_0^theta cos(t) (2t - sin 2t) dt (theta = arccos gamma), an
    entire positive integrand: Gauss-Legendre is exact to rounding for all gamma.
    """
    theta = np.arccos(np.asarray(gamma, dtype=float))[..., None]
    x, w = _gauss_legendre(24)
    t = theta * x
    return -1.5 * theta[..., 0] * np.sum(w * np.cos(t) * _u_minus_sin(2.0 * t), axis=-1)


def simplified_shape(n, gamma):
    """1 - (n+1) gamma**2n + n gamma**(2n+2) of (2.22) = (1 - g2)**2 sum_{j<n} (j+1) g2**j, g2 = gamma**2."""
    g2 = np.asarray(gamma, dtype=float) ** 2
    one_minus_g2 = (1.0 - np.sqrt(g2)) * (1.0 + np.sqrt(g2))
    return one_minus_g2**2 * sum((j + 1) * g2**j for j in range(n))


def one_minus_power(n, gamma):
    """1 - gamma**2n of (2.21), factored as (1 - gamma**2) sum_{j<n} gamma**2j."""
    g = np.asarray(gamma, dtype=float)
    g2 = g * g
    return (1.0 - g) * (1.0 + g) * sum(g2**j for j in range(n))
