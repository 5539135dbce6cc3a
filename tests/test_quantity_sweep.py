"""Sweeps over a scene quantity ([sweep] quantity = ...): values, references, flags, errors, solve counts."""

import copy
import math

import pytest

import capbem
from capbem.api.run import sweep
from capbem.errors import SceneError
from capbem.scene.sections import SCENE_QUANTITIES, scene_quantity

KELVIN = {
    "units": "si",
    "punch": {"profile": "power", "n": 1, "radius": 20e-9},
    "solid": {"E": 3e9, "nu": 0.35},
    "liquid": {"surface_tension": 0.072, "relative_humidity": 0.4, "temperature": 298.15, "molar_volume": 1.807e-5},
    "sweep": {"quantity": "relative_humidity", "range": [0.05, 0.5], "points": 2},
}
FIG6 = {
    "units": "paper",
    "punch": {"profile": "power", "n": 1},
    "liquid": {"K": 1e-4, "V": 1e-4},
    "load": {"Q": 0.0},
    "sweep": {"quantity": "V", "range": [1e-4, 2e-4], "points": 2},
}


def scene(base, **sweep_keys):
    d = copy.deepcopy(base)
    d["sweep"].update(sweep_keys)
    return capbem.Scene.from_dict(d)


def rows(result):
    names, data = result.table()
    return [dict(zip(names, r)) for r in data]


def test_the_shared_table_and_overrides():
    assert scene_quantity("V") is SCENE_QUANTITIES["volume"] and scene_quantity("K").name == "surface_tension"
    assert SCENE_QUANTITIES["relative_humidity"].domain() == "(0, 1)"
    s = scene(KELVIN)
    # docs/scene.md: Kelvin's equation gives 126 MPa for water at 40 % RH and 298.15 K
    assert s.with_values({"relative_humidity": 0.4}).liquid.laplace_pressure == pytest.approx(125.7e6, rel=1e-3)
    stiff = s.with_values({"E": 70e9})
    assert stiff.scaling.pressure > s.scaling.pressure and stiff.sweep is None
    assert s.problem_at({"radius": 40e-9}, "alpha", 1.0).K == pytest.approx(s.problem("alpha", 1.0).K / 2)


def test_fig6_volume_sweep_at_fixed_load():
    # docs/figures.md, Fig. 6a at Q = 0, K = 1e-4: F_a = 1.26e-3 (V = 1e-4, curve 4), 1.14e-3 (V = 2e-4, curve 3)
    out = rows(sweep(scene(FIG6)))
    stable = [r for r in out if r["stable"]]
    assert [r["V"] for r in stable] == pytest.approx([1e-4, 2e-4])
    assert [r["fa"] for r in stable] == pytest.approx([1.26e-3, 1.14e-3], rel=5e-3)
    assert all(r["q"] == pytest.approx(0.0, abs=1e-12) for r in stable)


def test_a_pulloff_sweep_by_the_series_is_the_series():
    # reference: capbem.series pulloff at each V, and its simplified approach for the "simplified" column.
    # Until session 9 the pull-off rows ran the BEM's find_pulloff under method = "analytic"
    from capbem.series import equilibria as analytic

    d = copy.deepcopy(FIG6)
    del d["load"]
    d["numerics"] = {"method": "analytic"}
    out = rows(sweep(scene(d, references=["simplified"])))
    assert [r["V"] for r in out] == pytest.approx([1e-4, 2e-4])
    for r in out:
        assert r["pulloff"] == analytic.pulloff(1, 1e-4, r["V"]).Q
        assert r["simplified"] == analytic.pulloff(1, 1e-4, r["V"], "simplified").Q
        assert r["a"] == analytic.pulloff(1, 1e-4, r["V"]).alpha


def test_stiff_pulloff_meets_the_rigid_sphere_and_flags_are_kept():
    d = copy.deepcopy(KELVIN)
    d["solid"] = {"E": 3e13, "nu": 0.35}  # 10**4 times stiffer: the rigid limit
    out = rows(sweep(scene(d, references=["rigid", "kelvin_rigid"])))
    rigid = -4 * math.pi * 20e-9 * 0.072  # Israelachvili (3rd ed., eq. 17.22): F = 4 pi R sigma cos(theta)
    for r in out:
        assert r["rigid_sphere"] == pytest.approx(rigid, rel=1e-12)
        assert r["kelvin_rigid"] == pytest.approx(rigid, rel=1e-9)  # a paraboloid: p0 pi b**2 = 4 pi R sigma
        assert r["pulloff"] == pytest.approx(rigid, rel=2e-3)
    low = out[0]  # RH = 5 %: h_K = 2 sigma / p0 = 0.35 nm, below the 0.5 nm molecular size, computed and marked
    assert low["h_kelvin"] == pytest.approx(0.3504e-9, rel=1e-3) and low["h_kelvin_ok"] is False
    assert out[1]["h_kelvin_ok"] is True and len(out) == 2
    assert {"thin_gap_ratio", "thin_gap_ok", "theta", "status"} <= set(low)


def test_kelvin_rigid_on_a_sphere_is_its_cap_and_flags_a_gap_above_it():
    # reference: the exact sphere's rigid meniscus at a fixed p0 ends where R - sqrt(R**2 - b**2) = h_K, so
    # b**2 = 2 R h_K - h_K**2 and the force p0 pi b**2 (closed form); before, every sphere raised ValueError
    # (the root bracket evaluated f at r = 2R, beyond the sphere)
    d = copy.deepcopy(KELVIN)
    d["punch"] = {"profile": "sphere", "radius": 20e-9}
    d["solid"] = {"E": 3e13, "nu": 0.35}
    low, high = rows(sweep(scene(d, range=[0.4, 0.99999], references=["kelvin_rigid"])))
    p0 = 8.314462618 * 298.15 / 1.807e-5 * math.log(1 / 0.4)
    h = 2 * 0.072 / p0
    assert low["kelvin_rigid"] == pytest.approx(-math.pi * p0 * (2 * 20e-9 * h - h * h), rel=1e-9)
    assert low["pulloff"] == pytest.approx(low["kelvin_rigid"], rel=2e-3)  # stiff: the rigid limit
    # at 99.999 % h_K = 0.1 mm: no b on a 20 nm sphere; the cell is empty and the status says why
    assert high["kelvin_rigid"] is None and "no kelvin_rigid: h_K = 0.000104966" in high["status"]


def test_a_pulloff_row_beyond_what_double_precision_resolves_is_flagged():
    # a soft sphere (E = 1.4 MPa) under hexadecane at 2.4 % RH and tol = 1e-10. Before session 12 the trace
    # toward the pull-off broke off where the thin meniscus (b/a - 1 ~ 2e-5) could not meet tol (exit 4 of a
    # level), and the row named that cause; now the ladder answers such a state flagged (its estimates raised to
    # the rounding floor), the trace reaches the pull-off, and the located pull-off is judged by this tol, so
    # the row says its estimates are above it. Its location a is resolved only to ~1e-7 (q is flat there);
    # an ad hoc check against a quartic fit of 21 loads solved to 1e-16 of their rounding found q 1.7e-10 and
    # a 1e-8 off, within the estimates the row names.
    d = {"units": "si", "punch": {"profile": "sphere", "radius": 1.131690477135305e-05},
         "solid": {"E": 1425026.0861270293, "nu": 0.17},
         "liquid": {"surface_tension": 0.027, "relative_humidity": 0.02418392414768359, "temperature": 325.0,
                    "molar_volume": 0.000293},
         "numerics": {"tol": 1e-10}, "sweep": {"quantity": "temperature", "range": [325.0, 400.0], "points": 2}}
    out = rows(sweep(capbem.Scene.from_dict(d)))
    for r in out:
        assert r["status"].startswith("flag: error estimate above tol = 1e-10 (a "), r["status"]
        assert r["pulloff"] < 0


def test_a_vanishing_pulloff_on_a_trace_that_broke_off_later_is_the_limit_and_says_so(tmp_path):
    # the hunt's tabulated 4.3 um sphere (41 rows to 0.9 R) on E = 80 GPa at 99.98 % RH: the meniscus (b = 0.98
    # of the table) reaches the table's end as a grows, so the trace toward larger a breaks off, after its
    # minimum at its first point. Before, that point's load was the pull-off with status "ok" (0.47 % short
    # of the limit, estimate 2e-13). Reference: the rigid sphere cap at the Kelvin pressure, p0 pi (2 R h_K -
    # h_K**2), which the stiff contact meets as a -> 0
    R = 3.897346567327981e-06 / 0.9
    r = [0.9 * R * i / 40 for i in range(41)]
    (tmp_path / "tip.csv").write_text("r,f\n" + "".join(f"{x!r},{R - math.sqrt(R * R - x * x)!r}\n" for x in r))
    liquid = {"surface_tension": 0.09062234296212276, "contact_angle": 83.9125161300136,
              "relative_humidity": 0.999795655229506, "temperature": 360.6827144044961, "molar_volume": 7.3e-05}
    d = {"units": "si", "punch": {"profile": "table", "file": str(tmp_path / "tip.csv")},
         "solid": {"E": 79926232915.6183, "nu": 0.5}, "liquid": liquid, "numerics": {"tol": 1e-4},
         "sweep": {"quantity": "temperature", "range": [360.6827144044961, 361.0], "points": 2}}
    row = rows(sweep(capbem.Scene.from_dict(d)))[0]
    p0 = 8.314462618 * liquid["temperature"] / liquid["molar_volume"] * math.log(1 / liquid["relative_humidity"])
    h = 2 * liquid["surface_tension"] * math.cos(math.radians(liquid["contact_angle"])) / p0
    assert row["status"] == "flag: pull-off at vanishing contact (the a -> 0 limit)"
    assert row["pulloff"] == pytest.approx(-math.pi * p0 * (2 * R * h - h * h), rel=1e-4)


def count_simplified(monkeypatch):
    from capbem.equilibrium import ladder

    calls = {"simplified": 0, "exact": 0}
    real = ladder.solve_state

    def counting(problem, *args, **kwargs):
        calls["exact" if problem.effects.outer_deformation else "simplified"] += 1
        return real(problem, *args, **kwargs)

    monkeypatch.setattr(ladder, "solve_state", counting)
    return calls


@pytest.mark.parametrize("base", [KELVIN, FIG6], ids=["pulloff", "at-load"])
def test_no_simplified_solve_unless_asked(monkeypatch, base):
    calls = count_simplified(monkeypatch)
    sweep(scene(base, references=["rigid"] if base is KELVIN else []))
    assert calls["exact"] > 0 and calls["simplified"] == 0
    sweep(scene(base, references=["simplified"]))
    assert calls["simplified"] > 0


@pytest.mark.parametrize("change, key, words", [
    ({"quantity": "humidity"}, "sweep.quantity", "relative_humidity"),
    ({"range": [0.05, 1.0]}, "sweep.range", "(0, 1)"),
    ({"quantity": "volume", "range": [1e-24, 1e-23]}, "sweep.quantity", "fixed volume"),
    ({"quantity": "contact_angle", "range": [0, 90]}, "sweep.range", "[0, 90)"),
    ({"references": ["rigid", "hertz"]}, "sweep.references", "simplified"),
])
def test_bad_axes_are_scene_errors(change, key, words):
    with pytest.raises(SceneError) as err:
        scene(KELVIN, **change)
    assert err.value.key == key and words in str(err.value)


def test_humidity_in_a_volume_scene_and_load_conflicts():
    with pytest.raises(SceneError) as err:
        scene(FIG6, quantity="relative_humidity", range=[0.1, 0.5])
    assert err.value.key == "sweep.quantity"  # paper units: relative_humidity is SI only
    d = copy.deepcopy(KELVIN)
    d["liquid"] = {"surface_tension": 0.072, "volume": 1e-24}
    with pytest.raises(SceneError) as err:
        capbem.Scene.from_dict(d)
    assert err.value.key == "sweep.quantity" and "Kelvin" in str(err.value)
    d = copy.deepcopy(FIG6)
    d["sweep"] = {"Q": [0.0, 1e-3], "points": 2}  # the old load sweeps still conflict with [load]
    with pytest.raises(SceneError) as err:
        capbem.Scene.from_dict(d)
    assert err.value.key == "sweep"


def test_cli_writes_every_row(tmp_path):
    from capbem.apps.cli import main

    path = tmp_path / "s.toml"
    path.write_text('units = "paper"\n[punch]\nprofile = "power"\nn = 1\n[liquid]\nK = 1e-4\nV = 1e-4\n'
                    '[load]\nQ = 0.0\n[sweep]\nquantity = "K"\nrange = [1e-4, 2e-4]\npoints = 2\nspacing = "log"\n')
    assert main(["sweep", str(path), "-o", str(tmp_path / "o.csv")]) == 0
    lines = (tmp_path / "o.csv").read_text().splitlines()
    assert lines[0].startswith("K,q,fa,a,b,p0,volume,stable,") and "status" in lines[0] and len(lines) >= 3
