"""Audit of the series solution (capbem.analytic) against independent routes.

Every reference value comes from one of: adaptive quadrature (scipy quad, split
at the singular points) of the paper's defining relations (1.1)-(1.7); the
closed form (2.3), itself checked by quadrature here; Hertz (Johnson, Contact
Mechanics, eqs. 3.41-3.42) or Maugis (J. Colloid Interface Sci. 150, 1992) for
n = 1. tests/printed_formulas.py holds the formulas as printed; each erratum
in docs/errata.md has a test below showing the printed form fails the same check.

Units: A = 1 (f = r**2n), p* = 1, so the operator (1.5) is
U(r) = 4 int P(r') K(k) r' dr' / (r + r'), k = 2 sqrt(r r') / (r + r').
"""

import functools
import math

import numpy as np
import pytest
from scipy import integrate, special

from capbem import series as an
from capbem.errors import NoEquilibrium

import printed_formulas as pf

ALPHA = 0.8  # any contact radius: (2.12)-(2.20) hold for every alpha, gamma, P0
P0_TEST = 0.37
FAST = [(n, g) for n in (1, 2) for g in (1e-3, 0.5, 0.99)]
SLOW = [(n, g) for n in range(1, 6) for g in (1e-3, 0.3, 0.7, 0.99) if (n, g) not in FAST]
GRID = [pytest.param(*c, id=f"n{c[0]}-g{c[1]}") for c in FAST] + \
       [pytest.param(*c, id=f"n{c[0]}-g{c[1]}", marks=pytest.mark.slow) for c in SLOW]
TOL = 1e-10


# ---------------------------------------------------------------- quadrature


def quad(f, lo, hi, cuts=()):
    """quad split at the interior cuts (singular points), relative accuracy ~1e-14."""
    pts = sorted({lo, hi, *[c for c in cuts if lo < c < hi]})
    return sum(integrate.quad(f, x0, x1, epsabs=0.0, epsrel=2e-14, limit=500)[0]
               for x0, x1 in zip(pts[:-1], pts[1:]))


def kernel(r, rp):
    """K(k) r' / (r + r') of (1.5); 1 - k**2 = ((r - r') / (r + r'))**2 feeds ellipkm1 without cancellation."""
    s = r + rp
    return special.ellipkm1(max(((r - rp) / s) ** 2, 1e-300)) * rp / s


def u_quad(r, p_in, a, b, P0, cuts=()):
    """(1.5) by quadrature: P = p_in on [0, a], -P0 on (a, b] (1.3); cuts mark steep stretches of p_in."""
    return 4.0 * (quad(lambda x: p_in(x) * kernel(r, x), 0.0, a, (r, *cuts))
                  - P0 * quad(lambda x: kernel(r, x), a, b, (r,)))


def disk_integral(r, c):
    """int_0^c K(k) r' dr' / (r + r'), the closed form (2.3) (checked by test_closed_form_2_3)."""
    if r <= c:
        return c * special.ellipe((r / c) ** 2)
    m = (c / r) ** 2
    return r * (special.ellipe(m) - (1.0 - m) * special.ellipk(m))


class Case:
    """One (n, gamma) state at alpha = ALPHA with independent quadrature results, cached."""

    def __init__(self, n, gamma, P0=P0_TEST, alpha=ALPHA):
        self.n, self.g, self.P0, self.a = n, gamma, P0, alpha
        self.b = alpha / gamma
        self.p_in = lambda x: float(an.pressure(x / alpha, n, alpha, gamma, P0))
        self.C = float(an.penetration(n, alpha, gamma, P0))
        # the meniscus term of (2.12) varies over 1 - rho^2 ~ 1 - gamma^2 near the contact edge
        self.cuts = tuple(alpha * math.sqrt(1 - k * (1 - gamma**2)) for k in (1e-3, 1e-2, 0.1, 1.0))
        # size of the terms of U and H: the relative tolerance refers to it
        self.scale = (2 * n) * alpha ** (2 * n) + 2 * np.pi * P0 * self.b

    def hscale(self, rho):
        """Size of the terms of the gap (1.1) at rho: f(r) enters it."""
        return self.scale + (rho * self.a) ** (2 * self.n)

    @functools.cached_property
    def u_a(self):
        return u_quad(self.a, self.p_in, self.a, self.b, self.P0, self.cuts)

    def u(self, rho):
        return u_quad(rho * self.a, self.p_in, self.a, self.b, self.P0, self.cuts)

    def h(self, rho):
        """Gap (1.1) from the quadrature displacement."""
        r = rho * self.a
        return r ** (2 * self.n) - self.a ** (2 * self.n) + self.u(rho) - self.u_a

    @functools.cached_property
    def volume(self):
        """(1.6) of the gap (1.1) of (1.5): V = 2 pi int_a^b r (f - f(a)) dr + 2 pi int_a^b r U dr - pi (b^2 - a^2) U(a),
        with int_a^b r U dr = 4 int_0^b P(r') r' [Psi(r', b) - Psi(r', a)] dr' by Fubini and the symmetry of the kernel."""
        n, a, b, P0 = self.n, self.a, self.b, self.P0
        shape = 2 * np.pi * ((b ** (2 * n + 2) - a ** (2 * n + 2)) / (2 * n + 2) - a ** (2 * n) * (b * b - a * a) / 2)
        ring = lambda x: x * (disk_integral(x, b) - disk_integral(x, a))
        ru = 4.0 * (quad(lambda x: self.p_in(x) * ring(x), 0.0, a, self.cuts) - P0 * quad(ring, a, b))
        return shape + 2 * np.pi * ru - np.pi * (b * b - a * a) * self.u_a

    @functools.cached_property
    def load(self):
        """(1.7) over the loaded region 0..b."""
        return 2 * np.pi * quad(lambda x: x * self.p_in(x), 0.0, self.a, self.cuts) - np.pi * self.P0 * (self.b**2 - self.a**2)


@functools.lru_cache(maxsize=None)
def case(n, gamma, P0=P0_TEST):
    return Case(n, gamma, P0)


def rhos_outside(g):
    """Points on the meniscus and beyond it (rho = r / a)."""
    return [1.0 + 0.3 * (1 / g - 1), 1 / g, 1.7 / g]


def rel(x, ref, scale=None):
    return abs(x - ref) / (abs(ref) if scale is None else scale)


# ------------------------------------------------- auxiliary integrals of section 2


@pytest.mark.parametrize("r,b", [(0.0, 1.0), (0.3, 1.0), (0.999, 1.0), (1.0, 1.0), (1.5, 1.0), (7.0, 0.5)])
def test_closed_form_2_3(r, b):
    # reference: quadrature of the kernel (1.5) over the disk
    ref = quad(lambda x: kernel(r, x), 0.0, b, (r,))
    assert rel(pf.int_2_3(r, b), ref) < 1e-12
    assert rel(disk_integral(r, b), ref) < 1e-12


@pytest.mark.parametrize("r", [0.0, 0.4, 0.9])
def test_series_2_11(r):
    # reference: f - 4 P0 b E(r/b) from (2.6) with scipy's ellipe
    n, b, P0 = 2, 1.0, 0.3
    assert rel(pf.f1_2_11(r, n, b, P0), r ** (2 * n) - 4 * P0 * b * special.ellipe((r / b) ** 2)) < 1e-12


@pytest.mark.parametrize("n", [1, 2, 5])
def test_integrals_2_16(n):
    d = pf.dfact
    # first and fourth: quadrature
    assert rel(quad(lambda y: y ** (2 * n - 1) / np.sqrt(1 - y * y), 0, 1), d(2 * n - 2) / d(2 * n - 1)) < 1e-12
    assert rel(quad(lambda y: y ** (2 * n - 1) * np.sqrt(1 - y * y), 0, 1), d(2 * n - 2) / d(2 * n + 1)) < 1e-12
    # second: holds with the lower limit rho (as printed the lower limit 0 makes the integrand complex)
    for rho in (0.0, 0.3, 0.9):
        s = sum(d(2 * k - 3) / d(2 * k - 2) * rho ** (2 * (n - k)) for k in range(1, n + 1))
        rhs = d(2 * n - 2) / d(2 * n - 1) * np.sqrt(1 - rho**2) * s
        w = lambda t: (rho * rho + t * t) ** (n - 1)  # x**2 = rho**2 + t**2 removes the root singularity
        assert rel(quad(w, 0, np.sqrt(1 - rho**2)), rhs) < 1e-12


@pytest.mark.parametrize("g", [0.1, 0.6, 0.95])
def test_integral_2_16_third_is_off_by_gamma(g):
    # reference: quadrature of int_0^1 sqrt(1/gamma^2 - x^2) / sqrt(rho^2 - x^2) dx
    for rho in (1.5, 1.3 / g):
        ref = quad(lambda x: np.sqrt(1 / g**2 - x * x) / np.sqrt(rho**2 - x * x), 0, 1)
        assert rel(pf.int_2_16_third(rho, g) / g, ref) < 1e-12  # corrected: right-hand side / gamma
        assert rel(pf.int_2_16_third(rho, g), ref) > 0.04  # printed


@pytest.mark.parametrize("m,rho", [(1, 1.2), (1, 3.0), (3, 1.2), (3, 3.0)])
def test_integral_after_2_17(m, rho):
    ref = quad(lambda x: x ** (2 * m) / np.sqrt(rho**2 - x * x), 0, 1)
    assert rel(pf.int_after_2_17(m, rho), ref) < 1e-12


@pytest.mark.parametrize("g", [0.1, 0.6, 0.95])
def test_integrals_after_2_18(g):
    # references: quadrature; chi as printed
    assert rel(pf.int_rhoE(g), quad(lambda r: r * special.ellipe((r * g) ** 2), 1, 1 / g)) < 1e-12
    f = lambda r: r * special.ellipeinc(np.arcsin(1 / r), (r * g) ** 2)
    assert rel(pf.int_rhoEinc(g), quad(f, 1, 1 / g)) < 1e-12
    for n in (1, 3):
        assert rel(pf.int_rho_arcsin(n, g), quad(lambda r: r ** (2 * n + 1) * np.arcsin(1 / r), 1, 1 / g)) < 1e-12


# ------------------------------------------------------- (2.12)-(2.20) on a grid


@pytest.mark.parametrize("n,g", GRID)
def test_pressure_2_12_and_penetration_2_14(n, g):
    # reference: U from quadrature of (1.5) over P must equal C - f inside the contact (1.3)
    c = case(n, g)
    for rho in (0.0, 0.5, 0.9, 1.0):
        assert rel(c.u(rho) + (rho * c.a) ** (2 * n), c.C, c.scale) < TOL
    assert float(an.pressure(1.0, n, c.a, g, c.P0)) == pytest.approx(-c.P0, rel=1e-15)  # smoothness (1.4)


@pytest.mark.parametrize("n,g", [(1, 0.5), (2, 0.3)])
def test_printed_pressure_2_12_fails(n, g):
    c = case(n, g)
    p_in = lambda x: float(pf.P_2_12(x / c.a, n, c.b, g, c.P0))
    u = [u_quad(rho * c.a, p_in, c.a, c.b, c.P0) + (rho * c.a) ** (2 * n) for rho in (0.0, 0.5, 1.0)]
    assert max(u) - min(u) > 1e-3 * c.scale  # printed: U + f is not constant on the contact


def test_shtaerman_reduction_p0_zero():
    # P0 = 0: the quadrature displacement equals C - f (Shtaerman); n = 1 is Hertz,
    # Johnson (3.41)-(3.42) with R = 1/2, p* = pi E*: Q = 8 a^3 / (3 pi), C = 2 a^2, P(0) = 4 a / pi^2
    for n in (1, 3):
        c = Case(n, 0.5, P0=0.0)
        for rho in (0.0, 0.7):
            assert rel(c.u(rho) + (rho * c.a) ** (2 * n), c.C, c.scale) < TOL
    a = ALPHA
    assert rel(float(an.load(1, a, 0.5, 0.0)), 8 * a**3 / (3 * np.pi)) < 1e-14
    assert rel(float(an.penetration(1, a, 0.5, 0.0)), 2 * a**2) < 1e-14
    assert rel(float(an.pressure(0.0, 1, a, 0.5, 0.0)), 4 * a / np.pi**2) < 1e-14


@pytest.mark.parametrize("n,g", GRID)
def test_displacement_2_13(n, g):
    # reference: quadrature of (1.5)
    c = case(n, g)
    for rho in rhos_outside(g):
        assert rel(float(an.displacement(rho, n, c.a, g, c.P0)), c.u(rho), c.scale) < TOL


@pytest.mark.parametrize("n,g", [(1, 0.5), (2, 0.3)])
def test_printed_displacement_2_13_fails(n, g):
    c = case(n, g)
    for rho in rhos_outside(g):
        assert rel(pf.U_2_13(rho, n, c.b, g, c.P0, c.C), c.u(rho), c.scale) > 1e-2


@pytest.mark.parametrize("n,g", GRID)
def test_load_2_15(n, g):
    # reference: (1.7) by quadrature; (2.15) is confirmed as printed
    c = case(n, g)
    scale = float(an.dry_load(n, c.a) + an.adhesion_force(n, c.b, g, c.P0))
    assert rel(float(an.load(n, c.a, g, c.P0)), c.load, scale) < TOL
    assert rel(pf.Q_2_15(n, c.b, g, c.P0), c.load, scale) < TOL
    # (2.4): q + pi p0 b^2 = 2 pi int_0^a r p1, p1 = P + P0
    p1 = 2 * np.pi * quad(lambda x: x * (c.p_in(x) + c.P0), 0, c.a, c.cuts)
    assert rel(c.load + np.pi * c.P0 * c.b**2, p1, scale) < TOL


@pytest.mark.parametrize("n,g", GRID)
def test_gap_2_18(n, g):
    # reference: (1.1) with U from quadrature of (1.5)
    c = case(n, g)
    for rho in rhos_outside(g):
        assert rel(float(an.gap(rho, n, c.a, g, c.P0)), c.h(rho), c.hscale(rho)) < TOL


@pytest.mark.parametrize("n,g", [(1, 0.5), (2, 0.3)])
def test_printed_gap_2_18_fails(n, g):
    c = case(n, g)
    for rho in rhos_outside(g)[:2]:
        assert rel(pf.H_2_18(rho, n, c.b, g, c.P0), c.h(rho), c.hscale(rho)) > 1e-2


@pytest.mark.parametrize("n,g", GRID)
def test_laplace_2_19(n, g):
    # reference: (1.2), P0 = 2K / H(b), with H(b) from quadrature; the printed root is the right branch
    K = 1e-3
    b = ALPHA / g
    P0 = float(an.laplace_pressure(n, b, g, K))
    B1, B2 = an.laplace_coefficients(n, b, g)
    # the printed form is the same root but cancels when 4 |B1| K << B2^2 (the corrected form does not)
    assert rel(pf.P0_2_19(n, b, g, K), P0) < 1e-14 * (1 + B2**2 / abs(B1 * K))
    c = case(n, g, P0)
    H = c.h(1 / g)
    assert rel(2 * K / H, P0) < TOL * c.hscale(1 / g) / H
    B1, B2 = an.laplace_coefficients(n, b, g)
    assert B1 < 0 < B2  # so the other root (B2 + sqrt(.)) / (2 B1) is negative


@pytest.mark.parametrize("n,g", GRID)
def test_volume_2_20(n, g):
    # reference: (1.6) of the quadrature gap (Case.volume)
    c = case(n, g)
    ref = c.volume
    scale = math.pi * (c.b**2 - c.a**2) * c.hscale(1 / g)  # size of the cancelling terms of (1.6)
    assert rel(float(an.volume(n, c.b, g, c.P0)), ref, scale) < TOL
    assert rel(float(an.volume(n, c.b, g, c.P0)), ref) < 1e-9


@pytest.mark.parametrize("n,g", [(1, 0.5), (2, 0.3), (3, 0.7)])
def test_printed_volume_2_20_fails(n, g):
    c = case(n, g)
    assert rel(pf.V_2_20(n, c.b, g, c.P0), c.volume) > 1e-3


def _tanh_sinh(f, lo, hi, h=1 / 12, tmax=3.2):
    """Double-exponential quadrature: exact to rounding for endpoint-singular f (the gap is (r-a)^3/2 at a)."""
    t = np.arange(-tmax, tmax + h / 2, h)
    u = 0.5 * np.pi * np.sinh(t)
    x = np.tanh(u)
    w = 0.5 * np.pi * np.cosh(t) / np.cosh(u) ** 2 * h
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    keep = np.abs(x) < 1
    return half * sum(wi * f(mid + half * xi) for xi, wi in zip(x[keep], w[keep]))


@pytest.mark.slow
def test_volume_2_20_nested_quadrature():
    # reference: (1.6) integrated directly over the gap (1.1) of quadrature displacements (no Fubini)
    c = Case(2, 0.6)
    ref = 2 * np.pi * _tanh_sinh(lambda r: r * c.h(r / c.a), c.a, c.b)
    assert rel(float(an.volume(2, c.b, 0.6, c.P0)), ref) < 1e-10
    assert rel(ref, c.volume) < 1e-10


# ------------------------------------------------------- (2.7)-(2.10), Galin and Dovnorovich


def _lap_f1(r, n, b, P0):
    """Laplacian of f1 = r^2n - 4 P0 b E(r/b): 4 n^2 r^(2n-2) + 4 P0 E(k) / (b (1 - k^2))."""
    k2 = (r / b) ** 2
    return 4 * n * n * r ** (2 * n - 2) + 4 * P0 * special.ellipe(k2) / (b * (1 - k2))


def _rf1p(r, n, b, P0):
    """r f1'(r) = 2n r^2n - 4 P0 b (E(k) - K(k)), from dE/dk = (E - K)/k."""
    k2 = (r / b) ** 2
    return 2 * n * r ** (2 * n) - 4 * P0 * b * (special.ellipe(k2) - special.ellipk(k2))


def _f1(r, n, b, P0):
    return r ** (2 * n) - 4 * P0 * b * special.ellipe((r / b) ** 2)


@pytest.mark.parametrize("n,g", [(1, 0.5), (3, 0.3)])
def test_galin_load_2_10(n, g):
    # reference: (2.15), confirmed by quadrature of (1.7) in test_load_2_15
    a, P0 = ALPHA, P0_TEST
    b = a / g
    lap = quad(lambda r: _lap_f1(r, n, b, P0) * r * np.sqrt(a * a - r * r), 0, a)
    Q = float(an.load(n, a, g, P0))
    assert rel(2 / np.pi * lap - np.pi * P0 * b * b, Q) < 1e-12  # corrected: - pi P0 b^2
    assert rel(pf.Q_2_10(lap, P0, b), Q) > 1e-2  # printed: - P0 b^2


@pytest.mark.parametrize("rho", [0.0, 0.6])
def test_pressure_2_7(rho):
    # reference: (2.12) corrected, confirmed by quadrature of (1.5)
    n, g, a, P0 = 2, 0.5, ALPHA, P0_TEST
    b = a / g
    # x^2 = rho^2 + w^2 and y = sin(psi) remove both root singularities of (2.7)
    inner = lambda psi: quad(lambda w: _lap_f1(a * np.sin(psi) * np.sqrt(rho**2 + w * w), n, b, P0),
                             0, np.sqrt(1 - rho**2))
    double = quad(lambda psi: np.sin(psi) * inner(psi), 0, np.pi / 2) / a  # int int ... dx dy
    ref = float(an.pressure(rho, n, a, g, P0))
    assert rel(a * a / np.pi**2 * double - P0, ref) < 1e-11  # corrected prefactor a^2 / pi^2
    assert rel(pf.prefactor_2_7(a) * double - P0, ref) > 1.0  # printed pi^2 a^2


def test_displacement_2_8():
    # reference: (1.5) by quadrature
    n, g, P0 = 2, 0.5, P0_TEST
    c = case(n, g)
    a, b, C = c.a, c.b, c.C
    # d/dx (x c - x f1(a x y)) = c - f1(a x y) - (a x y) f1'(a x y)
    gx = lambda x: quad(lambda psi: np.sin(psi) * (C - _f1(a * x * np.sin(psi), n, b, P0)
                                                   - _rf1p(a * x * np.sin(psi), n, b, P0)), 0, np.pi / 2)
    for rho in (1.3, 1.8):
        r = rho * a
        corrected = 2 * a / np.pi * quad(lambda x: gx(x) / np.sqrt(r * r - x * x * a * a), 0, 1)
        printed = 2 * a / np.pi * quad(lambda x: gx(x) * pf.integrand_2_8(x, r, a), 0, 1)
        ref = c.u(rho) + 4 * P0 * b * special.ellipe((r / b) ** 2)
        assert rel(corrected, ref, c.scale) < 1e-11
        assert rel(printed, ref, c.scale) > 1e-2


def test_penetration_condition_2_9():
    # reference: 0 (the condition), with C of (2.14) confirmed by quadrature
    n, g, a, P0 = 2, 0.5, ALPHA, P0_TEST
    b = a / g
    C = float(an.penetration(n, a, g, P0))
    # y = sin(psi): y dy / sqrt(1 - y^2) = sin(psi) d psi; d/dy (C y - y f1(a y)) = C - f1 - (a y) f1'
    corr = quad(lambda p: np.sin(p) * (C - _f1(a * np.sin(p), n, b, P0) - _rf1p(a * np.sin(p), n, b, P0)), 0, np.pi / 2)
    assert abs(corr) < 1e-12 * c_scale(n, a, b, P0)
    df1 = lambda r: _rf1p(r, n, b, P0) / r
    printed = quad(lambda p: pf.integrand_2_9(np.sin(p), a, C, None, df1) * np.cos(p), 1e-300, np.pi / 2)
    assert abs(printed) > 1e-2 * c_scale(n, a, b, P0)


def c_scale(n, a, b, P0):
    return 2 * n * a ** (2 * n) + 2 * np.pi * P0 * b


# ---------------------------------------------------------------- simplified approach, (3.2)


@pytest.mark.parametrize("n,g", [(1, 1e-3), (2, 0.5), (5, 0.99)])
def test_simplified_2_21_2_22(n, g):
    # reference: (1.2) and (1.6) with the rigid gap h = f(r) - f(a), by quadrature
    K, V = 1e-4, 1e-3
    b = float(an.simplified_beta(n, g, V))
    a = g * b
    vol = 2 * np.pi * quad(lambda r: r * (r ** (2 * n) - a ** (2 * n)), a, b)
    assert rel(vol, V) < 1e-12
    assert rel(float(an.simplified_laplace_pressure(n, b, g, K)), 2 * K / (b ** (2 * n) - a ** (2 * n))) < 1e-13
    assert rel(pf.beta_2_22(n, g, V), b) < 1e-11 and rel(pf.P0_2_21(n, b, g, K), 2 * K / (b ** (2 * n) - a ** (2 * n))) < 1e-11


@pytest.mark.parametrize("n,g", [(1, 0.5), (4, 0.2)])
def test_adhesion_force_3_2(n, g):
    # reference: Q_dry(alpha) - Q with both loads from quadrature of (1.7)
    c = case(n, g) if (n, g) in FAST else Case(n, g)
    dry = Case(n, g, P0=0.0).load
    Fa = float(an.adhesion_force(n, c.b, g, c.P0))
    assert rel(Fa, dry - c.load) < 1e-11
    assert rel(pf.Fa_3_2(c.b, g, c.P0), Fa) < 1e-13


def test_maugis_dugdale_n1():
    # reference: Maugis (1992) eqs. for the Dugdale zone a < r < c, m = c/a, in his units
    # (K_M = 4E*/3, sigma0 = p0, w = sigma0 delta_t); here E* = 1/pi, R = 1/2
    R, E = 0.5, 1 / np.pi
    KM = 4 * E / 3
    for a, g, P0 in [(0.3, 0.5, 0.2), (1.2, 0.9, 0.05), (0.05, 0.02, 1.0)]:
        m, s0, w = 1 / g, P0, 1.0
        lam = 2 * s0 * (R / (np.pi * w * KM**2)) ** (1 / 3)
        abar = a * (KM / (np.pi * w * R**2)) ** (1 / 3)
        at = np.arctan(np.sqrt(m * m - 1))
        Pbar = abar**3 - lam * abar**2 * (np.sqrt(m * m - 1) + m * m * at)
        dbar = abar**2 - 4 / 3 * lam * abar * np.sqrt(m * m - 1)
        gapw = lam * abar**2 / 2 * (np.sqrt(m * m - 1) + (m * m - 2) * at) \
            + 4 * lam**2 * abar / 3 * (np.sqrt(m * m - 1) * at - m + 1)  # = h(c) sigma0 / w
        b = a / g
        assert rel(float(an.load(1, a, g, P0)), Pbar * np.pi * w * R) < 1e-13
        assert rel(float(an.penetration(1, a, g, P0)), dbar * (np.pi**2 * w**2 * R / KM**2) ** (1 / 3)) < 1e-13
        assert rel(float(an.gap(1 / g, 1, a, g, P0)), gapw * w / s0) < 1e-12
        B1, B2 = an.laplace_coefficients(1, b, g)
        assert rel(float(2 * B2 - 2 * B1 * P0), gapw * w / s0) < 1e-12


# ------------------------------------------------------------------ claims of section 3


@pytest.mark.parametrize("approach", an.APPROACHES)
def test_claim_fa_equals_minus_q_at_gamma_zero(approach):
    # reference: the limit gamma -> 0 of (2.15), (3.2): Q_dry(alpha) -> 0
    s = an.solve_gamma(1e-9, 2, 1e-4, 1e-4, approach)
    assert abs(s.Fa + s.Q) < 1e-12 * s.Fa


def test_claim_small_gamma_adhesion_force():
    # simplified n = 1: F_a = 2K (pi - 2 asin g + 2 g sqrt(1-g^2)) / (1 - g^2) exactly, so
    # F_a / (2 pi K) = 1 + g^2 - 4 g^3 / (3 pi) + O(g^4); f_a = F_a p* L^2, L = 2R: 4 pi R sigma (1 + g^2 + ...)
    K, V = 1e-4, 1e-4
    for g in (1e-2, 3e-3):
        s = an.solve_gamma(g, 1, K, V, "simplified")
        x = s.Fa / (2 * np.pi * K)
        assert rel(x, 1 + g * g - 4 * g**3 / (3 * np.pi), 1.0) < 2 * g**4
        assert abs(x - 1 - g * g) > 0.5 * 4 * g**3 / (3 * np.pi)  # the cubic term is really there


def test_claim_p0_independent_of_load_simplified_n1():
    # (2.21)-(2.22) with n = 1: b^2 - a^2 = sqrt(2V/pi), P0 = 2K / sqrt(2V/pi)
    K, V = 1e-4, 2e-4
    tr = an.trace(1, K, V, "simplified")
    assert np.allclose(tr["P0"], 2 * K / np.sqrt(2 * V / np.pi), rtol=1e-10, atol=0)


@pytest.mark.parametrize("n", [2, 3, 5])
def test_claim_p0_decreases_with_load_simplified(n):
    tr = an.trace(n, 1e-4, 1e-4, "simplified")
    order = np.argsort(tr["Q"])
    assert np.all(np.diff(tr["P0"][order]) <= 1e-12 * tr["P0"][order][1:])


def test_claim_exact_p0_increases_at_large_load():
    # Fig. 5: exact P0 rises with Q beyond some load, n = 1
    tr = an.trace(1, 1e-4, 1e-4, "exact")
    big = tr["Q"] > 1e-3
    assert np.all(np.diff(tr["P0"][big]) > 0)


# ---------------------------------------------------------------------------- solvers


@pytest.mark.parametrize("approach", an.APPROACHES)
@pytest.mark.parametrize("n,K,V", [(1, 1e-4, 1e-4), (3, 1e-4, 1e-4), (2, 1e-9, 1e-9), (1, 1e-1, 1e-9), (2, 1e-1, 1.0)])
def test_solvers_round_trip(approach, n, K, V):
    po = an.pulloff(n, K, V, approach)
    # the state satisfies its own defining relations
    s = an.solve_gamma(0.5, n, K, V, approach)
    if approach == "exact":
        assert rel(float(an.volume(n, s.beta, s.gamma, s.P0)), V) < 1e-12
        assert rel(float(an.laplace_pressure(n, s.beta, s.gamma, K)), s.P0) < 1e-14
    else:
        assert rel(s.beta, float(an.simplified_beta(n, 0.5, V))) < 1e-14
    eps = np.finfo(float).eps
    for g in (0.3, 0.9, 1 - 1e-5):
        alpha = an.solve_gamma(g, n, K, V, approach).alpha
        st = an.solve_alpha(alpha, n, K, V, approach)
        # gamma is a float: 1 - gamma near 1 is resolved to eps / (1 - gamma) only
        assert rel(st.alpha, alpha) < 1e-12 + 10 * eps / (1 - g)
        roots = an.solve_load(st.Q, n, K, V, approach)
        same = min(roots, key=lambda r: abs(r.alpha - alpha))
        # conditioning of alpha(Q): the rounding of Q = Q_dry - F_a over the slope dQ/dalpha
        cond = (abs(st.Q) + 2 * st.Fa) / abs(st.dQ_dalpha * alpha)
        assert rel(same.alpha, alpha) < 1e3 * eps * cond + 10 * eps / (1 - g) + 1e-12
        assert same.stable == st.stable
        assert all(rel(r.Q, st.Q, abs(st.Q) + r.Fa) < 1e-10 + 1e2 * eps / (1 - r.gamma) for r in roots)
        assert [r.alpha for r in roots] == sorted(r.alpha for r in roots)
    with pytest.raises(NoEquilibrium) as err:
        an.solve_load(po.Q - 0.01 * abs(po.Q), n, K, V, approach)
    assert err.value.pulloff == pytest.approx(po.Q, rel=1e-12)
    assert "pull-off" in str(err.value)


@pytest.mark.parametrize("approach", an.APPROACHES)
@pytest.mark.parametrize("n,K,V", [(1, 1e-4, 1e-4), (3, 1e-4, 1e-4), (1, 1e-1, 1e-9)])
def test_pulloff_is_a_minimum(approach, n, K, V):
    po = an.pulloff(n, K, V, approach)
    if po.gamma > 1e-8:  # interior minimum: dQ/dalpha = 0 there, Q higher on both sides
        assert abs(po.dQ_dalpha) * po.alpha < 1e-5 * abs(po.Q)
        for f in (0.98, 1.02):
            assert an.solve_alpha(f * po.alpha, n, K, V, approach).Q > po.Q
        low, high = an.solve_load(po.Q + 1e-4 * abs(po.Q), n, K, V, approach)[:2]
        assert not low.stable and high.stable
    else:  # minimum at gamma -> 0 (simplified n > 1): F_a = -Q there and Q rises with alpha
        assert po.dQ_dalpha >= 0


def test_bad_arguments():
    for n in (0, 1.5, "2", True):
        with pytest.raises(ValueError):
            an.pressure(0.5, n, 1.0, 0.5, 0.1)
    with pytest.raises(ValueError):
        an.solve_gamma(0.5, 1, 1e-4, 1e-4, approach="rigid")
    with pytest.raises(ValueError):
        an.solve_gamma(1.0, 1, 1e-4, 1e-4)
    s = an.solve_gamma(0.5, 2.0, 1e-4, 1e-4)
    assert s.to_dict()["n"] == 2 and s.to_dict()["approach"] == "exact"
