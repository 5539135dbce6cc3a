"""Table (cubic spline) profiles: ring edges on the knots, and the error estimate against references that do not use it.

A spline's third derivative jumps at every knot. With a knot inside a ring the values converge only
algebraically and erratically in the degree; with ring edges on the knots (``breakpoints``) they converge
as for an analytic profile. References:

* Sneddon (1965), tests/naive.sneddon_dry: the dry penetration and load of any axisymmetric punch at
  contact radius a by quadrature (scipy) of the spline's own derivative, split at its knots; so the
  table's exact answer, not that of the sphere it samples. Under the load q(0.6) the true radius is 0.6.
* Segedin (1957): the dry exact sphere, which the tables sample.
* The AFM tip of examples/afm_tip_smoothed.toml: its root from benchmarks/table_convergence.py (the mesh
  with edges on the knots, every ring split in 2, degree 16; split in 4 agrees to 4e-13).
"""

import math

import numpy as np
import pytest
from scipy import integrate

import naive
from capbem.api.run import bem_solutions
from capbem.bem import mesh as mesh_module
from capbem.bem.mesh import contact_mesh, unresolved
from capbem.calculus.quadrature import tanh_sinh
from capbem.equilibrium.ladder import solve_at
from capbem.errors import ConvergenceError
from capbem.model import meniscus
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile, TableProfile
from capbem.scene.scene import load_scene

R, A = 1.5, 0.6  # the sampled sphere and the contact radius, units of L
DRY = Effects(meniscus=False)
AFM = "examples/afm_tip_smoothed.toml"
# benchmarks/table_convergence.py, "Reference root": the mesh with edges on the knots split in 2, degree 16
AFM_ROOT = {"a": 8.087515770190744e-02, "b": 3.539882154284696e-01, "c": 5.195854100665069e-03,
            "fa": 2.173944025599437e-04}


def sphere_table(rows):
    r = np.linspace(0.0, 1.0, rows)
    return TableProfile(tuple(r), tuple(R - np.sqrt(R * R - r * r)))


def sneddon(profile, a):
    return naive.sneddon_dry(lambda r: float(profile.derivative(r)), a, profile.breakpoints(0.0, a))


def ratio_within_band(est, err, floor=1e-12):
    """The estimate within x10 of the error, over and under; near the floor only the under side is asked."""
    return err / 10 <= est <= 10 * max(err, floor)


def test_every_profile_states_its_breakpoints():
    for p in (PowerProfile(1.0), PowerProfile(1.5), SphereProfile(2.0), PolynomialProfile(((1.0, 2.0), (0.5, 3.0)))):
        assert p.breakpoints().size == 0 and p.breakpoints(0.1, 0.5).size == 0
    table = sphere_table(21)
    knots = np.unique(table._spline.t)
    assert np.array_equal(table.breakpoints(), knots[(knots > 0) & (knots < 1.0)])
    # not-a-knot: the rows but the last-but-one are knots
    assert np.allclose(table.breakpoints(), np.linspace(0.0, 1.0, 21)[1:-2])
    inside = table.breakpoints(0.1, 0.3)
    assert inside.min() > 0.1 and inside.max() < 0.3 and inside.size == 3  # open interval: 0.15, 0.2, 0.25


@pytest.mark.parametrize("smoothing", [None, 1e-4])
def test_scaled_breakpoints_are_the_breakpoints_scaled(smoothing):
    r = np.linspace(0.0, 2.0, 41)
    f = r * r / 4 + (0.0 if smoothing is None else smoothing * np.sin(7 * r) * (r > 0))
    p = TableProfile(tuple(r), tuple(f), smoothing)
    assert np.allclose(p.scaled(2.0).breakpoints(), p.breakpoints() / 2.0, rtol=1e-14)


def test_the_mesh_has_an_edge_on_every_breakpoint():
    points = np.array([0.05, 0.2, 0.3, 0.6123, 0.95, 0.999])
    plain = contact_mesh(None, 0.5, origin_layers=6)
    mesh = contact_mesh(None, 0.5, origin_layers=6, breakpoints=points)
    assert set(plain.edges) <= set(mesh.edges) and unresolved(mesh.edges, points).size == 0
    e = mesh.array()
    for x in points:
        j = int(np.searchsorted(e, x))
        near = min(x - e[j - 1], e[j] - x) if e[j] != x else 0.0
        # on an edge, or left inside within 5 % of its ring's width (0.999, 1e-3 from the contact edge)
        assert near == 0.0 or near <= 0.05 * (e[j] - e[j - 1])
    assert 0.999 not in mesh.edges
    assert contact_mesh(4, None, breakpoints=[0.5]).rings >= 4


def test_beyond_the_cap_the_mesh_reports_what_it_leaves_inside_rings():
    points = np.linspace(0.01, 0.99, 200)
    mesh = contact_mesh(None, None, breakpoints=points)
    assert mesh.rings <= 64 + 1 and unresolved(mesh.edges, points).size > 100


def test_the_rigid_volume_is_exact_across_knots():
    """One tanh-sinh rule across the 6 knots of (0.62, 0.95) is off by 9.4e-10 here (by 2e-6 across the 54 knots
    of the AFM tip, benchmarks/table_convergence.py); Gauss-Legendre on the pieces is exact."""
    p = sphere_table(21)
    prob = Problem(p, "alpha", 0.62, K=1e-3, V=1.0)
    a, b = 0.62, 0.95
    kn = [a, *p.breakpoints(a, b), b]
    exact = 2 * math.pi * sum(integrate.quad(lambda r: r * float(p(r) - p(a)), lo, hi, epsabs=1e-18, epsrel=1e-13)[0]
                              for lo, hi in zip(kn[:-1], kn[1:]))
    assert meniscus.rigid_volume(prob, a, b) == pytest.approx(exact, rel=1e-13)
    x, w = tanh_sinh()
    r = a + (b - a) * x
    across = 2 * math.pi * (b - a) * float(np.sum(w * r * (p(r) - p(a))))
    assert abs(across / exact - 1) > 1e-10


def _fixed_radius_errors(profile, mesh, degrees):
    c_ref, _ = sneddon(profile, A)
    out = []
    for d in degrees:
        prob = Problem(profile, "alpha", A, effects=DRY, numerics=Numerics(degree=d))
        out.append(abs(solve_at(prob, (A, 0.0, 0.0), check=False, stability=False, mesh=mesh).c / c_ref - 1))
    return np.array(out)


def test_edges_on_the_knots_converge_where_knots_inside_rings_do_not():
    """Measured: edges on the knots 3.5e-10, 4.2e-12, 2.0e-13 at degrees 4, 8, 12 (slope 6.9);
    the graded mesh without them 4.1e-7, 5.3e-8, 7.9e-8 (it gains nothing from 8 to 12)."""
    p = sphere_table(21)
    degrees = (4, 8, 12)
    knots = _fixed_radius_errors(p, contact_mesh(None, None, origin_layers=6, breakpoints=p.breakpoints(0, A) / A),
                                 degrees)
    plain = _fixed_radius_errors(p, contact_mesh(None, None, origin_layers=6), degrees)
    slope = -np.polyfit(np.log(degrees), np.log(knots), 1)[0]
    assert slope > 5.0 and knots[-1] < 1e-12
    assert plain[-1] > 1e4 * knots[-1] and plain[-1] > 0.5 * plain[1]


@pytest.mark.parametrize("tol", [1e-4, 1e-6, 1e-8, 1e-10])
def test_a_dry_table_estimate_is_within_the_band(tol):
    """Under the load of Sneddon's q(0.6) for the table, a = 0.6: measured est / err 1.97 (tol 1e-4, 1e-6),
    0.36 (1e-8, 1e-10; degree 6)."""
    p = sphere_table(21)
    c_ref, q_ref = sneddon(p, A)
    s = bem_solutions(Problem(p, "Q", q_ref, effects=DRY, numerics=Numerics(tol=tol)))[0]
    assert not unresolved(s.mesh.edges, p.breakpoints(0.0, s.a) / s.a).size
    for name, err in (("a", abs(s.a / A - 1)), ("c", abs(s.c / c_ref - 1))):
        assert err < tol
        assert ratio_within_band(s.error_estimate[name], err), (name, err, s.error_estimate[name])


def test_the_table_answer_approaches_the_sphere_as_the_rows_refine():
    """The spline samples the sphere with error O(h**3) in f' (Segedin 1957 for the sphere): the table's
    penetration at a = 0.6 differs from the sphere's by 4.9e-7, 5.1e-8, 4.9e-9 at 21, 41, 81 rows
    (slope 3.3 in the row spacing), while the BEM meets Sneddon's quadrature of each table within its tol."""
    L = math.log((R + A) / (R - A))
    c_sphere = A / 2 * L
    gaps = []
    for rows in (21, 41, 81):
        p = sphere_table(rows)
        s = solve_at(Problem(p, "alpha", A, effects=DRY, numerics=Numerics(tol=1e-10)), (A, 0.0, 0.0), check=False,
                     stability=False)
        assert s.c == pytest.approx(sneddon(p, A)[0], rel=1e-10)
        gaps.append(abs(s.c / c_sphere - 1))
    slope = -np.polyfit(np.log([20, 40, 80]), np.log(gaps), 1)[0]
    assert 3.0 < slope < 4.0


def test_the_afm_example_estimate_is_within_the_band():
    """Before the edges on the knots: a at 1.5e-6 from the reference with an estimate of 1.2e-8 (x124 under)."""
    prob = load_scene(AFM).problem()
    s = bem_solutions(prob)[0]
    assert not unresolved(s.mesh.edges, prob.profile.breakpoints(0.0, s.a) / s.a).size
    scales = {"a": s.a, "b": s.b, "c": s.c, "fa": s.error_scales()[5]}
    for name, ref in AFM_ROOT.items():
        err = abs(getattr(s, name) - ref) / abs(scales[name])
        assert err < prob.numerics.tol
        assert ratio_within_band(s.error_estimate[name], err), (name, err, s.error_estimate[name])


def test_beyond_the_cap_the_estimate_takes_no_credit(monkeypatch):
    """Three knots as edges and eight inside rings: the levels are erratic (c at degrees 12, 14, 16, 20:
    -1.3e-9, -1.5e-9, -7.9e-11, +3.7e-10), so a level is measured by the one before it as well as by the
    next. Measured est / err: a 15, 2.5, 1.4; c 70, 2.3, 2.9 at tol 1e-4, 1e-6, 1e-8 (over at 1e-4: the
    price of no credit); tol 1e-10 is not reached. By the next level alone a was at x0.097 at tol 1e-8."""
    monkeypatch.setattr(mesh_module, "_MAX_BREAKPOINTS", 3)
    p = sphere_table(21)
    c_ref, q_ref = sneddon(p, A)
    for tol in (1e-4, 1e-6, 1e-8):
        s = bem_solutions(Problem(p, "Q", q_ref, effects=DRY, numerics=Numerics(tol=tol)))[0]
        assert unresolved(s.mesh.edges, p.breakpoints(0.0, s.a) / s.a).size
        for name, err in (("a", abs(s.a / A - 1)), ("c", abs(s.c / c_ref - 1))):
            assert err / 10 <= s.error_estimate[name] <= 100 * err, (tol, name, err, s.error_estimate[name])
    with pytest.raises(ConvergenceError, match="breakpoints of the profile inside rings"):
        bem_solutions(Problem(p, "Q", q_ref, effects=DRY, numerics=Numerics(tol=1e-10)))
