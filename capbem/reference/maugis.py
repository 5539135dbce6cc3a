"""The Maugis-Dugdale sphere (Maugis, J. Colloid Interface Sci. 150 (1992) 243) and its JKR and DMT limits.

Maugis' variables: K_M = 4 E* / 3, the Dugdale stress sigma0 acts on
a < r < c, m = c / a, w = sigma0 h0 (h0 the range of the stress),

    A = a / (pi w R**2 / K_M)**(1/3),   P = load / (pi w R),
    Delta = delta / (pi**2 w**2 R / K_M**2)**(1/3),
    lambda = 2 sigma0 (R / (pi w K_M**2))**(1/3).

With mu = sqrt(m**2 - 1) his gap condition (eq. 6.17), load and approach
(sec. 6) read

    lambda A**2 / 2 [mu + (m**2 - 2) atan mu]
        + 4 lambda**2 A / 3 [mu atan mu - m + 1] = 1   (the gap at c is h0),
    P = A**3 - lambda A**2 [mu + m**2 atan mu],
    Delta = A**2 - 4 lambda A mu / 3.

The left side of (6.17) increases with mu from 0 (both brackets have positive
derivatives), so m(A, lambda) is unique; it is solved in mu, where it is
smooth, with the bracket mu + (mu**2 - 1) atan mu = 4 mu**3 / 3 - ... summed
as a series for small mu (JKR side) to avoid cancellation.

Limits (Maugis 1992, sec. 6): lambda -> inf gives JKR (Johnson, Kendall &
Roberts, Proc. R. Soc. A 324 (1971) 301): P = A**3 - sqrt(6 A**3),
Delta = A**2 - 2 sqrt(6 A) / 3; lambda -> 0 gives DMT (Derjaguin, Muller &
Toporov, J. Colloid Interface Sci. 53 (1975) 314): P = A**3 - 2, Delta = A**2.

capbem's meniscus at a fixed Laplace pressure is this model exactly
(tests/test_capillary.py): sigma0 = P0 on a < r < b, so c = b, and
h0 = h_K = 2 K cos(theta) / P0, w = 2 K cos(theta); in paper units the
paraboloid f = r**2 has R = 1/2 and E* = 1/pi (pressures in pi E*), and
capbem's approach c is Maugis' delta.
"""

import math

from capbem.calculus.roots import find_root

__all__ = [
    "md_gap",
    "md_load_approach",
    "md_ratio",
    "md_state",
    "jkr_load_approach",
    "dmt_load_approach",
    "maugis_scales",
    "md_paper",
]

_R_PAPER, _E_PAPER = 0.5, 1.0 / math.pi


def _brackets(mu):
    """(mu + (mu**2 - 1) atan mu, mu atan mu - m + 1) without cancellation."""
    t = math.atan(mu)
    if mu < 0.1:
        # sum_k (-1)**(k+1) 4k / ((2k-1)(2k+1)) mu**(2k+1); 8 terms reach 1e-17 at mu = 0.1
        g1 = sum((-1) ** (k + 1) * 4 * k / ((2 * k - 1) * (2 * k + 1)) * mu ** (2 * k + 1) for k in range(1, 9))
    else:
        g1 = mu + (mu * mu - 1.0) * t
    return g1, mu * t - mu * mu / (math.sqrt(1.0 + mu * mu) + 1.0)


def md_gap(A, m, lam):
    """Left side of Maugis' gap condition (6.17), h(c) / h0: equals 1 on the solution."""
    mu = math.sqrt(max((m - 1.0) * (m + 1.0), 0.0))
    g1, g2 = _brackets(mu)
    return 0.5 * lam * A * A * g1 + 4.0 / 3.0 * lam * lam * A * g2


def md_load_approach(A, m, lam):
    """(P, Delta): Maugis' load and approach at contact radius A and zone ratio m = c / a."""
    mu = math.sqrt(max((m - 1.0) * (m + 1.0), 0.0))
    P = A**3 - lam * A * A * (mu + m * m * math.atan(mu))
    return P, A * A - 4.0 / 3.0 * lam * A * mu


def md_ratio(A, lam):
    """m = c / a solving (6.17) at contact radius A > 0 and Maugis parameter lambda > 0."""
    if not (A > 0 and lam > 0):
        raise ValueError(f"need A > 0 and lambda > 0, got {A}, {lam}")
    def g(mu):
        g1, g2 = _brackets(mu)
        return 0.5 * lam * A * A * g1 + 4.0 / 3.0 * lam * lam * A * g2 - 1.0

    hi = 1.0
    while g(hi) <= 0:
        hi *= 2.0
    mu = find_root(g, 0.0, hi)
    return math.sqrt(1.0 + mu * mu)


def md_state(A, lam):
    """(P, Delta, m) of the Maugis-Dugdale sphere at contact radius A."""
    m = md_ratio(A, lam)
    return md_load_approach(A, m, lam) + (m,)


def jkr_load_approach(A):
    """(P, Delta) of JKR in Maugis' units, the lambda -> inf limit."""
    return A**3 - math.sqrt(6.0 * A**3), A * A - 2.0 / 3.0 * math.sqrt(6.0 * A)


def dmt_load_approach(A):
    """(P, Delta) of DMT in Maugis' units, the lambda -> 0 limit."""
    return A**3 - 2.0, A * A


def maugis_scales(w, sigma0, R=_R_PAPER, E_star=_E_PAPER):
    """(lambda, length, force, approach): Maugis' parameter and his units of a, load and delta.

    Any consistent units; the defaults are capbem's paper units for f = r**2.
    """
    KM = 4.0 * E_star / 3.0
    lam = 2.0 * sigma0 * (R / (math.pi * w * KM * KM)) ** (1.0 / 3.0)
    length = (math.pi * w * R * R / KM) ** (1.0 / 3.0)
    approach = (math.pi**2 * w * w * R / (KM * KM)) ** (1.0 / 3.0)
    return lam, length, math.pi * w * R, approach


def md_paper(a, *, K, P0, cos_theta=1.0):
    """(q, c, b) of capbem's f = r**2 at contact radius a and fixed Laplace pressure P0 (paper units).

    The Maugis-Dugdale state with sigma0 = P0, w = 2 K cos(theta), R = 1/2,
    E* = 1/pi: load q (compressive positive), approach c, meniscus radius b.
    """
    lam, length, force, approach = maugis_scales(2.0 * K * cos_theta, P0)
    P, Delta, m = md_state(a / length, lam)
    return P * force, Delta * approach, m * a
