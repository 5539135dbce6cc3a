"""Rough surfaces from a scene: the force-separation curve of a [surface] scene, one curve per asperity law.

:func:`rough_curve` reads the scene's surface, summit physics (E*, sigma,
cos(theta), the Kelvin p0) and separations, builds each asperity law once
(:func:`build_laws` on :func:`capbem.rough.laws.make_law`, cached per law,
summit and table range for the life of the process) and sums it over the
summits (:mod:`capbem.rough.gw`). :func:`rough_force` is the same at the one
separation of a [load] scene.

The tables (exact, simplified) are independent of each other: ``map_tasks``
runs them where the caller says. It is a callable ``map_tasks(task, context,
points)`` returning the values ``task(context, *point)`` in any order, as
:func:`capbem.apps.executors.results` does with its ``workers``/``scheduler``
bound (the apps layer passes it in; this layer imports no executor). Without
it the tables are built here, one after another; either way each table is the
same computation, so the results are the same.
"""

from dataclasses import dataclass
import math
from pathlib import Path
import time

import numpy as np

from capbem.errors import ConvergenceError, NoEquilibrium, SceneError
from capbem.rough.gw import COLUMNS, Exponential, Gaussian, direct_sum, statistical_sum
from capbem.rough.family import build_family, kelvin_parameter
from capbem.rough.laws import TABULATED, Summit, family_law, make_law

__all__ = ["RoughCurve", "rough_curve", "rough_force", "law_for", "build_laws"]

_CACHE = {}
_FAMILIES = {}  # (law, tol) -> the LawFamily over the Kelvin parameter
_MAX_RADII = 16
#: A tabulated law needed at this many distinct Kelvin parameters (humidities, radii, moduli) or more comes
#: from one LawFamily (capbem.rough.family) instead of a table per summit. A family over the humidity example's
#: range costs about as much as 25 one-summit tables (docs/rough.md), and serves any Kelvin parameter in it after.
FAMILY_FROM = 12
#: With a store, a family is built over at least these Kelvin parameters and reference approaches (C / h_K up to
#: 100), so that it serves later runs: about 99 % RH to 5 % RH on a 1 um silica summit.
STORE_RANGE, STORE_REACH = (1e-4, 0.15), 0.1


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
    return build_laws([(name, summit, c_max)], tol=tol)[(name, summit)]


def _build(tol, name, summit, c_max):
    """One law (a task: it may run in another process); a failure names the law and its summit."""
    try:
        return name, summit, make_law(name, summit, c_max, tol=tol)
    except (NoEquilibrium, ConvergenceError) as exc:
        raise type(exc)(f"the {name} table of the summit of radius {summit.radius:.6g} m at the Kelvin pressure "
                        f"{summit.laplace_pressure:.6g} Pa (E* = {summit.reduced_modulus:.6g} Pa): {exc}") from None


def build_laws(needs, map_tasks=None, tol=1e-6, store=None):
    """{(name, Summit): law} for every (name, Summit, c_max [m]) of ``needs``, each covering its largest c_max.

    Laws in the cache that reach are reused; the missing tables are built
    through ``map_tasks`` (module docstring; None: here, one after another)
    over a range grown by half again, so that nearby requests reuse them.
    ``store`` (``load(name, tol)`` -> LawFamily or None, ``save(name, tol,
    family)``; :class:`capbem.apps.roughout.TableStore` keeps them in a
    directory) holds the families over the Kelvin parameter between runs.
    """
    reach = {}
    for name, summit, c_max in needs:
        reach[name, summit] = max(reach.get((name, summit), -math.inf), c_max)
    laws = _family_laws(reach, map_tasks, tol, store)
    todo = []
    for (name, summit), c_max in reach.items():
        if (name, summit) in laws:
            continue
        law = _CACHE.get((name, summit, tol))
        if law is None or law.c_max < c_max:
            todo.append((name, summit, c_max + 0.5 * abs(c_max) + 1e-12))
    tables = [p for p in todo if p[0] in TABULATED] if map_tasks is not None else []
    built = [_build(tol, *p) for p in todo if p not in tables]
    built += list(map_tasks(_build, tol, tables)) if tables else []
    for name, summit, law in built:
        _CACHE[name, summit, tol] = law
    return {key: laws[key] if key in laws else _CACHE[key + (tol,)] for key in reach}


def _family_laws(reach, map_tasks, tol, store):
    """{(name, Summit): law} of the tabulated laws that a family serves.

    That is every law a family of this process or of the store covers, and
    otherwise those needed at FAMILY_FROM or more Kelvin parameters (any, with a store).

    One LawFamily per law serves them all: this process's, else the store's,
    else one built over the union of the need (reference approach up to half
    again), the family it grows from and, with a store, STORE_RANGE and
    STORE_REACH. A family built is saved to the store.
    """
    out = {}
    for name in TABULATED:
        mine = {s: c for (n, s), c in reach.items() if n == name}
        if not mine:
            continue
        scaled = {s: kelvin_parameter(*s.paper(), s.cos_theta) for s in mine}
        need = {s: (m, max(mine[s] / s.length, 0.0) / l2) for s, (m, l2) in scaled.items()}
        held = [f for f in (_FAMILIES.get((name, tol)),) if f is not None]
        family = _covering(held, need.values())
        if family is None and store is not None:  # the store is read only when this process has no family that serves
            held += [f for f in (store.load(name, tol),) if f is not None]
            family = _covering(held, need.values())
        if family is None:
            if store is None and len({m for m, _ in scaled.values()}) < FAMILY_FROM:
                continue
            family = _grown(name, tol, store, need.values(), held, map_tasks)
        _FAMILIES[name, tol] = family
        out.update({(name, s): family_law(name, s, family) for s in mine})
    return out


def _covering(families, need):
    """The first of the families that covers every (Kelvin parameter, reference approach) of need, or None."""
    return next((f for f in families if all(f.covers(m, c) for m, c in need)), None)


def _grown(name, tol, store, need, held, map_tasks):
    """The family built over the need and the families ``held`` it grows from (:func:`_family_laws`), saved to the store."""
    lo, hi = min(m for m, _ in need), max(m for m, _ in need)
    cap = 1.5 * max(c for _, c in need) + 1e-12
    ranges = [(f.m_lo, f.m_hi, f.grid.c_cap) for f in held] + ([(*STORE_RANGE, STORE_REACH)] if store else [])
    for f_lo, f_hi, f_cap in ranges:
        lo, hi, cap = min(lo, f_lo), max(hi, f_hi), max(cap, f_cap)
    t0 = time.perf_counter()
    try:
        family = build_family(name == "exact", lo, hi, cap, tol, map_tasks)
    except (NoEquilibrium, ConvergenceError) as exc:
        raise type(exc)(f"the {name} law over the Kelvin parameter m in [{lo:.6g}, {hi:.6g}]: {exc}") from None
    family.seconds = time.perf_counter() - t0
    if store is not None:
        store.save(name, tol, family)
    return family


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
        if names != ("dry",):  # the other laws are of the meniscus: dropping them unasked would hide them
            raise SceneError(f"with effects.meniscus = false only the dry law applies: surface.laws = "
                             f"{list(names)} asks for more; give laws = [\"dry\"]", key="surface.laws",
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

    path = Path(surf.file)
    if not path.is_file() or path.stat().st_size == 0:  # else the readers say "not found", "no physical size"
        why = "is a directory" if path.is_dir() else "does not exist" if not path.exists() else "is empty"
        raise error(f"cannot read the topography {surf.file!r}: it {why}; give the path of a height map file")
    try:
        heights, dx, dy = read_topography(surf.file)
    except ImportError:
        raise error("reading a topography needs SurfaceTopography: pip install 'capbem[topography]'") from None
    except Exception as exc:  # noqa: BLE001 - the reader's own message, whatever its type
        raise error(f"cannot read the topography {surf.file!r}: {type(exc).__name__}: {exc}") from None
    try:
        z, radii = find_summits(heights, dx, dy, surf.lowpass)
    except ValueError as exc:
        raise error(f"{surf.file}: {exc}") from None
    if z.size == 0:
        raise error(f"{surf.file}: no summits found (no point above its 8 neighbours)")
    return z, bin_radii(radii, surf.radius_bins)


def _warnings(rows, d):
    if all(not np.any(r.force) and not np.any(r.contacting) and not np.any(r.bridged) for r in rows):
        return (f"no summit touches or bridges anywhere in separation [{d[0]:.6g}, {d[-1]:.6g}] m: the curve "
                "is zero; move the range closer (smaller separations)",)
    return ()


@dataclass(frozen=True)
class _Plan:
    """What a scene's curve needs: its summits (a height distribution, or heights and radii) and its laws."""

    dist: object
    heights: object
    radii: object
    needs: tuple  # (law, Summit, c_max [m]) per table


def _plan(scene):
    surf = scene.surface
    lo, names = surf.separations[0], _law_names(scene)
    if surf.kind in ("gaussian", "exponential"):
        dist = Gaussian(surf.height_std) if surf.kind == "gaussian" else Exponential(surf.height_std)
        summit = _summit(scene, surf.asperity_radius)
        reach = max(dist.support(lo)[1] - lo, dist.reach())
        return _Plan(dist, None, None, tuple((n, summit, reach) for n in names))
    z, radii = _summit_list(scene)
    distinct = np.unique(radii)
    if len(distinct) > _MAX_RADII:
        raise SceneError(f"{len(distinct)} distinct summit radii: each needs its own table, at most "
                         f"{_MAX_RADII} are built (round the radii)", key=f"surface.{surf.kind}", source=scene.source)
    reach = float(np.max(z)) - lo
    return _Plan(None, z, radii, tuple((n, _summit(scene, float(r)), reach) for n in names for r in distinct))


def _curve(scene, plan, laws, t0):
    surf = scene.surface
    d = np.linspace(*surf.separations)
    rows, info = [], {}
    for name in _law_names(scene):
        mine = {s.radius: laws[n, s] for n, s, _ in plan.needs if n == name}
        if plan.dist is not None:
            count = surf.asperity_density * surf.nominal_area
            rows.append(statistical_sum(next(iter(mine.values())), plan.dist, count, surf.asperity_density, d))
        else:
            count = len(plan.heights)
            rows.append(direct_sum(mine, plan.heights, plan.radii, count / surf.nominal_area, d))
        info[name] = _law_info(next(iter(mine.values())), rows[-1])
    return RoughCurve(scene, tuple(rows), info, _warnings(rows, d), time.perf_counter() - t0, int(count))


def rough_curve(scene, map_tasks=None, store=None):
    """The force-separation curve of a [surface] scene: a RoughCurve with one RoughRows per law.

    ``map_tasks`` runs the table builds (module docstring; None: here, serially),
    ``store`` keeps the law families (:func:`build_laws`).
    """
    t0 = time.perf_counter()
    plan = _plan(scene)
    return _curve(scene, plan, build_laws(plan.needs, map_tasks, store=store), t0)


def _law_info(law, rows):
    table = getattr(law, "table", None)
    return {"table_error": law.error, "quadrature_error": rows.quadrature_error,
            "table_nodes": table.nodes if table else 0, "table_midpoints": table.midpoints if table else 0,
            "table_seconds": getattr(law, "seconds", 0.0), "c_lo": law.c_lo, "c_contact": law.c_contact,
            **_family_info(table, getattr(law, "family", None))}


def _family_info(table, family):
    if family is None:
        return {"table_kind": "summit" if table else "closed_form"}
    return {"table_kind": "kelvin_family", "family_nodes": len(family.nodes), "family_m_range": [family.m_lo, family.m_hi],
            "family_seconds": family.seconds, "family_error": family.error}


def rough_force(scene, map_tasks=None, store=None):
    """The totals at the one separation of a [load] separation scene (a one-row RoughCurve per law)."""
    return rough_curve(scene, map_tasks, store)
