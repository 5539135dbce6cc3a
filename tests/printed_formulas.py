"""The formulas of Goryacheva & Makhovskaya (1999) EXACTLY AS PRINTED.

Used only by tests/test_analytic.py, to show that each printed formula listed
as an erratum in docs/errata.md fails the independent check that its corrected
form (capbem.analytic) passes. Nothing here is corrected; arguments are the
paper's (rho = r/a, beta, gamma, P0, K, V), A = 1.
"""

import math

import numpy as np
from scipy import special


def dfact(k):
    """k!! with (-1)!! = 0!! = 1."""
    return float(math.prod(range(k, 0, -2))) if k > 0 else 1.0


def P_2_12(rho, n, beta, gamma, P0):
    """(2.12) as printed: arctan(rho sqrt((1 - rho**2)/(1 - gamma**2)))."""
    rho = np.asarray(rho, dtype=float)
    s = sum(dfact(2 * k - 3) / dfact(2 * k - 2) * rho ** (2 * (n - k)) for k in range(1, n + 1))
    first = (beta * gamma) ** (2 * n - 1) / np.pi**2 * (dfact(2 * n) / dfact(2 * n - 1)) ** 2 * np.sqrt(1 - rho**2) * s
    return first - P0 * (1 - 2 / np.pi * np.arctan(rho * np.sqrt((1 - rho**2) / (1 - gamma**2))))


def C_2_14(n, beta, gamma, P0):
    return dfact(2 * n) / dfact(2 * n - 1) * (beta * gamma) ** (2 * n) - 2 * np.pi * P0 * beta * np.sqrt(1 - gamma**2)


def U_2_13(rho, n, beta, gamma, P0, C):
    """(2.13) as printed, rho > 1: second term with (beta rho)**2n."""
    rho = float(rho)
    s = sum(dfact(2 * k - 2) / dfact(2 * k - 1) * rho ** (2 * (n - k)) for k in range(1, n + 1))
    u = 2 / np.pi * (C - (rho * beta * gamma) ** (2 * n)) * np.arcsin(1 / rho) \
        + 2 * (beta * rho) ** (2 * n) / np.pi * np.sqrt(rho**2 - 1) * s
    if rho <= 1 / gamma:
        m = (gamma * rho) ** 2
        return u - 4 * (P0 * beta) * (special.ellipe(m) - special.ellipeinc(np.arcsin(1 / rho), m))
    m = 1 / (rho * gamma) ** 2
    ph = np.arcsin(gamma)
    return u - 4 * P0 * rho * beta * gamma * (special.ellipe(m) - special.ellipeinc(ph, m)
                                              - (1 - m) * (special.ellipk(m) - special.ellipkinc(ph, m)))


def Q_2_15(n, beta, gamma, P0):
    return dfact(2 * n) / dfact(2 * n + 1) * 4 * n * (beta * gamma) ** (2 * n + 1) / np.pi \
        - P0 * beta**2 * (np.pi - 2 * np.arcsin(gamma) + 2 * gamma * np.sqrt(1 - gamma**2))


def H_2_18(rho, n, beta, gamma, P0):
    """(2.18) as printed, 1 < rho <= 1/gamma."""
    rho = float(rho)
    s = sum(dfact(2 * k - 2) / dfact(2 * k - 1) * rho ** (-2 * k) for k in range(1, n + 1))
    m = (rho * gamma) ** 2
    return (rho ** (2 * n) - dfact(2 * n) / dfact(2 * n - 1) * (beta * gamma) ** (2 * n)
            - 2 * np.pi * P0 * beta * np.sqrt(1 - gamma**2)) * (1 - 2 / np.pi * np.arcsin(1 / rho)) \
        + 2 * rho ** (2 * n) / np.pi * np.sqrt(rho**2 - 1) * s \
        + 4 * P0 * beta * (special.ellipe(m) - special.ellipeinc(np.arcsin(1 / rho), m))


def B_2_19(n, beta, gamma):
    phi = np.arcsin(gamma) - np.pi / 2
    B1 = 2 * beta * (1 - gamma + phi * np.sqrt(1 - gamma**2))
    s = sum(dfact(2 * k - 2) / dfact(2 * k - 1) * gamma ** (2 * k - 1) for k in range(1, n + 1))
    B2 = beta ** (2 * n) / np.pi * ((dfact(2 * n) / dfact(2 * n - 1) * gamma ** (2 * n) - 1) * phi
                                    + np.sqrt(1 - gamma**2) * s)
    return B1, B2


def P0_2_19(n, beta, gamma, K):
    B1, B2 = B_2_19(n, beta, gamma)
    return (B2 - np.sqrt(B2**2 - 4 * B1 * K)) / (2 * B1)


def V_2_20(n, beta, gamma, P0):
    """(2.20) as printed: gamma**(2n+2) in the first term."""
    phi = np.arcsin(gamma) - np.pi / 2
    sq = np.sqrt(1 - gamma**2)
    s = sum(dfact(2 * k) / dfact(2 * k + 1) * gamma ** (2 * k + 1) for k in range(0, n + 1))
    brace = dfact(2 * n) * (2 * n - 1) / dfact(2 * n + 1) * gamma ** (2 * n + 2) * sq + sq / (n + 1) * s \
        + (dfact(2 * n) / dfact(2 * n - 1) * gamma ** (2 * n) - 1 / (n + 1)) * phi
    return 2 * beta ** (2 * n + 2) * brace - 4 * np.pi / 3 * P0 * beta**3 * (4 - 3 * gamma - gamma**3 + 3 * phi * sq)


def P0_2_21(n, beta, gamma, K):
    return 2 * K / (beta ** (2 * n) * (1 - gamma ** (2 * n)))


def beta_2_22(n, gamma, V):
    return (V * (n + 1) / (np.pi * (1 - (n + 1) * gamma ** (2 * n) + n * gamma ** (2 * n + 2)))) ** (1 / (2 * n + 2))


def Fa_3_2(beta, gamma, P0):
    return P0 * beta**2 * (np.pi - 2 * np.arcsin(gamma) + 2 * gamma * np.sqrt(1 - gamma**2))


def Q_2_10(integral_lap_f1, P0, b):
    """(2.10) as printed, q / p* = (2/pi) int_0^a lap(f1) r sqrt(a**2 - r**2) dr - P0 b**2 (integral given)."""
    return 2 / np.pi * integral_lap_f1 - P0 * b**2


def prefactor_2_7(a):
    """(2.7) as printed: p(r) = pi**2 a**2 p* (double integral) - p0."""
    return np.pi**2 * a**2


def integrand_2_8(x, r, a):
    """(2.8) as printed: the x-integral's kernel x / sqrt(r**2 - x**2 a**2)."""
    return x / np.sqrt(r**2 - x**2 * a**2)


def integrand_2_9(y, a, c, f1, df1):
    """(2.9) as printed: y / sqrt(1 - y**2) d/dy (c y - c f1(a y))."""
    return y / np.sqrt(1 - y**2) * (c - c * a * df1(a * y))


def int_2_16_third(rho, gamma):
    """Third integral of (2.16) as printed (right-hand side)."""
    if rho <= 1 / gamma:
        return special.ellipeinc(np.arcsin(1 / rho), (gamma * rho) ** 2)
    k2 = 1 / (gamma * rho) ** 2
    ph = np.arcsin(gamma)
    return gamma * rho * (special.ellipeinc(ph, k2) - (1 - k2) * special.ellipkinc(ph, k2))


def chi(gamma):
    m = gamma**2
    return -(1 + m) * special.ellipe(m) + (1 - m) * special.ellipk(m)


def int_rhoE(gamma):
    """int_1^{1/gamma} rho E(rho gamma) d rho as printed."""
    return (2 + chi(gamma)) / (3 * gamma**2)


def int_rhoEinc(gamma):
    """int_1^{1/gamma} rho E(arcsin(1/rho), rho gamma) d rho as printed."""
    return (3 * gamma - gamma**3 + chi(gamma)) / (3 * gamma**2)


def int_rho_arcsin(n, gamma):
    """int_1^{1/gamma} rho**(2n+1) arcsin(1/rho) d rho as printed."""
    s = sum(dfact(2 * k - 1) / dfact(2 * k) * gamma ** (2 * (n - k)) for k in range(0, n + 1))
    return (np.arcsin(gamma) - np.pi / 2 * gamma ** (2 * n + 2)
            + gamma * np.sqrt(1 - gamma**2) * dfact(2 * n) / dfact(2 * n + 1) * s) / ((2 * n + 2) * gamma ** (2 * n + 2))


def int_after_2_17(m, rho):
    """int_0^1 x**2m / sqrt(rho**2 - x**2) dx as printed, rho > 1."""
    s = sum(dfact(2 * k - 2) / dfact(2 * k - 1) * rho ** (-2 * k) for k in range(1, m + 1))
    return dfact(2 * m - 1) / dfact(2 * m) * rho ** (2 * m) * (np.arcsin(1 / rho) - np.sqrt(rho**2 - 1) * s)


def int_2_3(r, b):
    """(2.3) as printed: int_0^b K(2 sqrt(r r')/(r+r')) r' dr'/(r+r')."""
    if r <= b:
        return b * special.ellipe((r / b) ** 2)
    k2 = (b / r) ** 2
    return r * (special.ellipe(k2) - (1 - k2) * special.ellipk(k2))


def f1_2_11(r, n, b, P0, terms=4000):
    """(2.11) as printed (series truncated after `terms` terms)."""
    m = np.arange(1, terms + 1)
    c = np.exp(2 * np.cumsum(np.log((2 * m - 1) / (2 * m))))
    return r ** (2 * n) + 2 * np.pi * P0 * b * (np.sum(c / (2 * m - 1) * (r / b) ** (2 * m)) - 1)
