"""capbem.reference against routes that share none of its algebra.

* the rigid bridge against scipy quadrature and brentq of its defining
  equations (gap, Laplace law, volume);
* D(r, b) against the BEM's own disk_displacement and scipy's elliptic
  integrals;
* the elastic bridge, exact and to first order, against a direct fsolve of
  the elastic bridge equations written here (lift by quadrature of the (2.3)
  displacement), with the measured convergence slopes;
* Maugis-Dugdale against the Adhesion package (Pastewka, Sanner) and against
  capbem's BEM at a fixed Laplace pressure, and its JKR and DMT limits.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from capbem import reference as ref
from capbem.bem.basis import disk_displacement
from capbem.equilibrium.ladder import initial_state, solve_at
from capbem.model.problem import Problem
from capbem.model.profiles import PowerProfile


def rel(x, y, scale=None):
    return abs(x - y) / abs(scale if scale is not None else y)


def slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


# ------------------------------------------------------------------ the rigid bridge


def quad_volume(b, D, n, lift=lambda r: 0.0):
    # V = 2 pi int_0^b r h(r) dr, h = r^2n + D - u (issue 13)
    val, _ = quad(lambda r: r * (r ** (2 * n) + D - lift(r)), 0.0, b, epsabs=0, epsrel=1e-13, limit=200)
    return 2 * math.pi * val


@pytest.mark.parametrize("n", [1, 2])
@pytest.mark.parametrize("D", [0.0, 0.003, 0.02])
def test_rigid_bridge_fixed_pressure(n, D):
    K, P0, ct = 1e-4, 5e-3, 0.8
    hK = 2 * K * ct / P0
    # reference: brentq of the Laplace law P0 h(b) = 2 K cos(theta) with h = b^2n + D
    b = brentq(lambda b: P0 * (b ** (2 * n) + D) - 2 * K * ct, 0, 10, xtol=1e-15, rtol=1e-15)
    rb, rp, rq = ref.rigid_bridge(D, K=K, cos_theta=ct, P0=P0, n=n)
    assert rel(rb, b) < 1e-13 and rp == P0
    assert rel(rq, -P0 * math.pi * b * b) < 1e-13
    if n == 1:
        assert rel(rq, -P0 * math.pi * (hK - D)) < 1e-13


@pytest.mark.parametrize("n", [1, 2])
@pytest.mark.parametrize("D", [0.0, 0.003, 0.02])
def test_rigid_bridge_fixed_volume(n, D):
    K, V, ct = 1e-4, 2e-4, 0.6
    # reference: brentq of the volume by quadrature, then the Laplace law
    b = brentq(lambda b: quad_volume(b, D, n) - V, 1e-6, 2, xtol=1e-15, rtol=1e-15)
    p0 = 2 * K * ct / (b ** (2 * n) + D)
    rb, rp, rq = ref.rigid_bridge(D, K=K, cos_theta=ct, V=V, n=n)
    assert rel(rb, b) < 1e-12 and rel(rp, p0) < 1e-12
    assert rel(rq, -math.pi * p0 * b * b) < 1e-12


def test_rigid_bridge_at_contact_is_4_pi_R_sigma_cos_theta():
    # reference: F = 4 pi R sigma cos(theta) (Israelachvili, Intermolecular and Surface Forces, 3rd ed., ch. 17), any V or P0
    sigma, R, E_star, ct = 0.072, 20e-9, 100e9, math.cos(math.radians(30))
    L, p_star = 2 * R, math.pi * E_star
    K = sigma / (p_star * L)
    for kw in ({"P0": 1e-3}, {"V": 1e-3}):
        _, _, q = ref.rigid_bridge(0.0, K=K, cos_theta=ct, n=1, **kw)
        assert rel(q * p_star * L * L, -4 * math.pi * R * sigma * ct) < 1e-13


def test_rigid_bridge_volume_closed_form_n1():
    # reference: the quadratic pi b^4 / 2 + pi D b^2 = V solved by numpy
    K, V, D = 1e-4, 3e-4, 0.01
    x = max(np.roots([math.pi / 2, math.pi * D, -V]).real)
    b, p0, q = ref.rigid_bridge(D, K=K, V=V)
    assert rel(b * b, x) < 1e-13 and rel(p0, 2 * K / math.sqrt(D * D + 2 * V / math.pi)) < 1e-13


# ------------------------------------------------------------------ the disk displacement


def test_disk_integral_matches_the_bem_basis():
    # reference: capbem.bem.basis.disk_displacement = 4 D(r, b), the paper's (2.3)
    b = 0.7
    r = np.array([0.0, 1e-6, 0.1, 0.35, 0.69, 0.7, 0.71, 1.3, 5.0])
    mine = np.array([ref.disk_integral(x, b) for x in r])
    assert np.max(np.abs(4 * mine - disk_displacement(r, b)) / (4 * mine)) < 1e-13
    assert ref.disk_integral(0.0, b) == pytest.approx(ref.DISK_AXIS * b, rel=1e-15)
    assert ref.disk_integral(b, b) == ref.DISK_EDGE * b


def test_elliptic_integrals_and_disk_moment():
    # reference: scipy.special.ellipk/ellipe (parameter m = k^2) and quadrature of r D(r, b)
    for k in (0.0, 0.2, 0.5, 0.9, 0.999):
        K, E = ref.ellipk_ellipe(k)
        assert rel(K, ellipk(k * k)) < 1e-14 and rel(E, ellipe(k * k)) < 1e-14
    moment, _ = quad(lambda k: k * ellipe(k * k), 0, 1, epsabs=1e-15)
    assert rel(ref.DISK_MOMENT, moment) < 1e-13


# ------------------------------------------------------------------ the elastic bridge


def lift(p0, b):
    # u(r) = 4 p0 D(r, b), D = b E(r/b) for r <= b, (2.3); scipy's E takes m = k^2
    return lambda r: 4 * p0 * b * ellipe((r / b) ** 2)


def direct_bridge(D, K, ct, n, V=None, P0=None):
    """(b, p0) of the elastic bridge by brentq of the Laplace law and of the volume by quadrature."""
    w = 2 * K * ct
    laplace = lambda b, p0: p0 * (b ** (2 * n) + D - lift(p0, b)(b)) - w
    b0, _, _ = ref.rigid_bridge(D, K=K, cos_theta=ct, V=V, P0=P0, n=n)
    if P0 is not None:
        return brentq(lambda b: laplace(b, P0), 0.5 * b0, 2 * b0, xtol=1e-15, rtol=1e-15), P0
    # p0 h(b) = w with h(b) = h0 - 4 p0 b rises with p0 up to its fold at p0 = h0 / (8 b)
    p_of = lambda b: brentq(lambda p: laplace(b, p), 0.0, (b ** (2 * n) + D) / (8 * b), xtol=1e-18, rtol=1e-15)
    vol = lambda b: quad_volume(b, D, n, lift(p_of(b), b)) - V
    b = brentq(vol, 0.9 * b0, 1.5 * b0, xtol=1e-15, rtol=1e-14)
    return b, p_of(b)


# (n, D, V, P0, K0, cos theta, order of the q error); K = K0 t and P0 = P0 t keep h_K fixed
# while E* grows like 1/t. For n = 2 at fixed P0 the eps^2 term of q vanishes identically:
# with y = b^2, y^2 = b0^4 + 4 P0 sqrt(y) gives y = b0^2 + 2 P0 / b0 + 0 P0^2 + O(P0^3).
CASES = [
    (1, 0.01, 1e-4, None, 1e-5, 1.0, 2),
    (2, 0.005, 5e-3, None, 3e-5, 0.7, 2),
    (1, 0.005, None, 3e-3, 3e-5, 1.0, 2),
    (2, 0.01, None, 2e-3, 4e-5, 0.5, 3),
]
STIFFNESS = np.geomspace(1.0, 1e-2, 5)


def scaled(t, n, V, P0, K0, ct):
    return dict(K=K0 * t, cos_theta=ct, V=V, P0=None if P0 is None else P0 * t, n=n)


@pytest.mark.parametrize("n, D, V, P0, K0, ct, order", CASES)
def test_elastic_bridge_is_exact_within_the_model(n, D, V, P0, K0, ct, order):
    for t in STIFFNESS[[0, -1]]:
        kw = scaled(t, n, V, P0, K0, ct)
        b, p0 = direct_bridge(D, kw["K"], ct, n, V=V, P0=kw["P0"])
        rb, rp, rq = ref.elastic_bridge(D, **kw)
        assert rel(rb, b) < 1e-11 and rel(rp, p0) < 1e-11
        assert rel(rq, -math.pi * p0 * b * b) < 1e-11


@pytest.mark.parametrize("n, D, V, P0, K0, ct, order", CASES)
def test_first_order_correction_converges_quadratically(n, D, V, P0, K0, ct, order):
    eps, err, corr = [], [], []
    for t in STIFFNESS:
        kw = scaled(t, n, V, P0, K0, ct)
        b, p0 = direct_bridge(D, kw["K"], ct, n, V=V, P0=kw["P0"])
        q = -math.pi * p0 * b * b
        b1, p1, q1 = ref.elastic_bridge_first_order(D, **kw)
        b0, pr, q0 = ref.rigid_bridge(D, **kw)
        eps.append(ref.bridge_smallness(b0, pr, n))  # from the data: proportional to 1/E*
        err.append([rel(b1, b), rel(q1, q)] + ([] if P0 else [rel(p1, p0)]))
        corr.append([rel(b, b0), rel(q, q0)])  # the exact elastic correction
    eps, err, corr = map(np.array, (eps, err, corr))
    assert 5e-4 < eps.min() < eps.max() < 0.3
    for k, expected in enumerate([2, order, 2][: err.shape[1]]):
        assert slope(eps, err[:, k]) == pytest.approx(expected, abs=0.2)
    for k in range(2):
        assert slope(eps[2:], corr[2:, k]) == pytest.approx(1.0, abs=0.05)
        assert np.all(err[2:, k] < 0.2 * corr[2:, k])


@pytest.mark.parametrize("n, D, V, P0, K0, ct, order", CASES)
def test_touchdown(n, D, V, P0, K0, ct, order):
    kw = dict(K=K0, cos_theta=ct, V=V, P0=P0, n=n)

    def axis_gap(Dt):
        # h(0) = D - u(0), u(0) = 4 p0 D(0, b) with D(0, b) = b E(0)
        b, p0 = direct_bridge(Dt, K0, ct, n, V=V, P0=P0)
        return Dt - lift(p0, b)(0.0)

    Dt, b, p0, q = ref.touchdown_separation(**kw)
    first = ref.touchdown_first_order(**kw)
    assert rel(brentq(axis_gap, 0.5 * first, 2 * first, xtol=1e-16, rtol=1e-14), Dt) < 1e-10
    assert abs(ref.axis_gap(Dt, b, p0)) < 1e-14
    eps = ref.bridge_smallness(b, p0, n)
    assert rel(first, Dt) < 2 * eps


def test_rupture_separation_lian_thornton_adams():
    # reference: Lian, Thornton & Adams, J. Colloid Interface Sci. 161 (1993) 138, D_c = (1 + theta/2) V^(1/3)
    assert ref.rupture_separation(8.0, 0.0) == 2.0
    assert ref.rupture_separation(1e-6, math.pi / 3) == pytest.approx((1 + math.pi / 6) * 1e-2, rel=1e-15)


# ------------------------------------------------------------------ Maugis-Dugdale


MD_GRID = [(lam, A) for lam in (0.3, 1.0, 3.0) for A in (0.2, 0.7, 1.5, 3.0)]


@pytest.mark.parametrize("lam, A", MD_GRID)
def test_maugis_against_the_adhesion_package(lam, A):
    md = pytest.importorskip("Adhesion.ReferenceSolutions.MaugisDugdale")
    # reference: Adhesion's load_and_displacement (Maugis 1992 by scipy brentq), in paper units
    K, ct = 1e-4, 0.9
    w = 2 * K * ct
    lam0, length, force, approach = ref.maugis_scales(w, 1.0)
    P0 = lam / lam0
    a = A * length
    q, c, b = ref.md_paper(a, K=K, P0=P0, cos_theta=ct)
    Pa, da = md.load_and_displacement(a, 0.5, 1 / math.pi, w, P0)
    P, Delta, m = ref.md_state(A, lam)
    # relative to the size of the Hertz and adhesive terms, as both may cancel
    assert rel(q, Pa, force * (A**3 + abs(A**3 - P))) < 1e-12
    assert rel(c, da, approach * (A**2 + abs(A**2 - Delta))) < 1e-12
    assert rel(b, m * a) < 1e-15 and abs(ref.md_gap(A, m, lam) - 1) < 1e-13


@pytest.mark.parametrize("a, P0, ct", [(0.1, 0.03, 1.0), (0.05, 0.3, 0.8), (0.3, 0.005, 1.0)])
def test_maugis_against_the_bem_at_fixed_laplace_pressure(a, P0, ct):
    # reference: capbem's BEM, alpha control at fixed P0 (tests/test_capillary.py)
    K = 1e-4
    prob = Problem(PowerProfile(1), "alpha", a, K=K, P0=P0, cos_theta=ct)
    sol = solve_at(prob, initial_state(prob, a))
    q, c, b = ref.md_paper(a, K=K, P0=P0, cos_theta=ct)
    lam, length, force, approach = ref.maugis_scales(2 * K * ct, P0)
    P, Delta, _ = ref.md_state(a / length, lam)
    A = a / length
    assert rel(sol.b, b) < 1e-8
    assert rel(sol.q, q, force * (A**3 + abs(A**3 - P))) < 1e-8
    assert rel(sol.c, c, approach * (A**2 + abs(A**2 - Delta))) < 1e-8


@pytest.mark.parametrize("A", [0.5, 1.0, 2.0])
def test_jkr_and_dmt_are_the_limits_of_maugis(A):
    # reference: JKR (1971) and DMT (1975) in Maugis' units, Maugis (1992) sec. 6
    PJ, DJ = ref.jkr_load_approach(A)
    PD, DD = ref.dmt_load_approach(A)
    big, small = np.array([1e2, 1e3]), np.array([1e-3, 1e-5])
    jkr = np.array([np.subtract(ref.md_state(A, l)[:2], (PJ, DJ)) for l in big])
    dmt = np.array([np.subtract(ref.md_state(A, l)[:2], (PD, DD)) for l in small])
    assert np.all(np.abs(jkr[-1]) < 1e-5) and np.all(np.abs(dmt[-1]) < 2e-2)
    # JKR is approached as lambda^-2 (load and approach), DMT as lambda (load) and sqrt(lambda)
    assert slope(big, np.abs(jkr[:, 0])) == pytest.approx(-2, abs=0.05)
    assert slope(big, np.abs(jkr[:, 1])) == pytest.approx(-2, abs=0.05)
    assert slope(small, np.abs(dmt[:, 0])) == pytest.approx(1, abs=0.05)
    assert slope(small, np.abs(dmt[:, 1])) == pytest.approx(0.5, abs=0.05)


def test_jkr_against_the_adhesion_package():
    jkr = pytest.importorskip("Adhesion.ReferenceSolutions.JKR")
    # reference: Adhesion's JKR.force and JKR.penetration in SI-like units, R = 1/2, E* = 1/pi
    w, R, Es = 2e-4, 0.5, 1 / math.pi
    _, length, force, approach = ref.maugis_scales(w, 1.0, R=R, E_star=Es)
    for A in (0.5, 1.0, 2.0):
        P, Delta = ref.jkr_load_approach(A)
        a = A * length
        assert rel(P * force, jkr.force(contact_radius=a, radius=R, contact_modulus=Es, work_of_adhesion=w)) < 1e-12
        assert rel(Delta * approach, jkr.penetration(contact_radius=a, radius=R, contact_modulus=Es,
                                                     work_of_adhesion=w)) < 1e-12
