"""Special functions of the kernel (1.5), numba-compiled on plain floats.

Complete elliptic integrals use the *parameter* m = k**2 (scipy's convention)
and take the complementary parameter m1 = 1 - m where it matters, because m1
is what the geometry gives accurately. ``disk_integral`` is the closed-form
displacement of a uniformly loaded disk (2.3); ``green`` the kernel
G(r, r') = K(m) r' / (r + r'), m = 4 r r' / (r + r')**2.
"""

import math

import numpy as np
from numba import njit

from ._jit import JIT as _JIT

_PI = math.pi
_TINY_M1 = 1e-300


# --- complete elliptic integrals -------------------------------------------------


@njit(**_JIT)
def ellipk_m1(m1):
    """Complete elliptic integral K as a function of m1 = 1 - m (parameter m = k**2).

    Arithmetic-geometric mean: K = pi / (2 AGM(1, sqrt(m1))). Accurate to a few
    ulp for every m1 > 0, including the logarithmic end m1 -> 0.
    """
    if m1 <= 0.0:
        return np.inf
    a = 1.0
    g = math.sqrt(m1)
    for _ in range(60):
        if abs(a - g) <= 1e-16 * a:
            break
        a, g = 0.5 * (a + g), math.sqrt(a * g)
    return _PI / (a + g)


@njit(**_JIT)
def carlson_rd(x, y, z):
    """Carlson's symmetric integral R_D(x, y, z) by duplication (DLMF 19.36.2)."""
    s = 0.0
    fac = 1.0
    for _ in range(200):
        sx = math.sqrt(x)
        sy = math.sqrt(y)
        sz = math.sqrt(z)
        lam = sx * (sy + sz) + sy * sz
        s += fac / (sz * (z + lam))
        fac *= 0.25
        x = 0.25 * (x + lam)
        y = 0.25 * (y + lam)
        z = 0.25 * (z + lam)
        mu = 0.2 * (x + y + 3.0 * z)
        dx = (mu - x) / mu
        dy = (mu - y) / mu
        dz = (mu - z) / mu
        if max(abs(dx), abs(dy), abs(dz)) < 1.5e-3:
            break
    ea = dx * dy
    eb = dz * dz
    e2 = ea - 6.0 * eb
    e3 = (3.0 * ea - 8.0 * eb) * dz
    e4 = 3.0 * (ea - eb) * eb
    e5 = ea * eb * dz
    series = (
        1.0
        - 3.0 / 14.0 * e2
        + e3 / 6.0
        + 9.0 / 88.0 * e2 * e2
        - 3.0 / 22.0 * e4
        - 9.0 / 52.0 * e2 * e3
        + 3.0 / 26.0 * e5
    )
    return 3.0 * s + fac * series / (mu * math.sqrt(mu))


@njit(**_JIT)
def _e_minus_m1k(m, m1):
    """E(m) - m1 K(m) = m m1 R_D(0, 1, m1) / 3, free of cancellation as m1 -> 0."""
    if m1 < _TINY_M1:
        return 1.0
    return m * m1 * carlson_rd(0.0, 1.0, m1) / 3.0


@njit(**_JIT)
def ellipe_m1(m, m1):
    """Complete elliptic integral E(m), given m and m1 = 1 - m consistently.

    Uses E = m1 K + m m1 R_D(0, 1, m1) / 3, whose two terms are positive for
    0 <= m <= 1, so no cancellation occurs at either end.
    """
    if m1 < _TINY_M1:
        return 1.0
    return m1 * ellipk_m1(m1) + _e_minus_m1k(m, m1)


@njit(**_JIT)
def disk_integral(r, b):
    """D(r, b) = int_0^b K(k) r' dr' / (r + r'), the closed form (2.3).

    r <= b: b E((r/b)**2);  r > b: r [E((b/r)**2) - (1 - (b/r)**2) K((b/r)**2)].
    The displacement of a unit uniform pressure on the disk of radius b is
    (4/p*) D(r, b).
    """
    if b <= 0.0:
        return 0.0
    if r <= b:
        m = (r / b) ** 2
        m1 = (b - r) * (b + r) / (b * b)
        return b * ellipe_m1(m, m1)
    m = (b / r) ** 2
    m1 = (r - b) * (r + b) / (r * r)
    return r * _e_minus_m1k(m, m1)


@njit(**_JIT)
def green(r, rp, diff):
    """G(r, r') = K(m) r' / (r + r'); ``diff`` = r - r' passed exactly by the caller."""
    s = r + rp
    if s <= 0.0:
        return 0.0
    m1 = (diff / s) ** 2
    return ellipk_m1(m1) * rp / s


# --- vectorised wrappers used by the Python layer and the tests ------------------


@njit(**_JIT)
def ellipk_array(m):
    out = np.empty(m.size)
    for i in range(m.size):
        out[i] = ellipk_m1(1.0 - m[i])
    return out


@njit(**_JIT)
def ellipkm1_array(m1):
    out = np.empty(m1.size)
    for i in range(m1.size):
        out[i] = ellipk_m1(m1[i])
    return out


@njit(**_JIT)
def ellipe_array(m):
    out = np.empty(m.size)
    for i in range(m.size):
        out[i] = ellipe_m1(m[i], 1.0 - m[i])
    return out


@njit(**_JIT)
def disk_integral_array(r, b):
    out = np.empty(r.size)
    for i in range(r.size):
        out[i] = disk_integral(r[i], b)
    return out
