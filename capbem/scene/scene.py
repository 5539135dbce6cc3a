"""Scenes: one TOML file describing one physical situation, parsed once.

All validation happens here: a scene that parses builds valid
:class:`capbem.problem.Problem` objects, and everything past this module works
with frozen dataclasses, never with dicts. The keys are those of issue 5
(``units``, ``[punch]``, ``[solid]``, ``[liquid]``, ``[load]`` or ``[sweep]``,
``[effects]``, ``[numerics]``) plus the ``[map]`` table of issue 9.

Unit conventions
----------------
``units = "si"`` (default): metres, pascals, newtons, N/m, m**3, degrees,
kelvin. The scene is made dimensionless with
:meth:`capbem.units.Scaling.si`. ``units = "paper"``: the dimensionless
variables of section 2 of the paper, p* = L = 1. There ``[solid]``, the
Kelvin keys and the power-law ``A``/``radius`` are not allowed (A = 1 by
definition of L); the other profiles read their lengths as dimensionless.

A regime map (issue 9) is ``[map]`` with ``record = [...]`` (names from
:data:`RECORD_QUANTITIES`) and two axis tables ``[map.x]`` and ``[map.y]``,
each with ``quantity`` (K, V, Q, alpha, n; in SI surface_tension, volume,
force, contact_radius, n), ``range = [lo, hi]``, ``count`` and ``spacing``
("linear" or "log"). An axis overrides the scene's value of its quantity.
"""

from collections.abc import Mapping
from dataclasses import dataclass, field
import json
import math
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from capbem.scene.sections import (
    _DRY_RECORDS,
    _LOADLESS_RECORDS,
    _NAMES,
    RECORD_QUANTITIES,
    Liquid,
    Load,
    MapAxis,
    MapSpec,
    Solid,
    Sweep,
    _key,
    _read_effects,
    _read_liquid,
    _read_load,
    _read_map,
    _read_numerics,
    _read_solid,
    _read_sweep,
)
from capbem.scene.validate import Section, read_punch, type_name
from capbem.errors import SceneError
from capbem.model.problem import CONTROLS, Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.model.units import Scaling

__all__ = [
    "Scene",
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
SECTIONS = ("units", "punch", "solid", "liquid", "load", "sweep", "effects", "numerics", "map")


def _convert(scaling, key, given):
    """A load control in scene units -> its dimensionless value."""
    if key == "force":
        return scaling.force_to_paper(given)
    if key == "contact_radius":
        return scaling.length_to_paper(given)
    return given


def _scaled(profile, units, solid, source):
    """(Scaling, dimensionless profile) of a profile in the scene's units."""
    if units == "paper":
        return Scaling.paper(), profile
    try:
        length = float(profile.length_scale())
        scaling = Scaling(length, math.pi * solid.reduced_modulus)
        return scaling, profile.scaled(length)
    except (ArithmeticError, ValueError) as exc:
        raise SceneError(f"the punch and solid give no usable length or pressure scale ({exc}); "
                         "check the magnitudes in [punch] and [solid]", key="punch", source=source) from None


@dataclass(frozen=True)
class Scene:
    """One validated scene.

    Attributes
    ----------
    units : {"si", "paper"}
    input_profile : profile in the scene's units (SI: metres).
    profile : the dimensionless profile, ``input_profile.scaled(scaling.length)``.
    scaling : :class:`capbem.units.Scaling` (identity for paper units).
    solid : Solid or None (paper units).
    liquid : Liquid or None (dry scenes may omit it).
    load : Load or None; sweep : Sweep or None (exactly one, unless a map).
    effects, numerics : :class:`capbem.problem.Effects`, :class:`capbem.problem.Numerics`.
    method : {"bem", "analytic"}
    map : MapSpec or None
    source : the scene file, if any.
    """

    units: str
    input_profile: object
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
    _echo: str = field(default="{}", repr=False, compare=False)

    @property
    def profile_si(self):
        """The punch in metres, or None for a paper-units scene."""
        return self.input_profile if self.units == "si" else None

    def to_dict(self):
        """The normalised scene (defaults filled in) as a plain JSON-serialisable dict."""
        return json.loads(self._echo)

    @classmethod
    def from_dict(cls, d, source=None):
        """Validate a scene given as nested dicts (the structure of the TOML file).

        Raises
        ------
        SceneError
            On any invalid, missing, conflicting or unknown key.
        """
        source = None if source is None else str(source)
        top = Section(d, "", source) if isinstance(d, Mapping) else None
        if top is None:
            raise SceneError(f"a scene must be a table of sections, got {type_name(d)}", source=source)
        top.only(SECTIONS)
        units = top.choice("units", ("si", "paper"), "si")
        echo = {"units": units}

        def section(name, required=False):
            if name not in top.data:
                if required:
                    raise SceneError(f"[{name}] is required", key=name, source=source)
                return None
            return Section(top.data[name], name, source)

        def keep(sec, value):
            echo[sec.name] = sec.out
            return value

        effects = keep(s, _read_effects(s)) if (s := section("effects")) else Effects()
        echo["effects"] = {"meniscus": effects.meniscus, "outer_deformation": effects.outer_deformation,
                           "azimuthal_curvature": effects.azimuthal_curvature}
        method, numerics = keep(s, _read_numerics(s)) if (s := section("numerics")) else ("bem", Numerics())
        echo["numerics"] = {"method": method, "tol": numerics.tol, **echo.get("numerics", {})}
        s = section("punch", required=True)
        profile_in = keep(s, read_punch(s, units))
        solid = None
        if units == "si":
            s = section("solid", required=True)
            solid = keep(s, _read_solid(s))
        elif "solid" in top.data:
            raise SceneError('[solid] is SI only: in paper units pressures are already in units of p*',
                             key="solid", source=source)
        scaling, profile = _scaled(profile_in, units, solid, source)
        liquid = keep(s, _read_liquid(s, units)) if (s := section("liquid")) else None
        if effects.meniscus and liquid is None:
            raise SceneError("[liquid] is required when effects.meniscus = true "
                             "(set meniscus = false in [effects] for a dry contact)", key="liquid", source=source)
        load = sweep = spec = None
        if s := section("load"):
            key, given = keep(s, _read_load(s, units, effects.meniscus))
            load = Load(_NAMES[units].get(key, key), _convert(scaling, key, given), key, given)
        if s := section("sweep"):
            if load is not None:
                raise SceneError("[load] and [sweep] conflict: give one equilibrium ([load]) or a curve ([sweep])",
                                 key="sweep", source=source)
            key, lo, hi, points = keep(s, _read_sweep(s, units))
            sweep = Sweep(_NAMES[units][key], _convert(scaling, key, lo), _convert(scaling, key, hi), points, key)
        if s := section("map"):
            spec = keep(s, _read_map(s, units))
        scene = cls(units, profile_in, profile, scaling, solid, liquid, load, sweep, effects, numerics, method,
                    spec, source, json.dumps({k: echo[k] for k in SECTIONS if k in echo}))
        scene._check()
        return scene

    def _error(self, message, key):
        return SceneError(message, key=key, source=self.source)

    def _check(self):
        """Cross-section rules; then build the Problems at the ends of every range."""
        power = isinstance(self.input_profile, PowerProfile)
        if self.method == "analytic" and not (power and float(self.input_profile.n).is_integer()):
            raise self._error('numerics.method = "analytic" needs a power-law punch with integer n; '
                              f'this punch is {self.input_profile!r}; use method = "bem"', "numerics.method")
        if self.map is not None:
            self._check_map(power)
        elif self.load is None and self.sweep is None:
            raise self._error("the scene needs [load] (one equilibrium) or [sweep] (a curve)", "load")
        if self.load is not None:
            self._assemble(self.load.key, self.load.given)
        if self.sweep is not None:
            for value in (self.sweep.lo, self.sweep.hi):
                self.problem(self.sweep.control, value)

    def _check_map(self, power):
        spec, u = self.map, self.units
        if self.sweep is not None:
            raise self._error("[sweep] and [map] conflict: a map point is one solve; give [load] or a load axis",
                              "sweep")
        quantities = (spec.x.quantity, spec.y.quantity)
        for name, axis in zip("xy", (spec.x, spec.y)):
            key = f"map.{name}.quantity"
            if axis.quantity == "n":
                if not power or "radius" in self.to_dict()["punch"]:
                    raise self._error("an n axis needs profile = \"power\" given with n (and A in SI)", key)
                if self.method == "analytic" and not all(float(v).is_integer() for v in axis.values()):
                    raise self._error('numerics.method = "analytic" needs integer n at every point of the n axis',
                                      key)
            if axis.quantity in (_key(u, "K"), _key(u, "V")) and not self.effects.meniscus:
                raise self._error(f"a {axis.quantity} axis needs the meniscus (effects.meniscus = true)", key)
        if not self.effects.meniscus and any(r not in _DRY_RECORDS for r in spec.record):
            raise self._error(f"a dry map can record only {', '.join(_DRY_RECORDS)}", "map.record")
        has_load_axis = any(q in (_key(u, "Q"), _key(u, "alpha")) for q in quantities)
        needs_load = any(r not in _LOADLESS_RECORDS for r in spec.record)
        if self.load is None and not has_load_axis and needs_load:
            raise self._error("this map needs a load: give [load] or make one axis "
                              f"{_key(u, 'Q')} or {_key(u, 'alpha')}", "load")
        if self.load is not None or has_load_axis:
            for x in (spec.x.lo, spec.x.hi):
                for y in (spec.y.lo, spec.y.hi):
                    self.map_problem(x, y)

    def _assemble(self, key, given, n=None, surface_tension=None, volume=None, blame=None):
        """The Problem for scene-unit inputs; ``blame`` overrides the key named in errors."""
        profile_in, scaling, profile = self.input_profile, self.scaling, self.profile
        if n is not None:
            profile_in = PowerProfile(n, profile_in.A)
            scaling, profile = _scaled(profile_in, self.units, self.solid, self.source)
        section = "sweep" if self.sweep is not None and blame is None else "load"

        def checked(value, name, key, positive=True):
            if not (math.isfinite(value) and (value > 0 or not positive)):
                raise self._error(f"{key} gives the dimensionless {name} = {value!r}, which must be finite"
                                  + (" and positive" if positive else ""), blame or key)
            return value

        control = _NAMES["paper"].get(key, _NAMES[self.units].get(key, key))
        value = checked(_convert(scaling, key, given), control, f"{section}.{key}", control == "alpha")
        if control == "gamma" and not (0 < value < 1 and self.effects.meniscus):
            raise self._error(f"gamma = {value!r} needs the meniscus and 0 < gamma < 1", blame or f"{section}.gamma")
        liquid = {}
        if self.effects.meniscus:
            liq, u = self.liquid, self.units
            sigma = liq.surface_tension if surface_tension is None else surface_tension
            liquid["K"] = checked(scaling.surface_tension_to_paper(sigma), "K", f"liquid.{_key(u, 'K')}")
            liquid["cos_theta"] = liq.cos_theta
            if volume is not None or liq.control == "volume":
                v = liq.volume if volume is None else volume
                liquid["V"] = checked(scaling.volume_to_paper(v), "V", f"liquid.{_key(u, 'V')}")
            else:
                p0 = scaling.pressure_to_paper(liq.laplace_pressure)
                liquid["P0"] = checked(p0, "P0", f"liquid.{liq.control if u == 'si' else 'P0'}")
        try:
            return Problem(profile, control, value, effects=self.effects, numerics=self.numerics, **liquid)
        except ValueError as exc:
            raise self._error(str(exc), blame or f"{section}.{key}") from None

    def problem(self, control=None, value=None):
        """The dimensionless Problem of a [load] scene, or at ``control = value`` (dimensionless).

        Parameters
        ----------
        control : {"alpha", "gamma", "Q"}, optional
            Override the scene's load control (required for a [sweep] scene).
        value : float, optional
            Its dimensionless value.
        """
        if control is None and value is None:
            if self.load is None:
                raise self._error("this scene has no [load]; pass control= and value=", "load")
            return self._assemble(self.load.key, self.load.given)
        if control not in CONTROLS or isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self._error(f"control must be one of {', '.join(CONTROLS)} with a numeric value, "
                              f"got {control!r} = {value!r}", "load")
        return self._assemble(control, float(value), blame=f"load.{control}")

    def map_problem(self, x, y, control=None, value=None):
        """The Problem at the map point (x, y), both in the scene's units of their axes.

        ``control``/``value`` (dimensionless, as in :meth:`problem`) set the load when
        neither axis is a load, e.g. while searching the pull-off of a (K, V) map.
        """
        if self.map is None:
            raise self._error("this scene has no [map]", "map")
        given = dict(zip((self.map.x.quantity, self.map.y.quantity), (float(x), float(y))))
        u = self.units
        load = next(((k, given[k]) for k in (_key(u, "Q"), _key(u, "alpha")) if k in given), None)
        if load is None and control is not None:
            if control not in CONTROLS or isinstance(value, bool) or not isinstance(value, (int, float)):
                raise self._error(f"control must be one of {', '.join(CONTROLS)} with a numeric value, "
                                  f"got {control!r} = {value!r}", "load")
            load = (control, float(value))
        if load is None:
            if self.load is None:
                raise self._error("this map has no load axis and the scene no [load]: pass control= and value=",
                                  "load")
            load = (self.load.key, self.load.given)
        return self._assemble(*load, n=given.get("n"), surface_tension=given.get(_key(u, "K")),
                              volume=given.get(_key(u, "V")), blame="map")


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
