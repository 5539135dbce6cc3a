"""What the kernel's elliptic integrals cost, branch by branch, and how accurate they are.

Plain script (not part of CI, about 20 s):

    python benchmarks/special_functions.py [--repeat 5]

For m1 = 1 - m in the ranges of each branch of ``capbem.bem.elliptic`` (the log
series below m1 = 0.2, the Landen step above it) it times K (``ellipk_m1``),
E (``ellipe_m1``) and E - m1 K (``_e_minus_m1k``) in a compiled loop over 1000
values (median of --repeat runs of 1000 passes, in ns per call), and gives the
largest relative error against scipy (``ellipkm1``; E - m1 K = m m1 R_D(0, 1, m1)/3
with ``elliprd``, DLMF 19.25.1). It then times one assembly of the collocation
matrix (``RingBasis.displacement_matrix`` at the collocation points) for three
meshes, the work the kernels spend most of their K evaluations on. Prints
Markdown tables.
"""

import argparse
import time

import numpy as np
from numba import njit
from scipy import special

from capbem.bem import elliptic
from capbem.bem.basis import RingBasis
from capbem.bem.mesh import contact_mesh

RANGES = ((1e-12, 1e-8), (1e-4, 1e-2), (1e-2, 0.2), (0.2, 0.5), (0.5, 1.0))


@njit
def _loop(which, m1s, passes):
    """Sum K (which 0), E (1) or E - m1 K (2) over m1s, ``passes`` times (the branch predicts perfectly)."""
    s = 0.0
    for _ in range(passes):
        for m1 in m1s:
            if which == 0:
                s += elliptic.ellipk_m1(m1)
            elif which == 1:
                s += elliptic.ellipe_m1(1.0 - m1, m1)
            else:
                s += elliptic._e_minus_m1k(1.0 - m1, m1)
    return s


def _ns(which, m1s, repeat, passes=1000):
    _loop(which, m1s, 1)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        _loop(which, m1s, passes)
        times.append(time.perf_counter() - t)
    return float(np.median(times)) / (passes * m1s.size) * 1e9


def _errors(m1s):
    m = 1.0 - m1s
    ref_d = m * m1s * special.elliprd(0.0, 1.0, m1s) / 3.0
    k = np.array([elliptic.ellipk_m1(x) for x in m1s])
    e = np.array([elliptic.ellipe_m1(y, x) for x, y in zip(m1s, m)])
    d = np.array([elliptic._e_minus_m1k(y, x) for x, y in zip(m1s, m)])
    pos = ref_d > 0
    return (np.max(np.abs(k / special.ellipkm1(m1s) - 1.0)),
            np.max(np.abs(e / (m1s * special.ellipkm1(m1s) + ref_d) - 1.0)),
            np.max(np.abs(d[pos] / ref_d[pos] - 1.0)))


def function_table(repeat):
    rng = np.random.default_rng(0)
    lines = ["| m1 | K [ns] | E [ns] | E - m1 K [ns] | K rel. error | E rel. error | E - m1 K rel. error |",
             "|---|---|---|---|---|---|---|"]
    for lo, hi in RANGES:
        m1s = np.exp(rng.uniform(np.log(lo), np.log(hi), 1000))
        times = [_ns(which, m1s, repeat) for which in (0, 1, 2)]
        errs = _errors(m1s)
        lines.append(f"| {lo:g} ... {hi:g} | " + " | ".join(f"{t:.0f}" for t in times) + " | "
                     + " | ".join(f"{e:.1e}" for e in errs) + " |")
    return lines


def assembly_table(repeat):
    lines = ["| mesh (delta) | rings | degree | unknowns | assembly [ms] |", "|---|---|---|---|---|"]
    for delta, degree in ((0.36, 6), (0.05, 6), (1e-3, 4)):
        basis = RingBasis(contact_mesh(None, delta), degree, True)
        pts = np.append(basis.collocation_points(), 1.0)
        basis.displacement_matrix(pts)
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            for _ in range(20):
                basis.displacement_matrix(pts)
            times.append((time.perf_counter() - t) / 20)
        lines.append(f"| {delta:g} | {basis.mesh.rings} | {degree} | {basis.size} | "
                     f"{float(np.median(times)) * 1e3:.3f} |")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print("\n".join(function_table(args.repeat)))
    print()
    print("\n".join(assembly_table(args.repeat)))


if __name__ == "__main__":
    main()
