"""Time a 3-parameter BEM fit of a 500-point force-distance curve (issue 17 goal: <= 10 s warm).

    python benchmarks/fit.py [--runs 3] [--points 500]

The data are examples/fit_bridge.toml's own BEM approach curve (the truth of
benchmarks/make_fit_data.py) at ``--points`` positions from -800 nm to +15 nm, with its Gaussian
noise (sigma = 20 nN, seed 17); the fit starts from the scene (E* = 60 MPa, V = 1 fL) and
estimates reduced_modulus, volume and the offset (3 parameters; the baseline held at 0, the
data made without one), with no comparison fits. After one warm-up fit (numba compiled, caches
hot) it prints a Markdown table: the median and the spread of the wall time over ``--runs``
runs, the model evaluations, the time per evaluation, and the recovered values.
"""

import argparse
import pathlib
import statistics
import time

import numpy as np

import capbem
from capbem.apps.fit import MODEL_TOL, fit_scene
from capbem.apps.fitdata import FitData
from capbem.apps.fitmodels import curve_model

ROOT = pathlib.Path(__file__).resolve().parents[1]
TRUTH = {"reduced_modulus": 50e6, "volume": 1.2e-18, "offset": 3e-9}
SIGMA = 20e-9


def data(scene, points, seed=17):
    x = np.linspace(-800e-9, 15e-9, points)
    grid = FitData("curve", x, np.zeros_like(x), ("approach",) * points, "grid")
    y = curve_model(scene, grid, MODEL_TOL)(TRUTH) + np.random.default_rng(seed).normal(0.0, SIGMA, points)
    return FitData("curve", x, y, ("approach",) * points, f"synthetic, {points} points")


def one(scene, d):
    t0 = time.perf_counter()
    res = fit_scene(scene, d, ["reduced_modulus", "volume", "offset"], fix=("baseline",), comparisons=False)
    return res, time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--points", type=int, default=500)
    args = ap.parse_args(argv)
    scene = capbem.load_scene(ROOT / "examples" / "fit_bridge.toml")
    d = data(scene, args.points)
    one(scene, d)  # warm-up
    times, res = [], None
    for _ in range(args.runs):
        res, t = one(scene, d)
        times.append(t)
    med = statistics.median(times)
    evals = res["evaluations"]  # least_squares' nfev plus 3 per forward-difference Jacobian
    p = res["parameters"]
    print(f"| points | fitted | median wall time (s), {args.runs} runs | spread (s) | model evaluations | "
          "s per evaluation | E* (MPa) | V (fL) | offset (nm) |")
    print("|---|---|---|---|---|---|---|---|---|")
    print(f"| {args.points} | reduced_modulus, volume, offset | {med:.1f} | {min(times):.1f}-{max(times):.1f} | "
          f"{evals} | {med / evals:.2f} | {p['reduced_modulus']['value'] / 1e6:.3f} ± "
          f"{p['reduced_modulus']['stderr'] / 1e6:.3f} | {p['volume']['value'] * 1e18:.4f} ± "
          f"{p['volume']['stderr'] * 1e18:.4f} | {p['offset']['value'] * 1e9:.3f} ± {p['offset']['stderr'] * 1e9:.3f} |")


if __name__ == "__main__":
    main()
