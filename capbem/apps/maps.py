"""Regime maps (``capbem map``): one independent BEM solve per point of a 2-D grid.

A scene's ``[map]`` names two axes and the quantities to record
(:data:`capbem.scene.sections.RECORD_QUANTITIES`); an axis runs over any scene
quantity (:data:`capbem.scene.sections.SCENE_QUANTITIES`), overridden through
:meth:`capbem.scene.scene.Scene.map_point`. Every point runs from scratch, at the
scene's tolerance, only the solves its records need (``Record.solves``): the
exact one (with the outer deformation), the simplified one (without it, the
paper's simplified approach; only for the ``*_rel_diff`` records) and the
pull-off trace. Nothing is carried from one point to another, so a point's row depends only on the scene and its grid
position, and the CSV is the same bit for bit whatever the executor (serial,
process pool, Dask) and the worker count.

Conventions
-----------
* Under a load control (Q) or an approach (C, with or without a spring) with
  several equilibria the row holds the stable one under that control (dq/da > 0
  for a load; with two stable roots, the larger contact radius); a load or an
  approach with only unstable equilibria is a NoEquilibrium failure. The exact and
  simplified solutions are each the stable root of their own problem. A
  contact-radius or gamma control has one equilibrium, recorded whatever its
  stability under load control.
* The exact solution always includes the outer deformation, whatever
  ``effects.outer_deformation`` says; every point uses the BEM solver.
* ``pulloff`` is the minimum of the traced load curve; when it lies at a
  vanishing contact it is the load at the smallest traced radius (1e-3 of the
  meniscus radius). A trace that stops early, or whose load still falls at
  its last radius, is a ConvergenceError, not a pull-off.
* A point that fails records the class and message of its first failure in
  ``status`` and ``message`` (``status = ok`` otherwise); the quantities that
  could still be computed are recorded, the others are left empty.

The CSV has columns ``ix, iy, <x quantity>, <y quantity>, <records...>,
status, message, scene, code`` (``scene``: a digest of the normalised scene;
``code``: one of the source that computed the row, :func:`capbem.apps.mapfile.code_digest`; both checked by
``--resume``), one row per finished point in grid order (``iy`` outer).
Finished points are flushed in chunks, each by writing the whole file to a
temporary file and renaming it over the output, so the file is always a
complete CSV of whole rows.
"""

from collections import Counter
import dataclasses
import math
import os
import time

from capbem.apps.executors import results
from capbem.apps.mapfile import (cell_text, code_digest, collect_rows, columns, read_map, record_columns,  # noqa: F401
                                 resumed_rows, scene_digest, write_map)  # read_map, record_columns: re-exported
from capbem.apps.output import refuse_existing
from capbem.errors import CapbemError, ConvergenceError, NoEquilibrium, SceneError
from capbem.model.units import quantity, scene_key
from capbem.scene.sections import record_solves

__all__ = ["MapResult", "run_map", "read_map", "columns", "record_columns", "evaluate_point", "stable_solution",
           "with_outer_deformation"]

#: the recorded quantities of the exact solution converted to the scene's units
_SCALED = ("alpha", "beta", "gamma", "q", "p0", "fa")
_DIFFS = {"fa_rel_diff": "fa", "p0_rel_diff": "p0", "alpha_rel_diff": "a", "beta_rel_diff": "b"}


@dataclasses.dataclass(frozen=True)
class MapResult:
    """What a :func:`run_map` call did: ``total`` grid points, ``computed`` now, ``failed`` by status."""

    path: str
    total: int
    computed: int
    failed: Counter
    elapsed: float


def _points(scene):
    """(ix, iy, x, y) of every point, in file order."""
    xs, ys = scene.map.x.values(), scene.map.y.values()
    return [(i, j, x, y) for j, y in enumerate(ys) for i, x in enumerate(xs)]


def _point(scene, x, y):
    """(Problem, scene-unit Scaling) at one map point; a map without a load searches at Q = 0."""
    point = scene.map_point(x, y)  # an axis over E, radius, n, ... changes the scaling too
    loads = {scene_key(scene.units, name) for name in ("Q", "alpha")}
    if scene.load is None and not {scene.map.x.quantity, scene.map.y.quantity} & loads:
        return scene.map_problem(x, y, control="Q", value=0.0, point=point), point.scaling
    return scene.map_problem(x, y, point=point), point.scaling


def stable_solution(problem, curve=None):
    """The BEM equilibrium of a problem; under a load or an approach the stable one (the larger radius of several).

    ``curve``: a bracketing curve of the same problem traced to this load or a larger one (:func:`_shared_curve`).
    """
    from capbem.api.run import bem_solutions
    from capbem.equilibrium.loadroots import equilibria_at_load

    sols = bem_solutions(problem) if curve is None else equilibria_at_load(problem, curve)
    if problem.control not in ("Q", "C"):  # a contact radius or a ratio gamma has one equilibrium
        return sols[0]
    stable = [s for s in sols if s.stable is not False]
    if not stable:
        raise NoEquilibrium(f"no stable equilibrium at {problem.control} = {problem.value:.6g} "
                            f"({len(sols)} unstable)")
    return max(stable, key=lambda s: s.a)


# repr(the problem at its load axis' largest load) -> [its bracketing curve, the same with its pull-off
# refined, once a point near it asked], the newest _SHARED_MAX
_SHARED = {}
_SHARED_MAX = 32


def _shared_curve(scene, x, y, outer_deformation):
    """The bracketing curve that the points of a load axis share, or None (no load axis, dry, or it broke off).

    It is traced once, at the axis' largest load, for every point that differs
    only in its load. Its segments do not depend on the load, so each point's own
    curve is its beginning, and each point's roots are the ones it would find alone
    (:func:`capbem.equilibrium.continuation.bracketing_curve`). A curve that breaks
    off is not shared, since a point's own curve is then traced again on the full grid. A point whose load
    comes near the curve's pull-off gets the curve with its pull-off refined, refined once for them all.
    """
    from capbem.equilibrium.continuation import bracketing_curve, refine_pulloff
    from capbem.equilibrium.loadroots import near_pulloff

    axis = next((name for name, ax in (("x", scene.map.x), ("y", scene.map.y))
                 if ax.quantity == scene_key(scene.units, "Q")), None)
    if axis is None:
        return None
    top = max(getattr(scene.map, axis).values())
    problem = _point(scene, top, y)[0] if axis == "x" else _point(scene, x, top)[0]
    if problem.control != "Q" or not problem.effects.meniscus:
        return None
    problem = with_outer_deformation(problem, outer_deformation)
    key = repr(problem)
    if key not in _SHARED:
        if len(_SHARED) >= _SHARED_MAX:
            del _SHARED[next(iter(_SHARED))]
        _SHARED[key] = [bracketing_curve(problem, retrace=False), None]
    shared = _SHARED[key]
    curve = shared[0]
    if not curve.complete:
        return None
    if near_pulloff(curve, _point(scene, x, y)[0].value):
        # the point needs the pull-off refined (equilibria_at_load would refine it alone): once per curve
        if shared[1] is None:
            shared[1] = refine_pulloff(problem, curve, locate=False)  # its load decides; a map records no radius
        curve = shared[1]
    return curve


def _pulloff(problem):
    """The pull-off load; a minimum at the end of a stopped or too short trace is no pull-off, so it fails."""
    from capbem.equilibrium.continuation import find_pulloff, unturned

    curve = find_pulloff(problem)
    if not curve.complete:
        raise ConvergenceError(f"the load curve is incomplete, so its minimum is no pull-off: {curve.message}")
    if curve.pulloff.a >= curve.solutions[-1].a:
        raise ConvergenceError(f"{unturned(problem, curve)}; its minimum (a = {curve.pulloff.a:.6g}) is no pull-off")
    return curve.pulloff.q


def with_outer_deformation(problem, on):
    """The problem with the outer deformation switched on (the exact approach) or off (the simplified one)."""
    return problem.replace(effects=dataclasses.replace(problem.effects, outer_deformation=on))


def _in_scene_units(scaling, name, sol):
    """The recorded quantity ``name`` (alpha, q, ...) of a solution in the scene's units."""
    qty = quantity(name)
    return scaling.from_paper(qty.kind, getattr(sol, qty.attr))


def _message(exc):
    return " ".join(str(exc).split())


def _shared(scene, x, y, outer_deformation):
    """:func:`_shared_curve`, or None when its trace fails (the point then traces and reports its own)."""
    try:
        return _shared_curve(scene, x, y, outer_deformation)
    except CapbemError:  # the point's own trace meets the same failure and names it
        return None


def evaluate_point(scene, x, y):
    """The recorded values at one map point: (dict name -> float or int, status, message)."""
    record = scene.map.record
    out, failures = {}, []

    def attempt(label, fn):
        try:
            return fn()
        except Exception as exc:  # the map goes on; the row says what failed
            failures.append((type(exc).__name__, f"{label}: {_message(exc)}"))
            return None

    built = attempt("scene", lambda: _point(scene, x, y))
    if built is None:
        return out, *failures[0]
    problem, sc = built
    meniscus = problem.effects.meniscus
    solves = record_solves(record)  # a point runs only the solves its records need
    exact = simple = None
    if "exact" in solves:
        exact = attempt("exact", lambda: stable_solution(with_outer_deformation(problem, True) if meniscus
                                                         else problem, _shared(scene, x, y, True)))
    if "simplified" in solves:
        simple = attempt("simplified", lambda: stable_solution(with_outer_deformation(problem, False),
                                                               _shared(scene, x, y, False)))
    if exact is not None:
        values = {name: _in_scene_units(sc, name, exact) for name in _SCALED}
        values["iterations"] = exact.iterations
        if meniscus:
            values["fa_over_rigid"] = exact.fa / (2 * math.pi * problem.K * (1 + exact.gamma ** 2))
        out.update({k: v for k, v in values.items() if k in record})
        if simple is not None:
            for name, attr in _DIFFS.items():
                if name in record:
                    e, s = getattr(exact, attr), getattr(simple, attr)
                    out[name] = abs(s - e) / abs(e) if e != 0 else math.inf
    if "pulloff" in solves:
        q = attempt("pull-off", lambda: _pulloff(with_outer_deformation(problem, True)))
        if q is not None:
            if "pulloff" in record:
                out["pulloff"] = sc.force_from_paper(q)
            if "pulloff_over_2pik" in record:
                out["pulloff_over_2pik"] = abs(q) / (2 * math.pi * problem.K)
    status, message = failures[0] if failures else ("ok", "")
    return out, status, message


def _task(scene, ix, iy, x, y):
    """One CSV row (a list of strings) for grid point (ix, iy); runs in a worker."""
    values, status, message = evaluate_point(scene, x, y)
    cells = [str(ix), str(iy), repr(x), repr(y)] + [cell_text(values.get(r)) for r in scene.map.record]
    return ix, iy, cells + [status, message, scene_digest(scene), code_digest()]  # the worker's own code


def run_map(scene, output, workers=None, scheduler=None, resume=False, force=False, chunk=None, on_chunk=None):
    """Compute the map of ``scene`` into the CSV ``output``.

    Parameters
    ----------
    scene : Scene or path
        A scene with a ``[map]`` table.
    output : path
        The CSV; it must not exist unless ``resume`` or ``force``.
    workers : int, optional
        Local processes (default ``os.cpu_count()``); 1 runs in this process.
    scheduler : str, optional
        A Dask distributed scheduler address (``tcp://host:port``); overrides ``workers``.
    resume : bool
        Keep the points already in ``output`` and compute the rest.
    force : bool
        Overwrite an existing ``output`` (ignored with ``resume``).
    chunk : int, optional
        Finished points per write (default: about 1/20 of the map, 1 to 64);
        a write also happens after 30 s with points pending.
    on_chunk : callable, optional
        Called as ``on_chunk(written, total)`` after every write.

    Returns
    -------
    MapResult
    """
    from capbem.api.run import as_scene

    scene = as_scene(scene)
    if scene.map is None:
        raise SceneError("this scene has no [map] table; see capbem.scene for its format", key="map",
                         source=scene.source)
    path = os.path.abspath(output)
    header = columns(scene)
    refuse_existing(path, force=force or resume, hint="pass --resume to continue it or --force to overwrite it")
    points = _points(scene)
    done = resumed_rows(scene, path, header, points) if resume and os.path.exists(path) else {}
    todo = [p for p in points if (p[0], p[1]) not in done]
    status = header.index("status")
    failed = Counter(r[status] for r in done.values() if r[status] != "ok")
    t0 = time.perf_counter()
    if todo:
        chunk = chunk or max(1, min(64, len(points) // 20))
        collect_rows(results(_task, scene, todo, workers, scheduler), path, header, done, failed, len(points),
                 chunk, on_chunk)
    else:
        write_map(path, header, done)
    return MapResult(path, len(points), len(todo), failed, time.perf_counter() - t0 if todo else 0.0)
