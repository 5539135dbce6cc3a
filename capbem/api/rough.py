"""Rough surfaces from a scene: the force-separation curve of a [surface] scene, one curve per asperity law.

:func:`rough_curve` reads the scene's surface, summit physics (E*, sigma,
cos(theta), the Kelvin p0) and separations, builds each asperity law once
(:func:`capbem.rough.laws.make_law`, cached per law, summit and table range
for the life of the process) and sums it over the summits
(:mod:`capbem.rough.gw`). :func:`rough_force` is the same at the one
separation of a [load] scene.
"""

from dataclasses import dataclass
import time

import numpy as np

from capbem.errors import SceneError
from capbem.rough.gw import COLUMNS, Exponential, Gaussian, direct_sum, statistical_sum
from capbem.rough.laws import Summit, make_law

__all__ = ["RoughCurve", "rough_curve", "rough_force", "law_for"]

_CACHE = {}
_MAX_RADII = 16


@dataclass(frozen=True)
class RoughCurve:
    """The rows of every law (RoughRows), the laws' table facts, warnings and the wall time."""

    scene: object
    rows: tuple
    laws: dict
    warnings: tuple
    seconds: float
    summits: int

    def table(self):
        """(COLUMNS, rows) in SI, law by law, ascending in separation."""
        out = []
        for r in self.rows:
            for i in range(len(r.separation)):
                out.append([r.law] + [float(getattr(r, k)[i]) for k in COLUMNS[1:]])
        return list(COLUMNS), out

    def pulloff(self):
        """{law: (separation, force)} at the most tensile force of each law's curve."""
        return {r.law: (float(r.separation[int(np.argmin(r.force))]), float(np.min(r.force))) for r in self.rows}

    def to_dict(self):
        names, rows = self.table()
        return {"kind": "rough", "summits": self.summits, "laws": self.laws, "warnings": list(self.warnings),
                "pulloff": {k: {"separation": v[0], "force": v[1]} for k, v in self.pulloff().items()},
                "columns": names, "rows": rows, "seconds": self.seconds}


def law_for(name, summit, c_max, tol=1e-6):
    """The law ``name`` of ``summit`` covering approaches up to c_max [m], from the cache when it reaches."""
    key = (name, summit, tol)
    law = _CACHE.get(key)
    if law is None or law.c_max < c_max:
        # grow the range by half again, so that nearby requests reuse the table
        law = make_law(name, summit, c_max + 0.5 * abs(c_max) + 1e-12, tol=tol)
        _CACHE[key] = law
    return law


def _summit(scene, radius):
    liq = scene.liquid if scene.effects.meniscus else None
    if liq is not None and liq.control == "volume":
        raise SceneError("a rough surface needs the liquid at a Kelvin pressure (liquid.relative_humidity or "
                         "liquid.laplace_pressure), not a fixed volume", key="liquid.volume", source=scene.source)
    return Summit(radius, scene.solid.reduced_modulus, liq.surface_tension if liq else 0.0,
                  liq.cos_theta if liq else 1.0, liq.laplace_pressure if liq else None)


def _law_names(scene):
    names = scene.surface.laws
    if not scene.effects.meniscus:
        if names != ("dry",) and "dry" not in names:
            raise SceneError("with effects.meniscus = false only the dry law applies", key="surface.laws",
                             source=scene.source)
        return ("dry",)
    return names


def _summit_list(scene):
    """(heights, radii) of a summits file, or of a topography's summits (capbem.rough.summits)."""
    surf = scene.surface
    if surf.kind == "topography":
        return _topography_summits(surf, scene.source)
    arr = np.array(surf.summits, dtype=float)
    return arr[:, 0], arr[:, 1]


def _topography_summits(surf, source):
    from capbem.rough.summits import bin_radii, find_summits, read_topography

    def error(text):
        return SceneError(text, key="surface.topography", source=source)

    try:
        heights, dx, dy = read_topography(surf.path)
    except ImportError:
        raise error("reading a topography needs SurfaceTopography: pip install 'capbem[topography]'") from None
    except Exception as exc:  # noqa: BLE001 - the reader's own message, whatever its type
        raise error(f"cannot read the topography {surf.path!r}: {type(exc).__name__}: {exc}") from None
    try:
        z, radii = find_summits(heights, dx, dy, surf.lowpass)
    except ValueError as exc:
        raise error(f"{surf.path}: {exc}") from None
    if z.size == 0:
        raise error(f"{surf.path}: no summits found (no point above its 8 neighbours)")
    return z, bin_radii(radii, surf.radius_bins)


def _warnings(rows, d):
    if all(not np.any(r.force) and not np.any(r.contacting) and not np.any(r.bridged) for r in rows):
        return (f"no summit touches or bridges anywhere in separation [{d[0]:.6g}, {d[-1]:.6g}] m: the curve "
                "is zero; move the range closer (smaller separations)",)
    return ()


def rough_curve(scene):
    """The force-separation curve of a [surface] scene: a RoughCurve with one RoughRows per law."""
    t0 = time.perf_counter()
    surf = scene.surface
    lo, hi, points = surf.separations
    d = np.linspace(lo, hi, points)
    names = _law_names(scene)
    rows, info = [], {}
    if surf.kind in ("gaussian", "exponential"):
        dist = Gaussian(surf.height_std) if surf.kind == "gaussian" else Exponential(surf.height_std)
        count = surf.asperity_density * surf.nominal_area
        summit = _summit(scene, surf.asperity_radius)
        for name in names:
            law = law_for(name, summit, max(dist.support(lo)[1] - lo, dist.reach()))
            rows.append(statistical_sum(law, dist, count, surf.asperity_density, d))
            info[name] = _law_info(law, rows[-1])
    else:
        z, radii = _summit_list(scene)
        count = len(z)
        distinct = np.unique(radii)
        if len(distinct) > _MAX_RADII:
            raise SceneError(f"{len(distinct)} distinct summit radii: each needs its own table, at most "
                             f"{_MAX_RADII} are built (round the radii)", key=f"surface.{surf.kind}",
                             source=scene.source)
        for name in names:
            laws = {float(r): law_for(name, _summit(scene, float(r)), float(np.max(z)) - lo) for r in distinct}
            rows.append(direct_sum(laws, z, radii, count / surf.nominal_area, d))
            info[name] = _law_info(next(iter(laws.values())), rows[-1])
    return RoughCurve(scene, tuple(rows), info, _warnings(rows, d), time.perf_counter() - t0, int(count))


def _law_info(law, rows):
    table = getattr(law, "table", None)
    return {"table_error": law.error, "quadrature_error": rows.quadrature_error,
            "table_nodes": table.nodes if table else 0, "table_midpoints": table.midpoints if table else 0,
            "table_seconds": getattr(law, "seconds", 0.0), "c_lo": law.c_lo, "c_contact": law.c_contact}


def rough_force(scene):
    """The totals at the one separation of a [load] separation scene (a one-row RoughCurve per law)."""
    return rough_curve(scene)
