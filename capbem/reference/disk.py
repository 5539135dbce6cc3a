"""The surface displacement of a half-space under a uniform pressure on a disk.

In capbem's paper units (lengths in L, pressures in p* = pi E*) a pressure p
on r < b moves the surface by u(r) = 4 p D(r, b), with the paper's (2.3)
(Goryacheva & Makhovskaya 1999; Johnson, Contact Mechanics, 1985, sec. 3.4):

    D(r, b) = b E(r/b)                                 r <= b,
    D(r, b) = r [E(b/r) - (1 - b**2/r**2) K(b/r)]      r > b,

with K, E the complete elliptic integrals of modulus k. The values the
separated bridge needs follow without any elliptic function:
D(0, b) = pi b / 2 (axis), D(b, b) = b (edge, E(1) = 1) and
int_0^b r D(r, b) dr = b**3 int_0^1 k E(k) dk = 2 b**3 / 3 (termwise from
the series of E; tests/test_reference.py checks it by quadrature). K and E come from the arithmetic-geometric mean (DLMF 19.8.1,
19.8.6) on plain floats, so this module needs no scipy.
"""

import math

__all__ = ["ellipk_ellipe", "disk_integral", "DISK_AXIS", "DISK_EDGE", "DISK_MOMENT"]

#: D(0, b) / b, D(b, b) / b and int_0^b r D(r, b) dr / b**3
DISK_AXIS = math.pi / 2
DISK_EDGE = 1.0
DISK_MOMENT = 2.0 / 3.0


def ellipk_ellipe(k):
    """(K(k), E(k)) for a modulus 0 <= k <= 1; K(1) is inf, E(1) = 1.

    AGM: K = pi / (2 M(1, k')), K - E = K sum_{n>=0} 2**(n-1) c_n**2 with
    c_0 = k and c_{n+1} = (a_n - g_n) / 2 (DLMF 19.8.6).
    """
    if not 0.0 <= k <= 1.0:
        raise ValueError(f"the modulus must lie in [0, 1], got {k}")
    if k == 1.0:
        return math.inf, 1.0
    a, g = 1.0, math.sqrt((1.0 - k) * (1.0 + k))
    total, weight = 0.5 * k * k, 0.5
    # quadratic convergence: once a - g is at rounding level the next terms are below 1e-30
    for _ in range(64):
        if a - g <= 4e-16 * a:
            break
        c = 0.5 * (a - g)
        a, g = 0.5 * (a + g), math.sqrt(a * g)
        weight *= 2.0
        total += weight * c * c
    K = math.pi / (2.0 * a)
    return K, K * (1.0 - total)


def disk_integral(r, b):
    """D(r, b) of (2.3): the displacement of a unit pressure on r < b is 4 D(r, b)."""
    if not (b > 0 and r >= 0):
        raise ValueError(f"need b > 0 and r >= 0, got r = {r}, b = {b}")
    if r <= b:
        return b * ellipk_ellipe(r / b)[1]
    k = b / r
    K, E = ellipk_ellipe(k)
    return r * (E - (1.0 - k * k) * K)
