"""Dry smooth-punch contact (no meniscus) against published closed forms.

References: Hertz (Johnson 1985, eqs. 4.22-4.23), Shtaerman's power-law punch
(Shtaerman 1949; the paper's (2.12), (2.14), (2.15) at P0 = 0), Segedin's exact
sphere (Segedin 1957) and Sneddon's general formulas (Sneddon 1965) by
quadrature. Units: p* = pi E* = 1, f = A r^(2n) with A = 1.
"""

import math

import numpy as np
import pytest
from scipy.special import factorial2

from capbem.errors import NoEquilibrium
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile
from capbem.equilibrium.ladder import initial_state, solve_at

import naive

DRY = Effects(meniscus=False)


def dfact(k):
    return 1.0 if k <= 0 else float(factorial2(k))


def shtaerman(n, a):
    """Penetration, load and pressure of f = r^(2n) at contact radius a (P0 = 0)."""
    c = dfact(2 * n) / dfact(2 * n - 1) * a ** (2 * n)
    q = dfact(2 * n) / dfact(2 * n + 1) * 4 * n * a ** (2 * n + 1) / math.pi

    def p(r):
        rho = np.asarray(r) / a
        s = sum(dfact(2 * k - 3) / dfact(2 * k - 2) * rho ** (2 * (n - k)) for k in range(1, n + 1))
        return a ** (2 * n - 1) / math.pi ** 2 * (dfact(2 * n) / dfact(2 * n - 1)) ** 2 * np.sqrt(1 - rho ** 2) * s

    return c, q, p


def dry(profile, control, value, **num):
    prob = Problem(profile, control, value, effects=DRY, numerics=Numerics(**num))
    a0 = value if control == "alpha" else 1.0
    return solve_at(prob, initial_state(prob, a0))


def test_shtaerman_pressure_satisfies_the_contact_equation():
    # the reference pressure itself, checked by direct quadrature of (1.5)
    n, a = 2, 0.8
    c, _, p = shtaerman(n, a)
    for r in (0.0, 0.3, 0.79):
        u = naive.displacement(p, r, a)
        assert u == pytest.approx(c - r ** (2 * n), rel=1e-9)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("a", [0.1, 1.0, 3.0])
def test_power_punch_at_given_radius(n, a):
    sol = dry(PowerProfile(n), "alpha", a, tol=1e-10)
    c, q, p = shtaerman(n, a)
    assert sol.c == pytest.approx(c, rel=1e-12)
    assert sol.q == pytest.approx(q, rel=1e-12)
    r = np.linspace(0, a, 50)
    pb = sol.state.operator.pressure(sol.state.response, 0.0, r)
    assert np.max(np.abs(pb - p(r))) < 1e-12 * p(0.0)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_power_punch_at_given_load(n):
    a_ref = 0.7
    _, q, _ = shtaerman(n, a_ref)
    sol = dry(PowerProfile(n), "Q", q, tol=1e-10)
    assert sol.a == pytest.approx(a_ref, rel=1e-11)
    assert sol.stable


def test_negative_load_has_no_dry_equilibrium():
    with pytest.raises(NoEquilibrium):
        dry(PowerProfile(1), "Q", -1.0)


def segedin(R, a):
    """Exact rigid sphere on a half-space (Segedin 1957), E* = 1/pi."""
    L = math.log((R + a) / (R - a))
    return a / 2 * L, ((a * a + R * R) / 2 * L - a * R) / math.pi


@pytest.mark.parametrize("a_over_R", [0.3, 0.6, 0.9])
def test_exact_sphere(a_over_R):
    R = 1.0
    a = a_over_R * R
    c, q = segedin(R, a)
    assert (c, q) == pytest.approx(naive.sneddon_dry(lambda r: r / math.sqrt(R * R - r * r), a), rel=1e-12)
    sol = dry(SphereProfile(R), "alpha", a, tol=1e-10)
    assert sol.c == pytest.approx(c, rel=1e-9)
    assert sol.q == pytest.approx(q, rel=1e-9)


def test_exact_sphere_converges_geometrically_in_the_degree():
    # error ~ theta^degree; the fit of log(error) against degree is the rate
    R, a = 1.0, 0.6
    c, q = segedin(R, a)
    degrees = np.array([2, 4, 6, 8, 10, 12])
    errs = []
    for d in degrees:
        sol = dry(SphereProfile(R), "alpha", a, degree=d)
        errs.append(max(abs(sol.c / c - 1), abs(sol.q / q - 1)))
    rate = -np.polyfit(degrees, np.log10(errs), 1)[0]
    # measured 0.75 decades per degree (5.6e-4 at degree 2, 1.9e-11 at degree 12; 1 ring)
    assert rate > 0.6
    assert errs[-1] < 2e-9


def test_cubic_punch_against_sneddon_quadrature():
    # f = r^3 is not smooth in r^2: the mesh is graded toward the axis
    prof = PolynomialProfile(((1.0, 3.0),))
    a = 0.5
    c, q = naive.sneddon_dry(lambda r: 3 * r * r, a)
    sol = dry(prof, "alpha", a, tol=1e-10)
    assert sol.c == pytest.approx(c, rel=1e-9)
    assert sol.q == pytest.approx(q, rel=1e-9)
    assert sol.residuals["contact"] < 1e-8
