"""Closed-form relations of one state of the series solution (2.12)-(2.22), corrected.

Punch f = r**(2n), integer n >= 1, in the paper's dimensionless variables of
section 2 with A = 1: lengths in L = A**(-1/(2n-1)), pressures in
p* = pi E / (1 - nu**2), loads in p* L**2, volumes in L**3 and the surface
tension K = sigma / (p* L). alpha = a, beta = b, gamma = a / b, rho = r / a.

The fields over rho (pressure, displacement, gap) and the scalar relations
among alpha, beta, gamma, P0, Q and V that ``equilibria`` solves. Each formula
was audited against independent quadrature of (1.1)-(1.7); where the printed
one is wrong the corrected one is used and its docstring says "corrected"
(docs/errata.md).
"""

import math

import numpy as np
from scipy import special

from capbem.series import terms

__all__ = [
    "pressure", "displacement", "penetration", "load", "dry_load", "adhesion_force", "gap",
    "laplace_coefficients", "laplace_pressure", "laplace_root", "volume", "volume_of",
    "simplified_laplace_pressure", "simplified_beta",
]


def pressure(rho, n, alpha, gamma, P0):
    """Contact pressure P(rho) = p / p*, (2.12) corrected (docs/errata.md E2), on the whole surface.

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
    n = terms.check_n(n)
    kappa, _, _, e = terms.coefficients(n)
    g = float(terms.check_gamma(gamma))
    rho = np.asarray(rho, dtype=float)
    x2 = np.minimum(rho * rho, 1.0)
    sq = np.sqrt(1.0 - x2)
    shtaerman = alpha ** (2 * n - 1) / np.pi**2 * kappa**2 * sq * terms.even_poly(e, x2)
    # 1 - (2/pi) arctan(z) = (2/pi) arctan(1/z): no cancellation as z -> 0
    meniscus = (2.0 / np.pi) * np.arctan2(math.sqrt((1.0 - g) * (1.0 + g)), g * sq)
    out = np.where(rho <= 1.0, shtaerman - P0 * meniscus, 0.0)
    outer = np.inf if g == 0.0 else 1.0 / g
    return np.where((rho > 1.0) & (rho <= outer), -P0, out)


def penetration(n, alpha, gamma, P0):
    """Punch penetration C, (2.14): kappa alpha**2n - 2 pi P0 beta sqrt(1 - gamma**2)."""
    n = terms.check_n(n)
    kappa = terms.coefficients(n)[0]
    g = terms.check_gamma(gamma)
    # beta sqrt(1 - gamma**2) = sqrt(b**2 - a**2) = alpha sqrt(1 - g**2) / g
    return kappa * alpha ** (2 * n) - 2.0 * np.pi * P0 * alpha * np.sqrt((1.0 - g) * (1.0 + g)) / g


def displacement(rho, n, alpha, gamma, P0):
    """Surface displacement U(rho) = u / L, (2.13) corrected (docs/errata.md E3), for any rho >= 0.

    For rho > 1:
    U = (2/pi)(C - (alpha rho)**2n) arcsin(1/rho)
        + (2/pi) alpha**2n sqrt(rho**2 - 1) sum_k c_k rho**(2(n-k)) + U_P0
    (printed with (beta rho)**2n for alpha**2n = (beta gamma)**2n), where
    U_P0 = -4 P0 beta [E(gamma rho) - E(arcsin(1/rho), gamma rho)] on the meniscus
    and -4 P0 alpha rho {E(k) - E(arcsin gamma, k) - (1 - k**2)[K(k) - F(arcsin gamma, k)]},
    k = 1/(gamma rho), beyond it (elliptic integrals of modulus k). Inside the
    contact U = C - (alpha rho)**2n, (1.3).
    """
    n = terms.check_n(n)
    kappa = terms.coefficients(n)[0]
    g = float(terms.check_gamma(gamma))
    if g == 0.0:
        raise ValueError("the displacement needs gamma > 0 (a contact)")
    beta = alpha / g
    C = float(penetration(n, alpha, g, P0))
    rho = np.asarray(rho, dtype=float)
    r = np.maximum(rho, 1.0)
    asin = np.arcsin(1.0 / r)
    # (2/pi)(C arcsin(1/rho) - kappa alpha**2n I_n(rho)) is the first two terms of (2.13)
    shape = (2.0 / np.pi) * (C * asin - kappa * alpha ** (2 * n) * terms.outer_moment(n, r))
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
    n = terms.check_n(n)
    lam = terms.coefficients(n)[1]
    return 4.0 * n * lam * np.asarray(alpha, dtype=float) ** (2 * n + 1) / np.pi


def adhesion_force(n, beta, gamma, P0):
    """Capillary adhesion force F_a = Q_dry(alpha) - Q, (3.2) in p* L**2 (docs/errata.md E1).

    F_a = P0 beta**2 (pi - 2 arcsin gamma + 2 gamma sqrt(1 - gamma**2)),
    written with pi - 2 arcsin gamma = 2 arccos gamma. n only validates.
    """
    terms.check_n(n)
    g = terms.check_gamma(gamma)
    return P0 * beta**2 * 2.0 * (np.arccos(g) + g * np.sqrt((1.0 - g) * (1.0 + g)))


def load(n, alpha, gamma, P0):
    """Load Q = q / (p* L**2), (2.15): Q_dry(alpha) - F_a."""
    g = terms.check_gamma(gamma)
    if np.any(g == 0):
        raise ValueError("the load needs gamma > 0; at gamma = 0 use -adhesion_force")
    return dry_load(n, alpha) - adhesion_force(n, alpha / g, g, P0)


def gap(rho, n, alpha, gamma, P0):
    """Gap H(rho) = h / L, (1.1) via (2.18) corrected (docs/errata.md E6), for rho >= 1 (0 inside).

    On the meniscus 1 <= rho <= 1/gamma:
    H = ((alpha rho)**2n - C)(1 - (2/pi) arcsin(1/rho))
        + (2/pi) alpha**2n sqrt(rho**2 - 1) sum_k c_k rho**(2(n-k))
        - 4 P0 beta [E(gamma rho) - E(arcsin(1/rho), gamma rho)]
    with C of (2.14). As printed, (2.18) has rho**2n for (alpha rho)**2n and
    for alpha**2n, the wrong sign of the P0 part of C and of the elliptic term.
    Beyond the meniscus H = f(r) - f(a) + U(r) - U(a) from (2.13).
    """
    n = terms.check_n(n)
    _, _, c, _ = terms.coefficients(n)
    g = float(terms.check_gamma(gamma))
    beta = alpha / g
    C = float(penetration(n, alpha, g, P0))
    rho = np.asarray(rho, dtype=float)
    r = np.clip(rho, 1.0, 1.0 / g)
    sq = np.sqrt((r - 1.0) * (r + 1.0))
    m = np.minimum((g * r) ** 2, 1.0)
    on = ((alpha * r) ** (2 * n) - C) * (2.0 / np.pi) * np.arccos(1.0 / r) \
        + (2.0 / np.pi) * alpha ** (2 * n) * sq * terms.even_poly(c, r * r) \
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
    cancellation near gamma = 1 by ``terms.gap_pressure`` and ``terms.gap_shape``).
    """
    n = terms.check_n(n)
    g = terms.check_gamma(gamma)
    return beta * terms.gap_pressure(g), beta ** (2 * n) * terms.gap_shape(n, g)


def laplace_pressure(n, beta, gamma, K):
    """Laplace pressure P0 = 2K / H(b), (1.2) solved as the root (2.19).

    B1 P0**2 - B2 P0 + K = 0; the printed root (B2 - sqrt(B2**2 - 4 B1 K)) / (2 B1)
    is the branch with P0 -> 0 as K -> 0 (the other root is negative since
    B1 < 0). Written as 2K / (B2 + sqrt(B2**2 - 4 B1 K)), exact as K -> 0
    (docs/errata.md E7).
    """
    return laplace_root(*laplace_coefficients(n, beta, gamma), K)


def laplace_root(B1, B2, K):
    """The root P0 = 2K / (B2 + sqrt(B2**2 - 4 B1 K)) of B1 P0**2 - B2 P0 + K = 0, (2.19)."""
    return 2.0 * K / (B2 + np.sqrt(B2 * B2 - 4.0 * B1 * K))


def volume(n, beta, gamma, P0):
    """Meniscus volume V = v / L**3, (1.6) via (2.20) corrected (docs/errata.md E8).

    V = 2 beta**(2n+2) W - (4 pi / 3) P0 beta**3 G with
    W = lam (2n-1) gamma**(2n+1) s + s/(n+1) sum_{k=0}^n (2k)!!/(2k+1)!! gamma**(2k+1)
        + (kappa gamma**2n - 1/(n+1)) phi,
    G = 4 - 3 gamma - gamma**3 + 3 phi s, s = sqrt(1 - gamma**2), phi = arcsin gamma - pi/2
    (printed with gamma**(2n+2) in the first term of W).
    """
    n = terms.check_n(n)
    g = terms.check_gamma(gamma)
    return volume_of(n, beta, P0, terms.volume_shape(n, g), terms.volume_pressure(g))


def volume_of(n, beta, P0, W, G):
    """V = 2 beta**(2n+2) W - (4 pi / 3) P0 beta**3 G, (2.20), from the shape functions W and G."""
    return 2.0 * beta ** (2 * n + 2) * W - (4.0 * np.pi / 3.0) * P0 * beta**3 * G


def simplified_laplace_pressure(n, beta, gamma, K):
    """P0 of the simplified approach, (2.21): 2K / (beta**2n (1 - gamma**2n))."""
    n = terms.check_n(n)
    return 2.0 * K / (beta ** (2 * n) * terms.one_minus_power(n, terms.check_gamma(gamma)))


def simplified_beta(n, gamma, V):
    """beta of the simplified approach, (2.22): [V (n+1) / (pi D)]**(1/(2n+2)).

    D = 1 - (n+1) gamma**2n + n gamma**(2n+2).
    """
    n = terms.check_n(n)
    return (V * (n + 1) / (np.pi * terms.simplified_shape(n, terms.check_gamma(gamma)))) ** (1.0 / (2 * n + 2))
