"""One equilibrium as the ladder answers it: :class:`Solution`, its values, estimates and fields.

The quantities it carries (:data:`QUANTITIES`) and the magnitudes their errors are relative to
(:func:`error_scales`) are defined here, beside it; :mod:`capbem.equilibrium.ladder` makes them.
"""

from dataclasses import dataclass, field

import numpy as np

from capbem.model import meniscus

__all__ = ["Solution", "QUANTITIES", "error_scales"]

QUANTITIES = ("a", "b", "p0", "c", "q", "fa")


@dataclass(frozen=True)
class Solution:
    """One equilibrium, dimensionless (lengths in L, pressures in p*, forces in p* L**2).

    error_estimate holds relative error estimates per quantity; residuals the
    relative residuals re-evaluated on a finer set of points than the solve
    used, keyed contact (1.3), edge (1.4), load (1.7), laplace (1.2) and
    volume (1.6) (:func:`capbem.equilibrium.residuals.check_residuals`). The
    fields p(r), u(r), h(r) are read through the methods below (BEM solutions
    only: a series solution carries no operator in ``state``). ``levels`` holds
    the ladder's values (a, b, p0, c, q, F_a) from which the estimate was taken:
    the levels that measured this solution (the next finer one; where the levels
    converge erratically, also the one before), then this solution's
    (:func:`level_estimates` turns them into the estimate); empty for a
    solution not from the ladder.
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
    problem: object = field(default=None, repr=False, compare=False)
    levels: tuple = field(default=(), repr=False, compare=False)

    @property
    def gamma(self):
        return self.a / self.b if self.b > 0 else 0.0

    def values(self):
        return {k: getattr(self, k) for k in QUANTITIES}

    def pressure(self, r):
        """Total contact pressure p1 - p0 at radii r in [0, a] (units of L), in p*."""
        st = self.state
        return st.operator.pressure(st.response, self.p0, r)

    def dry_pressure(self, r):
        """The dry part p1_dry of the contact pressure, at the same a, at radii r in [0, a]."""
        st = self.state
        return st.operator.basis.pressure(st.response.coef_dry, np.asarray(r, dtype=float) / self.a)

    def displacement(self, r):
        """Surface displacement u(r) at any radii r (units of L)."""
        st = self.state
        return st.operator.displacement(st.response, self.p0, r)

    def gap(self, r):
        """The gap h(r) (1.1) at radii r in [a, b]: f(r) - f(a) without the outer deformation."""
        prob = self.problem
        if not prob.effects.outer_deformation:
            return meniscus.gap(prob.profile, self.a, r)
        u_a = float(self.displacement(np.array([self.a]))[0])
        return meniscus.gap(prob.profile, self.a, r, self.displacement(r), u_a)

    def start(self):
        """The Newton start (a, delta, p0) at this solution, for a solve nearby."""
        return meniscus.start(self.a, self.b, self.p0)

    @property
    def mesh(self):
        """The ring mesh of the solve (BEM solutions), to share with nearby solves (:func:`solve_at`)."""
        return self.state.operator.basis.mesh

    def error_scales(self):
        """Magnitudes of a, b, p0, c, q, F_a against which their errors are relative."""
        return error_scales(self.state)

    def absolute_errors(self):
        """The error estimates of a, b, p0, c, q, F_a as absolute errors (dimensionless, as the values):
        each relative estimate times the magnitude it is relative to (:meth:`error_scales`)."""
        return {k: float(self.error_estimate[k] * s) for k, s in zip(QUANTITIES, self.error_scales())}

    @property
    def tol(self):
        """The tol its estimate is to meet: the problem's; None where tol sets no target, an explicit degree
        (its estimate describes that discretisation) or no estimate (the series)."""
        num = self.problem.numerics if self.problem is not None else None
        return None if num is None or num.degree is not None or not self.error_estimate else num.tol

    def above_tol(self):
        """{quantity: relative estimate} of the estimates above :attr:`tol`; empty where it is met or None.

        A ladder solution lands here only where double precision cannot resolve the state to tol: a load
        near the pull-off, where dq/da -> 0 magnifies the load's error in a, or a very thin meniscus (the
        residual re-check's spread, :func:`rechecked`). The estimate is honest there; tol is not met. At a
        fixed Laplace pressure ``volume`` is here too, with the re-check's relative misfit of the volume,
        where that is above tol.
        """
        tol = self.tol
        if tol is None:
            return {}
        out = {k: float(v) for k, v in self.error_estimate.items() if not v <= tol}
        prob = self.problem
        if prob.effects.meniscus and prob.V is None and not self.residuals.get("volume", 0.0) <= tol:
            # at a fixed Laplace pressure the volume is derived, with no estimate of its own; the re-check's
            # direct quadrature disagreeing with it beyond tol (a thin meniscus, whose volume by reciprocity
            # cancels 1e4:1 or more: x10 off, or negative) says it is not resolved to tol
            out["volume"] = float(self.residuals["volume"])
        return out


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
