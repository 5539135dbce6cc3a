"""The independent re-check of a converged state: residuals of (1.2)-(1.7) at new points."""

from functools import lru_cache
import math

import numpy as np

from capbem.calculus.quadrature import tanh_sinh
from capbem.errors import ConvergenceError
from capbem.model.meniscus import gap, laplace_ratio, rigid_volume

__all__ = ["check_residuals"]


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


_A_END = 1e-12  # annulus nodes nearer a than this fraction of b - a are left out (_annulus_rule)


@lru_cache(maxsize=None)
def _annulus_rule():
    """The check's tanh-sinh rule on [0, 1] without its nodes x < _A_END at the contact edge.

    The gap vanishes there at least linearly (h(a) = 0, f and u are Lipschitz at a), so those nodes
    add at most sum w x over them, 2e-27 of (b - a)**2 h'(a): nothing in double precision. Their
    displacements, at t = sqrt(x (b - a) / a) from the edge, take graded Gauss pieces (as many as
    the ring has factors 3 over that t): the three nodes cost a sixth of the check's annulus.
    """
    x, w = tanh_sinh(1.0 / 6.0, 3.2)
    keep = x >= _A_END
    return x[keep], w[keep]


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
    # ring by ring: the expansion is discontinuous across ring edges
    edges = a * op.basis.mesh.array()
    q_contact = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        r = lo + (hi - lo) * x
        q_contact += 2 * math.pi * (hi - lo) * float(np.sum(w * r * op.pressure(resp, p0, r)))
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
