"""The punch profiles and the rigid-gap volume, compiled: the one implementation of f(r) and of (1.6)'s rigid part.

A profile is compiled to plain arrays (:class:`CompiledProfile`): a kind and its numbers. The
closed forms are a sum of powers c_k r**p_k (the paper's punch A r**(2n) is one term) or the
sphere; a table is its cubic B-spline, evaluated by de Boor's algorithm (de Boor, A Practical
Guide to Splines, 1978, ch. X), and on its first piece, at the axis, in power form (where f ~ r**2
is far below the coefficients de Boor combines). Every evaluation of f, from Python (the profiles' ``__call__``)
or from a kernel of capbem.bem (one meniscus evaluation in one compiled call), runs
:func:`profile_value`, and every rigid-gap volume :func:`rigid_gap_volume`. Laplace's law (1.2) is
here too (:func:`laplace_ratio_value`), for the compiled Newton loop and for Python alike.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from capbem.calculus.jit import JIT as _JIT, JIT_INNER as _JIT_INNER

__all__ = ["CompiledProfile", "POWERS", "SPHERE", "SPLINE", "PIECE_POINTS", "compiled_powers", "compiled_sphere",
           "compiled_spline", "compiled_values", "profile_values", "profile_value", "rigid_gap_volume",
           "laplace_ratio_value"]

POWERS, SPHERE, SPLINE = 0, 1, 2
PIECE_POINTS = 8  # Gauss-Legendre points per piece of a piecewise profile

_EMPTY = np.empty(0)
_EMPTY.setflags(write=False)


class CompiledProfile(NamedTuple):
    """f(r) as plain arrays. ``params``: [c_0, p_0, c_1, p_1, ...] (POWERS), [R] (SPHERE), a SPLINE's
    piece at the axis [x_1, p_0, p_1, p_2, p_3] (f = sum p_j r**j on [0, x_1); or none); a SPLINE's
    knots ``t`` and coefficients ``c`` (degree 3); ``breaks``: the radii in (0, r_max) where f is not
    analytic (a spline's interior knots, sorted; none for the closed forms)."""

    kind: int
    params: np.ndarray
    t: np.ndarray = _EMPTY
    c: np.ndarray = _EMPTY
    breaks: np.ndarray = _EMPTY


def _frozen(values):
    a = np.ascontiguousarray(values, dtype=float)
    a.setflags(write=False)
    return a


def compiled_powers(terms):
    """The POWERS profile sum c r**p of ``terms`` ((c, p) pairs)."""
    return CompiledProfile(POWERS, _frozen([v for term in terms for v in term]))


def compiled_sphere(radius):
    return CompiledProfile(SPHERE, _frozen([radius]))


def compiled_spline(t, c, k, breaks, axis_piece=()):
    """A cubic (k = 3) B-spline with knots t and coefficients c; breaks as in :class:`CompiledProfile`;
    ``axis_piece`` = (x_1, p_0, p_1, p_2, p_3), the spline's polynomial sum p_j r**j on [0, x_1), or ()."""
    if k != 3:
        raise ValueError(f"a compiled profile spline must be cubic, got degree {k}")
    return CompiledProfile(SPLINE, _frozen(axis_piece), _frozen(t), _frozen(c), _frozen(breaks))


def compiled_values(profile, r):
    """f(r) of a :class:`CompiledProfile` at radii r (any shape), as numpy evaluates a formula: a float for
    a scalar r, an array of r's shape otherwise."""
    if isinstance(r, (float, int)):  # a scalar: one compiled call, without the array round trip
        return np.float64(profile_value(profile.kind, profile.params, profile.t, profile.c, float(r)))
    r = np.asarray(r, dtype=float)
    out = profile_values(profile.kind, profile.params, profile.t, profile.c, np.ascontiguousarray(r.ravel()))
    return out[0] if r.ndim == 0 else out.reshape(r.shape)


@njit(**_JIT)
def _spline_value(t, c, x):
    """de Boor's algorithm for the cubic B-spline (t, c) at x; outside the base interval the end piece
    continues (as scipy's BSpline extrapolates)."""
    k = 3
    n = c.size
    lo, hi = k, n  # the interval l with t[l] <= x < t[l + 1], k <= l < n
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if t[mid] <= x:
            lo = mid
        else:
            hi = mid
    d = np.empty(k + 1)
    for j in range(k + 1):
        d[j] = c[lo - k + j]
    for level in range(1, k + 1):
        for j in range(k, level - 1, -1):
            i = lo - k + j
            w = (x - t[i]) / (t[i + k + 1 - level] - t[i])
            d[j] = (1.0 - w) * d[j - 1] + w * d[j]
    return d[k]


@njit(**_JIT)
def profile_value(kind, params, t, c, r):
    """f(r) of a compiled profile (see :class:`CompiledProfile`)."""
    if kind == POWERS:
        s = 0.0
        for k in range(params.size // 2):
            s += params[2 * k] * r ** params[2 * k + 1]
        return s
    if kind == SPHERE:
        R = params[0]
        # r**2 / (R + sqrt(R**2 - r**2)) avoids the cancellation of R - sqrt(...)
        return r * r / (R + math.sqrt((R - r) * (R + r)))
    if params.size == 5 and 0.0 <= r < params[0]:
        # the piece at the axis in power form: de Boor's convex combinations of coefficients of the size of
        # the piece's far end round f(r) ~ r**2 at eps times those (f(5e-5) = 2.6e-9 to 1e-8 relative on an
        # 8-row table to r = 2.5), and with it the gap f(b) - f(a) of a small contact
        return ((params[4] * r + params[3]) * r + params[2]) * r + params[1]
    return _spline_value(t, c, r)


@njit(**_JIT)
def profile_values(kind, params, t, c, r):
    out = np.empty(r.size)
    for i in range(r.size):
        out[i] = profile_value(kind, params, t, c, r[i])
    return out


@njit(**_JIT_INNER)
def _count_below(values, x, inclusive):
    """How many of the sorted ``values`` lie below x (at or below, with ``inclusive``): np.searchsorted's
    'left' ('right') index, written out because numba's compiles three specialisations (2 s of a first call)."""
    lo, hi = 0, values.size
    while lo < hi:
        mid = (lo + hi) // 2
        if values[mid] < x or (inclusive and values[mid] == x):
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(**_JIT)
def rigid_gap_volume(kind, params, t, c, breaks, a, b, f_a, ts_x, ts_w, gl_x, gl_w):
    """The meniscus volume 2 pi int_a^b r (f(r) - f(a)) dr with the rigid gap (1.6); f_a = f(a).

    By tanh-sinh (ts_x, ts_w on [0, 1]) where f is analytic on (a, b); where ``breaks`` fall inside,
    by Gauss-Legendre (gl_x, gl_w) on each piece between them. A rule across a break converges only
    algebraically (tanh-sinh with step 1/12 is off by 2e-6 over the 54 knots of the AFM tip of
    examples/); on a piece of a cubic spline the integrand is a polynomial of degree 4, which
    PIECE_POINTS integrate exactly, and an analytic piece to rounding unless it is wide.
    """
    first = _count_below(breaks, a, True)  # the breaks at or below a
    last = _count_below(breaks, b, False)  # the breaks below b
    s = 0.0
    if last <= first:
        L = b - a
        for q in range(ts_x.size):
            r = a + L * ts_x[q]
            s += ts_w[q] * r * (profile_value(kind, params, t, c, r) - f_a)
        return 2.0 * math.pi * (L * s)
    lo = a
    for piece in range(first, last + 1):
        hi = breaks[piece] if piece < last else b
        width = hi - lo
        for q in range(gl_x.size):
            r = lo + width * gl_x[q]
            s += width * gl_w[q] * r * (profile_value(kind, params, t, c, r) - f_a)
        lo = hi
    return 2.0 * math.pi * s


@njit(**_JIT)
def laplace_ratio_value(pressure, h_b, K, cos_theta):
    """pressure h(b) / (2 K cos(theta)): 1 where Laplace's law (1.2) holds; ``pressure`` is p0 [+ K/b]."""
    return pressure * h_b / (2.0 * K * cos_theta)
