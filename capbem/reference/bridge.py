"""The separated liquid bridge between a power-law punch and a half-space, in closed form.

Paper units (capbem.model.problem): lengths in L, pressures in p* = pi E*,
forces in p* L**2; the punch is f(r) = r**(2n) (n = 1: a sphere of radius
R = 1/2); D >= 0 is the separation (D = -c); w = 2 K cos(theta). Every state
is (b, p0, q): meniscus radius, Laplace suction, load (compressive positive).

Model (issue 13; Goryacheva & Makhovskaya 1999, sec. 1, with a = 0): the
suction p0 on r < b lifts the surface by u = 4 p0 D(r, b) (capbem.reference.
disk), so the gap is h(r) = f(r) + D - u(r); the thin-gap Laplace law holds at
the edge, p0 h(b) = w; the volume is V = 2 pi int_0^b r h dr or the pressure is
fixed at the Kelvin value P0 (Kelvin gap h_K = w / P0); q = -pi b**2 p0.

Rigid (u = 0). Fixed P0: b**(2n) = h_K - D, so for n = 1
q = -P0 pi (h_K - D), and at D = 0 q = -2 pi K cos(theta), i.e. the classical
-4 pi R sigma cos(theta) in SI (R = L / 2; Israelachvili, Intermolecular and
Surface Forces, 3rd ed., ch. 17). Fixed V:
V = pi b**(2n+2) / (n+1) + pi D b**2, for n = 1 a quadratic in b**2:
b**2 = sqrt(D**2 + 2 V / pi) - D, h(b) = sqrt(D**2 + 2 V / pi).

Elastic, exact within the model. With D(b, b) = b and
int_0^b r D dr = 2 b**3 / 3 (disk.py) the equations close without quadrature:
Laplace h0(b) - 4 p0 b = w / p0 with h0 = f(b) + D, and the volume
V = pi b**(2n+2) / (n+1) + pi D b**2 - 16 pi p0 b**3 / 3. At fixed P0 the
first is one equation in b (n = 1: b = 2 P0 + sqrt(4 P0**2 + h_K - D)); at
fixed V, p0(b) = 2 w / (h0 + sqrt(h0**2 - 16 b w)) (the root that tends to the
rigid w / h0) and the volume is one equation in b.

First order in the stiffness. The lift at the edge, u(b) = 4 p0 b, measured
against the punch rise over the wetted disk, f(b), is the small parameter
eps = 4 p0 b / f(b); in SI it is 4 p0 b / (pi E* f(b)), so proportional to
1 / E*. (f(b) <= h(b), so eps also bounds u(b) / h(b).) Expanding about the
rigid (b0, p0r), h0 = f(b0) + D:
fixed P0: db = 4 P0 b0 / f'(b0) = 2 P0 b0**(2-2n) / n, dp0 = 0;
fixed V: V'(b0) db = 16 pi p0r b0**3 / 3 with V'(b0) = 2 pi b0 h0, so
db = 8 p0r b0**2 / (3 h0); dh(b) = f'(b0) db - 4 p0r b0, dp0 = -p0r dh / h0;
q = -pi (p0r b0**2 + dp0 b0**2 + 2 p0r b0 db). The errors are O(eps**2)
relative (tests/test_reference.py measures the slope); for n = 2 at fixed P0
the eps**2 term of q vanishes (y = b**2: y**2 = b0**4 + 4 P0 sqrt(y)), so q errs
by O(eps**3). Soft solids (16 p0 b comparable to h(b)): the Laplace law's
quadratic in p0 has a real root only where d(b) = h0**2 - 16 b w >= 0; d is
convex, so this fails on at most one interval (b1, b2), which may hold the
rigid b0. The lift only removes volume, so the fixed-V root lies above b0: it
is sought on [b0, b1] (bracketed by the excess's maximum, as p0 climbs to
h0 / (8 b) at b1) and else on b >= max(b0, b2); NoEquilibrium is raised only
when neither holds a root of the rigid-limit (smaller p0) branch.

Touch-down: h is least on the axis, h(0) = D - 2 pi p0 b (D(0, b) = pi b / 2);
the surface reaches the punch apex when D = 2 pi p0 b. To first order the rigid
values at D = 0 give D_touch = 2 pi p0 b; touchdown_separation solves the
exact model (fixed P0, n = 1: b = -(pi - 2) P0 + sqrt((pi - 2)**2 P0**2 + h_K)).

Rupture: a pendular bridge of volume V and contact angle theta (radians)
breaks at the separation D = (1 + theta / 2) V**(1/3) (Lian, Thornton & Adams,
J. Colloid Interface Sci. 161 (1993) 138-147, fitted to Young-Laplace
solutions between spheres; used for sphere-plane bridges in wet DEM codes).
Beyond it, or where h(b) / b is no longer small, the thin-gap model is invalid.
"""

import math

from capbem.calculus.roots import find_root, minimise
from capbem.errors import NoEquilibrium
from capbem.reference.disk import DISK_AXIS, DISK_EDGE, DISK_MOMENT

__all__ = [
    "kelvin_gap",
    "rigid_bridge",
    "elastic_bridge",
    "elastic_bridge_first_order",
    "bridge_smallness",
    "axis_gap",
    "touchdown_first_order",
    "touchdown_separation",
    "rupture_separation",
]


def kelvin_gap(K, cos_theta, P0):
    """h_K = 2 K cos(theta) / P0, the gap at which the Laplace law gives P0."""
    return 2.0 * K * cos_theta / P0


def _check(D, K, cos_theta, V, P0, n):
    if (V is None) == (P0 is None):
        raise ValueError("give exactly one of V (fixed volume) and P0 (fixed Laplace pressure)")
    if not D >= 0:
        raise ValueError(f"the separation D must be >= 0, got {D}")
    if not (K > 0 and 0 < cos_theta <= 1 and n > 0.5):
        raise ValueError(f"need K > 0, 0 < cos(theta) <= 1 and n > 1/2, got {K}, {cos_theta}, {n}")
    if V is not None and not V > 0 or P0 is not None and not P0 > 0:
        raise ValueError("V and P0 must be positive")
    return 2.0 * K * cos_theta


def _bracket_up(g, lo, hi):
    """Double hi until g(hi) > 0, starting from g(lo) < 0; (lo, hi)."""
    for _ in range(200):
        if g(hi) > 0:
            return lo, hi
        lo, hi = hi, 2.0 * hi
    raise NoEquilibrium("no meniscus radius closes the bridge equations")


def _rigid_volume_radius(D, V, n):
    if n == 1:
        return math.sqrt(V / math.pi / (math.sqrt(D * D + 2 * V / math.pi) + D) * 2)
    g = lambda b: math.pi * b ** (2 * n + 2) / (n + 1) + math.pi * D * b * b - V
    hi = (1.0 + 1e-9) * (V * (n + 1) / math.pi) ** (1 / (2 * n + 2))  # g(hi) > 0 also after rounding at D = 0
    return find_root(g, 0.0, hi, xtol=1e-15 * hi)


def rigid_bridge(D, *, K, cos_theta=1.0, V=None, P0=None, n=1):
    """(b, p0, q) of the bridge between the rigid punch r**(2n) and a rigid flat at separation D."""
    w = _check(D, K, cos_theta, V, P0, n)
    if P0 is not None:
        rise = w / P0 - D
        if not rise > 0:
            raise NoEquilibrium(f"separation D = {D} is at or beyond the Kelvin gap {w / P0}: no bridge")
        b = rise ** (1 / (2 * n))
        return b, P0, -math.pi * P0 * b * b
    b = _rigid_volume_radius(D, V, n)
    p0 = w / (b ** (2 * n) + D)
    return b, p0, -math.pi * p0 * b * b


def _kelvin_radius(D, P0, w, n, lift):
    """b with b**(2n) - lift P0 b = w / P0 - D, on the branch that tends to the rigid one."""
    rhs = w / P0 - D
    if n == 1:
        disc = (0.5 * lift * P0) ** 2 + rhs
        if disc < 0:
            raise NoEquilibrium(f"no bridge at fixed P0 = {P0} beyond D = {w / P0 + (0.5 * lift * P0) ** 2}")
        return 0.5 * lift * P0 + math.sqrt(disc)
    g = lambda b: b ** (2 * n) - lift * P0 * b - rhs
    # g is convex with its minimum at bmin; the branch is the root above it
    bmin = (lift * P0 / (2 * n)) ** (1 / (2 * n - 1)) if lift > 0 else 0.0
    if g(bmin) > 0:
        raise NoEquilibrium(f"no bridge at fixed P0 = {P0} and D = {D}")
    return find_root(g, *_bracket_up(g, bmin, 2.0 * bmin + abs(rhs) ** (1 / (2 * n)) + abs(lift) * P0))


def _suction(b, D, w, n):
    """p0 from the Laplace law with the lift: 4 b p0**2 - h0 p0 + w = 0, rigid-limit root."""
    h0 = b ** (2 * n) + D
    disc = h0 * h0 - 16.0 * DISK_EDGE * b * w
    if disc < 0:
        raise NoEquilibrium(f"the surface is too soft for a bridge of radius {b} (Laplace law has no root)")
    return 2.0 * w / (h0 + math.sqrt(disc))


def _laplace_hole(D, w, n):
    """(b1, b2): the interval of b where the Laplace quadratic has no real root, or None.

    Its discriminant d(b) = (b**(2n) + D)**2 - 16 b w is convex in b (n > 1/2),
    with d(0) = D**2 >= 0 and d'(0) = -16 w < 0, so it is negative at most on one
    interval (b1, b2) about its minimum b_m (b1 = 0 when D = 0).
    """
    lift = 16.0 * DISK_EDGE * w
    disc = lambda b: (b ** (2 * n) + D) ** 2 - lift * b
    slope = lambda b: 4 * n * b ** (2 * n - 1) * (b ** (2 * n) + D) - lift
    hi = lift ** (1 / (4 * n - 1)) + D ** (1 / (2 * n))  # slope(hi) > 0
    bm = find_root(slope, 0.0, hi, xtol=1e-15 * hi)
    if disc(bm) >= 0:
        return None
    b1 = find_root(disc, 0.0, bm, xtol=1e-15 * bm) if D > 0 else 0.0
    lo, hi = _bracket_up(disc, bm, 2.0 * bm)
    return b1, find_root(disc, lo, hi, xtol=1e-15 * hi)


def elastic_bridge(D, *, K, cos_theta=1.0, V=None, P0=None, n=1):
    """(b, p0, q) of the separated bridge on the elastic half-space, exact within the thin-gap model."""
    w = _check(D, K, cos_theta, V, P0, n)
    if P0 is not None:
        b = _kelvin_radius(D, P0, w, n, 4.0 * DISK_EDGE)
        return b, P0, -math.pi * P0 * b * b

    def suction(b):
        # the smaller (rigid-limit) root; the search stays on the domain d(b) >= 0, where d < 0 is rounding
        h0 = b ** (2 * n) + D
        return 2.0 * w / (h0 + math.sqrt(max(h0 * h0 - 16.0 * DISK_EDGE * b * w, 0.0)))

    def volume_excess(b):
        return math.pi * (b ** (2 * n + 2) / (n + 1) + D * b * b - 8.0 * DISK_MOMENT * suction(b) * b**3) - V

    # the lift only removes volume, so volume_excess < 0 for b <= b0 (rigid radius): the root lies above b0,
    # on the part of the domain of p0(b) above b0 (the domain is b <= b1 and b >= b2, _laplace_hole)
    b0 = _rigid_volume_radius(D, V, n)
    lo, hi = b0, None
    hole = _laplace_hole(D, w, n)
    if hole is not None:
        b1, b2 = hole
        if b0 <= b1:
            # near b1 p0 climbs to h0 / (8 b) and the excess can fall again: bracket by its maximum, or b1
            top, _ = minimise(lambda b: -volume_excess(b), b0, b1, xatol=1e-12 * b1)
            hi = next((t for t in (top, b1) if volume_excess(t) >= 0), None)
        if hi is None and b0 < b2:
            lo = b2
    if hi is None:
        g = volume_excess(lo)
        if g == 0:
            return lo, suction(lo), -math.pi * suction(lo) * lo * lo
        if g > 0:
            # above b2, p0 falls steeply from h0 / (8 b) and the excess rises: no root on the rigid-limit branch
            raise NoEquilibrium(f"the surface is too soft for a bridge of volume {V} at D = {D}")
        lo, hi = _bracket_up(volume_excess, lo, 1.01 * lo)
    b = find_root(volume_excess, lo, hi, xtol=1e-15 * hi)
    p0 = suction(b)
    return b, p0, -math.pi * p0 * b * b


def elastic_bridge_first_order(D, *, K, cos_theta=1.0, V=None, P0=None, n=1):
    """(b, p0, q) to first order in the lift: rigid values plus the O(1/E*) correction."""
    b0, p0, _ = rigid_bridge(D, K=K, cos_theta=cos_theta, V=V, P0=P0, n=n)
    lift = 4.0 * DISK_EDGE * p0 * b0
    slope = 2 * n * b0 ** (2 * n - 1)
    if P0 is not None:
        db, dp0 = lift / slope, 0.0
    else:
        h0 = b0 ** (2 * n) + D
        db = 8.0 * DISK_MOMENT * p0 * b0**3 / (2.0 * b0 * h0)
        dp0 = -p0 * (slope * db - lift) / h0
    q = -math.pi * (p0 * b0 * b0 + dp0 * b0 * b0 + 2.0 * p0 * b0 * db)
    return b0 + db, p0 + dp0, q


def bridge_smallness(b, p0, n=1):
    """eps = 4 p0 b / f(b): the edge lift over the punch rise; first order errs by O(eps**2)."""
    return 4.0 * DISK_EDGE * p0 * b / b ** (2 * n)


def axis_gap(D, b, p0):
    """h(0) = D - 2 pi p0 b, the gap on the axis; negative past touch-down."""
    return D - 4.0 * DISK_AXIS * p0 * b


def touchdown_first_order(*, K, cos_theta=1.0, V=None, P0=None, n=1):
    """D_touch = 2 pi p0 b with the rigid bridge at D = 0 (leading order, O(1/E*))."""
    b, p0, _ = rigid_bridge(0.0, K=K, cos_theta=cos_theta, V=V, P0=P0, n=n)
    return 4.0 * DISK_AXIS * p0 * b


def touchdown_separation(*, K, cos_theta=1.0, V=None, P0=None, n=1):
    """The separation D where the lifted surface touches the punch apex, exact within the model.

    Returns (D, b, p0, q) there; on approach the bridge branch ends and the
    contact branch starts at a = 0+.
    """
    w = _check(0.0, K, cos_theta, V, P0, n)
    axis = 4.0 * DISK_AXIS
    if P0 is not None:
        # h(0) = 0 puts D = 2 pi P0 b into the edge law: b**(2n) + (2 pi - 4) P0 b = h_K
        b = _kelvin_radius(0.0, P0, w, n, 4.0 * DISK_EDGE - axis)
        return axis * P0 * b, b, P0, -math.pi * P0 * b * b
    state = lambda D: elastic_bridge(D, K=K, cos_theta=cos_theta, V=V, n=n)
    g = lambda D: axis_gap(D, *state(D)[:2])
    lo, hi = _bracket_up(g, 0.0, touchdown_first_order(K=K, cos_theta=cos_theta, V=V, n=n))
    D = find_root(g, lo, hi, xtol=1e-15 * hi)
    return (D,) + state(D)


def rupture_separation(V, theta):
    """D_rupture = (1 + theta / 2) V**(1/3), theta in radians (Lian, Thornton & Adams 1993)."""
    if not (V > 0 and 0 <= theta <= math.pi):
        raise ValueError(f"need V > 0 and 0 <= theta <= pi, got {V}, {theta}")
    return (1.0 + 0.5 * theta) * V ** (1.0 / 3.0)
