"""Axisymmetric punch profiles f(r), with f(0) = 0 and f increasing.

Every profile works in whatever length unit it is given and can be rescaled
to another one with :meth:`scaled`: ``p.scaled(L)(rho) == p(L * rho) / L``.
The solver sees only the rescaled, dimensionless profile.

``breakpoints(lo, hi)`` gives the radii in (lo, hi) where f is not analytic
(the knots of a table's spline; none for the closed forms, whose only
singular points are the axis, ``smooth_in_r2``, and ``r_max``). Between them f
is one analytic piece: the solver puts ring edges and quadrature panels there.
"""

from dataclasses import dataclass, field
from functools import cached_property
import math

import numpy as np

from capbem.calculus.roots import find_root
from capbem.model.shape import compiled_powers, compiled_sphere, compiled_spline, compiled_values

__all__ = [
    "PowerProfile",
    "SphereProfile",
    "PolynomialProfile",
    "TableProfile",
    "TableFitError",
    "TableRowError",
]


_NONE = np.empty(0)
_NONE.setflags(write=False)


class _Analytic:
    """The closed-form profiles: analytic at every radius in (0, r_max)."""

    def breakpoints(self, lo=0.0, hi=math.inf):
        """Radii in (lo, hi) where f is not analytic: none."""
        return _NONE


@dataclass(frozen=True)
class PowerProfile(_Analytic):
    """The paper's punch f(r) = A r**(2n), n > 1/2 (real)."""

    n: float
    A: float = 1.0

    def __post_init__(self):
        if not (self.n > 0.5 and math.isfinite(self.n)):
            raise ValueError(f"power profile needs n > 0.5, got n={self.n}")
        if not (self.A > 0 and math.isfinite(self.A)):
            raise ValueError(f"power profile needs A > 0, got A={self.A}")

    @cached_property
    def compiled(self):
        """f as plain arrays, for the compiled evaluations (:mod:`capbem.model.shape`)."""
        return compiled_powers(((self.A, 2.0 * self.n),))

    def __call__(self, r):
        return compiled_values(self.compiled, r)

    def derivative(self, r):
        return 2.0 * self.n * self.A * np.power(r, 2.0 * self.n - 1.0)

    @property
    def smooth_in_r2(self):
        """True when f is an analytic function of r**2 (no grading toward r = 0 needed)."""
        return float(self.n).is_integer()

    @property
    def r_max(self):
        return math.inf

    def length_scale(self):
        """Length L with f(L) = L: A**(-1/(2n-1)), the paper's scale of section 2."""
        return self.A ** (-1.0 / (2.0 * self.n - 1.0))

    def scaled(self, L):
        return PowerProfile(self.n, self.A * L ** (2.0 * self.n - 1.0))


@dataclass(frozen=True)
class SphereProfile(_Analytic):
    """The exact sphere f(r) = R - sqrt(R**2 - r**2), defined for r < R."""

    radius: float

    def __post_init__(self):
        if not (self.radius > 0 and math.isfinite(self.radius)):
            raise ValueError(f"sphere needs radius > 0, got {self.radius}")

    def __call__(self, r):
        r = np.asarray(r, dtype=float)
        R = self.radius
        if np.any(r > R):
            raise ValueError(f"radius {float(np.max(r)):.6g} lies beyond the sphere (R = {R:.6g})")
        return compiled_values(self.compiled, r)

    @cached_property
    def compiled(self):
        return compiled_sphere(self.radius)

    def derivative(self, r):
        r = np.asarray(r, dtype=float)
        return r / np.sqrt((self.radius - r) * (self.radius + r))

    smooth_in_r2 = True

    @property
    def r_max(self):
        return self.radius

    def length_scale(self):
        return 2.0 * self.radius

    def scaled(self, L):
        return SphereProfile(self.radius / L)


@dataclass(frozen=True)
class PolynomialProfile(_Analytic):
    """f(r) = sum_k c_k r**p_k with every p_k > 0 and f increasing on the region used."""

    terms: tuple

    def __post_init__(self):
        terms = tuple((float(c), float(p)) for c, p in self.terms)
        if not terms:
            raise ValueError("polynomial profile needs at least one [coefficient, power] term")
        for c, p in terms:
            if not (math.isfinite(c) and math.isfinite(p)):
                raise ValueError(f"polynomial term [{c}, {p}] is not finite")
            if p <= 1.0:
                raise ValueError(
                    f"polynomial power {p} must exceed 1 so that the punch is smooth at r = 0"
                )
        if terms[int(np.argmin([p for _, p in terms]))][0] <= 0:
            raise ValueError("the lowest-power coefficient must be positive (f must rise from r = 0)")
        object.__setattr__(self, "terms", terms)

    @cached_property
    def compiled(self):
        return compiled_powers(self.terms)

    def __call__(self, r):
        return compiled_values(self.compiled, r)

    def derivative(self, r):
        r = np.asarray(r, dtype=float)
        return sum(c * p * np.power(r, p - 1.0) for c, p in self.terms)

    @property
    def smooth_in_r2(self):
        return all(p.is_integer() and int(p) % 2 == 0 for _, p in self.terms)

    @property
    def r_max(self):
        return math.inf

    def length_scale(self):
        """Length L with f(L) = L, searched in [1e-30, 1e30] (the profile's units) on log L.

        Raises
        ------
        ValueError
            When f(L) - L keeps one sign over the whole range: the coefficients
            give no usable length scale.
        """

        def excess(t):
            L = math.exp(t)
            with np.errstate(over="ignore", under="ignore"):
                f = float(self(L))
            # clamped: an f that overflows or underflows keeps its sign and Brent stays finite
            return max(-1e3, min(1e3, math.log(f / L) if f > 0 else -1e3))

        # one decade per step, so that the first crossing (the smallest L) is bracketed
        grid = np.linspace(math.log(1e-30), math.log(1e30), 61)
        values = [excess(t) for t in grid]
        for i in range(len(grid) - 1):
            if values[i] < 0 <= values[i + 1]:
                return self._float_root(math.exp(find_root(excess, float(grid[i]), float(grid[i + 1]))))
        raise ValueError(f"the polynomial punch f = {self._formula()} has f(L) = L at no L in [1e-30, 1e30], "
                         "so it has no length scale; check the coefficients and powers")

    def _float_root(self, L):
        """The geometric midpoint of the adjacent floats lo < hi near L with f(lo)/lo < 1 <= f(hi)/hi.

        This has always been the length scale's last bit (it is where a bisection on
        log L ends), so that every scene's numbers stay the same to the bit.
        """
        below = lambda x: float(self(x)) / x < 1.0
        for _ in range(64):  # Brent's root is within a few ulps: the cap only guards a noisy f
            if below(L) and not below(math.nextafter(L, math.inf)):
                break
            L = math.nextafter(L, math.inf if below(L) else 0.0)
        return math.sqrt(L * math.nextafter(L, math.inf))

    def _formula(self):
        return " + ".join(f"{c:g} r**{p:g}" for c, p in self.terms)

    def scaled(self, L):
        return PolynomialProfile(tuple((c * L ** (p - 1.0), p) for c, p in self.terms))


class TableFitError(ValueError):
    """A smoothing fit of a profile table that gives no usable profile (see :class:`TableProfile`)."""


class TableRowError(ValueError):
    """A profile table whose row ``row`` (0-based, of the table's rows) breaks its order: ``what`` is broken
    there, at ``value``; ``hint`` what to do (a reader of a file names the file's line instead of the row)."""

    def __init__(self, what, row, value, hint=""):
        super().__init__(f"profile table {what} (row {row + 1}: {value}){hint}")
        self.what, self.row, self.value, self.hint = what, row, value, hint


#: The smoothing penalty is searched over lam / r_max**3 in this range (log-spaced Brent on log lam).
_LAM_RANGE = (1e-24, 1e12)


def _axis_piece(spline):
    """(x_1, p_0, p_1, p_2, p_3): the cubic ``spline``'s polynomial sum p_j r**j on [0, x_1), x_1 its first
    knot above 0 (Taylor coefficients at 0 from the right; the third derivative is constant on the piece)."""
    t = np.asarray(spline.t)
    x1 = float(np.min(t[t > 0.0]))
    p = [float(spline(0.0)), float(spline.derivative(1)(0.0)), float(spline.derivative(2)(0.0)) / 2.0]
    return (x1, *p, float(spline.derivative(3)(0.5 * x1)) / 6.0)


def _mirrored(r, f):
    """The table evenly extended about r = 0, so that a spline through it has zero slope at the axis."""
    return np.concatenate([-r[:0:-1], r]), np.concatenate([f[:0:-1], f])


def _rms(spline, r, f):
    return math.sqrt(float(np.mean((spline(r) - f) ** 2)))


def _smoothing_fit(r, f, sigma, lam):
    """(spline, lam) of the penalised cubic smoothing spline of the table whose RMS residual is ``sigma``.

    The fit minimises sum (f_i - g(r_i))**2 + lam * integral g''(r)**2 dr over the evenly extended table
    (scipy.interpolate.make_smoothing_spline); ``lam`` is chosen by the discrepancy principle, so that
    the RMS residual over the table rows equals the stated noise level ``sigma``, unless given. The curve
    is then shifted by -g(0), so that f(0) = 0 holds exactly.
    """
    from scipy.interpolate import BSpline, make_smoothing_spline

    rr, ff = _mirrored(r, f)
    fit = lambda lam: make_smoothing_spline(rr, ff, lam=lam)
    if lam is None:
        scale = r[-1] ** 3  # lam has the units of length**3: this makes the search scale-free
        lo, hi = (math.log(scale * v) for v in _LAM_RANGE)
        excess = lambda t: _rms(fit(math.exp(t)), r, f) - sigma
        top, bottom = excess(hi) + sigma, excess(lo) + sigma
        if not sigma < top:
            raise TableFitError(f"smoothing = {sigma:.6g} is not below the RMS deviation {top:.6g} of the table "
                                "from its smoothest fit: the noise level would flatten the whole profile; "
                                "give the RMS noise of the measured heights")
        if not sigma > bottom:
            raise TableFitError(f"smoothing = {sigma:.6g} is below what the fit resolves ({bottom:.3g}); "
                                "omit smoothing for the exact interpolation")
        lam = math.exp(find_root(excess, lo, hi, xtol=1e-10))
    spline = fit(lam)
    apex = float(spline(0.0))
    if not abs(apex) <= 5.0 * sigma:
        raise TableFitError(f"the smoothed profile is f(0) = {apex:.6g} at the axis, more than 5 times the noise "
                            f"level {sigma:.6g} from the table's f(0) = 0: the table must be measured from its apex")
    return BSpline(spline.t, spline.c - apex, spline.k), lam


def _monotone(spline, r_max, n, what, fix):
    fine = np.linspace(0.0, r_max, n)
    slope = spline.derivative()(fine)
    if np.any(slope < -1e-12 * max(1.0, np.max(np.abs(slope)))):
        bad = fine[np.argmax(slope < 0)]
        cls = TableFitError if fix else ValueError
        raise cls(f"the {what} of the profile table is not monotone near r={bad:.6g}{fix}")


@dataclass(frozen=True)
class TableProfile:
    """A tabulated profile (r, f), interpolated by a C2 cubic spline or, with ``smoothing``, fitted by one.

    The table must start at r = 0 with f = 0 and be strictly increasing in r;
    both curves are evenly extended about r = 0 (zero slope at the axis) and
    checked to be monotone.

    * Exact (``smoothing`` None, the default): the interpolating spline; f must
      be non-decreasing.
    * Smoothed (``smoothing`` = sigma > 0, the RMS noise of the heights, in the
      table's length unit): the penalised smoothing spline whose RMS residual
      over the rows is sigma (:func:`_smoothing_fit`), shifted to f(0) = 0; the
      heights need not be monotone, the fit must be. ``lam`` is the penalty
      (chosen from sigma unless given); ``fit_rms`` is the RMS residual of the
      profile actually used. A fit that is not monotone, or that misses the
      apex by more than 5 sigma, raises :class:`TableFitError`.
    """

    r: tuple
    f: tuple
    smoothing: float | None = None
    lam: float | None = field(default=None, compare=False)
    fit_rms: float = field(default=0.0, compare=False)
    _spline: object = field(default=None, repr=False, compare=False)
    _knots: object = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        from scipy.interpolate import make_interp_spline

        r = np.asarray(self.r, dtype=float)
        f = np.asarray(self.f, dtype=float)
        if r.ndim != 1 or r.shape != f.shape or r.size < 4:
            raise ValueError("profile table needs two equal columns r and f with at least 4 rows")
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(f))):
            raise ValueError("profile table holds a non-finite value")
        if r[0] != 0.0 or f[0] != 0.0:
            raise ValueError("profile table must start at r = 0 with f = 0")
        if np.any(np.diff(r) <= 0):
            i = int(np.argmax(np.diff(r) <= 0)) + 1
            raise TableRowError("r must increase strictly", i, f"r={r[i]}")
        sigma = self.smoothing
        if sigma is None:
            if np.any(np.diff(f) < 0):
                i = int(np.argmax(np.diff(f) < 0)) + 1
                raise TableRowError("f must be monotone non-decreasing", i, f"f={f[i]}",
                                    "; for measured, noisy heights give a smoothing fit")
            spline, lam = make_interp_spline(*_mirrored(r, f), k=3), None
            _monotone(spline, r[-1], 20 * r.size, "smooth interpolant", "")
        else:
            if isinstance(sigma, bool) or not (isinstance(sigma, (int, float)) and math.isfinite(sigma) and sigma > 0):
                raise TableFitError(f"smoothing must be a positive noise level, got {sigma!r}")
            spline, lam = _smoothing_fit(r, f, float(sigma), self.lam)
            _monotone(spline, r[-1], 20 * r.size, "smoothing fit",
                      f" (smoothing = {sigma:.6g}): raise the noise level, or check the table")
        object.__setattr__(self, "r", tuple(r))
        object.__setattr__(self, "f", tuple(f))
        object.__setattr__(self, "lam", lam)
        object.__setattr__(self, "fit_rms", 0.0 if sigma is None else _rms(spline, r, f))
        object.__setattr__(self, "_spline", spline)
        knots = np.unique(spline.t)
        knots = knots[(knots > 0.0) & (knots < r[-1])]
        knots.setflags(write=False)
        object.__setattr__(self, "_knots", knots)

    def __call__(self, r):
        r = np.asarray(r, dtype=float)
        if np.any(r > self.r_max * (1 + 1e-12)):
            raise ValueError(f"radius {float(np.max(r)):.6g} lies beyond the profile table (r_max={self.r_max:.6g})")
        return compiled_values(self.compiled, r)

    @cached_property
    def compiled(self):
        """The spline as plain arrays (:mod:`capbem.model.shape`, which evaluates it by de Boor's algorithm;
        scipy's own evaluation serves only the fit's checks, before there is a profile)."""
        sp = self._spline
        return compiled_spline(sp.t, sp.c, sp.k, self._knots, _axis_piece(sp))

    def derivative(self, r):
        return self._spline.derivative()(np.asarray(r, dtype=float))

    smooth_in_r2 = False

    def breakpoints(self, lo=0.0, hi=math.inf):
        """The spline's knots in (lo, hi): f is one cubic between them, its third derivative jumps at each."""
        k = self._knots
        return k[np.searchsorted(k, lo, side="right"):np.searchsorted(k, hi, side="left")]

    @property
    def r_max(self):
        return self.r[-1]

    def length_scale(self):
        return self.r_max

    def scaled(self, L):
        """The same curve in units of L: the smoothing penalty scales as L**-3, so the fit is the rescaled one."""
        if self.smoothing is None:
            return TableProfile(tuple(np.asarray(self.r) / L), tuple(np.asarray(self.f) / L))
        return TableProfile(tuple(np.asarray(self.r) / L), tuple(np.asarray(self.f) / L), self.smoothing / L,
                            lam=self.lam / L ** 3)
