"""Force-distance curves (issue 13): the separated bridge, touch-down, approach and spring control, approach-retract.

Every expected value comes from an independent source named in a comment:
closed forms, capbem.reference (separate code, no BEM), the Adhesion package,
or another control of capbem (load control) for the limits that relate them.
"""

import json
import math
import re

import numpy as np
import pytest

from capbem import reference as ref
from capbem.apps.cli import main
from capbem.equilibrium import approach as ap
from capbem.equilibrium import bridge as br
from capbem.equilibrium import path as pa
from capbem.equilibrium.continuation import find_pulloff, solve_at_radius
from capbem.equilibrium.loadroots import equilibria_at_load
from capbem.errors import NoEquilibrium
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile, SphereProfile, TableProfile

K0, V0, P00 = 1e-6, 1e-4, 1e-3


def prob(n=1.0, control="C", value=0.0, tol=1e-6, **kw):
    return Problem(PowerProfile(n), control, value=value, numerics=Numerics(tol=tol), **kw)


def rel(x, y, scale=None):
    return abs(x - y) / abs(scale if scale is not None else y)


def slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


def bridge_at_separation(p, D):
    """The BEM bridge state at c = -D, by brentq of bridge_at_radius(b).c + D on (0, b_touch)."""
    from scipy.optimize import brentq

    td = br.touchdown(p)
    b = brentq(lambda b: br.bridge_at_radius(p, b).c + D, 1e-4 * td.b, td.b, xtol=1e-17, rtol=1e-15)
    return br.bridge_at_radius(p, b)


# ------------------------------------------------------------------ 1. lift coefficients


def test_lift_coefficients_closed_forms():
    # reference: U(r) = 4 b E(r/b); E(0) = pi/2, E(1) = 1, int_0^1 k E(k) dk = 2/3 (closed forms)
    u0, u1, lv = br.lift_coefficients()
    assert rel(u0, 2 * math.pi) < 1e-13
    assert rel(u1, 4.0) < 1e-13
    assert rel(lv, 2 * math.pi * 4 * 2 / 3) < 1e-13


# ------------------------------------------------------------------ 2. the elastic bridge, exact in the model


BRIDGE_CASES = [(n, liq, fr) for n in (1, 2) for liq in ("V", "P0") for fr in (0.3, 0.6, 0.9, 0.99)
                if not (n == 2 and liq == "P0" and fr < 0.5)]
# n = 2, fixed P0: c(b) = b^4 - 4 P0 b - h_K has its minimum at b = P0^(1/3) = 0.1 ~ 0.5 b_touch; below it the
# BEM bridge is on the second (small-b) root, the reference returns the root above it by design


@pytest.mark.parametrize("n, liq, frac", BRIDGE_CASES)
def test_bridge_at_radius_is_the_reference_elastic_bridge(n, liq, frac):
    # reference: capbem.reference.elastic_bridge (closed equations, independent code, exact within the model)
    liquid = {"V": V0} if liq == "V" else {"P0": P00}
    p = prob(n=n, K=K0, **liquid)
    td = br.touchdown(p)
    st = br.bridge_at_radius(p, frac * td.b)
    assert st.c < 0
    # the closed model equations hold for the BEM state (volume, Laplace law), reference/bridge.py docstring
    b, D, p0, w = st.b, -st.c, st.p0, 2 * K0
    assert rel(p0 * (b ** (2 * n) + D - 4 * p0 * b), w) < 1e-12
    assert rel(math.pi * (b ** (2 * n + 2) / (n + 1) + D * b * b - 16 * p0 * b**3 / 3), st.volume) < 1e-12
    b, p0, q = ref.elastic_bridge(D, K=K0, n=n, **liquid)
    assert rel(st.b, b) < 1e-12 and rel(st.p0, p0) < 1e-12 and rel(st.q, q) < 1e-12


def _decimal_bridge(b, K, n, V=None, P0=None):
    """The elastic bridge of radius b on f = r**(2n) from the closed model equations in 50-digit decimals.

    Laplace p0 (b**(2n) - c - 4 p0 b) = 2 K and volume pi (b**(2n+2)/(n+1) - c b**2 - 16 p0 b**3/3) = V
    (reference/bridge.py docstring; U(b) = 4 b, L_V = 16 pi/3), the fixed-V quadratic beta p0**2 + G p0 - 2K = 0
    solved in closed form: the exact model at the float inputs b, K, V, P0, to 1e-48.
    """
    from decimal import Decimal, localcontext

    with localcontext() as ctx:
        ctx.prec = 50
        pi = Decimal("3.14159265358979323846264338327950288419716939937510")
        b, w = Decimal(b), 2 * Decimal(K)
        f_b, f_vol = b ** (2 * n), b ** (2 * n + 2) / (n + 1)  # f(b) and int_0^b 2 r f dr
        if P0 is not None:
            p0 = Decimal(P0)
            c = f_b - 4 * b * p0 - w / p0
            out = dict(p0=p0, c=c, volume=pi * (f_vol - c * b * b - 16 * p0 * b ** 3 / 3))
        else:
            V = Decimal(V)
            G, beta = f_b - f_vol / (b * b) + V / (pi * b * b), 16 * b / 3 - 4 * b
            p0 = 2 * w / (G + (G * G + 4 * beta * w).sqrt())
            out = dict(p0=p0, c=f_vol / (b * b) - 16 * p0 * b / 3 - V / (pi * b * b), volume=V)
        out["q"] = -p0 * pi * b * b
        return out


@pytest.mark.parametrize("n, liq", [(1, "V"), (1, "P0"), (2, "V"), (2, "P0")])
def test_bridge_errors_bound_the_rounding(n, liq):
    # reference: the closed model in 50-digit decimals (_decimal_bridge). A bridge state is explicit in b,
    # so its error is rounding alone; bridge_errors must bound it (measured: by 2.7x to 500x, median 15x)
    # and stay near rounding (below 1e-12 of each quantity's magnitude here; c, a difference of volumes
    # that nearly cancel at the touch-down, reaches 2.7e-14)
    liquid = {"V": V0} if liq == "V" else {"P0": P00}
    p = prob(n=n, K=K0, **liquid)
    td = br.touchdown(p)
    for frac in (1 - 1e-7, 1 - 1e-3, 0.9, 0.5, 0.2, 0.05):
        st = br.bridge_at_radius(p, frac * td.b)
        est = br.bridge_errors(p, st)
        for name, exact in _decimal_bridge(st.b, K0, n, **liquid).items():
            true = abs(float(type(exact)(getattr(st, name)) - exact))
            assert true <= est[name], (frac, name, true, est[name])
            assert est[name] <= 1e-12 * abs(getattr(st, name))


# ------------------------------------------------------------------ 3. the rigid limit


@pytest.mark.parametrize("liquid", [dict(V=V0), dict(P0=P00)])
def test_rigid_surface_is_the_rigid_bridge(liquid):
    # reference: capbem.reference.rigid_bridge (thin-gap closed form, rigid flat)
    p = prob(K=K0, effects=Effects(outer_deformation=False), **liquid)
    b_dry = ref.rigid_bridge(0.0, K=K0, **liquid)[0]
    for frac in (0.2, 0.5, 0.9):
        st = br.bridge_at_radius(p, frac * b_dry)
        b, p0, q = ref.rigid_bridge(-st.c, K=K0, **liquid)
        assert rel(st.b, b) < 1e-12 and rel(st.p0, p0) < 1e-12 and rel(st.q, q) < 1e-12
        # the force-distance curve's bridge (whole_lift): the same at the separation h(0) from the surface,
        # lifted as a whole with its axis by 2 pi p0 b (test_simplified_contact_branch_starts_at_the_touchdown)
        st = br.bridge_at_radius(p, frac * b_dry, whole_lift=True)
        b, p0, q = ref.rigid_bridge(st.h_axis, K=K0, **liquid)
        assert rel(st.b, b) < 1e-12 and rel(st.p0, p0) < 1e-12 and rel(st.q, q) < 1e-12
        assert rel(-st.c, st.h_axis + 2 * math.pi * p0 * b) < 1e-12


@pytest.mark.parametrize("liquid", [dict(V=V0), dict(P0=P00)])
def test_stiffening_solid_tends_to_the_rigid_bridge(liquid):
    # reference: rigid_bridge (limit) and elastic_bridge_first_order (the O(1/E*) correction), capbem.reference;
    # stiffening E* by 1/s is K -> s K, P0 -> s P0 at fixed V and fixed D (paper units)
    D, S = 1e-3, 10.0 ** -np.arange(5)
    diff, rem = [], []
    for s in S:
        kw = dict(K=K0 * s, **({"V": V0} if "V" in liquid else {"P0": P00 * s}))
        st = bridge_at_separation(prob(tol=1e-8, **kw), D)
        rb, _, rq = ref.rigid_bridge(D, **kw)
        fb, _, fq = ref.elastic_bridge_first_order(D, **kw)
        diff.append([rel(st.b, rb), rel(st.q, rq)])
        rem.append([rel(st.b, fb), rel(st.q, fq)])
    diff, rem = np.array(diff), np.array(rem)
    for k in range(2):
        # measured: 1.000-1.006 and 1.992-1.999
        assert slope(S, diff[:, k]) == pytest.approx(1.0, abs=0.1)
        assert slope(S, rem[:, k]) == pytest.approx(2.0, abs=0.2)
        assert np.all(rem[:, k] < diff[:, k])


# ------------------------------------------------------------------ 4. continuity through touch-down


@pytest.mark.parametrize("liquid", [dict(V=V0), dict(P0=P00)])
def test_contact_branch_starts_at_the_touchdown(liquid):
    # reference: the touch-down bridge (bridge.touchdown, itself checked against reference.touchdown_separation
    # in test_hard_thin_bridge etc.); the contact branch at a -> 0+ must meet it. The punch rise over the
    # contact disk is f(a) = a^2, so c, q, b differ by O(a^2): slope 2 in a, measured 2.00.
    p = prob(K=K0, tol=1e-8, **liquid)
    td = br.touchdown(p)
    td_ref = ref.touchdown_separation(K=K0, **liquid)
    assert rel(-td.c, td_ref[0]) < 1e-10 and rel(td.b, td_ref[1]) < 1e-12
    fr = np.array([1e-2, 1e-3, 1e-4])
    d = []
    for f in fr:
        sol = solve_at_radius(p, f * td.b)
        d.append([rel(sol.c, td.c), rel(sol.q, td.q), rel(sol.b, td.b), rel(sol.p0, td.p0)])
    d = np.array(d)
    for k in range(3):
        assert np.all(np.diff(d[:, k]) < 0)
        assert slope(fr[1:], d[1:, k]) == pytest.approx(2.0, abs=0.1)  # asymptotic rate, last decade
    # measured at a = 1e-4 b_touch: c 1.1e-6 (V) / 1.3e-7 (P0), q 2e-8, b 1e-8
    assert d[-1, 0] < 2e-6 and np.all(d[-1, 1:3] < 1e-7)
    assert d[-1, 3] < 1e-9


# ------------------------------------------------------------------ 5. Maugis-Dugdale in approach control


MD_P = dict(K=K0, P0=P00)


def md_scaled_errors(sol):
    # reference: capbem.reference.md_paper (Maugis 1992, independent code); errors relative to the size of
    # the Hertz and adhesive terms, as they may cancel (as in tests/test_reference.py)
    lam, length, force, approach = ref.maugis_scales(2 * K0, P00)
    q, c, b = ref.md_paper(sol.a, **MD_P)
    A = sol.a / length
    P, Dl, _ = ref.md_state(A, lam)
    return rel(sol.q, q, force * (A**3 + abs(A**3 - P))), rel(sol.c, c, approach * (A**2 + abs(A**2 - Dl))), rel(sol.b, b)


@pytest.mark.parametrize("frac", [0.5, 0.0, -4.0])
def test_maugis_dugdale_in_approach_control(frac):
    p = prob(tol=1e-10, **MD_P)
    c_t = br.touchdown(p).c  # c > c_touch: contact branch
    c = frac * c_t
    sols = ap.equilibria_at_approach(p.replace(value=c), samples=30)
    contact = [s for s in sols if s.a > 0]
    assert contact
    for s in contact:
        eq, ec, eb = md_scaled_errors(s)
        assert eq < 1e-8 and ec < 1e-8 and eb < 1e-8  # measured <= 3e-12
        assert rel(s.c, c, abs(c_t)) < 1e-10  # the root is at the asked approach


def test_maugis_dugdale_against_the_adhesion_package():
    md = pytest.importorskip("Adhesion.ReferenceSolutions.MaugisDugdale")
    # reference: Adhesion's load_and_displacement (Pastewka, Sanner), R = 1/2, E* = 1/pi, w = 2 K, sigma0 = P0
    p = prob(tol=1e-10, value=1e-3, **MD_P)
    (s,) = [s for s in ap.equilibria_at_approach(p, samples=30) if s.a > 0]
    P, delta = md.load_and_displacement(s.a, 0.5, 1 / math.pi, 2 * K0, P00)
    assert rel(s.q, P) < 1e-8 and rel(s.c, delta) < 1e-8


# ------------------------------------------------------------------ 6. spring limits


@pytest.mark.parametrize("Z", [-1e-4, 1e-3])
def test_stiff_spring_is_approach_control(Z):
    # reference: approach control (k = None); the spring shifts c by q/k = O(1e-11)
    p = prob(K=K0, P0=P00, value=Z)
    held = ap.equilibria_at_approach(p, samples=30)
    spring = ap.equilibria_at_approach(p.replace(stiffness=1e6), samples=30)
    assert len(held) == len(spring)
    for h, s in zip(held, spring):
        assert rel(s.a, h.a) < 1e-6 and rel(s.q, h.q) < 1e-6 and bool(s.stable) == bool(h.stable)


@pytest.mark.parametrize("Q", [-5.99e-6, 1e-5])
def test_soft_spring_is_load_control(Q):
    # reference: load control, loadroots.equilibria_at_load (contact roots; load control has no bridge)
    k = 1e-9
    load = equilibria_at_load(prob(control="Q", value=Q, K=K0, P0=P00))
    p = prob(K=K0, P0=P00, value=load[0].c + Q / k, stiffness=k)
    spring = [s for s in ap.equilibria_at_approach(p, samples=30) if s.a > 0]
    assert len(spring) == len(load)
    for l, s in zip(load, spring):
        assert rel(s.a, l.a) < 1e-5 and bool(s.stable) == bool(l.stable)


# ------------------------------------------------------------------ 7. round trip


@pytest.mark.parametrize("liquid", [dict(V=V0), dict(P0=P00)])
def test_round_trip_approach_to_load(liquid):
    # reference: load control at the load of an approach-control root finds the same state
    p = prob(K=K0, tol=1e-8, value=5e-4, **liquid)
    (s,) = [s for s in ap.equilibria_at_approach(p, samples=30) if s.a > 0]
    load = equilibria_at_load(prob(control="Q", value=float(s.q), K=K0, tol=1e-8, **liquid))
    best = min(load, key=lambda l: abs(l.a - s.a))
    assert rel(best.a, s.a) < 1e-7 and rel(best.c, s.c) < 1e-7


# ------------------------------------------------------------------ 8. folds and landings


def z_of(curve, s):
    return curve.position(curve.point_at(s))


def check_folds_and_landings(fd):
    curve = fd.curve
    zs = np.array([curve.position(p) for p in curve.points])
    ss = np.array([p.s for p in curve.points])
    typical = np.median(np.abs(np.diff(zs) / np.diff(ss)))
    for f in curve.folds:
        # reference: an extremum of Z(s) has dZ/ds = 0, so a step 1e-4 s moves Z by O(step^2)
        step = 1e-4 * abs(f.s)
        zf = curve.position(f)
        for sgn in (1, -1):
            assert abs(z_of(curve, f.s + sgn * step) - zf) < 1e-3 * typical * step  # measured 1e-5
    for j in fd.jumps:
        if j.end is None:
            continue
        # the landing is an equilibrium at the jump's control, on a stable (rising) piece
        assert rel(curve.position(j.end), j.position) < 1e-10
        d = 1e-6 * abs(j.end.s)
        assert z_of(curve, j.end.s + d) > z_of(curve, j.end.s - d)
    return curve


def test_spring_folds_are_flat_and_landings_on_the_curve():
    p = prob(K=K0, P0=P00)
    fd = pa.approach_retract(p, -1e-2, 1e-3, stiffness=1e-3, formation="kelvin", samples=30)
    curve = check_folds_and_landings(fd)
    assert curve.folds and any(j.end is not None for j in fd.jumps)
    # the retract leaves at the fold (snap-off)
    assert any(j.direction == "retract" and j.start is not None and
               any(j.start is f or j.start.s == f.s for f in curve.folds) for j in fd.jumps)


# ------------------------------------------------------------------ 9. approach and retract


def pulloff_is_most_tensile(fd):
    back = [r.q for r in fd.rows if r.direction == "retract" and r.point is not None]
    assert fd.pulloff.q == min(back)


def scale(fd):
    z = [r.position for r in fd.rows]
    return max(abs(r.q) for r in fd.rows) * (max(z) - min(z))


def test_fixed_volume_bridge_formation_is_reversible():
    # reference: approach control on a curve without folds retraces itself: no jump, zero loop work
    fd = pa.approach_retract(prob(K=K0, V=V0), -3e-2, 1e-3, formation="bridge", samples=30)
    assert fd.jumps == ()
    assert abs(fd.dissipated_work) < 1e-10 * scale(fd)
    pulloff_is_most_tensile(fd)


def test_contact_formation_jumps_at_contact_and_dissipates():
    # reference: formation "contact" puts the liquid in at c = 0 (path.py docstring), so the approach
    # is q = 0 up to 0 and the retract follows the bridge: positive loop work
    fd = pa.approach_retract(prob(K=K0, V=V0), -3e-2, 1e-3, formation="contact", samples=30)
    (j,) = [j for j in fd.jumps if j.direction == "approach"]
    assert j.kind == "contact" and j.position == 0.0 and j.end.branch == "contact"
    assert fd.dissipated_work > 1e-2 * scale(fd)  # measured 0.23 of the scale
    pulloff_is_most_tensile(fd)


def test_kelvin_condenses_at_the_kelvin_gap():
    # reference: h_K = 2 K cos(theta) / P0, capbem.reference.kelvin_gap
    fd = pa.approach_retract(prob(K=K0, P0=P00), -1e-2, 1e-3, formation="kelvin", samples=30)
    (j,) = [j for j in fd.jumps if j.direction == "approach"]
    assert j.kind == "condensation" and rel(j.position, -ref.kelvin_gap(K0, 1.0, P00)) < 1e-14
    # held in approach control the liquid appears where the bridge has b -> 0, q -> 0 and vanishes only
    # 4 P0^2 further out (the lifted bridge's end, D_max = h_K + 4 P0^2): a tiny loop, measured 7e-6 of the scale
    assert j.end.branch == "bridge" and abs(fd.dissipated_work) < 1e-4 * scale(fd)  # sign: see report
    pulloff_is_most_tensile(fd)


# ------------------------------------------------------------------ 10. hard cases


def test_hard_thin_bridge():
    # a meniscus radius b ~ R / 1000 (R = 1/2): V = 1e-13, K = 1e-13 (eps = 6e-3)
    # reference: capbem.reference.elastic_bridge and touchdown_separation
    p = prob(K=1e-13, V=1e-13, tol=1e-8)
    td = br.touchdown(p)
    assert 2e-4 < td.b < 1e-3
    assert abs(td.h_axis) < 1e-12 * td.h_b
    D, b, p0, q = ref.touchdown_separation(K=1e-13, V=1e-13)
    # measured: b 2e-16, c 7e-15, q 2e-16 relative (the reference's roots use tolerances scaled to b and D)
    assert rel(td.b, b) < 1e-14 and rel(-td.c, D) < 1e-13 and rel(td.q, q) < 1e-14
    st = br.bridge_at_radius(p, 0.5 * td.b)
    rb, rp, rq = ref.elastic_bridge(-st.c, K=1e-13, V=1e-13)
    assert rel(st.b, rb) < 1e-11 and rel(st.q, rq) < 1e-11
    curve = ap.trace_approach(p, 1e-9, samples=20)
    assert curve.folds == () and curve.points[-1].branch == "contact"


def test_hard_nearly_rigid_solid():
    # K = 1e-10: eps ~ 1e-6. reference: rigid_bridge and touchdown_first_order (capbem.reference)
    p = prob(K=1e-10, V=V0)
    td = br.touchdown(p)
    eps = ref.bridge_smallness(td.b, td.p0)
    assert eps < 1e-5
    assert rel(-td.c, ref.touchdown_first_order(K=1e-10, V=V0)) < 2 * eps
    assert rel(td.b, ref.rigid_bridge(0.0, K=1e-10, V=V0)[0]) < 2 * eps
    st = bridge_at_separation(p, 1e-3)
    assert rel(st.q, ref.rigid_bridge(1e-3, K=1e-10, V=V0)[2]) < 2 * eps
    assert ap.trace_approach(p, 1e-6, samples=20).folds == ()


def test_hard_very_soft_solid_jumps_to_contact_on_condensation():
    # K = 1e-4, P0 = 0.1 (h_K = 2e-3): the lifted surface touches already at D_touch = 5.3e-3 > h_K, so when
    # the liquid condenses (at -h_K, flat surface) the surface jumps straight onto the punch: the
    # condensation lands on the contact branch (path.py: the nearest stable state). reference: kelvin_gap and
    # touchdown_separation (capbem.reference)
    K, P0 = 1e-4, 0.1
    p = prob(K=K, P0=P0)
    hK = ref.kelvin_gap(K, 1.0, P0)
    td = br.touchdown(p)
    assert rel(-td.c, ref.touchdown_separation(K=K, P0=P0)[0]) < 1e-10
    assert -td.c > hK
    fd = pa.approach_retract(p, -2e-2, 1e-2, formation="kelvin", samples=20)
    (j,) = [j for j in fd.jumps if j.direction == "approach"]
    assert j.kind == "condensation" and j.end.branch == "contact" and rel(j.end.c, -hK) < 1e-10
    check_folds_and_landings(fd)


def test_hard_very_soft_fixed_volume_bridge_satisfies_the_model():
    # K = 1e-4, V = 1e-4 (16 p0 b ~ h(b)): the BEM finds a touch-down; it must satisfy the closed model
    # equations of capbem.reference.bridge (volume, Laplace law, axis gap) written out here
    K = 1e-4
    td = br.touchdown(prob(K=K, V=V0))
    D, b, p0 = -td.c, td.b, td.p0
    assert rel(math.pi * (b**4 / 2 + D * b * b - 16 * p0 * b**3 / 3), V0) < 1e-12
    assert rel(p0 * (b * b + D - 4 * p0 * b), 2 * K) < 1e-12
    assert abs(D - 2 * math.pi * p0 * b) < 1e-12 * D


def test_hard_very_soft_fixed_volume_reference_touchdown():
    # reference: capbem.reference.touchdown_separation, whose root search for b stays on the domain where the
    # Laplace quadratic has a real root (here the rigid b0 lies outside it)
    K = 1e-4
    td = br.touchdown(prob(K=K, V=V0))
    D, b, p0, q = ref.touchdown_separation(K=K, V=V0)
    # measured: c 0, b 2e-16, p0 2e-16, q 4e-16 relative
    assert rel(-td.c, D) < 1e-10 and rel(td.b, b) < 1e-12 and rel(td.p0, p0) < 1e-12 and rel(td.q, q) < 1e-12


def test_a_touchdown_between_the_last_doubling_and_the_profile_end_is_found():
    # hunt-edges: touchdown doubles b from 1e-6 V**(1/3) and refused as "the bridge reaches the edge" a step that
    # passed r_max, though the surface touched between the last radius and the end (a sphere of R = 0.5 refused
    # V = 0.014 to 0.12). Here a table of f = r**2 (a cubic spline reproduces it exactly) ends at 0.0933,
    # between the touch-down b = 0.0892 and the next doubling, 0.0973. Reference: reference.touchdown_separation
    # of the power law n = 1
    D, b, p0, q = ref.touchdown_separation(K=K0, V=V0)
    r_max = 0.5 * (b + 1e-6 * V0 ** (1 / 3) * 2 ** 21)
    assert b < r_max < 1e-6 * V0 ** (1 / 3) * 2 ** 21
    r = np.linspace(0.0, r_max, 9)
    td = br.touchdown(Problem(TableProfile(tuple(r), tuple(r * r)), "C", 0.0, K=K0, V=V0))
    assert rel(td.b, b) < 1e-12 and rel(-td.c, D) < 1e-10


def test_a_pushing_bridge_that_opens_before_the_profile_end_reaches_the_edge():
    # hunt-edges: with the azimuthal term a fixed volume pulls with an open axis gap only from b = 0.0252 on (f = r**2,
    # K = 1e-6, V = 1e-4); the doubling grid from 1e-6 V**(1/3) first lands there at 0.0487, and on a table ending
    # at 0.035 it stepped past the end: "no separated bridge holds the volume ... the surface touches at once",
    # the wrong cause. Reference: the power law's touch-down, b = 0.0892 (against scipy's solve of the closed
    # model in test_fixed_volume_bridge_with_the_azimuthal_term_has_a_touchdown), lies beyond the table's end
    eff = Effects(azimuthal_curvature=True)
    assert br.touchdown(prob(K=1e-6, V=1e-4, effects=eff)).b > 0.035
    r = np.linspace(0.0, 0.035, 9)
    table = Problem(TableProfile(tuple(r), tuple(r * r)), "C", 0.0, K=1e-6, V=1e-4, effects=eff)
    with pytest.raises(NoEquilibrium, match=r"the bridge reaches the edge of the punch profile \(r_max = 0\.035\)"):
        br.touchdown(table)


def test_a_bridge_of_a_kelvin_gap_wider_than_the_punch_names_the_gap():
    # the message blamed the volume (liquid.volume / V) for a Laplace-pressure liquid too
    with pytest.raises(NoEquilibrium, match=r"r_max = 0\.5\) before the surface touches it: the Kelvin gap 2 K "
                                            r"cos\(theta\) / P0 = 2 is too wide .*a larger Laplace pressure"):
        br.touchdown(Problem(SphereProfile(0.5), "C", 0.0, K=1e-3, P0=1e-3))


def test_hard_theta_near_90_degrees():
    ct = 0.05
    # fixed V: reference touchdown_separation; fixed P0: the bridge ends at the fold of c(b) = b^2 - 4 P0 b - h_K,
    # D_max = h_K + 4 P0^2 (closed form, reference.bridge _kelvin_radius), where the retract snaps off
    td = br.touchdown(prob(K=K0, V=V0, cos_theta=ct, tol=1e-8))
    D, b, _, _ = ref.touchdown_separation(K=K0, V=V0, cos_theta=ct)
    assert rel(-td.c, D) < 1e-10 and rel(td.b, b) < 1e-12
    p = prob(K=K0, P0=P00, cos_theta=ct)
    fd = pa.approach_retract(p, -5e-3, 1e-3, formation="kelvin", samples=30)
    hK = ref.kelvin_gap(K0, ct, P00)
    bridge_folds = [f for f in fd.curve.folds if f.branch == "bridge"]
    assert len(bridge_folds) == 1 and rel(fd.curve.position(bridge_folds[0]), -(hK + 4 * P00**2)) < 1e-8
    (off,) = [j for j in fd.jumps if j.direction == "retract"]
    assert off.end is None and rel(off.position, -(hK + 4 * P00**2)) < 1e-8
    check_folds_and_landings(fd)


def test_hard_spring_stiffer_than_any_slope_has_no_fold_jumps():
    # reference: approach control (k = 1e6 >> |dq/dc|) on this curve has no fold in contact (test above); only
    # the liquid's appearance and disappearance remain. Its one fold is the lifted bridge's end, at
    # D_max = h_K + 4 P0^2 (closed form, as in test_hard_theta_near_90_degrees), where the retract snaps off;
    # before session 11 the traced bridge stopped at 0.04 b_touch = 1.8e-3, short of that fold's b = 2 P0
    fd = pa.approach_retract(prob(K=K0, P0=P00), -1e-2, 1e-3, stiffness=1e6, formation="kelvin", samples=30)
    (fold,) = fd.curve.folds
    hK = ref.kelvin_gap(K0, 1.0, P00)
    assert fold.branch == "bridge" and rel(fd.curve.position(fold), -(hK + 4 * P00**2)) < 1e-8
    assert all(j.kind in ("condensation", "snap-off") and j.start is None or j.start.branch == "bridge"
               for j in fd.jumps)
    assert not any(j.kind == "fold" for j in fd.jumps)


def test_hard_spring_softer_than_all_jumps_at_the_pulloff():
    # reference: k -> 0 is load control: its one fold is the load minimum, the pull-off of equilibria_at_load
    k = 1e-9
    fd = pa.approach_retract(prob(K=K0, P0=P00), -1e4, 1e4, stiffness=k, formation="kelvin", samples=30)
    (f,) = fd.curve.folds
    assert f.branch == "contact" and f.q <= min(p.q for p in fd.curve.points)
    (off,) = [j for j in fd.jumps if j.direction == "retract"]
    assert off.start.s == f.s and off.end is None
    assert len(equilibria_at_load(prob(control="Q", value=f.q * (1 - 1e-3), K=K0, P0=P00))) == 2
    with pytest.raises(NoEquilibrium):
        equilibria_at_load(prob(control="Q", value=f.q * (1 + 1e-3), K=K0, P0=P00))


# ------------------------------------------------------------------ 11. bad input through the CLI


SCENE = """units = "paper"
[punch]
profile = "power"
n = 1
[liquid]
K = 1e-6
V = 1e-4
[sweep]
C = [-1e-3, 1e-3]
points = 20
formation = "bridge"
"""


def run_cli(tmp_path, capsys, text):
    path = tmp_path / "scene.toml"
    path.write_text(text, encoding="utf-8")
    code = main(["sweep", str(path), "-o", str(tmp_path / "out.csv")])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, err


@pytest.mark.parametrize("k", ["0", "-1.0"])
def test_cli_spring_stiffness_not_positive(tmp_path, capsys, k):
    code, err = run_cli(tmp_path, capsys, SCENE.replace('formation = "bridge"', f'formation = "bridge"\nspring_stiffness = {k}'))
    assert code == 2 and "sweep.spring_stiffness" in err


def test_cli_contact_formation_never_reaching_contact(tmp_path, capsys):
    text = SCENE.replace('"bridge"', '"contact"').replace("C = [-1e-3, 1e-3]", "C = [-1e-3, -1e-4]")
    code, err = run_cli(tmp_path, capsys, text)
    assert code == 3 and "NoEquilibrium" in err


def test_cli_contact_formation_for_kelvin_scene(tmp_path, capsys):
    code, err = run_cli(tmp_path, capsys, SCENE.replace("V = 1e-4", "P0 = 1e-3").replace('"bridge"', '"contact"'))
    assert code == 2 and "sweep.formation" in err


def test_cli_volume_too_large_for_a_sphere(tmp_path, capsys):
    text = SCENE.replace('profile = "power"\nn = 1', 'profile = "sphere"\nradius = 0.5').replace("V = 1e-4", "V = 10.0")
    code, err = run_cli(tmp_path, capsys, text)
    assert code == 3 and "r_max = 0.5" in err


def test_cli_good_scene_runs(tmp_path, capsys):
    # the control for the bad-input tests: the same scene unchanged exits 0
    code, _ = run_cli(tmp_path, capsys, SCENE)
    assert code == 0


def test_cli_solve_at_an_approach_prints_json_with_residuals(tmp_path, capsys):
    # a contact state at an approach: re-solved with its residuals re-checked and the error of the
    # approach propagated into a; a bridge state at a separation: explicit, no discretisation estimate
    scene = tmp_path / "s.toml"
    for C, branch in ((0.01, "contact"), (-0.001, "bridge")):
        scene.write_text('units = "paper"\n[punch]\nprofile = "power"\nn = 1\n[liquid]\nK = 1e-6\nV = 1e-4\n'
                         f'[load]\nC = {C}\n[numerics]\ntol = 1e-8\n')
        assert main(["solve", str(scene), "--json"]) == 0
        sols = json.loads(capsys.readouterr().out)["solutions"]
        assert sols and all(isinstance(s["stable"], bool) for s in sols)
        for s in sols:
            assert abs(s["paper"]["C"] - C) <= 1e-12 * abs(C)
            if branch == "contact":
                assert s["paper"]["alpha"] > 0 and max(s["error_estimate"].values()) <= 1e-8
                assert max(s["residuals"].values()) < 1e-8
            else:
                assert s["paper"]["alpha"] == 0.0


def test_cli_fields_of_a_separated_bridge(tmp_path, capsys):
    # a bridge at a separation: no contact pressure, the lift u = -p0 U(r) of the suction on the disk of
    # radius b (bridge.py docstring), the gap f + u - c with h(0) and h(b) the state's own (bridge_at_radius).
    # Until session 9 --fields on a bridge crashed (AttributeError)
    scene = tmp_path / "s.toml"
    scene.write_text('units = "paper"\n[punch]\nprofile = "power"\nn = 1\n[liquid]\nK = 1e-6\nV = 1e-4\n'
                     '[load]\nC = -0.001\n')
    assert main(["solve", str(scene), "--json", "--fields"]) == 0
    (s,) = json.loads(capsys.readouterr().out)["solutions"]
    f = s["fields"]
    st = bridge_at_separation(prob(K=K0, V=V0), 0.001)
    assert f["p_contact"] == [] and f["r_meniscus"][-1] == pytest.approx(st.b, rel=1e-12)
    assert f["h"][0] == pytest.approx(st.h_axis, rel=1e-9) and f["h"][-1] == pytest.approx(st.h_b, rel=1e-9)
    assert f["u"][0] == pytest.approx(-st.p0 * 2 * math.pi * st.b, rel=1e-12)  # U(0) = 2 pi b, a closed form


def test_cli_fields_under_the_series_is_a_scene_error(tmp_path, capsys):
    # the series has no fields: until session 9 --fields was dropped without a word
    scene = tmp_path / "s.toml"
    scene.write_text('units = "paper"\n[punch]\nprofile = "power"\nn = 1\n[liquid]\nK = 1e-4\nV = 1e-4\n'
                     '[load]\nQ = 0.0\n[numerics]\nmethod = "analytic"\n')
    assert main(["solve", str(scene), "--fields"]) == 2
    assert "numerics.method" in capsys.readouterr().err


@pytest.mark.parametrize("tol", [1e-6, 1e-8])
def test_a_fold_lies_within_its_estimate(tol):
    # examples/afm_force_distance.toml snaps off at a fold of Z = c + q/k on the contact branch. Reference:
    # the stationary point of Z by a sextic through 13 solves at degree 20 on the fold's mesh
    # (tests/naive.py; another degree, polynomial and stencil than the solver's quartic on its own
    # level). Before the fold was fitted (calculus.extremum) its radius was 1e-8 to 4e-8 off at every
    # tol, with no estimate of a, and c 23x beyond its estimate at tol 1e-8
    import dataclasses

    from capbem.api.run import sweep
    from capbem.scene.scene import load_scene
    from naive import sextic_stationary

    scene = load_scene("examples/afm_force_distance.toml")
    scene = dataclasses.replace(scene, numerics=dataclasses.replace(scene.numerics, tol=tol))
    fd = sweep(scene).curve
    fold = next(j.start for j in fd.jumps if j.kind == "snap-off")
    curve, sol = fd.curve, fold.solution
    fine = curve.problem.replace(numerics=Numerics(degree=20))

    def state(a):
        return solve_at_radius(fine, a, sol.start(), mesh=sol.mesh)

    a_ref = sextic_stationary(lambda a: curve.position(ap._point_of(state(a))), fold.s, 1e-3 * fold.s)
    ref = state(a_ref)
    scales = dict(zip(("a", "b", "p0", "c", "q", "fa"), ref.error_scales()))
    est = fold.error_estimate
    for name in ("a", "b", "c", "q"):
        true = abs(getattr(fold, name) - getattr(ref, name)) / scales[name]
        # within the estimate, and not 10x above it; 1e-12: the reference's rounding (its two spacings
        # 1e-3 and 3e-3 agree to 3e-12 in a)
        assert true <= est[name] + 1e-12
        assert est[name] <= 10.0 * true + 1e-12
    assert est["a"] <= tol


def test_the_contact_rows_lie_within_their_estimates():
    # reference: a degree-20 solve at each contact row's radius on the row's own mesh (a convergence study:
    # the levels converge geometrically in the degree, tests/test_convergence.py). A row reports absolute
    # errors of c and q (CurvePoint.errors); each must bound the row's true error, and not by more than 10x
    # (measured on examples/afm_force_distance.toml at tol 1e-6: 1.1x to 2.6x). The fold is excluded: its
    # state is located, and its estimate is of the fold, not of the state at its radius (the test above)
    import dataclasses

    from capbem.api.run import sweep
    from capbem.scene.scene import load_scene

    scene = load_scene("examples/afm_force_distance.toml")
    scene = dataclasses.replace(scene, numerics=dataclasses.replace(scene.numerics, tol=1e-6))
    result = sweep(scene)
    fd = result.curve
    fine = fd.curve.problem.replace(numerics=Numerics(degree=20))
    folds = {id(f) for f in fd.curve.folds}
    points = list({id(r.point): r.point for r in fd.rows if r.point is not None and r.point.branch == "contact"
                   and id(r.point) not in folds}.values())
    assert len(points) > 40
    for pt in points[::6]:
        sol = pt.solution
        ref_state = solve_at_radius(fine, pt.a, sol.start(), mesh=sol.mesh)
        scales = dict(zip(("a", "b", "p0", "c", "q", "fa"), ref_state.error_scales()))
        for name in ("c", "q"):
            true = abs(getattr(pt, name) - getattr(ref_state, name))
            floor = 1e-12 * scales[name]  # the reference's own rounding
            assert true <= pt.errors[name] + floor
            assert pt.errors[name] <= 10.0 * true + floor
            assert pt.errors[name] <= 1e-6 * scales[name]
    # the written rows carry them, in the scene's units; a free punch's are 0
    rows = result.rows()
    assert all(r["c_error"] == 0.0 and r["q_error"] == 0.0 for r in rows if r["branch"] == "none")
    unit = {k: scene.scaling.from_paper(kind, 1.0) for k, kind in (("c", "length"), ("q", "force"))}
    for row, r in zip(fd.rows, rows):
        if row.point is not None:
            for name in ("c", "q"):
                assert r[f"{name}_error"] == pytest.approx(row.point.errors[name] * unit[name], rel=1e-14)
                assert r[f"{name}_error"] > 0.0


# ------------------------------------------------------------------ 12. the force-distance hunt (session 11)


def test_fixed_volume_bridge_with_the_azimuthal_term_has_a_touchdown():
    # With the azimuthal term a fixed volume pulls only where h(b) < 2 b cos(theta), so a short meniscus radius
    # holds no bridge; touchdown searched b -> 0 for one until b**2 underflowed: a ZeroDivisionError for every
    # fixed-volume approach curve with azimuthal_curvature = true. reference: the touch-down of the closed model
    # for f = r^2 solved by scipy (no capbem): V = pi b^4/2 + pi D b^2 - 16 pi p0 b^3/3 (capbem.reference.bridge),
    # (p0 + K/b)(b^2 + D - 4 p0 b) = 2 K (Laplace with the azimuthal term), D = 2 pi p0 b (h(0) = 0)
    from scipy.optimize import fsolve

    K, V = 1e-6, 1e-4
    p = prob(K=K, V=V, tol=1e-8, effects=Effects(azimuthal_curvature=True))
    td = br.touchdown(p)

    def model(x):
        b, p0, D = x
        return [(math.pi * b**4 / 2 + math.pi * D * b * b - 16 * math.pi * p0 * b**3 / 3 - V) / V,
                (p0 + K / b) * (b * b + D - 4 * p0 * b) / (2 * K) - 1.0, (D - 2 * math.pi * p0 * b) / (p0 * b)]

    b, p0, D = fsolve(model, [td.b * 1.01, td.p0 * 0.99, -td.c * 1.01], xtol=1e-14)
    assert rel(td.b, b) < 1e-10 and rel(td.p0, p0) < 1e-10 and rel(-td.c, D) < 1e-8
    # the whole curve: the bridge from the start of the range through touch-down into contact, and back
    fd = pa.approach_retract(p, -0.04, 0.01, None, "bridge", 30)
    assert {r.branch for r in fd.rows} == {"bridge", "contact"} and fd.rows[0].point.p0 > 0


@pytest.mark.parametrize("samples", [8, 60])
def test_the_pulloff_inside_a_branch_is_located(samples):
    # reference: capbem.reference.md_paper (Maugis 1992, no BEM; the contact branch at a fixed Laplace pressure),
    # its least load by scipy's bounded minimiser. Under approach control the retract passes the least load of
    # the contact branch inside a smooth stretch; the pull-off was the least sampled row, 2.0e-5 of q off (at 8
    # and 60 points) against an estimate of 1.3e-11. Now located: 6e-12 off, within its estimate of 1.2e-11.
    from scipy.optimize import minimize_scalar

    p = prob(tol=1e-8, **MD_P)
    best = minimize_scalar(lambda a: ref.md_paper(a, **MD_P)[0], bounds=(1e-3, 0.1), method="bounded",
                           options=dict(xatol=1e-12))
    q_ref = ref.md_paper(best.x, **MD_P)[0]
    pull = pa.approach_retract(p, -3e-3, 0.01, None, "kelvin", samples).pulloff
    assert pull.point.branch == "contact"
    assert abs(pull.q - q_ref) <= pull.point.errors["q"] + 1e-13 * abs(q_ref)
    assert pull.point.errors["q"] < 1e-9 * abs(q_ref)


def test_an_unlocated_pulloff_says_so(monkeypatch):
    # The case above, with the location of the minimum between rows made to fail: the sampled row, 2.0e-5 of q
    # off its Maugis-Dugdale least load (reference as above) against an estimate of 1.3e-11, stands, and the
    # curve says so (pulloff_note) instead of passing that row off as located. Located, the note is empty.
    from capbem.errors import ConvergenceError

    p = prob(tol=1e-8, **MD_P)
    fd = pa.approach_retract(p, -3e-3, 0.01, None, "kelvin", 8)
    assert fd.pulloff_note == ""

    def fails(*args):
        raise ConvergenceError("no extremum within 4 steps (made to fail)")

    monkeypatch.setattr(pa, "load_minimum", fails)
    unlocated = pa.approach_retract(p, -3e-3, 0.01, None, "kelvin", 8)
    assert "least sampled retract row" in unlocated.pulloff_note and "made to fail" in unlocated.pulloff_note
    assert abs(unlocated.pulloff.q - fd.pulloff.q) > 1e3 * fd.pulloff.point.errors["q"]


@pytest.mark.parametrize("liquid", [dict(V=V0), dict(P0=P00)])
def test_simplified_contact_branch_starts_at_the_touchdown(liquid):
    # Without the outer deformation the contact branch at a -> 0+ has the approach c = -2 pi p0 b (the lift of
    # the axis by the suction on the annulus), while the curve's bridge stood on the unlifted surface and touched
    # down at c = 0 (the rigid bridge, which the rough tables keep and cut): Z(s) jumped at s = 0, a spurious fold there ended 26 of 40 such curves of the hunt with "no
    # extremum within 4 steps". reference: rigid_bridge at D = 0 (capbem.reference) for b, p0, q at the touch-
    # down, c = -2 pi p0 b (U(0) = 2 pi b, closed form); the contact branch meets it as f(a) = a^2 (slope 2)
    p = prob(K=K0, tol=1e-8, effects=Effects(outer_deformation=False), **liquid)
    td = br.touchdown(p, whole_lift=True)
    b, p0, q = ref.rigid_bridge(0.0, K=K0, **liquid)
    assert rel(td.b, b) < 1e-12 and rel(td.q, q) < 1e-12 and rel(td.c, -2 * math.pi * p0 * b) < 1e-12
    fr = np.array([1e-2, 1e-3, 1e-4])
    d = np.array([[rel(s.c, td.c), rel(s.q, td.q), rel(s.b, td.b)]
                  for s in (solve_at_radius(p, f * td.b) for f in fr)])
    for k in range(3):
        assert slope(fr[1:], d[1:, k]) == pytest.approx(2.0, abs=0.1)
    assert np.all(d[-1] < 2e-6)  # measured 1.1e-6 (V) / 1.4e-7 (P0) in c, 1e-8 in q
    fd = pa.approach_retract(p, -3e-3, 0.01, 1.0, "bridge" if "V" in liquid else "kelvin", 20)
    assert not [j for j in fd.jumps if j.kind == "fold" and abs(j.start.s) < 1e-3 * td.b]


def test_kelvin_bridge_with_a_weak_lift_condenses_at_the_kelvin_gap():
    # P0 = 1e-5, h_K = 0.2: the lifted bridge at the Kelvin gap has b = 4 P0 = 4e-5 (capbem.reference.elastic_bridge
    # at D = h_K, closed form for n = 1), below the 0.04 b_touch = 0.018 where the traced bridge stopped, so no
    # state lay at -h_K: "no stable state for the liquid to form into" (11 of 37 Kelvin draws of the hunt)
    P0 = 1e-5
    fd = pa.approach_retract(prob(K=K0, P0=P0), -0.3, 1e-3, formation="kelvin", samples=30)
    (j,) = [j for j in fd.jumps if j.direction == "approach"]
    h_k = ref.kelvin_gap(K0, 1.0, P0)
    b, p0, q = ref.elastic_bridge(h_k, K=K0, P0=P0)
    assert j.kind == "condensation" and rel(j.position, -h_k) < 1e-14
    assert j.end.branch == "bridge" and rel(j.end.b, b) < 1e-8 and rel(j.end.q, q) < 1e-8


def test_kelvin_bridge_with_the_azimuthal_term_condenses_at_its_fold():
    # With the azimuthal term h(b) = 2 K / (P0 + K/b) < h_K: no bridge reaches the Kelvin gap, and every Kelvin
    # curve with azimuthal_curvature = true was a NoEquilibrium. The liquid condenses where the bridges begin, at
    # the least approach of the bridge. reference: c(b) = b^2 - 4 P0 b - 2 K / (P0 + K/b) (f = r^2, U(b) = 4 b,
    # capbem.reference.bridge's model with the azimuthal term) minimised by scipy
    from scipy.optimize import minimize_scalar

    K, P0 = 1e-4, 1e-3
    c_of = lambda b: b * b - 4 * P0 * b - 2 * K / (P0 + K / b)
    best = minimize_scalar(c_of, bounds=(1e-4, 0.5), method="bounded", options=dict(xatol=1e-12))
    p = prob(K=K, P0=P0, effects=Effects(azimuthal_curvature=True))
    fd = pa.approach_retract(p, -0.3, 0.02, formation="kelvin", samples=30)
    (j,) = [j for j in fd.jumps if j.direction == "approach"]
    assert j.kind == "condensation" and j.end.branch == "bridge"
    assert rel(j.position, c_of(best.x)) < 1e-12 and rel(j.end.b, best.x) < 1e-5
    assert any(r.direction == "retract" and r.branch == "bridge" for r in fd.rows)


def test_the_pulloff_next_to_the_end_of_the_range_is_located():
    # A retract that ends in contact just past the least load: the least row was the last, and the minimum lay
    # between it and the row before; the pull-off was 2.0e-7 of q off (estimate 2e-13). reference: the load
    # curve's pull-off (continuation.find_pulloff, traced in log a and located on its own); now 1.6e-15 off
    p = prob(K=K0, V=V0, tol=1e-8)
    ref_pull = find_pulloff(p.replace(control="alpha", value=0.01)).pulloff
    pull = pa.approach_retract(p, ref_pull.c - 1e-3 * abs(ref_pull.c), 0.01, None, "bridge", 8).pulloff
    assert abs(pull.q - ref_pull.q) <= pull.point.errors["q"] + ref_pull.error_estimate["q"] * abs(ref_pull.q)


def test_kelvin_with_no_stable_bridge_condenses_at_the_contact_fold():
    # theta = 88.5 deg with the azimuthal term: every bridge is unstable (Z falls along it through the touch-down
    # to a fold in contact), so the first stable state on approach is that fold, and the liquid condenses into it
    # (it was "no stable state for the liquid to form into at -h_K"). reference: the least approach of the
    # contact branch, scipy's bounded minimiser on solve_at_radius (another path: no fold fit); c is flat there,
    # so the two agree to rounding in c (measured 2e-16) and to 1e-9 in a
    from scipy.optimize import minimize_scalar

    p = prob(K=0.02, P0=0.02, cos_theta=math.cos(math.radians(88.5)), tol=1e-8,
             effects=Effects(azimuthal_curvature=True))
    fd = pa.approach_retract(p, -0.2, 0.01, None, "kelvin", 30)
    (j,) = [j for j in fd.jumps if j.direction == "approach"]
    best = minimize_scalar(lambda a: solve_at_radius(p, a).c, bounds=(1e-3, 0.2), method="bounded",
                           options=dict(xatol=1e-10))
    assert j.kind == "condensation" and j.end.branch == "contact"
    assert rel(j.position, best.fun) < 1e-12 and rel(j.end.a, best.x) < 1e-7


def test_a_corner_of_z_at_the_touchdown_is_its_fold():
    # Z(s) has a corner at the touch-down (linear in b on the bridge, a^2 in contact). Here the bridge falls to
    # it and the contact rises from it: the fold is the touch-down itself, where the fit across the corner found
    # no extremum (ConvergenceError, 2 of 160 hunt draws). reference: the touch-down of the simplified bridge
    # with the azimuthal term, closed form: (P0 + K/b) f(b) = 2 K cos(theta) with f = b^2 (h(0) = 0),
    # c = -2 pi P0 b (the whole lift)
    K, P0, ct = 1e-6, 0.03, math.cos(math.radians(75))
    p = prob(K=K, P0=P0, cos_theta=ct, tol=1e-8, effects=Effects(outer_deformation=False, azimuthal_curvature=True))
    b = (-K + math.sqrt(K * K + 8 * P0 * K * ct)) / (2 * P0)
    fd = pa.approach_retract(p, -1e-4, 1e-3, None, "kelvin", 30)
    (fold,) = fd.curve.folds
    assert fold.s == 0.0 and rel(fold.b, b) < 1e-12 and rel(fd.curve.position(fold), -2 * math.pi * P0 * b) < 1e-12
    assert len([n for n in fd.curve.nodes() if n.s == 0.0]) == 1


def test_no_fold_from_rounding_at_the_far_end_of_a_kelvin_bridge(tmp_path):
    # A 5-row table tip (hunt draw seed 2 #159): traced on to 1e-12 b_touch (the commit before), the bridge's Z
    # moved by less than its rounding at b ~ 1e-14, and that wiggle was taken for a fold whose fit failed
    # (ConvergenceError). Now traced to 1e-9 b_touch, with wiggles within the bridge's errors ignored.
    # reference: h_K = 2 K cos(theta) / P0 (capbem.reference.kelvin_gap) for the condensation
    from capbem.api.run import sweep
    from capbem.scene.scene import Scene

    r = np.linspace(0.0, 4.034656440326889, 5)  # as the draw's file: r^2 + r^4/2
    f = r**2 + 0.5 * r**4
    (tmp_path / "tip.csv").write_text("r,f\n" + "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in zip(r, f)))
    K, P0, angle = 2.987914963048999e-08, 0.0017416826282300327, 37.30442924589861
    scene = Scene.from_dict({"units": "paper", "punch": {"profile": "table", "file": str(tmp_path / "tip.csv")},
                             "liquid": {"K": K, "P0": P0, "contact_angle": angle}, "numerics": {"tol": 1e-6},
                             "sweep": {"C": [-4.001472097803221e-05, 8.972219528680439e-05], "points": 2,
                                       "formation": "kelvin"}})
    fd = sweep(scene).curve
    (j,) = [j for j in fd.jumps if j.direction == "approach"]
    assert j.kind == "condensation" and rel(j.position, -ref.kelvin_gap(K, math.cos(math.radians(angle)), P0)) < 1e-12
    assert not [f for f in fd.curve.folds if f.branch == "bridge" and f.b < 1e-3 * fd.curve.touch.b]


@pytest.mark.parametrize("formation, stiffness", [("contact", None), ("kelvin", 1e-3), ("bridge", None)])
def test_a_jump_is_two_rows_at_the_same_position(formation, stiffness):
    # docs/force_distance.md: "a jump is two rows at the same position", and the first row is at the start of the
    # range. The landing state's row carried its own Z, a root of Z at the jump's position to the root's tolerance:
    # 5e-18 off at a contact formation at c = 0 (a step back on the approach), 8e-8 of the start in the hunt
    liquid = dict(P0=P00) if formation == "kelvin" else dict(V=V0)
    lo = -3e-2 if formation != "bridge" else -1e-4
    fd = pa.approach_retract(prob(K=K0, **liquid), lo, 1e-3, stiffness=stiffness, formation=formation, samples=30)
    assert fd.rows[0].position == lo and fd.rows[-1].position == lo
    for j in fd.jumps:
        if j.end is not None:
            (row,) = [r for r in fd.rows if r.point is j.end and r.direction == j.direction]
            assert row.position == j.position
    for direction, sign in (("approach", 1.0), ("retract", -1.0)):
        z = np.array([r.position for r in fd.rows if r.direction == direction])
        assert np.all(sign * np.diff(z) >= 0.0)


# ------------------------------------------------------------------ 13. whether a row meets tol (session 12)


def _row_meets_tol(row, tol):
    """A row's estimate against tol, read off the state itself: a contact row's solve's relative estimate (a
    located pull-off's includes its location), a bridge row's absolute rounding (CurvePoint.errors, bounded
    against 50-digit decimals above) over each magnitude, the free punch exact (q = 0, c = position)."""
    pt = row.point
    if pt is None:
        return True
    if pt.branch == "contact":
        return max(pt.solution.error_estimate.values()) <= tol
    return all(pt.errors[k] / abs(getattr(pt, k)) <= tol for k in ("p0", "c", "q"))


# hunt draw final2 #34: a soft spring, theta = 89.4 deg with the azimuthal term, the simplified gap; the liquid
# condenses into the contact branch's fold, whose Z is so flat that its radius is resolved to 1.6e-2 only
# (two seeds of its fit put it 1.9e-4 apart), far above tol = 1e-6
STEEP_FOLD = """units = "paper"
[punch]
profile = "power"
n = 3.888001039579258
[liquid]
K = 0.007314215252416181
P0 = 3.1529698710858716e-06
contact_angle = 89.3825964237112
[effects]
outer_deformation = false
azimuthal_curvature = true
[sweep]
C = [-49.99433086667477, -1.2086778724643104]
points = 2
formation = "kelvin"
spring_stiffness = 2.5209660574465334e-06
"""


@pytest.mark.parametrize("scene, tol, degree, above", [(STEEP_FOLD, 1e-6, None, True), (None, 1e-8, None, False),
                                                       (None, 1e-8, 8, None)])
def test_force_rows_say_whether_their_estimate_meets_tol(tmp_path, capsys, scene, tol, degree, above):
    # Above: the fold of STEEP_FOLD, a row of both passes; examples/bridge_volume.toml at tol 1e-8: every row
    # meets tol; with a fixed degree tol sets no target (null, an empty CSV cell), as for one solve. Each row's
    # tol_met must be the comparison of its own estimate with tol (_row_meets_tol), the CSV's column and the
    # one note on stderr must say the same. Before, the rows carried error bars but no tol_met.
    import csv
    import re

    from capbem.api.run import sweep
    from capbem.scene.scene import load_scene

    numerics = f"\n[numerics]\ntol = {tol!r}\n" + (f"degree = {degree}\n" if degree else "")
    scene_file = tmp_path / "scene.toml"
    scene_file.write_text((scene or open("examples/bridge_volume.toml").read()) + numerics)
    result = sweep(load_scene(scene_file))
    d = result.to_dict()
    rows = d["curve"]
    direct = [_row_meets_tol(row, tol) for row in result.curve.rows]
    if above is None:
        assert all(r["tol_met"] is None and r["above_tol"] == {} for r in rows)
    else:
        assert [r["tol_met"] for r in rows] == direct
        assert all(r["above_tol"] == {} for r in rows if r["tol_met"])
        assert (not all(direct)) is above
    missed = [r for r in rows if r["tol_met"] is False]
    assert all(min(r["above_tol"].values()) > tol and r["branch"] == "contact" for r in missed)
    assert main(["sweep", str(scene_file), "-o", str(tmp_path / "fd.csv")]) == 0
    err = capsys.readouterr().err
    table = list(csv.DictReader(open(tmp_path / "fd.csv")))
    assert [r["tol_met"] for r in table] == [{None: "", True: "1", False: "0"}[r["tol_met"]] for r in rows]
    if missed:
        worst = max(r["above_tol"]["a"] for r in missed)
        assert re.search(rf"^capbem: note: {len(missed)} of {len(rows)} rows have error estimates above tol = "
                         rf"1e-06 \(at most a {worst:.1e}; ", err, re.M), err
        assert err.count("capbem: note:") == 1 and worst > 1e3 * tol
    else:
        assert err == ""


def test_a_bridge_state_meets_tol_by_its_rounding(tmp_path, capsys):
    # A separated bridge is explicit in b: its estimate is its rounding (bridge_errors, bounded against 50-digit
    # decimals in test_bridge_errors_bound_the_rounding) over each magnitude, and it meets tol as a solve does.
    # At tol 1e-8 it does; at 1e-16, below double precision's rounding of c, it does not. capbem solve at a
    # separation says the same (tol_met was null: "no estimate").
    p = prob(K=K0, V=V0)
    td = br.touchdown(p, whole_lift=True)
    st = br.bridge_at_radius(p, 0.5 * td.b, whole_lift=True)
    errors = br.bridge_errors(p, st)
    for tol, met in ((1e-8, True), (1e-16, False)):
        q = p.replace(numerics=Numerics(tol=tol))
        sol = ap.as_solution(q, ap._bridge_point(q, 0.5 * td.b, td.b), True)
        est = {k: errors[k] / abs(v) for k, v in (("p0", st.p0), ("c", st.c), ("q", st.q))}
        assert all(sol.error_estimate[k] == pytest.approx(v, rel=1e-12) for k, v in est.items())
        assert sol.tol == tol and (not sol.above_tol()) is met
        assert sol.above_tol() == {k: v for k, v in sol.error_estimate.items() if v > tol}
    scene = tmp_path / "s.toml"
    scene.write_text('units = "paper"\n[punch]\nprofile = "power"\nn = 1\n[liquid]\nK = 1e-6\nV = 1e-4\n'
                     '[load]\nC = -0.001\n[numerics]\ntol = 1e-8\n')
    assert main(["solve", str(scene), "--json"]) == 0
    (s,) = json.loads(capsys.readouterr().out)["solutions"]
    assert s["rings"] == 0 and s["tol_met"] is True and 0 < max(s["error_estimate"].values()) < 1e-13


def test_a_steep_punch_probes_its_touchdown_from_the_neighbours_meniscus():
    # Hunt draws (5 of 360; final1 #61 here: n = 4.51, the simplified gap, water at theta = 0): the touch-down's
    # probe at 1e-3 of the first contact radius started from that point's b/a - 1, so b was 1e3 times short of
    # b_touch, the gap f(b) - f(a) ~ b**n 1e-27 of what Laplace's law needs, and its ratio minus 1 rounded to -1:
    # "the residuals at the start are not finite" (ConvergenceError), though the state is there. A seed now
    # lends its meniscus width b - a. references: the Kelvin gap h_K = 2 K cos(theta) / P0 (closed form,
    # capbem.reference.kelvin_gap) where the liquid condenses; the probe's state against an unseeded solve at
    # its radius (another start: the simplified geometry's), within their estimates
    p = prob(n=4.508419104033054, K=0.002040498018453097, P0=0.20430250103709838, tol=1e-6,
             effects=Effects(outer_deformation=False))
    h_k = ref.kelvin_gap(p.K, p.cos_theta, p.P0)
    fd = pa.approach_retract(p, -1.05 * h_k, -0.5 * h_k, None, "kelvin", 20)
    (j,) = [j for j in fd.jumps if j.direction == "approach"]
    assert j.kind == "condensation" and j.end.branch == "contact" and rel(j.position, -h_k) < 1e-12
    first = min((pt for pt in fd.curve.points if pt.branch == "contact"), key=lambda pt: pt.a)
    probe = fd.curve.point_at(1e-3 * first.a, first.solution)
    fresh = solve_at_radius(p, 1e-3 * first.a)
    for k, scale in zip(("b", "c", "q"), fresh.error_scales()[[1, 3, 4]]):
        assert abs(getattr(probe, k) - getattr(fresh, k)) <= (probe.error_estimate[k] + fresh.error_estimate[k]) * scale
    assert rel(probe.b, fd.curve.touch.b) < 1e-6  # b -> b_touch as a -> 0: the branches are one curve


def test_a_sign_change_of_z_within_the_errors_of_vanishing_contacts_is_no_fold():
    # Hunt draw final1 #59 (60 points here): a sphere, theta = 89.9 deg, the simplified gap. At a vanishing
    # contact Z moves by 3e-14 of itself between sampled points, each solved on its own mesh; a sign change of
    # those steps, far within the points' errors, was taken for a fold whose fit on one mesh found none
    # ("no extremum within 4 steps", ConvergenceError). Now it is no fold. reference: the condensation at the
    # Kelvin gap h_K = 2 K cos(theta) / P0 (closed form, capbem.reference.kelvin_gap)
    from capbem.api.run import sweep
    from capbem.scene.scene import Scene

    K, P0, angle = 3.477496548983267e-08, 0.5133514427195418, 89.9171197612772
    scene = Scene.from_dict({"units": "paper", "punch": {"profile": "sphere", "radius": 0.5713486605028495},
                             "liquid": {"K": K, "P0": P0, "contact_angle": angle},
                             "effects": {"outer_deformation": False, "azimuthal_curvature": False},
                             "numerics": {"tol": 1e-6}, "sweep": {"C": [-1.9598930519542865e-10, -1.9479331589023322e-10],
                                                                  "points": 60, "formation": "kelvin"}})
    fd = sweep(scene).curve
    (j,) = [j for j in fd.jumps if j.direction == "approach"]
    assert j.kind == "condensation" and rel(j.position, -ref.kelvin_gap(K, math.cos(math.radians(angle)), P0)) < 1e-12
    contact = [p for p in fd.curve.points if p.branch == "contact"]
    z = np.array([fd.curve.position(p) for p in contact])
    turns = [i for i in range(1, len(z) - 1) if (z[i] - z[i - 1]) * (z[i + 1] - z[i]) < 0]
    assert turns  # the case is what it claims: the sampled steps change sign
    for i in turns:
        err = [p.errors["c"] for p in contact[i - 1:i + 2]]
        assert min(abs(z[i] - z[i - 1]) - err[0] - err[1], abs(z[i + 1] - z[i]) - err[1] - err[2]) <= 0.0


def test_a_bridge_extremum_below_double_precision_is_a_named_error():
    # Hunt draw final2 #30: a Kelvin bridge on the whole-lifted surface (the simplified gap), f = A r**(2n) with
    # 2n = 1.67, has c(b) = f(b) - 2 pi P0 b - h_K: a minimum where f'(b) = 2 pi P0 (closed form below), at
    # 3.4e-8 of the touch-down's b and ~1e-13 of |c| below -h_K. The fit of c over +-4 x 5e-4 of b sees it
    # flat to rounding (its radius is resolved through c to sqrt(2 eps |c| / c'') = 3.7 % only); the error said
    # "the values there are not those of a smooth extremum". Now it names the extremum, its radius and depth.
    from capbem.api.run import sweep
    from capbem.errors import ConvergenceError
    from capbem.scene.scene import Scene

    n, P0 = 0.8365234906804428, 1.408904159168738e-06
    scene = Scene.from_dict({"units": "paper", "punch": {"profile": "power", "n": n},
                             "liquid": {"K": 2.0401756737737753e-06, "P0": P0, "contact_angle": 84.6323754662718},
                             "effects": {"outer_deformation": False, "azimuthal_curvature": False},
                             "numerics": {"tol": 1e-3}, "sweep": {"C": [-0.2709324430381999, 0.0006270916370853816],
                                                                  "points": 2, "formation": "kelvin"}})
    with pytest.raises(ConvergenceError, match=r"the separated bridge has an extremum near b = (\S+) ") as info:
        sweep(scene)
    A = scene.problem(control="C", value=-0.1).profile.A
    b_star = (2 * math.pi * P0 / (2 * n * A)) ** (1 / (2 * n - 1))  # f'(b) = 2 n A b**(2n - 1) = 2 pi P0
    b = float(re.search(r"near b = (\S+) ", str(info.value)).group(1))
    # the minimiser's b (printed to 3 digits) lies where c is within a few roundings of |c| ~ h_K of its least
    # value: c(b) - c(b*) without the constant h_K, which has no cancellation
    rise = A * (b ** (2 * n) - b_star ** (2 * n)) - 2 * math.pi * P0 * (b - b_star)
    h_k = ref.kelvin_gap(2.0401756737737753e-06, math.cos(math.radians(84.6323754662718)), P0)
    assert 0.0 <= rise <= 8 * np.finfo(float).eps * h_k and rel(b, b_star) < 0.15
    assert "no tol changes this" in str(info.value)


def test_no_node_within_its_error_of_a_pass_end_gets_a_row_of_its_own(tmp_path):
    """A contact-formation curve on a spring (R = 10 um, E = 50 MPa, 12 points to 20 nm): a traced node at
    1.99999999997e-8 m, 1.5e-11 of Z from the approach's end at 2e-8 m, had a row beside the landing there,
    and again beside the retract's start (hunt-units, session 13): beyond Z's rounding (1e-12), the test
    below it did not see them, but within the node's own error in Z, which makes it the same state.
    Reference: rows of one branch and direction are distinct states, their positions apart by more than
    the rows' errors in Z (folds.position_error)."""
    import capbem
    from capbem.equilibrium.folds import position_error

    scene = tmp_path / "s.toml"
    scene.write_text('units = "si"\n[punch]\nprofile = "power"\nn = 1\nradius = 1e-05\n[solid]\nE = 5e7\n'
                     'nu = 0.45\n[liquid]\nsurface_tension = 0.072\ncontact_angle = 15\nvolume = 1e-18\n'
                     '[sweep]\napproach = [-0.9e-6, 20e-9]\npoints = 12\nformation = "contact"\n'
                     'spring_stiffness = 0.05\n[numerics]\ntol = 1e-6\n')
    result = capbem.sweep(str(scene))
    curve, rows = result.curve, result.curve.rows
    for prev, row in zip(rows, rows[1:]):
        if prev.direction == row.direction and prev.branch == row.branch and row.point is not None \
                and prev.point is not None:
            err = position_error(curve.curve, row.point) + position_error(curve.curve, prev.point)
            assert abs(row.position - prev.position) > err, (prev.position, row.position, err)


def test_no_state_is_written_twice_at_the_end_of_a_pass():
    """A node of the traced curve within rounding of the range's end (9.99999999999973e-08 against 1e-7 m on the
    AFM example's approach) got its own row beside the landing at the end: the same state twice, 2.7e-14 apart
    (session 12). Reference: rows of one branch and direction are distinct states, so their positions differ
    by more than Z's rounding (1e-12 relative); only a jump puts two rows, of two branches, at one position."""
    import capbem
    from pathlib import Path

    result = capbem.sweep(str(Path(__file__).resolve().parents[1] / "examples" / "afm_force_distance.toml"))
    rows = result.curve.rows
    for prev, row in zip(rows, rows[1:]):
        if prev.direction == row.direction and prev.branch == row.branch:
            assert abs(row.position - prev.position) > 1e-12 * abs(row.position), (prev.position, row.position)
