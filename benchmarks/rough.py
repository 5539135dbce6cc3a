"""Timings of the rough-surface model (issue 15): the table builds and a 100-point curve over 1e6 summits.

`python benchmarks/rough.py` prints a Markdown table (one run each; the curve times are with the tables built).
"""

import time

import numpy as np

from capbem.api.rough import law_for, rough_curve
from capbem.rough.gw import Gaussian, direct_sum, statistical_sum
from capbem.scene.scene import load_scene


def main():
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
    print("| step | time [s] |\n|---|---|")
    for name, t in rows:
        print(f"| {name} | {t:.2f} |")


if __name__ == "__main__":
    main()
