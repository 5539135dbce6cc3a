"""The pull-off of a rough surface against relative humidity: [surface] with [sweep] quantity = "relative_humidity".

At each humidity of the sweep (its ``range``, ``points``, ``spacing``) the scene is
rebuilt with that humidity (:meth:`capbem.scene.scene.Scene.with_values`, the
quantity-sweep machinery), its force-separation curve is computed over
``sweep.separation`` with ``separation_points`` points (as :func:`capbem.api.rough.rough_curve`
does; each law's table is built once per summit radius and humidity, all of them
first and through one ``map_tasks`` so that they can run in parallel, and cached),
and a row records each law's most tensile force there, its separation, the
Kelvin gap h_K = 2 sigma cos(theta) / p0 and the flooded fraction at that
separation (h_kelvin_ok: h_K at least the molecular size
:data:`capbem.api.quantity_sweep.MOLECULAR_SIZE`). A minimum on an end of the separation range is flagged
(``at_range_end``): the true pull-off may lie outside it.
"""

from dataclasses import dataclass
import time

import numpy as np

from capbem.api.quantity_sweep import MOLECULAR_SIZE
from capbem.errors import SceneError

__all__ = ["RoughHumidity", "rough_humidity", "humidity_tables", "humidity_plans", "HUMIDITY_COLUMNS"]

#: The CSV columns of a rough humidity sweep, SI (pull-off force tensile negative, N).
HUMIDITY_COLUMNS = ("law", "relative_humidity", "h_kelvin", "h_kelvin_ok", "pulloff", "separation", "at_range_end",
                    "flooded_fraction", "table_error")


@dataclass(frozen=True)
class RoughHumidity:
    """Rows (law, RH, h_K, h_K >= MOLECULAR_SIZE, pull-off, its separation, at_range_end, flooded fraction, table error) and facts."""

    scene: object
    rows: tuple
    warnings: tuple
    seconds: float
    summits: int

    def table(self):
        return list(HUMIDITY_COLUMNS), [list(r) for r in self.rows]

    def laws(self):
        return tuple(dict.fromkeys(r[0] for r in self.rows))

    def series(self, law):
        """(RH, h_K, pull-off, separation) arrays of one law."""
        rows = [r for r in self.rows if r[0] == law]
        return tuple(np.array([r[i] for r in rows], dtype=float) for i in (1, 2, 4, 5))

    def to_dict(self):
        names, rows = self.table()
        return {"kind": "rough_humidity", "summits": self.summits, "warnings": list(self.warnings),
                "columns": names, "rows": rows, "seconds": self.seconds}


def _row(curve_rows, law_info, rh, h_k):
    i = int(np.argmin(curve_rows.force))
    f = float(curve_rows.force[i])
    end = i in (0, len(curve_rows.force) - 1) and f < 0
    d = float(curve_rows.separation[i]) if f < 0 else float("nan")
    return (curve_rows.law, rh, h_k, bool(h_k >= MOLECULAR_SIZE), min(f, 0.0), d, bool(end),
            float(curve_rows.flooded_fraction[i]), float(law_info["table_error"]))


def humidity_tables(scene, map_tasks=None, store=None):
    """(scenes, plans, laws): the scene at each humidity, what its curve needs, and every law of the sweep.

    All the tables are built here, through one ``map_tasks`` (:mod:`capbem.api.rough`; None: serially);
    each tabulated law is one family over the Kelvin parameter when one is at hand or there are
    ``capbem.api.rough.FAMILY_FROM`` humidities or more.
    """
    from capbem.api.rough import build_laws

    points, plans = humidity_plans(scene)
    return points, plans, build_laws([n for plan in plans for n in plan.needs], map_tasks, store=store)


def humidity_plans(scene):
    """(scenes, plans): the scene at each humidity of the sweep and what its curve needs (no table is built)."""
    from capbem.api.rough import _plan

    liq = scene.liquid
    if liq is None or not scene.effects.meniscus or liq.control != "relative_humidity":
        raise SceneError("a humidity sweep of a [surface] needs [liquid] with relative_humidity (the Kelvin "
                         "control) and the meniscus on", key="sweep.quantity", source=scene.source)
    points = [scene.with_values({"relative_humidity": rh}, blame="sweep.range") for rh in scene.surface.humidity]
    return points, [_plan(point) for point in points]


def rough_humidity(scene, map_tasks=None, store=None):
    """The pull-off of every law of a [surface] scene at each humidity of its sweep: a RoughHumidity.

    The tables of every humidity are built first (:func:`humidity_tables`), then each curve is summed.
    """
    from capbem.api.rough import _curve

    t0 = time.perf_counter()
    points, plans, laws = humidity_tables(scene, map_tasks, store)
    rows, warnings, count, at_end = [], [], 0, {}
    for rh, point, plan in zip(scene.surface.humidity, points, plans):
        curve = _curve(point, plan, laws, time.perf_counter())
        count = curve.summits
        h_k = 2.0 * point.liquid.surface_tension * point.liquid.cos_theta / point.liquid.laplace_pressure
        warnings += [f"at RH = {rh:.6g}: {w}" for w in curve.warnings]
        for r in curve.rows:
            rows.append(_row(r, curve.laws[r.law], float(rh), h_k))
            if rows[-1][6]:
                at_end.setdefault(r.law, []).append(float(rh))
    for law, rhs in at_end.items():
        why = (" (expected: the rigid law has no elastic repulsion, its force only grows with the approach)"
               if law == "rigid" else ": widen the range")
        warnings.append(f"the {law} law's most tensile force lies at an end of sweep.separation at {len(rhs)} of "
                        f"{len(scene.surface.humidity)} humidities (RH {rhs[0]:.3g} to {rhs[-1]:.3g}){why}")
    rows.sort(key=lambda r: (scene.surface.laws.index(r[0]) if r[0] in scene.surface.laws else 0, r[1]))
    return RoughHumidity(scene, tuple(rows), tuple(warnings), time.perf_counter() - t0, count)
