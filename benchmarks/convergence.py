"""Convergence study of the ring BEM: what the weighted basis and the grading buy.

Plain script: python benchmarks/convergence.py  (prints Markdown tables)

1. The operator on the Hertz load p = sqrt(1 - r^2) with unweighted rings:
   a uniform mesh is limited by the square-root edge, a graded one is not,
   and the weighted basis is exact (Johnson 1985, eqs. 3.41-3.42).
2. The dry exact sphere (Segedin 1957): geometric convergence in the degree.
3. A thin meniscus (n = 1, K = V = 1e-4, alpha = 0.3, gamma = 0.935): rings
   graded toward the meniscus edge against a single ring, error against the
   corrected series (capbem.analytic) per unknown.
"""

import math
import sys
import time

import numpy as np

from capbem.series import equilibria as analytic
from capbem.equilibrium.newton import Evaluator, solve_state
from capbem.bem.mesh import RingMesh, contact_mesh, uniform_mesh
from capbem.bem.basis import RingBasis
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile, SphereProfile
from capbem.equilibrium.ladder import initial_state, solve_at


def hertz_u(r):
    ro = np.maximum(r, 1.0)
    outer = np.pi / 2 * ((2 - ro ** 2) * np.arcsin(1 / ro) + np.sqrt(ro ** 2 - 1))
    return np.where(r <= 1, np.pi ** 2 * (2 - r ** 2) / 4, outer)


def slope(x, y):
    return -np.polyfit(np.log(x), np.log(y), 1)[0]


def operator_table():
    radii = np.array([0.0, 0.25, 0.5, 0.9, 0.999, 1.0, 1.001, 1.5, 4.0])
    ns = [8, 16, 32, 64, 128]
    print("### Operator, Hertz load, unweighted rings (max relative displacement error)\n")
    print("| degree | mesh | " + " | ".join(f"N={n}" for n in ns) + " | order |")
    print("|---|---|" + "---|" * len(ns) + "---|")
    for deg, power in ((0, 1.0), (0, 2.0), (2, 1.0), (2, 7 / 3)):
        errs = []
        for n in ns:
            mesh = uniform_mesh(n) if power == 1.0 else RingMesh(tuple(1 - (1 - np.linspace(0, 1, n + 1)) ** power))
            b = RingBasis(mesh, deg, weighted=False)
            c = b.fit(lambda r: np.sqrt(np.clip(1 - r * r, 0, None)))
            errs.append(np.max(np.abs(b.displacement_matrix(radii) @ c - hertz_u(radii))) / hertz_u(0.0))
        kind = "uniform" if power == 1.0 else f"graded (power {power:.3g})"
        print(f"| {deg} | {kind} | " + " | ".join(f"{e:.1e}" for e in errs) + f" | {slope(ns, errs):.2f} |")
    b = RingBasis(uniform_mesh(1), 0, weighted=True)
    c = b.fit(lambda r: np.sqrt(1 - r * r))
    e = np.max(np.abs(b.displacement_matrix(radii) @ c - hertz_u(radii))) / hertz_u(0.0)
    print(f"| 0 | weighted, 1 ring | {e:.1e} (exact) | | | | | - |\n")


def sphere_table():
    R, a = 1.0, 0.6
    L = math.log((R + a) / (R - a))
    c_ref, q_ref = a / 2 * L, ((a * a + R * R) / 2 * L - a * R) / math.pi
    print("### Dry exact sphere, a/R = 0.6 (Segedin 1957), relative error of c and q\n")
    print("| degree | rings | error |\n|---|---|---|")
    for d in (2, 4, 6, 8, 10, 12):
        prob = Problem(SphereProfile(R), "alpha", a, effects=Effects(meniscus=False), numerics=Numerics(degree=d))
        s = solve_at(prob, (a, 0.0, 0.0), check=False, stability=False)
        print(f"| {d} | {s.rings} | {max(abs(s.c / c_ref - 1), abs(s.q / q_ref - 1)):.1e} |")
    print()


def grading_table():
    n, K, V, alpha = 1, 1e-4, 1e-4, 0.3
    ref = analytic.solve_alpha(alpha, n, K, V)
    prob = Problem(PowerProfile(n), "alpha", alpha, K=K, V=V)
    a0, d0, p0 = initial_state(prob, alpha)
    delta = ref.beta / alpha - 1
    print(f"### Thin meniscus n = 1, alpha = {alpha}, gamma = {ref.gamma:.3f}: grading toward b pays\n")
    print("| mesh | rings | degree | unknowns | rel. error of Q | rel. error of P0 |\n|---|---|---|---|---|---|")
    for label, mk in (("1 ring", lambda: RingMesh((0.0, 1.0))), ("graded to b", lambda: contact_mesh(None, delta))):
        for deg in (4, 8, 12, 16):
            basis = RingBasis(mk(), deg)
            st = solve_state(prob, Evaluator(prob, basis), a0, d0, p0)
            r = st.response
            eq = abs(st.q - ref.Q) / (abs(r.q_dry) + abs(st.p0 * r.q_p))
            print(f"| {label} | {basis.mesh.rings} | {deg} | {basis.size + 1} | {eq:.1e} | {abs(st.p0 / ref.P0 - 1):.1e} |")
    print()


if __name__ == "__main__":
    t = time.perf_counter()
    operator_table()
    sphere_table()
    grading_table()
    print(f"_{time.perf_counter() - t:.1f} s on {sys.platform}, python benchmarks/convergence.py_")
