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


def extreme_cases(count=60, seed=11):
    """``count`` problems at the extremes users meet (a hunt of session 10): K and V over 1e-8..1e-1 (P0 over
    1e-6..1), cos(theta) down to 1e-3, power laws n = 0.55..6, spheres R = 0.03..10, tables of 5 to 201 rows,
    contact radii down to 1e-4 and loads from 0 to 10; tol 1e-4..1e-8. Before that hunt's fixes (fe46e0a)
    2 of these 60 failed with a ConvergenceError: the start's log of a pushing meniscus's negative p0 (case
    5), and Newton's line search on a 5-row table under load (case 21). Its other failures lie nearer the
    pull-off or at tighter tol than a draw reaches in seconds: they have tests of their own."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        prof, name = _extreme_profile(rng)
        K = float(10 ** rng.uniform(-8, -1))
        volume = rng.uniform() < 0.6
        liquid = {"V": float(10 ** rng.uniform(-8, -1))} if volume else {"P0": float(10 ** rng.uniform(-6, 0))}
        cos_theta = 1.0 if rng.uniform() < 0.4 else float(10 ** rng.uniform(-3, 0))
        effects = Effects(outer_deformation=bool(rng.uniform() < 0.7), azimuthal_curvature=bool(rng.uniform() < 0.4))
        tol = float(rng.choice([1e-4, 1e-6, 1e-8]))
        if i % 2 == 0:
            control, value = "alpha", float(10 ** rng.uniform(-4, 0)) * 0.99 * min(1.0, prof.r_max)
        else:
            control, value = "Q", (0.0 if rng.uniform() < 0.5 else float(10 ** rng.uniform(-4, 1)))
        out.append(Case(i, name, Problem(prof, control, value, K=K, cos_theta=cos_theta, effects=effects,
                                         numerics=Numerics(tol=tol), **liquid)))
    return out


def _extreme_profile(rng):
    kind = int(rng.integers(0, 4))
    if kind == 0:
        n = float(rng.uniform(0.55, 6.0))
        return PowerProfile(n), f"power n={n:.3g}"
    if kind == 1:
        R = float(10 ** rng.uniform(-1.5, 1.0))
        return SphereProfile(R), f"sphere R={R:.3g}"
    rows = int(rng.choice([5, 8, 21, 201]))
    R = float(10 ** rng.uniform(-0.5, 0.7))
    r = np.linspace(0.0, 0.999 * R, rows)
    if kind == 2:
        return TableProfile(tuple(r), tuple(R - np.sqrt(R * R - r * r))), f"table: sphere R={R:.3g}, {rows} rows"
    return TableProfile(tuple(r), tuple(r ** 2 + 0.5 * r ** 4)), f"table: r^2 + r^4/2, {rows} rows"


def outcome(case):
    """("ok", contact radii) or (the exception's name, its message)."""
    from capbem.api.run import bem_solutions

    try:
        return "ok", tuple(s.a for s in bem_solutions(case.problem))
    except NoEquilibrium as exc:
        return "NoEquilibrium", str(exc)
    except Exception as exc:  # noqa: BLE001 - any other exception is the defect this module counts
        return type(exc).__name__, str(exc)
