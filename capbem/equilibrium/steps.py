"""The Newton step on plain floats, for the few unknowns of :mod:`capbem.equilibrium.newton`.

A system of two or three unknowns is solved faster by Python floats than by numpy, whose call
overhead exceeds the arithmetic: forward-difference Jacobians, Broyden's update, Gaussian
elimination with partial pivoting (the 2 x 2 system written out), and backtracking on the residual
norm. Rows of a Jacobian are lists. :mod:`capbem.equilibrium.stability` uses the same solve.
"""

from itertools import chain
import math
import operator

import numpy as np

from capbem.errors import NoEquilibrium

__all__ = ["norm", "finite", "all_finite", "jacobian_by_differences", "broyden", "gauss_solve", "newton_step",
           "line_search"]


def norm(r):
    """The Euclidean norm (math.hypot scales, so finite residuals never overflow)."""
    return math.hypot(*r)


def finite(r, floor):
    return all_finite(r) and math.isfinite(floor)


def all_finite(values):
    """Whether every float of ``values`` is finite (map runs the test in C: the Newton loop asks often)."""
    return all(map(math.isfinite, values))


def jacobian_by_differences(evaluate, x, r, aff, names, conditioning=1.0):
    """Forward differences; the p0 column reuses the solve (everything is affine in p0). Rows of J.

    The step balances the truncation error (~h) against the residuals' noise over h: 1e-7 where they are
    well conditioned, growing as the square root of their ``conditioning`` (``Affine.conditioning``: their
    noise grows with it), up to 1e-3. A thin meniscus on a wide contact (b/a - 1 = 3e-5, conditioning 2e5)
    has a volume noisy at 3e-8, which a step of 1e-7 turned into a Jacobian 10x off.
    """
    n = len(names)
    J = [[0.0] * n for _ in r]
    h = min(1e-7 * math.sqrt(max(conditioning, 1.0)), 1e-3)
    for j, name in enumerate(names):
        xp = list(x)
        xp[j] += h
        rp = evaluate(xp, aff if name == "p0" else None)[0]
        for i in range(len(r)):
            J[i][j] = (rp[i] - r[i]) / h
    return J


def broyden(J, dx, dr):
    """Broyden's rank-one update of J to the secant of the step taken: superlinear
    convergence from a stale or nearby Jacobian without new finite differences."""
    denom = math.fsum([v * v for v in dx])
    if not denom > 0.0:
        return J
    miss = [dri - sum(map(operator.mul, row, dx)) for dri, row in zip(dr, J)]
    J = [[Jij + m * v / denom for Jij, v in zip(row, dx)] for m, row in zip(miss, J)]
    return J if all_finite(chain.from_iterable(J)) else None


def gauss_solve(J, b):
    """J y = b by Gaussian elimination with partial pivoting (the few unknowns of a Newton step); None if singular."""
    n = len(b)
    if n == 2:
        return _gauss_solve_2(J, b)
    A = [list(row) + [v] for row, v in zip(J, b)]
    for k in range(n):
        p = k  # the first row of the largest pivot
        for i in range(k + 1, n):
            if abs(A[i][k]) > abs(A[p][k]):
                p = i
        if A[p][k] == 0.0:
            return None
        A[k], A[p] = A[p], A[k]
        pivot_row = A[k]
        for i in range(k + 1, n):
            row = A[i]
            f = row[k] / pivot_row[k]
            for j in range(k, n + 1):
                row[j] -= f * pivot_row[j]
    y = [0.0] * n
    for k in range(n - 1, -1, -1):
        row = A[k]
        y[k] = (row[n] - sum([row[j] * y[j] for j in range(k + 1, n)])) / row[k]
    return y


def _gauss_solve_2(J, b):
    """:func:`gauss_solve` of a 2 x 2 system written out: the same operations in the same order (the
    same bits), without the loops, which cost more than the arithmetic (the usual Newton step)."""
    (p00, p01), (q00, q01) = J
    p2, q2 = b
    if abs(q00) > abs(p00):
        p00, p01, p2, q00, q01, q2 = q00, q01, q2, p00, p01, p2
    if p00 == 0.0:
        return None
    f = q00 / p00
    q01 -= f * p01
    q2 -= f * p2
    if q01 == 0.0:
        return None
    y1 = q2 / q01
    return [(p2 - y1 * p01) / p00, y1]


def newton_step(J, r):
    """The Newton step, each log-component at most 1; None when J is singular."""
    if not all_finite(chain.from_iterable(J)):
        return None
    minus_r = [-v for v in r]
    step = gauss_solve(J, minus_r) if len(J) == len(J[0]) else None
    if step is None:  # singular or not square: the least-squares step
        step = np.linalg.lstsq(np.array(J), np.array(minus_r), rcond=None)[0].tolist()
    if not all_finite(step):
        return None
    big = max(map(abs, step))
    return [v / big for v in step] if big > 1.0 else step


def line_search(evaluate, x, step, norm0):
    """Backtrack on the residual norm: (accepted, x, residuals, affine data, floor)."""
    lam = 1.0
    while True:
        xn = [xi + lam * si for xi, si in zip(x, step)]
        try:
            rn, affn, floor = evaluate(xn)
            ok = finite(rn, floor) and norm(rn) < (1 - 1e-4 * lam) * norm0
        except NoEquilibrium:
            ok = False
        if ok:
            return True, xn, rn, affn, floor
        if lam < 1e-4:
            return False, None, None, None, None
        lam *= 0.5
