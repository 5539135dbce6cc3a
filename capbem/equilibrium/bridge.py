"""The separated liquid bridge: no contact (a = 0), a meniscus of radius b at approach c < c_touch.

The punch apex is at the approach c (c < 0 is a separation D = -c). The
liquid wets r < b and pulls with the Laplace pressure p0, a uniform suction on
the disk of radius b, which lifts the surface by p0 U(r) with U the disk
displacement of the BEM operator (2.3), U(r) = 4 b E(r/b) in units of p*. The
gap, Laplace's law (1.2) and the volume (1.6) read

    h(r) = f(r) - c - p0 U(r),       (p0 [+ K/b]) h(b) = 2 K cos(theta),
    V    = 2 pi int_0^b r f dr - pi c b**2 - p0 L_V b**3,    L_V = 2 pi int_0^1 rho U_1 d rho,

and the load is q = -p0 pi b**2. At a given meniscus radius b these are
explicit: under a fixed p0 Laplace gives c; under a fixed volume the volume
gives c as affine in p0 and Laplace becomes a quadratic in p0, of which the
root continuous with the rigid one is taken. So the branch is traced in b
without any iteration. The lifted surface touches the apex when
h(0) = -c - p0 U(0) = 0: there the contact branch starts at a = 0+
(:func:`touchdown`). With ``effects.outer_deformation`` off the surface is
rigid (U = 0), which is the rigid thin-gap bridge; or, with ``whole_lift``
(the force-distance curve), it moves as a whole with its lift on the axis
(U = U(0), the paper's simplified gap at a = 0, :func:`_lifts`): the rigid
bridge at the separation h(0) from the lifted surface.
"""

from dataclasses import dataclass
from functools import lru_cache
import math

import numpy as np

from capbem.bem.basis import disk_displacement
from capbem.calculus.quadrature import tanh_sinh
from capbem.calculus.roots import find_root
from capbem.errors import NoEquilibrium
from capbem.model.meniscus import kelvin_gap, laplace_gap, rigid_volume

__all__ = ["BridgeState", "bridge_at_radius", "bridge_errors", "bridge_estimate", "bridge_displacement", "touchdown",
           "lift_coefficients"]

_ROUNDING = 2.0 * np.finfo(float).eps  # per unit magnitude of a term of the closed forms (bridge_errors)


@dataclass(frozen=True)
class BridgeState:
    """One separated-bridge equilibrium, dimensionless (lengths in L, pressures in p*, forces in p* L**2)."""

    b: float
    p0: float
    c: float
    q: float
    volume: float
    h_b: float
    h_axis: float
    rigid_volume: float = 0.0  # 2 pi int_0^b r f dr, kept for bridge_errors
    whole_lift: bool = False  # without the outer deformation: lifted as a whole with the axis (_lifts)

    a = 0.0


@lru_cache(maxsize=None)
def lift_coefficients():
    """(U(0), U(b), L_V) of the unit suction on the unit disk, from the BEM disk displacement.

    Closed forms (tests/test_bridge.py checks them): U(0) = 2 pi, U(1) = 4,
    L_V = 2 pi * 4 * int_0^1 rho E(rho) d rho = 16 pi / 3.
    """
    u0, u1 = disk_displacement(np.array([0.0, 1.0]), 1.0)
    x, w = tanh_sinh()
    lift_volume = 2.0 * math.pi * float(np.sum(w * x * disk_displacement(x, 1.0)))
    return float(u0), float(u1), lift_volume


def _lifts(problem, whole_lift=False):
    """(U(0), U(b), L_V) per unit b of the lift the gap sees: none on a rigid surface.

    ``whole_lift``: without the outer deformation the gap in contact is the paper's simplified one,
    f(r) - f(a): the surface outside the contact moves as a whole with its contact edge. At a = 0 that is the
    axis, lifted by p0 U(0), so the bridge is the rigid one on the uniformly lifted surface (U = U(0) on
    r < b, L_V = pi U(0)): the limit a -> 0 of the simplified contact branch, whose approach includes that
    lift. A bridge on the unlifted surface touches down 2 pi p0 b short of that branch's start.
    """
    if problem.effects.outer_deformation:
        return lift_coefficients()
    if not whole_lift:
        return 0.0, 0.0, 0.0
    u_axis = lift_coefficients()[0]
    return u_axis, u_axis, math.pi * u_axis


def bridge_at_radius(problem, b, whole_lift=False):
    """The bridge equilibrium whose meniscus radius is b (fixed V or fixed P0 as the problem says).

    ``whole_lift``: without the outer deformation the surface is lifted as a whole with its axis
    (:func:`_lifts`), else it is rigid.

    Raises NoEquilibrium when no bridge of this radius holds the liquid (the
    quadratic for p0 has no positive root, or the gap at b would close).
    """
    if not b > 0 or b >= problem.profile.r_max:
        raise NoEquilibrium(f"a bridge radius must lie in (0, r_max = {problem.profile.r_max:.6g}), got {b:.6g}")
    u_axis, u_edge, l_vol = _lifts(problem, whole_lift)
    f_b = float(problem.profile(b))
    v_rigid = rigid_volume(problem, 0.0, b)
    if problem.P0 is not None:
        p0 = problem.P0
        c = f_b - u_edge * b * p0 - laplace_gap(problem, b, p0)
        volume = v_rigid - math.pi * c * b * b - l_vol * p0 * b ** 3
    else:
        p0 = _volume_pressure(problem, b, f_b, v_rigid, u_edge, l_vol)
        c = (v_rigid - l_vol * p0 * b ** 3 - problem.V) / (math.pi * b * b)
        volume = problem.V
    h_b = f_b - c - u_edge * b * p0
    if not (h_b > 0 and math.isfinite(c)):
        raise NoEquilibrium(f"no liquid bridge of radius b = {b:.6g}: the gap at b would close")
    return BridgeState(b=b, p0=p0, c=c, q=-p0 * math.pi * b * b, volume=volume, h_b=h_b,
                       h_axis=-c - u_axis * b * p0, rigid_volume=v_rigid, whole_lift=whole_lift)


def bridge_errors(problem, st):
    """Absolute error estimates of the bridge state ``st``: the rounding of its closed forms.

    The state is explicit in b (no discretisation: b and a = 0 are exact), so its error is the
    rounding of each sum, _ROUNDING times the sum of the magnitudes of its terms, carried on to
    what is computed from it. Against the closed model in 50-digit arithmetic (tests/test_force_distance.py)
    these bound the true rounding, by a factor of 3 to 50. Under a fixed volume p0 solves (p0 + az)(G + beta p0) = 2 K cos(theta)
    with G = f(b) - (V_rigid - V) / (pi b**2): its error is |dp0/dG| times G's; c = (V_rigid - L_V p0
    b**3 - V) / (pi b**2) adds its own rounding. Under a fixed Laplace pressure c = f(b) - U(b) b p0 -
    h(b) and the volume V_rigid - pi c b**2 - L_V p0 b**3. The quadrature of V_rigid (tanh-sinh, or
    Gauss-Legendre exact on the pieces of a spline) is taken to be at rounding too.
    Keys as a solve's estimate: a, b, p0, c, q, fa (F_a = -q) and volume.
    """
    _, u_edge, l_vol = _lifts(problem, st.whole_lift)
    b, p0, area = st.b, st.p0, math.pi * st.b * st.b
    f_b = float(problem.profile(b))
    lift_v = l_vol * p0 * b ** 3
    if problem.P0 is not None:
        dp0 = 0.0
        dc = _ROUNDING * (abs(f_b) + abs(u_edge * b * p0) + abs(f_b - u_edge * b * p0 - st.c))
        dv = _ROUNDING * (abs(st.rigid_volume) + abs(area * st.c) + abs(lift_v)) + area * dc
    else:
        az = problem.K / b if problem.effects.azimuthal_curvature else 0.0
        beta = b * (l_vol / math.pi - u_edge)
        G = f_b - (st.rigid_volume - problem.V) / area
        dG = _ROUNDING * (abs(f_b) + (abs(st.rigid_volume) + problem.V) / area)
        # d/dG of (p0 + az)(G + beta p0) = k2: dp0/dG = -(p0 + az) / (G + beta p0 + beta (p0 + az))
        dp0 = (p0 + az) * dG / abs(G + beta * (2.0 * p0 + az)) + _ROUNDING * p0
        dc = (_ROUNDING * (abs(st.rigid_volume) + abs(lift_v) + problem.V) + l_vol * b ** 3 * dp0) / area
        dv = 0.0
    dq = area * dp0 + _ROUNDING * abs(st.q)
    return {"a": 0.0, "b": 0.0, "p0": dp0, "c": dc, "q": dq, "fa": dq, "volume": dv}


def bridge_estimate(st, errors):
    """Relative error estimates of the bridge state ``st``, keyed as a solve's (a, b, p0, c, q, fa): its rounding
    ``errors`` (:func:`bridge_errors`) over each quantity's magnitude, so that they meet tol as a solve's do.

    A solve's c and q are relative to the sum of their dry and capillary parts, which cancel; a bridge has no dry
    part, and none of its magnitudes vanishes (p0 > 0, q = -pi p0 b**2, c <= -U(0) b p0 < 0 with its axis gap
    open), so each is its own scale. At the touch-down that is the contact branch's scale, whose dry parts
    vanish as a -> 0. a = 0 and b are exact: 0.
    """
    values = {"a": 0.0, "b": st.b, "p0": st.p0, "c": st.c, "q": st.q, "fa": -st.q}
    return {k: errors[k] / abs(v) if errors[k] else 0.0 for k, v in values.items()}


def bridge_displacement(problem, st, r):
    """The surface displacement u(r) under the bridge ``st``: the lift -p0 U(r) of the uniform suction p0 on
    the disk of radius b (U the disk displacement, (2.3)); without the outer deformation 0 (a rigid surface),
    or its value on the axis everywhere (``st.whole_lift``, :func:`_lifts`). The gap is f(r) + u(r) - c."""
    r = np.asarray(r, dtype=float)
    if not problem.effects.outer_deformation:
        return np.full_like(r, -st.p0 * _lifts(problem, st.whole_lift)[0] * st.b)
    return -st.p0 * disk_displacement(r, st.b)


def _volume_pressure(problem, b, f_b, v_rigid, u_edge, l_vol):
    """p0 at fixed volume and radius b: the positive root of (p0 + az)(G + beta p0) = 2 K cos(theta).

    G is the gap at b with the lift removed, beta = b (L_V/pi - U(b)) its
    growth per unit p0 (the volume constraint lowers c as p0 lifts the surface).
    The root is written without cancellation; beta = 0 is the rigid case.
    """
    k2 = 2.0 * problem.K * problem.cos_theta
    az = problem.K / b if problem.effects.azimuthal_curvature else 0.0
    G = f_b - (v_rigid - problem.V) / (math.pi * b * b)
    beta = b * (l_vol / math.pi - u_edge)
    lin = G + beta * az
    free = k2 - az * G
    disc = lin * lin + 4.0 * beta * free
    if not (free > 0 and disc >= 0):
        raise NoEquilibrium(f"no liquid bridge of radius b = {b:.6g} holds the volume V = {problem.V:.6g}")
    den = lin + math.sqrt(disc)
    if not den > 0:
        raise NoEquilibrium(f"no liquid bridge of radius b = {b:.6g} holds the volume V = {problem.V:.6g}")
    return 2.0 * free / den


def _axis_gap(problem, b, whole_lift):
    """h(0) of the bridge of radius b; where none exists the gap at b has closed: a negative stand-in."""
    try:
        return bridge_at_radius(problem, b, whole_lift).h_axis
    except NoEquilibrium:
        return -1.0


def _holds_volume(problem, b, whole_lift):
    """Whether a fixed-volume bridge of radius b pulls (p0 > 0); False also where its gap has closed."""
    try:
        return bridge_at_radius(problem, b, whole_lift).p0 > 0
    except NoEquilibrium:
        return False


def _open_radius(problem, lo, rmax, whole_lift):
    """The smallest radius of the doubling grid from lo at which a bridge with an open axis gap exists.

    With the azimuthal term a fixed volume pulls only where h(b) < 2 b cos(theta): a short meniscus radius
    holds it as a pushing (p0 < 0) meniscus, so the bridges start at a finite b, not at b -> 0.
    """
    edge = _last_radius(rmax)  # the grid ends at the profile's end itself, as touchdown's doubling does
    b = min(lo, edge)
    while True:
        if _axis_gap(problem, b, whole_lift) > 0:
            return b
        if _holds_volume(problem, b, whole_lift) or b >= edge:
            break  # a pulling bridge whose surface already touches: the long bridges lie below
        b = min(2.0 * b, edge)
    raise NoEquilibrium(f"no separated bridge holds the volume V = {problem.V:.6g} with an open gap on the axis "
                        f"for any meniscus radius b in [{lo:.6g}, {rmax:.6g}): the surface touches at once")


def _last_radius(rmax):
    """The largest meniscus radius a doubling search tries: the profile's end, within its rounding."""
    return rmax * (1.0 - 1e-12)


def _bridge_at_edge(problem):
    """The NoEquilibrium of a bridge whose surface has not touched the apex when its meniscus reaches r_max."""
    liquid = ("the liquid volume (liquid.volume / V) is too large for this punch: a smaller volume"
              if problem.V is not None else
              f"the Kelvin gap 2 K cos(theta) / P0 = {kelvin_gap(problem):.6g} is too "
              "wide for this punch: a larger Laplace pressure (a lower humidity)")
    return NoEquilibrium(f"the bridge reaches the edge of the punch profile (r_max = {problem.profile.r_max:.6g}) "
                         f"before the surface touches it: {liquid}, or a profile that extends further")


def touchdown(problem, whole_lift=False):
    """The bridge whose lifted surface just touches the apex (h(0) = 0): where contact begins.

    h(0) falls monotonically with b from +inf (fixed V: an infinitely long
    bridge, or with the azimuthal term one whose p0 falls to 0 at a finite b)
    or from the Kelvin gap (fixed P0) to negative values, so the root is
    bracketed by doubling b from a small start. ``whole_lift`` as in :func:`bridge_at_radius`.
    """
    rmax = problem.profile.r_max
    scale = (problem.V ** (1.0 / 3.0)) if problem.V is not None else 1.0
    lo = 1e-6 * scale
    pushing = problem.V is not None and problem.effects.azimuthal_curvature
    if pushing and not _holds_volume(problem, lo, whole_lift):
        lo = _open_radius(problem, lo, rmax, whole_lift)
    while _axis_gap(problem, lo, whole_lift) <= 0:
        lo *= 0.01
        if lo < 1e-150:  # b**2 would underflow
            raise NoEquilibrium("no separated bridge exists for this liquid: the surface touches at once")
    # the doubling ends at the profile's end itself: a step past it skipped the touch-downs between the last
    # radius and the end (a sphere of R = 0.5 refused V = 0.014 to 0.12, whose bridges touch at b = 0.25 to 0.46)
    edge = _last_radius(rmax)
    hi = min(2.0 * lo, edge)
    while _axis_gap(problem, hi, whole_lift) > 0:
        if hi >= edge:
            raise _bridge_at_edge(problem)
        lo, hi = hi, min(2.0 * hi, edge)
    b = find_root(lambda x: _axis_gap(problem, x, whole_lift), lo, hi, xtol=1e-15 * hi)
    return bridge_at_radius(problem, b, whole_lift)
