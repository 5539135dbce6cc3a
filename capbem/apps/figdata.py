"""Data behind ``capbem figures``: the paper's Figs 2-6 by BEM, with the series overlaid.

Every curve is traced by the BEM solver (:mod:`capbem.equilibrium.continuation`)
in the exact approach and in the simplified one (outer deformation ignored);
the corrected series of :mod:`capbem.series` supplies the overlays. Curves are
cached per parameter set, so figures sharing a curve compute it once and a
caller asking again for the same point count gets the plotted data back.
"""

from dataclasses import dataclass
import functools
import math

import numpy as np

from capbem.equilibrium.continuation import default_range, trace as bem_trace

from capbem.equilibrium.loadroots import equilibria_at_load
from capbem.errors import ConvergenceError
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.model.units import quantity
from capbem import series

__all__ = ["TOL", "POINTS", "Q_MAX", "FIG2", "FIG3", "FIG4", "FIG5", "FIG5B", "TABLE1", "TABLE1_READING",
           "FigureCurve", "FigureEquilibrium", "figure_problem", "figure_curve", "figure_equilibrium",
           "stable_at", "kink_slopes", "figure_data"]

TOL = 1e-7
POINTS = 60
#: the load up to which each punch's curves are traced (the figures show less)
Q_MAX = {1: 1e-2, 2: 1e-2, 3: 1e-2}
APPROACHES = ("exact", "simplified")

FIG2 = {"ns": (1, 2), "K": 1e-4, "V": 1e-4, "Q": 0.0}
#: (Q, V) of Fig. 3: curve 1, curves 2 (V = 1e-4 continuous, 2e-4 dashed), n = 1, K = 1e-4
FIG3 = {"n": 1, "K": 1e-4, "cases": ((0.0, 1e-4), (1e-3, 1e-4), (1e-3, 2e-4))}
FIG4 = {"n": 1, "Ks": (2e-4, 1e-4), "Vs": (1e-4, 2e-4), "qlim": (-1.7e-3, 4e-3)}
FIG5 = {"n": 1, "V": 1e-4, "Ks": (2e-4, 1e-4, 5e-5), "qlim": (-1.7e-3, 4e-3)}
#: capbem's addition: the text's claim about n > 1 (no figure in the paper)
FIG5B = {"n": 2, "V": 1e-4, "Ks": (2e-4, 1e-4, 5e-5), "qlim": (-6e-3, 1e-2)}
#: Table 1 as read here: curve -> (K, V) for Fig. 6a (n = 1) and 6b (n = 3)
TABLE1 = {
    1: {1: (5e-4, 2e-4), 2: (5e-4, 1e-4), 3: (1e-4, 2e-4), 4: (1e-4, 1e-4)},
    3: {1: (2e-5, 2e-3), 2: (2e-5, 1e-4), 3: (1e-5, 2e-3), 4: (1e-5, 1e-4)},
}
TABLE1_READING = ("Table 1 read as rows K, columns V: curve 1 = (K1, V1), 2 = (K1, V2), 3 = (K2, V1), "
                  "4 = (K2, V2); (a) n=1: K1=5e-4, K2=1e-4, V1=2e-4, V2=1e-4; "
                  "(b) n=3: K1=2e-5, K2=1e-5, V1=2e-3, V2=1e-4")


def figure_problem(n, K, V, approach, control="alpha", value=0.1):
    """The Problem of one curve of the figures: a power punch f = r**(2n) in paper units, at tol TOL."""
    eff = Effects(outer_deformation=(approach == "exact"))
    return Problem(PowerProfile(n), control, value, K=K, V=V, effects=eff, numerics=Numerics(tol=TOL))


def _describe(n, K, V, approach):
    return f"n={n}, K={K:g}, V={V:g}, {approach} approach, tol={TOL:g}"


@dataclass(frozen=True)
class FigureCurve:
    """One load curve at fixed K, V, ascending in alpha, with the pull-off point inserted.

    stable[i] is dQ/dalpha > 0 along the BEM curve; ipull the index of the pull-off,
    vanishing True when it is the limit of a vanishing contact. series holds
    the corrected series over its own gamma grid (same keys, with stable).
    """

    n: int
    K: float
    V: float
    approach: str
    alpha: np.ndarray
    beta: np.ndarray
    P0: np.ndarray
    Q: np.ndarray
    C: np.ndarray
    Fa: np.ndarray
    stable: np.ndarray
    ipull: int
    vanishing: bool
    series: dict
    series_pull: object


def _hertz_alpha(n, Q):
    lam = math.prod(range(2, 2 * n + 1, 2)) / math.prod(range(1, 2 * n + 2, 2))
    return (math.pi * Q / (4 * n * lam)) ** (1.0 / (2 * n + 1))


@functools.lru_cache(maxsize=None)
def figure_curve(n, K, V, approach, points=POINTS):
    """The BEM load curve from a vanishing contact to the load Q_MAX[n], with its series (a FigureCurve)."""
    prob = figure_problem(n, K, V, approach)
    lo, hi = default_range(prob)
    mid = 0.04 * hi  # a fifth of the meniscus radius at a vanishing contact
    hi = max(2.0 * mid, _hertz_alpha(n, Q_MAX[n]))
    parts = [bem_trace(prob, lo, mid, max(3, points // 3)), bem_trace(prob, mid, hi, max(4, points - points // 3))]
    while parts[-1].complete and parts[-1].solutions[-1].q < Q_MAX[n]:
        parts.append(bem_trace(prob, hi, 1.3 * hi, 3))
        hi *= 1.3
    for part in parts:
        if not part.complete:
            raise ConvergenceError(f"{_describe(n, K, V, approach)}: {part.message}")
    sols = list(parts[0].solutions)
    for part in parts[1:]:
        sols += part.solutions[1:]
    q = np.array([s.q for s in sols])
    vanishing = int(np.argmin(q)) == 0
    pull = sols[0] if vanishing else min((p.pulloff for p in parts), key=lambda s: s.q)
    if not vanishing and all(abs(s.a - pull.a) > 1e-12 * pull.a for s in sols):
        sols.insert(int(np.searchsorted([s.a for s in sols], pull.a)), pull)
    ipull = next(i for i, s in enumerate(sols) if s.a == pull.a)
    arr = {k: np.array([getattr(s, quantity(k).attr) for s in sols]) for k in ("alpha", "beta", "P0", "Q", "C", "Fa")}
    # dQ/dalpha > 0 by one-sided differences away from the pull-off (a central
    # difference straddling the minimum on a coarse grid takes the wrong sign)
    dq = np.diff(arr["Q"])
    stable = np.concatenate([dq[:ipull] > 0, [True], dq[ipull:] > 0])
    if ipull == 0:
        stable[0] = dq[0] > 0
    ser = series.trace(n, K, V, approach)
    keep = ser["alpha"] <= arr["alpha"][-1]
    ser = {k: v[keep] for k, v in ser.items()}
    ser["stable"] = np.gradient(ser["Q"], ser["alpha"]) > 0
    return FigureCurve(n, K, V, approach, stable=stable, ipull=ipull, vanishing=vanishing,
                     series=ser, series_pull=series.pulloff(n, K, V, approach), **arr)


@dataclass(frozen=True)
class FigureEquilibrium:
    """One equilibrium at a load, with its surface fields.

    P, P_dry on rho_p (0 .. 1.6 delta), U on rho_u (1 .. 2.5 delta), BEM;
    the same with the suffix _series from the corrected series.
    """

    n: int
    K: float
    V: float
    Q: float
    approach: str
    alpha: float
    beta: float
    P0: float
    Fa: float
    stable: bool
    rho_p: np.ndarray
    P: np.ndarray
    P_dry: np.ndarray
    rho_u: np.ndarray
    U: np.ndarray
    P_series: np.ndarray
    P_dry_series: np.ndarray
    U_series: np.ndarray
    series: object


def _rho_u(delta):
    near = delta * np.geomspace(1e-4, 0.3, 40)
    rho = np.unique(np.concatenate([np.linspace(1.0, 2.5 * delta, 240), delta - near, delta + near]))
    return rho[rho >= 1.0]


@functools.lru_cache(maxsize=None)
def figure_equilibrium(n, K, V, Q, approach, points=POINTS):
    """The stable equilibrium at load Q with its fields (the figures at fixed load show that one)."""
    prob = figure_problem(n, K, V, approach, control="Q", value=Q)
    sols = [s for s in equilibria_at_load(prob, points=max(points, 12)) if s.stable]
    if len(sols) != 1:
        raise ConvergenceError(f"{_describe(n, K, V, approach)}, Q={Q:g}: {len(sols)} stable equilibria")
    sol = sols[0]
    delta = sol.b / sol.a
    rho_p = np.union1d(np.linspace(0.0, 1.6 * delta, 401), [1.0, delta])
    r_in = sol.a * np.minimum(rho_p, 1.0)
    P = np.where(rho_p <= 1.0, sol.pressure(r_in), np.where(rho_p <= delta, -sol.p0, 0.0))
    P_dry = np.where(rho_p <= 1.0, sol.dry_pressure(r_in), 0.0)
    rho_u = _rho_u(delta)
    U = sol.displacement(sol.a * rho_u)
    ser = [s for s in series.solve_load(Q, n, K, V, approach) if s.stable][0]
    with np.errstate(invalid="ignore"):  # series.displacement evaluates both branches of a where
        U_series = series.displacement(rho_u, n, ser.alpha, ser.gamma, ser.P0)
    return FigureEquilibrium(
        n, K, V, Q, approach, sol.a, sol.b, sol.p0, sol.fa, True, rho_p, P, P_dry, rho_u, U,
        P_series=series.pressure(rho_p, n, ser.alpha, ser.gamma, ser.P0),
        P_dry_series=series.pressure(rho_p, n, ser.alpha, ser.gamma, 0.0),
        U_series=U_series, series=ser)


def stable_at(curve, Q, name):
    """``name`` on the stable branch at load Q (linear interpolation; nan outside it)."""
    s = np.arange(curve.alpha.size) >= curve.ipull
    q, y = curve.Q[s], getattr(curve, name)[s]
    return float(np.interp(Q, q, y, left=np.nan, right=np.nan))


def kink_slopes(eq, eps=(1e-2, 1e-3, 1e-4)):
    """dU1/drho of the series just inside and just outside rho = delta, at relative distances eps."""
    delta = eq.beta / eq.alpha
    g, out = eq.series.gamma, []
    for e in eps:
        pts = delta * np.array([1 - 2 * e, 1 - e, 1 + e, 1 + 2 * e])
        with np.errstate(invalid="ignore"):
            u1 = -series.displacement(pts, eq.n, eq.series.alpha, g, eq.series.P0)
        out.append((e, (u1[1] - u1[0]) / (pts[1] - pts[0]), (u1[3] - u1[2]) / (pts[3] - pts[2])))
    return out


def _pair(n, K, V, points):
    return tuple(figure_curve(n, K, V, ap, points) for ap in APPROACHES)


def _block(n, V, Ks, qlim, points):
    return {"V": V, "qlim": qlim, "curves": [(f"{i + 1}: K = {K:g}", _pair(n, K, V, points)) for i, K in enumerate(Ks)]}


def _table_block(n, qlim, points):
    return {"qlim": qlim, "curves": [(f"{c}: K = {K:g}, V = {V:g}", _pair(n, K, V, points))
                                     for c, (K, V) in TABLE1[n].items()]}


def figure_data(name, points=POINTS):
    """The data one figure draws (cached curves: asking again returns the same objects)."""
    if name == "fig2":
        d = dict(FIG2)
        for n in FIG2["ns"]:
            d[n] = [figure_equilibrium(n, FIG2["K"], FIG2["V"], FIG2["Q"], ap, points) for ap in APPROACHES]
        return d
    if name == "fig3":
        n, K = FIG3["n"], FIG3["K"]
        cases = [(f"{'1' if Q == 0 else '2'}: Q = {Q:g}, V = {V:g}",
                  [figure_equilibrium(n, K, V, Q, ap, points) for ap in APPROACHES]) for Q, V in FIG3["cases"]]
        return {"n": n, "K": K, "cases": cases}
    if name == "fig4":
        n = FIG4["n"]
        curves = [(f"{i + 1}: K = {K:g}, V = {V:g}" + (" (drawn dashed in the paper)" if V > 1e-4 else ""), _pair(n, K, V, points))
                  for i, K in enumerate(FIG4["Ks"]) for V in FIG4["Vs"]]
        q = np.linspace(0.0, FIG4["qlim"][1], 200)
        alpha = (3 * math.pi * q / 8) ** (1 / 3)
        return {"n": n, "qlim": FIG4["qlim"], "curves": curves, "hertz": {"Q": q, "alpha": alpha, "C": 2 * alpha**2}}
    if name == "fig5":
        return {"a": _block(FIG5["n"], FIG5["V"], FIG5["Ks"], FIG5["qlim"], points),
                "b": _block(FIG5B["n"], FIG5B["V"], FIG5B["Ks"], FIG5B["qlim"], points)}
    if name == "fig6":
        return {"a": _table_block(1, (-5.5e-3, 1e-2), points), "b": _table_block(3, (-1.2e-2, 1e-2), points),
                "reading": TABLE1_READING}
    raise ValueError(f"unknown figure {name!r}")
