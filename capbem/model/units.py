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
"""

from dataclasses import dataclass
import math

__all__ = [
    "R_GAS",
    "Scaling",
    "reduced_modulus",
    "pressure_scale",
    "kelvin_pressure",
]

#: Molar gas constant R, J/(mol K) (exact since the 2019 SI redefinition).
R_GAS = 8.314462618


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

    def length_to_paper(self, x):
        """Length x (m) -> x / L (alpha, beta, C, U, H)."""
        return x / self.length

    def length_from_paper(self, x):
        """Dimensionless length -> m."""
        return x * self.length

    def pressure_to_paper(self, p):
        """Pressure p (Pa) -> p / p* (P, P0)."""
        return p / self.pressure

    def pressure_from_paper(self, p):
        """Dimensionless pressure -> Pa."""
        return p * self.pressure

    def force_to_paper(self, q):
        """Force q (N) -> q / (p* L**2) (Q, F_a)."""
        return q / self.force

    def force_from_paper(self, q):
        """Dimensionless force -> N."""
        return q * self.force

    def volume_to_paper(self, v):
        """Volume v (m**3) -> v / L**3 (V)."""
        return v / self.volume

    def volume_from_paper(self, v):
        """Dimensionless volume -> m**3."""
        return v * self.volume

    def surface_tension_to_paper(self, sigma):
        """Surface tension sigma (N/m) -> K = sigma / (p* L)."""
        return sigma / self.surface_tension

    def surface_tension_from_paper(self, K):
        """K -> surface tension, N/m."""
        return K * self.surface_tension
