"""The error estimates of the roots of a load or an approach against their true errors.

Plain script (not part of CI, a few minutes):

    python benchmarks/root_estimates.py [--load-only | --approach-only] [--random N]

True values come from the corrected series (capbem.series): the load roots of
``solve_load`` at fractions of the pull-off load ``pulloff``, and the approach
roots at the series state of a chosen contact radius (``solve_alpha``: the
approach C, or the spring's base C + Q/k). For every root, every tolerance and
each of a, b, p0, c, F_a (not the controlled quantity) it takes the ratio of the
reported estimate to the true error, relative to ``Solution.error_scales()``.
A ratio outside [0.1, 10] counts as outside the promise, except an
over-estimate of a true error below 1e-12, which is the estimate's floor (2e-13)
against rounding, and one where the error crosses zero: the root's true error
lies below a tenth of that of the same root solved at the next degree, so that
every level difference, and every estimate from it, is at least 18x it. Prints one Markdown table per control: per case the worst
ratio over and under, and a summary line. ``--random N`` adds N random draws
of each control (seeded: n = 1 ... 3, K in 1e-5 ... 3e-3, V in 1e-6 ... 1e-3,
tol 1e-4, 1e-6 or 1e-8; loads at 0.3 ... 0.95, 0 and -1 of pull-off; approaches
at the series state of alpha in 0.01 ... 0.3, with no spring or k = 0.01 or 1),
counted the same way except that true errors below 1e-11, the series' own
accuracy on such draws, do not count.
"""

import argparse

import numpy as np

from capbem.equilibrium.approach import equilibria_at_approach
from capbem.equilibrium.loadroots import equilibria_at_load
from capbem.equilibrium.ladder import QUANTITIES
from capbem.errors import CapbemError
from capbem.model.problem import Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.series import equilibria as analytic

K = V = 1e-4
FLOOR = 1e-12
TOLS = (1e-4, 1e-6, 1e-8)
FRACTIONS = (0.5, 0.9, 0.999, 0.9999, 0.0, -0.5)


def _ratios(sol, ref, held, finer=None):
    """(worst over, worst under, outside, crossings) of a root: (ratio, quantity) pairs, whether either
    breaks ×10, and the quantities over ×10 only at a zero crossing of their error (:func:`_crossing`)."""
    over, under, outside, crossings = (0.0, "-"), (np.inf, "-"), False, []
    for name, true, est in _errors(sol, ref, held):
        if true <= FLOOR:
            continue  # rounding: the floor of the estimate stands against it
        ratio = est / true
        over = max(over, (ratio, name))
        under = min(under, (ratio, name))
        if ratio > 10.0 and finer is not None and _crossing(finer, sol, ref, held, name, true):
            crossings.append(name)
            continue
        outside |= not 0.1 <= ratio <= 10.0
    return over, under, outside, crossings


def _crossing(finer, sol, ref, held, name, true):
    """Whether the root's true error of ``name`` lies below a tenth of that of the root at degree + 2.

    Every level difference is then at least 0.9 of the finer error, so every estimate from it at least
    18x the answer's: the error crosses zero at the answer's degree, which no estimate can see.
    """
    other = finer(sol.degree + 2)
    return true < 0.1 * dict((k, t) for k, t, _ in _errors(other, ref, held))[name]


def _row(case, tol, sol, ref, held, finer=None):
    """One table row; ``finer(degree)``: the same root solved at an explicit degree, for :func:`_crossing`."""
    over, under, outside, crossings = _ratios(sol, ref, held, finer)
    verdict = "NO" if outside else "yes" + (f" (zero crossing of {', '.join(crossings)})" if crossings else "")
    return (f"| {case} | {tol:.0e} | {sol.degree} | {over[0]:.3g} ({over[1]}) | {under[0]:.3g} ({under[1]}) | "
            f"{verdict} |"), outside


def load_table():
    lines, counted, bad = [], 0, 0
    for n in (1, 2, 3):
        pull = analytic.pulloff(n, K, V).Q
        for frac in FRACTIONS:
            Q = frac * pull
            refs = analytic.solve_load(Q, n, K, V)
            for tol in TOLS:
                sols = equilibria_at_load(Problem(PowerProfile(n), "Q", Q, K=K, V=V, numerics=Numerics(tol=tol)))
                if len(sols) != len(refs):
                    lines.append(f"| n = {n}, Q = {frac} pull-off | {tol:.0e} | - | {len(sols)} roots, the series "
                                 f"{len(refs)} | | NO |")
                    bad += 1
                    continue
                for k, (sol, ref) in enumerate(zip(sols, refs)):
                    def finer(degree, k=k, Q=Q, n=n):
                        num = Numerics(tol=tol, degree=degree)
                        return equilibria_at_load(Problem(PowerProfile(n), "Q", Q, K=K, V=V, numerics=num))[k]

                    line, outside = _row(f"n = {n}, Q = {frac} pull-off, root {k}", tol, sol, ref, ("q",), finer)
                    lines.append(line)
                    counted += 1
                    bad += outside
    return lines, counted, bad


def approach_table():
    lines, counted, bad = [], 0, 0
    for n in (1, 2):
        for alpha in (0.03, 0.1, 0.3):
            ref = analytic.solve_alpha(alpha, n, K, V)
            for stiffness in (None, 0.01):
                z = ref.C + (0.0 if stiffness is None else ref.Q / stiffness)
                extra = {} if stiffness is None else {"stiffness": stiffness}
                for tol in TOLS:
                    def root(num, n=n, z=z, extra=extra, alpha=alpha):
                        prob = Problem(PowerProfile(n), "C", z, K=K, V=V, numerics=num, **extra)
                        return min((s for s in equilibria_at_approach(prob) if s.a > 0), key=lambda s: abs(s.a - alpha))

                    sol = root(Numerics(tol=tol))
                    case = f"n = {n}, alpha = {alpha}, " + ("no spring" if stiffness is None else f"k = {stiffness}")
                    line, outside = _row(case, tol, sol, ref, ("c",) if stiffness is None else (),
                                         lambda degree, root=root, tol=tol: root(Numerics(tol=tol, degree=degree)))
                    lines.append(line)
                    counted += 1
                    bad += outside
    return lines, counted, bad


def random_summary(count, seed=7):
    """One summary line per control for ``count`` random roots of it."""
    rng = np.random.default_rng(seed)
    out = []
    for control in ("load", "approach"):
        checks = bad = roots = draws = 0
        while roots < count:
            n = int(rng.choice([1, 2, 3]))
            K, V = 10 ** rng.uniform(-5, -2.5), 10 ** rng.uniform(-6, -3)
            tol = float(rng.choice([1e-4, 1e-6, 1e-8]))
            try:
                pairs = _random_roots(control, rng, n, K, V, tol)
            except CapbemError:
                continue  # a draw without the root asked for: draw again
            draws += 1
            for sol, ref, held in pairs:
                roots += 1
                for name, t, e in _errors(sol, ref, held):
                    if t > 1e-11:
                        checks += 1
                        bad += t > tol or not 0.1 <= e / t <= 10.0
        out.append(f"{roots} random {control} roots ({draws} draws): {checks - bad} of {checks} quantity checks "
                   f"within x10 and below tol.")
    return out


def _random_roots(control, rng, n, K, V, tol):
    """[(solution, series state, held quantities)] of one random draw of ``control``."""
    num = Numerics(tol=tol)
    if control == "load":
        Q = float(rng.choice([0.3, 0.7, 0.95, 0.0, -1.0])) * analytic.pulloff(n, K, V).Q
        refs = analytic.solve_load(Q, n, K, V)
        sols = equilibria_at_load(Problem(PowerProfile(n), "Q", Q, K=K, V=V, numerics=num))
        if len(sols) != len(refs):
            raise CapbemError(f"{len(sols)} roots, the series {len(refs)}")
        return [(s, r, ("q",)) for s, r in zip(sols, refs)]
    alpha, k = 10 ** rng.uniform(-2, -0.5), rng.choice([None, 0.01, 1.0])
    ref = analytic.solve_alpha(alpha, n, K, V)
    z = ref.C + (0.0 if k is None else ref.Q / k)
    extra = {} if k is None else {"stiffness": float(k)}
    sols = [s for s in equilibria_at_approach(Problem(PowerProfile(n), "C", z, K=K, V=V, numerics=num, **extra))
            if s.a > 0 and abs(s.a - alpha) <= 1e-3 * alpha]
    if not sols:
        raise CapbemError("no root at the series' contact radius")
    return [(sols[0], ref, ("c",) if k is None else ())]


def _errors(sol, ref, held):
    """(quantity, true relative error, estimate) of a root against its series state."""
    scale = dict(zip(QUANTITIES, sol.error_scales()))
    vals = {"a": ref.alpha, "b": ref.beta, "p0": ref.P0, "c": ref.C, "q": ref.Q, "fa": ref.Fa}
    return [(k, abs(getattr(sol, k) - v) / scale[k], sol.error_estimate[k]) for k, v in vals.items()
            if k not in held]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--load-only", action="store_true")
    group.add_argument("--approach-only", action="store_true")
    parser.add_argument("--random", type=int, default=0, help="random draws of each control besides the table")
    args = parser.parse_args()
    head = ["| root | tol | degree | worst over | worst under | within ×10 |", "|---|---|---|---|---|---|"]
    tables = []
    if not args.approach_only:
        tables.append(("Load roots", load_table()))
    if not args.load_only:
        tables.append(("Approach roots", approach_table()))
    for title, (lines, counted, bad) in tables:
        print(f"### {title}\n")
        print("\n".join(head + lines))
        print(f"\n{counted - bad} of {counted} roots within ×10 on each quantity above the floor.\n")
    for line in random_summary(args.random) if args.random else ():
        print(line)


if __name__ == "__main__":
    main()
