"""Special functions of the kernel (1.5), numba-compiled on plain floats.

Complete elliptic integrals use the *parameter* m = k**2 (scipy's convention)
and take the complementary parameter m1 = 1 - m where it matters, because m1
is what the geometry gives accurately. ``disk_integral`` is the closed-form
displacement of a uniformly loaded disk (2.3); ``green`` the kernel
G(r, r') = K(m) r' / (r + r'), m = 4 r r' / (r + r')**2.
"""

import math

import numpy as np
from numba import njit

from capbem.calculus.jit import JIT as _JIT, JIT_INNER as _JIT_INNER

_PI = math.pi
_TINY_M1 = 1e-300


# --- complete elliptic integrals -------------------------------------------------


# Near the logarithmic end m1 -> 0 both integrals are series in m1 with a log term (DLMF 19.12.1, 19.12.2):
#   K = sum_n c_n m1**n (L + d_n),   E = 1 + sum_n e_n m1**(n+1) (L + d_n - 1/((2n+1)(2n+2))),
# L = ln(1/sqrt(m1)), c_n = ((1/2)_n/n!)**2, e_n = (1/2)_n (3/2)_n / ((2)_n n!), d_n = psi(1+n) - psi(1/2+n).
# Every term is positive, so the sums carry no cancellation. Below _SERIES_M1 they are a log and two
# Horner sums, where the arithmetic-geometric mean needs 5-9 square roots: the kernels evaluate K there
# at most of their nodes (near-singular points). _SERIES_TERMS makes the tail below 2**-54 of the sum.
_SERIES_M1 = 0.2
_SERIES_TERMS = 22


def _log_series_coefficients(terms):
    """(c_n, c_n d_n, e_n, e_n (d_n - 1/((2n+1)(2n+2)))) for n < terms, as arrays the kernels read."""
    c, e, d = [1.0], [0.5], [math.log(4.0)]
    for n in range(terms - 1):
        c.append(c[-1] * ((n + 0.5) / (n + 1.0)) ** 2)
        e.append(e[-1] * (n + 0.5) * (n + 1.5) / ((n + 2.0) * (n + 1.0)))
        d.append(d[-1] + 1.0 / (n + 1.0) - 1.0 / (n + 0.5))  # psi(x + 1) = psi(x) + 1/x
    n = np.arange(terms)
    c, e, d = np.array(c), np.array(e), np.array(d)
    return c, c * d, e, e * (d - 1.0 / ((2 * n + 1.0) * (2 * n + 2.0)))


def _landen_coefficients(c):
    """g_n with sum_n g_n x**n = (F_E(x) - F_K(x)) / x, from the c_n of F_K = sum_n c_n x**n.

    F_E = sum_n c_n x**n / (1 - 2 n) is the series of E (DLMF 19.5.2) as F_K is that of K.
    """
    n = np.arange(1, c.size + 1)
    c_next = np.append(c[1:], c[-1] * ((c.size - 0.5) / c.size) ** 2)
    return c_next * 2.0 * n / (1.0 - 2.0 * n)


_K_LOG, _K_ONE, _E_LOG, _E_ONE = _log_series_coefficients(_SERIES_TERMS)
_E_LANDEN = _landen_coefficients(_K_LOG)


@njit(**_JIT_INNER)
def _horner(coef, x):
    s = 0.0
    for i in range(coef.size - 1, -1, -1):
        s = s * x + coef[i]
    return s


@njit(**_JIT_INNER)
def _k_sums(m1):
    """The two Horner sums of K's log series (DLMF 19.12.1): K = ln(1/sqrt(m1)) first + second."""
    return _horner(_K_LOG, m1), _horner(_K_ONE, m1)


@njit(**_JIT_INNER)
def _k_series(m1):
    L = -0.5 * math.log(m1)
    A, B = _k_sums(m1)
    return L * A + B


@njit(**_JIT)
def ellipk_parts(m1):
    """(A, B) with K = A ln(1/sqrt(m1)) + B for 0 < m1 <= 1: the split of K at its log end.

    A = sum_{n < _SERIES_TERMS} c_n m1**n, the log series' coefficient of ln(1/sqrt(m1)) cut where
    :func:`_k_series` cuts it (DLMF 19.12.1), and B = K - A ln(1/sqrt(m1)): below _SERIES_M1 the
    series' other Horner sum, above it K less A's share (both terms of order 1 there). The kernels
    integrate the log part with a rule for the weight -ln, on stretches where m1 <= 1/9: the split
    is exact for every m1, but A, a polynomial of degree 21, grows fast off [0, 1], so a Gauss rule
    converges on it only away from m1 = 1 (r' = 0).
    """
    if m1 < _SERIES_M1:
        return _k_sums(m1)
    A = _horner(_K_LOG, m1)
    return A, ellipk_m1(m1) + 0.5 * math.log(m1) * A


@njit(**_JIT_INNER)
def _e_series(m1):
    L = -0.5 * math.log(m1)
    return 1.0 + m1 * (L * _horner(_E_LOG, m1) + _horner(_E_ONE, m1))


@njit(**_JIT_INNER)
def _ellipk_any(m1):
    """K for any m1 > 0: a negative parameter (m1 > 1) by the arithmetic-geometric mean,
    K = pi / (2 AGM(1, sqrt(m1))), which the kernels do not compile in."""
    return _k_agm(m1) if m1 > 1.0 else ellipk_m1(m1)


@njit(**_JIT_INNER)
def _k_agm(m1):
    a = 1.0
    g = math.sqrt(m1)
    for _ in range(60):
        if abs(a - g) <= 1e-16 * a:
            break
        a, g = 0.5 * (a + g), math.sqrt(a * g)
    return _PI / (a + g)


@njit(**_JIT_INNER)
def ellipk_m1(m1):
    """Complete elliptic integral K as a function of m1 = 1 - m (parameter m = k**2).

    The log series below _SERIES_M1. Above it one descending Landen step,
    K(m) = (1 + k1) K(k1**2) with k1 = (1 - k')/(1 + k') = m / (1 + k')**2,
    k' = sqrt(m1) (DLMF 19.8.12), takes the parameter below 0.146, where the
    hypergeometric series K = pi/2 sum_n c_n m**n (DLMF 19.5.1) has converged by
    _SERIES_TERMS. Accurate to a few ulp for 0 < m1 <= 1, the range of every
    kernel (0 <= m <= 1); a negative parameter takes :func:`_ellipk_any`.
    """
    if m1 <= 0.0:
        return np.inf
    if m1 < _SERIES_M1:
        return _k_series(m1)
    kp = math.sqrt(m1)
    k1 = (1.0 - m1) / ((1.0 + kp) * (1.0 + kp))
    return (1.0 + k1) * (0.5 * _PI) * _horner(_K_LOG, k1 * k1)


@njit(**_JIT)
def carlson_rd(x, y, z):
    """Carlson's symmetric integral R_D(x, y, z) by duplication (DLMF 19.36.2)."""
    s = 0.0
    fac = 1.0
    for _ in range(200):
        sx = math.sqrt(x)
        sy = math.sqrt(y)
        sz = math.sqrt(z)
        lam = sx * (sy + sz) + sy * sz
        s += fac / (sz * (z + lam))
        fac *= 0.25
        x = 0.25 * (x + lam)
        y = 0.25 * (y + lam)
        z = 0.25 * (z + lam)
        mu = 0.2 * (x + y + 3.0 * z)
        dx = (mu - x) / mu
        dy = (mu - y) / mu
        dz = (mu - z) / mu
        if max(abs(dx), abs(dy), abs(dz)) < 1.5e-3:
            break
    ea = dx * dy
    eb = dz * dz
    e2 = ea - 6.0 * eb
    e3 = (3.0 * ea - 8.0 * eb) * dz
    e4 = 3.0 * (ea - eb) * eb
    e5 = ea * eb * dz
    series = (
        1.0
        - 3.0 / 14.0 * e2
        + e3 / 6.0
        + 9.0 / 88.0 * e2 * e2
        - 3.0 / 22.0 * e4
        - 9.0 / 52.0 * e2 * e3
        + 3.0 / 26.0 * e5
    )
    return 3.0 * s + fac * series / (mu * math.sqrt(mu))


@njit(**_JIT)
def _e_minus_m1k(m, m1):
    """E(m) - m1 K(m) for 0 <= m <= 1, free of cancellation at both ends: the log series near m1 = 0, the
    Landen form toward m = 0."""
    if m1 < _TINY_M1:
        return 1.0
    if m1 < _SERIES_M1:
        L = -0.5 * math.log(m1)
        e_part = m1 * (L * _horner(_E_LOG, m1) + _horner(_E_ONE, m1))
        A, B = _k_sums(m1)
        return 1.0 + e_part - m1 * (L * A + B)
    return _e_minus_m1k_landen(m1)


@njit(**_JIT_INNER)
def _e_minus_m1k_landen(m1):
    """E - m1 K for 0 < m <= 1 - _SERIES_M1, after the Landen step of :func:`ellipk_m1`.

    With k1 = (1 - k')/(1 + k') and x = k1**2, E = (1 + k') E(k1) - k' K (DLMF 19.8.12) and
    K = (1 + k1) K(k1) give E - m1 K = pi/2 (1 + k') k1 [F_K(x) + k1 (F_E(x) - F_K(x)) / x], whose
    bracket lies near 1 - k1/2: no cancellation as m -> 0, where E - m1 K ~ pi m / 4.
    """
    kp = math.sqrt(m1)
    k1 = (1.0 - m1) / ((1.0 + kp) * (1.0 + kp))
    x = k1 * k1
    return (0.5 * _PI) * (1.0 + kp) * k1 * (_horner(_K_LOG, x) + k1 * _horner(_E_LANDEN, x))


@njit(**_JIT)
def ellipe_m1(m, m1):
    """Complete elliptic integral E(m), given m and m1 = 1 - m consistently.

    The log series below m1 = _SERIES_M1; above it E = m1 K + (E - m1 K), whose two
    terms are positive for 0 <= m <= 1 (:func:`_e_minus_m1k`), so no cancellation
    occurs at either end.
    """
    if m1 < _TINY_M1:
        return 1.0
    if m1 < _SERIES_M1:
        return _e_series(m1)
    return m1 * ellipk_m1(m1) + _e_minus_m1k(m, m1)


@njit(**_JIT)
def disk_integral(r, b):
    """D(r, b) = int_0^b K(k) r' dr' / (r + r'), the closed form (2.3).

    r <= b: b E((r/b)**2);  r > b: r [E((b/r)**2) - (1 - (b/r)**2) K((b/r)**2)].
    The displacement of a unit uniform pressure on the disk of radius b is
    (4/p*) D(r, b).
    """
    if b <= 0.0:
        return 0.0
    if r <= b:
        m = (r / b) ** 2
        m1 = (b - r) * (b + r) / (b * b)
        return b * ellipe_m1(m, m1)
    m = (b / r) ** 2
    m1 = (r - b) * (r + b) / (r * r)
    return r * _e_minus_m1k(m, m1)


@njit(**_JIT_INNER)
def green(r, rp, diff):
    """G(r, r') = K(m) r' / (r + r'); ``diff`` = r - r' passed exactly by the caller."""
    s = r + rp
    if s <= 0.0:
        return 0.0
    m1 = (diff / s) ** 2
    return ellipk_m1(m1) * rp / s


# --- vectorised wrappers used by the Python layer and the tests ------------------


# these take any parameter m <= 1 (m1 >= 0), negative ones too


@njit(**_JIT)
def ellipk_array(m):
    out = np.empty(m.size)
    for i in range(m.size):
        out[i] = _ellipk_any(1.0 - m[i])
    return out


@njit(**_JIT)
def ellipkm1_array(m1):
    out = np.empty(m1.size)
    for i in range(m1.size):
        out[i] = _ellipk_any(m1[i])
    return out


@njit(**_JIT)
def ellipe_array(m):
    out = np.empty(m.size)
    for i in range(m.size):
        m1 = 1.0 - m[i]
        # a negative parameter: E = m1 K + m m1 R_D(0, 1, m1) / 3 (DLMF 19.25.1), two positive terms
        out[i] = m1 * _k_agm(m1) + m[i] * m1 * carlson_rd(0.0, 1.0, m1) / 3.0 if m1 > 1.0 else ellipe_m1(m[i], m1)
    return out


@njit(**_JIT)
def disk_integral_array(r, b):
    out = np.empty(r.size)
    for i in range(r.size):
        out[i] = disk_integral(r[i], b)
    return out
