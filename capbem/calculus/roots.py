"""Bracketed root finding and minimisation in one variable (Brent 1973).

Kept here rather than taken from scipy.optimize so that the solve path does
not import scipy at all: importing scipy.optimize costs more than most solves
(README, "What accuracy costs"). tests/test_roots.py checks both against scipy.
"""

import math

from capbem.errors import CapbemError, ConvergenceError

__all__ = ["find_root", "bracketed_root", "minimise"]

_EPS = 2.220446049250313e-16


def find_root(f, a, b, xtol=1e-15, rtol=4 * _EPS, maxiter=200, fa=None, fb=None):
    """A root of f in [a, b], where f(a) and f(b) differ in sign (Brent's method).

    Inverse quadratic interpolation or secant steps, falling back to bisection
    whenever they would not shrink the bracket fast enough. ``fa``/``fb`` are
    f(a)/f(b) when the caller already has them (each f may be a costly solve).
    """
    fa = f(a) if fa is None else fa
    fb = f(b) if fb is None else fb
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0) == (fb > 0):
        raise ValueError("find_root needs f(a) and f(b) of opposite signs")
    c, fc = a, fa
    d = e = b - a
    for _ in range(maxiter):
        if (fb > 0) == (fc > 0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * rtol * abs(b) + 0.5 * xtol
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p, q = 2.0 * m * s, 1.0 - s
            else:
                q, r = fa / fc, fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = m
        else:
            d = e = m
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, m)
        fb = f(b)
    raise RuntimeError(f"find_root did not converge in {maxiter} iterations")


def bracketed_root(f, a, b, what, xtol=1e-15, fa=None, fb=None):
    """:func:`find_root`, with its own failures (no sign change, no convergence) as a ConvergenceError that
    names ``what``; a CapbemError raised by f passes through."""
    try:
        return find_root(f, a, b, xtol=xtol, fa=fa, fb=fb)
    except CapbemError:
        raise
    except (RuntimeError, ValueError) as exc:
        raise ConvergenceError(f"{what}: {exc}") from None


def minimise(f, lo, hi, xatol=1e-7, maxiter=200):
    """A local minimum of f on [lo, hi] (Brent's golden-section and parabolic method).

    Returns (x, f(x)).
    """
    golden = 0.5 * (3.0 - math.sqrt(5.0))
    x = w = v = lo + golden * (hi - lo)
    fx = fw = fv = f(x)
    d = e = 0.0
    for _ in range(maxiter):
        mid = 0.5 * (lo + hi)
        tol1 = math.sqrt(_EPS) * abs(x) + xatol / 3.0
        tol2 = 2.0 * tol1
        if abs(x - mid) <= tol2 - 0.5 * (hi - lo):
            return x, fx
        parabolic = False
        if abs(e) > tol1:
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0:
                p = -p
            q = abs(q)
            if abs(p) < abs(0.5 * q * e) and q * (lo - x) < p < q * (hi - x):
                e, d = d, p / q
                u = x + d
                if u - lo < tol2 or hi - u < tol2:
                    d = math.copysign(tol1, mid - x)
                parabolic = True
        if not parabolic:
            e = (hi - x) if x < mid else (lo - x)
            d = golden * e
        u = x + (d if abs(d) >= tol1 else math.copysign(tol1, d))
        fu = f(u)
        if fu <= fx:
            if u < x:
                hi = x
            else:
                lo = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                lo = u
            else:
                hi = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
    return x, fx
