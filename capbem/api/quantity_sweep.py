"""Sweeps over a scene quantity (``[sweep] quantity = ...``): one row per value, or per equilibrium.

Each value of the axis builds the scene again with that value
(:meth:`capbem.scene.scene.Scene.with_values`), so that the scaling follows a swept
modulus, radius or n. Without a [load] a row is the pull-off (the minimum of the
traced q(a), :func:`capbem.equilibrium.continuation.find_pulloff`, as ``capbem map``'s
``pulloff`` record); with a [load] a row is each equilibrium at that load.

Reference columns run only when asked for (``[sweep] references``); only "simplified"
solves anything (the same point with ``effects.outer_deformation = false``). Every row
carries the validity flags: the Kelvin gap h_K = 2 sigma cos(theta) / p0 against
:data:`MOLECULAR_SIZE`, the thin-gap ratio h(b)/b against
:data:`capbem.api.result.THIN_GAP_LIMIT`, and theta. A flagged or failed row is kept
and marked (``status``), never dropped.
"""

import dataclasses
import math

from capbem.api.result import THIN_GAP_LIMIT, QuantitySweep, above_tol_text
from capbem.calculus.roots import find_root
from capbem.equilibrium.continuation import find_pulloff, unturned
from capbem.equilibrium.loadroots import equilibria_at_load
from capbem.errors import CapbemError, NoEquilibrium
from capbem.scene.quantities import rigid_sphere_radius

__all__ = ["MOLECULAR_SIZE", "quantity_sweep", "columns"]

#: Below this Kelvin gap (m) the continuum meniscus is not physical: about the size of a water molecule
#: (0.28 nm diameter; two molecular layers ~ 0.5 nm, Israelachvili, Intermolecular and Surface Forces, 3rd ed.).
MOLECULAR_SIZE = 0.5e-9
_REF_COLUMNS = {"rigid": "rigid_sphere", "simplified": "simplified", "kelvin_rigid": "kelvin_rigid"}
_STATE = (("a", "length"), ("b", "length"), ("p0", "pressure"), ("volume", "volume"))


def columns(scene):
    """The CSV columns of a quantity sweep of ``scene``, in order."""
    sw = scene.sweep
    refs = [_REF_COLUMNS[r] for r in sw.references]
    flags = ["h_kelvin"] + (["h_kelvin_ok"] if scene.units == "si" else []) + ["thin_gap_ratio", "thin_gap_ok",
                                                                               "theta", "status"]
    if _pulloff_mode(scene):
        return [sw.key, "pulloff", "a", "b", "p0", "volume"] + refs + flags
    return [sw.key, "q", "fa", "a", "b", "p0", "volume", "stable"] + refs + flags


def _pulloff_mode(scene):
    from capbem.scene.sections import scene_quantity

    return scene.load is None and scene_quantity(scene.sweep.key).control != "load"


def _simplified(problem):
    return problem.replace(effects=dataclasses.replace(problem.effects, outer_deformation=False))


def _meniscus_gap(problem, sol):
    """h(b) from Laplace's law (1.2) at the solution, dimensionless (with the azimuthal term if on)."""
    w = 2.0 * problem.K * problem.cos_theta
    extra = problem.K / sol.b if problem.effects.azimuthal_curvature else 0.0
    return w / (sol.p0 + extra)


def _flags(point, problem, sol):
    sc = point.scaling
    h_k = 2.0 * problem.K * problem.cos_theta / sol.p0
    ratio = _meniscus_gap(problem, sol) / sol.b
    out = {"h_kelvin": sc.from_paper("length", h_k)}
    if point.units == "si":
        out["h_kelvin_ok"] = bool(out["h_kelvin"] >= MOLECULAR_SIZE)
    out.update(thin_gap_ratio=float(ratio), thin_gap_ok=bool(ratio <= THIN_GAP_LIMIT),
               theta=point.liquid.contact_angle)
    return out


def _rigid_punch_radius(profile, h):
    """b with f(b) = h on the dimensionless profile (f rises monotonically from f(0) = 0); None where f
    stays below h up to the profile's end (a sphere's f(R) = R, a table's last row)."""
    top = profile.r_max
    hi = min(1.0, top)  # never evaluated beyond the end: a sphere's f is undefined past r = R
    while profile(hi) < h and hi < top:
        hi = min(hi * 2.0, top)
    if profile(hi) < h:
        return None
    return find_root(lambda r: float(profile(r)) - h, 0.0, hi)


def _references(scene, point, problem, sign, simplified):
    """The requested reference columns in scene units: loads (sign -1) or adhesion forces (sign +1).

    ``simplified`` is a function of the simplified Problem giving that column (dimensionless).
    """
    sc, out = point.scaling, {}
    for ref in scene.sweep.references:
        if ref == "rigid":
            R = rigid_sphere_radius(point) / sc.length
            out["rigid_sphere"] = sc.from_paper("force", sign * 4.0 * math.pi * R * problem.K * problem.cos_theta)
        elif ref == "kelvin_rigid":
            h = 2.0 * problem.K * problem.cos_theta / problem.P0
            b = _rigid_punch_radius(problem.profile, h)
            if b is not None:
                out["kelvin_rigid"] = sc.from_paper("force", sign * math.pi * problem.P0 * b * b)
            else:  # the reference does not exist; the row's own value stands
                out["kelvin_rigid"] = None
                top = sc.from_paper("length", float(problem.profile(problem.profile.r_max)))
                out["status_kelvin_rigid"] = (f"flag: no kelvin_rigid: h_K = {sc.from_paper('length', h):.6g} exceeds "
                                              f"the punch's height {top:.6g} at its end, so no b has f(b) = h_K")
        else:
            try:
                out["simplified"] = sc.from_paper("force", simplified(_simplified(problem)))
            except CapbemError as exc:
                out["simplified"] = None
                out["status_simplified"] = f"failed: simplified: {type(exc).__name__}: {exc}"
    return out


def _state(point, sol):
    return {name: point.scaling.from_paper(kind, getattr(sol, name)) for name, kind in _STATE}


def _failure(point, exc):
    """A row's note of a failed solve, a NoEquilibrium in the point's units (``api.run.in_scene_units``)."""
    from capbem.api.run import in_scene_units

    if isinstance(exc, NoEquilibrium):
        exc = in_scene_units(exc, point)
    return f"failed: {type(exc).__name__}: {exc}"


def _status(row, sol=None):
    """"ok", or "flag: ..." (computed, marked) and "failed: ..." notes joined by "; "; ``sol``, the row's
    solution, is flagged where its error estimate is above tol (Solution.above_tol)."""
    above = sol.above_tol() if sol is not None else {}
    tol_note = f"flag: error estimate above tol = {sol.tol:g} ({above_tol_text(above)})" if above else ""
    notes = [x for x in (row.get("status"), tol_note, row.pop("status_kelvin_rigid", None),
                         row.pop("status_simplified", None)) if x]
    return "; ".join(notes) or "ok"


def _pulloff_row(scene, point, value):
    problem = point.problem("alpha", 1.0)
    row, sol = {scene.sweep.key: value}, None
    try:
        sol, note = _pulloff(point, problem)
        row.update(pulloff=point.scaling.from_paper("force", sol.q), **_state(point, sol))
        row.update(_flags(point, problem, sol))
        if note:
            row["status"] = note
    except CapbemError as exc:
        row["status"] = _failure(point, exc)
        row["theta"] = point.liquid.contact_angle
    row.update(_references(scene, point, problem, -1.0, lambda p: _pulloff(point, p)[0].q))
    row["status"] = _status(row, sol)
    return [row]


def _pulloff(point, problem):
    """(the pull-off Solution, a status note or ""): the series' under ``method = "analytic"``, else the BEM's."""
    from capbem.api.run import analytic_pulloff

    if point.method == "analytic":
        return analytic_pulloff(problem), ""
    curve = find_pulloff(problem)
    sol = curve.pulloff
    if curve.pulloff_at_vanishing_contact:
        return sol, "flag: pull-off at vanishing contact (the a -> 0 limit)"
    if sol.a >= curve.solutions[-1].a:
        # a trace that broke off names its cause; only a complete one ran out of range
        why = f"the trace broke off before the load turned: {curve.message}" if not curve.complete else \
            unturned(problem, curve)
        return sol, f"failed: {why}"
    return sol, ""


def _solutions(point, problem):
    from capbem.api.run import analytic_solutions, bem_solutions

    if point.method == "analytic":
        return analytic_solutions(problem)
    if problem.control == "Q" and problem.effects.meniscus:
        return equilibria_at_load(problem)
    return bem_solutions(problem)


def _load_rows(scene, point, value):
    problem = point.problem()
    try:
        sols = _solutions(point, problem)
    except CapbemError as exc:
        return [{scene.sweep.key: value, "status": _failure(point, exc),
                 "theta": point.liquid.contact_angle if point.liquid else None}]
    rows, simple = [], None
    for sol in sols:
        row = {scene.sweep.key: value, "q": point.scaling.from_paper("force", sol.q),
               "fa": point.scaling.from_paper("force", sol.fa), **_state(point, sol), "stable": sol.stable}
        if problem.effects.meniscus:
            row.update(_flags(point, problem, sol))

            def nearest(p, a=sol.a):
                nonlocal simple
                if simple is None:
                    simple = _solutions(point, p)
                return min(simple, key=lambda s: abs(s.a - a)).fa

            row.update(_references(scene, point, problem, 1.0, nearest))
        row["status"] = _status(row, sol)
        rows.append(row)
    return rows


def quantity_sweep(scene):
    """The rows (dicts in the scene's units, keyed by :func:`columns`) of a quantity [sweep]."""
    sw = scene.sweep
    rows = []
    pull = _pulloff_mode(scene)
    for value in sw.values():
        point = scene.with_values({sw.key: value}, blame="sweep.range")
        rows.extend(_pulloff_row(scene, point, value) if pull else _load_rows(scene, point, value))
    return rows


def run(scene, t0):
    """The QuantitySweep of ``scene``; ``t0`` is the start time (time.perf_counter)."""
    import time

    rows = quantity_sweep(scene)
    return QuantitySweep(scene, tuple(rows), tuple(columns(scene)), time.perf_counter() - t0)
