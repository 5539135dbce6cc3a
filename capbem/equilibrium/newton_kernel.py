"""The Newton loop of :mod:`capbem.equilibrium.newton` and its evaluations, compiled in one kernel.

:func:`newton_run` runs the damped Newton iteration on the logarithms of the free unknowns among
(a, delta, p0), on the logarithms of the ratios of (1.2) and (1.6) and the relative load residual,
from a start to the residuals' rounding floor (or within ``xtol`` of the root), with fresh
forward-difference Jacobians, Broyden's update between them, Gaussian elimination with partial
pivoting and backtracking on the residual norm. Every evaluation is one contact response
(:func:`capbem.bem.kernels.contact_response`) and its affine data; with ``max_iter`` < 0 the kernel
returns the evaluation at the start alone, which is how the Python evaluations of
:class:`capbem.equilibrium.newton.Evaluator` reach it (one compiled library holds the element
integrals once). It works on plain arrays; :mod:`capbem.equilibrium.newton` validates the input,
turns the status into a State or a named error, and documents the equations.
"""

import math

import numpy as np
from numba import njit

from capbem.bem.kernels import DEFORMED_GAP, DRY, RIGID_GAP, contact_response
from capbem.calculus.jit import JIT as _JIT, JIT_INNER as _JIT_INNER
from capbem.model.shape import laplace_ratio_value

__all__ = ["newton_run", "residual_values", "gauss_solve", "conditioning", "OK", "MAX_ITER", "SINGULAR",
           "LINE_SEARCH", "START_NOT_FINITE", "CONTACT_AT_EDGE", "MENISCUS_AT_EDGE", "ALPHA", "GAMMA", "LOAD", "AFFINE_SIZE"]

OK, MAX_ITER, SINGULAR, LINE_SEARCH, START_NOT_FINITE, CONTACT_AT_EDGE, MENISCUS_AT_EDGE = range(7)
ALPHA, GAMMA, LOAD = 0, 1, 2  # the control, flags[2]
# problem numbers: prob = [K, cos_theta, V, P0, the controlled load, r_max];
# flags = [response (DRY, RIGID_GAP, DEFORMED_GAP), azimuthal term, control, V given, P0 given]
AFFINE_SIZE = 12  # [h0, h1, v0, v1, h_mag0, h_mag1, v_mag0, v_mag1, c_dry, c_p, q_dry, q_p]


@njit(**_JIT_INNER)
def _affine(op, rules, code, prob, flags, a, d):
    """(status, sol, aff) of one evaluation at (a, delta): the response and the gap at b and volume, each
    affine in p0 (layout AFFINE_SIZE); status CONTACT_AT_EDGE or MENISCUS_AT_EDGE where a or b reaches
    r_max."""
    lu, piv, points, load_moment, edge_row, edge_moment, mode, edges, deg = op
    gl_x, gl_w, de_x, de_w, lg_x, lg_w, eta, ts_x, ts_w, pgl_x, pgl_w = rules
    kind, params, t, c, breaks = code
    which = flags[0]
    aff = np.zeros(AFFINE_SIZE)
    r_max = prob[5]
    if a >= r_max:
        return CONTACT_AT_EDGE, np.zeros((points.size, 2)), aff
    gamma = 1.0 / (1.0 + d)
    beta = 1.0 + d
    b = a * beta
    if which != DRY and b >= r_max:
        return MENISCUS_AT_EDGE, np.zeros((points.size, 2)), aff
    beta_p = 1.0 / gamma  # the disk radius of the annulus load, which may differ from beta in the last bit
    sol, tm = contact_response(which, lu, piv, points, kind, params, t, c, breaks, a, beta_p, load_moment, edge_row,
                               edge_moment, mode, edges, deg, beta, gl_x, gl_w, de_x, de_w, lg_x, lg_w, eta, ts_x,
                               ts_w, pgl_x, pgl_w)
    n = points.size
    scale = 2.0 * math.pi * a * a
    aff[8] = a * sol[n - 1, 0]
    aff[10] = scale * tm[0]
    if which == DRY:
        return OK, sol, aff
    aff[9] = a * sol[n - 1, 1]
    aff[11] = scale * tm[1] - math.pi * (a * beta_p) ** 2
    f_a, df, vf = tm[8], tm[9], tm[10]
    if which == RIGID_GAP:
        # the rigid gap f(b) - f(a) and volume 2 pi int r (f - f(a)) dr are differences of terms of size
        # f(a): a narrow meniscus on a high contact (b/a - 1 = 4e-8 at f(a) = 3.6) rounds them at eps f(a)/h
        aff[0], aff[2] = df, vf
        aff[4] = abs(df) + 2.0 * abs(f_a)
        aff[6] = abs(vf) + 2.0 * math.pi * abs(f_a) * (b * b - a * a)
        return OK, sol, aff
    row_dry, row_p, rec_dry, rec_p, S, edge_p = tm[2], tm[3], tm[4], tm[5], tm[6], tm[7]
    # u(b) - u(a), each part affine in p0
    du_dry = a * row_dry
    du_p = a * (row_p - edge_p)
    # int_a^b r (u - u(a)) dr by reciprocity; u(a) = c - f(a) from the edge collocation
    ua_dry = aff[8] - f_a
    ua_p = aff[9]
    ring = 0.5 * (b * b - a * a)
    iu_dry = a ** 3 * rec_dry - ua_dry * ring
    iu_p = a ** 3 * (rec_p - S) - ua_p * ring
    aff[0], aff[1] = df + du_dry, du_p
    aff[2], aff[3] = vf + 2.0 * math.pi * iu_dry, 2.0 * math.pi * iu_p
    # magnitudes of the terms, for the rounding floor of the residuals
    aff[4] = abs(df) + a * abs(row_dry) + abs(ua_dry)
    aff[5] = abs(du_p) + abs(ua_p)
    t_dry = a ** 3 * abs(rec_dry) + abs(ua_dry * ring)
    t_p = a ** 3 * (abs(rec_p) + abs(S)) + abs(ua_p * ring)
    aff[6] = abs(vf) + 2.0 * math.pi * t_dry
    aff[7] = 2.0 * math.pi * t_p
    return OK, sol, aff


@njit(**_JIT)
def residual_values(prob, flags, a, d, p0, aff):
    """The relative residuals of the equations the control uses, in order: Laplace (1.2) and volume
    (1.6) as ratios minus 1, the load (1.7) over its scale."""
    which, control = flags[0], flags[2]
    count = (1 + flags[3] if which != DRY else 0) + (1 if control == LOAD else 0)
    r = np.empty(count)
    k = 0
    if which != DRY:
        b = a * (1.0 + d)
        az = prob[0] / b if flags[1] else 0.0
        r[k] = laplace_ratio_value(p0 + az, aff[0] + p0 * aff[1], prob[0], prob[1]) - 1.0
        k += 1
        if flags[3]:
            r[k] = (aff[2] + p0 * aff[3]) / prob[2] - 1.0
            k += 1
    if control == LOAD:
        q = aff[10] + p0 * aff[11]
        scale = abs(prob[4]) + abs(aff[10]) + abs(p0 * math.pi * (a * (1.0 + d)) ** 2)
        r[k] = (q - prob[4]) / scale
    return r


@njit(**_JIT)
def conditioning(aff, p0):
    """Sum of the magnitudes of the terms of h(b) and of V over their values (rounding is eps times it)."""
    h = abs(aff[0] + p0 * aff[1])
    v = abs(aff[2] + p0 * aff[3])
    kh = (aff[4] + p0 * aff[5]) / h if h > 0 else 1.0
    kv = (aff[6] + p0 * aff[7]) / v if v > 0 else 1.0
    return max(1.0, max(kh, kv))


@njit(**_JIT_INNER)
def _unpack(x, fixed, free):
    vals = fixed.copy()
    for k in range(free.size):
        vals[free[k]] = math.exp(x[k])
    return vals


@njit(**_JIT_INNER)
def _finite(r, floor):
    if not math.isfinite(floor):
        return False
    for v in r:
        if not math.isfinite(v):
            return False
    return True


@njit(**_JIT_INNER)
def _norm(r):
    """The Euclidean norm, scaled so that finite residuals never overflow."""
    big = 0.0
    for v in r:
        big = max(big, abs(v))
    if big == 0.0 or not math.isfinite(big):
        return big
    s = 0.0
    for v in r:
        s += (v / big) ** 2
    return big * math.sqrt(s)


@njit(**_JIT_INNER)
def _evaluate(op, rules, code, prob, flags, vals, tol, aff_in):
    """(status, residuals, floor, sol, aff) at vals = (a, delta, p0): Newton's residuals, with the ratios of
    (1.2) and (1.6) in logarithms (a ratio at or below 0 is no state: infinite), and their rounding floor.
    ``aff_in`` (size AFFINE_SIZE, or size 0 for none) is the evaluation at the same (a, delta)."""
    a, d, p0 = vals[0], vals[1], vals[2]
    n_eq = (1 + flags[3] if flags[0] != DRY else 0) + (1 if flags[2] == LOAD else 0)
    if not (math.isfinite(a) and math.isfinite(d) and math.isfinite(p0)):
        return OK, np.full(n_eq, math.inf), math.inf, np.zeros((op[2].size, 2)), np.zeros(AFFINE_SIZE)
    if aff_in.size:
        status, sol, aff = OK, np.zeros((0, 2)), aff_in
    else:
        status, sol, aff = _affine(op, rules, code, prob, flags, a, d)
        if status != OK:
            return status, np.full(n_eq, math.inf), math.inf, sol, aff
    r = residual_values(prob, flags, a, d, p0, aff)
    ratios = (1 + flags[3]) if flags[0] != DRY else 0
    for k in range(ratios):
        r[k] = math.log1p(r[k]) if r[k] > -1.0 else math.inf
    return OK, r, tol * conditioning(aff, p0), sol, aff


@njit(**_JIT)
def gauss_solve(J, rhs):
    """J y = rhs by Gaussian elimination with partial pivoting; (y, False) where a pivot is 0."""
    n = rhs.size
    A = np.empty((n, n + 1))
    for i in range(n):
        for j in range(n):
            A[i, j] = J[i, j]
        A[i, n] = rhs[i]
    for k in range(n):
        p = k  # the first row of the largest pivot
        for i in range(k + 1, n):
            if abs(A[i, k]) > abs(A[p, k]):
                p = i
        if A[p, k] == 0.0:
            return rhs, False
        if p != k:
            for j in range(n + 1):
                A[k, j], A[p, j] = A[p, j], A[k, j]
        for i in range(k + 1, n):
            f = A[i, k] / A[k, k]
            for j in range(k, n + 1):
                A[i, j] -= f * A[k, j]
    y = np.empty(n)
    for k in range(n - 1, -1, -1):
        s = 0.0
        for j in range(k + 1, n):
            s += A[k, j] * y[j]
        y[k] = (A[k, n] - s) / A[k, k]
    return y, True


@njit(**_JIT_INNER)
def _newton_step(J, r):
    """The Newton step -J^-1 r, each log-component at most 1; (step, False) when J is singular."""
    for v in J.ravel():
        if not math.isfinite(v):
            return r, False
    step, ok = gauss_solve(J, -r)
    if not ok or not _finite(step, 0.0):
        return r, False
    big = np.max(np.abs(step))
    if big > 1.0:
        step = step / big
    return step, True


@njit(**_JIT_INNER)
def _broyden(J, dx, dr):
    """Broyden's rank-one update of J to the secant of the step taken; (J, False) where it is not finite."""
    denom = np.sum(dx * dx)
    if not denom > 0.0:
        return J, True
    out = J.copy()
    for i in range(J.shape[0]):
        miss = dr[i] - np.sum(J[i] * dx)
        for j in range(J.shape[1]):
            out[i, j] = J[i, j] + miss * dx[j] / denom
    return out, _finite(out.ravel(), 0.0)


@njit(**_JIT)
def newton_run(op, rules, code, prob, flags, fixed, free, x0, tol, max_iter, xtol, J0, aff0):
    """Damped Newton from the start ``fixed`` = (a, delta, p0), whose free components ``free`` (indices into
    it) have the logarithms ``x0``; ``J0`` (n x n, or 0 x 0 for none) a Jacobian from a nearby solve;
    ``aff0`` (size 0 for none) the evaluation at the start's (a, delta), when the caller keeps it.

    Returns (status, vals, iterations, step_left, history, J, sol, aff, evaluations): vals the iterate
    (a, delta, p0) at the stop, or the evaluation that reached the edge of the profile; history the
    residuals at the start and after each step; J the last Jacobian used (0 x 0 for none); sol, aff the
    evaluation at vals (sol with 0 rows where that is ``aff0``); evaluations the contact responses
    computed. With max_iter < 0, the evaluation at ``fixed`` alone.
    """
    none = np.zeros(0)
    n = free.size
    vals = fixed.copy()
    status, r, floor, sol, aff = _evaluate(op, rules, code, prob, flags, vals, tol, aff0)
    empty_J = np.zeros((0, 0))
    history = np.empty((max(max_iter, 0) + 1, r.size))
    count = 0 if aff0.size else 1
    if max_iter < 0 or status != OK:
        return status, vals, 0, 0.0, history[:0], empty_J, sol, aff, count
    if not _finite(r, floor):
        return START_NOT_FINITE, vals, 0, 0.0, history[:0], empty_J, sol, aff, count
    history[0] = r
    steps = 1  # rows of history: the start, then each step taken
    x = x0.copy()
    it = 0
    step_left = 0.0
    J = J0.copy() if J0.shape == (r.size, n) else empty_J
    last_J = J
    while n > 0 and np.max(np.abs(r)) > floor:
        if it >= max_iter:
            return MAX_ITER, _unpack(x, fixed, free), it, step_left, history[:steps], last_J, sol, aff, count
        it += 1
        fresh = J.size == 0
        if fresh:
            J = np.empty((r.size, n))
            p0 = _unpack(x, fixed, free)[2]
            h = min(1e-7 * math.sqrt(max(conditioning(aff, p0), 1.0)), 1e-3)
            for j in range(n):
                xp = x.copy()
                xp[j] += h
                status, rp, _, sp, ap = _evaluate(op, rules, code, prob, flags, _unpack(xp, fixed, free), tol,
                                                  aff if free[j] == 2 else none)
                if free[j] != 2:
                    count += 1
                if status != OK:
                    return status, _unpack(xp, fixed, free), it, step_left, history[:steps], last_J, sp, ap, count
                for i in range(r.size):
                    J[i, j] = (rp[i] - r[i]) / h
        step, ok = _newton_step(J, r)
        if not ok:
            return SINGULAR, _unpack(x, fixed, free), it, step_left, history[:steps], last_J, sol, aff, count
        size = np.max(np.abs(step))
        if size <= xtol:
            it -= 1  # no step taken: the iterate is within xtol of the root
            last_J = J
            step_left = size
            break
        norm0 = _norm(r)
        lam = 1.0
        while True:  # backtrack on the residual norm
            xn = x + lam * step
            status, rn, floor_n, sol_n, aff_n = _evaluate(op, rules, code, prob, flags, _unpack(xn, fixed, free),
                                                          tol, none)
            count += 1
            ok = status == OK and _finite(rn, floor_n) and _norm(rn) < (1 - 1e-4 * lam) * norm0
            if ok or lam < 1e-4:
                break
            lam *= 0.5
        if not ok and not fresh:
            J = empty_J  # a stale Jacobian misled the step: retry with a fresh one
            continue
        if not ok:
            if norm0 < 1e3 * floor:
                break  # stalled at the rounding floor of the residuals
            return LINE_SEARCH, _unpack(x, fixed, free), it, step_left, history[:steps], last_J, sol, aff, count
        last_J = J
        if _norm(rn) > 0.1 * norm0:
            J = empty_J  # slow contraction: refresh the Jacobian
        else:
            J, ok = _broyden(J, xn - x, rn - r)
            if not ok:
                J = empty_J
        x, r, sol, aff, floor = xn, rn, sol_n, aff_n, floor_n
        history[steps] = r
        steps += 1
    return OK, _unpack(x, fixed, free), it, step_left, history[:steps], last_J, sol, aff, count
