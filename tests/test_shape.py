"""The compiled profiles and rigid-gap volume (capbem.model.shape) against independent evaluations:
the closed forms in numpy, scipy's own B-spline evaluation, and scipy's quad (tests/naive.py)."""

from fractions import Fraction
import math

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

from capbem.model import shape
from capbem.model.meniscus import volume_rules
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile, TableProfile

import naive

RADII = np.linspace(0.0, 0.95, 97)


def _compiled(profile, r):
    c = profile.compiled
    return shape.profile_values(c.kind, c.params, c.t, c.c, np.ascontiguousarray(r, dtype=float))


@pytest.mark.parametrize("profile,formula", [
    (PowerProfile(1.37, 2.5), lambda r: 2.5 * r ** 2.74),
    (PowerProfile(2.0), lambda r: r ** 4),
    (PolynomialProfile(((1.0, 2.0), (0.3, 4.5), (-0.05, 6.0))), lambda r: r ** 2 + 0.3 * r ** 4.5 - 0.05 * r ** 6),
    (SphereProfile(1.0), lambda r: 1.0 - np.sqrt(1.0 - r * r)),
])
def test_closed_forms_match_their_formulas(profile, formula):
    # reference: the formula in numpy; the sphere's R - sqrt(R^2 - r^2) cancels at small r, so relative 1e-12
    # on r >= 0.05 and absolute 1e-16 below
    got, want = _compiled(profile, RADII), formula(RADII)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-16)
    assert profile(0.3) == pytest.approx(formula(0.3), rel=1e-13)  # through the profile's __call__


def test_the_table_spline_matches_scipy_including_its_end_pieces():
    # reference: scipy's BSpline evaluation (its C de Boor) of the same mirrored interpolant, on the base
    # interval and just beyond r_max (the end piece continues, as scipy extrapolates)
    r = np.linspace(0.0, 2.0, 23)
    f = r ** 2 + 0.2 * r ** 4 + 0.01 * np.sin(3 * r) * r ** 2
    prof = TableProfile(tuple(r), tuple(f))
    mirrored = make_interp_spline(np.concatenate([-r[:0:-1], r]), np.concatenate([f[:0:-1], f]), k=3)
    x = np.concatenate([np.linspace(0.0, 2.0, 1001), [2.0 * (1 + 1e-13)], r])
    np.testing.assert_allclose(_compiled(prof, x), mirrored(x), rtol=2e-15, atol=4e-16 * f.max())
    np.testing.assert_array_equal(prof(x[:5]), _compiled(prof, x[:5]))


@pytest.mark.parametrize("profile", [
    PowerProfile(1.37, 2.5),
    SphereProfile(1.0),
    TableProfile(tuple(np.linspace(0.0, 1.0, 21)), tuple(np.linspace(0.0, 1.0, 21) ** 2)),
])
def test_a_scalar_radius_gives_the_bits_of_the_array_path(profile):
    # reference: the array evaluation of the same compiled profile; a scalar takes the one-call path, which
    # must not change a bit, and returns a numpy float, whose division by 0 gives inf as numpy's does
    r = np.array([0.0, 1e-300, 0.3, 0.7, 0.95])
    for x, want in zip(r, _compiled(profile, r)):
        for arg in (float(x), np.float64(x), np.array(x)):
            got = profile(arg)
            assert isinstance(got, np.float64) and got.tobytes() == want.tobytes()
    assert profile(1) == profile(1.0)


def _exact_spline(t, c, x):
    """The cubic B-spline (t, c) at x in exact rational arithmetic (de Boor's recursion on Fractions)."""
    t, c, x = [Fraction(v) for v in t], [Fraction(v) for v in c], Fraction(x)
    lo = max(j for j in range(3, len(c)) if t[j] <= x)
    d = c[lo - 3:lo + 1]
    for level in range(1, 4):
        for j in range(3, level - 1, -1):
            i = lo - 3 + j
            w = (x - t[i]) / (t[i + 4 - level] - t[i])
            d[j] = (1 - w) * d[j - 1] + w * d[j]
    return d[3]


def test_a_table_near_its_axis_is_resolved_to_rounding_of_f():
    # hunt-edges draw 3:17 (a gamma control on this 8-row table, a = 5.3e-5): de Boor's convex combinations of
    # coefficients of 0.08 rounded f(5e-5) = 2.6e-9 at 1e-9 relative (f(1e-9) came out negative), the gap
    # f(b) - f(a) at 3e-9 with it, as noise, and Newton stalled 1e4 above the floor it takes for f's rounding (a
    # ConvergenceError). Reference: the same spline (its float knots and coefficients) evaluated exactly, in
    # rationals. The power form's coefficients, from scipy's derivatives at 0, leave 2e-13 (f'(0) ~ 1e-16)
    r = np.linspace(0.0, 2.543318606488497, 8)
    prof = TableProfile(tuple(r), tuple(r ** 2 + 0.5 * r ** 4))
    t, c = prof.compiled.t, prof.compiled.c
    assert float(prof(1e-9)) > 0
    for x in (5.296009432248542e-05, 5.884455e-05, 1e-3, 0.3, 0.36):
        assert float(prof(x)) == pytest.approx(float(_exact_spline(t, c, x)), rel=1e-12, abs=0), x
    a, b = 5.296009432248542e-05, 5.884455e-05
    gap = _exact_spline(t, c, b) - _exact_spline(t, c, a)
    assert float(prof(b)) - float(prof(a)) == pytest.approx(float(gap), rel=1e-12, abs=0)


def test_a_spline_of_another_degree_is_refused():
    with pytest.raises(ValueError, match="cubic, got degree 2"):
        shape.compiled_spline(np.zeros(8), np.zeros(5), 2, np.empty(0))


@pytest.mark.parametrize("profile,a,b", [
    (PowerProfile(2.0), 0.13, 0.177),
    (PowerProfile(0.75), 0.01, 0.5),
    (SphereProfile(1.0), 0.2, 0.9),
    (PolynomialProfile(((1.0, 2.0), (0.3, 4.5))), 0.0, 0.4),
])
def test_the_rigid_volume_matches_quad(profile, a, b):
    # reference: scipy's quad of 2 pi r (f(r) - f(a)) with f the profile's formula evaluated in Python
    c = profile.compiled
    got = shape.rigid_gap_volume(c.kind, c.params, c.t, c.c, c.breaks, a, b, float(profile(a)), *volume_rules())
    want = naive.rigid_volume(lambda r: float(profile(r)), a, b)
    assert got == pytest.approx(want, rel=1e-12)


def test_the_rigid_volume_splits_at_the_knots_inside():
    # reference: quad split at every knot, of the scipy-evaluated spline; the knots inside (a, b) make the
    # compiled rule switch to Gauss-Legendre per piece, exact for the piecewise quartic integrand
    r = np.linspace(0.0, 1.0, 12)
    prof = TableProfile(tuple(r), tuple(r ** 2 + 0.5 * r ** 3))
    c = prof.compiled
    spline = prof._spline
    for a, b in ((0.05, 0.07), (0.05, 0.62), (0.3, 0.99)):
        got = shape.rigid_gap_volume(c.kind, c.params, c.t, c.c, c.breaks, a, b, float(prof(a)), *volume_rules())
        want = naive.rigid_volume(lambda x: float(spline(x)), a, b, breaks=list(c.breaks))
        assert got == pytest.approx(want, rel=1e-12), (a, b)
