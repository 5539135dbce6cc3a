"""Scene sections: the part dataclasses and the readers of each table.

:mod:`capbem.scene.scene` assembles these into a :class:`~capbem.scene.scene.Scene`.
Each ``read_*`` takes a :class:`capbem.scene.validate.Section` and returns
frozen values in the scene's units, and each part's ``to_dict`` gives back its
table as the scene's echo prints it; cross-section rules (a load needs a
liquid, a map its axes' physics) stay in :mod:`capbem.scene.scene`.
"""

from dataclasses import dataclass
import math

from capbem.scene.axes import (
    DRY_RECORDS, KELVIN_KEYS, LOADLESS_RECORDS, MAX_POINTS, RECORD_QUANTITIES, SCENE_QUANTITIES, MapAxis, MapSpec, Record,
    SceneQuantity, misplaced_hints, read_map, read_quantity_axis, record_solves, scene_quantity,
)
from capbem.scene.validate import show
from capbem.model.problem import Effects, Numerics
from capbem.model.units import kelvin_pressure, paper_name, reduced_modulus, scene_key

# the quantity and record tables live in capbem.scene.axes; re-exported here with the readers that use them
__all__ = [
    "SceneQuantity", "SCENE_QUANTITIES", "scene_quantity", "Solid", "Liquid", "Load", "Sweep", "MapAxis", "MapSpec",
    "Record", "RECORD_QUANTITIES", "record_solves", "DRY_RECORDS", "LOADLESS_RECORDS", "read_solid", "read_liquid",
    "read_load", "read_sweep", "read_effects", "read_numerics", "read_map", "read_quantity_axis",
    "SWEEP_REFERENCES", "effects_dict", "numerics_dict",
]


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
            out.update({k: getattr(self, k) for k in KELVIN_KEYS})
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
    names = ("surface_tension", "volume", "laplace_pressure") + KELVIN_KEYS if si else ("K", "V", "P0")
    sec.only(names + ("contact_angle",), misplaced_hints(units, ("K", "V", "P0", "surface_tension", "volume",
                                                            "laplace_pressure") + KELVIN_KEYS))
    sigma = sec.positive(names[0], what="a positive surface tension" + (", N/m" if si else " K = sigma/(p* L)"))
    angle = sec.number("contact_angle", 0.0, lo=0.0, hi=90.0, lo_open=False, what="an angle in degrees in [0, 90)")
    controls = (names[1], "relative_humidity", names[2]) if si else names[1:]
    control = sec.one_of(controls, "meniscus control")
    if control != "relative_humidity":
        for k in KELVIN_KEYS[1:]:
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
    sec.only(keys + ("spring_stiffness",), misplaced_hints(units, ("Q", "alpha", "force", "contact_radius", "C",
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
             misplaced_hints(units, ("Q", "alpha", "force", "contact_radius", "C", "approach")))
    k = sec.one_of(keys, "swept control")
    lo, hi = sec.pair(k)
    if not lo < hi:
        raise sec.error(k, f"sweep.{k} = [{lo!r}, {hi!r}] is invalid: it needs lo < hi")
    if k == keys[0] and not lo > 0:
        raise sec.error(k, f"sweep.{k} = [{lo!r}, {hi!r}] is invalid: contact radii must be positive")
    points = sec.integer("points", lo=2, hi=MAX_POINTS)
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
                        rings=sec.integer("rings", None, lo=1, hi=MAX_POINTS), degree=sec.integer("degree", None, lo=0, hi=40))
    return method, numerics

