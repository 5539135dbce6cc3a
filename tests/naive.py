"""Slow scipy references of the numba kernels, for tests only.

Each function integrates the definition directly with scipy.integrate.quad,
splitting at every point where the integrand is singular or changes scale,
so that it shares no code or algorithm with capbem.bem.kernels and capbem.bem.elliptic.
"""

import math
import warnings

from scipy import integrate, special


def _quad(f, a, b, breaks=()):
    pts = sorted({a, b, *[p for p in breaks if a < p < b]})
    total = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", integrate.IntegrationWarning)
        for lo, hi in zip(pts[:-1], pts[1:]):
            total += integrate.quad(f, lo, hi, limit=400, epsabs=1e-16, epsrel=1e-13)[0]
    return total


def _breaks(r):
    """Split points around a log singularity at r, geometric in both directions."""
    out = [r]
    for s in (1e-6, 1e-4, 1e-2, 0.1, 0.5):
        out += [r * (1 - s), r * (1 + s), r + s, r - s]
    return out


def green(r, rp):
    """K(m) r'/(r + r') with m = 4 r r'/(r + r')**2, through scipy's ellipkm1."""
    m1 = ((r - rp) / (r + rp)) ** 2
    return special.ellipkm1(m1) * rp / (r + rp) if m1 > 0 else math.inf


def disk_integral(r, b):
    """int_0^b K(k) r' dr'/(r + r'), the left side of (2.3), by quadrature."""
    return _quad(lambda rp: green(r, rp), 0.0, b, _breaks(r))


def element_integral(r, x0, x1, k, weighted):
    """int_{x0}^{x1} w(r') P_k(xi) G(r, r') dr' with w = sqrt(1 - r'^2) or 1."""

    def f(rp):
        xi = (2.0 * rp - x0 - x1) / (x1 - x0)
        w = math.sqrt(max((1.0 - rp) * (1.0 + rp), 0.0)) if weighted else 1.0
        return w * special.eval_legendre(k, xi) * green(r, rp)

    return _quad(f, x0, x1, _breaks(r) + [1.0 - 1e-8, 1.0 - 1e-4])


def displacement(pressure, r, R, breaks=()):
    """u(r) = 4 int_0^R p(r') G(r, r') dr' (1.5) in units of p*, by quadrature."""
    return 4.0 * _quad(lambda rp: pressure(rp) * green(r, rp), 0.0, R, _breaks(r) + list(breaks))


def sneddon_dry(fprime, a, breaks=()):
    """Penetration and load of a smooth axisymmetric punch (Sneddon 1965).

    delta = a int_0^1 f'(a x) / sqrt(1 - x^2) dx,
    P = 2 E* a^2 int_0^1 x^2 f'(a x) / sqrt(1 - x^2) dx, with E* = 1/pi here.
    Computed with the substitution x = sin(t), which removes the end singularity,
    and split at the radii ``breaks`` in (0, a) where f' is not smooth (a spline's knots).
    """
    t = [math.asin(r / a) for r in breaks if 0.0 < r < a]
    c = _quad(lambda t: fprime(a * math.sin(t)), 0.0, math.pi / 2, t) * a
    q = 2.0 / math.pi * a * a * _quad(lambda t: math.sin(t) ** 2 * fprime(a * math.sin(t)), 0.0, math.pi / 2, t)
    return c, q


def disk_closed_form(r, b):
    """(2.3) through scipy's ellipe/ellipk (parameter m), independent of the kernels."""
    if r <= b:
        return b * special.ellipe((r / b) ** 2)
    m = (b / r) ** 2
    return r * (special.ellipe(m) - (1.0 - m) * special.ellipk(m))


def moment(x0, x1, k, beta, weighted, with_disk):
    """int_{x0}^{x1} w(r) P_k(xi) r [D(r, beta)] dr by quadrature, D from scipy's closed form."""

    def f(r):
        xi = (2.0 * r - x0 - x1) / (x1 - x0)
        w = math.sqrt(max((1.0 - r) * (1.0 + r), 0.0)) if weighted else 1.0
        g = disk_closed_form(r, beta) if with_disk else 1.0
        return w * special.eval_legendre(k, xi) * r * g

    return _quad(f, x0, x1, [1.0 - 1e-8, 1.0 - 1e-4, 1.0 - 1e-2])


def annulus_self(beta):
    """int_1^beta r D(r, beta) dr by quadrature."""
    return _quad(lambda r: r * disk_closed_form(r, beta), 1.0, beta, [beta * (1 - 1e-6), beta * (1 - 1e-3)])


def expanded_pressure(coeffs, edges, degree, weighted, r):
    """The ring expansion w(r) sum_k c_{e,k} P_k(xi_e(r)) at one radius, through scipy's eval_legendre."""
    if not 0.0 <= r <= 1.0:
        return 0.0
    e = max(k for k in range(len(edges) - 1) if edges[k] <= r) if r < edges[-1] else len(edges) - 2
    x0, x1 = edges[e], edges[e + 1]
    xi = (2.0 * r - x0 - x1) / (x1 - x0)
    v = sum(coeffs[e * (degree + 1) + k] * special.eval_legendre(k, xi) for k in range(degree + 1))
    return v * math.sqrt((1.0 - r) * (1.0 + r)) if weighted else v


def sextic_stationary(f, x0, h, side=6):
    """The stationary point of f nearest x0: the root of the derivative of a least-squares sextic
    through f at x0 + k h, |k| <= side. A reference for capbem.calculus.extremum (a quartic on 9
    points): another polynomial order, another stencil, and in the tests another discretisation."""
    import numpy as np

    ks = np.arange(-side, side + 1, dtype=float)
    vals = np.array([f(x0 + h * k) for k in ks])
    coef = np.polyfit(ks, vals - vals[side], 6)
    roots = [r.real for r in np.roots(np.polyder(coef)) if abs(r.imag) < 1e-9 and abs(r.real) < side]
    return x0 + h * min(roots, key=abs)


def rigid_volume(profile, a, b, breaks=()):
    """2 pi int_a^b r (f(r) - f(a)) dr by scipy's quad, split at the profile's breakpoints, with f a
    plain Python callable (not the compiled profile)."""
    f_a = profile(a)
    return 2.0 * math.pi * _quad(lambda r: r * (profile(r) - f_a), a, b, breaks)
