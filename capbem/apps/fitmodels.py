"""The models ``capbem fit`` fits: capbem's force-distance curve and pull-off sweep, and closed-form comparisons.

Each model is a function ``predict(values) -> forces at the data rows`` (scene units), where
``values`` holds scene quantities (scene keys, scene units) plus the nuisance parameters
``offset`` (the data's approach is c + offset: the data's zero is ``offset`` beyond the contact
point) and ``baseline`` (added to every force).

* :func:`curve_model`: the BEM approach-retract curve of the scene (its formation, its spring),
  traced over the scene's [sweep] range (or the data's, with a 5 % margin) at the
  tolerance ``tol``; the force at each data row is a cubic spline in c along the stable rows the
  punch visits in the row's direction, between jumps (linear where a piece has < 4 rows).
  ``interpolation_error`` estimates its error: the spline on every other row against the spline
  on all rows (a cubic error falls 16-fold when the spacing halves, so this bounds the error of
  the coarse spline, and the one used is ~15x better).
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
from scipy.interpolate import CubicSpline

from capbem.equilibrium.continuation import find_pulloff
from capbem.equilibrium.path import approach_retract
from capbem.errors import CapbemError, SceneError
from capbem.model.profiles import PowerProfile, SphereProfile
from capbem.reference.bridge import rigid_bridge
from capbem.reference.maugis import dmt_load_approach, jkr_load_approach, maugis_scales, md_state

__all__ = ["NUISANCE", "COMPARISONS", "curve_model", "humidity_model", "comparison_model", "quantities_of"]

NUISANCE = ("offset", "baseline")
COMPARISONS = ("rigid", "maugis_dugdale", "jkr", "dmt")
#: Bridge pieces are re-sampled at this many points along s (explicit, ~0.1 ms each) before the spline.
BRIDGE_DENSE = 400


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


def _pieces(rows, direction, sc, curve=None, dense=BRIDGE_DENSE):
    """[(c, q)] arrays of the rows of one direction, split at jumps (two rows at one position) and
    where the branch changes (touch-down: q(c) has a kink there, which a spline across would smear)."""
    rows = [r for r in rows if r.direction == direction]
    pieces, cur = [], []
    for prev, row in zip([None] + rows[:-1], rows):
        if prev is not None and (row.position == prev.position or row.branch != prev.branch) and cur:
            if row.branch != prev.branch and row.position != prev.position:
                cur.append(row)
            pieces.append(cur)
            cur = []
        cur.append(row)
    if cur:
        pieces.append(cur)
    out = []
    for piece in pieces:
        if curve is not None and piece[0].branch == "bridge" and len(piece) > 1:
            s = np.linspace(min(r.point.s for r in piece), min(max(r.point.s for r in piece), 0.0), dense)
            pts = [curve.point_at(float(si)) for si in s]  # the bridge is explicit in b: cheap
            c, q = np.array([p.c for p in pts]), np.array([p.q for p in pts])
        else:
            c, q = np.array([r.c for r in piece]), np.array([r.q for r in piece])
        c, q = sc.from_paper("length", c), sc.from_paper("force", q)
        order = np.argsort(c, kind="stable")
        c, idx = np.unique(c[order], return_index=True)
        out.append((c, q[order][idx]))
    return out


def _spline(c, q, step=1):
    c, q = c[::step] if c.size > 2 * step else c, q[::step] if c.size > 2 * step else q
    if c.size >= 4:
        return CubicSpline(c, q, extrapolate=True)
    if c.size >= 2:
        return lambda x: np.interp(x, c, q)
    return lambda x: np.full_like(np.asarray(x, float), q[0])


def _evaluate(pieces, x, direction, step=1):
    """The force at approaches ``x`` on the pieces in travel order (the last piece reached wins)."""
    out = np.empty_like(x)
    sign = 1.0 if direction == "approach" else -1.0
    for i, xi in enumerate(x):
        k = 0
        for j, (c, _) in enumerate(pieces):
            if (sign > 0 and c[0] <= xi) or (sign < 0 and c[-1] >= xi):
                k = j
        c, q = pieces[k]
        out[i] = _spline(c, q, step)(np.clip(xi, c[0], c[-1])) if c.size > 1 else q[0]
    return out


def curve_model(scene, data, tol):
    """predict(values) for a force-distance ``data`` set; predict.info holds the last curve's rows and errors."""
    rng = _Range(scene, data)
    dirs = np.array(data.direction)

    def predict(values, interpolation_check=False):
        point = scene.with_values(quantities_of(values), blame="--fit") if quantities_of(values) else scene
        fd = approach_retract(rng.problem(point, tol), rng.lo / point.scaling.unit("length"),
                              rng.hi / point.scaling.unit("length"), None, rng.formation, rng.samples)
        x = data.x - values.get("offset", 0.0)
        f, coarse, used = np.empty_like(x), np.empty_like(x), []
        for d in ("approach", "retract"):
            m = dirs == d
            if m.any():
                pieces = _pieces(fd.rows, d, point.scaling, fd.curve)
                used.append((d, pieces))
                f[m] = _evaluate(pieces, x[m], d)
                if interpolation_check:
                    coarse[m] = _evaluate(pieces, x[m], d, step=2)
        predict.rows = used
        if interpolation_check:
            predict.interpolation_error = float(np.max(np.abs(coarse - f)))
        return f + values.get("baseline", 0.0)

    predict.rows, predict.interpolation_error = None, None
    predict.describe = (f"BEM approach-retract curve, formation {rng.formation!r}, range [{rng.lo:.6g}, {rng.hi:.6g}], "
                        f"{rng.samples} samples, spring {rng.k}, tol {tol:g}")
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
