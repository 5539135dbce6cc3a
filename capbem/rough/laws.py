"""The four asperity laws of one summit of radius R, in SI: q(c) [N], a(c), b(c) [m] at approach c [m].

* ``exact``: capbem's law (outer deformation on), the retract branch of
  :mod:`capbem.rough.table`, tabulated once per radius in paper units (L = 2R,
  forces in pi E* L**2) and interpolated with its measured error.
* ``simplified``: the same with ``Effects(outer_deformation=False)``: the
  paper's simplified contact branch and the rigid bridge.
* ``rigid``: the rigid thin-gap bridge at the Kelvin pressure
  (:func:`capbem.reference.rigid_bridge`, n = 1): q = -4 pi R sigma cos(theta) (1 - D/h_K)
  for 0 < D = -c < h_K, the constant -4 pi R sigma cos(theta) for c >= 0 (no elastic
  repulsion: the classical rigid-asperity sum); its contact area is the Hertz one
  (a**2 = R c), its wetted radius b**2 = 2 R (h_K - D), held at 2 R h_K in contact.
* ``dry``: Hertz, q = (4/3) E* sqrt(R) c**1.5 for c > 0, a**2 = R c, no liquid
  (the classical Greenwood-Williamson asperity).

Compressive q is positive. ``breaks`` are the approaches where a law is not
smooth; below ``c_lo`` it carries nothing; contact starts at ``c_contact``.
"""

from dataclasses import dataclass
import math

import numpy as np

from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.reference.bridge import kelvin_gap, rigid_bridge
from capbem.rough.table import build_table

__all__ = ["LAWS", "TABULATED", "Summit", "TabulatedLaw", "RigidLaw", "DryLaw", "make_law", "family_law"]

#: The asperity laws, in output order.
LAWS = ("exact", "simplified", "rigid", "dry")
#: The laws built from a table (seconds each); the others are closed forms, made in microseconds.
TABULATED = ("exact", "simplified")


@dataclass(frozen=True)
class Summit:
    """The physics of one summit: radius R [m], E* [Pa], sigma [N/m], cos(theta), Kelvin p0 [Pa]."""

    radius: float
    reduced_modulus: float
    surface_tension: float = 0.0
    cos_theta: float = 1.0
    laplace_pressure: float | None = None

    @property
    def length(self):
        return 2.0 * self.radius  # f = r**2 / (2R) = (r/L)**2 L with L = 2R

    @property
    def force_unit(self):
        return math.pi * self.reduced_modulus * self.length ** 2

    def paper(self):
        """(K, P0) in paper units."""
        ps = math.pi * self.reduced_modulus
        return self.surface_tension / (ps * self.length), self.laplace_pressure / ps

    @property
    def kelvin_gap(self):
        return 2.0 * self.surface_tension * self.cos_theta / self.laplace_pressure


class TabulatedLaw:
    """capbem's law from a LawTable, in SI."""

    def __init__(self, name, summit, table, seconds=0.0, family=None):
        self.name, self.summit, self.table, self.seconds = name, summit, table, seconds
        self.family = family  # the LawFamily the table came from, or None (tabulated at this summit)
        L = summit.length
        self.c_lo, self.c_contact = table.c_lo * L, table.c_touch * L
        self.breaks = tuple(x * L for x in table.breaks)
        self.c_max = table.c_max * L
        self.error = table.error

    def evaluate(self, c):
        L = self.summit.length
        q, a, b = self.table.evaluate(np.asarray(c, dtype=float) / L)
        return q * self.summit.force_unit, a * L, b * L

    def evaluate_sorted(self, c):
        """As :meth:`evaluate` for ascending approaches (a direct sum over sorted heights)."""
        L = self.summit.length
        q, a, b = self.table.evaluate_sorted(np.asarray(c, dtype=float) / L)
        return q * self.summit.force_unit, a * L, b * L


class RigidLaw:
    """The rigid thin-gap meniscus, linear in the separation (reference.rigid_bridge, n = 1)."""

    name = "rigid"
    error = 0.0

    def __init__(self, summit):
        self.summit = summit
        K, P0 = summit.paper()
        L = summit.length
        self.h_k = kelvin_gap(K, summit.cos_theta, P0) * L
        self.q0 = rigid_bridge(0.0, K=K, cos_theta=summit.cos_theta, P0=P0)[2] * summit.force_unit
        self.c_lo, self.c_contact, self.breaks, self.c_max = -self.h_k, 0.0, (-self.h_k, 0.0), math.inf

    def evaluate(self, c):
        c = np.asarray(c, dtype=float)
        R = self.summit.radius
        wet = c > -self.h_k
        frac = np.where(wet, np.minimum(1.0 + c / self.h_k, 1.0), 0.0)
        a = np.sqrt(R * np.maximum(c, 0.0))
        return self.q0 * frac, a, np.sqrt(2.0 * R * self.h_k * frac)


class DryLaw:
    """Hertz: q = (4/3) E* sqrt(R) c**1.5, a = sqrt(R c), for c > 0."""

    name = "dry"
    error = 0.0

    def __init__(self, summit):
        self.summit = summit
        self.c_lo, self.c_contact, self.breaks, self.c_max = 0.0, 0.0, (0.0,), math.inf

    def evaluate(self, c):
        c = np.maximum(np.asarray(c, dtype=float), 0.0)
        s = self.summit
        return 4.0 / 3.0 * s.reduced_modulus * math.sqrt(s.radius) * c ** 1.5, np.sqrt(s.radius * c), np.zeros_like(c)


def family_law(name, summit, family):
    """The law ``name`` of ``summit`` from a LawFamily over the Kelvin parameter (capbem.rough.family)."""
    K, P0 = summit.paper()
    return TabulatedLaw(name, summit, family.table(K, P0, summit.cos_theta), family=family)


def make_law(name, summit, c_max, tol=1e-6, numerics=None):
    """The law ``name`` for ``summit``, tabulated (exact, simplified) up to the approach c_max [m]."""
    import time

    if name == "dry":
        return DryLaw(summit)
    if summit.laplace_pressure is None:
        raise ValueError(f"the {name} law needs the meniscus at a Kelvin pressure")
    if name == "rigid":
        return RigidLaw(summit)
    K, P0 = summit.paper()
    effects = Effects(outer_deformation=(name == "exact"))
    problem = Problem(PowerProfile(1.0), "C", 0.0, K=K, P0=P0, cos_theta=summit.cos_theta, effects=effects,
                      numerics=numerics or Numerics(tol=1e-10))
    t0 = time.perf_counter()
    table = build_table(problem, max(c_max, 0.0) / summit.length, tol=tol)
    return TabulatedLaw(name, summit, table, time.perf_counter() - t0)
