"""The closed-form comparisons of ``capbem fit``: the rigid bridge and the Maugis-Dugdale, JKR and DMT spheres.

Each model is a function ``predict(values) -> forces at the data rows`` like capbem's own
(:mod:`capbem.apps.fitmodels`), for an n = 1 paraboloid (a sphere is taken as its paraboloid) in
the scene's liquid: the work of adhesion w = 2 sigma cos(theta), the Dugdale stress sigma0 = p0
(the Kelvin pressure, or for a fixed volume the rigid bridge's p0 at contact).

* ``rigid``: the rigid thin-gap bridge (capbem.reference.bridge) out of contact, held at its
  D = 0 value in contact.
* ``dmt``: Hertz plus the rigid bridge at D = 0 in contact, the rigid bridge outside (DMT:
  rigid-body adhesion outside the contact).
* ``jkr``, ``maugis_dugdale``: the stable branch (d delta / dA > 0, from the fold on) of the
  parametric law of capbem.reference.maugis, each row's contact radius an exact root of
  delta(A) = c (so the model is smooth in the parameters); outside, JKR carries no force and
  Maugis-Dugdale the rigid Kelvin bridge at sigma0 (its Dugdale zone).
  The closed forms have no hysteresis: they ignore ``direction``.

Fair fits (:func:`comparison_names`, :func:`comparison_starts`). Each comparison fits the
quantities of capbem's fit that it depends on (the rigid bridge has no modulus, JKR no liquid
amount) plus its own adhesion, ``surface_tension`` (w), which sets every closed form's
pull-off; it is started from several points and the best fit kept (capbem.apps.fit): the
scene's values, and the closed-form estimates from the data: w from the pull-off force F
(F = 2 pi w R for DMT and the rigid bridge at contact, 3/2 pi w R for JKR, both for
Maugis-Dugdale, whose pull-off lies between; Maugis 1992), a fixed volume from the separation
D_1/2 at which the force has fallen to half its pull-off (the rigid fixed-volume bridge,
F = F0 (1 - D / sqrt(D**2 + V / (pi R))), gives V = 3 pi R D_1/2**2), a Kelvin pressure from
the same D_1/2 (F linear in D, vanishing at h_K = 2 D_1/2), with the contact point (offset) at
the pull-off position; for JKR also the modulus whose neck (the stable branch down to its fold)
spans D_1/2, or the whole separated range of the data.
"""

import math

import numpy as np

from capbem.apps.fitmodels import NUISANCE, quantities_of, spring_stiffness
from capbem.calculus.roots import find_root, minimise
from capbem.errors import CapbemError
from capbem.model.profiles import PowerProfile, SphereProfile
from capbem.reference.bridge import rigid_bridge
from capbem.reference.maugis import jkr_load_approach, maugis_scales, md_state
from capbem.scene.sections import scene_quantity

__all__ = ["COMPARISONS", "WORK", "comparison_model", "comparison_names", "comparison_starts", "unsupported"]

COMPARISONS = ("rigid", "maugis_dugdale", "jkr", "dmt")
WORK = "surface_tension"
_ELASTIC = frozenset({"E", "reduced_modulus"})
_AMOUNT = frozenset({"volume", "laplace_pressure", "relative_humidity", "temperature"})
_IGNORES = {"rigid": _ELASTIC, "jkr": _AMOUNT, "maugis_dugdale": frozenset(), "dmt": frozenset()}
_PULLOFF = {"rigid": (2.0,), "dmt": (2.0,), "jkr": (1.5,), "maugis_dugdale": (1.5, 2.0)}  # F / (pi w R)


def _paraboloid_ok(scene):
    p = scene.input_profile
    return isinstance(p, SphereProfile) or (isinstance(p, PowerProfile) and p.n == 1)


def _canonical(name):
    return name if name in NUISANCE else scene_quantity(name).name


def comparison_names(scene, name, names):
    """The parameters comparison ``name`` fits: those of ``names`` it depends on, plus the surface tension."""
    out = [n for n in names if _canonical(n) not in _IGNORES[name]]
    work = scene_quantity(WORK).key(scene.units)
    return out if work in out else [work] + out


def _stable_branch(law, x):
    """(P, inside): Maugis' load at approaches x on the stable branch of ``law`` (A -> (P, Delta)).

    The branch starts at the fold, the minimum of Delta(A) (Brent's minimiser); each x at or
    beyond it is an exact root of Delta(A) = x (Brent), the rest are outside the contact. Delta
    rises along the branch, so the rows are solved in rising x, each bracketed from the last
    root up (a Maugis-Dugdale law costs a root per call: the brackets keep them few).
    """
    memo = {}

    def at(A):
        if A not in memo:
            memo[A] = law(A)
        return memo[A]

    a_lo, d_lo = minimise(lambda A: at(A)[1], 1e-8, 2.0, xatol=1e-12)
    P, inside = np.zeros_like(x), x >= d_lo
    step = 0.1 * a_lo + 1e-3
    for i in sorted(np.flatnonzero(inside), key=lambda i: x[i]):
        A = a_lo  # a row at the last root's Delta (to its tolerance) is that root
        if d_lo < x[i]:
            hi = a_lo + step
            while at(hi)[1] <= x[i]:
                hi = a_lo + 2.0 * (hi - a_lo)
            A = find_root(lambda A: at(A)[1] - x[i], a_lo, hi, fa=d_lo - x[i], fb=at(hi)[1] - x[i])
            step = max(2.0 * (A - a_lo), 1e-9 * A)
        a_lo, d_lo = A, at(A)[1]
        P[i] = at(A)[0]
    return P, inside


def _rigid(p, D, **liquid):
    """The rigid bridge's load at separation D >= 0, zero beyond a Kelvin gap (no bridge there)."""
    try:
        return rigid_bridge(max(D, 0.0), K=p.K, cos_theta=p.cos_theta, **liquid)[2]
    except CapbemError:  # NoEquilibrium: beyond the Kelvin gap
        return 0.0


def _hertz(c):
    """Hertz load of f = r**2 in paper units (R = 1/2, E* = 1/pi): q = 4/3 E* sqrt(R) c**1.5."""
    return 4.0 / 3.0 / math.pi * math.sqrt(0.5) * c**1.5


def _paper_load(name, p, c):
    """q (paper units) of comparison ``name`` at the approaches c of problem p."""
    w = 2.0 * p.K * p.cos_theta
    liquid = {"V": p.V} if p.V is not None else {"P0": p.P0}
    if name == "rigid":
        return np.array([_rigid(p, -x, **liquid) for x in c])
    if name == "dmt":
        q = np.array([_rigid(p, -x, **liquid) for x in np.minimum(c, 0.0)])
        q[c >= 0] += [_hertz(x) for x in c[c >= 0]]
        return q
    P0 = p.P0 if p.P0 is not None else rigid_bridge(0.0, K=p.K, cos_theta=p.cos_theta, V=p.V)[1]
    lam, _, force, approach = maugis_scales(w, P0)
    law = jkr_load_approach if name == "jkr" else (lambda A: md_state(A, lam)[:2])
    P, inside = _stable_branch(law, c / approach)
    q = P * force
    if name == "maugis_dugdale":
        q[~inside] = [_rigid(p, -x, P0=P0) for x in c[~inside]]
    return q


def unsupported(scene, data):
    """Why the closed forms cannot be compared with ``data`` on ``scene``, or "" when they can."""
    if data.kind != "curve" or not _paraboloid_ok(scene) or not scene.effects.meniscus:
        return "needs force-distance data and an n = 1 paraboloid or sphere with a meniscus"
    if spring_stiffness(scene) is not None:  # the data's column is then Z = c + q/k, the closed forms take c
        return "the scene is on a spring ([sweep] spring_stiffness): the closed forms have none"
    return ""


def comparison_model(scene, data, name):
    """predict(values) of comparison ``name`` (COMPARISONS), or None when :func:`unsupported` says why not."""
    if unsupported(scene, data):
        return None

    def predict(values, interpolation_check=False):
        point = scene.with_values(quantities_of(values), blame="--fit") if quantities_of(values) else scene
        p, sc = point.problem("C", 0.0), point.scaling
        c = sc.to_paper("length", np.asarray(data.x, float) - values.get("offset", 0.0))
        return sc.from_paper("force", _paper_load(name, p, c)) + values.get("baseline", 0.0)

    predict.interpolation_error, predict.rows = 0.0, None
    predict.describe = f"closed form {name!r} (capbem.reference), n = 1 paraboloid"
    return predict


def _half_separation(data):
    """D_1/2: from the pull-off row to where the force, on the separated side, falls to half the pull-off.

    The crossing is interpolated linearly between the two rows that straddle it; None without one.
    """
    i = int(np.argmin(data.y))
    side = np.flatnonzero(data.x < data.x[i])
    side = side[np.argsort(data.x[side])]
    half = 0.5 * data.y[i]
    out = np.flatnonzero(data.y[side] >= half)  # rows with at most half the pull
    if out.size == 0:
        return None
    j = side[out[-1]]
    k = side[out[-1] + 1] if out[-1] + 1 < side.size else i
    x = data.x[j] + (half - data.y[j]) * (data.x[k] - data.x[j]) / (data.y[k] - data.y[j])
    return float(data.x[i] - x)


def _soft_modulus(w, D):
    """E* / E*_scene (paper units, E*_scene = 1 / pi, R = 1/2) at which JKR's neck spans D: |Delta_fold| scale = D.

    JKR's stable branch reaches down to Delta = -3 6**(-2/3) in Maugis' approach unit
    (pi**2 w**2 R / K_M**2)**(1/3), K_M = 4 E* / 3 (capbem.reference.maugis).
    """
    scale = D / (3.0 * 6.0 ** (-2.0 / 3.0))
    return 0.75 * math.pi * math.sqrt(math.pi**2 * w * w * 0.5 / scale**3)


def comparison_starts(scene, data, name, params):
    """Starts ({name: value}, scene units) for comparison ``name`` fitting ``params`` (Parameters started at
    the scene's values): the scene's own, then the estimates from the data (module docstring)."""
    starts = [{}]
    F, i = -float(np.min(data.y)), int(np.argmin(data.y))
    p, sc = scene.problem("C", 0.0), scene.scaling
    keys = {_canonical(q.name): q for q in params}
    if WORK not in keys or not F > 0 or not p.cos_theta > 0:
        return starts
    d_half = _half_separation(data)
    offset = {"offset": float(data.x[i])} if "offset" in keys else {}
    for k in _PULLOFF[name]:
        w = F / sc.from_paper("force", k * math.pi * 0.5)  # paper units: F = k pi w R, R = 1/2
        est = {keys[WORK].name: keys[WORK].start * w / (2.0 * p.K * p.cos_theta)}
        if d_half:
            D = sc.to_paper("length", d_half)
            if "volume" in keys:
                est[keys["volume"].name] = sc.from_paper("volume", 1.5 * math.pi * D * D)
            if "laplace_pressure" in keys:
                est[keys["laplace_pressure"].name] = sc.from_paper("pressure", w / (2.0 * D))
        starts.append({**est, **offset})
        moduli = [keys[n] for n in ("reduced_modulus", "E") if n in keys]
        if name == "jkr" and moduli:
            # JKR carries no force out of contact: its neck must span the attraction the data show
            for D in {d_half, float(data.x[i] - np.min(data.x))} - {None, 0.0}:
                f = _soft_modulus(w, sc.to_paper("length", D))
                starts.append({**est, **offset, **{q.name: q.start * f for q in moduli}})
    return starts
