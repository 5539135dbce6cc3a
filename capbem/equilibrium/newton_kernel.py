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


@njit(inline="always", **_JIT_INNER)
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


@njit(**_JIT_INNER)
def _ratio_equations(flags):
    """How many of the residuals, first in order, are ratios minus 1: Laplace (1.2) and, with V, the volume (1.6)."""
    return (1 + flags[3]) if flags[0] != DRY else 0


@njit(**_JIT_INNER)
def _equations(flags):
    """How many equations the control solves: the ratios, and the load (1.7) under the load control."""
    return _ratio_equations(flags) + (1 if flags[2] == LOAD else 0)


@njit(**_JIT)
def residual_values(prob, flags, a, d, p0, aff):
    """The relative residuals of the equations the control uses, in order: Laplace (1.2) and volume
    (1.6) as ratios minus 1, the load (1.7) over its scale."""
    which, control = flags[0], flags[2]
    r = np.empty(_equations(flags))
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
def _max_abs(v):
    big = 0.0
    for x in v:
        big = max(big, abs(x))
    return big


@njit(**_JIT_INNER)
def _axpy(x, lam, step):
    """x + lam step, as a new array."""
    out = np.empty(x.size)
    for k in range(x.size):
        out[k] = x[k] + lam * step[k]
    return out


_START, _COLUMN, _TRIAL = 0, 1, 2  # the phases of newton_run's evaluations


@njit(**_JIT_INNER)
def _column_point(x, h, j, fixed, free):
    """(a, delta, p0) at x with its j-th log-unknown moved by h: a forward difference's point."""
    xp = x.copy()
    xp[j] += h
    return _unpack(xp, fixed, free)


@njit(**_JIT_INNER)
def _set_row(M, i, v):
    for k in range(v.size):
        M[i, k] = v[k]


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


@njit(inline="always", **_JIT_INNER)
def _evaluate(op, rules, code, prob, flags, vals, tol, aff_in):
    """(status, residuals, floor, sol, aff) at vals = (a, delta, p0): Newton's residuals, with the ratios of
    (1.2) and (1.6) in logarithms (a ratio at or below 0 is no state: infinite), and their rounding floor.
    ``aff_in`` (size AFFINE_SIZE, or size 0 for none) is the evaluation at the same (a, delta)."""
    a, d, p0 = vals[0], vals[1], vals[2]
    n_eq = _equations(flags)
    if not (math.isfinite(a) and math.isfinite(d) and math.isfinite(p0)):
        return OK, np.full(n_eq, math.inf), math.inf, np.zeros((op[2].size, 2)), np.zeros(AFFINE_SIZE)
    if aff_in.size:
        status, sol, aff = OK, np.zeros((0, 2)), aff_in
    else:
        status, sol, aff = _affine(op, rules, code, prob, flags, a, d)
        if status != OK:
            return status, np.full(n_eq, math.inf), math.inf, sol, aff
    r = residual_values(prob, flags, a, d, p0, aff)
    for k in range(_ratio_equations(flags)):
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
    for i in range(J.shape[0]):
        for j in range(J.shape[1]):
            if not math.isfinite(J[i, j]):
                return r, False
    minus_r = np.empty(r.size)
    for k in range(r.size):
        minus_r[k] = -r[k]
    step, ok = gauss_solve(J, minus_r)
    if not ok or not _finite(step, 0.0):
        return r, False
    big = _max_abs(step)
    if big > 1.0:
        for k in range(step.size):
            step[k] = step[k] / big
    return step, True


@njit(**_JIT_INNER)
def _broyden(J, dx, dr):
    """Broyden's rank-one update of J to the secant of the step taken; (J, False) where it is not finite."""
    denom = 0.0
    for v in dx:
        denom += v * v
    if not denom > 0.0:
        return J, True
    out = np.empty_like(J)
    ok = True
    for i in range(J.shape[0]):
        s = 0.0
        for j in range(J.shape[1]):
            s += J[i, j] * dx[j]
        miss = dr[i] - s
        for j in range(J.shape[1]):
            out[i, j] = J[i, j] + miss * dx[j] / denom
            ok = ok and math.isfinite(out[i, j])
    return out, ok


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
    # One call site of the evaluation (inlined: the kernel's library holds the contact response once, one
    # level above the element integrals), reached in three phases: the start, a Jacobian column, a trial step.
    none = np.zeros(0)
    n = free.size
    m = _equations(flags)
    count = 0
    history = np.empty((max(max_iter, 0) + 1, m))
    steps = 0  # rows of history: the start, then each step taken
    J = J0.copy() if J0.shape[0] == m and J0.shape[1] == n else np.zeros((0, 0))
    last_J = J
    x = x0.copy()
    at = fixed.copy()  # where the run stops: the iterate, or the evaluation that failed
    it, step_left, status = 0, 0.0, OK
    r, floor, sol, aff = np.zeros(m), 0.0, np.zeros((0, 2)), aff0
    phase, point, given = _START, fixed.copy(), aff0
    fresh, column, h, lam, norm0 = False, 0, 0.0, 1.0, 0.0
    edge, edge_at = OK, fixed.copy()  # the first trial of the line search that the profile's end refused
    step, xn = np.zeros(n), x.copy()
    while True:
        e_status, e_r, e_floor, e_sol, e_aff = _evaluate(op, rules, code, prob, flags, point, tol, given)
        if given.size == 0:
            count += 1
        begin = solve = False
        if phase == _START:
            status, r, floor, sol, aff = e_status, e_r, e_floor, e_sol, e_aff
            if status == OK and max_iter >= 0 and not _finite(r, floor):
                status = START_NOT_FINITE
            if status != OK or max_iter < 0:
                break
            _set_row(history, 0, r)
            steps, begin = 1, True
        elif phase == _COLUMN:
            if e_status != OK:
                status, at, sol, aff = e_status, point, e_sol, e_aff
                break
            for i in range(m):
                J[i, column] = (e_r[i] - r[i]) / h
            column += 1
            if column < n:
                point, given = _column_point(x, h, column, fixed, free), aff if free[column] == 2 else none
                continue
            solve = True
        else:  # _TRIAL: backtrack on the residual norm
            ok = e_status == OK and _finite(e_r, e_floor) and _norm(e_r) < (1 - 1e-4 * lam) * norm0
            if e_status != OK and edge == OK:
                edge, edge_at = e_status, point
            if not ok and not lam < 1e-4:
                lam *= 0.5
                xn = _axpy(x, lam, step)
                point = _unpack(xn, fixed, free)
                continue
            if not ok and not fresh:
                J, begin = np.zeros((0, 0)), True  # a stale Jacobian misled the step: retry with a fresh one
            elif not ok:
                if not norm0 < 1e3 * floor:
                    # a fresh Newton step that leads past the profile's end, where no shorter one gains: the
                    # state needs more room than the profile has (not a turning point)
                    status = LINE_SEARCH if edge == OK else edge
                    at = at if edge == OK else edge_at
                break  # else stalled at the rounding floor of the residuals
            else:
                last_J = J
                if _norm(e_r) > 0.1 * norm0:
                    J = np.zeros((0, 0))  # slow contraction: refresh the Jacobian
                else:
                    J, ok = _broyden(J, _axpy(xn, -1.0, x), _axpy(e_r, -1.0, r))
                    if not ok:
                        J = np.zeros((0, 0))
                x, r, sol, aff, floor = xn, e_r, e_sol, e_aff, e_floor
                _set_row(history, steps, r)
                steps, begin = steps + 1, True
        if begin:
            if not (n > 0 and _max_abs(r) > floor):
                break  # converged
            at = _unpack(x, fixed, free)
            if it >= max_iter:
                status = MAX_ITER
                break
            it += 1
            fresh = J.size == 0
            if fresh:  # forward differences; the p0 column reuses the evaluation (affine in p0)
                J = np.empty((m, n))
                h = min(1e-7 * math.sqrt(max(conditioning(aff, at[2]), 1.0)), 1e-3)
                column, phase = 0, _COLUMN
                point, given = _column_point(x, h, 0, fixed, free), aff if free[0] == 2 else none
                continue
            solve = True
        if solve:
            step, ok = _newton_step(J, r)
            if not ok:
                status = SINGULAR
                break
            size = _max_abs(step)
            if size <= xtol:
                it -= 1  # no step taken: the iterate is within xtol of the root
                last_J, step_left = J, size
                break
            norm0, lam, phase, edge = _norm(r), 1.0, _TRIAL, OK
            xn = _axpy(x, 1.0, step)
            point, given = _unpack(xn, fixed, free), none
    if status == OK and max_iter >= 0:
        at = _unpack(x, fixed, free)
    return status, at, it, step_left, history[:steps], last_J, sol, aff, count
