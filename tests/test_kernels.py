"""The numba kernels against scipy and against the quadrature references in naive.py."""

import numpy as np
import pytest
from scipy import special
from scipy.linalg import lu_factor

from capbem.bem import elliptic, kernels, linalg
from capbem.bem.basis import RingBasis, ellipe, ellipk
from capbem.bem.basis import _stretch_rule as stretch_rule
from capbem.bem.mesh import RingMesh, uniform_mesh
from capbem.calculus.quadrature import _log_moments, gauss_legendre, gauss_log, tanh_sinh

import naive

# m on the whole range used, the logarithmic end m -> 1 down to 1 - 1e-16 (closer is m1 input)
M_GRID = np.concatenate(
    [np.linspace(-10.0, 1.0, 4001)[:-1], 1.0 - np.logspace(-16, -1, 600), np.logspace(-300, -1, 100)]
)


def test_ellipk_matches_scipy_to_1e14():
    # reference: scipy.special.ellipk (Cephes), same parameter convention m = k^2
    rel = np.abs(ellipk(M_GRID) / special.ellipk(M_GRID) - 1.0)
    assert rel.max() < 1e-14


def test_ellipk_complementary_matches_scipy_ellipkm1():
    m1 = np.logspace(-300, 1, 3000)
    rel = np.abs(elliptic.ellipkm1_array(m1) / special.ellipkm1(m1) - 1.0)
    assert rel.max() < 1e-14


def test_ellipe_matches_scipy_to_1e14():
    rel = np.abs(ellipe(M_GRID) / special.ellipe(M_GRID) - 1.0)
    assert rel.max() < 1e-14


# m1 across the kernels' whole range [0, 1] (m = 4 r r'/(r + r')**2 and (r/b)**2 lie in [0, 1]), densely
# around the switch from the log series to the Landen step (elliptic._SERIES_M1)
M1_KERNEL = np.concatenate([np.logspace(-300, 0, 3000), elliptic._SERIES_M1 * (1 + np.linspace(-1e-6, 1e-6, 201)),
                            np.linspace(0.0, 1.0, 2001)[1:]])


def test_elliptic_branches_agree_with_scipy_to_a_few_ulp():
    # references: scipy's ellipkm1 (Cephes) and elliprd (Carlson's R_D), E - m1 K = m m1 R_D(0, 1, m1)/3
    # (DLMF 19.25.1); a few ulp (the branches measured 4.4e-16): a bound on rounding, not on truncation
    m1 = M1_KERNEL
    m = 1.0 - m1
    ref_d = m * m1 * special.elliprd(0.0, 1.0, m1) / 3.0
    k = elliptic.ellipkm1_array(m1)
    d = np.array([elliptic._e_minus_m1k(x, y) for x, y in zip(m, m1)])
    e = np.array([elliptic.ellipe_m1(x, y) for x, y in zip(m, m1)])
    assert np.max(np.abs(k / special.ellipkm1(m1) - 1.0)) < 2e-15
    pos = ref_d > 0
    assert np.max(np.abs(d[pos] / ref_d[pos] - 1.0)) < 2e-15
    assert np.max(np.abs(e / (m1 * special.ellipkm1(m1) + ref_d) - 1.0)) < 2e-15


def test_ellip_end_values():
    # K(1) = inf, E(1) = 1, K(0) = E(0) = pi/2 (definitions)
    assert np.isinf(ellipk(np.array([1.0]))[0])
    assert ellipe(np.array([1.0]))[0] == 1.0
    assert ellipk(np.array([0.0]))[0] == pytest.approx(np.pi / 2, rel=1e-16)
    assert ellipe(np.array([0.0]))[0] == pytest.approx(np.pi / 2, rel=1e-16)


def test_carlson_rd_matches_scipy():
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 10, 500), rng.uniform(0, 3, 500)
    z = rng.uniform(1e-6, 5, 500)
    mine = np.array([elliptic.carlson_rd(*v) for v in zip(x, y, z)])
    assert np.max(np.abs(mine / special.elliprd(x, y, z) - 1)) < 1e-14


@pytest.mark.parametrize("r", [0.0, 1e-3, 0.3, 0.9, 0.999, 1.0, 1.001, 1.5, 10.0])
def test_disk_closed_form_matches_quadrature(r):
    # (2.3) evaluated by the kernel vs direct quadrature of its left side
    assert elliptic.disk_integral(r, 1.0) == pytest.approx(naive.disk_integral(r, 1.0), rel=1e-12)


def test_disk_closed_form_is_continuous_at_the_rim():
    b = 0.7
    inside = elliptic.disk_integral(b * (1 - 1e-12), b)
    outside = elliptic.disk_integral(b * (1 + 1e-12), b)
    assert inside == pytest.approx(b, rel=1e-10) and outside == pytest.approx(b, rel=1e-10)


ELEMENTS = [(0.0, 0.3), (0.3, 0.7), (0.7, 0.9), (0.9, 0.99), (0.99, 1.0)]
RADII = [0.0, 1e-4, 0.01, 0.3, 0.31, 0.5, 0.69, 0.7, 0.71, 0.95, 0.9899, 0.995, 1.0, 1.0001, 1.01, 1.5, 3.0]


@pytest.mark.parametrize("weighted", [False, True])
@pytest.mark.parametrize("x0,x1", ELEMENTS)
def test_element_integrals_match_quadrature(weighted, x0, x1):
    gx, gw = gauss_legendre(20)
    lx, lw = stretch_rule(12)
    out = np.empty(5)
    worst = 0.0
    for r in RADII:
        kernels.element_integrals(r, int(weighted), x0, x1, 4, gx, gw, lx, lw, 1.0, out)
        ref = np.array([naive.element_integral(r, x0, x1, k, weighted) for k in range(5)])
        scale = abs(ref[0])
        worst = max(worst, np.max(np.abs(out - ref)) / scale)
    # quad's own accuracy on these log-singular integrands is ~1e-11
    assert worst < 1e-10


@pytest.mark.parametrize("weighted", [False, True])
def test_pressure_values_match_the_legendre_expansion(weighted):
    # reference: scipy's eval_legendre term by term (naive.expanded_pressure), on and between the ring edges
    # and off [0, 1]; the recurrence and the sum round to a few ulp of the coefficients' scale
    edges = np.array([0.0, 0.3, 0.7, 0.9, 0.99, 1.0])
    deg = 6
    c = np.random.default_rng(3).normal(size=(edges.size - 1) * (deg + 1))
    r = np.concatenate([np.linspace(-0.05, 1.05, 223), edges, edges[1:-1] * (1 + 1e-15)])
    mine = kernels.pressure_values(c, edges, deg, int(weighted), r)
    ref = np.array([naive.expanded_pressure(c, edges, deg, weighted, x) for x in r])
    assert np.max(np.abs(mine - ref)) < 1e-13 * np.max(np.abs(c))
    assert np.all(mine[(r < 0) | (r > 1)] == 0.0)


def test_constant_rings_quadrature_equals_disk_differences():
    # two independent routes for piecewise-constant rings: quadrature vs (2.3)
    edges = np.array([0.0, 0.05, 0.2, 0.5, 0.8, 0.95, 1.0])
    pts = np.concatenate([0.5 * (edges[1:] + edges[:-1]), edges, [1.2, 2.0, 7.0]])
    basis = RingBasis(RingMesh(tuple(edges)), 0, weighted=False)
    quad = basis.displacement_matrix(pts) / 4.0
    exact = kernels.ring_matrix_constant(pts, edges)
    assert np.max(np.abs(quad - exact)) < 1e-14 * np.max(np.abs(exact)) * 10


def test_parallel_and_serial_assembly_agree_bitwise():
    basis = RingBasis(uniform_mesh(5), 3)
    gx, gw = gauss_legendre(20)
    lx, lw = stretch_rule(12)
    pts = np.linspace(0, 2, 97)
    args = (pts, 1, basis.mesh.array(), 3, gx, gw, lx, lw, 1.0)
    assert np.array_equal(kernels.influence_matrix(*args), kernels.influence_matrix_parallel(*args))


def test_lu_solve_matches_numpy():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(30, 30))
    b = rng.normal(size=(30, 3))
    lu, piv = lu_factor(A)
    x = linalg.lu_solve(lu, piv.astype(np.int64), b)
    assert np.allclose(x, np.linalg.solve(A, b), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("weighted", [False, True])
@pytest.mark.parametrize("beta", [1.0, 1.001, 1.3, 4.0])
def test_moments_match_quadrature(weighted, beta):
    edges = np.array([0.0, 0.4, 0.8, 0.95, 1.0])
    gx, gw = gauss_legendre(20)
    dx, dw = tanh_sinh()
    m = kernels.weighted_moments(int(weighted), edges, 3, beta, gx, gw, dx, dw)
    for e in range(4):
        for k in range(4):
            row = m[e * 4 + k]
            ref0 = naive.moment(edges[e], edges[e + 1], k, beta, weighted, False)
            ref1 = naive.moment(edges[e], edges[e + 1], k, beta, weighted, True)
            assert row[0] == pytest.approx(ref0, rel=1e-11, abs=1e-14)
            assert row[1] == pytest.approx(ref1, rel=1e-11, abs=1e-14)


@pytest.mark.parametrize("beta", [1.0001, 1.05, 2.0, 10.0])
def test_annulus_self_integral_matches_quadrature(beta):
    dx, dw = tanh_sinh()
    assert kernels.annulus_self_integral(beta, dx, dw) == pytest.approx(naive.annulus_self(beta), rel=1e-12)


@pytest.mark.parametrize("beta", [1.0001, 1.3, 4.0])
def test_annulus_terms_are_the_three_kernels_in_one_pass(beta):
    # reference: influence_matrix, weighted_moments and annulus_self_integral, each checked against
    # quadrature above; the fused kernel runs the same arithmetic, so they agree to the last bit
    edges = np.array([0.0, 0.4, 0.8, 0.95, 1.0])
    gx, gw = gauss_legendre(20)
    dx, dw = tanh_sinh()
    lx, lw = stretch_rule(12)
    row, recip, self_int = kernels.annulus_terms(1, edges, 3, beta, gx, gw, dx, dw, lx, lw, 1.0)
    assert np.array_equal(row, kernels.influence_matrix(np.array([beta]), 1, edges, 3, gx, gw, lx, lw, 1.0)[0])
    assert np.array_equal(recip, kernels.weighted_moments(1, edges, 3, beta, gx, gw, dx, dw)[:, 1])
    assert self_int == kernels.annulus_self_integral(beta, dx, dw)


def test_numba_lu_factor_solves_like_numpy():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(40, 40))
    b = rng.normal(size=(40, 2))
    lu, piv = linalg.lu_factor(A)
    assert np.allclose(linalg.lu_solve(lu, piv, b), np.linalg.solve(A, b), rtol=1e-11, atol=1e-11)


@pytest.mark.parametrize("delta", [0.3, 1e-2, 1e-4])
@pytest.mark.parametrize("degree", [2, 4, 6, 8, 12, 16, 20, 24, 28, 32, 40])
def test_each_degree_s_quadrature_rule_agrees_with_a_rule_twice_as_fine(delta, degree):
    # the basis picks its Gauss, tanh-sinh and log-stretch rules by degree; reference: the same kernels
    # with twice the Gauss points per panel and on the stretch at a log singularity, and half the
    # tanh-sinh step to |t| = 4.5, which converge to rounding independently of the rule under test.
    # The weighted basis (mode 1) is the one every solve uses.
    from capbem.bem.basis import _RULES, _stretch_points
    from capbem.bem.mesh import contact_mesh

    basis = RingBasis(contact_mesh(None, delta, origin_layers=6), degree, weighted=True)
    n, h = next((n, h) for top, n, h in _RULES if top is None or degree <= top)
    pts = np.append(basis.collocation_points(), 1.0)
    # beyond the edge too, down to where the residual re-check's annulus nodes come (1e-8 (b - a))
    pts = np.concatenate([pts, 0.5 * (pts[1:] + pts[:-1]), 1.0 + delta * np.array([1e-10, 1e-6, 1e-2, 1.0, 3.0])])
    gx, gw = gauss_legendre(2 * n)
    dx, dw = tanh_sinh(h / 2.0, 4.5)
    lx, lw = stretch_rule(2 * _stretch_points(degree))
    e, mode = basis.mesh.array(), basis.mode
    fine = 4.0 * kernels.influence_matrix(pts, mode, e, degree, gx, gw, lx, lw, 1.0)
    got = basis.displacement_matrix(pts)
    assert np.max(np.abs(got - fine)) <= 1e-14 * np.max(np.abs(fine))
    beta = 1.0 + delta
    fine_m = kernels.weighted_moments(mode, e, degree, beta, gx, gw, dx, dw)
    got_m = basis.moments(beta)
    for col, scale in ((0, 1.0), (1, 4.0)):
        ref = scale * fine_m[:, col]
        assert np.max(np.abs(got_m[:, col] - ref)) <= 1e-14 * np.max(np.abs(ref))
    row, recip, self_int = basis.annulus_terms(beta)
    refs = (4.0 * v for v in kernels.annulus_terms(mode, e, degree, beta, gx, gw, dx, dw, lx, lw, 1.0))
    for name, value, ref in zip(("row", "recip", "self"), (row, recip, self_int), refs):
        assert np.max(np.abs(value - ref)) <= 1e-14 * np.max(np.abs(ref)), name


def test_log_moments_match_quadrature():
    # reference: scipy's quad of -ln(x) times the monic shifted Legendre polynomials (by their recurrence)
    from scipy import integrate

    def monic(k, x):
        p0, p1 = 1.0, x - 0.5
        for j in range(1, k):
            p0, p1 = p1, (x - 0.5) * p1 - j * j / (4.0 * (4.0 * j * j - 1.0)) * p0
        return p0 if k == 0 else p1

    m = _log_moments(12)
    for k in range(12):
        ref = integrate.quad(lambda x: -np.log(x) * monic(k, x), 0.0, 1.0, epsabs=1e-17, epsrel=1e-13, limit=200)[0]
        assert m[k] == pytest.approx(ref, rel=1e-10, abs=1e-16), k


@pytest.mark.parametrize("n", [5, 10, 14, 26, 46])
def test_gauss_log_rule_is_exact_to_degree_2n_minus_1(n):
    # reference: int_0^1 -ln(x) x**j dx = 1/(j + 1)**2 (closed form); the nodes lie in (0, 1), the weights
    # are positive and sum to int -ln = 1
    # (relative to 1/(j+1)**2: the sums round to ~1e-14 at the highest degrees, whose terms span decades)
    x, w = gauss_log(n)
    assert np.all((x > 0) & (x < 1)) and np.all(w > 0) and abs(w.sum() - 1) < 1e-14
    for j in range(2 * n):
        assert abs(np.sum(w * x ** j) * (j + 1) ** 2 - 1) < 1e-13, j


@pytest.mark.parametrize("m1", [1e-300, 1e-12, 1e-4, 0.05, 0.1999, 0.2, 0.35, 0.7, 0.999, 1.0])
def test_ellipk_parts_add_up_to_k(m1):
    # reference: scipy's ellipkm1 for K; A is the log series' coefficient sum (DLMF 19.12.1), which for
    # small m1 is (2/pi) K at parameter m1 (DLMF 19.5.1) to within its cut-off tail
    A, B = elliptic.ellipk_parts(m1)
    L = -0.5 * np.log(m1)
    assert A * L + B == pytest.approx(special.ellipkm1(m1), rel=4e-16 * max(1.0, L)), m1
    if m1 < 0.2:
        assert A == pytest.approx(2.0 / np.pi * special.ellipk(m1), rel=1e-15)
