"""Time approach-retract force-distance curves (issue goal: a 200-point curve with its jumps <= 2 s warm).

    python benchmarks/force_distance.py [--runs 5] [--plots docs]

Runs the two example scenes through ``capbem.sweep`` after one warm-up run
(numba compiled, caches hot), checks each curve (rows, jumps, a finite
pull-off and dissipated work), and prints the Markdown table that
docs/force_distance.md shows: median and spread of the wall time over
``--runs`` runs on this machine. With ``--plots DIR`` it also writes the
figures of docs/force_distance.md (overwriting them).
"""

import argparse
import math
import pathlib
import statistics
import time

import capbem
from capbem.apps.plots.forceplot import plot_force_distance

ROOT = pathlib.Path(__file__).resolve().parents[1]
CASES = (("afm_force_distance.toml", "force_distance_afm.png"), ("bridge_volume.toml", "bridge_volume.png"))


def run(name):
    scene = capbem.load_scene(ROOT / "examples" / name)
    t0 = time.perf_counter()
    result = capbem.sweep(scene)
    return result, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--plots", type=pathlib.Path)
    args = ap.parse_args()
    print("| scene | rows | jumps | pull-off | dissipated work | median time [s] | min-max [s] |")
    print("|---|---|---|---|---|---|---|")
    for name, png in CASES:
        run(name)
        times, result = [], None
        for _ in range(args.runs):
            result, dt = run(name)
            times.append(dt)
        d = result.to_dict()
        assert d["pulloff"] is not None and math.isfinite(d["pulloff"]["q"]) and math.isfinite(d["dissipated_work"])
        unit = ("N", "J") if result.scene.units == "si" else ("", "")
        print(f"| `examples/{name}` | {len(d['curve'])} | {len(d['jumps'])} | {d['pulloff']['q']:.4g} {unit[0]} "
              f"| {d['dissipated_work']:.3g} {unit[1]} | {statistics.median(times):.2f} | "
              f"{min(times):.2f}-{max(times):.2f} |")
        if args.plots:
            plot_force_distance(result, args.plots / png, force=True)


if __name__ == "__main__":
    main()
