"""Convergence study of a table (cubic spline) profile, independent of the solver's error estimate.

Plain script: python benchmarks/table_convergence.py  (prints Markdown tables; about two minutes)

The AFM tip of examples/afm_tip_smoothed.toml (a smoothing spline with a knot every 0.1 nm, load 0,
40 % RH) and a dry table of samples of a sphere; "before" is the solver of e581c85, reproduced by hiding the
profile's breakpoints (``Hidden``): no ring edges on the knots and one tanh-sinh rule across them.

1. The values at the example's contact radius on fixed meshes: the graded mesh of e581c85 refined
   (each ring split in 2, 4, 8) and the mesh with edges on the knots, by degree. The reference is the
   knot mesh split in 2 at degree 16; the knot mesh split in 4 checks it.
2. The error sources, each measured alone: the collocation across knots (table 1), the kernel
   quadrature at high degree, the rigid volume across knots, and the residual re-check.
3. The dry table of samples of a sphere against Sneddon's integrals of the same spline, by Gauss-Legendre
   in t (r = a sin t) on each piece between knots: a reference that shares nothing with the BEM; and
   with the mesh's cap on the knots lowered to 3, so that 8 stay inside rings (each level measured by the one before it too).
4. The example solved at each tolerance, before and after, against the reference root; and
   examples/table.toml (fixed volume) at its tol.
"""

import dataclasses
import math
import time

import numpy as np

from capbem.api.run import bem_solutions
from capbem.bem import kernels
from capbem.bem import mesh as mesh_module
from capbem.bem.basis import RingBasis, _stretch_points, _stretch_rule
from capbem.bem.mesh import RingMesh, contact_mesh
from capbem.bem.operator import contact_operator
from capbem.calculus.quadrature import gauss_legendre
from capbem.equilibrium.newton import Evaluator, solve_state
from capbem.equilibrium.residuals import check_residuals
from capbem.model import meniscus
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import TableProfile
from capbem.scene.scene import load_scene

EXAMPLE = "examples/afm_tip_smoothed.toml"
TABLE = "examples/table.toml"  # an exact spline through 42 rows, at fixed volume
DEGREES = (4, 6, 8, 12, 16, 20)
MAX_UNKNOWNS = 1200
SPHERE = 1.5  # the radius of the sampled sphere of table 3, in L


class Hidden:
    """A profile with its breakpoints hidden in ``where`` ("contact": (0, a), "meniscus": (a, b)): e581c85's view."""

    def __init__(self, profile, where=("contact", "meniscus")):
        self.profile, self.where = profile, where
        self.smooth_in_r2, self.r_max = profile.smooth_in_r2, profile.r_max

    def __call__(self, r):
        return self.profile(r)

    def derivative(self, r):
        return self.profile.derivative(r)

    def breakpoints(self, lo=0.0, hi=math.inf):
        region = "contact" if lo == 0.0 else "meniscus"
        return np.empty(0) if region in self.where else self.profile.breakpoints(lo, hi)

    @property
    def compiled(self):
        """The profile's compiled form, without its breaks where the meniscus hides them: the rigid volume
        then takes one tanh-sinh rule across the knots, as e581c85 did."""
        code = self.profile.compiled
        return code._replace(breaks=np.empty(0)) if "meniscus" in self.where else code


def split(mesh, m):
    e = mesh.array()
    return RingMesh(tuple(np.concatenate([[0.0], (e[:-1, None] + np.diff(e)[:, None] * np.arange(1, m + 1) / m).ravel()])))


def mesh_of(profile, a, b, knots, m=1):
    points = profile.breakpoints(0.0, a) / a if knots else ()
    return split(contact_mesh(None, b / a - 1.0, origin_layers=6, breakpoints=points), m)


def state(prob, mesh, degree, a, b, p0=None):
    start = meniscus.start(a, b, prob.P0 if p0 is None else p0)
    return solve_state(prob, Evaluator(prob, RingBasis(mesh, degree, weighted=True)), *start)


def q_scale(st):
    return abs(st.response.q_dry) + abs(st.p0 * st.response.q_p)


def reference_root(prob):
    """The root (a, b, c, F_a) on the knot mesh split in 2 at degree 16, and its change to the mesh split in 4."""
    s = bem_solutions(prob)[0]
    out = []
    for m in (2, 4):
        st = state(prob, mesh_of(prob.profile, s.a, s.b, True, m), 16, s.a, s.b, s.p0)
        out.append(np.array([st.a, st.b, st.c, st.fa, q_scale(st)]))
    return out[0], np.abs(out[1] - out[0]) / np.abs(out[0])


def fixed_radius_table(prob, ref):
    a, b = ref[0], ref[1]
    p = prob.replace(control="alpha", value=a)
    base = state(p, mesh_of(prob.profile, a, b, True, 2), 16, a, b)
    print(f"### 1. At a = {a:.10f} L (the reference root): relative error of q (of |q_dry| + |p0 q_p|) and c\n")
    print("| mesh | rings | " + " | ".join(f"degree {d}" for d in DEGREES) + " |")
    print("|---|---|" + "---|" * len(DEGREES))
    errors = {}
    for knots, m in ((False, 1), (False, 2), (False, 4), (False, 8), (True, 1), (True, 2), (True, 4)):
        mesh = mesh_of(prob.profile, a, b, knots, m)
        cells = []
        for d in DEGREES:
            if mesh.rings * (d + 1) > MAX_UNKNOWNS:
                cells.append("-")
                continue
            st = state(p, mesh, d, a, b)
            eq, ec = (st.q - base.q) / q_scale(base), st.c / base.c - 1
            errors[(knots, m, d)] = abs(eq)
            cells.append(f"{eq:+.1e} / {ec:+.1e}")
        label = ("edges on the knots" if knots else "graded (e581c85)") + (f", split {m}" if m > 1 else "")
        print(f"| {label} | {mesh.rings} | " + " | ".join(cells) + " |")
    rings = [mesh_of(prob.profile, a, b, False, m).rings for m in (1, 2, 4, 8)]
    h = -np.polyfit(np.log(rings), np.log([max(errors[(False, m, 8)], 1e-16) for m in (1, 2, 4, 8)]), 1)[0]
    deg = [d for d in DEGREES if (True, 1, d) in errors and d <= 12]
    p_fit = -np.polyfit(np.log(deg), np.log([errors[(True, 1, d)] for d in deg]), 1)[0]
    print(f"\nLog-log slopes of |error of q|: graded mesh at degree 8 against the rings, {h:.2f}; "
          f"edges on the knots against the degree ({deg[0]}-{deg[-1]}), {p_fit:.2f}.\n")


def kernel_quadrature_rows(prob, ref):
    mesh = mesh_of(prob.profile, ref[0], ref[1], False)
    rows = []
    for d in (16, 20, 24, 28, 32):
        pts = np.append(RingBasis(mesh, d).collocation_points(), 1.0)
        mats = []
        for n, stretch in ((20, _stretch_points(d)), (40, 2 * _stretch_points(d))):
            gx, gw = gauss_legendre(n)
            lx, lw = _stretch_rule(stretch)
            mats.append(kernels.influence_matrix(pts, 1, mesh.array(), d, gx, gw, lx, lw, 1.0))
        rows.append(f"{d}: {np.max(np.abs(mats[0] - mats[1])) / np.max(np.abs(mats[1])):.1e}")
    return rows


def volume_rows(prob, ref):
    """The rigid volume across the knots, its effect on a volume-controlled solve, and the residual re-check."""
    a, b = ref[0], ref[1]
    hidden = prob.replace(profile=Hidden(prob.profile, ("meniscus",)))
    v_exact, v_ts = meniscus.rigid_volume(prob, a, b), meniscus.rigid_volume(hidden, a, b)
    mesh = mesh_of(prob.profile, a, b, True)
    rh = state(prob.replace(control="alpha", value=a), mesh, 12, a, b)
    checks = [check_residuals(p.replace(control="alpha", value=a), rh)["volume"] for p in (hidden, prob)]
    vol = prob.replace(P0=None, V=rh.volume)
    moved = []
    for p in (hidden, vol):
        p = vol.replace(profile=p.profile, control="Q", value=0.0)
        moved.append(state(p, mesh, 12, a, b, rh.p0))
    shift = {k: abs(getattr(moved[0], k) / getattr(moved[1], k) - 1) for k in ("a", "b", "p0")}
    return (v_ts / v_exact - 1, shift, checks, prob.profile.breakpoints(a, b).size)


def sources_table(prob, ref):
    dv, shift, checks, knots = volume_rows(prob, ref)
    print("### 2. The error sources, each alone\n")
    print("| source | measured |\n|---|---|")
    print("| collocation of the contact equation with knots inside rings | table 1: graded mesh against edges on "
          "the knots at the same degree |")
    print("| kernel quadrature (20 Gauss points, tanh-sinh 1/12) against a rule twice as fine, by degree | "
          + ", ".join(kernel_quadrature_rows(prob, ref)) + " |")
    print(f"| rigid volume by tanh-sinh (step 1/12) across the {knots} knots in (a, b), relative | {dv:+.1e} |")
    print(f"| its effect on the same state at fixed volume (load 0, edges on the knots, degree 12) | "
          + ", ".join(f"{k} {v:.1e}" for k, v in shift.items()) + " |")
    print(f"| residual re-check, volume: one tanh-sinh (1/6) rule across the knots / piece by piece | "
          f"{checks[0]:.1e} / {checks[1]:.1e} |\n")


def sneddon(profile, a, points=30):
    """Sneddon (1965) with E* = 1/pi: c = a int f'(a sin t) dt, q = (2/pi) a**2 int sin**2 t f'(a sin t) dt, t in [0, pi/2]."""
    t = np.concatenate([[0.0], np.arcsin(profile.breakpoints(0.0, a) / a), [math.pi / 2]])
    x, w = gauss_legendre(points)
    tt = t[:-1, None] + np.diff(t)[:, None] * x[None, :]
    ww = np.diff(t)[:, None] * w[None, :]
    fp = profile.derivative(a * np.sin(tt))
    return a * float(np.sum(ww * fp)), 2.0 / math.pi * a * a * float(np.sum(ww * np.sin(tt) ** 2 * fp))


def dry_rows(profile, a, q_ref, c_ref, tol):
    """Cells (a, c: error / estimate; degree, rings) of the dry solve under Sneddon's load, before and after."""
    cells = []
    for prof in (Hidden(profile), profile):
        prob = Problem(prof, "Q", q_ref, effects=Effects(meniscus=False), numerics=Numerics(tol=tol))
        try:
            s = bem_solutions(prob)[0]
        except Exception as exc:  # the study reports a failure as the solver's own message
            cells.append([type(exc).__name__, "", ""])
            continue
        cells.append([f"{abs(s.a / a - 1):.1e} / {s.error_estimate['a']:.1e}",
                      f"{abs(s.c / c_ref - 1):.1e} / {s.error_estimate['c']:.1e}", f"{s.degree}, {s.rings}"])
    return cells


def dry_table():
    r = np.linspace(0.0, 1.0, 21)
    profile, a = TableProfile(tuple(r), tuple(SPHERE - np.sqrt(SPHERE ** 2 - r ** 2))), 0.6
    c_ref, q_ref = sneddon(profile, a)
    print(f"### 3. Dry table of a sphere (R = {SPHERE} L) at 21 rows, load = Sneddon's load at a = {a} "
          f"({profile.breakpoints(0, a).size} knots inside): error / estimate\n")
    print("| tol | before: a | before: c | after: a | after: c | after: degree, rings | 3 knots as edges: a | "
          "c |\n|---|---|---|---|---|---|---|---|")
    cap = mesh_module._MAX_BREAKPOINTS
    for tol in (1e-4, 1e-6, 1e-8, 1e-10):
        before, after = dry_rows(profile, a, q_ref, c_ref, tol)
        mesh_module._MAX_BREAKPOINTS = 3  # the cap of the mesh, lowered to leave 8 knots inside rings
        capped = dry_rows(profile, a, q_ref, c_ref, tol)[1]
        mesh_module._MAX_BREAKPOINTS = cap
        print(f"| {tol:g} | " + " | ".join(before[:2] + after + capped[:2]) + " |")
    print()


def example_table(scene, prob, ref, tols):
    names = ("a", "b", "c", "fa")
    print(f"### 4. {scene}, error / estimate against the reference root (F_a relative to its scale)\n")
    print("| tol | solver | " + " | ".join(names) + " | degree, rings | time |\n|---|---|" + "---|" * (len(names) + 2))
    for tol in tols:
        for label, prof in (("before", Hidden(prob.profile)), ("after", prob.profile)):
            p = prob.replace(profile=prof, numerics=dataclasses.replace(prob.numerics, tol=tol))
            contact_operator.cache_clear()  # each solve assembles its own operators (warm JIT)
            t0 = time.perf_counter()
            try:
                s = bem_solutions(p)[0]
            except Exception as exc:  # the study reports a failure as the solver's own message
                print(f"| {tol:g} | {label} | {type(exc).__name__}: {str(exc)[:60]}... | | | | | |")
                continue
            scales = dict(zip(("a", "b", "c", "fa"), (ref[0], ref[1], ref[2], s.error_scales()[5])))
            cells = [f"{abs(getattr(s, k) - v) / abs(scales[k]):.1e} / {s.error_estimate[k]:.1e}"
                     for k, v in zip(names, ref[:4])]
            print(f"| {tol:g} | {label} | " + " | ".join(cells) + f" | {s.degree}, {s.rings} | "
                  f"{time.perf_counter() - t0:.2f} s |")
    print()


def print_reference(scene, ref, spread):
    print(f"Reference root of {scene} (units of L = {load_scene(scene).scaling.length:.3g} m): a = {ref[0]:.13f}, "
          f"b = {ref[1]:.13f}, c = {ref[2]:.12e}, F_a = {ref[3]:.12e}; split in 4 against split in 2: "
          + ", ".join(f"{k} {v:.0e}" for k, v in zip(("a", "b", "c", "F_a"), spread)) + "\n")


def main():
    prob = load_scene(EXAMPLE).problem()
    ref, spread = reference_root(prob)
    print_reference(EXAMPLE, ref, spread)
    fixed_radius_table(prob, ref)
    sources_table(prob, ref)
    dry_table()
    example_table(EXAMPLE, prob, ref, (1e-4, 1e-6, 1e-8, 1e-10))
    table = load_scene(TABLE).problem()
    ref, spread = reference_root(table)
    print_reference(TABLE, ref, spread)
    example_table(TABLE, table, ref, (1e-6,))


if __name__ == "__main__":
    main()
