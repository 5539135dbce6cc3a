"""capbem.calculus.extremum against closed forms.

F(x) = exp(x) - 2 x is stationary at x* = ln 2 (F' = exp(x) - 2), and G = F + eta x at
ln(2 - eta): the fit must find both to its floor, far below the ~sqrt(eps) that a minimiser
on the values reaches.
"""

import math

import pytest

from capbem.calculus.roots import minimise
from capbem.calculus.extremum import FIT_STEP, fitted_extremum
from capbem.errors import ConvergenceError


def F(x):
    return math.exp(x) - 2.0 * x


@pytest.mark.parametrize("offset", [0.0, 1e-7, -3e-6])
def test_the_fit_finds_a_closed_form_extremum_to_its_floor(offset):
    eta = 1e-6
    x, x_g, floor = fitted_extremum(lambda v: (F(v), F(v) + eta * v), math.log(2.0) + offset, FIT_STEP)
    # the floor is the rounding the fit's residual shows, ~eps / (F'' step): 1.4e-13 measured
    assert abs(x - math.log(2.0)) <= max(floor, 1e-12)
    assert abs(x_g - math.log(2.0 - eta)) <= max(floor, 1e-12)
    assert floor < 1e-12
    # the minimiser on the values stops ~sqrt(eps) away (9.9e-9 measured): the reason for the fit
    x_min, _ = minimise(F, 0.5, 0.9, xatol=1e-14)
    assert abs(x_min - math.log(2.0)) > 100 * max(floor, abs(x - math.log(2.0)))


def test_no_extremum_within_the_stencil_is_an_error():
    with pytest.raises(ConvergenceError, match="no extremum"):
        fitted_extremum(lambda v: (math.exp(v), None), 0.0, FIT_STEP)
