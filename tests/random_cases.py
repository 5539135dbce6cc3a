"""Random problems across profiles, liquids, effects and controls: does each solve, or fail by name?

The stress cases (``stress_cases.py``) are chosen by hand; these are drawn, so that a change that breaks
one corner (session 8's start in log delta failed 20 of 240 of them, none of them a power law at a fixed
volume, which the suite covered) shows as a count. Used by ``test_robustness.py`` and
``benchmarks/robustness.py`` (the A/B between checkouts).

Each outcome is "ok" with the contact radii, "NoEquilibrium" (a named physical answer: the liquid does
not fit the profile, the load curve ends) or the name of any other exception, which is a defect.
"""

from dataclasses import dataclass

import numpy as np

from capbem.errors import NoEquilibrium
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile, TableProfile

_R21 = np.linspace(0.0, 1.0, 21)
_R41 = np.linspace(0.0, 1.0, 41)
PROFILES = {
    "power n=1": PowerProfile(1),
    "power n=2": PowerProfile(2),
    "sphere R=0.5": SphereProfile(0.5),
    "r^2 + 2 r^4": PolynomialProfile(((1.0, 2.0), (2.0, 4.0))),
    "table: sphere R=1.5, 21 rows": TableProfile(tuple(_R21), tuple(1.5 - np.sqrt(2.25 - _R21 * _R21))),
    "table: r^2 + r^3/2, 41 rows": TableProfile(tuple(_R41), tuple(_R41 ** 2 + 0.5 * _R41 ** 3)),
}


@dataclass(frozen=True)
class Case:
    index: int
    profile: str
    problem: Problem


def cases(count=240, seed=7, tol=1e-6):
    """``count`` problems, the profiles in turn, the contact-radius and load (Q = 0) controls alternating;
    K, V or P0, cos(theta) and the effects drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    names = list(PROFILES)
    out = []
    for i in range(count):
        name = names[i % len(names)]
        prof = PROFILES[name]
        control = "alpha" if i % 2 == 0 else "Q"
        K = 10 ** rng.uniform(-5, -2.3)
        liquid = {"V": 10 ** rng.uniform(-6, -2.5)} if rng.uniform() < 0.5 else {"P0": 10 ** rng.uniform(-3, -1)}
        effects = Effects(outer_deformation=bool(rng.uniform() < 0.7), azimuthal_curvature=bool(rng.uniform() < 0.4))
        cos_theta = 1.0 if rng.uniform() < 0.6 else float(rng.uniform(0.2, 1.0))
        value = float(10 ** rng.uniform(-2.5, -0.5)) * min(1.0, prof.r_max) if control == "alpha" else 0.0
        out.append(Case(i, name, Problem(prof, control, value, K=K, cos_theta=cos_theta, effects=effects,
                                         numerics=Numerics(tol=tol), **liquid)))
    return out


def outcome(case):
    """("ok", contact radii) or (the exception's name, its message)."""
    from capbem.api.run import bem_solutions

    try:
        return "ok", tuple(s.a for s in bem_solutions(case.problem))
    except NoEquilibrium as exc:
        return "NoEquilibrium", str(exc)
    except Exception as exc:  # noqa: BLE001 - any other exception is the defect this module counts
        return type(exc).__name__, str(exc)
