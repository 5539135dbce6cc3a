"""The models ``capbem fit`` fits: capbem's force-distance curve and its pull-off against humidity.

Each model is a function ``predict(values) -> forces at the data rows`` (scene units), where
``values`` holds scene quantities (scene keys, scene units) plus the nuisance parameters
``offset`` (the data's approach is c + offset: the data's zero is ``offset`` beyond the contact
point) and ``baseline`` (added to every force).

* :func:`curve_model`: the BEM force at each data row, the equilibrium at that row's position
  (the approach c, or on the scene's spring the base position c + q/k), on the stretch of the
  scene's approach-retract path (its formation, its spring, traced over the scene's [sweep] range
  or the data's with a 5 % margin) that the row's direction puts it on (:func:`state_at_position`).
  The bridge (a = 0) is explicit in b; the contact branch is read from its Chebyshev interpolant
  (:class:`capbem.apps.fitbranch.ContactBranch`, ~17 BEM solves per evaluation), resolved to 0.1
  of the solve tolerance ``tol``, so the model is smooth in the parameters to the solve tolerance,
  which the fit's Jacobian needs; where the interpolant is not resolved, fresh solves at each row.
* :func:`humidity_model`: the pull-off at each humidity (``find_pulloff`` at the Kelvin pressure).

The closed-form comparisons are in :mod:`capbem.apps.fitcompare`.
"""

import dataclasses

import numpy as np

from capbem.apps.fitbranch import ContactBranch, Unresolved
from capbem.equilibrium.approach import state_on_piece
from capbem.equilibrium.continuation import find_pulloff
from capbem.equilibrium.path import approach_retract
from capbem.errors import SceneError

__all__ = ["NUISANCE", "curve_model", "state_at_position", "humidity_model", "quantities_of", "spring_stiffness"]

NUISANCE = ("offset", "baseline")
_RECENT = 8  # paths kept: a Jacobian of up to 7 quantities and its base point


def quantities_of(values):
    """The scene quantities among ``values`` (nuisance parameters dropped)."""
    return {k: v for k, v in values.items() if k not in NUISANCE}


def _with_tol(problem, tol):
    return problem.replace(numerics=dataclasses.replace(problem.numerics, tol=tol))


def _stiffness_unit(scene):
    sc = scene.scaling
    return sc.unit("force") / sc.unit("length")


def spring_stiffness(scene):
    """The spring stiffness (scene units) of a scene whose [sweep] runs over the approach on a spring, else None."""
    sw = scene.sweep
    if sw is None or sw.control != "C":
        return None
    k = scene.problem("C", sw.lo).stiffness
    return None if k is None else k * _stiffness_unit(scene)


class _Range:
    """The traced range and spring of ``scene`` in scene units, carried to rescaled scenes."""

    def __init__(self, scene, data):
        sc, sw = scene.scaling, scene.sweep
        self.given = sw is not None and sw.control == "C"
        if self.given:
            self.lo, self.hi = sc.from_paper("length", sw.lo), sc.from_paper("length", sw.hi)
            self.samples, self.formation = sw.points, sw.formation
            self.k = spring_stiffness(scene)
        else:
            span = float(np.ptp(data.x)) or abs(float(data.x[0])) or 1.0
            self.lo, self.hi = float(np.min(data.x)) - 0.05 * span, float(np.max(data.x)) + 0.05 * span
            liquid = scene.liquid if scene.effects.meniscus else None
            self.formation = "kelvin" if liquid is not None and liquid.control != "volume" else "bridge"
            self.samples, self.k = 60, None

    def check(self, x, offset=0.0, source=None):
        """SceneError naming ``sweep.approach`` unless every data position ``x - offset`` lies in the traced range.

        Beyond it the path gives no force: a row there would be held at the path's end value.
        """
        z = np.asarray(x, float) - offset
        out = (z < self.lo) | (z > self.hi)
        if out.any():
            shift = f" shifted by the fitted offset {offset:.6g}" if offset else ""
            where, fix = (("the [sweep] approach range", "widen sweep.approach") if self.given else
                          ("the data's range with its 5 % margin", "give a [sweep] approach range"))
            raise SceneError(f"{int(out.sum())} data rows (approach{shift} {float(z[out].min()):.6g} to "
                             f"{float(z[out].max()):.6g}) lie beyond {where} [{self.lo:.6g}, {self.hi:.6g}] that the "
                             f"model traces: {fix} to cover them", key="sweep.approach", source=source)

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

    A root in the curve parameter s of Z(s) = target (the approach c, or c + q/k on a spring): on
    the bridge (s < 0) Z is explicit in b, on the contact branch each evaluation is the curve's
    ``point_at`` (the interpolant, or a fresh ``solve_at_radius`` seeded from the bracketing node).
    The nodes only bracket the root, so the state does not depend on where the trace put them: it
    is a smooth function of the problem's parameters up to the solve tolerance. The root is
    located to xtol = 1e-3 tol |s|, so that its own error stays 1e-3 of the solve's.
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


def curve_model(scene, data, tol, interpolate=True):
    """predict(values) for a force-distance ``data`` set: the force at each data row, its own equilibrium.

    ``approach_retract`` traces the path once per evaluation, on the interpolated contact branch
    (:class:`~capbem.apps.fitbranch.ContactBranch`), to tell which stretch of the curve (bridge,
    contact, free; which side of a jump) the punch is on at each data position in the row's
    direction; the force there is the equilibrium at that position (:func:`state_at_position`).
    ``predict.rows`` keeps the traced path of the last evaluation (scene units) for plots,
    ``predict.interpolation_error`` its interpolant's estimate, ``predict.solves`` its BEM solves and
    ``predict.builds`` the paths traced so far (an evaluation that changes only offset or baseline
    reuses the last).
    ``interpolate=False`` solves every contact row afresh instead (the reference the interpolant is checked on).
    """
    rng = _Range(scene, data)
    rng.check(data.x, source=scene.source)
    dirs = np.array(data.direction)
    paths, last = {}, {}  # recent paths by scene quantities: a Jacobian's offset and baseline columns reuse them

    def predict(values, interpolation_check=False):
        key = tuple(sorted(quantities_of(values).items()))
        if key not in paths:
            point = scene.with_values(quantities_of(values), blame="--fit") if quantities_of(values) else scene
            problem = rng.problem(point, tol)
            paths[key] = point, _path(problem, rng, point.scaling.unit("length"), interpolate, last.get("branch"))
            last["branch"] = paths[key][1][1]
            while len(paths) > _RECENT:
                paths.pop(next(iter(paths)))  # the oldest
            predict.builds += 1
        point, (fd, branch) = paths[key]
        sc = point.scaling
        predict.interpolation_error = branch.estimate if branch is not None else 0.0
        predict.solves = branch.solves if branch is not None else None
        x = sc.to_paper("length", np.asarray(data.x, float) - values.get("offset", 0.0))
        f = np.empty_like(x)
        for d in ("approach", "retract"):
            m = dirs == d
            if m.any():
                f[m] = sc.from_paper("force", _direct(fd, x[m], d, tol))
        predict.rows = [(r.direction, float(sc.from_paper("length", r.position)), float(sc.from_paper("force", r.q)))
                        for r in fd.rows]
        return f + values.get("baseline", 0.0)

    predict.rows, predict.interpolation_error, predict.solves, predict.builds = None, 0.0, None, 0
    predict.check_range = lambda values: rng.check(data.x, values.get("offset", 0.0), scene.source)
    predict.spring = rng.k  # on a spring the data's approach column is the base position Z = c + q/k
    predict.describe = (f"BEM equilibrium at each data position (approach_retract on the Chebyshev-interpolated "
                        f"contact branch), formation "
                        f"{rng.formation!r}, range [{rng.lo:.6g}, {rng.hi:.6g}], spring {rng.k}, tol {tol:g}")
    return predict


def _path(problem, rng, L, interpolate, seeds=None):
    """(approach-retract path, ContactBranch): on the interpolated branch, else (unresolved) fresh solves.

    ``seeds``: the branch of the last evaluation, whose node solutions start the new nodes' solves.
    """
    args = (problem, rng.lo / L, rng.hi / L, problem.stiffness, rng.formation, rng.samples)
    if interpolate and problem.effects.meniscus:
        try:
            branch = ContactBranch(problem, problem.numerics.tol, seeds)
            return approach_retract(*args, contact_at=branch), branch
        except Unresolved:
            pass
    return approach_retract(*args), None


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
    predict.check_range = lambda values: None  # every humidity is its own pull-off: no traced range
    predict.describe = f"pull-off at the Kelvin pressure of each humidity (find_pulloff), tol {tol:g}"
    return predict


def refuse_repeats(scene, option, names):
    """A SceneError naming what the command-line ``option`` (--fit, --fix) names twice: a slip, not a request."""
    twice = sorted({n for n in names if list(names).count(n) > 1})
    if twice:
        raise SceneError(f"{option} names {', '.join(twice)} more than once", key=option, source=scene.source)


def check_names(scene, data, names):
    """SceneError naming ``--fit`` unless every name is a scene quantity this scene uses, or a nuisance."""
    from capbem.scene.quantities import check_quantity

    if not names:
        raise SceneError(f"--fit names no parameter: give scene quantities (e.g. volume), or {', '.join(NUISANCE)} "
                         "to fit the nuisance parameters alone", key="--fit", source=scene.source)
    liquid = scene.liquid if scene.effects.meniscus else None
    if data.kind == "humidity" and (liquid is None or liquid.control != "relative_humidity"):
        # else the first pull-off, at the data's humidity, blamed --fit for a relative_humidity it never named
        what = "no meniscus" if liquid is None else f"its liquid fixed by liquid.{liquid.control}"
        raise SceneError(f"{data.source} holds pull-offs against relative_humidity, which need a scene at the Kelvin "
                         f"control (liquid.relative_humidity, temperature, molar_volume); this scene has {what}",
                         key="liquid", source=scene.source)
    refuse_repeats(scene, "--fit", names)
    for name in names:
        if name in NUISANCE:
            continue
        if data.kind == "humidity" and name == "relative_humidity":
            raise SceneError("relative_humidity is the axis of humidity data, not a parameter", key="--fit",
                             source=scene.source)
        q = check_quantity(scene, name, blame="--fit")
        if q.control == "load":  # both models set their own control: an approach, or the pull-off
            raise SceneError(f"--fit = {name!r} is the scene's [load] control, which the fitted model does not use "
                             f"(it {'traces the approach' if data.kind == 'curve' else 'finds the pull-off'}); "
                             "fit a quantity of [punch], [solid] or [liquid]", key="--fit", source=scene.source)
