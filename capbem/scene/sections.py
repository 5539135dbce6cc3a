"""Scene sections: the part dataclasses and the readers of each table.

:mod:`capbem.scene.scene` assembles these into a :class:`~capbem.scene.scene.Scene`.
Each ``read_*`` takes a :class:`capbem.scene.validate.Section` and returns
frozen values in the scene's units, and each part's ``to_dict`` gives back its
table as the scene's echo prints it; cross-section rules (a load needs a
liquid, a map its axes' physics) stay in :mod:`capbem.scene.scene`.
"""

from dataclasses import dataclass
import math

from capbem.scene.punch import N_MAX
from capbem.scene.validate import Section, show
from capbem.model.problem import Effects, Numerics
from capbem.model.units import kelvin_pressure, paper_name, reduced_modulus, scene_key

__all__ = [
    "SceneQuantity", "SCENE_QUANTITIES", "scene_quantity", "Solid", "Liquid", "Load", "Sweep", "MapAxis", "MapSpec", "Record", "RECORD_QUANTITIES", "record_solves", "DRY_RECORDS",
    "LOADLESS_RECORDS", "read_solid", "read_liquid", "read_load", "read_sweep", "read_effects", "read_numerics",
    "read_map", "read_quantity_axis", "SWEEP_REFERENCES", "effects_dict", "numerics_dict",
]

@dataclass(frozen=True)
class Record:
    """A quantity a ``[map]`` may record: what it is and which solves of a point it needs.

    ``solves`` names them: "exact" (the stable BEM equilibrium with the outer deformation),
    "simplified" (the same without it, the paper's simplified approach) and "pulloff" (the
    traced load curve of the exact problem and its minimum). A point runs only the solves
    its records need. ``str()`` is the description.
    """

    description: str
    solves: tuple

    def __str__(self):
        return self.description


_EXACT, _BOTH, _PULL = ("exact",), ("exact", "simplified"), ("pulloff",)
#: The quantities a ``[map]`` may record, with their meaning and the solves each needs.
RECORD_QUANTITIES = {
    "alpha": Record("contact radius of the exact solution (scene units)", _EXACT),
    "beta": Record("outer meniscus radius of the exact solution (scene units)", _EXACT),
    "gamma": Record("a/b of the exact solution", _EXACT),
    "q": Record("load of the exact solution (scene units)", _EXACT),
    "p0": Record("Laplace pressure of the exact solution (scene units)", _EXACT),
    "fa": Record("capillary adhesion force F_a of the exact solution (scene units)", _EXACT),
    "fa_rel_diff": Record("|F_a(simplified) - F_a(exact)| / |F_a(exact)|", _BOTH),
    "p0_rel_diff": Record("|P0(simplified) - P0(exact)| / |P0(exact)|", _BOTH),
    "alpha_rel_diff": Record("|alpha(simplified) - alpha(exact)| / alpha(exact)", _BOTH),
    "beta_rel_diff": Record("|beta(simplified) - beta(exact)| / beta(exact)", _BOTH),
    "fa_over_rigid": Record("F_a(exact) / (2 pi K (1 + gamma**2)), the rigid n = 1 value", _EXACT),
    "pulloff": Record("pull-off force, the most tensile load with an equilibrium (scene units)", _PULL),
    "pulloff_over_2pik": Record("|pull-off force| / (2 pi K), dimensionless in either unit system", _PULL),
    "iterations": Record("Newton iterations of the exact solve", _EXACT),
}


def record_solves(record):
    """The solves (a subset of "exact", "simplified", "pulloff") the map records ``record`` need."""
    return {solve for name in record for solve in RECORD_QUANTITIES[name].solves}


#: What a dry map may record, and what a map may record without a load (those needing no load solve).
DRY_RECORDS = ("alpha", "q", "iterations")
LOADLESS_RECORDS = tuple(k for k, r in RECORD_QUANTITIES.items() if r.solves == _PULL)
_KELVIN = ("relative_humidity", "temperature", "molar_volume")
# Cap on sweep points and map axis counts: far beyond any useful curve, far below a memory blow-up.
_MAX_POINTS = 100_000


@dataclass(frozen=True)
class SceneQuantity:
    """One scene quantity a sweep or a map axis may run over (:data:`SCENE_QUANTITIES`).

    name : its SI scene key (the canonical name); paper : its key with units = "paper",
        or None when it is SI only.
    kind : its :data:`capbem.model.units.KINDS` kind for ``Scaling.to_paper`` of a scene
        value, or None when it is not a scaled quantity (angle, humidity, temperature,
        moduli, punch shape: they change the Problem through the scene, not through Scaling).
    unit : its SI unit ("" for a pure number).
    lo, hi : the domain; None is unbounded. ``lo_open``/``hi_open``: whether that end is excluded.
    field : "table.key", the scene key it overrides (SI spelling).
    control : the liquid control it needs ("volume", "relative_humidity", "laplace_pressure"),
        "meniscus" for any liquid, "load" for a load control, or None (solid and punch).
    """

    name: str
    paper: str | None
    kind: str | None
    unit: str
    lo: float | None
    hi: float | None
    lo_open: bool
    hi_open: bool
    field: str
    control: str | None

    def key(self, units):
        """Its scene key in ``units``, or None when it does not exist there."""
        return self.name if units == "si" else self.paper

    def contains(self, value):
        """Whether ``value`` lies in the domain."""
        if not math.isfinite(value):
            return False
        if self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)):
            return False
        return self.hi is None or not (value > self.hi or (self.hi_open and value == self.hi))

    def domain(self):
        """The domain as text, e.g. "(0, 1)" or "> 0"."""
        if self.lo is None and self.hi is None:
            return "any finite value"
        if self.hi is None:
            return f"{'>' if self.lo_open else '>='} {self.lo:g}"
        return f"{'(' if self.lo_open else '['}{self.lo:g}, {self.hi:g}{')' if self.hi_open else ']'}"


def _q(name, paper, kind, unit, domain, field, control):
    lo, hi, lo_open, hi_open = domain
    return SceneQuantity(name, paper, kind, unit, lo, hi, lo_open, hi_open, field, control)


_POSITIVE = (0.0, None, True, False)
#: Every quantity a [sweep] or a map axis may override, by SI name; ``scene_quantity`` also takes
#: the paper names (K, V, P0, Q, alpha, n). Overriding builds the scene again
#: (capbem.scene.quantities.with_values), so each reader's own checks apply too.
SCENE_QUANTITIES = {q.name: q for q in (
    _q("relative_humidity", None, None, "", (0.0, 1.0, True, True), "liquid.relative_humidity",
       "relative_humidity"),
    _q("temperature", None, None, "K", _POSITIVE, "liquid.temperature", "relative_humidity"),
    _q("laplace_pressure", "P0", "pressure", "Pa", _POSITIVE, "liquid.laplace_pressure", "laplace_pressure"),
    _q("volume", "V", "volume", "m**3", _POSITIVE, "liquid.volume", "volume"),
    _q("surface_tension", "K", "surface_tension", "N/m", _POSITIVE, "liquid.surface_tension", "meniscus"),
    _q("contact_angle", "contact_angle", None, "degrees", (0.0, 90.0, False, True), "liquid.contact_angle",
       "meniscus"),
    _q("E", None, None, "Pa", _POSITIVE, "solid.E", None),
    _q("reduced_modulus", None, None, "Pa", _POSITIVE, "solid.reduced_modulus", None),
    _q("radius", None, None, "m", _POSITIVE, "punch.radius", None),
    _q("A", None, None, "m**(1-2n)", _POSITIVE, "punch.A", None),
    _q("n", "n", None, "", (0.5, N_MAX, True, False), "punch.n", None),
    _q("force", "Q", "force", "N", (None, None, False, False), "load.force", "load"),
    _q("contact_radius", "alpha", "length", "m", _POSITIVE, "load.contact_radius", "load"),
)}
_QUANTITY_NAMES = {**{q.paper: q for q in SCENE_QUANTITIES.values() if q.paper}, **SCENE_QUANTITIES}


def scene_quantity(name):
    """The SceneQuantity called ``name`` (SI or paper key, e.g. "V" or "volume"); KeyError if none."""
    try:
        return _QUANTITY_NAMES[name]
    except (KeyError, TypeError):
        raise KeyError(f"{name!r} is no scene quantity; known: {', '.join(SCENE_QUANTITIES)}") from None


def _misplaced(units, keys):
    """Hints for keys that belong to the other unit system."""
    other = "paper" if units == "si" else "si"
    hints = {}
    for k in keys:
        mine = scene_key(units, paper_name(k))
        if k in _KELVIN and units == "paper":
            hints[k] = 'the Kelvin control is SI only; with units = "paper" give P0'
        elif mine != k and scene_key(other, paper_name(k)) == k:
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

    def to_dict(self):
        return {"reduced_modulus": self.reduced_modulus} if self.E is None else {"E": self.E, "nu": self.nu}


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

    def to_dict(self, units):
        out = {scene_key(units, "K"): self.surface_tension, "contact_angle": self.contact_angle}
        if self.control == "volume":
            out[scene_key(units, "V")] = self.volume
        elif self.control == "laplace_pressure":
            out[scene_key(units, "P0")] = self.laplace_pressure
        else:
            out.update({k: getattr(self, k) for k in _KELVIN})
        return out


@dataclass(frozen=True)
class Load:
    """The [load] control: ``control`` in CONTROLS with its dimensionless ``value``;
    ``key`` and ``given`` are the input key and value, in the scene's units.

    With ``spring_stiffness`` (an approach control only) the approach is the
    position of the spring's base; ``stiffness`` is its dimensionless value.
    """

    control: str
    value: float
    key: str
    given: float
    stiffness: float | None = None
    spring_stiffness: float | None = None

    def to_dict(self):
        out = {self.key: self.given}
        if self.spring_stiffness is not None:
            out["spring_stiffness"] = self.spring_stiffness
        return out


@dataclass(frozen=True)
class Sweep:
    """A [sweep]: ``points`` dimensionless values of ``control`` ("alpha", "Q" or "C") from lo to hi.

    ``key`` and ``given`` are the input key and its (lo, hi), in the scene's units.
    An approach sweep ("C") runs the position from lo to hi and back, with the
    spring (``stiffness``, dimensionless; None: approach control) and the
    liquid's ``formation`` ("bridge", "contact" or "kelvin").

    A quantity sweep has ``control = "quantity"``: ``key`` is the scene quantity
    (:data:`SCENE_QUANTITIES`), lo and hi stay **in the scene's units**, ``spacing``
    is "linear" or "log" and ``references`` the reference columns asked for
    (:data:`SWEEP_REFERENCES`).
    """

    control: str
    lo: float
    hi: float
    points: int
    key: str
    given: tuple = ()
    stiffness: float | None = None
    spring_stiffness: float | None = None
    formation: str | None = None
    spacing: str = "linear"
    references: tuple = ()

    @property
    def axis(self):
        """The MapAxis of a quantity sweep (its values, in the scene's units)."""
        return MapAxis(self.key, self.lo, self.hi, self.points, self.spacing)

    def to_dict(self):
        if self.control == "quantity":
            return {"quantity": self.key, "range": list(self.given), "points": self.points,
                    "spacing": self.spacing, "references": list(self.references)}
        out = {self.key: list(self.given), "points": self.points}
        if self.spring_stiffness is not None:
            out["spring_stiffness"] = self.spring_stiffness
        if self.formation is not None:
            out["formation"] = self.formation
        return out

    def values(self):
        import numpy as np

        if self.control == "quantity":
            return self.axis.values()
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

    def to_dict(self):
        return {"quantity": self.quantity, "range": [self.lo, self.hi], "count": self.count, "spacing": self.spacing}


@dataclass(frozen=True)
class MapSpec:
    """A regime map: axes ``x`` and ``y`` and the ``record`` names (see RECORD_QUANTITIES)."""

    x: MapAxis
    y: MapAxis
    record: tuple

    def to_dict(self):
        return {"x": self.x.to_dict(), "y": self.y.to_dict(), "record": list(self.record)}


def effects_dict(effects):
    """The [effects] table of the echo: every switch, defaults filled in."""
    return {"meniscus": effects.meniscus, "outer_deformation": effects.outer_deformation,
            "azimuthal_curvature": effects.azimuthal_curvature}


def numerics_dict(method, numerics):
    """The [numerics] table of the echo: method and tol always, rings and degree when given."""
    out = {"method": method, "tol": numerics.tol}
    out.update({k: getattr(numerics, k) for k in ("rings", "degree") if getattr(numerics, k) is not None})
    return out


def read_solid(sec):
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


def read_liquid(sec, units):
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


def read_load(sec, units, meniscus, scaling):
    """The Load of a [load] table; ``scaling`` makes its value dimensionless."""
    key, given = _load_value(sec, units, meniscus)
    spring = _spring(sec, key, units, scaling)
    return Load(paper_name(key), scaling.to_paper(key, given), key, given, *spring)


def _spring(sec, key, units, scaling):
    """(dimensionless, given) spring stiffness of an approach control, or (None, None)."""
    if not sec.has("spring_stiffness"):
        return None, None
    if key != scene_key(units, "C"):
        raise sec.error("spring_stiffness", f"a spring needs the approach control {scene_key(units, 'C')} "
                                            f"(the position of its base), not {key}")
    k = sec.positive("spring_stiffness", what="a positive spring stiffness" + (", N/m" if units == "si" else
                                                                               " k/(p* L)"))
    dimensionless = scaling.to_paper("spring_stiffness", k)
    if not (math.isfinite(dimensionless) and dimensionless > 0):
        raise sec.error("spring_stiffness", f"spring_stiffness = {k!r} is {dimensionless!r} in units of p* L, "
                                            "out of floating-point range")
    return dimensionless, k


def _load_value(sec, units, meniscus):
    keys = (scene_key(units, "Q"), scene_key(units, "alpha"), "gamma", scene_key(units, "C"))
    sec.only(keys + ("spring_stiffness",), _misplaced(units, ("Q", "alpha", "force", "contact_radius", "C",
                                                              "approach")))
    k = sec.one_of(keys, "load control")
    if k == "gamma":
        if not meniscus:
            raise sec.error(k, "load.gamma = a/b needs the meniscus; with effects.meniscus = false give "
                               f"{keys[0]} or {keys[1]}")
        return k, sec.number(k, lo=0.0, hi=1.0, what="a/b in (0, 1)")
    if k == keys[1]:
        return k, sec.positive(k, what="a positive contact radius")
    if k == keys[3]:
        if not meniscus:
            raise sec.error(k, f"load.{k} (approach control) needs the meniscus; for a dry contact give {keys[0]}")
        return k, sec.number(k, what="a finite approach (negative is a separation)")
    return k, sec.number(k, what="a finite load (negative is tensile)")


#: The reference columns a quantity sweep may ask for (``[sweep] references``), with what each is.
SWEEP_REFERENCES = {
    "rigid": "rigid_sphere: 4 pi R sigma cos(theta), the rigid sphere (n = 1 power law or sphere)",
    "simplified": "simplified: the same point with effects.outer_deformation = false (the paper's simplified "
                  "approach)",
    "kelvin_rigid": "kelvin_rigid: p0 pi b**2 with f(b) = h_K = 2 sigma cos(theta) / p0, the rigid punch at the same "
                    "Laplace pressure (Kelvin or laplace_pressure scenes)",
}


def read_quantity_axis(sec, units, count_key="count", min_count=1):
    """A MapAxis over a scene quantity: ``quantity``, ``range = [lo, hi]``, ``count_key`` and ``spacing``.

    The quantity is a key of :data:`SCENE_QUANTITIES` in ``units``; the range must lie in its domain.
    The caller restricts the section's keys (``sec.only``) and checks that the scene uses the quantity
    (:func:`capbem.scene.quantities.check_quantity`).
    """
    known = tuple(q.key(units) for q in SCENE_QUANTITIES.values() if q.key(units))
    name = sec.data.get("quantity")
    if isinstance(name, str) and name not in known and name in _QUANTITY_NAMES:
        other = _QUANTITY_NAMES[name].key(units)
        raise sec.error("quantity", f"{sec.key('quantity')} = {show(name)}: with units = \"{units}\" "
                                    + (f"give {other}" if other else "it does not exist (SI only)"))
    quantity = sec.choice("quantity", known)
    q = scene_quantity(quantity)
    lo, hi = sec.pair("range")
    count = sec.integer(count_key, lo=min_count, hi=_MAX_POINTS)
    spacing = sec.choice("spacing", ("linear", "log"), "linear")
    rng = f"{sec.key('range')} = [{lo!r}, {hi!r}]"
    if not lo < hi and not (lo == hi and count == 1):
        raise sec.error("range", f"{rng} is invalid: it needs lo < hi" + (", or count = 1" if min_count == 1 else ""))
    if not (q.contains(lo) and q.contains(hi)):
        raise sec.error("range", f"{rng} is outside the domain of {quantity}: valid is {q.domain()}"
                                 + (f" {q.unit}" if q.unit else ""))
    if spacing == "log" and not lo * hi > 0:
        raise sec.error("range", f"{rng} includes or crosses 0, so spacing = \"log\" is impossible; "
                                 "use spacing = \"linear\" or a range of one sign")
    return MapAxis(quantity, lo, hi, count, spacing)


def _read_quantity_sweep(sec, units):
    sec.only(("quantity", "range", "points", "spacing", "references"))
    axis = read_quantity_axis(sec, units, "points", min_count=2)
    refs = sec.data.get("references", [])
    valid = ", ".join(f'"{r}"' for r in SWEEP_REFERENCES)
    if not isinstance(refs, (list, tuple)) or any(not isinstance(r, str) or r not in SWEEP_REFERENCES for r in refs):
        raise sec.error("references", f"sweep.references = {show(refs)}: give an array of names from {valid}")
    if len(set(refs)) != len(refs):
        raise sec.error("references", f"sweep.references = {show(refs)} names a reference twice")
    return Sweep("quantity", axis.lo, axis.hi, axis.count, axis.quantity, (axis.lo, axis.hi),
                 spacing=axis.spacing, references=tuple(refs))


def read_sweep(sec, units, scaling, liquid_control=None):
    """The Sweep of a [sweep] table; ``scaling`` makes its range dimensionless.

    With ``quantity`` it is a sweep over a scene quantity (:func:`read_quantity_axis`).
    """
    if sec.has("quantity"):
        return _read_quantity_sweep(sec, units)
    keys = (scene_key(units, "alpha"), scene_key(units, "Q"), scene_key(units, "C"))
    sec.only(keys + ("points", "spring_stiffness", "formation"),
             _misplaced(units, ("Q", "alpha", "force", "contact_radius", "C", "approach")))
    k = sec.one_of(keys, "swept control")
    lo, hi = sec.pair(k)
    if not lo < hi:
        raise sec.error(k, f"sweep.{k} = [{lo!r}, {hi!r}] is invalid: it needs lo < hi")
    if k == keys[0] and not lo > 0:
        raise sec.error(k, f"sweep.{k} = [{lo!r}, {hi!r}] is invalid: contact radii must be positive")
    points = sec.integer("points", lo=2, hi=_MAX_POINTS)
    extra = {}
    if k == keys[2]:
        stiffness, given = _spring(sec, k, units, scaling)
        extra = dict(stiffness=stiffness, spring_stiffness=given, formation=_formation(sec, liquid_control))
    else:
        for name in ("spring_stiffness", "formation"):
            if sec.has(name):
                raise sec.error(name, f"sweep.{name} applies only to an approach sweep (sweep.{keys[2]})")
    return Sweep(paper_name(k), scaling.to_paper(k, lo), scaling.to_paper(k, hi), points, k, (lo, hi), **extra)


def _formation(sec, liquid_control):
    """Where the liquid of an approach sweep comes from (docs/force_distance.md)."""
    if liquid_control is None:
        raise sec.error("formation", "an approach sweep needs the meniscus (a [liquid] with effects.meniscus on)")
    if liquid_control != "volume":
        if sec.has("formation") and sec.data["formation"] != "kelvin":
            raise sec.error("formation", f"sweep.formation = {show(sec.data['formation'])}: at a fixed Laplace "
                                         'pressure the liquid condenses from the vapour: "kelvin" is the only choice')
        return "kelvin"
    return sec.choice("formation", ("bridge", "contact"), "bridge")


def read_effects(sec):
    sec.only(("meniscus", "outer_deformation", "azimuthal_curvature"))
    return Effects(sec.boolean("meniscus", True), sec.boolean("outer_deformation", True),
                   sec.boolean("azimuthal_curvature", False))


def read_numerics(sec):
    sec.only(("method", "tol", "rings", "degree"))
    method = sec.choice("method", ("bem", "analytic"), "bem")
    numerics = Numerics(tol=sec.number("tol", 1e-8, lo=0.0, hi=1.0, what="a relative tolerance in (0, 1)"),
                        rings=sec.integer("rings", None, lo=1, hi=_MAX_POINTS), degree=sec.integer("degree", None, lo=0, hi=40))
    return method, numerics


def _bounds(q):
    """The domain of a scene quantity as a condition, e.g. "> 0.5 and <= 100"."""
    parts = []
    if q.lo is not None:
        parts.append(f"{'>' if q.lo_open else '>='} {q.lo:g}")
    if q.hi is not None:
        parts.append(f"{'<' if q.hi_open else '<='} {q.hi:g}")
    return " and ".join(parts) or "finite"


def _read_axis(sec, units):
    """A MapAxis over a scene quantity (:data:`SCENE_QUANTITIES`), read by :func:`read_quantity_axis`.

    A quantity of the other unit system, or an unknown one, is an error on ``map.<axis>.quantity``
    listing the valid quantities; a range outside the quantity's domain one on ``map.<axis>.range``
    giving the domain.
    """
    sec.only(("quantity", "range", "count", "spacing"))
    known = tuple(q.key(units) for q in SCENE_QUANTITIES.values() if q.key(units))
    name = sec.data.get("quantity")
    if name not in known:
        valid = ", ".join(show(k) for k in known)
        other = _QUANTITY_NAMES[name].key(units) if isinstance(name, str) and name in _QUANTITY_NAMES else None
        hint = (f" (with units = \"{units}\" it is called {other})" if other else
                " (it is SI only)" if isinstance(name, str) and name in _QUANTITY_NAMES else "")
        raise sec.error("quantity", f"{sec.key('quantity')} = {show(name)} is not a scene quantity{hint}; "
                                    f"with units = \"{units}\" it must be one of {valid}")
    q = scene_quantity(name)
    lo, hi = sec.pair("range")
    count = sec.integer("count", lo=1, hi=_MAX_POINTS)
    spacing = sec.choice("spacing", ("linear", "log"), "linear")
    rng = f"{sec.key('range')} = [{lo!r}, {hi!r}]"
    if lo == hi and count > 1:
        raise sec.error("range", f"{rng} is a single point: give lo < hi, or count = 1")
    if spacing == "log" and not lo * hi > 0:
        raise sec.error("range", f"{rng} includes or crosses 0, so spacing = \"log\" is impossible; "
                                 "use spacing = \"linear\" or a range of one sign")
    if not (q.contains(lo) and q.contains(hi)):
        raise sec.error("range", f"{rng} is invalid: {name} must stay {_bounds(q)} (valid is {q.domain()}"
                                 + (f" {q.unit}" if q.unit else "") + ")")
    return read_quantity_axis(sec, units)


#: Quantities that set the same thing, so that two axes on them conflict (besides two loads).
_SAME_THING = ({"E", "reduced_modulus"},)


def read_map(sec, units):
    sec.only(("x", "y", "record"))
    axes = []
    for name in ("x", "y"):
        if not sec.has(name):
            raise sec.error(name, f"map.{name} is required: a table with quantity, range, count and spacing")
        axis_sec = Section(sec.data[name], f"map.{name}", sec.source)
        axes.append(_read_axis(axis_sec, units))
    x, y = axes
    loads = {q.key(units) for q in SCENE_QUANTITIES.values() if q.control == "load"}
    same = {x.quantity, y.quantity}
    if x.quantity == y.quantity or same <= loads or any(same <= group for group in _SAME_THING):
        raise sec.error("y", f"map.x.quantity = {show(x.quantity)} and map.y.quantity = {show(y.quantity)} "
                             "conflict: the axes must be two different quantities, at most one of them a load "
                             "(and not both E and reduced_modulus)")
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
    return MapSpec(x, y, tuple(record))
