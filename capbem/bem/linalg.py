"""Dense LU factorisation with partial pivoting, numba-compiled (LAPACK getrf layout).

The collocation systems are small (tens to a few hundred unknowns); a threaded
BLAS call costs more in start-up than the factorisation itself, and keeping
it here keeps scipy.linalg out of the solve path.
"""

import numpy as np
from numba import njit

from capbem.calculus.jit import JIT as _JIT
@njit(**_JIT)
def lu_factor(A):
    """LU factorisation with partial pivoting, in LAPACK getrf's layout.

    Returns (lu, piv): L below the diagonal (unit diagonal implied), U on and
    above it, and piv[k] the row swapped with row k at step k.
    """
    n = A.shape[0]
    lu = A.copy()
    piv = np.empty(n, dtype=np.int64)
    for k in range(n):
        p = k
        big = abs(lu[k, k])
        for i in range(k + 1, n):
            if abs(lu[i, k]) > big:
                big = abs(lu[i, k])
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = lu[k, j]
                lu[k, j] = lu[p, j]
                lu[p, j] = tmp
        if lu[k, k] == 0.0:
            continue
        for i in range(k + 1, n):
            lu[i, k] /= lu[k, k]
            f = lu[i, k]
            for j in range(k + 1, n):
                lu[i, j] -= f * lu[k, j]
    return lu, piv


@njit(**_JIT)
def lu_solve(lu, piv, b):
    """Solve with the factorisation of :func:`lu_factor` (LAPACK getrf layout); b is (n, k).

    Done here rather than by LAPACK because the systems are small and a
    threaded BLAS costs more in start-up than the solve itself.
    """
    n = lu.shape[0]
    x = b.copy()
    for i in range(n):
        p = piv[i]
        if p != i:
            for k in range(x.shape[1]):
                tmp = x[i, k]
                x[i, k] = x[p, k]
                x[p, k] = tmp
    for k in range(x.shape[1]):
        for i in range(n):
            s = x[i, k]
            for j in range(i):
                s -= lu[i, j] * x[j, k]
            x[i, k] = s
        for i in range(n - 1, -1, -1):
            s = x[i, k]
            for j in range(i + 1, n):
                s -= lu[i, j] * x[j, k]
            x[i, k] = s / lu[i, i]
    return x
