"""The models ``capbem fit`` fits: capbem's force-distance curve and pull-off sweep, and closed-form comparisons.

Each model is a function ``predict(values) -> forces at the data rows`` (scene units), where
``values`` holds scene quantities (scene keys, scene units) plus the nuisance parameters
``offset`` (the data's approach is c + offset: the data's zero is ``offset`` beyond the contact
point) and ``baseline`` (added to every force).

* :func:`curve_model`: the BEM force at each data row, a fresh equilibrium at that row's
  position (the approach c, or on the scene's spring the base position c + q/k), on the stretch of
  the scene's approach-retract path (its formation, its spring, traced over the scene's [sweep]
  range or the data's with a 5 % margin) that the row's direction puts it on, at the tolerance
  ``tol`` (:func:`state_at_position`). No interpolation: the model is smooth in the parameters
  to the solve tolerance, which the fit's Jacobian needs (``interpolation_error`` is 0).
* :func:`humidity_model`: the pull-off at each humidity (``find_pulloff`` at the Kelvin pressure).
* :func:`comparison_model`: the rigid thin-gap bridge, Maugis-Dugdale, JKR and DMT for an n = 1
  paraboloid (a sphere is taken as its paraboloid), in the scene's own liquid: the work of
  adhesion w = 2 sigma cos(theta), the Dugdale stress sigma0 = p0 (the Kelvin pressure, or for a
  fixed volume the rigid bridge's p0 at contact). Out of contact MD is the rigid Kelvin bridge at
  sigma0 (its Dugdale zone), DMT the rigid bridge of the scene's liquid (DMT: rigid-body adhesion
  outside contact plus Hertz), JKR zero (no range); in contact the rigid law is held at its D = 0
  value. The closed forms have no hysteresis: they ignore ``direction``.
"""

import dataclasses
import math

import numpy as np

from capbem.equilibrium.approach import state_on_piece
from capbem.equilibrium.continuation import find_pulloff
from capbem.equilibrium.path import approach_retract
from capbem.errors import CapbemError, SceneError
from capbem.model.profiles import PowerProfile, SphereProfile
from capbem.reference.bridge import rigid_bridge
from capbem.reference.maugis import dmt_load_approach, jkr_load_approach, maugis_scales, md_state

__all__ = ["NUISANCE", "COMPARISONS", "curve_model", "state_at_position", "humidity_model", "comparison_model", "quantities_of"]

NUISANCE = ("offset", "baseline")
COMPARISONS = ("rigid", "maugis_dugdale", "jkr", "dmt")


def quantities_of(values):
    """The scene quantities among ``values`` (nuisance parameters dropped)."""
    return {k: v for k, v in values.items() if k not in NUISANCE}


def _with_tol(problem, tol):
    return problem.replace(numerics=dataclasses.replace(problem.numerics, tol=tol))


def _stiffness_unit(scene):
    sc = scene.scaling
    return sc.unit("force") / sc.unit("length")


class _Range:
    """The traced range and spring of ``scene`` in scene units, carried to rescaled scenes."""

    def __init__(self, scene, data):
        sc, sw = scene.scaling, scene.sweep
        if sw is not None and sw.control == "C":
            base = scene.problem("C", sw.lo)
            self.lo, self.hi = sc.from_paper("length", sw.lo), sc.from_paper("length", sw.hi)
            self.samples, self.formation = sw.points, sw.formation
            self.k = None if base.stiffness is None else base.stiffness * _stiffness_unit(scene)
        else:
            span = float(np.ptp(data.x)) or abs(float(data.x[0])) or 1.0
            self.lo, self.hi = float(np.min(data.x)) - 0.05 * span, float(np.max(data.x)) + 0.05 * span
            liquid = scene.liquid if scene.effects.meniscus else None
            self.formation = "kelvin" if liquid is not None and liquid.control != "volume" else "bridge"
            self.samples, self.k = 60, None

    def problem(self, point, tol):
        L = point.scaling.unit("length")
        p = _with_tol(point.problem("C", self.lo / L), tol)
        return p.replace(stiffness=None if self.k is None else self.k / _stiffness_unit(point))


def _segments(rows, direction):
    """(start row, end row) of each stretch the punch travels continuously in ``direction`` (no jumps)."""
    rows = [r for r in rows if r.direction == direction]
    return [(p, r) for p, r in zip(rows[:-1], rows[1:]) if r.position != p.position]


def state_at_position(curve, lo, hi, target, tol):
    """The equilibrium (CurvePoint) at control ``target`` on the stretch of ``curve`` between nodes lo, hi.

    A fresh root in the curve parameter s of Z(s) = target (the approach c, or c + q/k on a
    spring): on the bridge (s < 0) Z is explicit in b, on the contact branch each evaluation is a
    ``solve_at_radius`` seeded from the bracketing contact node. The nodes only bracket the root, so the state does
    not depend on where the trace put them: it is a smooth function of the problem's parameters
    up to the solve tolerance. The root is located to xtol = 1e-3 tol |s|, so that its own
    error stays 1e-3 of the solve's.
    """
    return state_on_piece(curve, lo, hi, target, xtol=1e-3 * tol * max(abs(lo.s), abs(hi.s)))


def _direct(fd, targets, direction, tol):
    """q (paper units) at each control ``targets`` of one direction, each a fresh root (state_at_position)."""
    segs = _segments(fd.rows, direction)
    up = direction == "approach"
    out = np.zeros_like(targets)
    for i, z in enumerate(targets):
        found = None
        for p, r in segs:
            z0, z1 = (p.position, r.position) if up else (r.position, p.position)
            if z0 <= z <= z1:
                found = (p, r)
                break
        if found is None:  # beyond the traced range: the nearest end of the path in this direction
            p, r = min(segs, key=lambda pr: min(abs(pr[0].position - z), abs(pr[1].position - z)))
            found = (p, r)
            z = p.position if abs(p.position - z) < abs(r.position - z) else r.position
        p, r = found
        if p.point is None or r.point is None:
            out[i] = 0.0  # the free punch: no liquid, no contact
            continue
        out[i] = state_at_position(fd.curve, p.point, r.point, float(z), tol).q
    return out


def curve_model(scene, data, tol):
    """predict(values) for a force-distance ``data`` set: the force at each data row, solved directly there.

    ``approach_retract`` traces the path once per evaluation only to tell which stretch of the
    curve (bridge, contact, free; which side of a jump) the punch is on at each data position
    in the row's direction; the force there is then a fresh equilibrium at that position
    (:func:`state_at_position`), so the model is smooth in the parameters to the solve
    tolerance ``tol`` (no interpolation, no nodes that move with the parameters).
    ``predict.rows`` keeps the traced path of the last evaluation (scene units) for plots.
    """
    rng = _Range(scene, data)
    dirs = np.array(data.direction)

    def predict(values, interpolation_check=False):
        point = scene.with_values(quantities_of(values), blame="--fit") if quantities_of(values) else scene
        sc, L = point.scaling, point.scaling.unit("length")
        problem = rng.problem(point, tol)
        fd = approach_retract(problem, rng.lo / L, rng.hi / L, problem.stiffness, rng.formation, rng.samples)
        x = sc.to_paper("length", np.asarray(data.x, float) - values.get("offset", 0.0))
        f = np.empty_like(x)
        for d in ("approach", "retract"):
            m = dirs == d
            if m.any():
                f[m] = sc.from_paper("force", _direct(fd, x[m], d, tol))
        predict.rows = [(r.direction, float(sc.from_paper("length", r.position)), float(sc.from_paper("force", r.q)))
                        for r in fd.rows]
        return f + values.get("baseline", 0.0)

    predict.rows, predict.interpolation_error = None, 0.0
    predict.describe = (f"BEM equilibrium at each data position (approach_retract for the branch), formation "
                        f"{rng.formation!r}, range [{rng.lo:.6g}, {rng.hi:.6g}], spring {rng.k}, tol {tol:g}")
    return predict


def humidity_model(scene, data, tol):
    """predict(values): the pull-off at each humidity of ``data`` (scene units), plus the baseline."""
    def predict(values, interpolation_check=False):
        out = np.empty_like(data.x)
        for i, rh in enumerate(data.x):
            point = scene.with_values({**quantities_of(values), "relative_humidity": float(rh)}, blame="--fit")
            curve = find_pulloff(_with_tol(point.problem("alpha", 1.0), tol))
            out[i] = point.scaling.from_paper("force", curve.pulloff.q)
        predict.interpolation_error = 0.0
        return out + values.get("baseline", 0.0)

    predict.interpolation_error, predict.rows = 0.0, None
    predict.describe = f"pull-off at the Kelvin pressure of each humidity (find_pulloff), tol {tol:g}"
    return predict


def _paraboloid_ok(scene):
    p = scene.input_profile
    return isinstance(p, SphereProfile) or (isinstance(p, PowerProfile) and p.n == 1)


def _contact_curve(law, length, force, approach, c):
    """q at approaches c >= delta_min on the stable (d delta / dA > 0) branch of a parametric law."""
    A = np.geomspace(1e-4, max(3.0, 2.0 * math.sqrt(max(np.max(c), 0.0) / approach + 1.0)), 400)
    P, D = np.array([law(a) for a in A]).T
    k = int(np.argmin(D))
    P, D = P[k:], D[k:]
    inside = c >= D[0]
    q = np.zeros_like(c)
    q[inside] = np.interp(c[inside] / approach, D, P, right=np.nan) * force
    return q, inside


def comparison_model(scene, data, name):
    """predict(values) of comparison ``name`` (COMPARISONS), or None when the scene is not an n = 1 paraboloid."""
    if not _paraboloid_ok(scene) or data.kind != "curve" or not scene.effects.meniscus:
        return None

    def predict(values, interpolation_check=False):
        point = scene.with_values(quantities_of(values), blame="--fit") if quantities_of(values) else scene
        p, sc = point.problem("C", 0.0), point.scaling
        c = sc.to_paper("length", data.x - values.get("offset", 0.0))
        w = 2.0 * p.K * p.cos_theta
        liquid = {"V": p.V} if p.V is not None else {"P0": p.P0}
        P0 = p.P0 if p.P0 is not None else rigid_bridge(0.0, K=p.K, cos_theta=p.cos_theta, V=p.V)[1]
        q = np.zeros_like(c)
        if name == "rigid":
            q = np.array([rigid_bridge(max(-x, 0.0), K=p.K, cos_theta=p.cos_theta, **liquid)[2] for x in c])
        else:
            lam, length, force, approach = maugis_scales(w, P0)
            law = {"maugis_dugdale": lambda a: md_state(a, lam)[:2], "jkr": jkr_load_approach,
                   "dmt": dmt_load_approach}[name]
            q, inside = _contact_curve(law, length, force, approach, c)
            outside = ~inside
            if name == "dmt":
                q[c >= 0] = np.array([_hertz(x) for x in c[c >= 0]]) + rigid_bridge(0.0, K=p.K, cos_theta=p.cos_theta,
                                                                                      **liquid)[2]
                outside = c < 0
            if name in ("maugis_dugdale", "dmt"):
                kw = {"P0": P0} if name == "maugis_dugdale" else liquid
                q[outside] = [_bridge_or_zero(-x, p, kw) for x in c[outside]]
        return sc.from_paper("force", q) + values.get("baseline", 0.0)

    predict.interpolation_error, predict.rows = 0.0, None
    predict.describe = f"closed form {name!r} (capbem.reference), n = 1 paraboloid"
    return predict


def _hertz(c):
    """Hertz load of f = r**2 in paper units (R = 1/2, E* = 1/pi): q = 4/3 E* sqrt(R) c**1.5."""
    return 4.0 / 3.0 / math.pi * math.sqrt(0.5) * c**1.5


def _bridge_or_zero(D, p, kw):
    try:
        return rigid_bridge(max(D, 0.0), K=p.K, cos_theta=p.cos_theta, **kw)[2]
    except CapbemError:  # beyond the Kelvin gap: no bridge (NoEquilibrium)
        return 0.0


def check_names(scene, data, names):
    """SceneError naming ``--fit`` unless every name is a scene quantity this scene uses, or a nuisance."""
    from capbem.scene.quantities import check_quantity

    for name in names:
        if name in NUISANCE:
            continue
        if data.kind == "humidity" and name == "relative_humidity":
            raise SceneError("relative_humidity is the axis of humidity data, not a parameter", key="--fit",
                             source=scene.source)
        check_quantity(scene, name, blame="--fit")
