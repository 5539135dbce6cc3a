"""Rough surfaces (capbem.rough, issue 15): GW sums of capbem's asperity law."""

import dataclasses
import json
import math

import numpy as np
import pytest

import capbem
from capbem.errors import SceneError
from capbem.equilibrium.approach import equilibria_at_position, trace_approach
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.rough.gw import Exponential, statistical_sum
from capbem.rough.laws import DryLaw, Summit
from capbem.scene.scene import Scene

E, NU, SIGMA = 70e9, 0.17, 0.072
ESTAR = E / (1 - NU * NU)


def scene_dict(surface, load=None, sweep=None, rh=0.5):
    d = {"units": "si", "solid": {"E": E, "nu": NU},
         "liquid": {"surface_tension": SIGMA, "relative_humidity": rh, "temperature": 298.15,
                    "molar_volume": 1.807e-5},
         "surface": surface}
    if load is not None:
        d["load"] = load
    if sweep is not None:
        d["sweep"] = sweep
    return d


GAUSS = {"nominal_area": 1e-8, "asperity_radius": 1e-6, "asperity_density": 1e12, "heights": "gaussian",
         "height_std": 1e-9}


def test_dry_equals_the_gw_closed_form_for_exponential_heights():
    # Greenwood & Williamson (1966), derived here: phi = exp(-z/s)/s on z > 0, Hertz q = (4/3) E* sqrt(R) c**1.5;
    # for d > 0, F = N (4/3) E* sqrt(R) exp(-d/s) int_0^inf t**1.5 exp(-t/s) dt/s = N (4/3) E* sqrt(R) Gamma(5/2) s**1.5 exp(-d/s)
    R, s, N = 1e-6, 3e-9, 1e6
    d = np.linspace(0.1e-9, 30e-9, 25)
    rows = statistical_sum(DryLaw(Summit(R, ESTAR)), Exponential(s), N, 1e12, d)
    closed = N * 4 / 3 * ESTAR * math.sqrt(R) * math.gamma(2.5) * s ** 1.5 * np.exp(-d / s)
    assert np.max(np.abs(rows.force / closed - 1)) < 1e-12
    assert rows.quadrature_error < 1e-12
    # the contacting count is N exp(-d/s) exactly
    assert np.allclose(rows.contacting, N * np.exp(-d / s), rtol=1e-14)


def _single_exact(R, rh, c):
    """capbem's own single-asperity force at approach c [m]: the retract branch (largest s stable), fresh solve."""
    from capbem.model.units import kelvin_pressure

    L, ps = 2 * R, math.pi * ESTAR
    p0 = kelvin_pressure(rh, 298.15, 1.807e-5)
    prob = Problem(PowerProfile(1.0), "C", c / L, K=SIGMA / (ps * L), P0=p0 / ps, numerics=Numerics(tol=1e-10))
    curve = trace_approach(prob, max(c / L, 0.0) + 1e-3)
    stable = [p for p, st in equilibria_at_position(curve, c / L) if st]
    return max(stable, key=lambda p: p.s).q * ps * L * L, (abs(curve.touch.q) * ps * L * L)


@pytest.fixture(scope="module")
def identical(tmp_path_factory):
    path = tmp_path_factory.mktemp("rough") / "summits.csv"
    path.write_text("height,radius\n" + "0.0,1e-6\n" * 7)
    return path


@pytest.mark.parametrize("d", [1.0e-9, 0.1e-9, -0.5e-9])  # bridge, bridge near touch-down, contact
def test_identical_summits_equal_n_times_the_single_asperity(identical, d):
    surf = {"nominal_area": 1e-10, "summits": str(identical), "laws": ["exact"]}
    result = capbem.solve(Scene.from_dict(scene_dict(surf, load={"separation": d})))
    (row,) = result.rows
    single, scale = _single_exact(1e-6, 0.5, -d)
    assert result.laws["exact"]["table_error"] <= 1e-6
    assert abs(row.force[0] - 7 * single) <= 7 * 1e-6 * max(abs(single), scale)


def test_table_error_is_measured_and_below_1e6():
    result = capbem.sweep(Scene.from_dict(scene_dict(dict(GAUSS, laws=["exact", "simplified"]),
                                                     sweep={"separation": [-1e-9, 6e-9], "points": 5})))
    for law in ("exact", "simplified"):
        info = result.laws[law]
        assert 0 < info["table_error"] <= 1e-6 and info["table_midpoints"] > 0
        assert info["quadrature_error"] < 1e-6
    assert not result.warnings


@pytest.mark.parametrize("key,value", [("asperity_density", 0.0), ("asperity_radius", -1e-6),
                                       ("height_std", 0.0), ("nominal_area", -1.0)])
def test_bad_statistics_name_their_key(key, value):
    with pytest.raises(SceneError) as exc:
        Scene.from_dict(scene_dict(dict(GAUSS, **{key: value}), load={"separation": 1e-9}))
    assert exc.value.key == f"surface.{key}"


@pytest.mark.parametrize("radius", [1e308, 1e-320])
def test_a_summit_radius_whose_A_leaves_the_floating_point_range_names_its_key(radius, tmp_path):
    """surface.asperity_radius = 1e308 or 1e-320 (and such a row of a summits file) passed as positive and
    ended in a ValueError traceback from PowerProfile (A = 1/(2R) = 0 or inf)."""
    with pytest.raises(SceneError) as exc:
        Scene.from_dict(scene_dict(dict(GAUSS, asperity_radius=radius), load={"separation": 1e-9}))
    assert exc.value.key == "surface.asperity_radius" and "floating-point range" in str(exc.value)
    path = tmp_path / "s.csv"
    path.write_text(f"height,radius\n0,1e-6\n1e-9,{radius!r}\n")
    with pytest.raises(SceneError) as exc:
        Scene.from_dict(scene_dict({"nominal_area": 1e-10, "summits": str(path)}, load={"separation": 0.0}))
    assert exc.value.key == "surface.summits" and "line 3" in str(exc.value)


def test_a_separation_range_whose_width_overflows_is_a_scene_error():
    """sweep.separation = [-1e308, 1e308] was accepted; np.linspace made the separations nan and inf."""
    with pytest.raises(SceneError) as exc:
        Scene.from_dict(scene_dict(GAUSS, sweep={"separation": [-1e308, 1e308], "points": 3}))
    assert exc.value.key == "sweep.separation" and "hi - lo overflows" in str(exc.value)


def test_bad_summit_rows_are_named_by_line(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("height,radius\n0,1e-6\n# a comment\n1e-9,-1e-6\nx,1e-6\n2e-9,1e-6\n")
    with pytest.raises(SceneError) as exc:
        Scene.from_dict(scene_dict({"nominal_area": 1e-10, "summits": str(path)}, load={"separation": 0.0}))
    assert "line 4" in str(exc.value) and "line 5" in str(exc.value) and "line 2" not in str(exc.value)


def test_a_summits_file_with_a_byte_order_mark_is_read(tmp_path):
    """A CSV saved as "UTF-8 with BOM" (Excel's CSV UTF-8) was refused: "the first row must be the header
    height,radius", which it was. Reference: the same rows without the BOM."""
    plain, bom = tmp_path / "plain.csv", tmp_path / "bom.csv"
    plain.write_text("height,radius\n0,1e-6\n2e-9,5e-7\n")
    bom.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    scenes = [Scene.from_dict(scene_dict({"nominal_area": 1e-10, "summits": str(p)}, load={"separation": 0.0}))
              for p in (plain, bom)]
    assert scenes[1].surface.summits == scenes[0].surface.summits == ((0.0, 1e-6), (2e-9, 5e-7))

def test_a_map_of_a_surface_is_refused_as_such():
    """[map] beside [surface] and its [load] separation was refused as "this map needs a load: give [load]"."""
    axis = {"quantity": "relative_humidity", "range": [0.3, 0.6], "count": 2}
    d = {**scene_dict(GAUSS, load={"separation": 0.0}),
         "map": {"x": axis, "y": {"quantity": "contact_angle", "range": [0.0, 30.0], "count": 2}, "record": ["alpha"]}}
    with pytest.raises(SceneError) as exc:
        Scene.from_dict(d)
    assert exc.value.key == "map" and "[surface] and [map] conflict" in str(exc.value)

def test_a_range_where_nothing_touches_warns(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("height,radius\n0,1e-6\n-1e-9,1e-6\n")
    result = capbem.sweep(Scene.from_dict(scene_dict({"nominal_area": 1e-10, "summits": str(path), "laws": ["dry",
                          "rigid"]}, sweep={"separation": [10e-9, 20e-9], "points": 4})))
    assert result.warnings and "no summit touches or bridges" in result.warnings[0]


def test_humidity_sweep_equals_the_separation_curve_at_each_humidity():
    # the pull-off of a humidity sweep is, at each RH, the minimum of that RH's own force-separation curve
    # (capbem.api.rough_humidity); the reference is rough_curve run on a scene written at that RH
    surf = dict(GAUSS, laws=["rigid", "dry"])
    seps = {"separation": [-2e-9, 6e-9], "separation_points": 41}
    result = capbem.sweep(Scene.from_dict(scene_dict(surf, sweep=dict(seps, quantity="relative_humidity",
                                                                      range=[0.2, 0.8], points=3))))
    rh, h_k, pulloff, _ = result.series("rigid")
    assert list(rh) == pytest.approx([0.2, 0.5, 0.8], rel=1e-15)
    for x, f in zip(rh, pulloff):
        ref = capbem.sweep(Scene.from_dict(scene_dict(surf, sweep={"separation": [-2e-9, 6e-9], "points": 41},
                                                      rh=float(x))))
        assert f == np.min(ref.rows[0].force)
    assert np.all(np.diff(h_k) > 0)  # Kelvin: the gap grows with humidity
    assert np.all(result.series("dry")[2] == 0.0)
    assert any("rigid law's most tensile force lies at an end" in w for w in result.warnings)


@pytest.mark.parametrize("sweep,key", [({"quantity": "temperature", "range": [280, 300], "points": 2,
                                         "separation": [0, 1e-9]}, "sweep.quantity"),
                                       ({"quantity": "relative_humidity", "range": [0.2, 0.8], "points": 2},
                                        "sweep.separation"),
                                       ({"quantity": "relative_humidity", "range": [0.2, 0.8], "points": 1,
                                         "separation": [0, 1e-9]}, "sweep.points")])  # ran at 0.2 alone
def test_humidity_sweep_refuses_other_quantities_and_a_missing_range(sweep, key):
    with pytest.raises(SceneError) as exc:
        Scene.from_dict(scene_dict(GAUSS, sweep=sweep))
    assert exc.value.key == key


def test_sorted_direct_sum_equals_the_summit_by_summit_sum():
    # reference: the law evaluated on each summit separately and summed (the definition of the direct sum)
    from capbem.rough.gw import direct_sum
    from capbem.rough.laws import RigidLaw

    summit = Summit(1e-6, ESTAR, SIGMA, 1.0, 1.6e8)
    law = RigidLaw(summit)
    z = np.random.default_rng(3).normal(0.0, 1e-9, 2000)
    d = np.linspace(-2e-9, 3e-9, 7)
    rows = direct_sum({1e-6: law}, z, np.full_like(z, 1e-6), 1e12, d)
    for i, x in enumerate(d):
        ref = sum(float(law.evaluate(np.array([zi - x]))[0][0]) for zi in z)
        assert rows.force[i] == pytest.approx(ref, rel=1e-12, abs=1e-30)
        assert rows.contacting[i] == np.count_nonzero(z > x)



def test_humidity_sweep_csv_from_the_command_line(tmp_path):
    # the columns documented in docs/scene.md's [surface] section, one block of rows per law
    from capbem.apps.cli import main

    scene = tmp_path / "rh.toml"
    scene.write_text('units = "si"\n[solid]\nE = 70e9\nnu = 0.17\n[liquid]\nsurface_tension = 0.072\n'
                     'relative_humidity = 0.5\ntemperature = 298.15\nmolar_volume = 1.807e-5\n[surface]\n'
                     'nominal_area = 1e-8\nasperity_radius = 1e-6\nasperity_density = 1e12\nheights = "gaussian"\n'
                     'height_std = 1e-9\nlaws = ["rigid", "dry"]\n[sweep]\nquantity = "relative_humidity"\n'
                     'range = [0.3, 0.6]\npoints = 2\nseparation = [-2e-9, 6e-9]\nseparation_points = 9\n')
    out = tmp_path / "rh.csv"
    assert main(["sweep", str(scene), "-o", str(out)]) == 0
    lines = [x for x in out.read_text().splitlines() if not x.startswith("#")]
    assert lines[0] == ("law,relative_humidity,h_kelvin,h_kelvin_ok,pulloff,separation,at_range_end,"
                        "flooded_fraction,table_error")
    assert [x.split(",")[0] for x in lines[1:]] == ["rigid", "rigid", "dry", "dry"]


def test_the_law_obeys_the_hertz_similarity():
    # derived: for f = r**2 (paper units) with the Laplace pressure P0 fixed and the azimuthal curvature off, the
    # problem only sees h_K = 2 K cos(theta) / P0 and P0; r -> l r, gaps and C -> l**2 (.), pressures -> l (.) maps
    # solutions onto solutions (half-space displacement ~ p r), so q(C; l**3 K, l P0) = l**3 q(C / l**2; K, P0):
    # the law is a one-parameter family in P0**2 / h_K (the route to one table over the Kelvin parameter)
    from capbem.rough.table import build_table

    lam, K, P0 = 2.0, 5e-6, 4.2e-4  # about the example's summit at 50 % RH

    def table(k, p0, c_max):
        return build_table(Problem(PowerProfile(1.0), "C", 0.0, K=k, P0=p0, numerics=Numerics(tol=1e-10)), c_max)

    t1, t2 = table(K, P0, 2e-3), table(lam ** 3 * K, lam * P0, lam ** 2 * 2e-3)
    assert np.allclose(np.array(t2.breaks) / lam ** 2, t1.breaks, rtol=1e-12, atol=0)
    c = np.linspace(t1.c_lo, 2e-3, 501)
    (q1, a1, b1), (q2, a2, b2) = t1.evaluate(c), t2.evaluate(lam ** 2 * c)
    # within twice the tables' own measured error (each is <= 1e-6 of max(|q|, |q_touch|))
    assert np.max(np.abs(q2 / lam ** 3 - q1)) <= 2e-6 * t1.q_scale
    assert np.max(np.abs(a2 / lam - a1)) <= 2e-6 * np.max(a1) and np.max(np.abs(b2 / lam - b1)) <= 2e-6 * np.max(b1)


@pytest.mark.parametrize("extra, key", [
    ({"effects": {"azimuthal_curvature": True}}, "effects.azimuthal_curvature"),
    ({"effects": {"outer_deformation": False}}, "effects.outer_deformation"),
    ({"numerics": {"tol": 1e-3}}, "numerics"),
    ({"numerics": {"rings": 2}}, "numerics"),
])
def test_what_the_laws_fix_is_not_taken_from_effects_or_numerics(extra, key):
    # the asperity laws choose the outer deformation (exact or simplified), leave the azimuthal term out and
    # are tabulated to 1e-6 (docs/rough.md): until session 9 these sections were accepted and ignored
    with pytest.raises(SceneError) as info:
        Scene.from_dict({**scene_dict(GAUSS, load={"separation": 1e-9}), **extra})
    assert info.value.key == key


def test_a_law_named_twice_is_an_error_that_shows_the_list():
    # as map.record refuses a quantity twice; until session 13 ["exact", "exact"] was taken as ["exact"]
    # without a word, and the error for a wrong name did not show what was given
    with pytest.raises(SceneError, match=r"\['exact', 'exact'\].*names a law twice") as info:
        Scene.from_dict(scene_dict({**GAUSS, "laws": ["exact", "exact"]}, load={"separation": 1e-9}))
    assert info.value.key == "surface.laws"
    with pytest.raises(SceneError, match=r"\['exakt'\] must be a non-empty list"):
        Scene.from_dict(scene_dict({**GAUSS, "laws": ["exakt"]}, load={"separation": 1e-9}))


def test_a_dry_surface_with_wet_laws_is_an_error():
    # with the meniscus off only the dry law applies; until session 9 laws = ["exact", "dry"] dropped "exact"
    from capbem.api.run import solve

    d = scene_dict({**GAUSS, "laws": ["exact", "dry"]}, load={"separation": 1e-9})
    d["effects"] = {"meniscus": False}
    del d["liquid"]
    with pytest.raises(SceneError) as info:
        solve(Scene.from_dict(d))
    assert info.value.key == "surface.laws" and "exact" in str(info.value)


def test_cli_json_of_a_rough_sweep_goes_to_stdout_and_the_csv_to_the_file(tmp_path, capsys):
    # as every other command: -o gets the CSV, --json prints the JSON (until session 9 the JSON went into -o)
    import json

    from capbem.apps.cli import main

    scene = tmp_path / "s.toml"
    scene.write_text('units = "si"\n[solid]\nE = 70e9\nnu = 0.17\n[liquid]\nsurface_tension = 0.072\n'
                     'relative_humidity = 0.5\ntemperature = 298.15\nmolar_volume = 1.807e-5\n[surface]\n'
                     'nominal_area = 1e-8\nasperity_radius = 1e-6\nasperity_density = 1e12\nheights = "gaussian"\n'
                     'height_std = 1e-9\nlaws = ["dry"]\n[sweep]\nseparation = [0.0, 5e-9]\npoints = 5\n')
    out = tmp_path / "c.csv"
    assert main(["sweep", str(scene), "-o", str(out), "--json"]) == 0
    assert "law,separation,force" in out.read_text().splitlines()[0]
    d = json.loads(capsys.readouterr().out)
    assert d["kind"] == "rough" and len(d["rows"]) == 5 and d["columns"][:3] == ["law", "separation", "force"]


def test_the_echo_of_a_surface_scene_reads_back(tmp_path, monkeypatch):
    """Scene.to_dict() of a [surface] scene (what a rough run's scene is, and the echo every other scene reads
    back from) could not be read: it held the implied [punch] (a conflict with [surface]), the reader's own
    fields (surface.kind, separations, humidity) instead of the keys of [surface], and no [load] or [sweep].
    Reference: the scene itself; each echo must read back to an equal scene and the same echo, wherever it is read
    (a relative summits path is echoed resolved, as a table profile's is)."""
    (tmp_path / "s.csv").write_text("height,radius\n0,1e-6\n2e-9,5e-7\n")
    monkeypatch.chdir(tmp_path)
    humidity = {"quantity": "relative_humidity", "range": [0.2, 0.8], "points": 4, "spacing": "log",
                "separation": [-1e-9, 5e-9], "separation_points": 30}
    cases = [scene_dict(GAUSS, load={"separation": 1e-9}),
             scene_dict({**GAUSS, "heights": "exponential", "laws": ["dry", "rigid"]},
                        sweep={"separation": [-1e-9, 8e-9], "points": 7}),
             scene_dict({"nominal_area": 1e-10, "summits": "s.csv"}, sweep=humidity),
             scene_dict({"nominal_area": 1e-10, "topography": "scan.nc", "lowpass": 2e-9, "radius_bins": 3},
                        load={"separation": 0.0})]  # the scene reads no topography: the file need not exist
    for d in cases:
        scene = Scene.from_dict(d, source=tmp_path / "scene.toml")
        echo = scene.to_dict()
        monkeypatch.chdir("/")
        again = Scene.from_dict(json.loads(json.dumps(echo)))
        monkeypatch.chdir(tmp_path)
        assert again.to_dict() == echo
        assert dataclasses.replace(again, source=scene.source) == scene


def test_a_narrow_gaussian_is_resolved_when_the_kelvin_gap_spans_many_std():
    # h_K = 10 nm (90 % RH) over 1 pm heights: the bridge piece of the law spans 1e4 std. Reference: the rigid
    # law (closed form) integrated over N(0, std**2) by scipy's adaptive quad, split at the law's breaks and at
    # +-std. Before the bulk cuts the panels, scaled to the 10 nm piece, missed the density: 7 % of q0 off.
    from scipy.integrate import quad

    from capbem.model.units import kelvin_pressure
    from capbem.rough.gw import Gaussian
    from capbem.rough.laws import RigidLaw

    std = 1e-12
    law = RigidLaw(Summit(1e-6, ESTAR, SIGMA, 1.0, kelvin_pressure(0.9, 298.15, 1.807e-5)))
    d = np.array([-2 * std, 0.0, 0.3 * law.h_k, 0.9 * law.h_k])
    rows = statistical_sum(law, Gaussian(std), 1.0, 1e12, d)

    def density_weighted(z, x):
        return float(law.evaluate(np.array([z - x]))[0][0]) * math.exp(-0.5 * (z / std) ** 2) / (std * math.sqrt(2 * math.pi))

    for x, force in zip(d, rows.force):
        lo, hi = max(x - law.h_k, -12 * std), 12 * std
        points = sorted(p for p in {x, -std, 0.0, std} if lo < p < hi)
        ref = quad(density_weighted, lo, hi, args=(x,), points=points, epsabs=0, epsrel=1e-13, limit=1000)[0]
        assert abs(force - ref) <= 1e-9 * abs(law.q0)
    assert rows.quadrature_error < 1e-9
