"""The Greenwood-Williamson sum with menisci: the force-separation curve of a rough surface.

Summits at heights z (m, above the plane the separation is measured from)
face a flat at separation d; a summit's approach is c = z - d. Over N summits
with height density phi(z) the totals are

    F(d) = N int q(z - d) phi(z) dz,   A_contact = N int pi a**2 phi dz,   A_wet = N int pi b**2 phi dz,

(compressive F positive; A_wet is the area inside the meniscus edges, the
contact included). The integrals are split at d + every break of the law (and
at z = 0 for exponential heights; every 2 std across a Gaussian's bulk where a piece is wider than 16 std), each interval [z0, z1] is mapped to
u = sqrt(z - z0), which removes the square-root ends of the tabulated laws and
of Hertz, and integrated with composite 8-point Gauss-Legendre on uniform
panels in u; the same with half the panels gives the stated quadrature error.
Gaussian heights are cut at max(8 std, d + 8 std) (tail mass 6e-16),
exponential ones at max(40, d/s + 40) scales (4e-18), so that the cut stays
relative to F(d) at large d too. Counts are exact through the survival
function: contacting summits N S(d + c_contact), bridged (wetted, not touching)
N (S(d + c_lo) - S(d + c_contact)).

Flooding: a meniscus overlaps its neighbours' once b exceeds half the mean
summit spacing, b_flood = 1 / (2 sqrt(eta)); the flooded fraction is the share
of all summits past it, where the independent-summit model stops holding.
A summits list (heights and radii given) is summed directly instead.
"""

from dataclasses import dataclass, field
import math

import numpy as np
from scipy.special import erfc

from capbem.calculus.quadrature import gauss_legendre

__all__ = ["Gaussian", "Exponential", "RoughRows", "statistical_sum", "direct_sum", "flood_radius",
           "COLUMNS"]

#: The CSV columns of a rough-surface curve, SI.
COLUMNS = ("law", "separation", "force", "contact_area", "wetted_area", "contacting", "bridged",
           "flooded_fraction")


@dataclass(frozen=True)
class Gaussian:
    """Summit heights ~ N(0, std**2), std in m."""

    std: float

    def pdf(self, z):
        s = self.std
        return np.exp(-0.5 * (z / s) ** 2) / (s * math.sqrt(2.0 * math.pi))

    def sf(self, z):
        return 0.5 * erfc(np.asarray(z, dtype=float) / (self.std * math.sqrt(2.0)))

    def support(self, d=-math.inf):
        """Where the heights are integrated: the cut at 8 std, moved to d + 8 std above it (relative accuracy)."""
        return -8.0 * self.std, max(8.0, d / self.std + 8.0) * self.std

    def reach(self):
        return 8.0 * self.std

    def kinks(self):
        return ()

    def bulk(self, wide):
        """Cuts every 2 std across the bulk when a piece of the law is ``wide`` there (m): beyond 16 std
        its panels miss the density (h_K = 10 nm over 1 pm heights: 7 % of the force lost)."""
        return tuple(k * self.std for k in range(-6, 7, 2)) if wide > 16.0 * self.std else ()


@dataclass(frozen=True)
class Exponential:
    """Summit heights with phi(z) = exp(-z/scale)/scale on z > 0 (scale = height_std, the std of phi)."""

    scale: float

    def pdf(self, z):
        z = np.asarray(z, dtype=float)
        return np.where(z >= 0.0, np.exp(-np.maximum(z, 0.0) / self.scale) / self.scale, 0.0)

    def sf(self, z):
        z = np.asarray(z, dtype=float)
        return np.where(z > 0.0, np.exp(-np.maximum(z, 0.0) / self.scale), 1.0)

    def support(self, d=-math.inf):
        return 0.0, max(40.0, d / self.scale + 40.0) * self.scale

    def reach(self):
        return 40.0 * self.scale

    def kinks(self):
        return (0.0,)

    def bulk(self, wide):
        """None: the kink at 0 starts a piece there, where the u mapping resolves the decay."""
        return ()


@dataclass(frozen=True)
class RoughRows:
    """One law's curve: arrays over the separations (SI), and the quadrature error (relative to max |F|)."""

    law: str
    separation: np.ndarray
    force: np.ndarray
    contact_area: np.ndarray
    wetted_area: np.ndarray
    contacting: np.ndarray
    bridged: np.ndarray
    flooded_fraction: np.ndarray
    quadrature_error: float = 0.0
    table_error: float = 0.0
    extra: dict = field(default_factory=dict)


def flood_radius(density):
    """Half the mean summit spacing, 1 / (2 sqrt(eta)) [m]."""
    return 0.5 / math.sqrt(density)


def _flood_approach(law, b_flood, c_hi):
    """The approach where the law's meniscus radius reaches b_flood (inf if never below c_hi)."""
    if law.c_lo >= c_hi or law.evaluate(np.array([c_hi]))[2][0] <= b_flood:
        return math.inf
    lo, hi = law.c_lo, c_hi
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if law.evaluate(np.array([mid]))[2][0] > b_flood:
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-15 * max(abs(hi), abs(lo), 1e-30):
            break
    return hi


def _split(law, dist, d, extra):
    z_lo, z_hi = dist.support(d)
    lo = max(z_lo, d + law.c_lo)
    inner = [d + c for c in law.breaks] + list(dist.kinks()) + list(extra)
    return [z for z in sorted({z for z in inner if lo < z < z_hi} | {lo, z_hi}) if z >= lo]


def _cuts(law, dist, d):
    """Where the heights' integral is split: the law's breaks, the density's kinks, and its bulk if a
    piece of the law is wide across it (``bulk``)."""
    cuts = _split(law, dist, d, ())
    reach = dist.reach()
    wide = max([z1 - z0 for z0, z1 in zip(cuts[:-1], cuts[1:]) if z0 < reach and z1 > -reach], default=0.0)
    extra = dist.bulk(wide)
    return _split(law, dist, d, extra) if extra else cuts


def _integrals(law, dist, d, panels):
    """(F, A_contact, A_wet) per summit at separation d: E[q], E[pi a**2], E[pi b**2] over the heights."""
    cuts = _cuts(law, dist, d)
    x, w = gauss_legendre(8)
    total = np.zeros(3)
    for z0, z1 in zip(cuts[:-1], cuts[1:]):
        if not z1 > z0:
            continue
        umax = math.sqrt(z1 - z0)
        edges = np.linspace(0.0, umax, panels + 1)
        h = np.diff(edges)
        u = (edges[:-1, None] + h[:, None] * x[None, :]).ravel()
        wu = (h[:, None] * w[None, :]).ravel()
        z = z0 + u * u
        q, a, b = law.evaluate(np.minimum(z - d, law.c_max))
        g = wu * 2.0 * u * dist.pdf(z)
        total += np.array([g @ q, g @ (math.pi * a * a), g @ (math.pi * b * b)])
    return total


def statistical_sum(law, dist, count, density, separations, panels=24):
    """The GW totals of ``count`` summits with heights ``dist`` over ``separations`` [m]: RoughRows."""
    d = np.asarray(separations, dtype=float)
    fine = np.array([_integrals(law, dist, x, panels) for x in d])
    coarse = np.array([_integrals(law, dist, x, panels // 2) for x in d])
    scale = max(float(np.max(np.abs(fine[:, 0]))), 1e-300)
    err = float(np.max(np.abs(fine[:, 0] - coarse[:, 0]))) / scale
    b_flood = flood_radius(density)
    c_fl = _flood_approach(law, b_flood, min(law.c_max, dist.support(float(np.min(d)))[1] - float(np.min(d))))
    contacting = count * dist.sf(d + law.c_contact)
    wet = count * dist.sf(d + law.c_lo) if law.name != "dry" else np.zeros_like(d)
    flooded = dist.sf(d + c_fl) if math.isfinite(c_fl) else np.zeros_like(d)
    return RoughRows(law.name, d, count * fine[:, 0], count * fine[:, 1], count * fine[:, 2], contacting,
                     np.maximum(wet - contacting, 0.0), flooded, err, law.error)


def _direct_totals(law, z, x, b_flood):
    """(F, A_contact, A_wet, contacting, bridged, flooded) of the sorted heights ``z`` at separation x.

    Only the summits at or above x + c_lo (a suffix of the sorted heights) carry anything: the
    others are skipped, not evaluated."""
    active = z[int(np.searchsorted(z, x + law.c_lo, side="left")):]
    if active.size == 0:
        return np.zeros(6)
    c = active - x
    q, a, b = getattr(law, "evaluate_sorted", law.evaluate)(np.minimum(c, law.c_max))
    touching = (a > 0) if law.name != "rigid" else (c > 0)
    n_touch = np.count_nonzero(touching)
    return np.array([q.sum(), math.pi * np.dot(a, a), math.pi * np.dot(b, b), n_touch,
                     np.count_nonzero((b > 0) & ~touching), np.count_nonzero(b > b_flood)])


def direct_sum(laws, heights, radii, density, separations):
    """Totals over given summits: ``laws`` maps each distinct radius to its law (one law name).

    The heights of each radius are sorted once; at each separation the law is evaluated, vectorised,
    on the summits that reach its lower end only (:func:`_direct_totals`)."""
    d = np.asarray(separations, dtype=float)
    heights, radii = np.asarray(heights, dtype=float), np.asarray(radii, dtype=float)
    out = np.zeros((6, len(d)))
    b_flood = flood_radius(density)
    name = None
    for radius, law in laws.items():
        z = np.sort(heights[radii == radius])
        name = law.name
        for i, x in enumerate(d):
            out[:, i] += _direct_totals(law, z, x, b_flood)
    err = max(law.error for law in laws.values())
    return RoughRows(name, d, out[0], out[1], out[2], out[3], out[4], out[5] / len(heights), 0.0, err)
