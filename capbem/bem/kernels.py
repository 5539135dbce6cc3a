"""Influence coefficients and moments of ring elements: the numba kernels of (1.5).

Conventions
-----------
* Complete elliptic integrals use the *parameter* m = k**2 (scipy's
  convention); the kernels take the complementary parameter m1 = 1 - m where
  it matters, because m1 is what the geometry gives accurately.
* Lengths are scaled so that the contact radius is 1: the pressure unknown
  lives on [0, 1], and a point rho > 1 lies in the annulus or beyond.
* The operator (1.5) is u(r) = (4/p*) int p(r') G(r, r') dr' with
  G(r, r') = K(m) r' / (r + r'),  m = 4 r r' / (r + r')**2,
  1 - m = ((r - r') / (r + r'))**2. The factor 4/p* is applied by callers.

Ring elements carry a Legendre basis P_k(xi), xi in [-1, 1], times a weight:
mode 0 has weight 1 (any load), mode 1 has weight sqrt(1 - r**2), the exact
square-root behaviour of a smooth-punch pressure at its edge. Mode-1 elements
are integrated in t = sqrt(1 - r), where the weight and the Jacobian are
analytic, so Gauss-Legendre is exact to rounding away from the log singularity.
"""

import math

import numpy as np
from numba import njit, prange

from capbem.calculus.jit import JIT as _JIT, JIT_INNER as _JIT_INNER
from capbem.model.shape import profile_value, rigid_gap_volume
from .elliptic import disk_integral, ellipk_parts, green
from .linalg import lu_solve

_PI = math.pi
_TINY_M1 = 1e-300
@njit(**_JIT)
def ring_matrix_constant(x, edges):
    """Exact influence of piecewise-constant rings: D(x_i, e_{j+1}) - D(x_i, e_j)."""
    n = edges.size - 1
    out = np.empty((x.size, n))
    for i in range(x.size):
        prev = disk_integral(x[i], edges[0])
        for j in range(n):
            cur = disk_integral(x[i], edges[j + 1])
            out[i, j] = cur - prev
            prev = cur
    return out


# --- Legendre basis ------------------------------------------------------------


@njit(**_JIT_INNER)
def _legendre(xi, deg, out):
    out[0] = 1.0
    if deg >= 1:
        out[1] = xi
    for k in range(1, deg):
        out[k + 1] = ((2 * k + 1) * xi * out[k] - k * out[k - 1]) / (k + 1)


@njit(**_JIT)
def pressure_values(coeffs, edges, deg, mode, rho):
    """The expanded pressure w(rho) sum_k c_{e,k} P_k(xi_e(rho)) at radii rho (units of a); 0 off [0, 1].

    coeffs: (deg + 1) per ring, ring after ring; mode 1 multiplies by w = sqrt(1 - rho**2). A radius on an
    inner edge takes the ring outside it, the last edge the last ring.
    """
    n_el = edges.size - 1
    nb = deg + 1
    out = np.empty(rho.size)
    pk = np.empty(nb)
    for i in range(rho.size):
        r = rho[i]
        if not (0.0 <= r <= 1.0):
            out[i] = 0.0
            continue
        e = 0
        while e < n_el - 1 and edges[e + 1] <= r:
            e += 1
        x0, x1 = edges[e], edges[e + 1]
        _legendre((2.0 * r - x0 - x1) / (x1 - x0), deg, pk)
        v = 0.0
        for k in range(nb):
            v += coeffs[e * nb + k] * pk[k]
        if mode == 1:
            w2 = (1.0 - r) * (1.0 + r)
            v *= math.sqrt(0.0 if 0.0 > w2 else w2)
        out[i] = v
    return out


# --- element integrals ---------------------------------------------------------


@njit(**_JIT_INNER)
def _map_r(mode, t):
    return t if mode == 0 else 1.0 - t * t


@njit(**_JIT_INNER)
def _jac_weight(mode, t):
    """weight(r(t)) |dr/dt| for the element modes."""
    if mode == 0:
        return 1.0
    return 2.0 * t * t * math.sqrt(2.0 - t * t)


@njit(**_JIT_INNER)
def _add(rp, val, x0, x1, deg, pk, out):
    """out[k] += val P_k(xi(rp)) on the element [x0, x1]."""
    # xi may leave [-1, 1] slightly in the extension pieces; the basis is polynomial there
    xi = (2.0 * rp - x0 - x1) / (x1 - x0)
    _legendre(xi, deg, pk)
    for k in range(deg + 1):
        out[k] += val * pk[k]


@njit(**_JIT_INNER)
def _accumulate(r, rp, diff, jw, x0, x1, deg, pk, out):
    _add(rp, jw * green(r, rp, diff), x0, x1, deg, pk, out)


@njit(**_JIT_INNER)
def _offset_node(r, mode, ts, sgn, off, w, x0, x1, deg, pk, out):
    """One node at t = ts + sgn*off, with r - r'(t) formed from the offset."""
    t = ts + sgn * off
    _accumulate(r, _map_r(mode, t), _offset_diff(mode, ts, sgn, off), w * _jac_weight(mode, t), x0, x1, deg, pk, out)


@njit(**_JIT_INNER)
def _offset_diff(mode, ts, sgn, off):
    """r - r'(t) at t = ts + sgn*off, formed from the offset (no cancellation near ts)."""
    return -sgn * off if mode == 0 else (sgn * off) * (2.0 * ts + sgn * off)


@njit(**_JIT_INNER)
def _log_stretch(r, mode, ts, sgn, lam, sign, x0, x1, deg, lg_x, lg_w, pk, out):
    """sign * the integral over the offsets s in (0, lam) of t = ts + sgn s, by product integration.

    With K = A ln(1/sqrt(m1)) + B (elliptic.ellipk_parts) and m1 = ((r - r') / (r + r'))**2,
    ln(1/sqrt(m1)) = -c ln s - ln q(s) + ln(r + r'), where |r - r'| = s**c q(s): c = 1 and q = 1 (mode 0)
    or q = |2 ts + sgn s| (mode 1), and c = 2, q = 1 at the contact edge (mode 1, ts = 0). q, A, B and
    the weight are analytic on the stretch, which ends at half the distance to the kernel's next
    singularity, so the part in -ln s takes the Gauss rule of that weight (row 0 of lg) and the rest
    Gauss-Legendre (row 1): int_0^lam -ln(s) phi ds = lam (int_0^1 -ln(x) phi(lam x) dx - ln(lam) int_0^1 phi).
    """
    c = 2.0 if mode == 1 and ts == 0.0 else 1.0
    log_lam = math.log(lam)
    for row in range(2):
        for q in range(lg_x.shape[1]):
            off = lam * lg_x[row, q]
            t = ts + sgn * off
            rp = _map_r(mode, t)
            S = r + rp
            A, B = ellipk_parts((_offset_diff(mode, ts, sgn, off) / S) ** 2)
            if row == 0:
                part = c * A  # the factor of -ln s
            else:
                log_q = 0.0 if c == 2.0 or mode == 0 else math.log(abs(2.0 * ts + sgn * off))
                part = A * (math.log(S) - log_q - c * log_lam) + B
            _add(rp, sign * lam * lg_w[row, q] * _jac_weight(mode, t) * part * rp / S, x0, x1, deg, pk, out)


@njit(**_JIT_INNER)
def _piece_singular(r, mode, ts, tend, sign, scale, x0, x1, deg, gl_x, gl_w, lg_x, lg_w, pk, out):
    """sign * integral over t from ts (log singularity of G) to tend.

    Product integration on the first stretch (:func:`_log_stretch`), no longer
    than half the distance ``scale`` from ts to the kernel's next singularity;
    beyond it, pieces growing by a factor 3 with Gauss-Legendre, each at least
    half its length away from ts.
    """
    L = abs(tend - ts)
    if L == 0.0:
        return
    sgn = 1.0 if tend > ts else -1.0
    lam = 0.5 * scale if 0.5 * scale < L else L
    _log_stretch(r, mode, ts, sgn, lam, sign, x0, x1, deg, lg_x, lg_w, pk, out)
    u = lam
    while u < L:
        v = L if L < 3.0 * u else 3.0 * u
        for q in range(gl_x.size):
            _offset_node(r, mode, ts, sgn, u + (v - u) * gl_x[q], sign * gl_w[q] * (v - u), x0, x1, deg, pk, out)
        u = v


@njit(**_JIT_INNER)
def _gauss_piece(r, mode, ta, tb, x0, x1, deg, gl_x, gl_w, pk, out):
    h = tb - ta
    for q in range(gl_x.size):
        t = ta + h * gl_x[q]
        rp = _map_r(mode, t)
        _accumulate(r, rp, r - rp, gl_w[q] * h * _jac_weight(mode, t), x0, x1, deg, pk, out)


@njit(**_JIT_INNER)
def _graded_gauss(r, mode, start, stop, first, x0, x1, deg, gl_x, gl_w, pk, out):
    """Gauss-Legendre on pieces growing by 3 from ``start`` (nearest the singularity)."""
    L = abs(stop - start)
    sgn = 1.0 if stop > start else -1.0
    u = 0.0
    step = L if L < first else first
    while u < L:
        v = L if L < u + step else u + step
        if L - v < 0.5 * step:
            v = L
        a = start + sgn * u
        b = start + sgn * v
        lo = b if b < a else a
        hi = b if b > a else a
        _gauss_piece(r, mode, lo, hi, x0, x1, deg, gl_x, gl_w, pk, out)
        u = v
        step = 2.0 * v + first


@njit(**_JIT)
def element_integrals(r, mode, x0, x1, deg, gl_x, gl_w, lg_x, lg_w, eta, out):
    """out[k] = int_{x0}^{x1} w(r') P_k(xi(r')) G(r, r') dr' for k = 0..deg.

    gl_x, gl_w: Gauss-Legendre rule on [0, 1]; lg_x, lg_w: two rows, the Gauss
    rule of the weight -ln(x) on [0, 1] (calculus.quadrature.gauss_log) and
    Gauss-Legendre of as many points, for the stretch at a log singularity
    (:func:`_log_stretch`); eta: separation, in panel lengths, below which a
    point counts as near.

    The panel is split at a log singularity inside it. A singularity just
    outside (closer than 1e-3 panel lengths) is moved to the end of the pieces,
    int_{t0}^{t1} = int_{ts}^{t1} - int_{ts}^{t0}; a farther near one gets
    Gauss pieces graded toward it. A point beyond the contact edge (mode 1,
    r > 1) puts the singularity at t = i sqrt(r - 1), handled by grading
    toward t = 0.
    """
    for k in range(deg + 1):
        out[k] = 0.0
    pk = np.empty(deg + 1)
    if mode == 0:
        t0, t1 = x0, x1
    else:
        t0, t1 = math.sqrt(1.0 - x1), math.sqrt(1.0 - x0)
    h = t1 - t0
    if r == 0.0:
        # G(0, r') = pi/2 for every r' > 0: no singularity
        _gauss_piece(r, mode, t0, t1, x0, x1, deg, gl_x, gl_w, pk, out)
        return
    if mode == 1 and r > 1.0:
        # the singularity at t = +-i sqrt(r - 1) lies sqrt(t0**2 + r - 1) from the element's near end: the
        # first graded piece is that long, as a real near singularity's is its distance (below)
        near = math.sqrt(t0 * t0 + (r - 1.0))
        if near > eta * h:
            _gauss_piece(r, mode, t0, t1, x0, x1, deg, gl_x, gl_w, pk, out)
        else:
            _graded_gauss(r, mode, t0, t1, near, x0, x1, deg, gl_x, gl_w, pk, out)
        return
    # scale: the distance from ts to the kernel's next singularity (its mirrors at r' = -r) or to r' = 0,
    # where the log split of the first stretch is no longer analytic (_log_stretch): that stretch, half
    # of scale at most, keeps m1 <= 1/9, inside the log series of elliptic.ellipk_parts
    if mode == 0:
        ts = r
        scale = r  # r' = 0; the mirror at r' = -r lies twice as far
    else:
        ts = math.sqrt(0.0 if 0.0 > 1.0 - r else 1.0 - r)
        # r' = 0 at t = 1; the mirrors at t = -ts and t = +-sqrt(1 + r) lie farther
        scale = (1.0 - ts if 1.0 - ts < 2.0 * ts else 2.0 * ts) if ts > 0.0 else 1.0
    dist = ts - t1 if ts - t1 > t0 - ts else t0 - ts
    dist = 0.0 if 0.0 > dist else dist
    if dist > eta * h:
        _gauss_piece(r, mode, t0, t1, x0, x1, deg, gl_x, gl_w, pk, out)
        return
    if dist == 0.0 or dist < 1e-3 * h:
        s1 = 1.0 if ts <= t1 else -1.0
        s0 = 1.0 if ts >= t0 else -1.0
        _piece_singular(r, mode, ts, t1, s1, scale, x0, x1, deg, gl_x, gl_w, lg_x, lg_w, pk, out)
        _piece_singular(r, mode, ts, t0, s0, scale, x0, x1, deg, gl_x, gl_w, lg_x, lg_w, pk, out)
        return
    if ts < t0:
        _graded_gauss(r, mode, t0, t1, dist, x0, x1, deg, gl_x, gl_w, pk, out)
    else:
        _graded_gauss(r, mode, t1, t0, dist, x0, x1, deg, gl_x, gl_w, pk, out)


@njit(**_JIT)
def influence_matrix(pts, mode, edges, deg, gl_x, gl_w, lg_x, lg_w, eta):
    """M[i, e*(deg+1)+k] = element_integrals(pts[i], element e)[k]."""
    nb = deg + 1
    out = np.empty((pts.size, (edges.size - 1) * nb))
    for i in range(pts.size):
        for e in range(edges.size - 1):
            element_integrals(pts[i], mode, edges[e], edges[e + 1], deg, gl_x, gl_w, lg_x, lg_w, eta,
                              out[i, e * nb:(e + 1) * nb])
    return out


@njit(parallel=True, **_JIT)
def influence_matrix_parallel(pts, mode, edges, deg, gl_x, gl_w, lg_x, lg_w, eta):
    """As :func:`influence_matrix`, rows in parallel (each row is written by one thread)."""
    nb = deg + 1
    out = np.empty((pts.size, (edges.size - 1) * nb))
    for i in prange(pts.size):
        for e in range(edges.size - 1):
            element_integrals(pts[i], mode, edges[e], edges[e + 1], deg, gl_x, gl_w, lg_x, lg_w, eta,
                              out[i, e * nb:(e + 1) * nb])
    return out


@njit(**_JIT_INNER)
def _moment_panel(mode, x0, x1, deg, beta, nodes, weights, out, pk):
    """Add int w P_k r g(r) dr over one element to out[k]; g = D(r, beta), or 1 for beta = 0.

    ``out`` is a column of the caller's block: every call has the same argument types, so that numba
    compiles the panel once (a literal column index compiled it once per column).
    """
    if mode == 0:
        t0, t1 = x0, x1
    else:
        t0, t1 = math.sqrt(1.0 - x1), math.sqrt(1.0 - x0)
    L = t1 - t0
    nb = deg + 1
    for q in range(nodes.size):
        t = t0 + L * nodes[q]
        rp = _map_r(mode, t)
        xi = (2.0 * rp - x0 - x1) / (x1 - x0)
        xi = xi if xi > -1.0 else -1.0
        xi = xi if xi < 1.0 else 1.0
        _legendre(xi, deg, pk)
        c = weights[q] * L * _jac_weight(mode, t) * rp
        if beta > 0.0:
            c *= disk_integral(rp, beta)
        for k in range(nb):
            out[k] += c * pk[k]


@njit(**_JIT)
def weighted_moments(mode, edges, deg, beta, gl_x, gl_w, de_x, de_w):
    """Integrals of each basis function against r and r D(r, beta), beta >= 1.

    Returns (n_el*(deg+1), 2). With reciprocity these give the load and the
    volume of the meniscus without a double integral. D(r, beta) is singular
    only at r = beta >= 1: the element ending at the contact edge takes
    tanh-sinh, which absorbs that and the weight's end behaviour; the others,
    graded to sit a fixed fraction of their length away, take Gauss-Legendre.
    """
    n_el = edges.size - 1
    nb = deg + 1
    out = np.empty((n_el * nb, 2))
    for j in range(n_el * nb):
        out[j, 0] = 0.0
        out[j, 1] = 0.0
    pk = np.empty(nb)
    for e in range(n_el):
        block = out[e * nb:(e + 1) * nb]
        last = e == n_el - 1
        _moment_panel(mode, edges[e], edges[e + 1], deg, 0.0, gl_x, gl_w, block[:, 0], pk)
        if last:
            _moment_panel(mode, edges[e], edges[e + 1], deg, beta, de_x, de_w, block[:, 1], pk)
        else:
            _moment_panel(mode, edges[e], edges[e + 1], deg, beta, gl_x, gl_w, block[:, 1], pk)
    return out


@njit(**_JIT)
def annulus_self_integral(beta, de_x, de_w):
    """int_1^beta r D(r, beta) dr, by tanh-sinh (log endpoint behaviour at beta)."""
    L = beta - 1.0
    s = 0.0
    for q in range(de_x.size):
        r = 1.0 + L * de_x[q]
        s += de_w[q] * r * disk_integral(r, beta)
    return s * L


@njit(inline="always", **_JIT)
def annulus_terms(mode, edges, deg, beta, gl_x, gl_w, de_x, de_w, lg_x, lg_w, eta):
    """The beta-dependent data of one meniscus evaluation, in one pass.

    Returns (row, recip, self_int): row[j] the influence of basis function j at
    r = beta (:func:`influence_matrix`), recip[j] its moment against r D(r, beta)
    (column 1 of :func:`weighted_moments`) and self_int the annulus integral
    (:func:`annulus_self_integral`). A Newton step needs all three at each new b;
    one call saves the per-call overhead and the beta-independent load moments.

    Inlined into :func:`contact_response`, its only caller: numba would otherwise build,
    optimise and code-generate a library of its own holding every element integral once more, about
    7 % of the first call (docs/performance.md, session 10).
    """
    n_el = edges.size - 1
    nb = deg + 1
    row = np.empty(n_el * nb)
    for e in range(n_el):
        element_integrals(beta, mode, edges[e], edges[e + 1], deg, gl_x, gl_w, lg_x, lg_w, eta, row[e * nb:(e + 1) * nb])
    recip = np.empty((n_el * nb, 2))
    for j in range(n_el * nb):
        recip[j, 1] = 0.0
    pk = np.empty(nb)
    for e in range(n_el):
        nodes, weights = (de_x, de_w) if e == n_el - 1 else (gl_x, gl_w)
        _moment_panel(mode, edges[e], edges[e + 1], deg, beta, nodes, weights, recip[e * nb:(e + 1) * nb, 1], pk)
    return row, recip[:, 1].copy(), annulus_self_integral(beta, de_x, de_w)


DRY, RIGID_GAP, DEFORMED_GAP = 0, 1, 2  # the responses of :func:`contact_response`


@njit(inline="always", **_JIT_INNER)
def contact_response(which, lu, piv, points, kind, params, t, c, breaks, a, beta_p, load_moment, edge_row,
                     edge_moment, mode, edges, deg, beta, gl_x, gl_w, de_x, de_w, lg_x, lg_w, eta, ts_x, ts_w,
                     pgl_x, pgl_w):
    """The contact response of one evaluation on a factorised collocation system (lengths in units of a).

    The punch is the compiled profile (kind, params, t, c, breaks) of :mod:`capbem.model.shape` at
    contact radius ``a``. Solves for the dry right-hand side -f(a rho_i) / a and, unless ``which`` is
    DRY, for a unit pressure on the disk of radius ``beta_p`` (the annulus load per unit p0). Returns
    (sol, terms): sol (n, 2), the two solutions (pressure coefficients, then c / a; the second 0 when
    DRY); terms = [load moment of each, then for DEFORMED_GAP the reductions against the
    beta-dependent terms of :func:`annulus_terms`: edge-row difference of each, reciprocity moment of
    each, 4 int_1^beta r D(r, beta) dr, 4 (D(beta, beta) - D(1, beta)) (0 otherwise), then f(a), the
    rigid gap f(b) - f(a) and the rigid volume 2 pi int_a^b r (f - f(a)) dr at b = a beta (0 when
    DRY), by :func:`capbem.model.shape.rigid_gap_volume` with the rules ts_* and pgl_*]. The factor
    4 of the displacement (1.5) is applied here, as the Python wrappers apply it elsewhere.
    """
    n = points.size
    rhs = np.empty((n, 2))
    for i in range(n):
        rhs[i, 0] = -profile_value(kind, params, t, c, a * points[i]) / a
        rhs[i, 1] = 0.0 if which == DRY else 4.0 * disk_integral(points[i], beta_p)
    sol = lu_solve(lu, piv, rhs)
    terms = np.zeros(11)
    m = load_moment.size
    for j in range(m):
        for k in range(2):
            terms[k] += load_moment[j] * sol[j, k]
    f_a = profile_value(kind, params, t, c, a)
    terms[8] = f_a
    if which == DRY:
        return sol, terms
    if which == DEFORMED_GAP:
        row, recip, self_int = annulus_terms(mode, edges, deg, beta, gl_x, gl_w, de_x, de_w, lg_x, lg_w, eta)
        for j in range(row.size):
            d_row = 4.0 * row[j] - edge_row[j]
            d_rec = 4.0 * recip[j] - edge_moment[j]
            for k in range(2):
                terms[2 + k] += d_row * sol[j, k]
                terms[4 + k] += d_rec * sol[j, k]
        terms[6] = 4.0 * self_int
        terms[7] = 4.0 * (disk_integral(beta, beta) - disk_integral(1.0, beta))
    b = a * beta
    terms[9] = profile_value(kind, params, t, c, b) - f_a
    terms[10] = rigid_gap_volume(kind, params, t, c, breaks, a, b, f_a, ts_x, ts_w, pgl_x, pgl_w)
    return sol, terms
