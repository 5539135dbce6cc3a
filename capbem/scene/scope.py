"""What a scene may ask of the solvers it names: the series' case, what a rough surface's laws fix, a map.

:func:`check_series_scope` keeps ``method = "analytic"`` to the problems the paper's series answers
(``capbem.model.problem.series_gap``), and :func:`check_surface_scope` keeps ``[effects]`` and
``[numerics]`` out of a ``[surface]`` scene, whose asperity laws fix them. Either would otherwise be
answered by something else without a word. :func:`check_map_scope` does the same for a ``[map]``.
Called by ``scene._check`` once the scene is built.
"""

from capbem.errors import SceneError
from capbem.model.problem import Effects, Numerics, series_gap
from capbem.model.units import scene_key
from capbem.scene.sections import DRY_RECORDS, LOADLESS_RECORDS, scene_quantity

__all__ = ["check_map_scope", "check_series_scope", "check_surface_scope", "has_load_axis"]


def check_surface_scope(scene):
    """A rough surface's asperity laws fix what [effects] and [numerics] would set elsewhere: the laws
    choose the outer deformation (exact or simplified), leave the azimuthal curvature out, and are tabulated
    to their own tolerance (docs/rough.md). Asking for anything else would be ignored, so it is an error."""
    if scene.effects.azimuthal_curvature:
        _refuse(scene, "a rough surface's asperity laws leave the azimuthal curvature out (docs/rough.md); "
                       "drop effects.azimuthal_curvature", "effects.azimuthal_curvature")
    if scene.effects.outer_deformation != Effects().outer_deformation:
        _refuse(scene, 'a rough surface chooses the outer deformation by its laws: surface.laws = ["simplified"] '
                       "is the rigid outer surface; drop effects.outer_deformation", "effects.outer_deformation")
    if scene.numerics != Numerics():
        _refuse(scene, "a rough surface's asperity tables are built to their own tolerance, 1e-6 (docs/rough.md): "
                       "[numerics] does not apply; drop it", "numerics")


def check_series_scope(scene):
    """The series answers a [load] at a contact radius, a ratio gamma or a load, and a sweep of those or of
    a scene quantity, in the paper's case (``model.problem.series_gap``). A map, a rough surface and an
    approach (the force-distance curve) are the BEM's alone: under method = "analytic" they would run the
    BEM unasked, so they are errors, as is any point of the scene outside the paper's case."""
    sweep, load = scene.sweep, scene.load
    where = ("a [map] (its records are BEM solves)" if scene.map is not None
             else "a rough [surface] (its asperity laws are BEM tables)" if scene.surface is not None
             else "an approach sweep (the force-distance curve)" if sweep is not None and sweep.control == "C"
             else "an approach [load]" if load is not None and load.control == "C" else None)
    if where is not None:
        _refuse(scene, f'numerics.method = "analytic" (the paper\'s series) does not cover {where}; '
                       'use method = "bem"', "numerics.method")
    for problem in _series_problems(scene):
        reason = series_gap(problem)
        if reason:
            _refuse(scene, f'numerics.method = "analytic" {reason}; use method = "bem"', "numerics.method")


def _refuse(scene, message, key):
    raise SceneError(message, key=key, source=scene.source)


def _series_problems(scene):
    """The problems whose case decides whether the series covers the scene: its [load], a sweep's first
    point, a quantity sweep's ends and every n it steps through."""
    sw = scene.sweep
    if sw is None:
        return [scene.problem()]
    if sw.control != "quantity":
        return [scene.problem(sw.control, sw.hi)]
    values = sw.values() if sw.key == "n" else (sw.lo, sw.hi)
    points = [scene.with_values({sw.key: v}, "sweep.range") for v in values]
    return [p.problem() if p.load is not None else p.problem("alpha", 1.0) for p in points]


def has_load_axis(scene):
    """Whether one of the [map] axes is a load (Q, force, alpha, ...: a quantity of the load control)."""
    return any(scene_quantity(a.quantity).control == "load" for a in (scene.map.x, scene.map.y))


def _check_axis(scene, name, axis):
    """The axis's quantity is one the scene uses (:func:`capbem.scene.quantities.check_quantity`)."""
    from capbem.scene.quantities import check_quantity

    key = f"map.{name}.quantity"
    check_quantity(scene, axis.quantity, key)


def check_map_scope(scene):
    """What a [map] may ask for: no [surface] or [sweep] beside it, axes the scene uses, records a dry map or a
    loadless map can give; then the Problem at each corner of the grid, which checks every range end."""
    spec, u = scene.map, scene.units
    if scene.surface is not None:  # was "this map needs a load", whatever [load] said
        _refuse(scene, "[surface] and [map] conflict: a map point is one punch's solve; for a rough surface "
                       "sweep relative_humidity with [sweep] (docs/scene.md)", "map")
    if scene.sweep is not None:
        _refuse(scene, "[sweep] and [map] conflict: a map point is one solve; give [load] or a load axis", "sweep")
    for name, axis in zip("xy", (spec.x, spec.y)):
        _check_axis(scene, name, axis)
    if not scene.effects.meniscus and any(r not in DRY_RECORDS for r in spec.record):
        _refuse(scene, f"a dry map can record only {', '.join(DRY_RECORDS)}", "map.record")
    load_axis = has_load_axis(scene)
    needs_load = any(r not in LOADLESS_RECORDS for r in spec.record)
    if scene.load is None and not load_axis and needs_load:
        _refuse(scene, "this map needs a load: give [load] or make one axis "
                       f"{scene_key(u, 'Q')} or {scene_key(u, 'alpha')}", "load")
    for x in (spec.x.lo, spec.x.hi):
        for y in (spec.y.lo, spec.y.hi):
            point = scene.map_point(x, y)
            if scene.load is not None or load_axis:
                scene.map_problem(x, y, point=point)
