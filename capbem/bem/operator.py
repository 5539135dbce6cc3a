"""The smooth-punch contact under a given annulus load: the linear step of every solve.

For a contact radius a, a meniscus radius b = a/gamma and a Laplace pressure
p0, the pressure is p = p1 - p0 on [0, a] and -p0 on (a, b], with p1(a) = 0
(1.3)-(1.4). In units of a (rho = r/a) the operator scales exactly,
u(a rho) = a * U(rho), so the collocation matrix depends on the mesh alone
and is factorised once: every a, b and p0 reuses it.

Collocation: u(r_i) = c - f(r_i) at the Gauss points of every ring and at the
contact edge rho = 1; p1 = sqrt(1 - rho**2) * (piecewise Legendre) makes the
smoothness condition (1.4) hold exactly, and the extra point fixes c.
The response is linear in p0, so each solve returns the dry part and the
part per unit p0, and everything downstream is affine in p0.
"""

from functools import lru_cache
import math
from typing import NamedTuple

import numpy as np

from capbem.bem import kernels, linalg
from capbem.bem.basis import _ETA, _rules, disk_displacement
from capbem.errors import ConvergenceError
from capbem.model.meniscus import volume_rules

__all__ = ["ContactOperator", "LinearResponse", "MeniscusTerms", "contact_operator"]


class LinearResponse(NamedTuple):
    """Contact response at fixed (a, gamma), affine in p0: X = X_dry + p0 * X_p.

    coef_*: pressure coefficients of p1 in units of p*; c_*: penetration;
    q_*: load 2 pi int_0^b r p dr (the -pi b**2 of the annulus is in q_p).
    Immutable; a named tuple rather than a frozen dataclass because every
    Newton evaluation builds one, and a named tuple builds 6x faster.
    """

    a: float
    gamma: float
    coef_dry: np.ndarray
    coef_p: np.ndarray
    c_dry: float
    c_p: float
    q_dry: float
    q_p: float

    def coef(self, p0):
        return self.coef_dry + p0 * self.coef_p

    def c(self, p0):
        return self.c_dry + p0 * self.c_p

    def q(self, p0):
        return self.q_dry + p0 * self.q_p


class MeniscusTerms(NamedTuple):
    """The b-dependent displacements of one meniscus evaluation, each affine in p0 (units of a).

    row_*: u(b) - u(a) of the contact pressure, per the dry and the unit-p0 solution; rec_*: its
    reciprocity moment against the annulus, int_1^beta r (u_beta - u_1) p dr; self_work:
    4 int_1^beta r D(r, beta) dr, the annulus' own share; edge_p: 4 (D(beta, beta) - D(1, beta)),
    the annulus load's own u(b) - u(a); f_a, rigid_gap, rigid_volume: the profile's share of h(b) and
    of the volume (:func:`capbem.model.meniscus.rigid_volume`), computed in the same call.
    """

    row_dry: float
    row_p: float
    rec_dry: float
    rec_p: float
    self_work: float
    edge_p: float
    f_a: float  # f(a), and the rigid gap f(b) - f(a) and volume (1.6) of capbem.model.shape, in units of L
    rigid_gap: float
    rigid_volume: float


_LAPACK_FROM = 300  # unknowns from which LAPACK's blocked LU beats the numba kernel (benchmarks/cost_scaling.py)


def _factor(A):
    """LU in LAPACK getrf layout: capbem's kernel for the usual small systems, LAPACK for wide meshes.

    Both give the same layout and partial pivoting, so :func:`linalg.lu_solve`
    serves either; scipy.linalg is imported only when a system is that large.
    """
    if A.shape[0] < _LAPACK_FROM:
        return linalg.lu_factor(A)
    import scipy.linalg

    lu, piv = scipy.linalg.lu_factor(A, check_finite=False)
    return np.ascontiguousarray(lu), piv.astype(np.int64)


class ContactOperator:
    """Collocation system of one ring basis, factorised once.

    Parameters
    ----------
    basis : RingBasis
        A weighted basis (the smooth-punch pressure) on [0, 1].
    """

    def __init__(self, basis):
        if not basis.weighted:
            raise ValueError("the smooth-punch contact needs the weighted basis")
        self.basis = basis
        self.points = np.append(basis.collocation_points(), 1.0)
        M = basis.displacement_matrix(self.points)
        A = np.empty((M.shape[0], M.shape[1] + 1))
        A[:, :-1] = M
        A[:, -1] = -1.0
        lu, piv = _factor(A)
        if not np.all(np.isfinite(lu)) or np.min(np.abs(np.diag(lu))) == 0.0:
            raise ConvergenceError(f"the collocation matrix of {basis.mesh.rings} rings, degree "
                                   f"{basis.degree} is singular; change rings or degree")
        self._lu = (lu, piv)
        edge = basis.moments(1.0)
        self.load_moment = edge[:, 0]
        # int p_j r u_1 dr: the beta-independent half of the reciprocity volume
        self.edge_moment = edge[:, 1]
        self.edge_row = M[-1]
        self._midpoint_matrix = None  # built by the first residual check on this mesh
        self._edges = basis.mesh.array()
        self._rules = _rules(basis.degree)
        self._rhs = (None, None, None)  # (profile, a, rhs): the solves at one contact radius share it

    def _solve(self, rhs):
        lu, piv = self._lu
        return linalg.lu_solve(lu, piv, np.ascontiguousarray(rhs))

    def solve(self, profile, a, gamma=None):
        """Contact response at radius a with a meniscus to b = a/gamma (None: dry)."""
        rhs_f = self._profile_rhs(profile, a)
        if gamma is None:
            sol = self._solve(rhs_f[:, None])[:, 0]
            zero = np.zeros_like(sol[:-1])
            q = 2.0 * math.pi * a * a * float(self.load_moment @ sol[:-1])
            return LinearResponse(a, 0.0, sol[:-1], zero, a * sol[-1], 0.0, q, 0.0)
        beta = 1.0 / gamma
        rhs_p = disk_displacement(self.points, beta)
        sol = self._solve(np.column_stack([rhs_f, rhs_p]))
        m = self.load_moment
        q_dry = 2.0 * math.pi * a * a * float(m @ sol[:-1, 0])
        q_p = 2.0 * math.pi * a * a * float(m @ sol[:-1, 1]) - math.pi * (a * beta) ** 2
        return LinearResponse(
            a, gamma, sol[:-1, 0], sol[:-1, 1], a * sol[-1, 0], a * sol[-1, 1], q_dry, q_p
        )

    def meniscus_solve(self, profile, a, beta):
        """(LinearResponse, MeniscusTerms) of a meniscus to b = a beta, in one compiled call.

        The same response as :meth:`solve` at gamma = 1 / beta, with the b-dependent terms of
        ``basis.annulus_terms`` reduced against it, and the rigid gap and volume of the profile: a
        Newton step needs all of them at each b.
        """
        if not beta >= 1.0:
            raise ValueError(f"the meniscus edge must lie at or beyond the contact edge: b / a = {beta!r} < 1")
        gamma = 1.0 / beta
        beta_p = 1.0 / gamma  # the disk radius of solve(), which may differ from beta in the last bit
        basis = self.basis
        lu, piv = self._lu
        code = profile.compiled
        sol, t = kernels.meniscus_response(lu, piv, self.points, code.kind, code.params, code.t, code.c, code.breaks,
                                           a, beta_p, self.load_moment, self.edge_row, self.edge_moment, basis.mode,
                                           self._edges, basis.degree, beta, *self._rules, _ETA, *volume_rules())
        t = t.tolist()
        scale = 2.0 * math.pi * a * a
        resp = LinearResponse(a, gamma, sol[:-1, 0], sol[:-1, 1], a * float(sol[-1, 0]), a * float(sol[-1, 1]),
                              scale * t[0], scale * t[1] - math.pi * (a * beta_p) ** 2)
        return resp, MeniscusTerms(*t[2:])

    def _profile_rhs(self, profile, a):
        """-f(a rho_i) / a at the collocation points: kept for the last (profile, a), which a solve at
        fixed contact radius asks for at every Newton step."""
        prof, a_kept, rhs = self._rhs
        if prof is not profile or a_kept != a:
            rhs = -np.asarray(profile(a * self.points), dtype=float) / a
            self._rhs = (profile, a, rhs)
        return rhs

    def pressure(self, response, p0, r):
        """Total pressure p(r) on [0, a] (p1 - p0), in units of p*."""
        rho = np.asarray(r, dtype=float) / response.a
        return self.basis.pressure(response.coef(p0), rho) - p0

    def displacement(self, response, p0, r):
        """Surface displacement u(r) anywhere, r in the same units as a."""
        r = np.asarray(r, dtype=float)
        rho = r.ravel() / response.a
        return self._at_rho(self.basis.displacement_matrix(rho), rho, response, p0).reshape(r.shape)

    @property
    def midpoints(self):
        """rho midway between consecutive collocation points, where a residual check looks (units of a)."""
        return 0.5 * (self.points[:-1] + self.points[1:])

    def midpoint_displacement(self, response, p0):
        """u(a rho) at :attr:`midpoints`; their matrix depends on the mesh alone and is built once."""
        if self._midpoint_matrix is None:
            self._midpoint_matrix = self.basis.displacement_matrix(self.midpoints)
        return self._at_rho(self._midpoint_matrix, self.midpoints, response, p0)

    def edge_displacement(self, response, p0):
        """u(a), from the collocation row of the contact edge."""
        return float(self._at_rho(self.edge_row[None, :], np.ones(1), response, p0)[0])

    def _at_rho(self, M, rho, response, p0):
        u = M @ response.coef(p0)
        if response.gamma:
            u = u - p0 * disk_displacement(rho, 1.0 / response.gamma)
        return response.a * u


@lru_cache(maxsize=64)
def contact_operator(basis):
    """The :class:`ContactOperator` of ``basis``, assembled and factorised once per basis.

    The operator depends on the mesh and the degree alone (not on a, b, p0 or
    the problem), so the solves of a curve, a map or a fit that land on the
    same mesh share it. It is shared: callers must not modify its arrays.
    """
    return ContactOperator(basis)

