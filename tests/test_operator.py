"""The ring operator (1.5) against closed-form displacements, with convergence rates.

References: the uniform disk (2.3) (Johnson 1985, section 3.4), the Hertz
pressure p = sqrt(1 - r^2) (Johnson 1985, eqs. 3.41-3.42), and a uniform
annulus as the difference of two disks. Units: p* = 1, contact radius 1.
"""

import numpy as np
import pytest

from capbem.bem.mesh import RingMesh, uniform_mesh
from capbem.bem.basis import RingBasis, disk_displacement

import naive

RADII = np.array([0.0, 0.25, 0.5, 0.9, 0.999, 1.0, 1.001, 1.5, 4.0])


def hertz_displacement(r):
    """u for p = sqrt(1 - r^2) on the unit disk, E* = 1/pi (Johnson 3.41a, 3.42b)."""
    r = np.asarray(r, dtype=float)
    inner = np.pi ** 2 * (2.0 - r ** 2) / 4.0
    ro = np.maximum(r, 1.0)
    outer = np.pi / 2 * ((2.0 - ro ** 2) * np.arcsin(1.0 / ro) + np.sqrt(ro ** 2 - 1.0))
    return np.where(r <= 1.0, inner, outer)


def graded_mesh(n, power):
    """Edges 1 - (1 - k/n)^power, crowded toward the edge r = 1."""
    return RingMesh(tuple(1.0 - (1.0 - np.linspace(0.0, 1.0, n + 1)) ** power))


@pytest.mark.parametrize("mesh", [uniform_mesh(1), uniform_mesh(7), graded_mesh(5, 2.0)])
def test_uniform_disk_is_exact(mesh):
    basis = RingBasis(mesh, 0, weighted=False)
    u = basis.displacement_matrix(RADII) @ np.ones(basis.size)
    assert np.allclose(u, disk_displacement(RADII, 1.0), rtol=1e-13, atol=0)


def test_uniform_annulus_is_exact():
    # load 1 on 0.4 <= r <= 1: u = 4 (D(r, 1) - D(r, 0.4))
    mesh = RingMesh((0.0, 0.2, 0.4, 0.7, 1.0))
    basis = RingBasis(mesh, 1, weighted=False)
    coef = basis.fit(lambda r: (r >= 0.4).astype(float))
    pts = np.array([0.0, 0.2, 0.399, 0.4, 0.401, 0.7, 1.0, 1.3, 3.0])
    u = basis.displacement_matrix(pts) @ coef
    ref = disk_displacement(pts, 1.0) - disk_displacement(pts, 0.4)
    assert np.allclose(u, ref, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("degree", [0, 2])
def test_hertz_is_exact_in_the_weighted_basis(degree):
    basis = RingBasis(uniform_mesh(3), degree, weighted=True)
    coef = basis.fit(lambda r: np.sqrt(1 - r * r))
    u = basis.displacement_matrix(RADII) @ coef
    assert np.allclose(u, hertz_displacement(RADII), rtol=1e-13, atol=0)


def loglog_slope(n, err):
    return np.polyfit(np.log(n), np.log(err), 1)[0]


# Unweighted rings see the square-root edge of the Hertz pressure: a uniform
# mesh is limited to O(h^1.5) whatever the degree, a mesh graded toward the
# edge restores the rate of the element (measured: 1.97 for degree 0 with
# power 2, 3.34 for degree 2 with power 7/3; benchmarks/convergence.py).
@pytest.mark.parametrize(
    "degree,power,slope_lo,slope_hi,ceiling",
    [
        (0, 1.0, 1.3, 1.6, 2e-3),
        (2, 1.0, 1.3, 1.6, 2e-4),
        (0, 2.0, 1.8, 2.3, 2e-4),
        (2, 7.0 / 3.0, 3.1, 3.6, 5e-8),
    ],
)
def test_hertz_convergence_with_unweighted_rings(degree, power, slope_lo, slope_hi, ceiling):
    ns = np.array([8, 16, 32, 64])
    errs = []
    for n in ns:
        mesh = uniform_mesh(n) if power == 1.0 else graded_mesh(n, power)
        basis = RingBasis(mesh, degree, weighted=False)
        coef = basis.fit(lambda r: np.sqrt(np.clip(1 - r * r, 0, None)))
        u = basis.displacement_matrix(RADII) @ coef
        errs.append(np.max(np.abs(u - hertz_displacement(RADII))) / hertz_displacement(0.0))
    slope = -loglog_slope(ns, errs)
    assert slope_lo < slope < slope_hi
    assert errs[-1] < ceiling


def _response(basis, a, gamma):
    """The compiled evaluation's LinearResponse on ``basis`` at contact radius a, meniscus to a / gamma
    (None: dry), with the punch r**4 (newton.Evaluator, which runs capbem.bem.kernels.contact_response)."""
    from capbem.equilibrium.newton import Evaluator
    from capbem.model.problem import Effects, Problem
    from capbem.model.profiles import PowerProfile

    effects = Effects(meniscus=gamma is not None)
    prob = Problem(PowerProfile(2), "alpha", a, K=1e-4, V=None if gamma is None else 1e-4, effects=effects)
    return Evaluator(prob, basis).affine(a, 0.0 if gamma is None else 1.0 / gamma - 1.0)


def test_the_cached_check_rows_equal_the_displacement_anywhere():
    # the residual check's rows (midpoints, contact edge) are built once per mesh; they must give what
    # ContactOperator.displacement gives at the same radii, with a meniscus and without
    from capbem.bem.operator import contact_operator

    basis = RingBasis(graded_mesh(4, 2.0), 3, weighted=True)
    op = contact_operator(basis)
    for gamma in (None, 0.6):
        resp = _response(basis, 0.13, gamma).response
        for _ in range(2):  # the second call takes the stored matrix
            u = op.midpoint_displacement(resp, 2e-3)
            assert np.allclose(u, op.displacement(resp, 2e-3, 0.13 * op.midpoints), rtol=1e-14, atol=0)
        assert op.edge_displacement(resp, 2e-3) == pytest.approx(op.displacement(resp, 2e-3, [0.13])[0], rel=1e-14)


@pytest.mark.parametrize("degree,delta", [(2, 0.3), (6, 1e-2), (12, 1e-4)])
def test_the_compiled_meniscus_evaluation_equals_its_parts(degree, delta):
    # reference: the separately tested pieces, composed in numpy: the collocation system [M | -1] solved by
    # LAPACK for the punch r**4 and the unit annulus load (disk_displacement), its load moments;
    # basis.annulus_terms for the b-row, the reciprocity moment and the annulus self-work; the gap at b
    # and the volume by reciprocity from them (Affine's formulas), and scipy's quad for the rigid volume
    from capbem.bem.mesh import contact_mesh
    from capbem.bem.operator import contact_operator

    basis = RingBasis(contact_mesh(None, delta, origin_layers=0), degree, weighted=True)
    op = contact_operator(basis)
    a, beta = 0.2, 1.0 + delta
    b = a * beta
    aff = _response(basis, a, 1.0 / beta)
    resp = aff.response
    A = np.column_stack([basis.displacement_matrix(op.points), -np.ones(op.points.size)])
    sol = np.linalg.solve(A, np.column_stack([-(a * op.points) ** 4 / a, disk_displacement(op.points, beta)]))
    ref = {"coef_dry": sol[:-1, 0], "coef_p": sol[:-1, 1], "c_dry": a * sol[-1, 0], "c_p": a * sol[-1, 1],
           "q_dry": 2 * np.pi * a * a * op.load_moment @ sol[:-1, 0],
           "q_p": 2 * np.pi * a * a * op.load_moment @ sol[:-1, 1] - np.pi * b * b}
    # two LU factorisations (numba's and LAPACK's) agree to the conditioning of the system times eps
    noise = 10 * np.linalg.cond(A) * np.finfo(float).eps
    for name in ("coef_dry", "coef_p"):
        np.testing.assert_allclose(getattr(resp, name), ref[name], rtol=0, atol=noise * np.max(np.abs(ref[name])))
    for name in ("c_dry", "c_p", "q_dry", "q_p"):
        assert getattr(resp, name) == pytest.approx(ref[name], rel=max(noise, 1e-13), abs=1e-300), name
    row, recip, self_work = basis.annulus_terms(beta)
    edge_p = float(disk_displacement(np.array([beta]), beta)[0] - disk_displacement(np.array([1.0]), beta)[0])
    f_a = a ** 4
    ua_dry, ua_p = ref["c_dry"] - f_a, ref["c_p"]
    ring = 0.5 * (b * b - a * a)
    rigid = naive.rigid_volume(lambda r: r ** 4, a, b)
    expect = {
        "h0": b ** 4 - f_a + a * (row - op.edge_row) @ sol[:-1, 0],
        "h1": a * ((row - op.edge_row) @ sol[:-1, 1] - edge_p),
        "v0": rigid + 2 * np.pi * (a ** 3 * (recip - op.edge_moment) @ sol[:-1, 0] - ua_dry * ring),
        "v1": 2 * np.pi * (a ** 3 * ((recip - op.edge_moment) @ sol[:-1, 1] - self_work) - ua_p * ring),
    }
    for name, value in expect.items():
        assert getattr(aff, name) == pytest.approx(value, rel=max(noise, 1e-12), abs=1e-14 * max(1.0, abs(value))), name
