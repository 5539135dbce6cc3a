"""Plain-float helpers of the few-unknown solves: a finiteness test and the small linear solve.

The solve is the compiled one of the Newton loop (:func:`capbem.equilibrium.newton_kernel.gauss_solve`,
Gaussian elimination with partial pivoting), so that :mod:`capbem.equilibrium.stability` solves its
slopes as Newton solves its steps.
"""

import math

import numpy as np

from capbem.equilibrium.newton_kernel import gauss_solve as _compiled_gauss_solve

__all__ = ["all_finite", "gauss_solve"]


def all_finite(values):
    """Whether every float of ``values`` is finite (map runs the test in C)."""
    return all(map(math.isfinite, values))


def gauss_solve(J, b):
    """J y = b (rows of J, and b, as sequences of floats) as a list; None where a pivot is 0."""
    y, ok = _compiled_gauss_solve(np.array(J, dtype=float), np.array(b, dtype=float))
    return y.tolist() if ok else None
