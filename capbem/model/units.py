"""Unit systems: SI input and the paper's dimensionless variables.

A scene in SI units is made dimensionless with two scales, exactly as in
section 2 of Goryacheva & Makhovskaya (1999):

* the length L = ``profile.length_scale()``; for a power-law punch
  f = A r**(2n) this is L = A**(-1/(2n-1)), so that alpha = a/L, beta = b/L,
  C = c/L, U = u/L and V = v/L**3 are the paper's variables;
* the pressure p* = pi E / (1 - nu**2) = pi E*, so that P = p/p*,
  Q = q/(p* L**2) and K = sigma/(p* L).

A scene in paper units is already dimensionless; its scaling is
``Scaling(1.0, 1.0)`` and every conversion is the identity.

This module is the one SI <-> paper boundary: :data:`QUANTITIES` is the key
map (SI name, paper name, kind), and :meth:`Scaling.to_paper` /
:meth:`Scaling.from_paper` the one pair of conversions, by kind or by name.
"""

from dataclasses import dataclass
import math

__all__ = [
    "R_GAS",
    "KINDS",
    "Quantity",
    "QUANTITIES",
    "SOLUTION_QUANTITIES",
    "quantity",
    "scene_key",
    "paper_name",
    "Scaling",
    "reduced_modulus",
    "pressure_scale",
    "kelvin_pressure",
]

#: Molar gas constant R, J/(mol K) (exact since the 2019 SI redefinition).
R_GAS = 8.314462618


#: The kinds of quantity, each with its unit: a Scaling attribute ("ratio" is dimensionless).
KINDS = ("length", "pressure", "force", "volume", "surface_tension", "stiffness", "ratio")


@dataclass(frozen=True)
class Quantity:
    """One quantity that crosses the SI <-> paper boundary.

    attr : the attribute holding its dimensionless value (Solution, Problem)
        and its key in the JSON "si" block.
    paper : its name in paper units (scene key and JSON "paper" block).
    kind : one of KINDS, which fixes its unit.
    si : its scene key in SI units (defaults to ``attr``).
    """

    attr: str
    paper: str
    kind: str
    si: str = None

    def __post_init__(self):
        if self.si is None:
            object.__setattr__(self, "si", self.attr)

    def name(self, units):
        """Its scene key in ``units`` ("si" or "paper")."""
        return self.si if units == "si" else self.paper


#: The key map, in the order of the JSON output blocks.
QUANTITIES = (
    Quantity("a", "alpha", "length", si="contact_radius"),
    Quantity("b", "beta", "length"),
    Quantity("gamma", "gamma", "ratio"),
    Quantity("p0", "P0", "pressure", si="laplace_pressure"),
    Quantity("q", "Q", "force", si="force"),
    Quantity("c", "C", "length", si="approach"),
    Quantity("fa", "Fa", "force"),
    Quantity("volume", "V", "volume"),
    Quantity("K", "K", "surface_tension", si="surface_tension"),
    Quantity("spring_stiffness", "spring_stiffness", "stiffness"),
)
#: The quantities of one equilibrium (a Solution's attributes), in output order.
SOLUTION_QUANTITIES = QUANTITIES[:8]
_BY_NAME = {name: q for q in QUANTITIES for name in (q.attr, q.paper, q.si)}


def quantity(name):
    """The Quantity called ``name`` (its attr, paper name or SI key); KeyError if none."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"{name!r} is no quantity of the SI <-> paper key map") from None


def scene_key(units, name):
    """The scene key in ``units`` of the quantity ``name`` ("Q" -> "force" in SI); other names unchanged."""
    q = _BY_NAME.get(name)
    return name if q is None else q.name(units)


def paper_name(key):
    """The paper name of a scene key of either unit system ("force" -> "Q"); other keys unchanged."""
    q = _BY_NAME.get(key)
    return key if q is None else q.paper


def reduced_modulus(E, nu):
    """Plane-strain modulus E* = E / (1 - nu**2).

    Parameters
    ----------
    E : float
        Young's modulus, Pa.
    nu : float
        Poisson's ratio, in (-1, 0.5].

    Returns
    -------
    float
        E*, Pa.
    """
    return E / (1.0 - nu * nu)


def pressure_scale(reduced_modulus):
    """The paper's pressure scale p* = pi E / (1 - nu**2) = pi E*, in Pa (eq. 1.5)."""
    return math.pi * reduced_modulus


def kelvin_pressure(relative_humidity, temperature, molar_volume):
    """Laplace pressure of a meniscus in equilibrium with its vapour (Kelvin's equation).

    Kelvin's equation, sigma (1/R1 + 1/R2) = (R T / V_m) ln(p_sat / p), gives
    the pressure deficit p0 = (R_gas T / V_m) ln(1 / RH) of the liquid
    (Israelachvili, *Intermolecular and Surface Forces*, 3rd ed., sec. 17.9).

    Parameters
    ----------
    relative_humidity : float
        p / p_sat, in (0, 1).
    temperature : float
        Absolute temperature T, K.
    molar_volume : float
        Molar volume V_m of the liquid, m**3/mol (water: 1.807e-5).

    Returns
    -------
    float
        p0, Pa (positive: the liquid is below the vapour pressure).
    """
    return R_GAS * temperature / molar_volume * math.log(1.0 / relative_humidity)


@dataclass(frozen=True)
class Scaling:
    """Length and pressure scales between a scene's units and the paper's.

    Parameters
    ----------
    length : float
        L, m (1.0 for paper units).
    pressure : float
        p* = pi E*, Pa (1.0 for paper units).
    """

    length: float
    pressure: float

    def __post_init__(self):
        for name in ("length", "pressure"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"Scaling.{name} must be a finite positive number, got {value!r}")
        # the derived units too, so that no conversion divides by 0 or by infinity
        for kind in ("force", "volume", "surface_tension"):
            try:
                unit = getattr(self, kind)
            except OverflowError:
                unit = math.inf
            if not (math.isfinite(unit) and unit > 0):
                raise ValueError(f"the {kind} unit {unit!r} of L = {self.length!r}, p* = {self.pressure!r} "
                                 "is out of floating-point range")

    @classmethod
    def paper(cls):
        """The identity scaling of a scene written in paper units."""
        return cls(1.0, 1.0)

    @classmethod
    def si(cls, profile, reduced_modulus):
        """Scaling of an SI scene: L = profile.length_scale() (m), p* = pi E* (Pa)."""
        return cls(float(profile.length_scale()), pressure_scale(reduced_modulus))

    @property
    def force(self):
        """Force unit p* L**2, N."""
        return self.pressure * self.length * self.length

    @property
    def volume(self):
        """Volume unit L**3, m**3."""
        return self.length**3

    @property
    def surface_tension(self):
        """Surface-tension unit p* L, N/m."""
        return self.pressure * self.length

    @property
    def stiffness(self):
        """Spring-stiffness unit p* L (force per length), N/m."""
        return self.pressure * self.length

    def unit(self, kind):
        """The unit of a kind of quantity (one of KINDS), in SI."""
        if kind == "ratio":
            return 1.0
        if kind not in KINDS:
            raise KeyError(f"{kind!r} is not a kind of quantity; kinds are: {', '.join(KINDS)}")
        return getattr(self, kind)

    def to_paper(self, name, x):
        """SI value -> dimensionless; ``name`` is a kind (KINDS) or a quantity's name."""
        return x / self.unit(name if name in KINDS else quantity(name).kind)

    def from_paper(self, name, x):
        """Dimensionless value -> SI; ``name`` is a kind (KINDS) or a quantity's name."""
        return x * self.unit(name if name in KINDS else quantity(name).kind)

    # one pair per kind, for readability at call sites that know the kind
    def length_to_paper(self, x):
        return self.to_paper("length", x)

    def length_from_paper(self, x):
        return self.from_paper("length", x)

    def pressure_to_paper(self, p):
        return self.to_paper("pressure", p)

    def pressure_from_paper(self, p):
        return self.from_paper("pressure", p)

    def force_to_paper(self, q):
        return self.to_paper("force", q)

    def force_from_paper(self, q):
        return self.from_paper("force", q)

    def volume_to_paper(self, v):
        return self.to_paper("volume", v)

    def volume_from_paper(self, v):
        return self.from_paper("volume", v)

    def surface_tension_to_paper(self, sigma):
        return self.to_paper("surface_tension", sigma)

    def surface_tension_from_paper(self, K):
        return self.from_paper("surface_tension", K)
