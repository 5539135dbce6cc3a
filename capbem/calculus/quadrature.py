"""Fixed quadrature rules on [0, 1], built once and handed to the kernels."""

from functools import lru_cache
import math

import numpy as np

__all__ = ["gauss_legendre", "gauss_log", "legendre_nodes", "tanh_sinh"]


@lru_cache(maxsize=None)
def legendre_nodes(n):
    """n-point Gauss-Legendre nodes and weights on [-1, 1], read-only (numpy's leggauss, built once)."""
    x, w = np.polynomial.legendre.leggauss(n)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


@lru_cache(maxsize=None)
def gauss_legendre(n):
    """n-point Gauss-Legendre nodes and weights on [0, 1]."""
    x, w = legendre_nodes(n)
    return 0.5 * (x + 1.0), 0.5 * w


@lru_cache(maxsize=None)
def tanh_sinh(h=1.0 / 12.0, tmax=4.5):
    """Tanh-sinh (double-exponential) rule on [0, 1], nodes accurate near 0.

    x(t) = (1 + tanh(pi/2 sinh t)) / 2 on a grid t = k h; written through
    exp(-pi |sinh t|) so that the nodes near the end x = 0 carry their full
    relative precision. Endpoint singularities of log or power type are
    integrated with error ~ exp(-c / h) (Takahashi & Mori 1974).
    """
    t = np.arange(-math.ceil(tmax / h), math.ceil(tmax / h) + 1) * h
    v = 0.5 * math.pi * np.sinh(t)
    e = np.exp(-2.0 * np.abs(v))
    small = e / (1.0 + e)  # distance of the node from its nearer end
    x = np.where(v < 0, small, 1.0 - small)
    w = h * 0.5 * math.pi * np.cosh(t) * 4.0 * e / (1.0 + e) ** 2 * 0.5
    keep = (w > 1e-300) & (x > 0.0) & (x < 1.0)
    return np.ascontiguousarray(x[keep]), np.ascontiguousarray(w[keep])


def _log_moments(count):
    """int_0^1 -ln(x) pi_k(x) dx for k < count, pi_k the monic shifted Legendre polynomials:
    1, then (-1)**k (k!)**2 / (k (k + 1) (2k)!) (Gautschi, Orthogonal Polynomials: Computation and
    Approximation, 2004, section 2.1.7; tests/test_kernels.py checks them against scipy's quad), by
    the ratio recursion of (k!)**2 / (2k)!, which no factorial overflows."""
    m = np.empty(count)
    m[0] = 1.0
    ratio = 1.0  # (k!)**2 / (2k)!
    for k in range(1, count):
        ratio *= k / (2.0 * (2 * k - 1))
        m[k] = (-1.0) ** k * ratio / (k * (k + 1.0))
    return m


@lru_cache(maxsize=None)
def gauss_log(n):
    """n-point Gauss rule on [0, 1] for the weight -ln(x): sum w_i p(x_i) = int_0^1 -ln(x) p(x) dx for
    polynomials p of degree < 2n.

    The recurrence coefficients come from the modified Chebyshev algorithm on the moments against the
    monic shifted Legendre polynomials (:func:`_log_moments`), which is well conditioned for this weight
    where ordinary moments are not (Gautschi 2004, section 2.1.7); the nodes and weights from the
    Jacobi matrix (Golub & Welsch 1969).
    """
    count = 2 * n
    m = _log_moments(count)
    a = np.full(count, 0.5)  # monic shifted Legendre: pi_{k+1} = (x - 1/2) pi_k - b_k pi_{k-1}
    b = np.array([0.0] + [k * k / (4.0 * (4.0 * k * k - 1.0)) for k in range(1, count)])
    alpha, beta = np.zeros(n), np.zeros(n)
    alpha[0], beta[0] = a[0] + m[1] / m[0], m[0]
    before, sigma = np.zeros(count), m.copy()
    for k in range(1, n):
        new = np.zeros(count)
        for j in range(k, count - k):
            new[j] = (sigma[j + 1] - (alpha[k - 1] - a[j]) * sigma[j] - beta[k - 1] * before[j]
                      + b[j] * sigma[j - 1])
        alpha[k] = a[k] + new[k + 1] / new[k] - sigma[k] / sigma[k - 1]
        beta[k] = new[k] / sigma[k - 1]
        before, sigma = sigma, new
    off = np.sqrt(beta[1:])
    x, vec = np.linalg.eigh(np.diag(alpha) + np.diag(off, 1) + np.diag(off, -1))
    w = beta[0] * vec[0] ** 2
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w
