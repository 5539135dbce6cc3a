"""capbem._roots against scipy.optimize (brentq, minimize_scalar) on smooth and awkward functions."""

import math

import pytest
from scipy import optimize

from capbem.calculus.roots import find_root, minimise

FUNCS = [
    (lambda x: x ** 3 - 2 * x - 5, 2.0, 3.0),
    (lambda x: math.exp(x) - 1e6, 0.0, 30.0),
    (lambda x: math.tan(x) - x, 4.0, 4.6),
    (lambda x: math.log(x) + 40.0, 1e-30, 1.0),
]


@pytest.mark.parametrize("f,a,b", FUNCS)
def test_find_root_matches_brentq(f, a, b):
    ref = optimize.brentq(f, a, b, xtol=1e-15, rtol=1e-15)
    assert find_root(f, a, b) == pytest.approx(ref, rel=1e-12, abs=1e-14)


def test_find_root_on_a_flat_fifth_order_root():
    # root exactly 1; scipy's brentq exhausts its iterations here at xtol = 1e-15
    assert find_root(lambda x: (x - 1.0) ** 5, 0.0, 3.0) == pytest.approx(1.0, abs=1e-14)


def test_find_root_rejects_a_bracket_without_sign_change():
    with pytest.raises(ValueError):
        find_root(lambda x: x * x + 1, -1.0, 1.0)


@pytest.mark.parametrize(
    "f,lo,hi",
    [
        (lambda x: (x - 0.3) ** 2 + 1.0, -1.0, 2.0),
        (lambda x: -math.sin(x), 0.0, 3.0),
        (lambda x: x ** 4 - x, 0.0, 2.0),
        (lambda x: math.cosh(x - 5.0), 0.0, 11.0),
    ],
)
def test_minimise_matches_minimize_scalar(f, lo, hi):
    ref = optimize.minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10})
    x, fx = minimise(f, lo, hi, xatol=1e-10)
    assert x == pytest.approx(ref.x, abs=1e-7)
    assert fx <= ref.fun + 1e-14
