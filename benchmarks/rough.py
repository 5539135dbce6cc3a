"""Timings of the rough-surface model (issue 15): the table builds and a 100-point curve over 1e6 summits.

`python benchmarks/rough.py` prints a Markdown table (one run each; the curve times are with the tables built).
`python benchmarks/rough.py --humidity [--points N] [--workers W]` times the table builds of
examples/rough_humidity.toml (N humidities of its range; default all 18): one table per humidity, then the
family over the Kelvin parameter serially and on W local processes (default 2, capbem.apps.executors, as
`capbem sweep --workers W`; both must give the same nodes), its reuse by a sweep inside its range and by
another surface, and the store of `--tables DIR`; it prints the family's largest difference from the
one-humidity tables.
"""

import argparse
import os
import resource
import tempfile
import time
import tomllib

import numpy as np

import capbem.api.rough as rough_api
from capbem.api.rough import law_for, rough_curve
from capbem.api.rough_humidity import humidity_plans, humidity_tables
from capbem.apps.executors import results
from capbem.apps.roughout import TableStore, table_map
from capbem.rough.gw import Gaussian, direct_sum, statistical_sum
from capbem.scene.scene import Scene, load_scene


def curve_timings():
    scene = load_scene("examples/rough_separation.toml")
    surf = scene.surface
    rows = []
    t0 = time.perf_counter()
    curve = rough_curve(scene)
    rows.append(("first run of examples/rough_separation.toml (tables + 4 curves, 1e6 summits, 100 points)",
                 time.perf_counter() - t0))
    for law, info in curve.laws.items():
        if info["table_nodes"]:
            rows.append((f"table build, {law} ({info['table_nodes']} nodes + {info['table_midpoints']} check solves, "
                         f"error {info['table_error']:.2g})", info["table_seconds"]))
    t0 = time.perf_counter()
    rough_curve(scene)
    rows.append(("again, tables cached: 4 laws x 100 points, GW quadrature", time.perf_counter() - t0))
    from capbem.api.rough import _summit

    law = law_for("exact", _summit(scene, surf.asperity_radius), 8e-9 + 1e-9)
    d = np.linspace(-1e-9, 8e-9, 100)
    t0 = time.perf_counter()
    statistical_sum(law, Gaussian(1e-9), 1e6, 1e12, d)
    rows.append(("exact law, 100 points, GW quadrature over 1e6 summits", time.perf_counter() - t0))
    z = np.random.default_rng(1).normal(0.0, 1e-9, 1_000_000)
    t0 = time.perf_counter()
    direct_sum({1e-6: law}, z, np.full_like(z, 1e-6), 1e12, d)
    rows.append(("exact law, 100 points, direct sum over 1e6 listed summits", time.perf_counter() - t0))
    return rows


def _started(context, i):
    """A pool task that only loads what a table build loads: the workers' start-up."""
    import capbem.api.rough  # noqa: F401

    return os.getpid()


def _families():
    return dict(rough_api._FAMILIES)


def _same(a, b):
    """Two {key: LawFamily} with every node identical."""
    return a.keys() == b.keys() and all(
        np.array_equal(p.bridge, q.bridge) and np.array_equal(p.contact, q.contact)
        for k in a for p, q in zip(a[k].nodes, b[k].nodes))


def _difference(laws, own):
    """The largest |q_family - q_own| / max(|q_own|, |q_touch|) over the laws, on 401 approaches each."""
    worst = 0.0
    for key, mine in own.items():
        law = laws[key]
        c = np.linspace(max(law.c_lo, mine.c_lo), mine.c_max / 1.5, 401)
        q1, q2 = law.evaluate(c)[0], mine.evaluate(c)[0]
        scale = mine.table.q_scale * key[1].force_unit
        worst = max(worst, float(np.max(np.abs(q1 - q2) / np.maximum(np.abs(q2), scale))))
    return worst


def humidity_timings(points, workers):
    path = "examples/rough_humidity.toml"
    with open(path, "rb") as fh:
        raw = tomllib.load(fh)
    if points:
        raw["sweep"]["points"] = points
    scene = Scene.from_dict(raw, source=path)
    needs = [n for plan in humidity_plans(scene)[1] for n in plan.needs
             if n[0] in ("exact", "simplified")]
    cpu0, t0 = _cpu(), time.perf_counter()
    own = {(n, s): rough_api.make_law(n, s, c + 0.5 * abs(c) + 1e-12) for n, s, c in needs}
    rows = [(f"{len(own)} tables of {path}, one per humidity and law (the build before the Kelvin family)",
             time.perf_counter() - t0, _cpu() - cpu0)]
    runs = []
    for mapper in (None, table_map(workers=workers)):
        rough_api._CACHE.clear()
        rough_api._FAMILIES.clear()
        cpu0, t0 = _cpu(), time.perf_counter()
        laws = humidity_tables(scene, mapper)[2]
        runs.append((time.perf_counter() - t0, _cpu() - cpu0, _families(), laws))
    (t_s, c_s, ref, laws), (t_p, c_p, got, _) = runs
    nodes = ", ".join(f"{k[0]} {len(f.nodes)} nodes, error {f.error:.2g}" for k, f in ref.items())
    rows += [(f"the Kelvin family (exact, simplified) over its {len(scene.surface.humidity)} humidities, serial "
              f"({nodes})", t_s, c_s),
             (f"the same on {workers} local processes (identical nodes: {_same(ref, got)})", t_p, c_p)]
    built = {k: id(f) for k, f in rough_api._FAMILIES.items()}
    inside = Scene.from_dict(dict(raw, sweep=dict(raw["sweep"], range=[0.3, 0.6], points=7)), source=path)
    cpu0, t0 = _cpu(), time.perf_counter()
    humidity_tables(inside, None)
    rows.append(("then a sweep of 7 humidities inside the range (30-60 %): its laws from the families (rebuilt: "
                 f"{built != {k: id(f) for k, f in rough_api._FAMILIES.items()}})", time.perf_counter() - t0, _cpu() - cpu0))
    other = Scene.from_dict(dict(raw, surface=dict(raw["surface"], asperity_radius=0.5e-6)), source=path)
    cpu0, t0 = _cpu(), time.perf_counter()
    humidity_tables(other, None)
    rows.append(("then a surface of 0.5 um summits, same humidities: its laws from the families (grown over the new "
                 f"range: {built != {k: id(f) for k, f in rough_api._FAMILIES.items()}})", time.perf_counter() - t0, _cpu() - cpu0))
    with tempfile.TemporaryDirectory() as folder:
        for step in ("built over the store's range (--tables DIR)", "read back by a later run"):
            rough_api._FAMILIES.clear()
            cpu0, t0 = _cpu(), time.perf_counter()
            humidity_tables(scene, None, TableStore(folder))
            rows.append((f"the example's families {step}", time.perf_counter() - t0, _cpu() - cpu0))
    cpu0, t0 = _cpu(), time.perf_counter()
    list(results(_started, None, [(i,) for i in range(workers)], workers=workers))
    rows.append((f"{workers}-process pool start-up alone (spawn, import capbem)", time.perf_counter() - t0,
                 _cpu() - cpu0))
    return rows, (f"speed-up serial / {workers} workers (wall): {t_s / t_p:.2f}; family against the one-humidity "
                  f"tables: largest difference in q {_difference(laws, own):.2g} of max(|q|, |q_touch|)")


def _cpu():
    """CPU seconds of this process and of its finished children (the pool's workers, once it has shut down)."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--humidity", action="store_true", help="time the humidity example's table builds instead")
    ap.add_argument("--points", type=int, help="humidities of the example's range (default: its 18)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    load = os.getloadavg()[0]
    if args.humidity:
        rows, note = humidity_timings(args.points, args.workers)
        head, cells = "| step | wall [s] | CPU [s] |\n|---|---|---|", "| {} | {:.2f} | {:.2f} |"
    else:
        rows, note = curve_timings(), ""
        head, cells = "| step | time [s] |\n|---|---|", "| {} | {:.2f} |"
    print(f"load average {load:.2f} before, {os.getloadavg()[0]:.2f} after, on {os.cpu_count()} cores")
    print(head)
    for row in rows:
        print(cells.format(*row))
    if note:
        print(note)


if __name__ == "__main__":
    main()
