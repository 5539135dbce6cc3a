"""The dimensionless problem the solvers work on.

Lengths are in units of a length scale L (for a power-law punch the paper's
L = A**(-1/(2n-1)), section 2), pressures in units of p* = pi E / (1 - nu**2),
forces in p* L**2 and volumes in L**3. With this scaling the operator (1.5)
reads U = 4 int P K(k) rho' d rho' / (rho + rho'), and for f = A r**(2n) the
variables are exactly the paper's (rho, P, Q, K, U, V, C, alpha, beta, gamma).
"""

from dataclasses import dataclass, field
import math

__all__ = ["Effects", "Numerics", "Problem", "CONTROLS", "series_gap"]

#: Load-type controls: the contact radius, the ratio a/b, or the load.
CONTROLS = ("alpha", "gamma", "Q", "C")


@dataclass(frozen=True)
class Effects:
    """Which physics a solve includes; each switch removes real work when off.

    meniscus : the capillary annulus a <= r <= b (False: dry contact).
    outer_deformation : the elastic displacement of the annulus enters the gap
        (False: the paper's simplified approach, gap = f(r) - f(a)).
    azimuthal_curvature : add the second meniscus curvature,
        p0 = sigma (2 cos(theta) / h(b) - 1 / b).
    """

    meniscus: bool = True
    outer_deformation: bool = True
    azimuthal_curvature: bool = False


@dataclass(frozen=True)
class Numerics:
    """Discretisation settings.

    tol : target relative error of a, b, p0, c, q and F_a.
    rings : number of ring elements on [0, a]; None lets ``tol`` decide.
    degree : polynomial degree in each ring; None lets ``tol`` decide.
    max_iter : Newton iteration cap.
    """

    tol: float = 1e-8
    rings: int | None = None
    degree: int | None = None
    max_iter: int = 60

    def __post_init__(self):
        if not (0 < self.tol < 1):
            raise ValueError(f"tol must lie in (0, 1), got {self.tol}")
        if self.rings is not None and self.rings < 1:
            raise ValueError(f"rings must be a positive integer, got {self.rings}")
        if self.degree is not None and not (0 <= self.degree <= 40):
            raise ValueError(f"degree must lie in 0..40, got {self.degree}")


@dataclass(frozen=True)
class Problem:
    """One dimensionless capillary-contact problem.

    Parameters
    ----------
    profile : profile object
        The punch in units of L (see :mod:`capbem.model.profiles`).
    control : {"alpha", "gamma", "Q", "C"}
        What fixes the state: the contact radius alpha = a/L, the ratio
        gamma = a/b, the load Q = q/(p* L**2), or the approach C = c/L
        (c < 0 a separation; with a spring, the position of its base).
    value : float
        The value of the control.
    K : float
        sigma / (p* L), the dimensionless surface tension.
    V, P0 : float or None
        Exactly one of them when the meniscus is on: the volume v/L**3 or the
        Laplace pressure p0/p*.
    cos_theta : float
        Cosine of the contact angle.
    stiffness : float or None
        With the approach control only: a spring of stiffness k/(p* L) between
        the punch and its base at C (None: the punch is held at C).
    """

    profile: object
    control: str
    value: float
    K: float = 0.0
    V: float | None = None
    P0: float | None = None
    cos_theta: float = 1.0
    effects: Effects = field(default_factory=Effects)
    numerics: Numerics = field(default_factory=Numerics)
    stiffness: float | None = None

    def __post_init__(self):
        if self.control not in CONTROLS:
            raise ValueError(f"control must be one of {CONTROLS}, got {self.control!r}")
        if not math.isfinite(self.value):
            raise ValueError(f"control value must be finite, got {self.value}")
        if self.control == "alpha" and not self.value > 0:
            raise ValueError(f"alpha must be positive, got {self.value}")
        if self.control == "gamma":
            if not self.effects.meniscus:
                raise ValueError("the gamma control needs the meniscus")
            if not 0 < self.value < 1:
                raise ValueError(f"gamma = a/b must lie in (0, 1), got {self.value}")
        if self.control == "C" and not self.effects.meniscus:
            raise ValueError("the approach control needs the meniscus")
        if self.stiffness is not None and not (self.control == "C" and self.stiffness > 0):
            raise ValueError(f"a spring needs the approach control and a positive stiffness, got {self.stiffness}")
        if self.effects.meniscus:
            if (self.V is None) == (self.P0 is None):
                raise ValueError("a meniscus needs exactly one of V and P0")
            if self.V is not None and not self.V > 0:
                raise ValueError(f"V must be positive, got {self.V}")
            if self.P0 is not None and not self.P0 > 0:
                raise ValueError(f"P0 must be positive, got {self.P0}")
            if self.V is not None and not self.K > 0:
                raise ValueError(f"K must be positive, got {self.K}")
            if not 0 < self.cos_theta <= 1:
                raise ValueError(f"cos(contact angle) must lie in (0, 1], got {self.cos_theta}")

    def replace(self, **changes):
        """A copy with some fields changed (dataclasses.replace)."""
        import dataclasses

        return dataclasses.replace(self, **changes)


def series_gap(problem):
    """Why the paper's series (capbem.series, method = "analytic") cannot answer ``problem``; "" if it can.

    The series is the paper's case: the punch f = r**(2n) with integer n (A = 1, the paper's units), a
    meniscus of given volume, zero contact angle, no azimuthal curvature, and the contact radius, the
    ratio gamma or the load as the control (an approach is the BEM's alone).
    """
    from capbem.model.profiles import PowerProfile

    prof = problem.profile
    if not isinstance(prof, PowerProfile) or not float(prof.n).is_integer() or abs(prof.A - 1.0) > 1e-12:
        return "needs a power-law punch with integer n"
    if problem.V is None or not problem.effects.meniscus or problem.effects.azimuthal_curvature \
            or problem.cos_theta != 1.0:
        return "covers the paper's case only: a meniscus of given volume, zero contact angle, no azimuthal curvature"
    if problem.control not in ("alpha", "gamma", "Q"):
        return "answers a contact radius, a ratio gamma or a load; an approach is the BEM's alone"
    return ""
