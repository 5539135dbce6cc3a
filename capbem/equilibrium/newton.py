"""Capillary equilibrium on one discretisation: the Newton loop on (a, b, p0).

The unknowns are the contact radius a, the meniscus radius b = a (1 + delta)
and the Laplace pressure p0; the penetration c and the pressure p(r) follow
from the linear contact step (:mod:`capbem.contact`). The equations are

* Laplace (1.2):  p0 h(b) = 2 K cos(theta)   [+ K/b with the azimuthal term]
* volume  (1.6):  2 pi int_a^b r h(r) dr = V
* load    (1.7):  2 pi int_0^b r p(r) dr = Q

with the gap h(r) = f(r) - f(a) + u(r) - u(a) (1.1). The control fixes some
of (a, delta or gamma, p0, V, Q); Newton runs on the rest, in logarithms so
that a, b - a and p0 stay positive. At fixed (a, b) every quantity is affine
in p0, which gives the p0 column of the Jacobian exactly; the a and b columns
are central differences. The step is damped by backtracking on the residual.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from capbem.calculus.roots import find_root
from capbem.bem.operator import ContactOperator
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.bem.mesh import contact_mesh
from capbem.bem.basis import RingBasis
from capbem.calculus.quadrature import tanh_sinh

__all__ = ["Affine", "Discretisation", "State", "Evaluator", "solve_state", "simplified_geometry",
           "rigid_volume", "rigid_laplace_pressure"]


@dataclass(frozen=True)
class Discretisation:
    """Rings and degree of the pressure expansion, and the grading target delta."""

    rings: int
    degree: int
    delta: float | None

    def basis(self, origin_layers=0):
        mesh = contact_mesh(self.rings, self.delta, origin_layers=origin_layers)
        return RingBasis(mesh, self.degree, weighted=True)


@dataclass(frozen=True)
class Affine:
    """Gap at b, meniscus volume and load at fixed (a, delta): X = X0 + p0 X1."""

    h0: float
    h1: float
    v0: float
    v1: float
    response: object
    h_mag: tuple = (0.0, 0.0)
    v_mag: tuple = (0.0, 0.0)

    def conditioning(self, p0):
        """Sum of the magnitudes of the terms of h(b) and of V over their values.

        Rounding in the residuals of (1.2) and (1.6) is eps times these.
        """
        h = abs(self.h0 + p0 * self.h1)
        v = abs(self.v0 + p0 * self.v1)
        kh = (self.h_mag[0] + p0 * self.h_mag[1]) / h if h > 0 else 1.0
        kv = (self.v_mag[0] + p0 * self.v_mag[1]) / v if v > 0 else 1.0
        return max(1.0, kh, kv)


@dataclass(frozen=True)
class State:
    """A converged equilibrium on one discretisation (dimensionless)."""

    a: float
    b: float
    p0: float
    c: float
    q: float
    q_dry: float
    volume: float
    h_b: float
    iterations: int
    history: tuple
    response: object = field(repr=False)
    operator: object = field(repr=False, compare=False)
    jacobian: object = field(default=None, repr=False, compare=False)

    @property
    def gamma(self):
        return self.a / self.b if self.b > 0 else 0.0

    @property
    def fa(self):
        """Adhesion force (3.1): dry load at the same a minus the load."""
        return self.q_dry - self.q


def _profile_integral(profile, a, b, rule):
    """int_a^b r (f(r) - f(a)) dr by tanh-sinh (f may be singular at r = b only mildly)."""
    x, w = rule
    r = a + (b - a) * x
    return (b - a) * float(np.sum(w * r * (profile(r) - profile(a))))


def rigid_volume(problem, a, b, rule=None):
    """Meniscus volume 2 pi int_a^b r (f(r) - f(a)) dr with the rigid gap (1.6)."""
    return 2.0 * math.pi * _profile_integral(problem.profile, a, b, rule or tanh_sinh())


def rigid_laplace_pressure(problem, a, b):
    """Laplace pressure (1.2) with the rigid gap h(b) = f(b) - f(a) (and the azimuthal term if on)."""
    p0 = 2.0 * problem.K * problem.cos_theta / float(problem.profile(b) - problem.profile(a))
    return p0 - problem.K / b if problem.effects.azimuthal_curvature else p0


def simplified_geometry(problem, a):
    """Meniscus radius and Laplace pressure with the outer deformation ignored.

    The rigid gap h = f(r) - f(a) in (1.2) and (1.6); this is the paper's
    simplified approach (2.21)-(2.22) for any profile, computed by quadrature.
    Returns (b, p0).
    """
    rule = tanh_sinh()
    rmax = problem.profile.r_max

    if problem.P0 is not None:
        # h(b) = 2 K cos / (P0 [+ K/b]) fixes b
        def g(b):
            return rigid_laplace_pressure(problem, a, b) - problem.P0
    else:
        def g(b):
            return rigid_volume(problem, a, b, rule) - problem.V

    lo = a * (1.0 + 1e-14)
    hi = min(a * 2.0, rmax * (1.0 - 1e-12))
    while g(hi) * g(lo) > 0:
        if hi >= rmax * (1.0 - 1e-12) or hi > 1e12 * max(a, 1e-300):
            raise NoEquilibrium(
                f"no meniscus radius fits the liquid at a = {a:.6g} with the rigid gap"
                + (f" within the profile (r_max = {rmax:.6g})" if math.isfinite(rmax) else "")
            )
        hi = min(a + 2.0 * (hi - a), rmax * (1.0 - 1e-12))
    b = find_root(g, lo, hi, xtol=1e-15 * a)
    p0 = problem.P0 if problem.P0 is not None else rigid_laplace_pressure(problem, a, b)
    return b, p0


class Evaluator:
    """Residuals of (1.2), (1.6), (1.7) on one ring basis, with its factorised operator."""

    def __init__(self, problem, basis):
        self.problem = problem
        self.basis = basis
        self.op = ContactOperator(basis)
        self._rule = tanh_sinh()

    def affine(self, a, delta):
        """Gap at b and meniscus volume at (a, b = a (1 + delta)), affine in p0."""
        prob = self.problem
        prof = prob.profile
        if a >= prof.r_max:
            raise NoEquilibrium(f"the contact radius {a:.6g} reaches the edge of the punch profile "
                                f"(r_max = {prof.r_max:.6g})")
        if not prob.effects.meniscus:
            return Affine(0.0, 0.0, 0.0, 0.0, self.op.solve(prof, a))
        gamma = 1.0 / (1.0 + delta)
        beta = 1.0 + delta
        b = a * beta
        if b >= prof.r_max:
            raise NoEquilibrium(
                f"the meniscus (b = {b:.6g}) reaches the edge of the punch profile (r_max = {prof.r_max:.6g})"
            )
        resp = self.op.solve(prof, a, gamma)
        df = float(prof(b) - prof(a))
        vf = 2.0 * math.pi * _profile_integral(prof, a, b, self._rule)
        if not prob.effects.outer_deformation:
            return Affine(df, 0.0, vf, 0.0, resp)
        row = self.basis.displacement_matrix(np.array([beta]))[0] - self.op.edge_row
        w_b = self.op.annulus_edge_displacement(beta)
        # u(b) - u(a), each part affine in p0
        row_dry, row_p = float(row @ resp.coef_dry), float(row @ resp.coef_p)
        du_dry = a * row_dry
        du_p = a * (row_p - w_b)
        # int_a^b r (u - u(a)) dr by reciprocity; u(a) = c - f(a) from the edge collocation
        recip = self.basis.moments(beta)[:, 1] - self.op.edge_moment
        rec_dry, rec_p = float(recip @ resp.coef_dry), float(recip @ resp.coef_p)
        S = self.op.annulus_self_work(beta)
        ua_dry = resp.c_dry - float(prof(a))
        ua_p = resp.c_p
        ring = 0.5 * (b * b - a * a)
        iu_dry = a ** 3 * rec_dry - ua_dry * ring
        iu_p = a ** 3 * (rec_p - S) - ua_p * ring
        # magnitudes of the terms, for the rounding floor of the residuals
        h_mag = (abs(df) + a * abs(row_dry) + abs(ua_dry), abs(du_p) + abs(ua_p))
        t_dry = a ** 3 * abs(rec_dry) + abs(ua_dry * ring)
        t_p = a ** 3 * (abs(rec_p) + abs(S)) + abs(ua_p * ring)
        v_mag = (abs(vf) + 2.0 * math.pi * t_dry, 2.0 * math.pi * t_p)
        return Affine(df + du_dry, du_p, vf + 2.0 * math.pi * iu_dry, 2.0 * math.pi * iu_p, resp, h_mag, v_mag)

    def residuals(self, a, delta, p0, aff=None):
        """Relative residuals of the equations the control uses, and the affine data."""
        prob = self.problem
        aff = aff or self.affine(a, delta)
        res = []
        if prob.effects.meniscus:
            h = aff.h0 + p0 * aff.h1
            k2 = 2.0 * prob.K * prob.cos_theta
            lap = p0 + (prob.K / (a * (1.0 + delta)) if prob.effects.azimuthal_curvature else 0.0)
            res.append(lap * h / k2 - 1.0)
            if prob.V is not None:
                res.append((aff.v0 + p0 * aff.v1) / prob.V - 1.0)
        if prob.control == "Q":
            q = aff.response.q(p0)
            scale = abs(prob.value) + abs(aff.response.q_dry) + abs(p0 * math.pi * (a * (1 + delta)) ** 2)
            res.append((q - prob.value) / scale)
        return np.array(res), aff


def _unpack(problem, x, fixed):
    """Map the log-unknown vector to (a, delta, p0)."""
    vals = dict(fixed)
    for name, v in zip(_free_names(problem), x):
        vals[name] = math.exp(v)
    return vals["a"], vals.get("delta", 0.0), vals.get("p0", 0.0)


def _free_names(problem):
    names = []
    if problem.control == "Q":
        names.append("a")
    if problem.control == "gamma":
        names.append("a")
    if problem.effects.meniscus:
        if problem.control in ("alpha", "Q"):
            names.append("delta")
        if problem.P0 is None:
            names.append("p0")
    return names


def solve_state(problem, evaluator, a0, delta0, p00, tol=1e-13, max_iter=60, jacobian=None):
    """Damped Newton from (a0, delta0, p00) on the free unknowns of ``problem``.

    Returns a :class:`State`; raises ConvergenceError (with the residual
    history and the last iterate) or NoEquilibrium.
    """
    names = _free_names(problem)
    if problem.control == "alpha":
        a0 = problem.value
    elif problem.control == "gamma":
        delta0 = 1.0 / problem.value - 1.0
    start = {"a": a0, "delta": delta0, "p0": p00 if problem.P0 is None else problem.P0}
    fixed = {k: v for k, v in start.items() if k not in names}
    x = np.array([math.log(start[k]) for k in names])
    history = []

    def evaluate(xv, aff=None):
        a, d, p0 = _unpack(problem, xv, fixed)
        return evaluator.residuals(a, d, p0, aff)

    r, aff = evaluate(x)
    history.append(tuple(float(v) for v in r))
    it = 0
    # a Jacobian from a nearby solve (the previous degree) starts the chord iteration
    J = jacobian if jacobian is not None and np.shape(jacobian) == (len(r), len(names)) else None
    last_J = J
    def floor(aff_, xv):
        # rounding in the residuals scales with the cancellation in h(b) and V
        return tol * aff_.conditioning(_unpack(problem, xv, fixed)[2])

    while names and np.max(np.abs(r)) > floor(aff, x):
        if it >= max_iter:
            a, d, p0 = _unpack(problem, x, fixed)
            raise ConvergenceError(
                f"Newton did not converge in {max_iter} iterations; try more rings, "
                "a continuation start from a nearby state, or the contact-radius control",
                history,
                {"a": a, "b": a * (1 + d), "p0": p0},
            )
        it += 1
        fresh = J is None
        if fresh:
            # forward differences; the p0 column reuses the solve (everything is affine in p0)
            J = np.empty((len(r), len(names)))
            for j, name in enumerate(names):
                h = 1e-7
                xp = x.copy()
                xp[j] += h
                J[:, j] = (evaluate(xp, aff if name == "p0" else None)[0] - r) / h
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            step = np.linalg.lstsq(J, -r, rcond=None)[0]
        if not np.all(np.isfinite(step)):
            a, d, p0 = _unpack(problem, x, fixed)
            raise ConvergenceError("singular Newton Jacobian", history, {"a": a, "b": a * (1 + d), "p0": p0})
        # keep each log-step modest, then backtrack on the residual norm
        big = np.max(np.abs(step))
        if big > 1.0:
            step = step / big
        lam = 1.0
        norm0 = np.linalg.norm(r)
        while True:
            xn = x + lam * step
            try:
                rn, affn = evaluate(xn)
                ok = np.all(np.isfinite(rn)) and np.linalg.norm(rn) < (1 - 1e-4 * lam) * norm0
            except NoEquilibrium:
                ok = False
            if ok or lam < 1e-4:
                break
            lam *= 0.5
        if not ok and not fresh:
            J = None  # a stale Jacobian misled the step: retry with a fresh one
            continue
        if not ok:
            a, d, p0 = _unpack(problem, x, fixed)
            if np.linalg.norm(r) < 1e3 * floor(aff, x):
                break  # stalled at the rounding floor of the residuals
            raise ConvergenceError(
                "Newton line search failed; the state may be beyond a turning point: "
                "trace the curve with sweep or solve at a given contact radius",
                history,
                {"a": a, "b": a * (1 + d), "p0": p0},
            )
        last_J = J
        if np.linalg.norm(rn) > 0.1 * norm0:
            J = None  # slow contraction: refresh the Jacobian (chord steps otherwise)
        x, r, aff = xn, rn, affn
        history.append(tuple(float(v) for v in r))
    a, d, p0 = _unpack(problem, x, fixed)
    resp = aff.response
    b = a * (1.0 + d) if problem.effects.meniscus else a
    return State(
        a=a,
        b=b,
        p0=p0,
        c=resp.c(p0),
        q=resp.q(p0),
        q_dry=resp.q_dry,
        volume=aff.v0 + p0 * aff.v1,
        h_b=aff.h0 + p0 * aff.h1,
        iterations=it,
        history=tuple(history),
        response=resp,
        operator=evaluator.op,
        jacobian=last_J,
    )
