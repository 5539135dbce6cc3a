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
part per unit p0, and everything downstream is affine in p0. The solves run in
the compiled evaluation (:func:`capbem.bem.kernels.contact_response`, inside
the Newton kernel of capbem.equilibrium), on the arrays of :meth:`ContactOperator.kernel_arrays`;
this class factorises the system once and reads the fields of a response.
"""

from functools import lru_cache
import math
from typing import NamedTuple

import numpy as np

from capbem.bem import linalg
from capbem.bem.basis import _ETA, _rules, disk_displacement
from capbem.errors import ConvergenceError
from capbem.model.meniscus import volume_rules

__all__ = ["ContactOperator", "LinearResponse", "contact_operator"]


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
        self._kernel_arrays = None

    def kernel_arrays(self):
        """(operator, rules): what a compiled evaluation of this mesh needs, as the tuples that
        :func:`capbem.bem.kernels.contact_response` takes them: (lu, piv, collocation points, load moments,
        edge row, edge moments, basis mode, ring edges, degree) and (the six element rules, the near-field
        threshold, the rigid volume's four rules, :func:`capbem.model.meniscus.volume_rules`)."""
        if self._kernel_arrays is None:
            basis = self.basis
            lu, piv = self._lu
            op = (lu, piv, self.points, self.load_moment, self.edge_row, self.edge_moment, basis.mode, self._edges,
                  basis.degree)
            self._kernel_arrays = (op, (*self._rules, _ETA, *volume_rules()))
        return self._kernel_arrays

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

