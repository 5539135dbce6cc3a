"""The ladder's error estimate on random contact-radius solves, replayed against the series.

Plain script (not part of CI, about a minute):

    python benchmarks/estimate_replay.py [--cases 950] [--seed 1]

For random power-law solves (n = 1 ... 4, K in 1e-5 ... 1e-2, V in 1e-6 ... 1e-2,
alpha in 0.005 ... 0.4) it solves the levels of degree 2 ... 16 on the mesh the
ladder grades to the state, once, and replays on them the ladder's stopping at
tol = 1e-4 ... 1e-10 under two rules:

* **next level** (capbem's rule since session 5, ``ladder.level_estimates``):
  stop at the first level whose error, twice its difference from the next
  level, is below tol, and answer with it;
* **geometric tail** (sessions 1-4, kept here only for the comparison): the
  lowest level answers when twice its difference from the next is below tol;
  else the newest of three levels is estimated as twice its last difference
  times the contraction per level, the median over the quantities of their own
  ratios, no contraction credited to a quantity whose ratio lies more than
  10x below that median.

True errors come from the corrected series (capbem.series ``solve_alpha``); the
finest BEM level agrees with it to the figure printed. Each quantity b, p0, c,
q, F_a of each stop counts: above tol (a wrong answer), under (estimate below
a tenth of the true error) or over (above ten times it); a true error below
twice that agreement (and below 1e-12 at least) is not resolved by the
reference and does not count. Prints a Markdown table.
"""

import argparse

import numpy as np

from capbem.equilibrium.ladder import initial_state, level_estimates, solve_at
from capbem.model.problem import Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.series import equilibria as analytic

DEGREES = (2, 4, 6, 8, 10, 12, 14, 16)
TOLS = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
FLOOR = 2e-13  # the ladder's accuracy floor


def random_cases(count, seed):
    """(levels, scales, truth) of ``count`` random solves: one row per degree of DEGREES."""
    rng = np.random.default_rng(seed)
    cases, worst = [], 0.0
    while len(cases) < count:
        n = int(rng.choice([1, 2, 3, 4]))
        K, V, alpha = 10 ** rng.uniform(-5, -2), 10 ** rng.uniform(-6, -2), 10 ** rng.uniform(-2.3, -0.4)
        try:
            ref = analytic.solve_alpha(alpha, n, K, V)
            prob = Problem(PowerProfile(n), "alpha", alpha, K=K, V=V, numerics=Numerics(tol=1e-6))
            mesh = solve_at(prob, initial_state(prob, alpha), check=False, stability=False).mesh
            levels, scales = [], []
            for deg in DEGREES:
                p = prob.replace(numerics=Numerics(tol=1e-6, degree=deg))
                x = solve_at(p, initial_state(p, alpha), check=False, stability=False, mesh=mesh)
                levels.append(np.array([x.a, x.b, x.p0, x.c, x.q, x.fa]))
                scales.append(x.error_scales())
        except Exception:  # a draw outside what the series or the solver covers: draw again
            continue
        truth = np.array([alpha, ref.beta, ref.P0, ref.C, ref.Q, ref.Fa])
        worst = max(worst, float(np.max(np.abs(levels[-1] - truth)[1:] / scales[-1][1:])))
        cases.append((levels, scales, truth))
    return cases, worst


def _two(levels, scales, k):
    """Level k-1 measured against level k (capbem's rule), the radius fixed."""
    est = level_estimates((levels[k], levels[k - 1]), scales[k - 1])
    est[0] = 0.0
    return est


def _tail(values, scales):
    """The geometric-tail estimate of the newest of three levels (sessions 1-4)."""
    x2, x1, x0 = values
    d1, d2 = np.abs(x0 - x1) / scales, np.abs(x1 - x2) / scales
    with np.errstate(divide="ignore", invalid="ignore"):
        own = np.minimum(d1 / d2, 1.0)
    resolved = (d1 > FLOOR) & (d2 > 0)
    rate = float(np.median(own[resolved])) if resolved.any() else None
    est = np.empty(len(d1))
    for i, (last, own_i) in enumerate(zip(d1, own)):
        if d2[i] <= FLOOR:
            est[i] = max(last, FLOOR)
            continue
        r = own_i if rate is None else rate
        est[i] = max(2.0 * last * (1.0 if own_i < r / 10.0 else r), FLOOR)
    est[0] = 0.0
    return est


def stop_next_level(levels, scales, tol):
    """(answered level, levels solved, estimate) under capbem's rule; None when no level meets tol."""
    for k in range(1, len(levels)):
        est = _two(levels, scales, k)
        if est.max() < tol:
            return k - 1, k + 1, est
    return None


def stop_tail(levels, scales, tol):
    """The same under the geometric tail of sessions 1-4."""
    for k in range(1, len(levels)):
        est = _two(levels, scales, k) if k == 1 else _tail(levels[k - 2:k + 1], scales[k])
        if est.max() < tol:
            return (0 if k == 1 else k), k + 1, est
    return None


def tally(cases, rule, resolved):
    stops = solved = above = under = over = 0
    ratios = []
    for levels, scales, truth in cases:
        for tol in TOLS:
            stop = rule(levels, scales, tol)
            if stop is None:
                continue
            k, n_solved, est = stop
            stops += 1
            solved += n_solved
            true = np.abs(levels[k] - truth) / scales[k]
            for t, e in zip(true[1:], est[1:]):
                if t <= resolved:
                    continue
                above += t > tol
                under += e < 0.1 * t
                over += e > 10.0 * t
                ratios.append(e / t)
    return stops, solved / stops, above, under, over, min(ratios), max(ratios)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=950)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    cases, worst = random_cases(args.cases, args.seed)
    print(f"{len(cases)} random solves (seed {args.seed}), {len(TOLS)} tolerances each; the finest level "
          f"(degree {DEGREES[-1]}) agrees with the series to {worst:.1e}, so true errors above "
          f"{max(1e-12, 2.0 * worst):.1e} count.\n")
    print("| rule | stops | levels solved per stop | quantities above tol | under x0.1 | over x10 | "
          "estimate / true |")
    print("|---|---|---|---|---|---|---|")
    resolved = max(1e-12, 2.0 * worst)
    for name, rule in (("next level (now)", stop_next_level), ("geometric tail (sessions 1-4)", stop_tail)):
        stops, per, above, under, over, lo, hi = tally(cases, rule, resolved)
        print(f"| {name} | {stops} | {per:.2f} | {above} | {under} | {over} | {lo:.2g} - {hi:.3g} |")


if __name__ == "__main__":
    main()
