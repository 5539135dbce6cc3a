"""Regenerate the regime maps of docs/regimes.md.

    python benchmarks/regimes.py                 # every map in examples/maps/, resumable by the same code
    python benchmarks/regimes.py --force         # recompute from scratch
    python benchmarks/regimes.py --time n1_QK    # wall time serially and with 2 workers

Each scene examples/maps/<name>.toml gives docs/regimes/<name>.csv and .png;
then the numbers quoted in docs/regimes.md are printed: per map row the load
range where the simplified F_a and P0 are within 1 % of the exact ones, the
1 % crossing on the fine n = 1 cut, the pull-off range, and the trends of the
exact and simplified P0 and F_a in Q for n = 1, 2, 3 (the qualitative check).
"""

import argparse
from collections import Counter
import concurrent.futures as cf
import filecmp
import math
import multiprocessing
import os
import sys
import tempfile
import time

import numpy as np

from capbem.apps.plots.mapplot import plot_map
from capbem.apps.maps import read_map, run_map, stable_solution, with_outer_deformation
from capbem.model.problem import Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.scene.scene import load_scene

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = os.path.join(ROOT, "examples", "maps")
OUT = os.path.join(ROOT, "docs", "regimes")
TITLES = {"QK": "n = {n}, V = 1e-4", "QV": "n = {n}, K = 1e-4", "pulloff_KV": "pull-off, n = {n}",
          "Q_cut": "n = {n}, K = V = 1e-4"}


def _names():
    return sorted(f[:-5] for f in os.listdir(SCENES) if f.endswith(".toml"))


def _title(name):
    n, kind = name.split("_", 1)
    return f"{name}: " + TITLES.get(kind, "").format(n=n[1:])


def build(name, workers, force):
    scene = load_scene(os.path.join(SCENES, name + ".toml"))
    csv_path = os.path.join(OUT, name + ".csv")
    t0 = time.perf_counter()
    res = run_map(scene, csv_path, workers=workers, resume=not force, force=force)
    plot_map(scene, read_map(csv_path)[1], os.path.join(OUT, name + ".png"), title=_title(name))
    print(f"{name}: {res.total} points, {res.computed} computed in {time.perf_counter() - t0:.0f} s, "
          f"failed {dict(res.failed)}", flush=True)


def _table(name):
    scene = load_scene(os.path.join(SCENES, name + ".toml"))
    rows = read_map(os.path.join(OUT, name + ".csv"))[1]
    xq, yq = scene.map.x.quantity, scene.map.y.quantity
    return scene, xq, yq, rows


def _intervals(qs, ok):
    """Maximal runs of consecutive True as (lo, hi) pairs."""
    out, start, last = [], None, None
    for q, flag in zip(qs + [None], ok + [False]):
        if flag and start is None:
            start = q
        if not flag and start is not None:
            out.append((start, last))
            start = None
        last = q
    return out


def summary_map(name):
    scene, xq, yq, rows = _table(name)
    failed = [r for r in rows if r["status"] != "ok"]
    kinds = Counter(r["status"] for r in failed)
    print(f"\n{name}: {len(rows)} points, {len(failed)} with a failure ({dict(kinds) or 'none'})")
    print(f"| {yq} | first Q solved | F_a < 1 % | F_a < 10 % | P0 < 1 % | P0 < 10 % | max F_a diff | max P0 diff |")
    print("|---" * 8 + "|")
    fmt = lambda iv: ", ".join(f"[{a:.3g}, {b:.3g}]" for a, b in iv) or "none"  # noqa: E731
    for y in scene.map.y.values():
        line = sorted((r for r in rows if float(r[yq]) == y), key=lambda r: float(r[xq]))
        qs = [float(r[xq]) for r in line]
        fa = [float(r["fa_rel_diff"]) if r["fa_rel_diff"] else math.nan for r in line]
        p0 = [float(r["p0_rel_diff"]) if r["p0_rel_diff"] else math.nan for r in line]
        first = next((f"{q:.3g}" for q, v in zip(qs, fa) if math.isfinite(v)), "-")
        cells = [fmt(_intervals(qs, [v < lev for v in vals])) for vals in (fa, p0) for lev in (0.01, 0.1)]
        cells = [cells[0], cells[1], cells[2], cells[3]]
        top = [f"{np.nanmax(v):.3g}" if np.isfinite(v).any() else "-" for v in (fa, p0)]
        print(f"| {y:.3g} | {first} | " + " | ".join(cells + top) + " |")


def _crossings(qs, vals, level=0.01):
    """Q where log(val) crosses log(level), linear interpolation between grid points."""
    out = []
    for (q0, v0), (q1, v1) in zip(zip(qs, vals), zip(qs[1:], vals[1:])):
        if v0 > 0 and v1 > 0 and (v0 - level) * (v1 - level) < 0:
            t = (math.log(level) - math.log(v0)) / (math.log(v1) - math.log(v0))
            out.append(q0 + t * (q1 - q0))
    return out


def summary_cut(name):
    scene, xq, _, rows = _table(name)
    rows = sorted(rows, key=lambda r: float(r[xq]))
    qs = [float(r[xq]) for r in rows]
    print(f"\n{name}: {len(rows)} points; first solved Q = "
          f"{next(float(r[xq]) for r in rows if r['fa_rel_diff']):.4g}")
    two_pi_k = 2 * math.pi * scene.liquid.surface_tension
    for rec in scene.map.record:
        vals = [float(r[rec]) if r[rec] else math.nan for r in rows]
        for level in (0.01, 0.1):
            cross = ", ".join(f"{q:.4g} ({q / two_pi_k:.2f} x 2 pi K)" for q in _crossings(qs, vals, level))
            print(f"  {rec}: {level:.0%} crossings at Q = {cross or 'none'}")
        print(f"  {rec}: min {np.nanmin(vals):.3g} at Q = {qs[int(np.nanargmin(vals))]:.4g}; "
              f"max {np.nanmax(vals):.3g}")
        print("  " + " ".join(f"{q:.3g}:{v:.3g}" for q, v in zip(qs, vals)))


def summary_pulloff(name):
    scene, xq, yq, rows = _table(name)
    vals = {(float(r[xq]), float(r[yq])): float(r["pulloff_over_2pik"]) for r in rows if r["pulloff_over_2pik"]}
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"\n{name}: {len(vals)} of {len(rows)} points; |pull-off|/(2 pi K) from {min(vals.values()):.3f} "
          f"to {max(vals.values()):.3f}; failures {len(failed)}")
    ks, vs = scene.map.x.values(), scene.map.y.values()
    print("| V \\ K | " + " | ".join(f"{k:.2g}" for k in ks) + " |")
    print("|---" * (len(ks) + 1) + "|")
    for v in vs:
        print(f"| {v:.2g} | " + " | ".join(f"{vals[(k, v)]:.3f}" if (k, v) in vals else "-" for k in ks) + " |")


def _trend_point(args):
    n, q = args
    p = Problem(PowerProfile(n, 1.0), "Q", q, K=1e-4, V=1e-4, numerics=Numerics(tol=1e-6))
    out = []
    for on in (True, False):
        try:
            s = stable_solution(with_outer_deformation(p, on))
            out += [s.p0, s.fa]
        except Exception:  # beyond either pull-off
            out += [math.nan, math.nan]
    return n, q, out


def trends(workers):
    """Exact and simplified P0(Q), F_a(Q) at K = V = 1e-4 for n = 1, 2, 3."""
    loads = {1: np.linspace(-4e-4, 4e-3, 9), 2: np.linspace(-3e-3, 1.2e-2, 9), 3: np.linspace(-6e-3, 2.4e-2, 9)}
    tasks = [(n, float(q)) for n, qs in loads.items() for q in qs]
    with cf.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as ex:
        res = list(ex.map(_trend_point, tasks))
    print("\ntrends at K = V = 1e-4 (exact | simplified)")
    for n in loads:
        print(f"n = {n}\n| Q | P0 exact | P0 simplified | F_a exact | F_a simplified |\n|---|---|---|---|---|")
        for m, q, (pe, fe, ps, fs) in res:
            if m == n:
                print(f"| {q:.3g} | {pe:.4g} | {ps:.4g} | {fe:.4g} | {fs:.4g} |")


def timing(name):
    """Wall time of one map serially and with 2 workers; the two CSVs must be identical."""
    scene = load_scene(os.path.join(SCENES, name + ".toml"))
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for workers in (1, 2):
            path = os.path.join(tmp, f"w{workers}.csv")
            t0 = time.perf_counter()
            run_map(scene, path, workers=workers)
            print(f"{name}: {len(scene.map.x.values()) * len(scene.map.y.values())} points, "
                  f"workers = {workers}: {time.perf_counter() - t0:.1f} s wall", flush=True)
            paths.append(path)
        print("identical CSVs:", filecmp.cmp(*paths, shallow=False))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("names", nargs="*", help="maps to build (default: all in examples/maps)")
    p.add_argument("--workers", type=int, default=os.cpu_count())
    p.add_argument("--force", action="store_true", help="recompute instead of resuming")
    p.add_argument("--time", metavar="NAME", help="time one map serially and with 2 workers")
    p.add_argument("--summary-only", action="store_true")
    args = p.parse_args(argv)
    if args.time:
        timing(args.time)
        return 0
    names = args.names or _names()
    os.makedirs(OUT, exist_ok=True)
    if not args.summary_only:
        for name in names:
            build(name, args.workers, args.force)
    for name in names:
        kind = name.split("_", 1)[1]
        {"QK": summary_map, "QV": summary_map, "Q_cut": summary_cut, "pulloff_KV": summary_pulloff}[kind](name)
    if not args.names:
        trends(args.workers)
    return 0


if __name__ == "__main__":
    sys.exit(main())
