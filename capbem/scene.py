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

from ._validate import Section, read_punch, show, type_name
from .errors import SceneError
from .problem import CONTROLS, Effects, Numerics, Problem
from .profiles import PowerProfile
from .units import Scaling, kelvin_pressure, reduced_modulus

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

#: The quantities a ``[map]`` may record, with their meaning.
RECORD_QUANTITIES = {
    "alpha": "contact radius of the exact solution (scene units)",
    "beta": "outer meniscus radius of the exact solution (scene units)",
    "gamma": "a/b of the exact solution",
    "q": "load of the exact solution (scene units)",
    "p0": "Laplace pressure of the exact solution (scene units)",
    "fa": "capillary adhesion force F_a of the exact solution (scene units)",
    "fa_rel_diff": "|F_a(simplified) - F_a(exact)| / |F_a(exact)|",
    "p0_rel_diff": "|P0(simplified) - P0(exact)| / |P0(exact)|",
    "alpha_rel_diff": "|alpha(simplified) - alpha(exact)| / alpha(exact)",
    "beta_rel_diff": "|beta(simplified) - beta(exact)| / beta(exact)",
    "fa_over_rigid": "F_a(exact) / (2 pi K (1 + gamma**2)), the rigid n = 1 value",
    "pulloff": "pull-off force, the most tensile load with an equilibrium (scene units)",
    "pulloff_over_2pik": "|pull-off force| / (2 pi K), dimensionless in either unit system",
    "iterations": "Newton iterations of the exact solve",
}
_DRY_RECORDS = ("alpha", "q", "iterations")
_LOADLESS_RECORDS = ("pulloff", "pulloff_over_2pik")

# Scene-unit key -> dimensionless name, per unit system.
_NAMES = {
    "si": {"surface_tension": "K", "volume": "V", "laplace_pressure": "P0", "force": "Q", "contact_radius": "alpha"},
    "paper": {"K": "K", "V": "V", "P0": "P0", "Q": "Q", "alpha": "alpha"},
}
_KELVIN = ("relative_humidity", "temperature", "molar_volume")
# Cap on sweep points and map axis counts: far beyond any useful curve, far below a memory blow-up.
_MAX_POINTS = 100_000


def _key(units, dimensionless):
    """The scene-unit key of a dimensionless quantity ("Q" -> "force" in SI)."""
    return next((k for k, v in _NAMES[units].items() if v == dimensionless), dimensionless)


def _misplaced(units, keys):
    """Hints for keys that belong to the other unit system."""
    other = "paper" if units == "si" else "si"
    hints = {}
    for k in keys:
        if k in _KELVIN and units == "paper":
            hints[k] = 'the Kelvin control is SI only; with units = "paper" give P0'
        elif k in _NAMES[other]:
            mine = _key(units, _NAMES[other][k])
            hints[k] = f'{k} belongs to units = "{other}"; with units = "{units}" give {mine}'
    return hints


@dataclass(frozen=True)
class Solid:
    """The elastic half-space (SI only).

    reduced_modulus : E* = E / (1 - nu**2), Pa.
    E, nu : Young's modulus (Pa) and Poisson's ratio, when given.
    """

    reduced_modulus: float
    E: float | None = None
    nu: float | None = None


@dataclass(frozen=True)
class Liquid:
    """The meniscus, in the scene's units.

    surface_tension : sigma, N/m (paper: K).
    contact_angle : theta, degrees, in [0, 90).
    control : "volume", "relative_humidity" or "laplace_pressure", the key that fixes it.
    volume : m**3 (paper: V), for the volume control.
    laplace_pressure : p0, Pa (paper: P0); for the Kelvin control the value it fixes.
    relative_humidity, temperature, molar_volume : the Kelvin inputs (-, K, m**3/mol).
    """

    surface_tension: float
    contact_angle: float
    control: str
    volume: float | None = None
    laplace_pressure: float | None = None
    relative_humidity: float | None = None
    temperature: float | None = None
    molar_volume: float | None = None

    @property
    def cos_theta(self):
        return math.cos(math.radians(self.contact_angle))


@dataclass(frozen=True)
class Load:
    """The [load] control: ``control`` in CONTROLS with its dimensionless ``value``;
    ``key`` and ``given`` are the input key and value, in the scene's units."""

    control: str
    value: float
    key: str
    given: float


@dataclass(frozen=True)
class Sweep:
    """A [sweep]: ``points`` dimensionless values of ``control`` ("alpha" or "Q") from lo to hi."""

    control: str
    lo: float
    hi: float
    points: int
    key: str

    def values(self):
        import numpy as np

        return tuple(float(v) for v in np.linspace(self.lo, self.hi, self.points))


@dataclass(frozen=True)
class MapAxis:
    """One axis of a [map]: ``quantity`` (a scene-unit key) over [lo, hi], ``count`` points."""

    quantity: str
    lo: float
    hi: float
    count: int
    spacing: str = "linear"

    def values(self):
        """The axis points, in the scene's units."""
        import numpy as np

        if self.count == 1:
            return (self.lo,)
        space = np.geomspace if self.spacing == "log" else np.linspace
        return tuple(float(v) for v in space(self.lo, self.hi, self.count))


@dataclass(frozen=True)
class MapSpec:
    """A regime map: axes ``x`` and ``y`` and the ``record`` names (see RECORD_QUANTITIES)."""

    x: MapAxis
    y: MapAxis
    record: tuple


def _read_solid(sec):
    sec.only(("E", "nu", "reduced_modulus"))
    if sec.one_of(("E", "reduced_modulus"), "elastic modulus") == "reduced_modulus":
        if sec.has("nu"):
            raise sec.error("nu", "solid.nu conflicts with solid.reduced_modulus: give E and nu, or reduced_modulus")
        return Solid(sec.positive("reduced_modulus", what="a positive modulus E/(1-nu**2), Pa"))
    E = sec.positive("E", what="a positive Young's modulus, Pa")
    nu = sec.number("nu", lo=-1.0, hi=0.5, hi_open=False, what="a Poisson's ratio in (-1, 0.5]")
    modulus = reduced_modulus(E, nu)
    if not math.isfinite(modulus):
        raise sec.error("E", f"solid.E = {show(E)} with nu = {show(nu)} gives a modulus out of floating-point range")
    return Solid(modulus, E, nu)


def _read_liquid(sec, units):
    si = units == "si"
    names = ("surface_tension", "volume", "laplace_pressure") + _KELVIN if si else ("K", "V", "P0")
    sec.only(names + ("contact_angle",), _misplaced(units, ("K", "V", "P0", "surface_tension", "volume",
                                                            "laplace_pressure") + _KELVIN))
    sigma = sec.positive(names[0], what="a positive surface tension" + (", N/m" if si else " K = sigma/(p* L)"))
    angle = sec.number("contact_angle", 0.0, lo=0.0, hi=90.0, lo_open=False, what="an angle in degrees in [0, 90)")
    controls = (names[1], "relative_humidity", names[2]) if si else names[1:]
    control = sec.one_of(controls, "meniscus control")
    if control != "relative_humidity":
        for k in _KELVIN[1:]:
            if sec.has(k):
                raise sec.error(k, f"liquid.{k} applies only with liquid.relative_humidity (the Kelvin control)")
    if control == names[1]:
        volume = sec.positive(control, what="a positive volume" + (", m**3" if si else " V = v/L**3"))
        return Liquid(sigma, angle, "volume", volume=volume)
    if control == names[2]:
        p0 = sec.positive(control, what="a positive Laplace pressure" + (", Pa" if si else " P0 = p0/p*"))
        return Liquid(sigma, angle, "laplace_pressure", laplace_pressure=p0)
    rh = sec.number("relative_humidity", lo=0.0, hi=1.0, what="a relative humidity in (0, 1)")
    temperature = sec.positive("temperature", what="a positive absolute temperature, K")
    molar_volume = sec.positive("molar_volume", what="a positive molar volume, m**3/mol")
    try:
        p0 = kelvin_pressure(rh, temperature, molar_volume)
    except (ArithmeticError, ValueError):
        p0 = math.inf
    if not (math.isfinite(p0) and p0 > 0):
        raise sec.error("relative_humidity", f"Kelvin's equation gives p0 = {p0!r} Pa, out of range")
    return Liquid(sigma, angle, "relative_humidity", laplace_pressure=p0, relative_humidity=rh,
                  temperature=temperature, molar_volume=molar_volume)


def _read_load(sec, units, meniscus):
    keys = (_key(units, "Q"), _key(units, "alpha"), "gamma")
    sec.only(keys, _misplaced(units, ("Q", "alpha", "force", "contact_radius")))
    k = sec.one_of(keys, "load control")
    if k == "gamma":
        if not meniscus:
            raise sec.error(k, "load.gamma = a/b needs the meniscus; with effects.meniscus = false give "
                               f"{keys[0]} or {keys[1]}")
        return k, sec.number(k, lo=0.0, hi=1.0, what="a/b in (0, 1)")
    if k == keys[1]:
        return k, sec.positive(k, what="a positive contact radius")
    return k, sec.number(k, what="a finite load (negative is tensile)")


def _read_sweep(sec, units):
    keys = (_key(units, "alpha"), _key(units, "Q"))
    sec.only(keys + ("points",), _misplaced(units, ("Q", "alpha", "force", "contact_radius")))
    k = sec.one_of(keys, "swept control")
    lo, hi = sec.pair(k)
    if not lo < hi:
        raise sec.error(k, f"sweep.{k} = [{lo!r}, {hi!r}] is invalid: it needs lo < hi")
    if k == keys[0] and not lo > 0:
        raise sec.error(k, f"sweep.{k} = [{lo!r}, {hi!r}] is invalid: contact radii must be positive")
    return k, lo, hi, sec.integer("points", lo=2, hi=_MAX_POINTS)


def _read_effects(sec):
    sec.only(("meniscus", "outer_deformation", "azimuthal_curvature"))
    return Effects(sec.boolean("meniscus", True), sec.boolean("outer_deformation", True),
                   sec.boolean("azimuthal_curvature", False))


def _read_numerics(sec):
    sec.only(("method", "tol", "rings", "degree"))
    method = sec.choice("method", ("bem", "analytic"), "bem")
    numerics = Numerics(tol=sec.number("tol", 1e-8, lo=0.0, hi=1.0, what="a relative tolerance in (0, 1)"),
                        rings=sec.integer("rings", None, lo=1, hi=_MAX_POINTS), degree=sec.integer("degree", None, lo=0, hi=40))
    return method, numerics


def _read_axis(sec, units):
    quantities = tuple(_key(units, q) for q in ("K", "V", "Q", "alpha")) + ("n",)
    sec.only(("quantity", "range", "count", "spacing"))
    misplaced = _misplaced(units, ("K", "V", "Q", "alpha", "surface_tension", "volume", "force", "contact_radius"))
    if sec.data.get("quantity") in misplaced:
        raise sec.error("quantity", f"{sec.key('quantity')} = {show(sec.data['quantity'])}: "
                                    f"{misplaced[sec.data['quantity']]}")
    quantity = sec.choice("quantity", quantities)
    lo, hi = sec.pair("range")
    count = sec.integer("count", lo=1, hi=_MAX_POINTS)
    spacing = sec.choice("spacing", ("linear", "log"), "linear")
    rng = f"{sec.key('range')} = [{lo!r}, {hi!r}]"
    if lo == hi and count > 1:
        raise sec.error("range", f"{rng} is a single point: give lo < hi, or count = 1")
    if spacing == "log" and not lo * hi > 0:
        raise sec.error("range", f"{rng} includes or crosses 0, so spacing = \"log\" is impossible; "
                                 "use spacing = \"linear\" or a range of one sign")
    floor = 0.5 if quantity == "n" else (None if quantity == _key(units, "Q") else 0.0)
    if floor is not None and not lo > floor:
        raise sec.error("range", f"{rng} is invalid: {quantity} must stay > {floor:g}")
    return MapAxis(quantity, lo, hi, count, spacing)


def _read_map(sec, units):
    sec.only(("x", "y", "record"))
    axes = []
    for name in ("x", "y"):
        if not sec.has(name):
            raise sec.error(name, f"map.{name} is required: a table with quantity, range, count and spacing")
        axis_sec = Section(sec.data[name], f"map.{name}", sec.source)
        axes.append(_read_axis(axis_sec, units))
        sec.out[name] = axis_sec.out
    x, y = axes
    loads = (_key(units, "Q"), _key(units, "alpha"))
    if x.quantity == y.quantity or (x.quantity in loads and y.quantity in loads):
        raise sec.error("y", f"map.x.quantity = {show(x.quantity)} and map.y.quantity = {show(y.quantity)} "
                             "conflict: the axes must be two different controls, at most one of them a load")
    record = sec.data.get("record")
    valid = ", ".join(RECORD_QUANTITIES)
    if not isinstance(record, (list, tuple)) or not record:
        raise sec.error("record", f"map.record must be a non-empty array of names, got {show(record)}; "
                                  f"valid names are: {valid}")
    for name in record:
        if not isinstance(name, str) or name not in RECORD_QUANTITIES:
            raise sec.error("record", f"map.record holds {show(name)}, not a known quantity; valid names are: {valid}")
    if len(set(record)) != len(record):
        raise sec.error("record", f"map.record = {show(record)} names a quantity twice")
    sec.out["record"] = list(record)
    return MapSpec(x, y, tuple(record))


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
    """A scene shipped with capbem (``capbem/data/<name>.toml``); "demo" is the paper's Fig. 2, n = 1."""
    from importlib import resources

    data = resources.files("capbem").joinpath("data")
    available = sorted(p.name[:-5] for p in data.iterdir() if p.name.endswith(".toml"))
    if name not in available:
        raise SceneError(f"no built-in scene {name!r}; available: {', '.join(available)}")
    text = data.joinpath(f"{name}.toml").read_text(encoding="utf-8")
    return Scene.from_dict(tomllib.loads(text), source=f"capbem/data/{name}.toml")
