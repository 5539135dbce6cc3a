"""Scene-level entry points: solve, sweep, compare.

These wire a validated :class:`~capbem.scene.Scene` to the BEM solver (or, with
``method = "analytic"``, to the paper's series) and wrap the dimensionless
answers in :class:`~capbem.api.result.Result` objects that convert back to SI.
"""

import dataclasses
import math
import time

import numpy as np

from capbem.equilibrium.continuation import bracketing_curve, refine_pulloff, trace
from capbem.equilibrium.loadroots import equilibria_at_load
from capbem.errors import NoEquilibrium, SceneError
from capbem.model.problem import series_gap
from capbem.api.result import Curve, ForceCurve, Result
from capbem.equilibrium.approach import equilibria_at_approach
from capbem.equilibrium.bridge import BridgeState, bridge_displacement
from capbem.equilibrium.path import approach_retract
from capbem.equilibrium.ladder import QUANTITIES, Solution, initial_state, solve_at, solve_gamma

__all__ = ["solve", "sweep", "compare", "analytic_solutions", "analytic_pulloff", "bem_solutions", "as_scene",
           "in_scene_units"]


def as_scene(scene):
    """A Scene as is, or loaded from a TOML path."""
    from capbem.scene.scene import Scene, load_scene

    if isinstance(scene, Scene):
        return scene
    return load_scene(scene)


def bem_solutions(problem):
    """All BEM equilibria of one dimensionless problem, ascending in a."""
    if problem.control == "C":
        return equilibria_at_approach(problem)
    if problem.control == "Q" and problem.effects.meniscus:
        return equilibria_at_load(problem)
    # each solve below is an answer in itself, compared with no nearby one: unpolished (ladder.solve_at)
    if problem.control == "gamma":
        return [solve_gamma(problem)]
    if problem.control == "Q":
        # dry: the load grows monotonically with a; start from the power-law scaling
        at = min(1.0, 0.5 * problem.profile.r_max)
        trial = solve_at(problem.replace(control="alpha", value=at), initial_state(problem, at), check=False,
                         stability=False, polish=False)
        a0 = min(at * max(problem.value / trial.q, 1e-300) ** (1.0 / 3.0), 0.9 * problem.profile.r_max)
        return [solve_at(problem, initial_state(problem, a0), polish=False)]
    return [solve_at(problem, initial_state(problem, problem.value), polish=False)]


def _fields(problem, sol, points=101):
    """p(r) on [0, a], u(r) on [0, 2b] and h(r) on [a, b], dimensionless."""
    if isinstance(sol.state, BridgeState):
        return _bridge_fields(problem, sol.state, points)
    a, b = sol.a, max(sol.b, sol.a)
    r_in = np.linspace(0.0, a, points)
    out = {"r_contact": r_in.tolist(), "p_contact": sol.pressure(r_in).tolist()}
    r_all = np.linspace(0.0, 2.0 * b, 2 * points)
    out["r"] = r_all.tolist()
    out["u"] = sol.displacement(r_all).tolist()
    if problem.effects.meniscus:
        r_m = np.linspace(a, b, points)
        out["r_meniscus"] = r_m.tolist()
        out["h"] = np.asarray(sol.gap(r_m)).tolist()
    return out


def _bridge_fields(problem, st, points):
    """The fields of a separated bridge (a = 0): no contact pressure, the lift u(r) on [0, 2b], h(r) on [0, b]."""
    r_all = np.linspace(0.0, 2.0 * st.b, 2 * points)
    r_m = np.linspace(0.0, st.b, points)
    h = problem.profile(r_m) + bridge_displacement(problem, st, r_m) - st.c
    return {"r_contact": [], "p_contact": [], "r": r_all.tolist(),
            "u": bridge_displacement(problem, st, r_all).tolist(), "r_meniscus": r_m.tolist(), "h": h.tolist()}


def analytic_solutions(problem, approach="exact"):
    """The paper's series (corrected) for a power-law punch, as Solutions.

    Only for the volume control, integer n and no azimuthal term; otherwise a
    SceneError says why.
    """
    from capbem.series import equilibria as analytic

    n, K, V, approach = _series_case(problem, approach)
    if problem.control == "alpha":
        states = [analytic.solve_alpha(problem.value, n, K, V, approach)]
    elif problem.control == "gamma":
        states = [analytic.solve_gamma(problem.value, n, K, V, approach)]
    else:
        states = list(analytic.solve_load(problem.value, n, K, V, approach))
    return [_series_solution(s, V) for s in states]


def analytic_pulloff(problem, approach="exact"):
    """The series' pull-off (the minimum load along the curve of ``problem``'s liquid), as a Solution."""
    from capbem.series import equilibria as analytic

    n, K, V, approach = _series_case(problem, approach)
    return _series_solution(analytic.pulloff(n, K, V, approach), V)


def _series_case(problem, approach):
    """(n, K, V, approach) of a problem the series covers; a SceneError says why another is not."""
    reason = series_gap(problem)
    if reason:
        raise SceneError(f"method = 'analytic' {reason}", key="numerics.method")
    approach = "simplified" if not problem.effects.outer_deformation else approach
    return int(problem.profile.n), problem.K, problem.V, approach


def _series_solution(s, V):
    return Solution(a=s.alpha, b=s.beta, p0=s.P0, c=s.C, q=s.Q, fa=s.Fa, volume=V,
                    stable=bool(s.stable), error_estimate={}, residuals={}, rings=0, degree=0,
                    iterations=0, history=(), state=s)


def in_scene_units(exc, scene):
    """A solver's NoEquilibrium in the units of an SI scene (the solvers speak dimensionless).

    A load beyond pull-off is re-stated in newtons; any other gets the scales of its numbers, lengths in
    units of L and forces in p* L**2. A paper-units scene's is returned as it is.
    """
    if scene.units != "si":
        return exc
    sc = scene.scaling
    if exc.pulloff is not None and scene.load is not None and scene.load.control == "Q":
        pull = sc.from_paper("force", exc.pulloff)
        return NoEquilibrium(f"load.force = {scene.load.given:.6g} N is beyond pull-off: the pull-off force is "
                             f"{pull:.6g} N (dimensionless: {exc})", pulloff=pull)
    return NoEquilibrium(f"{exc} (dimensionless: lengths in units of L = {sc.length:.6g} m, forces in units of "
                         f"p* L**2 = {sc.unit('force'):.6g} N)", pulloff=exc.pulloff)


def _no_tables(scene, map_tasks, store=None):
    if map_tasks is not None:
        raise SceneError("map_tasks (the command line's --workers/--scheduler) runs the asperity-table builds of a "
                         "[surface] scene; this scene has no [surface]", key="surface", source=scene.source)
    if store is not None:
        raise SceneError("store (the command line's --tables) keeps the asperity tables of a [surface] scene; "
                         "this scene has no [surface]", key="surface", source=scene.source)


def solve(scene, fields=False, map_tasks=None, store=None):
    """Solve a [load] scene: every equilibrium, ascending in contact radius.

    Parameters
    ----------
    scene : Scene or path
        A validated scene (or a TOML path).
    fields : bool
        Also compute p(r), u(r) and h(r): BEM solves only (a SceneError for the series or a surface).
        ``Result.fields`` holds them dimensionless, ``Result.to_dict()`` in the scene's units.
    map_tasks : callable, optional
        Where a [surface] scene's asperity tables are built (:mod:`capbem.api.rough`).
    store : optional
        Where a [surface] scene's law families are kept between runs (:func:`capbem.api.rough.build_laws`).

    Returns
    -------
    Result
    """
    scene = as_scene(scene)
    if fields and (scene.surface is not None or scene.method == "analytic"):
        what = "a rough surface (its force is a sum over summits)" if scene.surface is not None else \
            "the series (method = \"analytic\")"
        raise SceneError(f"the fields p(r), u(r), h(r) come from one BEM solve; {what} has none: drop --fields",
                         key="surface" if scene.surface is not None else "numerics.method", source=scene.source)
    if scene.surface is not None:  # a rough surface: capbem.api.rough
        from capbem.api.rough import rough_force
        return rough_force(scene, map_tasks, store)
    _no_tables(scene, map_tasks, store)
    if scene.load is None:
        other = "a [map] scene is run with `capbem map`" if scene.map is not None else \
            "a [sweep] scene is run with `capbem sweep`"
        raise SceneError(f"this scene has no [load] table; {other}", key="load", source=scene.source)
    t0 = time.perf_counter()
    problem = scene.problem()
    try:
        sols = analytic_solutions(problem) if scene.method == "analytic" else bem_solutions(problem)
    except NoEquilibrium as exc:
        raise in_scene_units(exc, scene) from None
    flds = tuple(_fields(problem, s) for s in sols) if fields else None
    return Result(scene, tuple(sols), scene.method, time.perf_counter() - t0, flds)


def sweep(scene, map_tasks=None, store=None):
    """Trace a [sweep] scene: the curve and its pull-off point.

    A quantity sweep (``[sweep] quantity``) gives a QuantitySweep instead
    (:mod:`capbem.api.quantity_sweep`), an approach sweep a ForceCurve.

    A contact-radius sweep traces q(a) on the given grid; a load sweep solves
    every equilibrium at each load. The pull-off (minimum load) is refined on
    the traced curve. ``map_tasks`` is where a [surface] scene's asperity tables
    are built, ``store`` where its law families are kept (:mod:`capbem.api.rough`).
    """
    scene = as_scene(scene)
    if scene.surface is not None and scene.surface.humidity_sweep:  # capbem.api.rough_humidity
        from capbem.api.rough_humidity import rough_humidity
        return rough_humidity(scene, map_tasks, store)
    if scene.surface is not None:  # a rough surface: capbem.api.rough
        from capbem.api.rough import rough_curve
        return rough_curve(scene, map_tasks, store)
    _no_tables(scene, map_tasks, store)
    if scene.sweep is None:
        raise SceneError("this scene has no [sweep] table; a [load] scene is run with `capbem solve`",
                         key="sweep", source=scene.source)
    t0 = time.perf_counter()
    sw = scene.sweep
    if sw.control == "quantity":
        from capbem.api.quantity_sweep import run

        return run(scene, t0)
    if sw.control == "C":
        base = scene.problem(control="C", value=sw.lo)
        try:
            fd = approach_retract(base, sw.lo, sw.hi, base.stiffness, sw.formation, samples=sw.points)
        except NoEquilibrium as exc:
            raise in_scene_units(exc, scene) from None
        return ForceCurve(scene, fd, time.perf_counter() - t0)
    base = scene.problem(control="alpha", value=max(sw.lo, 1e-300) if sw.control == "alpha" else 1.0)
    if scene.method == "analytic":
        return _series_curve(scene, base, t0)
    if sw.control == "alpha":
        if not (sw.lo > 0):
            raise SceneError("a contact-radius sweep needs lo > 0", key=f"sweep.{sw.key}")
        curve = trace(base, grid=np.asarray(sw.values()))
        pull = curve.pulloff if base.effects.meniscus else None
        return Curve(scene, curve.solutions, pull, scene.method, time.perf_counter() - t0,
                           curve.complete, curve.message)
    loads = np.linspace(sw.lo, sw.hi, sw.points)
    pull = None
    if base.effects.meniscus:
        # one bracketing curve serves every load of the sweep
        curve = refine_pulloff(base, bracketing_curve(base.replace(control="Q", value=float(np.max(loads)))))
        pull = curve.pulloff
        sols, beyond, missed, why = _at_loads(loads, lambda Q: equilibria_at_load(
            base.replace(control="Q", value=Q), curve=curve))
        why = curve.message or why
    else:  # a dry punch carries no tensile load: its pull-off is 0 (ladder.solve_at)
        sols, beyond, missed, why = _at_loads(loads, lambda Q: bem_solutions(base.replace(control="Q", value=Q)))
    return Curve(scene, tuple(sols), pull, scene.method, time.perf_counter() - t0, not missed,
                 _missed_loads(scene, missed, why), beyond)


def _at_loads(loads, solve):
    """(every equilibrium at the loads, ascending in a; the loads beyond pull-off; the loads missed; why).

    A load beyond pull-off has no equilibrium: the sweep reports the pull-off, and the load in
    ``Curve.beyond_pulloff``. Any other load without an equilibrium (the traced curve ends before it) is
    missed, and the sweep is then incomplete.
    """
    sols, beyond, missed, why = [], [], [], ""
    for Q in loads:
        try:
            sols.extend(solve(float(Q)))
        except NoEquilibrium as exc:
            if exc.pulloff is not None:
                beyond.append(float(Q))
            else:
                missed.append(float(Q))
                why = why or str(exc)
    return sorted(sols, key=lambda s: s.a), tuple(beyond), missed, why


def _missed_loads(scene, missed, why):
    """The message of a load sweep that missed the loads ``missed`` (dimensionless), in the scene's units."""
    if not missed:
        return ""
    shown = ", ".join(f"{scene.scaling.from_paper('force', Q):.6g}" for Q in missed)
    unit = " N (the solver, dimensionless: " if scene.units == "si" else " ("
    return f"no equilibrium found at the loads {shown}{unit}{why})"


def _series_curve(scene, base, t0):
    """A contact-radius or load sweep by the series: the solutions at each grid value, and the pull-off."""
    sw = scene.sweep
    if sw.control == "alpha":
        if not (sw.lo > 0):
            raise SceneError("a contact-radius sweep needs lo > 0", key=f"sweep.{sw.key}")
        sols = [s for a in sw.values() for s in analytic_solutions(base.replace(value=float(a)))]
        beyond, missed, why = (), [], ""
    else:
        sols, beyond, missed, why = _at_loads(np.linspace(sw.lo, sw.hi, sw.points),
                                              lambda Q: analytic_solutions(base.replace(control="Q", value=Q)))
    return Curve(scene, tuple(sols), analytic_pulloff(base), "analytic", time.perf_counter() - t0, not missed,
                 _missed_loads(scene, missed, why), beyond)


def compare(scene):
    """BEM, analytic exact and analytic simplified side by side for a [load] scene.

    Returns (bem, tables): the BEM Solutions, ascending in a, and for each of
    them a table, a list of rows (quantity, bem, exact, simplified,
    rel_diff_exact, rel_diff_simplified, estimate, flagged) against the series
    equilibria nearest in contact radius.
    """
    scene = as_scene(scene)
    problem = scene.problem()
    reason = series_gap(problem)
    if reason:  # before any solve: the comparison needs both sides
        key = "load" if problem.control not in ("alpha", "gamma", "Q") else "numerics.method"
        raise SceneError(f"capbem compare sets the BEM beside the paper's series, which {reason}", key=key,
                         source=scene.source)
    bem = bem_solutions(problem)
    exact = analytic_solutions(problem, "exact")
    simple = analytic_solutions(problem.replace(effects=dataclasses.replace(problem.effects, outer_deformation=False)),
                                "simplified")
    tables = []
    for s in bem:
        e = min(exact, key=lambda x: abs(x.a - s.a)) if exact else None
        m = min(simple, key=lambda x: abs(x.a - s.a)) if simple else None
        rows = []
        # the scales of the error estimate: q and c are sums that can cancel
        scales = dict(zip(QUANTITIES, s.error_scales()))
        for name in QUANTITIES:
            vb = getattr(s, name)
            ve = getattr(e, name) if e else math.nan
            vm = getattr(m, name) if m else math.nan
            scale = max(scales[name], 1e-300)
            de = abs(vb - ve) / scale
            dm = abs(vb - vm) / scale
            est = s.error_estimate.get(name, 0.0)
            # 1e-12: the rounding level of the series evaluation itself
            rows.append((name, vb, ve, vm, de, dm, est, bool(de > max(est, 1e-12))))
        tables.append(rows)
    return bem, tables
