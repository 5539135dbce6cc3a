"""How much work the solves of issue #16's goals do: evaluations of the meniscus equations and assemblies.

Plain script (not part of CI, a few seconds):

    python benchmarks/solve_work.py

For the cases of ``benchmarks/accuracy_vs_time.py`` (one solve at tol 1e-6, a load control, a
100-point curve; n = 2, K = V = 1e-4) it counts, from empty operator caches, the affine evaluations
of the meniscus equations (the contact responses that ``newton_kernel.newton_run`` reports, by degree), the operators assembled
(``ContactOperator`` built, by degree), the Newton solves (``newton.solve_state``) and the rigid-gap
evaluations of the simplified starts (the rigid volume or Laplace pressure inside
``meniscus.simplified_geometry``). These counts, unlike times, do not depend on the machine's speed.
Prints a Markdown table.

A second table (``--kernels``, about a minute more) gives the share of each work's time spent inside
the compiled kernels: every numba dispatcher called from Python, timed around the call
(dispatch included), over ``--repeat`` runs of the work. The rest is Python around them: the share is
the most that compiling that Python could save, a ratio that moves less with the machine's speed than
the times do.
"""

import argparse
import collections
import os
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))

import accuracy_vs_time as cases  # noqa: E402

from capbem.bem import operator  # noqa: E402
from capbem.equilibrium import ladder, newton_kernel  # noqa: E402
from capbem.model import meniscus  # noqa: E402

CASES = (("one solve at tol 1e-6 (alpha = 0.13)", lambda: cases._solve_radius(1e-6, fresh=True)),
         ("load control with every root (Q = 0)", cases._load_control),
         ("100-point curve with its pull-off", cases._curve))


def counted(fn):
    """(evaluations by degree, assemblies by degree, Newton solves, rigid-gap evaluations of the starts) of
    one call of fn."""
    evals, assemblies, solves, rigid = collections.Counter(), collections.Counter(), [0], [0]
    run, build, solve_state = newton_kernel.newton_run, operator.ContactOperator.__init__, ladder.solve_state
    start, volume, pressure = meniscus.simplified_geometry, meniscus.rigid_volume, meniscus.rigid_laplace_pressure
    inside = [False]

    def counting_run(op, *args):
        out = run(op, *args)
        evals[op[8]] += out[8]  # op[8]: the degree; out[8]: the evaluations the kernel made
        return out

    def counting_build(self, basis):
        assemblies[basis.degree] += 1
        build(self, basis)

    def counting_solve(*args, **kwargs):
        solves[0] += 1
        return solve_state(*args, **kwargs)

    def counting_start(*args, **kwargs):
        inside[0] = True
        try:
            return start(*args, **kwargs)
        finally:
            inside[0] = False

    def counted_rigid(f):
        def g(*args, **kwargs):
            rigid[0] += inside[0]
            return f(*args, **kwargs)
        return g

    newton_kernel.newton_run, operator.ContactOperator.__init__ = counting_run, counting_build
    ladder.solve_state = counting_solve
    meniscus.simplified_geometry = counting_start
    meniscus.rigid_volume, meniscus.rigid_laplace_pressure = counted_rigid(volume), counted_rigid(pressure)
    try:
        cases._fresh_operators()
        fn()
    finally:
        newton_kernel.newton_run, operator.ContactOperator.__init__ = run, build
        ladder.solve_state = solve_state
        meniscus.simplified_geometry, meniscus.rigid_volume, meniscus.rigid_laplace_pressure = start, volume, pressure
    return evals, assemblies, solves[0], rigid[0]


def _by_degree(counter):
    return ", ".join(f"{d}: {n}" for d, n in sorted(counter.items()))


KERNEL_CASES = (("one solve at tol 1e-6, operators fresh", lambda: cases._solve_radius(1e-6, fresh=True)),
                ("the same, operators cached", lambda: cases._solve_radius(1e-6, fresh=False)),
                ("the same at tol 1e-3, operators fresh", lambda: cases._solve_radius(1e-3, fresh=True)),
                ("the same at tol 1e-10, operators fresh", lambda: cases._solve_radius(1e-10, fresh=True))) + CASES[1:]


def _dispatchers():
    """(module, name, dispatcher) of every numba dispatcher that the modules calling kernels hold (a name
    imported into a module is its own entry: the call looks it up there)."""
    from numba.core.registry import CPUDispatcher

    from capbem.bem import basis, elliptic, kernels, linalg
    from capbem.equilibrium import steps
    from capbem.model import shape

    modules = (basis, elliptic, kernels, linalg, operator, shape, meniscus, newton_kernel, steps)
    return [(m, name, f) for m in modules for name, f in vars(m).items() if isinstance(f, CPUDispatcher)]


def kernel_share(fn, repeat):
    """(median seconds of fn, median seconds inside compiled kernels) over ``repeat`` runs."""
    inside = [0.0]

    def timed(f):
        def call(*args, **kwargs):
            t = time.perf_counter()
            try:
                return f(*args, **kwargs)
            finally:
                inside[0] += time.perf_counter() - t
        return call

    held = _dispatchers()
    totals, kernels = [], []
    for m, name, f in held:
        setattr(m, name, timed(f))
    try:
        for _ in range(repeat):
            inside[0] = 0.0
            t = time.perf_counter()
            fn()
            totals.append(time.perf_counter() - t)
            kernels.append(inside[0])
    finally:
        for m, name, f in held:
            setattr(m, name, f)
    order = sorted(range(repeat), key=totals.__getitem__)
    mid = order[repeat // 2]  # the median run, and its own kernel time
    return totals[mid], kernels[mid]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kernels", action="store_true", help="also the share of the time inside compiled kernels")
    ap.add_argument("--repeat", type=int, default=101, help="runs of each work for --kernels (the median)")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error(f"--repeat must be at least 1, got {args.repeat}")
    for _, fn in CASES:
        fn()  # compile and warm the caches the counts do not measure (the quadrature rules)
    print("| work | evaluations (by degree) | operators assembled (by degree) | Newton solves | "
          "rigid-gap evaluations of the starts |")
    print("|---|---|---|---|---|")
    for name, fn in CASES:
        evals, assemblies, solves, rigid = counted(fn)
        print(f"| {name} | {sum(evals.values())} ({_by_degree(evals)}) | {sum(assemblies.values())} "
              f"({_by_degree(assemblies)}) | {solves} | {rigid} |")
    if not args.kernels:
        return
    print()
    print(f"| work | time (median of {args.repeat}) | inside compiled kernels | share |")
    print("|---|---|---|---|")
    for name, fn in KERNEL_CASES:
        fn()
        total, inside = kernel_share(fn, args.repeat if "curve" not in name else max(3, args.repeat // 20))
        print(f"| {name} | {1e3 * total:.3g} ms | {1e3 * inside:.3g} ms | {100 * inside / total:.0f} % |")


if __name__ == "__main__":
    main()
