"""The dry Hertz contact: capbem against FFT-based half-space solvers on a 2-D grid.

Peers (``pip install '.[peers]'``), each skipped with a note when missing:

* ContactMechanics (PyPI ``contactmechanics``): a free (non-periodic) FFT
  half-space with constrained conjugate gradients, displacement-controlled.
  Error: the load at penetration d = 0.01.
* tamaas: a periodic FFT half-space (Polonsky-Keer), load-controlled. Error:
  the RMS of the nodal pressure error against Hertz, relative, at the Hertz load
  of d = 0.01, in a cell 10 contact radii wide.

A paraboloid R = 1, E* = 1; the Hertz answer a = sqrt(R d),
F = (4/3) E* sqrt(R) d^1.5, p_max = 3F / (2 pi a^2) (Johnson 1985, 4.22-4.23).
capbem is measured both ways (load and penetration at the Hertz radius, and
peak pressure).
"""

import time

import numpy as np

R, ES, D = 1.0, 1.0, 0.01


def _median_time(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return out, float(np.median(times))


def peer_rows(repeat, grids=(32, 64, 128, 256)):
    import SurfaceTopography
    from ContactMechanics import FreeFFTElasticHalfSpace
    from ContactMechanics.Systems import NonSmoothContactSystem

    f_hertz = 4.0 / 3.0 * ES * np.sqrt(R) * D ** 1.5
    size = 10.0 * np.sqrt(R * D)  # the contact diameter is a fifth of the box
    rows = []
    for n in grids:
        def run():
            surf = SurfaceTopography.make_sphere(R, (n, n), (size, size), kind="paraboloid")
            system = NonSmoothContactSystem(FreeFFTElasticHalfSpace((n, n), ES, (size, size)), surf)
            res = system.minimize_proxy(offset=D, pentol=1e-10)
            return system.compute_normal_force() if res.success else None

        force, t = _median_time(run, max(1, repeat if n <= 128 else 1))
        err = abs(force / f_hertz - 1) if force is not None else float("nan")
        rows.append((f"ContactMechanics FFT {n}x{n}" + ("" if force is not None else " (did not converge)"), t, err))
    return rows


def tamaas_rows(repeat, grids=(64, 128, 256)):
    import tamaas

    tamaas.set_log_level(tamaas.LogLevel.error)
    force = 4.0 / 3.0 * ES * np.sqrt(R) * D ** 1.5
    a = np.sqrt(R * D)
    pmax = 3.0 * force / (2.0 * np.pi * a * a)
    size = 10.0 * a
    rows = []
    for n in grids:
        def run():
            model = tamaas.ModelFactory.createModel(tamaas.model_type.basic_2d, [size, size], [n, n])
            model.E, model.nu = ES, 0.0
            x = (np.arange(n) + 0.5) * size / n - size / 2
            X, Y = np.meshgrid(x, x, indexing="ij")
            tamaas.PolonskyKeerRey(model, -(X ** 2 + Y ** 2) / (2 * R), 1e-12).solve(force / size ** 2)
            hertz = pmax * np.sqrt(np.clip(1.0 - (X ** 2 + Y ** 2) / (a * a), 0.0, None))
            p = np.asarray(model.traction).reshape(n, n)
            return float(np.sqrt(np.sum((p - hertz) ** 2) / np.sum(hertz ** 2)))

        err, t = _median_time(run, max(1, repeat if n <= 128 else 1))
        rows.append((f"tamaas {tamaas.__version__} periodic FFT {n}x{n} (pressure, RMS)", t, err))
    return rows


def capbem_rows(repeat):
    from capbem.model.problem import Effects, Numerics, Problem
    from capbem.model.profiles import PowerProfile
    from capbem.equilibrium.ladder import solve_at

    f_hertz = 4.0 / 3.0 * ES * np.sqrt(R) * D ** 1.5
    a = np.sqrt(R * D)
    rows = []
    for tol in (1e-6, 1e-10):
        # capbem units: p* = pi E*, so its load is F / (pi E*); f = r^2 / (2R)
        prob = Problem(PowerProfile(1, 1.0 / (2 * R)), "alpha", a, effects=Effects(meniscus=False),
                       numerics=Numerics(tol=tol))
        sol, t = _median_time(lambda: solve_at(prob, (a, 0.0, 0.0)), repeat)
        err = max(abs(sol.q * np.pi * ES / f_hertz - 1), abs(sol.c / D - 1))
        st = sol.state
        peak = float(st.operator.pressure(st.response, 0.0, np.array([0.0]))[0]) * np.pi * ES
        err = max(err, abs(peak / (3.0 * f_hertz / (2.0 * np.pi * a * a)) - 1))
        rows.append((f"capbem BEM, tol {tol:.0e} (load, penetration, peak pressure)", t, err))
    return rows


def peer_table(repeat=5):
    rows, notes = capbem_rows(repeat), []
    for name, fn in (("contactmechanics", peer_rows), ("tamaas", tamaas_rows)):
        try:
            rows += fn(repeat)
        except ImportError as exc:
            notes.append(f"{name} skipped: {exc}")
    lines = ["| solver | time [s] | relative error |", "|---|---|---|"]
    lines += [f"| {name} | {t:.4f} | {e:.1e} |" for name, t, e in rows]
    return "\n".join(lines + [""] + notes)


if __name__ == "__main__":
    print(peer_table())
