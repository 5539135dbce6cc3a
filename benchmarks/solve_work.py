"""How much work the solves of issue #16's goals do: evaluations of the meniscus equations and assemblies.

Plain script (not part of CI, a few seconds):

    python benchmarks/solve_work.py

For the cases of ``benchmarks/accuracy_vs_time.py`` (one solve at tol 1e-6, a load control, a
100-point curve; n = 2, K = V = 1e-4) it counts, from empty operator caches, the affine evaluations
of the meniscus equations (``newton.Evaluator._affine``, by degree), the operators assembled
(``ContactOperator`` built, by degree) and the Newton solves (``newton.solve_state``). These counts,
unlike times, do not depend on the machine's speed. Prints a Markdown table.
"""

import collections
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))

import accuracy_vs_time as cases  # noqa: E402

from capbem.bem import operator  # noqa: E402
from capbem.equilibrium import ladder, newton  # noqa: E402

CASES = (("one solve at tol 1e-6 (alpha = 0.13)", lambda: cases._solve_radius(1e-6, fresh=True)),
         ("load control with every root (Q = 0)", cases._load_control),
         ("100-point curve with its pull-off", cases._curve))


def counted(fn):
    """(evaluations by degree, assemblies by degree, Newton solves) of one call of fn."""
    evals, assemblies, solves = collections.Counter(), collections.Counter(), [0]
    affine, build, solve_state = newton.Evaluator._affine, operator.ContactOperator.__init__, ladder.solve_state

    def counting_affine(self, a, delta):
        evals[self.basis.degree] += 1
        return affine(self, a, delta)

    def counting_build(self, basis):
        assemblies[basis.degree] += 1
        build(self, basis)

    def counting_solve(*args, **kwargs):
        solves[0] += 1
        return solve_state(*args, **kwargs)

    newton.Evaluator._affine, operator.ContactOperator.__init__ = counting_affine, counting_build
    ladder.solve_state = counting_solve
    try:
        cases._fresh_operators()
        fn()
    finally:
        newton.Evaluator._affine, operator.ContactOperator.__init__ = affine, build
        ladder.solve_state = solve_state
    return evals, assemblies, solves[0]


def _by_degree(counter):
    return ", ".join(f"{d}: {n}" for d, n in sorted(counter.items()))


def main():
    for _, fn in CASES:
        fn()  # compile and warm the caches the counts do not measure (the quadrature rules)
    print("| work | evaluations (by degree) | operators assembled (by degree) | Newton solves |")
    print("|---|---|---|---|")
    for name, fn in CASES:
        evals, assemblies, solves = counted(fn)
        print(f"| {name} | {sum(evals.values())} ({_by_degree(evals)}) | {sum(assemblies.values())} "
              f"({_by_degree(assemblies)}) | {solves} |")


if __name__ == "__main__":
    main()
