"""The quadrature rules of the ring kernels by degree: what each rule costs and how far it is from converged.

Plain script (not part of CI):

    python benchmarks/quadrature_rules.py [--repeat 5]

The basis takes its Gauss-Legendre points per panel and its tanh-sinh step from
``capbem.bem.basis._RULES`` by polynomial degree, and the points of the two rules
on the stretch at a log singularity (-ln-weight Gauss and Gauss-Legendre,
``kernels._log_stretch``) from ``basis._stretch_points``. For each candidate rule
(its stretch the basis' own unless the label names one), each degree and meshes
graded to delta = 0.3, 1e-2, 1e-4, this prints the largest deviation of the
kernels from the same kernels under a much finer rule (72 Gauss points,
tanh-sinh step 1/36 to |t| = 4.5, 72 points on the stretch), relative to the largest
entry: the collocation matrix, the displacement midway between the collocation
points, and the three meniscus terms of ``annulus_terms``. A rule whose row
stays at rounding (a few 1e-15) is converged for that degree. A second table
gives the time of one collocation matrix and one ``annulus_terms`` call under
each rule (median of ``--repeat`` runs, warm JIT).
"""

import argparse
import timeit

import numpy as np

from capbem.bem import kernels
from capbem.bem.basis import RingBasis, _stretch_points, _stretch_rule
from capbem.bem.mesh import contact_mesh
from capbem.calculus.quadrature import gauss_legendre, tanh_sinh

FINE = (72, 1.0 / 36.0, 4.5, 72)
# (Gauss points, tanh-sinh step, tanh-sinh range, stretch points; None: the basis' _stretch_points): the rules
# of capbem.bem.basis._RULES (tanh-sinh to |t| = 3.4), the one rule of sessions 1-4 (20 points, step 1/12 to
# |t| = 4.5, every degree above 8), one coarser than the lowest (12 points, step 1/8), and the lowest with
# fewer points on the stretch (degree + 4, at least 10)
CANDIDATES = [(20, 1.0 / 12.0, 4.5, None), (12, 1.0 / 8.0, 3.4, None), (14, 1.0 / 8.0, 3.4, None),
              (14, 1.0 / 8.0, 3.4, "d+4"), (16, 1.0 / 10.0, 3.4, None), (20, 1.0 / 12.0, 3.4, None),
              (24, 1.0 / 14.0, 3.4, None), (28, 1.0 / 16.0, 3.4, None), (32, 1.0 / 18.0, 3.4, None),
              (36, 1.0 / 20.0, 3.4, None), (44, 1.0 / 24.0, 3.4, None)]
DELTAS = (0.3, 1e-2, 1e-4)
DEGREES = (2, 4, 6, 8, 12, 16, 20, 24, 28, 30, 32, 36, 40)


def _label(rule):
    n, h, tmax, stretch = rule
    return f"GL {n}, h 1/{round(1 / h)}, t {tmax}" + ("" if stretch is None else f", stretch {stretch}")


def _stretch(rule, deg):
    """The stretch rule (two rows) of ``rule`` at degree ``deg``."""
    points = rule[3]
    points = _stretch_points(deg) if points is None else max(10, deg + 4) if points == "d+4" else points
    return _stretch_rule(points)


def _kernels(basis, rule, delta):
    """The kernels of ``basis`` under ``rule`` (see CANDIDATES)."""
    gx, gw = gauss_legendre(rule[0])
    dx, dw = tanh_sinh(rule[1], rule[2])
    e, deg, mode = basis.mesh.array(), basis.degree, basis.mode
    lx, lw = _stretch(rule, deg)
    pts = np.append(basis.collocation_points(), 1.0)
    mid = 0.5 * (pts[1:] + pts[:-1])
    row, recip, self_int = kernels.annulus_terms(mode, e, deg, 1.0 + delta, gx, gw, dx, dw, lx, lw, 1.0)
    return (kernels.influence_matrix(pts, mode, e, deg, gx, gw, lx, lw, 1.0),
            kernels.influence_matrix(mid, mode, e, deg, gx, gw, lx, lw, 1.0), row, recip, np.array([self_int]))


def deviation_table():
    lines = ["| delta | degree | " + " | ".join(_label(r) for r in CANDIDATES) + " |",
             "|---|---|" + "---|" * len(CANDIDATES)]
    for delta in DELTAS:
        mesh = contact_mesh(None, delta, origin_layers=6)
        for deg in DEGREES:
            basis = RingBasis(mesh, deg, weighted=True)
            ref = _kernels(basis, FINE, delta)
            cells = []
            for rule in CANDIDATES:
                got = _kernels(basis, rule, delta)
                cells.append(max(float(np.max(np.abs(g - r)) / np.max(np.abs(r))) for g, r in zip(got, ref)))
            lines.append(f"| {delta:g} | {deg} | " + " | ".join(f"{c:.0e}" for c in cells) + " |")
    return "\n".join(lines)


def time_table(repeat):
    lines = ["| delta | degree | rings | rule | collocation matrix [us] | annulus_terms [us] |",
             "|---|---|---|---|---|---|"]
    for delta in (0.3, 1e-2):
        mesh = contact_mesh(None, delta, origin_layers=0)
        for deg in (2, 6):
            basis = RingBasis(mesh, deg, weighted=True)
            pts = np.append(basis.collocation_points(), 1.0)
            e = mesh.array()
            for rule in CANDIDATES[:1] + CANDIDATES[2:5]:
                gx, gw = gauss_legendre(rule[0])
                dx, dw = tanh_sinh(rule[1], rule[2])
                lx, lw = _stretch(rule, deg)

                def matrix():
                    return kernels.influence_matrix(pts, 1, e, deg, gx, gw, lx, lw, 1.0)

                def annulus():
                    return kernels.annulus_terms(1, e, deg, 1.0 + delta, gx, gw, dx, dw, lx, lw, 1.0)

                matrix(), annulus()
                t_m = np.median(timeit.repeat(matrix, number=50, repeat=repeat)) / 50
                t_a = np.median(timeit.repeat(annulus, number=500, repeat=repeat)) / 500
                lines.append(f"| {delta:g} | {deg} | {mesh.rings} | {_label(rule)} | {1e6 * t_m:.0f} | "
                             f"{1e6 * t_a:.1f} |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"### Deviation from a much finer rule ({_label(FINE)}), relative to the largest entry\n")
    print(deviation_table())
    print("\n### Time per call (median, warm JIT)\n")
    print(time_table(args.repeat))


if __name__ == "__main__":
    main()
