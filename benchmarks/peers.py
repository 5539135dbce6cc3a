"""capbem against FFT half-space solvers on the same problems: time and error against one reference.

    python benchmarks/peers.py [--repeat 3] [--budget 120] [--full]

Peers (``pip install '.[peers]'``), each skipped with a note when missing:

* ContactMechanics (PyPI ``contactmechanics``): a free (non-periodic) FFT
  half-space with constrained conjugate gradients, displacement-controlled.
* tamaas: a periodic FFT half-space (Polonsky-Keer-Rey).

Problems:

1. Dry Hertz: a paraboloid R = 1, E* = 1; a = sqrt(R d), F = (4/3) E* sqrt(R) d**1.5,
   p_max = 3F / (2 pi a**2) (Johnson 1985, 4.22-4.23). ContactMechanics: the load
   at penetration d = 0.01; tamaas: the RMS nodal pressure error at the Hertz
   load, in a cell 10 contact radii wide; capbem: load, penetration and peak
   pressure at the Hertz radius.
2. The Maugis-Dugdale sphere at lambda = 0.3, 1, 3, at the approach of Maugis'
   contact radius A = 3 (his eqs. 6.17 and sec. 6; the load is 0.79, 0.66, 0.56
   of the Hertz term A**3 there, so little cancels). capbem: its fixed
   Laplace pressure mode (the meniscus at P0 is a Dugdale zone, sigma0 = P0,
   range h_K; capbem/reference/maugis.py), under approach control (every
   equilibrium at that approach) and at the contact radius. tamaas:
   MaugisAdhesionFunctional on PolonskyKeerRey, gap primal, mean-gap control,
   in a cell 32 Maugis lengths wide, its approach freed of the periodic images
   (tests/tamaas_cells.py). Error: the load at the approach, relative. Reference:
   the Adhesion package's MaugisDugdale (Pastewka, Sanner); without it capbem's
   own closed form; capbem at tol 1e-12 is checked against it.

The ratio table gives, per peer run, its time over capbem's at equal accuracy
(capbem's coarsest tolerance whose error is at most the peer's) and its error
over capbem's at equal time (capbem's most accurate run within the peer's time).
A tamaas grid whose first solve exceeds ``--budget`` seconds is not run for the
other lambdas (said in the output); ``--full`` runs them all, ``--grids 64 128`` others.
capbem errors below 1e-16 count as 1e-16 in the ratios.
"""

import argparse
import math
import os
import sys
import time

import numpy as np


class Run(tuple):
    """One timed run: (problem, solver, seconds, error, tol); tol is None for a peer, else capbem's tolerance."""

    def __new__(cls, problem, solver, seconds, error, tol=None):
        return super().__new__(cls, (problem, solver, seconds, error, tol))


R, ES, D = 1.0, 1.0, 0.01
TOLS = (1e-4, 1e-6, 1e-8, 1e-10)
LAMBDAS = (0.3, 1.0, 3.0)
MD_GRIDS = (256, 512, 1024)
APPROACH = "approach control, every equilibrium at c"  # the capbem runs the MD ratios use: tamaas' control
A_STATE, CELL, K_MD = 3.0, 32.0, 1e-4  # Maugis' contact radius, tamaas cell side (Maugis lengths), capbem K


def _median_time(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return out, float(np.median(times))


# ------------------------------------------------------------------ dry Hertz


def hertz_contactmechanics(repeat, grids=(32, 64, 128, 256)):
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
        rows.append(Run("Hertz", f"ContactMechanics free FFT {n}x{n} (load at d)"
                     + ("" if force is not None else " (did not converge)"), t, err))
    return rows


def hertz_tamaas(repeat, grids=(64, 128, 256)):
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
        rows.append(Run("Hertz", f"tamaas {tamaas.__version__} periodic FFT {n}x{n} (pressure, RMS)", t, err))
    return rows


def hertz_capbem(repeat):
    from capbem.model.problem import Effects, Numerics, Problem
    from capbem.model.profiles import PowerProfile
    from capbem.api.run import bem_solutions

    f_hertz = 4.0 / 3.0 * ES * np.sqrt(R) * D ** 1.5
    a = np.sqrt(R * D)
    rows = []
    for tol in TOLS:
        # capbem units: p* = pi E*, so its load is F / (pi E*); f = r^2 / (2R)
        prob = Problem(PowerProfile(1, 1.0 / (2 * R)), "alpha", a, effects=Effects(meniscus=False),
                       numerics=Numerics(tol=tol))
        bem_solutions(prob)  # warm the JIT and the caches before timing
        sol, t = _median_time(lambda: bem_solutions(prob)[0], repeat)
        err = max(abs(sol.q * np.pi * ES / f_hertz - 1), abs(sol.c / D - 1))
        st = sol.state
        peak = float(st.operator.pressure(st.response, 0.0, np.array([0.0]))[0]) * np.pi * ES
        err = max(err, abs(peak / (3.0 * f_hertz / (2.0 * np.pi * a * a)) - 1))
        rows.append(Run("Hertz", f"capbem BEM, tol {tol:.0e} (load, penetration, peak pressure)", t, err, tol))
    return rows


# ------------------------------------------------------------------ Maugis-Dugdale


def adhesion_md():
    """Adhesion's MaugisDugdale.load_and_displacement, or None when it cannot be imported."""
    try:
        from Adhesion.ReferenceSolutions.MaugisDugdale import load_and_displacement
    except ImportError:
        return None
    return load_and_displacement


class MDCase:
    """The Maugis-Dugdale sphere at parameter lam in capbem's paper units (f = r**2: R = 1/2, E* = 1/pi)."""

    R, E = 0.5, 1.0 / math.pi

    def __init__(self, lam):
        from capbem.reference import maugis as ref

        self.lam, self.K = lam, K_MD
        self.P0 = lam / ref.maugis_scales(2 * K_MD, 1.0)[0]  # lambda is linear in sigma0
        _, self.length, self.force, self.approach = ref.maugis_scales(2 * K_MD, self.P0)
        self.a = A_STATE * self.length
        self.h = 2 * K_MD / self.P0  # the Kelvin gap, the Dugdale range
        self.q, self.c = self.reference_at_radius(self.a)

    def reference_at_radius(self, a):
        """(load, approach) at contact radius a: the Adhesion package, else capbem's closed form."""
        adhesion = adhesion_md()
        if adhesion is None:
            from capbem.reference.maugis import md_paper

            q, c, _ = md_paper(a, K=self.K, P0=self.P0)
            return q, c
        P, d = adhesion(a, self.R, self.E, 2 * self.K, self.P0)
        return float(P), float(d)

    def reference_load(self, c):
        """The reference load at approach c (the contact-radius root near A_STATE, where c(a) rises)."""
        from capbem.calculus.roots import find_root

        a = find_root(lambda x: self.reference_at_radius(x)[1] - c, 0.8 * self.a, 1.25 * self.a)
        return self.reference_at_radius(a)[0]

    def problem(self, control, tol):
        from capbem.model.problem import Numerics, Problem
        from capbem.model.profiles import PowerProfile

        value = self.c if control == "C" else self.a
        return Problem(PowerProfile(1), control, value, K=self.K, P0=self.P0, numerics=Numerics(tol=tol))


def md_capbem_solve(case, control, tol):
    """(load, approach) of capbem: every equilibrium at the approach (C) or the solve at the radius (alpha)."""
    from capbem.equilibrium.approach import equilibria_at_approach
    from capbem.api.run import bem_solutions

    prob = case.problem(control, tol)
    if control == "C":
        (sol,) = [s for s in equilibria_at_approach(prob, samples=30) if s.a > 0]
    else:
        (sol,) = bem_solutions(prob)
    return sol.q, sol.c


def md_capbem(case, repeat):
    rows = []
    for control, what in (("C", APPROACH), ("alpha", "at the contact radius")):
        for tol in TOLS:
            (q, c), t = _median_time(lambda: md_capbem_solve(case, control, tol), repeat)
            err = abs(q / case.q - 1)
            if control == "alpha":
                err = max(err, abs(c / case.c - 1))
            rows.append(Run(f"MD lambda {case.lam:g}", f"capbem BEM, tol {tol:.0e} ({what})", t, err, tol))
    return rows


def md_reference_check(case):
    """(capbem at tol 1e-12, capbem's closed form) against the reference: largest relative load/approach difference."""
    from capbem.reference.maugis import md_paper

    q, c = md_capbem_solve(case, "alpha", 1e-12)
    qm, cm, _ = md_paper(case.a, K=case.K, P0=case.P0)
    diffs = max(abs(q / case.q - 1), abs(c / case.c - 1)), max(abs(qm / case.q - 1), abs(cm / case.c - 1))
    assert max(diffs) < 1e-9, f"the MD reference and capbem disagree at lambda {case.lam}: {diffs}"
    return diffs


def md_tamaas(case, n, repeat):
    """(time, error) of one tamaas solve at the case's approach on an n x n grid."""
    from tamaas_cells import BumpCell, image_free_approach, madelung

    size = CELL * case.length
    c_mean = case.c + madelung() * case.q / (math.pi * case.E * size)  # the cell's approach for the same state

    def run():
        cell = BumpCell(n, size, [(size / 2, size / 2, 0.0)], case.R, case.E, case.P0, case.h, tol=1e-8)
        return cell.solve(-c_mean)

    force, t = _median_time(run, repeat)
    c = image_free_approach(c_mean, force, size, case.E)
    return t, abs(force / case.reference_load(c) - 1)


def md_tamaas_rows(cases, repeat, budget, full, grids=MD_GRIDS):
    """tamaas at each grid and lambda; a grid whose first solve (at lambda = 1) overruns the budget stops there."""
    import tamaas

    rows, notes = [], []
    order = sorted(cases, key=lambda c: abs(math.log(c.lam)))  # lambda = 1 first: the one measured at every grid
    for n in grids:
        first = None
        for case in order:
            if first is not None and first > budget and not full:
                notes.append(f"tamaas {n}x{n} at lambda {case.lam:g} not run: one {n}x{n} solve took {first:.0f} s "
                             f"(lambda {order[0].lam:g}) > --budget {budget:g} s; --full runs it")
                continue
            t, err = md_tamaas(case, n, repeat if n <= 256 else 1)
            first = t if first is None else first
            rows.append(Run(f"MD lambda {case.lam:g}", f"tamaas {tamaas.__version__} periodic FFT {n}x{n} (Maugis "
                         "functional, load at c)", t, err))
    return rows, notes


def md_rows(repeat, budget, full, grids=MD_GRIDS):
    """capbem and tamaas on the Maugis-Dugdale sphere, and the reference's own check."""
    cases = [MDCase(lam) for lam in LAMBDAS]
    md_capbem_solve(cases[0], "alpha", 1e-6)  # warm the JIT before timing
    rows, notes = [], []
    for case in cases:
        rows += md_capbem(case, repeat)
    if adhesion_md() is not None:
        ref = "Adhesion's MaugisDugdale.load_and_displacement"
    else:
        ref = "capbem.reference.maugis (Adhesion cannot be imported: pip install '.[peers]')"
    checks = ", ".join("{:.1e} and {:.1e} at lambda {:g}".format(*md_reference_check(c), c.lam) for c in cases)
    notes.append(f"MD reference: {ref}; capbem's BEM at tol 1e-12 and capbem.reference.maugis (closed form) "
                 f"differ from it by {checks}: errors below these are the reference's own")
    try:
        more, skipped = md_tamaas_rows(cases, repeat, budget, full, grids)
        rows += more
        notes += skipped
    except ImportError as exc:
        notes.append(f"tamaas skipped on the MD sphere: {exc}; pip install '.[peers]'")
    return rows, notes


# ------------------------------------------------------------------ the tables


def ratio_rows(rows):
    """Per peer run: time ratio at equal accuracy and error ratio at equal time, against capbem's runs.

    On the MD problems capbem's approach-control runs count (tamaas' control); rows run from coarse to fine tol.
    """
    out = []
    for problem, name, t, err, tol in rows:
        if tol is not None:
            continue
        mine = [r for r in rows if r[0] == problem and r[4] is not None and (APPROACH in r[1] or problem == "Hertz")]
        beats = [r for r in mine if r[3] <= err]
        equal_acc = f"tol {beats[0][4]:.0e}: {t / beats[0][2]:.3g}" if beats else "none beats it"
        within = [r for r in mine if r[2] <= t]
        best = min(within, key=lambda r: r[3]) if within else min(mine, key=lambda r: r[2])
        note = "" if within else " (capbem's fastest run is slower)"
        equal_time = f"tol {best[4]:.0e}: {err / max(best[3], 1e-16):.2g}{note}"
        out.append((problem, name, equal_acc, equal_time))
    return out


def peer_table(repeat=5, maugis=False, budget=120.0, full=False, grids=MD_GRIDS):
    """The Markdown tables: every run, then the peer/capbem ratios; skipped peers are noted."""
    rows, notes = hertz_capbem(repeat), []
    for name, fn in (("contactmechanics", hertz_contactmechanics), ("tamaas", hertz_tamaas)):
        try:
            rows += fn(repeat)
        except ImportError as exc:
            notes.append(f"{name} skipped: {exc}; pip install '.[peers]'")
    if maugis:
        more, md_notes = md_rows(repeat, budget, full, grids)
        rows, notes = rows + more, notes + md_notes
    lines = ["| problem | solver | time [s] | relative error |", "|---|---|---|---|"]
    lines += [f"| {p} | {name} | {t:.4g} | {e:.1e} |" for p, name, t, e, _ in rows]
    lines += ["", "| problem | peer run | time / capbem's at equal accuracy (capbem's coarsest tol that beats it) "
              "| error / capbem's at equal time (capbem's best run within the peer's time) |", "|---|---|---|---|"]
    lines += [f"| {p} | {name} | {a} | {b} |" for p, name, a, b in ratio_rows(rows)]
    return "\n".join(lines + [""] + notes)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--budget", type=float, default=120.0, help="seconds one tamaas solve may take per grid")
    ap.add_argument("--full", action="store_true", help="run every tamaas grid at every lambda")
    ap.add_argument("--grids", type=int, nargs="+", default=list(MD_GRIDS), help="tamaas grids for the MD sphere")
    args = ap.parse_args()
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
    t0 = time.perf_counter()
    print(peer_table(args.repeat, maugis=True, budget=args.budget, full=args.full, grids=args.grids))
    print(f"\nwall time {time.perf_counter() - t0:.0f} s; machine: {os.cpu_count()} cores, python "
          f"{sys.version.split()[0]}")


if __name__ == "__main__":
    main()
