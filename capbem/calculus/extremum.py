"""The stationary point of a smooth function of one parameter, located to the accuracy of its values.

Near an extremum F(x* + d) - F(x*) = F'' d**2 / 2 falls below the rounding of F once
d < sqrt(2 eps |F| / |F''|), so a minimiser on the values of F cannot locate x* closer than about
sqrt(eps) of its scale. At the pull-off of a load curve and the folds of a force curve that left the
radius 4e-8 to 1e-7 off at every tolerance, and everything that moves with the radius (b, p0, c, and
q at a spring's fold) as far, while their estimates, taken at a fixed radius, saw none of it.
:func:`fitted_extremum` fits a quartic by least squares to F at 2 _SIDE + 1 points spaced dx around a
first location and takes the root of its derivative: the odd terms of the symmetric stencil cancel,
the truncation is O(dx**4) and the rounding moves the root by about eps |F| / (|F''| dx): a few
1e-11 of the scale at dx = FIT_STEP of it, against 1e-7 for the minimiser.
"""

import math

import numpy as np

from capbem.errors import ConvergenceError

__all__ = ["fitted_extremum", "FIT_STEP"]

_SIDE = 4  # points on each side of the first location
# The stencil's spacing relative to the scale of x (log a at the pull-off, the radius at a fold). The
# stationary point's truncation error grows like the spacing**4 and its rounding like 1 / spacing: on
# the pull-off of n = 2, K = V = 1e-4 the fit's floor was 1e-10 at 1e-3 (truncation), 8e-9 at 3e-3,
# 1e-6 at 1e-2, 1.4e-10 at 1e-4 (rounding) and 1e-11 to 4e-11 at 3e-4; the two balance near 5e-4.
FIT_STEP = 5e-4
_EPS = 2.220446049250313e-16


def fitted_extremum(values_at, x0, dx):
    """The stationary point near x0 of F and, where it is given, of G: (x_F, x_G or None, floor).

    ``values_at(x)`` returns (F(x), G(x)), or (F(x), None): F an answer's values on one
    discretisation, G the same quantity on the finer level that measures it. x_G - x_F measures the
    error of x_F, as a level is measured by the next. ``floor`` is the uncertainty of x_F that the
    rounding of F leaves (:func:`_stationary`). Raises ConvergenceError when the fit has no
    stationary point within the stencil: x0 is not near an extremum.
    """
    ks = np.arange(-_SIDE, _SIDE + 1, dtype=float)
    pairs = [values_at(x0 + dx * k) for k in ks]
    k_f, floor = _stationary(ks, np.array([p[0] for p in pairs], dtype=float))
    x_g = None
    if all(p[1] is not None for p in pairs):
        x_g = x0 + dx * _stationary(ks, np.array([p[1] for p in pairs], dtype=float))[0]
    return x0 + dx * k_f, x_g, abs(dx) * floor


def _stationary(ks, values):
    """(k, floor): the root of the fitted quartic's derivative nearest 0 within the stencil, in units of
    the spacing, and the shift of that root that the values' noise allows.

    The noise is the fit's residual (5 coefficients from 2 _SIDE + 1 values), and not less than the
    rounding of the values; a derivative that errs by sigma moves the root by sigma / |P''|.
    """
    centred = values - values[_SIDE]
    coef = np.polyfit(ks, centred, 4)
    slope = np.polyder(coef)
    roots = [r.real for r in np.roots(slope) if abs(r.imag) <= 1e-9 * max(1.0, abs(r.real))]
    inside = [r for r in roots if abs(r) < _SIDE]
    if not inside or not np.all(np.isfinite(values)):
        raise ConvergenceError(f"no extremum within {_SIDE} steps of the minimiser's location: the values "
                               "there are not those of a smooth extremum")
    k = min(inside, key=abs)
    resid = centred - np.polyval(coef, ks)
    sigma = max(math.sqrt(float(resid @ resid) / (ks.size - 5)), _EPS * float(np.max(np.abs(values))))
    curvature = abs(float(np.polyval(np.polyder(slope), k)))
    return k, sigma / curvature if curvature > 0 else math.inf
