"""Scenes: one TOML file describing one physical situation, parsed once.

All validation happens here: a scene that parses builds valid
:class:`capbem.model.problem.Problem` objects, and everything past this module works
with frozen dataclasses, never with dicts. The keys are ``units``,
``[punch]``, ``[solid]``, ``[liquid]``, ``[load]`` or ``[sweep]``,
``[effects]``, ``[numerics]`` and, for a regime map, ``[map]``
(docs/scene.md is the reference).

Unit conventions
----------------
``units = "si"`` (default): metres, pascals, newtons, N/m, m**3, degrees,
kelvin. The scene is made dimensionless with
:meth:`capbem.model.units.Scaling.si`. ``units = "paper"``: the dimensionless
variables of section 2 of the paper, p* = L = 1. There ``[solid]``, the
Kelvin keys and the power-law ``A``/``radius`` are not allowed (A = 1 by
definition of L); the other profiles read their lengths as dimensionless.

A regime map is ``[map]`` with ``record = [...]`` (names from
:data:`RECORD_QUANTITIES`) and two axis tables ``[map.x]`` and ``[map.y]``,
each with ``quantity`` (any key of :data:`capbem.scene.sections.SCENE_QUANTITIES`
in the scene's units), ``range = [lo, hi]``, ``count`` and ``spacing``
("linear" or "log"). An axis overrides the scene's value of its quantity
(:meth:`Scene.map_point`).
"""

from collections.abc import Mapping
from dataclasses import dataclass
import math
import os
from pathlib import Path

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from capbem.scene.punch import Punch, read_punch
from capbem.scene.sections import (
    RECORD_QUANTITIES,
    Liquid,
    Load,
    MapAxis,
    MapSpec,
    Solid,
    Sweep,
    effects_dict,
    numerics_dict,
    read_effects,
    read_liquid,
    read_load,
    read_map,
    read_numerics,
    read_solid,
    read_sweep,
)
from capbem.scene.validate import Section, type_name
from capbem.scene.scope import check_map_scope, check_series_scope, check_surface_scope, has_load_axis
from capbem.scene.surface import Surface, read_surface
from capbem.errors import SceneError
from capbem.model.problem import CONTROLS, Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.model.units import Scaling, paper_name, scene_key

__all__ = [
    "Scene",
    "Punch",
    "Solid",
    "Liquid",
    "Load",
    "Sweep",
    "MapAxis",
    "MapSpec",
    "RECORD_QUANTITIES",
    "SECTIONS",
    "load_scene",
    "builtin_scene",
]

#: The top-level keys of a scene.
SECTIONS = ("units", "punch", "solid", "liquid", "load", "sweep", "effects", "numerics", "map", "surface")


def _scaled(profile, units, solid, source):
    """(Scaling, dimensionless profile) of a profile in the scene's units."""
    if units == "paper":
        return Scaling.paper(), profile
    try:
        scaling = Scaling.si(profile, solid.reduced_modulus)
        return scaling, profile.scaled(scaling.length)
    except (ArithmeticError, ValueError) as exc:
        raise SceneError(f"the punch and solid give no usable length or pressure scale ({exc}); "
                         "check the magnitudes in [punch] and [solid]", key="punch", source=source) from None


@dataclass(frozen=True)
class Scene:
    """One validated scene.

    Attributes
    ----------
    units : {"si", "paper"}
    punch : Punch, the [punch] as given; ``input_profile`` is its profile, in the scene's units.
    profile : the dimensionless profile, ``input_profile.scaled(scaling.length)``.
    scaling : :class:`capbem.model.units.Scaling` (identity for paper units).
    solid : Solid or None (paper units).
    liquid : Liquid or None (dry scenes may omit it).
    load : Load or None; sweep : Sweep or None (exactly one, unless a map).
    effects, numerics : :class:`capbem.model.problem.Effects`, :class:`capbem.model.problem.Numerics`.
    method : {"bem", "analytic"}
    map : MapSpec or None
    source : the scene file, if any.
    """

    units: str
    punch: Punch
    profile: object
    scaling: Scaling
    solid: Solid | None
    liquid: Liquid | None
    load: Load | None
    sweep: Sweep | None
    effects: Effects
    numerics: Numerics
    method: str
    map: MapSpec | None = None
    source: str | None = None
    surface: Surface | None = None  # a rough surface (capbem.scene.surface): [load]/[sweep] give separations

    @property
    def input_profile(self):
        """The punch profile in the scene's units (SI: metres)."""
        return self.punch.profile

    @property
    def profile_si(self):
        """The punch in metres, or None for a paper-units scene."""
        return self.input_profile if self.units == "si" else None

    def to_dict(self):
        """The normalised scene (defaults filled in) as a plain JSON-serialisable dict."""
        u = self.units
        parts = {"units": u, "punch": self.punch.to_dict(u), "solid": self.solid and self.solid.to_dict(),
                 "liquid": self.liquid and self.liquid.to_dict(u), "load": self.load and self.load.to_dict(),
                 "sweep": self.sweep and self.sweep.to_dict(), "effects": effects_dict(self.effects),
                 "numerics": numerics_dict(self.method, self.numerics), "map": self.map and self.map.to_dict(),
                 "surface": self.surface and self.surface.to_dict()}
        if self.surface is not None:  # the summits are the punches; the separations are its [load] or [sweep]
            del parts["punch"]
            table, given = self.surface.separations_dict()
            parts[table] = given
        return {k: v for k, v in parts.items() if v is not None}

    @classmethod
    def from_dict(cls, d, source=None):
        """Validate a scene given as nested dicts (the structure of the TOML file).

        Raises
        ------
        SceneError
            On any invalid, missing, conflicting or unknown key.
        """
        scene = cls(**_read(d, None if source is None else str(source)))
        _check(scene)
        return scene

    def problem(self, control=None, value=None):
        """The dimensionless Problem of a [load] scene, or at ``control = value`` (dimensionless).

        Parameters
        ----------
        control : {"alpha", "gamma", "Q", "C"}, optional
            Override the scene's load control (required for a [sweep] scene); "quantity" in a
            quantity sweep gives the Problem at ``value`` of its quantity (scene units).
        value : float, optional
            Its dimensionless value.
        """
        if control == "quantity" and self.sweep is not None and self.sweep.control == "quantity":
            # a quantity sweep at the value ``value`` of its quantity (scene units): at [load], else at alpha = 1
            point = self.with_values({self.sweep.key: value}, blame="sweep.range")
            return point.problem() if point.load is not None else point.problem("alpha", 1.0)
        if control is None and value is None:
            if self.load is None and self.surface is not None:
                # a rough scene: one of its summits, at zero approach
                return _assemble(self, scene_key(self.units, "C"), 0.0)
            if self.load is None:
                raise _error(self, "this scene has no [load]; pass control= and value=", "load")
            return _assemble(self, self.load.key, self.load.given)
        return _assemble(self, *_load_override(self, control, value), blame=f"load.{control}")

    def with_values(self, values, blame=None):
        """This scene with scene quantities overridden: ``values`` = {key: value} in the scene's units,
        keys from :data:`capbem.scene.sections.SCENE_QUANTITIES` (see :mod:`capbem.scene.quantities`)."""
        from capbem.scene.quantities import with_values

        return with_values(self, values, blame)

    def problem_at(self, values, control=None, value=None, blame=None):
        """The Problem with ``values`` overridden (:meth:`with_values`), at [load] or ``control = value``."""
        return self.with_values(values, blame).problem(control, value)

    def map_point(self, x, y):
        """The Scene at the map point (x, y) (scene units of the axes): the axes' quantities overridden
        through :func:`capbem.scene.quantities.with_values`, without [map]; a load axis becomes its [load]."""
        if self.map is None:
            raise _error(self, "this scene has no [map]", "map")
        from capbem.scene.quantities import with_values

        given = dict(zip((self.map.x.quantity, self.map.y.quantity), (float(x), float(y))))
        return with_values(self, given, blame="map")

    def map_problem(self, x, y, control=None, value=None, point=None):
        """The Problem at the map point (x, y), both in the scene's units of their axes.

        ``control``/``value`` (dimensionless, as in :meth:`problem`) set the load when
        neither axis is a load, e.g. while searching the pull-off of a (K, V) map.
        ``point`` is :meth:`map_point` ``(x, y)`` when the caller has built it already.
        """
        return _map_point_problem(self, self.map_point(x, y) if point is None else point, control, value)


def _map_point_problem(scene, point, control=None, value=None):
    """The Problem of ``point`` (:meth:`Scene.map_point`): a load axis wins, then ``control``, then [load]."""
    if not has_load_axis(scene) and control is not None:
        return _assemble(point, *_load_override(point, control, value), blame="map")
    if point.load is None:
        raise _error(scene, "this map has no load axis and the scene no [load]: pass control= and value=", "load")
    return _assemble(point, point.load.key, point.load.given, blame="map")


def _read(d, source):
    """The fields of a Scene from nested dicts, read section by section (the order errors are found in)."""
    if not isinstance(d, Mapping):
        raise SceneError(f"a scene must be a table of sections, got {type_name(d)}", source=source)
    top = Section(d, "", source)
    top.only(SECTIONS)
    units = top.choice("units", ("si", "paper"), "si")

    def section(name, required=False):
        if name not in top.data:
            if required:
                raise SceneError(f"[{name}] is required", key=name, source=source)
            return None
        return Section(top.data[name], name, source)

    effects = read_effects(s) if (s := section("effects")) else Effects()
    method, numerics = read_numerics(s) if (s := section("numerics")) else ("bem", Numerics())
    surface = read_surface(s, section("load"), section("sweep"), units) if (s := section("surface")) else None
    if surface is not None and "punch" in top.data:
        raise SceneError("[punch] conflicts with [surface]: the summits are the punches (surface.asperity_radius "
                         "or the summits file gives their radius)", key="punch", source=source)
    punch = read_punch(section("punch", required=True) if surface is None else surface.punch_section(source), units)
    solid = None
    if units == "si":
        solid = read_solid(section("solid", required=True))
    elif "solid" in top.data:
        raise SceneError('[solid] is SI only: in paper units pressures are already in units of p*',
                         key="solid", source=source)
    scaling, profile = _scaled(punch.profile, units, solid, source)
    liquid = read_liquid(s, units) if (s := section("liquid")) else None
    if effects.meniscus and liquid is None:
        raise SceneError("[liquid] is required when effects.meniscus = true "
                         "(set meniscus = false in [effects] for a dry contact)", key="liquid", source=source)
    load = read_load(s, units, effects.meniscus, scaling) if (s := section("load")) and not surface else None
    sweep = None
    if (s := section("sweep")) and not surface:
        sweep = read_sweep(s, units, scaling, liquid.control if liquid is not None and effects.meniscus else None)
        if load is not None and sweep.control != "quantity":  # a quantity sweep may run at a [load]
            raise SceneError("[load] and [sweep] conflict: give one equilibrium ([load]) or a curve ([sweep])",
                             key="sweep", source=source)
    spec = read_map(s, units) if (s := section("map")) else None
    return dict(units=units, punch=punch, profile=profile, scaling=scaling, solid=solid, liquid=liquid, load=load,
                sweep=sweep, effects=effects, numerics=numerics, method=method, map=spec, source=source,
                surface=surface)


def _error(scene, message, key):
    return SceneError(message, key=key, source=scene.source)


def _load_override(scene, control, value):
    """(control, value) of a load given by a caller, checked."""
    if control not in CONTROLS or isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _error(scene, f"control must be one of {', '.join(CONTROLS)} with a numeric value, "
                            f"got {control!r} = {value!r}", "load")
    return control, float(value)


def _check(scene):
    """Cross-section rules; then build the Problems at the ends of every range."""
    power = isinstance(scene.input_profile, PowerProfile)
    if scene.method == "analytic" and not (power and float(scene.input_profile.n).is_integer()):
        raise _error(scene, 'numerics.method = "analytic" needs a power-law punch with integer n; '
                            f'this punch is {scene.input_profile!r}; use method = "bem"', "numerics.method")
    if scene.map is not None:
        check_map_scope(scene)
    elif scene.load is None and scene.sweep is None and scene.surface is None:
        raise _error(scene, "the scene needs [load] (one equilibrium) or [sweep] (a curve)", "load")
    if scene.load is not None:
        _assemble(scene, scene.load.key, scene.load.given)
    if scene.sweep is not None and scene.sweep.control == "quantity":
        from capbem.scene.quantities import check_sweep

        check_sweep(scene)
    elif scene.sweep is not None:
        for value in (scene.sweep.lo, scene.sweep.hi):
            scene.problem(scene.sweep.control, value)
    if scene.surface is not None:
        check_surface_scope(scene)
    if scene.method == "analytic":
        check_series_scope(scene)


def _checked(scene, value, name, key, blame, positive=True):
    """A dimensionless input, refused when it left the floating-point range (or, if ``positive``, is <= 0)."""
    if not (math.isfinite(value) and (value > 0 or not positive)):
        raise _error(scene, f"{key} gives the dimensionless {name} = {value!r}, which must be finite"
                            + (" and positive" if positive else ""), blame or key)
    return value


def _liquid_values(scene, scaling, surface_tension, volume, blame):
    """K, cos_theta and V or P0 of the Problem, dimensionless (empty for a dry scene)."""
    if not scene.effects.meniscus:
        return {}
    liq, u = scene.liquid, scene.units
    sigma = liq.surface_tension if surface_tension is None else surface_tension
    out = {"K": _checked(scene, scaling.to_paper("K", sigma), "K", f"liquid.{scene_key(u, 'K')}", blame),
           "cos_theta": liq.cos_theta}
    if volume is not None or liq.control == "volume":
        v = liq.volume if volume is None else volume
        out["V"] = _checked(scene, scaling.to_paper("V", v), "V", f"liquid.{scene_key(u, 'V')}", blame)
    else:
        p0 = scaling.to_paper("P0", liq.laplace_pressure)
        out["P0"] = _checked(scene, p0, "P0", f"liquid.{liq.control if u == 'si' else 'P0'}", blame)
    return out


def _height_finite(profile, alpha):
    """Whether f stays finite out to 10 alpha: the solver evaluates it beyond the contact, over the meniscus."""
    r = min(10.0 * alpha, profile.r_max)
    with np.errstate(over="ignore", invalid="ignore"):
        return math.isfinite(float(profile(r)))


def _assemble(scene, key, given, n=None, surface_tension=None, volume=None, blame=None):
    """The Problem for scene-unit inputs; ``blame`` overrides the key named in errors."""
    scaling, profile = scene.scaling, scene.profile
    if n is not None:
        scaling, profile = _scaled(PowerProfile(n, scene.input_profile.A), scene.units, scene.solid, scene.source)
    section = "sweep" if scene.sweep is not None and scene.load is None and blame is None else "load"
    control = paper_name(key)
    # a key that is its own paper name (alpha, Q, gamma) is already dimensionless
    dimensionless = given if control == key else scaling.to_paper(key, given)
    value = _checked(scene, dimensionless, control, f"{section}.{key}", blame, control == "alpha")
    if control == "alpha" and not _height_finite(profile, value):
        raise _error(scene, f"{section}.{key} = {given!r} gives the dimensionless contact radius alpha = {value!r}, "
                            "where the punch height f(10 alpha) is out of floating-point range; "
                            "the contact radius must be much smaller", blame or f"{section}.{key}")
    if control == "gamma" and not (0 < value < 1 and scene.effects.meniscus):
        raise _error(scene, f"gamma = {value!r} needs the meniscus and 0 < gamma < 1", blame or f"{section}.gamma")
    liquid = _liquid_values(scene, scaling, surface_tension, volume, blame)
    spring = scene.sweep if scene.sweep is not None and scene.sweep.control == "C" else scene.load
    stiffness = spring.stiffness if control == "C" and spring is not None else None
    try:
        return Problem(profile, control, value, effects=scene.effects, numerics=scene.numerics,
                       stiffness=stiffness, **liquid)
    except ValueError as exc:
        raise _error(scene, str(exc), blame or f"{section}.{key}") from None


def load_scene(path):
    """Read and validate a scene file (TOML).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        If the file cannot be read, is not TOML, or is not a valid scene.
    """
    if not isinstance(path, (str, os.PathLike)) or isinstance(os.fspath(path), bytes):
        hint = "; a dict of sections is read by Scene.from_dict(d)" if isinstance(path, Mapping) else ""
        raise TypeError(f"a scene is a Scene or the path of a TOML file (str or os.PathLike), got "
                        f"{type(path).__name__} {path!r:.60}{hint}")
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
        data = tomllib.loads(text)
    except OSError as exc:
        raise SceneError(f"cannot read the scene file: {exc.strerror or exc}", source=str(path)) from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise SceneError(f"not a valid TOML file: {exc}", source=str(path)) from None
    return Scene.from_dict(data, source=str(path))


def builtin_scene(name="demo"):
    """A scene shipped with capbem (``capbem/scene/data/<name>.toml``); "demo" is the paper's Fig. 2, n = 1."""
    from importlib import resources

    data = resources.files("capbem.scene").joinpath("data")
    available = sorted(p.name[:-5] for p in data.iterdir() if p.name.endswith(".toml"))
    if name not in available:
        raise SceneError(f"no built-in scene {name!r}; available: {', '.join(available)}")
    text = data.joinpath(f"{name}.toml").read_text(encoding="utf-8")
    return Scene.from_dict(tomllib.loads(text), source=f"capbem/scene/data/{name}.toml")
