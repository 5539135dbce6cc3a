"""What scenes can vary and record: the scene quantities, the map axes and the map records.

:data:`SCENE_QUANTITIES` is the one table of the quantities a sweep or a map axis
may run over (their keys in both unit systems, kinds, domains, the scene field
each overrides and the control it needs); :data:`RECORD_QUANTITIES` the records a
map point may hold, each with the solves it needs. :func:`read_quantity_axis`
and :func:`read_map` read them; :mod:`capbem.scene.sections` uses them for
[sweep] and re-exports them.
"""

from dataclasses import dataclass
import math

from capbem.scene.punch import N_MAX
from capbem.scene.validate import Section, show
from capbem.model.units import paper_name, scene_key

__all__ = [
    "SceneQuantity", "SCENE_QUANTITIES", "scene_quantity", "MapAxis", "MapSpec", "Record", "RECORD_QUANTITIES",
    "record_solves", "DRY_RECORDS", "LOADLESS_RECORDS", "read_map", "read_quantity_axis", "misplaced_hints",
    "MAX_POINTS", "MAX_MAP_POINTS", "KELVIN_KEYS",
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
KELVIN_KEYS = ("relative_humidity", "temperature", "molar_volume")
# Cap on sweep points and map axis counts: far beyond any useful curve, far below a memory blow-up.
MAX_POINTS = 100_000
# Cap on a map's grid (x count times y count): its point list and rows are held in memory, ~1 kB a
# point; 1e6 points at ~5-20 ms each is a day of one core. A larger map is split into maps by range.
MAX_MAP_POINTS = 1_000_000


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

    def unit_in(self, units):
        """Its unit in ``units``: the SI unit, or "" for a quantity that paper units make dimensionless (K, Q, ...)."""
        return self.unit if units == "si" or self.kind is None else ""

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


def misplaced_hints(units, keys):
    """Hints for keys that belong to the other unit system."""
    other = "paper" if units == "si" else "si"
    hints = {}
    for k in keys:
        mine = scene_key(units, paper_name(k))
        if k in KELVIN_KEYS and units == "paper":
            hints[k] = 'the Kelvin control is SI only; with units = "paper" give P0'
        elif mine != k and scene_key(other, paper_name(k)) == k:
            hints[k] = f'{k} belongs to units = "{other}"; with units = "{units}" give {mine}'
    return hints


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
    count = sec.integer(count_key, lo=min_count, hi=MAX_POINTS)
    spacing = sec.choice("spacing", ("linear", "log"), "linear")
    rng = f"{sec.key('range')} = [{lo!r}, {hi!r}]"
    if not lo < hi and not (lo == hi and count == 1):
        raise sec.error("range", f"{rng} is invalid: it needs lo < hi" + (", or count = 1" if min_count == 1 else ""))
    if count == 1 and lo != hi:  # one value: hi would be dropped without a word
        raise sec.error(count_key, f"{sec.key(count_key)} = 1 takes one value, but {rng} gives two; give "
                                   f"range = [v, v] for the one value v, or {count_key} >= 2 for the range")
    if not (q.contains(lo) and q.contains(hi)):
        raise sec.error("range", f"{rng} is outside the domain of {quantity}: valid is {q.domain()}"
                                 + (f" {q.unit_in(units)}" if q.unit_in(units) else ""))
    if spacing == "log" and not lo * hi > 0:
        raise sec.error("range", f"{rng} includes or crosses 0, so spacing = \"log\" is impossible; "
                                 "use spacing = \"linear\" or a range of one sign")
    return MapAxis(quantity, lo, hi, count, spacing)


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
    count = sec.integer("count", lo=1, hi=MAX_POINTS)
    spacing = sec.choice("spacing", ("linear", "log"), "linear")
    rng = f"{sec.key('range')} = [{lo!r}, {hi!r}]"
    if lo == hi and count > 1:
        raise sec.error("range", f"{rng} is a single point: give lo < hi, or count = 1")
    if spacing == "log" and not lo * hi > 0:
        raise sec.error("range", f"{rng} includes or crosses 0, so spacing = \"log\" is impossible; "
                                 "use spacing = \"linear\" or a range of one sign")
    if not (q.contains(lo) and q.contains(hi)):
        raise sec.error("range", f"{rng} is invalid: {name} must stay {_bounds(q)} (valid is {q.domain()}"
                                 + (f" {q.unit_in(units)}" if q.unit_in(units) else "") + ")")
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
    if x.count * y.count > MAX_MAP_POINTS:
        raise sec.error("y", f"map.x.count * map.y.count = {x.count} * {y.count} = {x.count * y.count} points; "
                             f"a map holds at most {MAX_MAP_POINTS}: split it into maps over parts of a range")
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
