"""The ring basis of the pressure and its influence on the displacement (1.5), dimensionless.

With pressures in units of p* = pi E / (1 - nu**2) and lengths in units of the
contact radius, (1.5) reads u(r) = 4 int_0^R p(r') K(k) r' dr' / (r + r').
A pressure on [0, 1] is expanded as p(r) = w(r) sum_e sum_k c_{e,k} P_k(xi_e(r))
with Legendre polynomials on each ring and a weight w: w = 1 for a general
load, w = sqrt(1 - r**2) for the pressure of a smooth punch, whose square-root
edge behaviour it carries exactly.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from capbem.bem import elliptic, kernels
from capbem.bem.mesh import RingMesh
from capbem.calculus.quadrature import gauss_legendre, gauss_log, legendre_nodes, tanh_sinh

__all__ = ["RingBasis", "disk_displacement", "ellipk", "ellipe"]

_ETA = 1.0  # near-field threshold in panel lengths
# (highest degree, Gauss-Legendre points per well-separated panel and per graded piece, tanh-sinh step of
# the moments and the annulus integrals; tanh-sinh was also the influence kernels' rule on the stretch at
# the log singularity until session 7): the coarsest rules that reproduce the kernels of a rule twice as
# fine to rounding (a few 1e-15 of the largest entry) on meshes graded to delta = 0.3 ... 1e-4
# (benchmarks/quadrature_rules.py; tests/test_kernels.py checks each rule). A rule too coarse for its
# degree fails fast: 20 points and step 1/12, once used for every degree above 8, were off by 7e-10 at
# degree 20 and 2e-2 at degree 28.
_RULES = ((4, 14, 1.0 / 8.0), (8, 16, 1.0 / 10.0), (12, 20, 1.0 / 12.0), (20, 24, 1.0 / 14.0),
          (24, 28, 1.0 / 16.0), (30, 32, 1.0 / 18.0), (36, 36, 1.0 / 20.0), (None, 44, 1.0 / 24.0))
# tanh-sinh nodes beyond |t| = 3.4 weigh below 1e-19: they add nothing to a log-singular integrand
_DE_RANGE = 3.4


def _stretch_points(degree):
    """Points of each of the two rules on the stretch at a log singularity (kernels._log_stretch): the fewest
    that reproduce the tanh-sinh rules before them to rounding (3e-15 of the largest entry) at every degree
    2 ... 40 on meshes graded to delta = 0.3 ... 1e-4, where degree + 4 leaves 7e-13 at degree 6 and 7e-14 at 8.
    The polynomial part has degree 2 degree in t there."""
    return max(10, degree + 6)


def _rules(degree):
    """(Gauss-Legendre nodes, weights, tanh-sinh nodes, weights, stretch nodes, weights) for the elements
    of polynomial degree ``degree``.

    The influence kernels integrate the stretch at a log singularity with the two-row rule of
    :func:`_stretch_rule` (the -ln-weight Gauss rule and Gauss-Legendre, :func:`_stretch_points` each);
    the moments and the annulus integrals, whose singularity is that of D(r, beta) at the end of their
    range, take tanh-sinh.
    """
    n, h = next((n, h) for top, n, h in _RULES if top is None or degree <= top)
    gx, gw = gauss_legendre(n)
    dx, dw = tanh_sinh(h, _DE_RANGE)
    return (gx, gw, dx, dw) + _stretch_rule(_stretch_points(degree))


@lru_cache(maxsize=None)
def _stretch_rule(n):
    """(nodes, weights), each two rows: the -ln-weight Gauss rule and Gauss-Legendre, n points each."""
    lx, lw = gauss_log(n)
    gx, gw = gauss_legendre(n)
    return np.ascontiguousarray(np.vstack([lx, gx])), np.ascontiguousarray(np.vstack([lw, gw]))



def ellipk(m):
    """Complete elliptic integral of the first kind K(m), parameter m = k**2 (scipy's convention)."""
    m = np.asarray(m, dtype=float)
    return elliptic.ellipk_array(m.ravel()).reshape(m.shape)


def ellipe(m):
    """Complete elliptic integral of the second kind E(m), parameter m = k**2 (scipy's convention)."""
    m = np.asarray(m, dtype=float)
    return elliptic.ellipe_array(m.ravel()).reshape(m.shape)


def disk_displacement(r, b):
    """Displacement 4 D(r, b) of a unit uniform pressure on the disk of radius b, (2.3)."""
    r = np.asarray(r, dtype=float)
    return 4.0 * elliptic.disk_integral_array(r.ravel(), float(b)).reshape(r.shape)


@dataclass(frozen=True)
class RingBasis:
    """Piecewise-Legendre pressure on the rings of ``mesh``.

    Parameters
    ----------
    mesh : RingMesh
        Rings on [0, 1].
    degree : int
        Polynomial degree on each ring.
    weighted : bool
        Multiply by sqrt(1 - r**2) (smooth-punch pressure) or not.
    """

    mesh: RingMesh
    degree: int
    weighted: bool = True

    @property
    def mode(self):
        return 1 if self.weighted else 0

    @property
    def size(self):
        return self.mesh.rings * (self.degree + 1)

    def collocation_points(self):
        """Gauss-Legendre points of every ring, degree+1 per ring."""
        e = self.mesh.array()
        x, _ = legendre_nodes(self.degree + 1)
        lo, hi = e[:-1, None], e[1:, None]
        return (lo + 0.5 * (x[None, :] + 1.0) * (hi - lo)).ravel()

    def displacement_matrix(self, points):
        """M with u(points) = M @ c for the load p = basis @ c (4 D-scaled)."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=float).ravel())
        if np.any(pts < 0):
            raise ValueError("evaluation radii must be non-negative")
        gx, gw, _, _, lx, lw = _rules(self.degree)
        # threads pay off only for large assemblies; small ones are faster serial
        kernel = kernels.influence_matrix_parallel if pts.size * self.size >= 200_000 else kernels.influence_matrix
        return 4.0 * kernel(pts, self.mode, self.mesh.array(), self.degree, gx, gw, lx, lw, _ETA)

    def moments(self, beta):
        """Columns int p_j r dr and int p_j r u_beta dr per basis function (beta >= 1).

        u_beta = 4 D(r, beta) is the displacement of a unit pressure on the
        disk of radius beta. By reciprocity int_1^beta r u_j dr equals
        int_0^1 r p_j (u_beta - u_1) dr.
        """
        gx, gw, dx, dw, _, _ = _rules(self.degree)
        m = kernels.weighted_moments(self.mode, self.mesh.array(), self.degree, float(beta), gx, gw, dx, dw)
        m[:, 1] *= 4.0
        return m

    def annulus_terms(self, beta):
        """The beta-dependent terms of a meniscus to beta >= 1, in one kernel call.

        Returns (row, recip, self_work): the displacements u_j(beta) of the basis
        functions (a row of :meth:`displacement_matrix`), their moments
        int p_j r u_beta dr (column 1 of :meth:`moments`) and
        4 int_1^beta r D(r, beta) dr, the annulus' own share of the reciprocity volume.
        """
        row, recip, self_int = kernels.annulus_terms(self.mode, self.mesh.array(), self.degree, float(beta),
                                                     *_rules(self.degree), _ETA)
        return 4.0 * row, 4.0 * recip, 4.0 * self_int

    def pressure(self, coeffs, r):
        """Evaluate the expanded pressure at radii r in [0, 1] (0 outside)."""
        r = np.asarray(r, dtype=float)
        c = np.ascontiguousarray(coeffs, dtype=float)
        if c.size != self.size:
            raise ValueError(f"{c.size} pressure coefficients for a basis of {self.size}")
        flat = np.ascontiguousarray(r.ravel())
        return kernels.pressure_values(c, self.mesh.array(), self.degree, self.mode, flat).reshape(r.shape)

    def fit(self, func):
        """Coefficients that interpolate func(r)/w(r) at the collocation points."""
        pts = self.collocation_points()
        vals = np.asarray(func(pts), dtype=float)
        if self.weighted:
            vals = vals / np.sqrt((1.0 - pts) * (1.0 + pts))
        x, _ = legendre_nodes(self.degree + 1)
        V = np.polynomial.legendre.legvander(x, self.degree)
        return np.linalg.solve(V, vals.reshape(self.mesh.rings, -1).T).T.ravel()
