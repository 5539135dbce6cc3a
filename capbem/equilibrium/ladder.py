"""Tolerance-driven BEM solves of one dimensionless problem.

A solve runs the Newton loop of :mod:`capbem.capillary` on a sequence of
discretisations of rising polynomial degree on one graded mesh. The pressure
converges geometrically in the degree (the basis carries the edge
singularity, the mesh grading the nearby singularity at r = b), so with three
successive levels x_{k-2}, x_{k-1}, x_k the error of x_k is estimated as
|x_k - x_{k-1}|**2 / |x_{k-1} - x_{k-2}| (the geometric tail, Aitken), reported
with a safety factor 2. The sequence stops when this estimate is below ``tol``
for a, b, p0, c, q and F_a.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from capbem.calculus.roots import find_root
from capbem.equilibrium.newton import (
    Discretisation, Evaluator, rigid_laplace_pressure, rigid_volume, simplified_geometry, solve_state,
)
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.calculus.quadrature import tanh_sinh

__all__ = ["Solution", "QUANTITIES", "DEGREES", "solve_at", "initial_state", "gamma_start", "mesh_delta",
           "error_scales"]

QUANTITIES = ("a", "b", "p0", "c", "q", "fa")
DEGREES = (2, 4, 6, 8, 10, 12, 14, 16, 20, 24, 28, 32)
# the geometric-tail estimate runs 1.1-1.5 times below the true error in the
# cross-check against the series (benchmarks/accuracy_vs_time.py); reported x2
_SAFETY = 2.0
_FLOOR = 2e-13  # Newton stops at relative residuals ~1e-13 (times the conditioning): the accuracy floor


@dataclass(frozen=True)
class Solution:
    """One equilibrium, dimensionless (lengths in L, pressures in p*, forces in p* L**2).

    error_estimate holds relative error estimates per quantity; residuals the
    relative residuals of (1.2), (1.3), (1.4), (1.6), (1.7) re-evaluated on a
    finer set of points than the solve used.
    """

    a: float
    b: float
    p0: float
    c: float
    q: float
    fa: float
    volume: float
    stable: bool | None
    error_estimate: dict
    residuals: dict
    rings: int
    degree: int
    iterations: int
    history: tuple
    state: object = field(repr=False, compare=False)

    @property
    def gamma(self):
        return self.a / self.b if self.b > 0 else 0.0

    def values(self):
        return {k: getattr(self, k) for k in QUANTITIES}


def mesh_delta(problem, a, b):
    """Relative distance from the contact edge to the nearest singularity of the effective punch."""
    deltas = []
    if problem.effects.meniscus and b > a:
        deltas.append(b / a - 1.0)
    rmax = problem.profile.r_max
    if math.isfinite(rmax):
        deltas.append(rmax / a - 1.0)
    return min(deltas) if deltas else None


def _origin_layers(problem):
    return 0 if problem.profile.smooth_in_r2 else 6


def initial_state(problem, a):
    """(a, delta, p0) of the simplified approach at contact radius a: the Newton start."""
    if not problem.effects.meniscus:
        return a, 0.0, 0.0
    b, p0 = simplified_geometry(problem, a)
    return a, b / a - 1.0, p0


def gamma_start(problem):
    """Contact radius of the simplified approach at fixed gamma = a/b (rigid gap)."""
    g = problem.value
    prof = problem.profile
    rule = tanh_sinh()
    k2 = 2.0 * problem.K * problem.cos_theta

    def resid(log_a):
        a = math.exp(log_a)
        b = a / g
        if problem.P0 is not None:
            lap = problem.P0 + (problem.K / b if problem.effects.azimuthal_curvature else 0.0)
            return math.log(float(prof(b) - prof(a)) * lap / k2)
        return math.log(rigid_volume(problem, a, b, rule) / problem.V)

    lo, hi = math.log(1e-12), math.log(min(1e6, prof.r_max * g * 0.999))
    if resid(lo) * resid(hi) > 0:
        raise NoEquilibrium(f"no contact radius fits gamma = {g} with the rigid gap")
    a = math.exp(find_root(resid, lo, hi, xtol=1e-14))
    b = a / g
    p0 = problem.P0 if problem.P0 is not None else rigid_laplace_pressure(problem, a, b)
    return a, 1.0 / g - 1.0, p0


def _levels(problem):
    num = problem.numerics
    if num.degree is not None:
        d = num.degree
        # two coarser companions give the error estimate of an explicit discretisation;
        # below degree 4 a finer companion does, and the solution stays at degree d
        return ((d - 4, d - 2, d) if d >= 4 else (d + 2, d)), True
    return DEGREES, False


def error_scales(state):
    """Magnitudes against which the errors are relative.

    q and c are sums of a dry part and a capillary part that can cancel
    (q crosses zero along every curve), so their errors are measured against
    the sum of the magnitudes of the two parts.
    """
    r = state.response
    p0 = state.p0
    return np.array([
        abs(state.a),
        abs(state.b),
        abs(state.p0),
        abs(r.c_dry) + abs(p0 * r.c_p),
        abs(r.q_dry) + abs(p0 * r.q_p),
        abs(state.fa),
    ])


def _estimate(x2, x1, x0, scale):
    """Geometric-tail error estimate of the newest value x0 from three levels."""
    d1 = abs(x0 - x1)
    d2 = abs(x1 - x2)
    scale = max(scale, 1e-300)
    if d2 <= _FLOOR * scale:
        return max(d1, _FLOOR * scale) / scale
    ratio = min(d1 / d2, 1.0)
    return max(_SAFETY * d1 * ratio, _FLOOR * scale) / scale


def solve_at(problem, start, check=True, stability=True):
    """Solve ``problem`` (alpha, gamma or Q control) from ``start`` = (a, delta, p0).

    Returns a :class:`Solution` whose error estimate meets ``problem.numerics.tol``
    (or, with an explicit degree, the estimate of that discretisation).
    """
    tol = problem.numerics.tol
    if problem.control == "Q" and not problem.effects.meniscus and problem.value <= 0:
        raise NoEquilibrium(
            f"a dry smooth punch carries no tensile load (Q = {problem.value:g}); the pull-off force is 0",
            pulloff=0.0,
        )
    degrees, explicit = _levels(problem)
    a0, d0, p00 = start
    delta = mesh_delta(problem, a0, a0 * (1 + d0))
    rings = problem.numerics.rings
    layers = _origin_layers(problem)
    values = []
    state = None
    total_it = 0
    for k, deg in enumerate(degrees):
        disc = Discretisation(rings, deg, delta)
        ev = Evaluator(problem, disc.basis(layers))
        state = solve_state(problem, ev, a0, d0, p00, max_iter=problem.numerics.max_iter,
                            jacobian=state.jacobian if state is not None else None)
        total_it += state.iterations
        if k == 0:
            # the mesh follows the converged state, not the start, so that a
            # solve is a function of the problem alone
            delta = mesh_delta(problem, state.a, state.b)
            basis = Discretisation(rings, deg, delta).basis(layers)
            if basis.mesh != ev.basis.mesh:
                ev = Evaluator(problem, basis)
                state = solve_state(problem, ev, state.a, state.b / state.a - 1.0, state.p0 or p00)
        a0, d0, p00 = state.a, (state.b / state.a - 1.0) if state.b > state.a else 0.0, state.p0
        values.append(np.array([state.a, state.b, state.p0, state.c, state.q, state.fa]))
        if len(values) >= 2:
            sc = error_scales(state)
            if len(values) >= 3:
                est = {q: _estimate(values[-3][i], values[-2][i], values[-1][i], sc[i])
                       for i, q in enumerate(QUANTITIES)}
            else:
                est = {q: max(abs(values[-1][i] - values[-2][i]), _FLOOR * sc[i]) / max(sc[i], 1e-300)
                       for i, q in enumerate(QUANTITIES)}
            if problem.control == "alpha":
                est["a"] = 0.0
            if not problem.effects.meniscus:
                est["b"] = est["a"]
                est["p0"] = 0.0
            if (explicit and k == len(degrees) - 1) or (not explicit and len(values) >= 3 and max(est.values()) < tol):
                break
    else:
        raise ConvergenceError(
            f"the error estimate {max(est.values()):.2e} did not reach tol = {tol:g} by degree "
            f"{degrees[-1]}; loosen tol or give rings",
            [h for h in state.history],
            {"a": state.a, "b": state.b, "p0": state.p0},
        )
    stable = _stability(problem, ev, state) if stability else None
    residuals = check_residuals(problem, state) if check else {}
    return Solution(
        a=state.a,
        b=state.b,
        p0=state.p0,
        c=state.c,
        q=state.q,
        fa=state.fa,
        volume=state.volume,
        stable=stable,
        error_estimate=est,
        residuals=residuals,
        rings=ev.basis.mesh.rings,
        degree=ev.basis.degree,
        iterations=total_it,
        history=state.history,
        state=state,
    )


def _stability(problem, evaluator, state):
    """Sign of dq/da along the curve at fixed liquid, by implicit differentiation.

    With x the free meniscus unknowns (log delta, and log p0 under the volume
    control) and F(a, x) = 0 the equations (1.2) [and (1.6)], the slope is
    dq/da = q_a - q_x F_x^{-1} F_a. F_x and the a-derivatives are forward
    differences on the converged state: two extra linear solves.
    """
    if not problem.effects.meniscus:
        return True
    probe = problem.replace(control="alpha", value=state.a)
    a, p0 = state.a, state.p0
    d = state.b / a - 1.0
    h = 1e-7
    f0, aff0 = evaluator.residuals(a, d, p0)
    q0 = aff0.response.q(p0)
    fa, affa = evaluator.residuals(a * (1 + h), d, p0)
    cols = [(evaluator.residuals(a, d * (1 + h), p0)[0] - f0) / h]
    qx = [(evaluator.affine(a, d * (1 + h)).response.q(p0) - q0) / h]
    if probe.P0 is None:
        cols.append((evaluator.residuals(a, d, p0 * (1 + h), aff0)[0] - f0) / h)
        qx.append(aff0.response.q_p * p0)
    Fx = np.column_stack(cols)
    dx = np.linalg.solve(Fx, -(fa - f0) / h)
    slope = (affa.response.q(p0) - q0) / h + float(np.dot(qx, dx))
    return bool(slope > 0)


def check_residuals(problem, state):
    """Relative residuals of (1.2)-(1.7) re-evaluated independently of the solve.

    The displacement is evaluated at new points (midway between the
    collocation points, and tanh-sinh nodes on the annulus), the volume and the load by direct
    quadrature of the gap and of the pressure instead of the reciprocity and
    moment identities the solve uses.
    """
    op = state.operator
    resp = state.response
    a, b, p0 = state.a, state.b, state.p0
    prof = problem.profile
    out = {}
    # midway between consecutive collocation points, where the residual is largest
    pts = op.points
    rho = 0.5 * (pts[:-1] + pts[1:])
    u = op.displacement(resp, p0, a * rho)
    target = state.c - prof(a * rho)
    out["contact"] = float(np.max(np.abs(u - target)) / max(abs(state.c), np.max(np.abs(target)), 1e-300))
    out["edge"] = float(abs(op.pressure(resp, p0, np.array([a]))[0] + p0) / max(p0, abs(resp.q_dry) / (a * a), 1e-300))
    x, w = tanh_sinh(1.0 / 6.0, 3.2)
    # ring by ring: the expansion is discontinuous across ring edges
    edges = a * op.basis.mesh.array()
    q_contact = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        r = lo + (hi - lo) * x
        q_contact += 2 * math.pi * (hi - lo) * float(np.sum(w * r * op.pressure(resp, p0, r)))
    q = q_contact - p0 * math.pi * (b * b - a * a) if problem.effects.meniscus else q_contact
    out["load"] = float(abs(q - state.q) / max(abs(state.q), abs(state.q_dry), 1e-300))
    if problem.effects.meniscus:
        ua = op.displacement(resp, p0, np.array([a]))[0]
        rr = a + (b - a) * x
        h = prof(rr) - prof(a)
        hb = float(prof(b) - prof(a))
        if problem.effects.outer_deformation:
            h = h + op.displacement(resp, p0, rr) - ua
            hb += float(op.displacement(resp, p0, np.array([b]))[0] - ua)
        lap = p0 + (problem.K / b if problem.effects.azimuthal_curvature else 0.0)
        out["laplace"] = float(abs(lap * hb / (2 * problem.K * problem.cos_theta) - 1.0))
        vol = 2 * math.pi * (b - a) * float(np.sum(w * rr * h))
        ref = problem.V if problem.V is not None else state.volume
        out["volume"] = float(abs(vol / ref - 1.0))
    return out
