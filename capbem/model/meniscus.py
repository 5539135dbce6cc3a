"""The meniscus relations, written once: Laplace's law (1.2), the gap (1.1), the rigid-gap volume (1.6).

With the rigid gap h = f(r) - f(a) they give the paper's simplified approach
(2.21)-(2.22) for any profile, computed by quadrature; the BEM solve starts
from it. A start is the tuple (a, delta, p0) with b = a (1 + delta).
"""

from functools import lru_cache
import math

import numpy as np

from capbem.calculus.quadrature import gauss_legendre, tanh_sinh
from capbem.calculus.roots import bracketed_root
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.model.shape import PIECE_POINTS, laplace_ratio_value, rigid_gap_volume

__all__ = ["gap", "contact_at_edge", "meniscus_at_edge", "more_room", "volume_rules", "laplace_ratio", "laplace_pressure",
           "laplace_gap", "kelvin_gap", "rigid_volume",
           "rigid_laplace_pressure", "rigid_meniscus_radius", "pushing_onset", "simplified_geometry",
           "simplified_contact_radius", "gamma_contact_range", "start"]


def gap(profile, a, r, u=None, u_a=0.0, f_a=None):
    """The gap h(r) = f(r) - f(a) (1.1), plus u(r) - u(a) when the displacement u = u(r) is given.

    ``f_a``: f(a), when the caller has it (a solve at fixed a asks for it at every step).
    """
    h = profile(r) - (profile(a) if f_a is None else f_a)
    return h if u is None else h + u - u_a


def _azimuthal(problem, b):
    """The second meniscus curvature K/b of (1.2), when it is switched on."""
    return problem.K / b if problem.effects.azimuthal_curvature else 0.0


def laplace_ratio(problem, b, p0, h_b):
    """(p0 [+ K/b]) h(b) / (2 K cos theta): 1 where Laplace's law (1.2) holds."""
    return laplace_ratio_value(p0 + _azimuthal(problem, b), float(h_b), float(problem.K), float(problem.cos_theta))


def laplace_pressure(problem, b, h_b):
    """The Laplace pressure p0 = 2 K cos(theta) / h(b) [- K/b] of (1.2); infinite for a closed gap."""
    if h_b == 0.0:  # f(b) = f(a) in floating point: a contact radius too small to resolve the gap
        return math.inf
    return 2.0 * problem.K * problem.cos_theta / h_b - _azimuthal(problem, b)


def laplace_gap(problem, b, p0):
    """The gap h(b) = 2 K cos(theta) / (p0 [+ K/b]) that Laplace's law (1.2) needs under the pressure p0."""
    return 2.0 * problem.K * problem.cos_theta / (p0 + _azimuthal(problem, b))


def kelvin_gap(problem):
    """h_K = 2 K cos(theta) / P0: the gap below which vapour at the Laplace pressure P0 condenses."""
    return 2.0 * problem.K * problem.cos_theta / problem.P0


def rigid_volume(problem, a, b, f_a=None):
    """Meniscus volume 2 pi int_a^b r (f(r) - f(a)) dr with the rigid gap (1.6).

    By tanh-sinh, or, where the profile has breakpoints in (a, b), by Gauss-Legendre on each of its
    pieces (:func:`capbem.model.shape.rigid_gap_volume`, compiled; the rules of :func:`volume_rules`).
    ``f_a`` as in :func:`gap`.
    """
    prof = problem.profile
    f_a = float(prof(a)) if f_a is None else f_a
    return rigid_gap_volume(*prof.compiled, a, b, f_a, *volume_rules())


@lru_cache(maxsize=None)
def volume_rules():
    """(tanh-sinh nodes, weights, Gauss-Legendre nodes, weights): the rules of every rigid-gap volume
    (:func:`rigid_volume`, and the compiled meniscus evaluation of capbem.bem)."""
    return (*tanh_sinh(), *gauss_legendre(PIECE_POINTS))


def rigid_laplace_pressure(problem, a, b):
    """Laplace pressure (1.2) with the rigid gap h(b) = f(b) - f(a)."""
    return laplace_pressure(problem, b, float(gap(problem.profile, a, b)))


def start(a, b, p0):
    """The Newton start (a, delta, p0) of a state with contact radius a and meniscus radius b."""
    return a, b / a - 1.0 if b > a else 0.0, p0


def _checked(f, what):
    """f whose NaN, which no bracket can use, is a ConvergenceError. Its callers search with numpy's
    floating-point warnings off (one errstate for the search: entering one costs a third of an f here)."""
    def checked(x):
        v = f(x)
        if math.isnan(v):
            raise ConvergenceError(f"{what} is not finite: the profile or the liquid is beyond what double "
                                   "precision resolves")
        return v
    return checked


_FURTHER = "a profile that extends further (a table with rows beyond it, a larger sphere)"


def contact_at_edge(problem, a):
    """The NoEquilibrium of a contact radius a at or past the end of the punch profile."""
    return NoEquilibrium(f"the contact radius {a:.6g} reaches the edge of the punch profile (r_max = "
                         f"{problem.profile.r_max:.6g}): a smaller load or contact radius, or {_FURTHER}")


def more_room(problem):
    """What gives a liquid that needs more room than the profile has that room (a message's remedy)."""
    liquid = "a smaller volume" if problem.V is not None else "a larger Laplace pressure (a lower humidity)"
    return f"{liquid}, a smaller contact radius, or {_FURTHER}"


def meniscus_at_edge(problem, b):
    """The NoEquilibrium of a meniscus radius b at or past the end of the punch profile."""
    return NoEquilibrium(f"the meniscus (b = {b:.6g}) reaches the edge of the punch profile (r_max = "
                         f"{problem.profile.r_max:.6g}): the liquid needs more room than the profile has; "
                         f"{more_room(problem)}")


def _log(v):
    return math.log(v) if v > 0 else (-math.inf if v == 0 else math.nan)


def simplified_geometry(problem, a):
    """Meniscus radius and Laplace pressure with the outer deformation ignored: (b, p0).

    The rigid gap h = f(r) - f(a) in (1.2) and (1.6): the paper's simplified
    approach (2.21)-(2.22) for any profile.
    """
    b = rigid_meniscus_radius(problem, a)
    p0 = problem.P0 if problem.P0 is not None else _pulling(problem, a, b)
    return b, p0


def rigid_meniscus_radius(problem, a):
    """The meniscus radius b at contact radius a with the rigid gap: from the volume, or from P0 by (1.2)."""
    rmax = problem.profile.r_max
    if not a < rmax:  # the profile is not defined past it (a [load] contact radius beyond a table's last row)
        raise contact_at_edge(problem, a)

    # the narrowest menisci of the bracket (b within 1e-14 of a) can round the rigid gap f(b) - f(a) to 0 or
    # below (a table's spline): their gap has not opened, so no liquid fits (the volume's log is -inf) and
    # the pressure is unbounded (+inf), the sides of the root they lie on, not a NaN (a regression of
    # session 8's search in log delta, whose bracket starts there: 1b03490 searched in b)
    if problem.P0 is not None:
        def g(log_delta):
            b = a * (1.0 + math.exp(log_delta))
            h = float(gap(problem.profile, a, b))
            # a wide gap under the azimuthal term can take the pressure below 0: far below P0, as -inf
            return _log(max(laplace_pressure(problem, b, h) / problem.P0, 0.0)) if h > 0 else math.inf
    else:
        def g(log_delta):
            return _log(max(rigid_volume(problem, a, a * (1.0 + math.exp(log_delta))), 0.0) / problem.V)

    g = _checked(g, f"the rigid-gap meniscus at a = {a:.6g}")
    with np.errstate(all="ignore"):
        return a * (1.0 + math.exp(_bracketed_log_delta(g, a, rmax, problem)))


def _pulling(problem, a, b):
    """The rigid-gap Laplace pressure (1.2) at (a, b); NoEquilibrium where it is not positive.

    Only the azimuthal term -K/b can take it to 0 or below: where h(b) >= 2 b cos(theta) the meniscus
    bulges out and pushes, and the model (p0 > 0, solved in log p0) holds no such state.
    """
    p0 = rigid_laplace_pressure(problem, a, b)
    if not p0 > 0:
        h = float(gap(problem.profile, a, b))
        raise NoEquilibrium(
            f"the liquid pushes instead of pulling at a = {a:.6g}: the rigid-gap meniscus (b = {b:.6g}, h(b) = "
            f"{h:.6g}) has the azimuthal curvature K/b = {problem.K / b:.6g} above 2 K cos(theta)/h(b) = "
            f"{2.0 * problem.K * problem.cos_theta / h:.6g}, a Laplace pressure p0 = {p0:.6g} <= 0, which the "
            "model (p0 > 0) does not cover: the gap h(b) exceeds 2 b cos(theta) (cos(theta) = "
            f"{problem.cos_theta:.6g}); a larger cos(theta), a smaller volume or azimuthal_curvature = false")
    return p0


def pushing_onset(problem, lo, hi):
    """The contact radius in (lo, hi] where the rigid-gap meniscus of the volume begins to push (p0 = 0).

    None unless it pulls at lo and pushes at hi. With the rigid gap the volume alone fixes b (its volume rises
    with b), and Laplace (1.2) at that b gives p0: a radius where that p0 <= 0 holds no state of the model.
    """
    def p0(log_a):
        a = math.exp(log_a)
        return rigid_laplace_pressure(problem, a, rigid_meniscus_radius(problem, a))

    x_lo, x_hi = math.log(lo), math.log(hi)
    p_lo, p_hi = p0(x_lo), p0(x_hi)
    if not (p_lo > 0 and p_hi <= 0):
        return None
    return math.exp(bracketed_root(p0, x_lo, x_hi, f"the onset of a pushing meniscus in a = [{lo:.6g}, {hi:.6g}]",
                                   xtol=1e-12, fa=p_lo, fb=p_hi))


_LOG_DELTA_LO = math.log(1e-14)  # b = a (1 + 1e-14): the narrowest meniscus the bracket starts from
_LOG_DELTA_TOL = 1e-12  # the start's relative precision in delta: Newton refines it, on the deformed gap


def _bracketed_log_delta(g, a, rmax, problem):
    """log(b/a - 1) where g (the log of a ratio that is 1 at the meniscus radius) changes sign.

    The bracket starts at delta = 1e-14 and 1 and widens the upper end 16-fold in delta, up to the
    profile's end. In log delta the log of the rigid volume's ratio (or of the Laplace pressure's) is
    nearly linear, with slope 2 for a narrow meniscus (-1 for the pressure), so Brent's interpolation
    meets the tolerance in a few steps: a Newton start needs no more.
    """
    room = rmax * (1.0 - 1e-12) / a - 1.0
    cap = min(math.log(room) if room > 0 else -math.inf, math.log(1e12))
    lo, hi = _LOG_DELTA_LO, min(0.0, cap)
    g_lo = g(lo)
    g_hi = g(hi) if hi > lo else g_lo
    while g_hi * g_lo > 0:
        if hi >= cap:
            raise NoEquilibrium(_no_meniscus_fit(problem, a, a * (1.0 + math.exp(hi)), g_hi))
        hi = min(hi + math.log(16.0), cap)
        g_hi = g(hi)
    return bracketed_root(g, lo, hi, f"the rigid-gap meniscus radius at a = {a:.6g}", xtol=_LOG_DELTA_TOL,
                          fa=g_lo, fb=g_hi)


def _no_meniscus_fit(problem, a, b, g_b):
    """The message of a contact radius a at which no rigid-gap meniscus fits out to b, the widest the search
    tries (the profile's end), where the log of the ratio that is 1 at the meniscus radius is g_b."""
    rmax = problem.profile.r_max
    within = f" within the profile (r_max = {rmax:.6g})" if math.isfinite(rmax) else f" out to b = {b:.6g}"
    room = ", or a profile that extends further" if math.isfinite(rmax) else ""
    if problem.V is not None:
        why = (f"the gap out to b = {b:.6g} holds V = {problem.V * math.exp(g_b):.6g} of the liquid's "
               f"V = {problem.V:.6g}; a smaller volume")
    else:  # the rigid gap there is below the Laplace gap: its Laplace pressure is above P0
        why = (f"the gap at b = {b:.6g} is narrower than the Laplace gap 2 K cos(theta) / P0 = "
               f"{kelvin_gap(problem):.6g} (its Laplace pressure is {problem.P0 * math.exp(g_b):.6g} > P0 = "
               f"{problem.P0:.6g}); a larger Laplace pressure (a lower humidity)")
    return f"no meniscus radius fits the liquid at a = {a:.6g} with the rigid gap{within}: {why}{room}"


def gamma_contact_range(problem, g):
    """The contact radii (lo, hi) over which a gamma control g = a/b is sought: from 1e-12 to where b = a/g
    reaches 0.999 of the profile's end (at most 1e6)."""
    return 1e-12, min(1e6, problem.profile.r_max * g * 0.999)


def simplified_contact_radius(problem, g):
    """Contact radius and Laplace pressure of the simplified approach at fixed gamma = a/b: (a, p0)."""
    prof = problem.profile

    # a tiny contact's rigid gap and volume are differences that round to 0 or below (a table's spline is
    # f(0) = 3e-19, not 0): no liquid fits there, the side of the root they lie on, not a NaN (as in
    # rigid_meniscus_radius; a gamma control on a table stopped with "... is not finite")
    def resid(log_a):
        a = math.exp(log_a)
        b = a / g
        if problem.P0 is not None:
            return _log(max(laplace_ratio(problem, b, problem.P0, float(gap(prof, a, b))), 0.0))
        return _log(max(rigid_volume(problem, a, b), 0.0) / problem.V)

    resid = _checked(resid, f"the rigid-gap meniscus at gamma = {g}")

    lo, hi = (math.log(x) for x in gamma_contact_range(problem, g))
    with np.errstate(all="ignore"):
        r_lo, r_hi = resid(lo), resid(hi)
        if r_lo * r_hi > 0:
            raise NoEquilibrium(_no_gamma_fit(problem, g, math.exp(hi), r_hi > 0))
        a = math.exp(bracketed_root(resid, lo, hi, f"the rigid-gap contact radius at gamma = {g}", xtol=1e-14,
                                    fa=r_lo, fb=r_hi))
    p0 = problem.P0 if problem.P0 is not None else _pulling(problem, a, a / g)
    return a, p0


def _no_gamma_fit(problem, g, a_hi, too_much):
    """The message of a gamma control whose rigid-gap meniscus fits at no contact radius up to a_hi: what
    bounds a_hi, and what the liquid lacks there (too_much: it overfills even the smallest contact)."""
    rmax = problem.profile.r_max
    bound = f"b = a/gamma within the profile (r_max = {rmax:.6g})" if math.isfinite(rmax) else "the search's end"
    if problem.P0 is not None:
        what = f"the Laplace gap 2 K cos(theta) / P0 = {kelvin_gap(problem):.6g}"
        change = "a larger Laplace pressure (a lower humidity)"
    else:
        what, change = f"the volume V = {problem.V:.6g}", "a smaller volume"
    if too_much:  # more liquid meets it at a smaller contact, as does a narrower meniscus
        return (f"no contact radius fits gamma = {g} with the rigid gap: {what} is already exceeded at the "
                "smallest contact (a = 1e-12); a larger gamma or more liquid")
    room = ", or a profile that extends further" if math.isfinite(rmax) else ""
    return (f"no contact radius fits gamma = {g} with the rigid gap: up to a = {a_hi:.6g} ({bound}) the meniscus "
            f"stays short of {what}; {change}, a smaller gamma (a wider meniscus){room}")
