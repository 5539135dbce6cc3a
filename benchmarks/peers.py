"""The dry Hertz contact: capbem against an FFT-based half-space solver on a 2-D grid.

Peer: ContactMechanics (PyPI ``contactmechanics``; ``pip install '.[peers]'``),
a free (non-periodic) FFT half-space with constrained conjugate gradients.
Both solve a paraboloid R = 1, E* = 1 pressed to penetration d = 0.01, whose
Hertz answer is a = sqrt(R d), F = (4/3) E* sqrt(R) d^1.5 (Johnson 1985, 4.22-4.23).
The error is the relative error of the load (and, for capbem, of the
penetration at the Hertz contact radius).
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


def capbem_rows(repeat):
    from capbem.problem import Effects, Numerics, Problem
    from capbem.profiles import PowerProfile
    from capbem.solver import solve_at

    f_hertz = 4.0 / 3.0 * ES * np.sqrt(R) * D ** 1.5
    a = np.sqrt(R * D)
    rows = []
    for tol in (1e-6, 1e-10):
        # capbem units: p* = pi E*, so its load is F / (pi E*); f = r^2 / (2R)
        prob = Problem(PowerProfile(1, 1.0 / (2 * R)), "alpha", a, effects=Effects(meniscus=False),
                       numerics=Numerics(tol=tol))
        sol, t = _median_time(lambda: solve_at(prob, (a, 0.0, 0.0)), repeat)
        err = max(abs(sol.q * np.pi * ES / f_hertz - 1), abs(sol.c / D - 1))
        rows.append((f"capbem BEM, tol {tol:.0e}", t, err))
    return rows


def peer_table(repeat=5):
    rows = capbem_rows(repeat) + peer_rows(repeat)
    lines = ["| solver | time [s] | relative error of the load |", "|---|---|---|"]
    lines += [f"| {name} | {t:.4f} | {e:.1e} |" for name, t, e in rows]
    return "\n".join(lines)


if __name__ == "__main__":
    print(peer_table())
