"""The stress matrix of hard cases, shared by tests/test_stress.py and benchmarks/stress_matrix.py.

Each case is a scene dict (parsed by capbem.Scene.from_dict, so the scene
boundary is exercised too) plus an optional check on the result. A case
passes when it converges with every error estimate below its tol and its
check holds, or when it raises one of capbem's named errors for a stated
reason (``expect``).
"""

import math
import time

import capbem
from capbem import reference
from capbem.series import equilibria as analytic
PAPER = {"units": "paper"}


def paper(n=1, K=1e-4, V=1e-4, load=None, tol=1e-8, **extra):
    d = {**PAPER, "punch": {"profile": "power", "n": n}, "liquid": {"K": K, "V": V},
         "load": load or {"alpha": 0.1}, "numerics": {"tol": tol}}
    d.update(extra)
    return d


def rigid_ratio(result):
    """F_a over the rigid-punch value 2 pi K (1 + gamma^2) for n = 1 (from 4 pi R sigma, R = 1/2).

    For a rigid paraboloid the simplified approach is exact, and (3.2) with
    (2.21) gives F_a = 2K (pi - 2 asin g + 2 g sqrt(1 - g^2)) / (1 - g^2)
    = 2 pi K (1 + g^2 - 4 g^3 / (3 pi) + O(g^4)).
    """
    s = result.solutions[0]
    K = result.scene.liquid.surface_tension
    return s.fa / (2 * math.pi * K * (1 + s.gamma ** 2))


def _tiny(alpha):
    def check(result):
        s = result.solutions[0]
        # F_a -> -Q as gamma -> 0: F_a + Q = q_dry(a) = 8 a^3 / (3 pi) exactly (Hertz, A = 1)
        return abs(s.fa + s.q) / abs(s.q) < 1e-2 * (alpha / 1e-2) ** 3 + 1e-12

    return check


CASES = []


def case(name, scene, check=None, expect=None, slow=False):
    CASES.append({"name": name, "scene": scene, "check": check, "expect": expect, "slow": slow})


for alpha in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6):
    case(f"tiny contact alpha={alpha:g}", paper(load={"alpha": alpha}), _tiny(alpha))
for V in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9):
    case(f"thin meniscus V={V:g}, Q=1e-3", paper(V=V, load={"Q": 1e-3}), slow=V < 1e-6)
for n in (1, 2, 3, 4, 6, 8, 0.75, 1.5, 2.5):
    case(f"steep punch n={n:g}, Q=0", paper(n=n, load={"Q": 0.0}), slow=n in (6, 8, 2.5))
def _nearly_rigid(result):
    # the contact's own indentation lowers h(b) by ~a^2 against b^2 - a^2, raising P0 and F_a by
    # ~gamma^2 beyond 2 pi K (1 + gamma^2); the gamma^3 term of the rigid closed form is smaller
    g = result.solutions[0].gamma
    return abs(rigid_ratio(result) - 1) < 2 * g * g


for K in (1e-9, 1e-7, 1e-5, 1e-3, 1e-2, 1e-1):
    case(f"stiffness K={K:g}, Q=0", paper(K=K, load={"Q": 0.0}), _nearly_rigid if K <= 1e-7 else None,
         slow=K >= 1e-2)
# V = 1e-9 at Q = 0 (b/a - 1 = 2e-4) sits at the rounding floor of its volume: the reciprocity volume's terms
# cancel 1.5e4:1 and amplify the LU's rounding of c_p (2e-11 per ulp of b) to ~5e-9 in the volume residual
# (docs/performance.md, session 12). At tol 1e-8, whether the estimate (twice the re-check's spread) falls under
# tol was the luck of where Newton stopped: 1.6e-9 before session 12's compiled Newton, 1.3e-8 after, for
# answers 3.6e-9 apart in p0. It is asked at a tol it resolves.
for V in (1e-9, 1e-7, 1e-5, 1e-3, 1e-1, 1.0):
    tol = 1e-7 if V == 1e-9 else 1e-8
    case(f"volume V={V:g}, Q=0" + (f", tol {tol:g}" if tol != 1e-8 else ""), paper(V=V, load={"Q": 0.0}, tol=tol),
         slow=V in (1e-9, 1.0))
for factor in (100.0, 10.0, 1.0, 0.0, -0.5, -0.999999):
    # loads as multiples of |pull-off| = 5.2139e-4 (n = 1, K = V = 1e-4, series)
    case(f"load Q={factor:g}|pull-off|", paper(load={"Q": factor * 5.2139450e-4}))
case("beyond pull-off Q=-1.01|pull-off|", paper(load={"Q": -1.01 * 5.2139450e-4}), expect=capbem.NoEquilibrium)

# the turning point, located by the series (capbem.analytic.pulloff), and 1e-6 to either side
_PULL = analytic.pulloff(1, 1e-4, 1e-4)
for label, factor in (("at", 1.0), ("1e-6 below", 1 - 1e-6), ("1e-6 above", 1 + 1e-6)):
    case(f"turning point, alpha {label} pull-off", paper(load={"alpha": _PULL.alpha * factor}),
         lambda r: abs(r.solutions[0].q / _PULL.Q - 1) < 1e-8)
case("turning point, Q 1e-6 above pull-off (two close roots)", paper(load={"Q": _PULL.Q * (1 - 1e-6)}),
     lambda r: len(r.solutions) == 2 and r.solutions[0].stable is False and r.solutions[1].stable)

SI_SOLID_SILICON = {"E": 169e9, "nu": 0.22}
case("AFM tip R=10 nm, water, RH 30%",
     {"punch": {"profile": "sphere", "radius": 10e-9}, "solid": SI_SOLID_SILICON,
      "liquid": {"surface_tension": 0.072, "relative_humidity": 0.3, "temperature": 298.15,
                 "molar_volume": 1.8e-5},
      "load": {"force": 0.0}})
def _fills_the_sphere(result):
    # 1 uL fits under the exact 1 mm sphere (pi R**3 / 3 = 1.047 uL up to r = R), not under its paraboloid
    # ((4 R v / pi)**(1/4) = 1.06 mm > R): b = 0.994 R, where the rigid cap volume
    # 2 pi (R b**2 / 2 + ((R**2 - b**2)**1.5 - R**3) / 3) holds the drop to the contact's share. Until the RH
    # hunt a trace's start scaled b/a - 1 with a, put b past the sphere's end and ended as NoEquilibrium
    R, (s,) = 1e-3, result.solutions
    b = result.scene.scaling.from_paper("length", s.b)
    cap = 2 * math.pi * (R * b * b / 2 + ((R * R - b * b) ** 1.5 - R ** 3) / 3)
    return 0.98 * R < b < R and s.stable and abs(cap / 1e-9 - 1) < 0.05


case("glass sphere R=1 mm on PDMS, 1 uL drop",
     {"punch": {"profile": "sphere", "radius": 1e-3}, "solid": {"E": 1.5e6, "nu": 0.49},
      "liquid": {"surface_tension": 0.072, "volume": 1e-9},
      "load": {"force": 0.0}}, _fills_the_sphere)
case("glass sphere R=1 mm on PDMS, 1 nL drop",
     {"punch": {"profile": "sphere", "radius": 1e-3}, "solid": {"E": 1.5e6, "nu": 0.49},
      "liquid": {"surface_tension": 0.072, "volume": 1e-12},
      "load": {"force": 0.0}}, slow=True)
case("steel asperity R=50 um, oil film",
     {"punch": {"profile": "power", "n": 1, "radius": 50e-6}, "solid": {"E": 210e9, "nu": 0.3},
      "liquid": {"surface_tension": 0.03, "volume": 1e-18},
      "load": {"force": 1e-4}})


# force-distance hard cases (docs/force_distance.md): approach control, the separated bridge, springs
def _bridge_matches_reference(K, V, cos_theta=1.0):
    def check(result):
        # the bridge equations solved independently in closed form (capbem/reference/bridge.py)
        s = [x for x in result.solutions if x.a == 0.0][0]
        b, p0, q = reference.elastic_bridge(-s.c, K=K, V=V, cos_theta=cos_theta)
        return abs(s.q / q - 1) < 1e-10 and abs(s.b / b - 1) < 1e-10

    return check


def _approach(K, V, C, spring=None, **liquid):
    load = {"C": C} if spring is None else {"C": C, "spring_stiffness": spring}
    return paper(K=K, V=V, load=load) | ({"liquid": {"K": K, "V": V, **liquid}} if liquid else {})


_THIN = reference.touchdown_separation(K=1e-9, V=1e-9)[0]
case("bridge 1000x thinner than the punch (h(b) ~ 5e-4 R), C = -2 D_touch",
     _approach(1e-9, 1e-9, -2 * _THIN), _bridge_matches_reference(1e-9, 1e-9))
case("nearly rigid solid K=1e-10, bridge at C=-0.005", _approach(1e-10, 1e-4, -0.005),
     _bridge_matches_reference(1e-10, 1e-4))
# so soft that the suction lifts the surface to the apex while the bridge is still as tall as it is wide
# (touch-down at h(b)/b ~ 1): at C = -0.005 only contact states exist
case("very soft solid K=1e-2: the surface jumps to the punch first", _approach(1e-2, 1e-4, -0.005),
     lambda r: all(s.a > 0 for s in r.solutions))
case("contact angle 87 deg (cos 0.05), bridge at C=-0.001", _approach(1e-6, 1e-4, -0.001, contact_angle=87.134),
     _bridge_matches_reference(1e-6, 1e-4, math.cos(math.radians(87.134))))
case("spring stiffer than any slope (k=1e3), C=0", _approach(1e-6, 1e-4, 0.0, spring=1e3),
     lambda r: all(s.stable for s in r.solutions))
case("spring softer than all (k=1e-9), base at C=0", _approach(1e-6, 1e-4, 0.0, spring=1e-9))


def run(c):
    """Solve one case; returns a row dict for the table."""
    t = time.perf_counter()
    row = {"case": c["name"], "status": "", "iterations": "", "estimate": "", "time_s": 0.0, "ok": False}
    try:
        result = capbem.solve(capbem.Scene.from_dict(c["scene"]))
        tol = result.scene.numerics.tol
        sols = result.solutions
        # a separated bridge is explicit in b: it carries no discretisation error estimate
        est = max((max(s.error_estimate.values()) for s in sols if s.error_estimate), default=0.0)
        row.update(status=f"converged ({len(sols)} equilibria)" if len(sols) > 1 else "converged",
                   iterations=sum(s.iterations for s in sols), estimate=f"{est:.1e}")
        ok = est <= tol and all(math.isfinite(v) for s in sols for v in s.values().values())
        if c["check"] is not None:
            ok = ok and bool(c["check"](result))
        row["ok"] = ok and c["expect"] is None
        if not ok:
            row["status"] += " (check failed)"
    except capbem.CapbemError as exc:
        row["status"] = f"{type(exc).__name__}: {str(exc)[:90]}"
        row["ok"] = c["expect"] is not None and isinstance(exc, c["expect"])
    except Exception as exc:  # anything unnamed is a defect; the table shows it
        row["status"] = f"CRASH {type(exc).__name__}: {str(exc)[:90]}"
    row["time_s"] = time.perf_counter() - t
    return row
