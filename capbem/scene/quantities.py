"""Scenes with scene quantities overridden: the one way a sweep or a map axis changes a scene.

:data:`capbem.scene.sections.SCENE_QUANTITIES` says which quantities there are, their
domains and which scene field each overrides. :func:`check_quantity` says whether a scene
uses a quantity (a volume needs the volume control, a humidity the Kelvin control, ...);
:func:`with_values` builds the scene again from its normalised tables with the values put in,
so that every reader's checks (and Kelvin's equation, E* = E/(1 - nu**2), the length scale of
the punch) apply to the new value exactly as to a value in the file.
"""

from capbem.errors import SceneError
from capbem.scene.sections import SCENE_QUANTITIES, scene_quantity
from capbem.model.profiles import PowerProfile, SphereProfile

__all__ = ["check_quantity", "check_values", "with_values", "problem_at", "check_sweep", "rigid_sphere_radius"]

_LIQUID = {"volume": "a fixed volume (liquid.volume / V)",
           "relative_humidity": "the Kelvin control (liquid.relative_humidity, temperature, molar_volume)",
           "laplace_pressure": "a fixed Laplace pressure (liquid.laplace_pressure / P0)"}


def _valid(units):
    return ", ".join(q.key(units) for q in SCENE_QUANTITIES.values() if q.key(units))


def check_quantity(scene, name, blame="sweep.quantity"):
    """The SceneQuantity ``name`` if ``scene`` uses it; else a SceneError naming ``blame``.

    ``name`` is a scene key in the scene's units (SI: "volume", paper: "V").
    """
    u = scene.units
    try:
        q = scene_quantity(name)
    except KeyError:
        q = None
    if q is None or q.key(u) != name:
        hint = "" if q is None else (f" ({name} is SI only)" if q.key(u) is None else
                                     f" (with units = {u!r} it is called {q.key(u)})")
        raise SceneError(f"{blame} = {name!r} is not a scene quantity{hint}; with units = {u!r} "
                         f"valid quantities are: {_valid(u)}", key=blame, source=scene.source)
    why = _unused(scene, q)
    if why:
        raise SceneError(f"{blame} = {name!r}: {why}", key=blame, source=scene.source)
    return q


def _unused(scene, q):
    """Why the scene does not use quantity ``q``, or '' when it does."""
    liquid = scene.liquid if scene.effects.meniscus else None
    if q.control in _LIQUID or q.control == "meniscus":
        if liquid is None:
            return f"{q.name} needs the meniscus ([liquid] with effects.meniscus = true)"
        if q.control in _LIQUID and liquid.control != q.control:
            return (f"{q.name} needs {_LIQUID[q.control]}, but this scene's liquid is controlled by "
                    f"{_LIQUID[liquid.control]}")
    p, punch = scene.input_profile, scene.punch
    if q.name == "E" and (scene.solid is None or scene.solid.E is None):
        return "E needs a [solid] given with E and nu (this one gives reduced_modulus: sweep that)"
    if q.name == "radius" and not (isinstance(p, SphereProfile) or punch.radius is not None):
        return 'radius needs profile = "sphere", or "power" with n = 1 given with radius'
    if q.name == "A" and not (isinstance(p, PowerProfile) and punch.radius is None and scene.units == "si"):
        return 'A needs profile = "power" given with A'
    if q.name == "n" and not (isinstance(p, PowerProfile) and punch.radius is None):
        return 'n needs profile = "power" given with n (and A in SI, not radius: radius means n = 1)'
    return ""


def check_values(scene, q, values, blame="sweep.range"):
    """SceneError naming ``blame`` unless every value lies in ``q``'s domain."""
    bad = [v for v in values if not q.contains(float(v))]
    if bad:
        raise SceneError(f"{blame} holds {bad[0]!r}, outside the domain of {q.key(scene.units)}: "
                         f"valid is {q.domain()}" + (f" {q.unit_in(scene.units)}" if q.unit_in(scene.units) else ""), key=blame, source=scene.source)


def _put(tables, scene, q, value):
    """Write ``value`` of quantity ``q`` into the normalised tables ``tables``."""
    key = q.key(scene.units)
    table = q.field.split(".")[0]
    if q.control == "load":
        tables["load"] = {key: value}
    elif q.name == "reduced_modulus":
        tables["solid"] = {"reduced_modulus": value}
    else:
        tables[table][key] = value


def with_values(scene, values, blame=None):
    """The Scene with the scene quantities ``values`` ({key: value}, scene units) overridden.

    The result has no [sweep] or [map]; its [load] is the scene's, or the load quantity
    given in ``values``. Errors (a quantity the scene does not use, a value outside the
    domain, a value its reader refuses) are SceneErrors naming ``blame`` (default: the field).
    """
    from capbem.scene.scene import Scene, _assemble, _read

    if scene.surface is not None:
        return _rough_with_values(scene, values, blame)
    tables = scene.to_dict()
    tables.pop("sweep", None)
    tables.pop("map", None)
    for name, value in values.items():
        q = check_quantity(scene, name, blame or "quantity")
        value = float(value)
        check_values(scene, q, (value,), blame or q.field)
        _put(tables, scene, q, value)
    try:
        new = Scene(**_read(tables, scene.source))
        if new.load is not None:
            _assemble(new, new.load.key, new.load.given)
    except SceneError as exc:
        if blame is None:
            raise
        raise SceneError(f"{blame}: at {values}: {exc.args[0] if exc.args else exc}", key=blame,
                         source=scene.source) from None
    return new


def _rough_with_values(scene, values, blame):
    """A [surface] scene with liquid quantities overridden (the summits' meniscus); its humidity sweep dropped."""
    import dataclasses

    from capbem.scene.sections import read_liquid
    from capbem.scene.validate import Section

    if scene.liquid is None:
        raise SceneError("this rough scene has no [liquid] to override", key=blame or "liquid", source=scene.source)
    table = scene.liquid.to_dict(scene.units)
    for name, value in values.items():
        q = check_quantity(scene, name, blame or "quantity")
        if not q.field.startswith("liquid."):
            raise SceneError(f"{blame or 'quantity'} = {name!r}: a [surface] scene overrides liquid quantities only",
                             key=blame or q.field, source=scene.source)
        check_values(scene, q, (float(value),), blame or q.field)
        table[q.key(scene.units)] = float(value)
    try:
        liquid = read_liquid(Section(table, "liquid", scene.source), scene.units)
    except SceneError as exc:
        if blame is None:
            raise
        raise SceneError(f"{blame}: at {values}: {exc.args[0] if exc.args else exc}", key=blame,
                         source=scene.source) from None
    return dataclasses.replace(scene, liquid=liquid, surface=dataclasses.replace(scene.surface, humidity_axis=None))


def problem_at(scene, values, control=None, value=None, blame=None):
    """The dimensionless Problem of ``scene`` with ``values`` overridden, at its [load] or at
    ``control = value`` (dimensionless, as :meth:`capbem.scene.scene.Scene.problem`)."""
    new = with_values(scene, values, blame)
    if control is None and new.load is None:
        raise SceneError("this scene has no [load]; pass control= and value=", key=blame or "load",
                         source=scene.source)
    return new.problem(control, value)


def rigid_sphere_radius(scene):
    """The tip radius R of a sphere or an n = 1 power law in the scene's units (A = 1/(2R)), else None."""
    p = scene.input_profile
    if isinstance(p, SphereProfile):
        return p.radius
    if isinstance(p, PowerProfile) and p.n == 1:
        return scene.punch.radius if scene.punch.radius is not None else 0.5 / p.A
    return None


def _check_references(scene, q):
    refs, sw = scene.sweep.references, scene.sweep
    if "rigid" in refs and (rigid_sphere_radius(scene) is None or q.name == "n"):
        raise SceneError('sweep.references: "rigid" (4 pi R sigma cos(theta)) needs a sphere or an n = 1 power law, '
                         "and a sweep that keeps n = 1", key="sweep.references", source=scene.source)
    if "kelvin_rigid" in refs and scene.liquid.control == "volume":
        raise SceneError('sweep.references: "kelvin_rigid" needs a fixed Laplace pressure (liquid.relative_humidity '
                         "or liquid.laplace_pressure), not a fixed volume", key="sweep.references", source=scene.source)
    if refs and scene.method == "analytic" and "simplified" in refs and sw.key == "n":
        raise SceneError('numerics.method = "analytic" needs integer n', key="sweep.range", source=scene.source)


def check_sweep(scene):
    """The cross-section rules of a quantity [sweep]; builds the scene at both ends of its range."""
    sw = scene.sweep
    q = check_quantity(scene, sw.key, "sweep.quantity")
    if q.control == "load" and scene.load is not None:
        raise SceneError(f"sweep.quantity = {sw.key!r} is a load and conflicts with [load]: drop one",
                         key="sweep.quantity", source=scene.source)
    if scene.load is None and q.control != "load" and not scene.effects.meniscus:
        raise SceneError(f"sweep.quantity = {sw.key!r} without [load] records the pull-off force, which needs the "
                         "meniscus: give a [load] for a dry sweep", key="sweep.quantity", source=scene.source)
    if sw.references and not scene.effects.meniscus:
        raise SceneError("sweep.references need the meniscus", key="sweep.references", source=scene.source)
    _check_references(scene, q)
    for value in (sw.lo, sw.hi):
        point = with_values(scene, {sw.key: value}, blame="sweep.range")
        if point.load is None:
            point.problem("alpha", 1.0)
