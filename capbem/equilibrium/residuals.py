"""The independent re-check of a converged state: residuals of (1.2)-(1.7) at new points."""

from functools import lru_cache
import math

import numpy as np

from capbem.calculus.quadrature import tanh_sinh
from capbem.errors import ConvergenceError
from capbem.model.meniscus import gap, laplace_ratio, rigid_volume

__all__ = ["check_residuals", "recheck_spread", "floor_spread"]


def check_residuals(problem, state):
    """Relative residuals re-evaluated independently of the solve, keyed by equation.

    contact (1.3), edge (1.4), load (1.7) and, with the meniscus, laplace (1.2)
    and volume (1.6). The displacement is evaluated at new points (midway
    between the collocation points, and tanh-sinh nodes on the annulus), the
    volume and the load by direct quadrature of the gap and of the pressure
    instead of the reciprocity and moment identities the solve uses (the
    rigid part of the gap of a piecewise profile by the solve's own piecewise
    rule, ``meniscus.rigid_volume``: one rule across its breakpoints would
    report its own error).
    """
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            out = _residuals(problem, state)
    except ArithmeticError:
        out = {"overflow": math.inf}
    if not all(math.isfinite(v) for v in out.values()):
        raise ConvergenceError("the residual re-check is not finite: the state is beyond what double "
                               "precision resolves")
    return out


def recheck_spread(problem, state, residuals):
    """The relative spread the re-check's residuals of (1.2), (1.6) and the load leave in the unknowns.

    max_i sum_j |J^-1_ij| |r_j| with J the state's Newton Jacobian (log-unknowns against the residuals, in
    the order the solve uses them). The ladder measures a level by the next, which starts at its root: where
    the two differ by less than the rounding of the residuals (a very thin meniscus), the finer level takes
    no step and their difference is 0, while the independent re-check still sees the misfit. 0 where the
    state has no Jacobian (no free unknowns).
    """
    r = []
    if problem.effects.meniscus:
        r.append(residuals["laplace"])
        if problem.V is not None:
            r.append(residuals["volume"])
    if problem.control == "Q":
        r.append(residuals["load"])
    return _spread(state.jacobian, r)


def floor_spread(state, floor):
    """The relative spread that residuals of ``floor`` in every equation leave in the unknowns, max_i sum_j
    |J^-1_ij| floor: how far from its root Newton accepts a state, as it stops at residuals below its rounding
    floor. Unlike the re-check's residuals (whatever Newton stopped at), a function of the state alone,
    smooth from one state to the next. 0 where the state has no Jacobian."""
    n = 0 if state.jacobian is None else np.shape(state.jacobian)[0]
    return _spread(state.jacobian, [floor] * n)


def _spread(J, r):
    """max_i sum_j |J^-1_ij| |r_j|; 0 without a Jacobian (no free unknowns)."""
    if J is None or np.size(J) == 0:
        return 0.0
    J = np.asarray(J, dtype=float)
    if J.shape != (len(r), len(r)):
        raise ValueError(f"the Jacobian's shape {J.shape} does not match the {len(r)} re-checked equations")
    return float(np.max(np.abs(np.linalg.inv(J)) @ np.abs(np.asarray(r, dtype=float))))


_Y_END = 1e-4  # annulus nodes at y < _Y_END (r - a < 1e-8 (b - a)) are left out (_annulus_rule)


@lru_cache(maxsize=None)
def _annulus_rule():
    """The check's rule for int_a^b ... dr as nodes x = (r - a) / (b - a) and weights on [0, 1].

    Tanh-sinh (step 1/6 to |t| = 3.2) in y = sqrt(x), where the gap, which vanishes at a at least
    linearly (h(a) = 0, f and u Lipschitz there), makes the integrand 2 y r h ~ y**3 smooth at y = 0;
    its nodes y < _Y_END, which would add at most _Y_END**4 / 4 = 2.5e-17 of the integral, are left
    out. Their displacements, within sqrt(x (b - a) / a) of the edge in t, take graded Gauss pieces
    (one per factor 3 of the ring over that distance): the rule in y has 30 nodes, none nearer a than
    1e-8 (b - a), where one in x had 37 down to 1.7e-10 (b - a), and the check's annulus costs a third
    less. The b end, where the pressure's step puts (b - r) ln(b - r) into the gap, keeps tanh-sinh's
    clustering; on the benchmark solve the volume agrees with a rule of step 1/20 to 2e-15.
    """
    y, w = tanh_sinh(1.0 / 6.0, 3.2)
    keep = y >= _Y_END
    return y[keep] ** 2, 2.0 * y[keep] * w[keep]


def _residuals(problem, state):
    op = state.operator
    resp = state.response
    a, b, p0 = state.a, state.b, state.p0
    prof = problem.profile
    out = {}
    # midway between consecutive collocation points, where the residual is largest
    rho = op.midpoints
    u = op.midpoint_displacement(resp, p0)
    target = state.c - prof(a * rho)
    out["contact"] = float(np.max(np.abs(u - target)) / max(abs(state.c), np.max(np.abs(target)), 1e-300))
    out["edge"] = float(abs(op.pressure(resp, p0, np.array([a]))[0] + p0) / max(p0, abs(resp.q_dry) / (a * a), 1e-300))
    x, w = tanh_sinh(1.0 / 6.0, 3.2)
    # ring by ring (a row each, in one evaluation): the expansion is discontinuous across ring edges
    edges = a * op.basis.mesh.array()
    widths = np.diff(edges)
    r = edges[:-1, None] + widths[:, None] * x
    q_contact = 0.0
    for width, ring in zip(widths.tolist(), np.sum(w * r * op.pressure(resp, p0, r), axis=1).tolist()):
        q_contact += 2 * math.pi * width * ring
    q = q_contact - p0 * math.pi * (b * b - a * a) if problem.effects.meniscus else q_contact
    out["load"] = float(abs(q - state.q) / max(abs(state.q), abs(state.q_dry), 1e-300))
    if problem.effects.meniscus:
        xa, wa = _annulus_rule()
        rr = a + (b - a) * xa
        u, u_a = None, 0.0
        if problem.effects.outer_deformation:
            u_a = op.edge_displacement(resp, p0)
            u = op.displacement(resp, p0, np.append(rr, b))  # one kernel call, row by row as two would
            u, u_b = u[:-1], u[-1]
            # u(b) - u(a) differenced first: this rounding is the one the residual was always reported with
            hb = float(gap(prof, a, b, float(u_b - u_a)))
        else:
            hb = float(gap(prof, a, b))
        out["laplace"] = float(abs(laplace_ratio(problem, b, p0, hb) - 1.0))
        if prof.breakpoints(a, b).size:
            # the rigid part piece by piece: one rule across the breakpoints would report its own error
            du = 0.0 if u is None else 2 * math.pi * (b - a) * float(np.sum(wa * rr * (u - u_a)))
            vol = rigid_volume(problem, a, b) + du
        else:
            vol = 2 * math.pi * (b - a) * float(np.sum(wa * rr * gap(prof, a, rr, u, u_a)))
        ref = problem.V if problem.V is not None else state.volume
        out["volume"] = float(abs(vol / ref - 1.0))
    return out
