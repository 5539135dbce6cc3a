"""Scene files: parsing, unit scaling, validation errors, examples, fuzzing."""

import copy
import json
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from capbem.errors import SceneError
from capbem.model.problem import Problem
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile, TableProfile
from capbem.scene.scene import RECORD_QUANTITIES, Scene, builtin_scene, load_scene
from capbem.model.units import R_GAS, Scaling, kelvin_pressure

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

E, NU, SIGMA = 70e9, 0.17, 0.072


def _override(d, sections):
    """Replace sections of d; a None value removes the section."""
    for name, value in sections.items():
        if value is None:
            d.pop(name, None)
        else:
            d[name] = value
    return d


def si_scene(**sections):
    """A valid SI scene dict (n = 1 via radius, volume control, zero load), with overrides."""
    d = {
        "units": "si",
        "punch": {"profile": "power", "n": 1, "radius": 10e-6},
        "solid": {"E": E, "nu": NU},
        "liquid": {"surface_tension": SIGMA, "volume": 6e-22},
        "load": {"force": 0.0},
    }
    return _override(d, sections)


def paper_scene(**sections):
    d = {
        "units": "paper",
        "punch": {"profile": "power", "n": 1},
        "liquid": {"K": 1e-4, "V": 1e-4},
        "load": {"Q": 0.0},
    }
    return _override(d, sections)


def scene_error(d, key, source=None):
    """Parse d, expecting a SceneError on ``key`` whose message names it."""
    with pytest.raises(SceneError) as info:
        Scene.from_dict(d, source=source)
    assert info.value.key == key, str(info.value)
    assert key in str(info.value)
    return str(info.value)


# ---------------------------------------------------------------- profiles


@pytest.mark.parametrize("given, words", [({"units": "paper"}, "Scene.from_dict"), (None, "NoneType"),
                                          (17, "int"), (b"scene.toml", "bytes")])
def test_a_scene_that_is_no_path_is_a_type_error_saying_what_is(given, words):
    """capbem.solve(d) with the dict of a scene (and load_scene, sweep, a None) raised pathlib's "expected
    str, bytes or os.PathLike object, not dict", which names neither the argument nor what would do."""
    import capbem

    for call in (capbem.load_scene, capbem.solve, capbem.sweep):
        with pytest.raises(TypeError) as info:
            call(given)
        assert "a scene is a Scene or the path of a TOML file" in str(info.value) and words in str(info.value)


def test_power_radius_gives_A_of_the_sphere():
    s = Scene.from_dict(si_scene())
    assert s.profile_si == PowerProfile(1.0, 1.0 / (2 * 10e-6))
    assert s.scaling.length == pytest.approx(20e-6, rel=1e-15)
    assert s.profile.A == pytest.approx(1.0, rel=1e-14)


@pytest.mark.parametrize("radius", [1e308, 1e-320])
def test_a_radius_whose_A_leaves_the_floating_point_range_names_punch_radius(radius):
    """punch.radius = 1e308 (2R overflows, A = 0) or 1e-320 (A = 1/(2R) overflows) passed the positivity
    check and ended in a ValueError traceback from PowerProfile (exit 1 from the command line)."""
    message = scene_error(si_scene(punch={"profile": "power", "n": 1, "radius": radius}), "punch.radius")
    assert "floating-point range" in message and repr(radius) in message


def test_power_with_A_real_n():
    s = Scene.from_dict(si_scene(punch={"profile": "power", "n": 1.5, "A": 1e12}))
    assert s.profile_si == PowerProfile(1.5, 1e12)
    assert s.scaling.length == pytest.approx(1e12 ** (-1 / 2.0), rel=1e-14)


def test_sphere_and_polynomial():
    s = Scene.from_dict(si_scene(punch={"profile": "sphere", "radius": 5e-6}))
    assert isinstance(s.profile, SphereProfile) and s.profile.radius == pytest.approx(0.5)
    s = Scene.from_dict(si_scene(punch={"profile": "polynomial", "terms": [[5e4, 2], [5e16, 4]]}))
    assert isinstance(s.profile, PolynomialProfile)
    L = s.scaling.length
    assert float(s.profile_si(L)) == pytest.approx(L, rel=1e-9)
    assert s.to_dict()["punch"]["terms"] == [[5e4, 2.0], [5e16, 4.0]]


def test_table_relative_to_scene_file(tmp_path):
    rows = "\n".join(f"{i * 1e-7},{(i * 1e-7) ** 2 / 2e-5}" for i in range(20))
    (tmp_path / "p.csv").write_text("r,f\n" + rows + "\n")
    d = si_scene(punch={"profile": "table", "file": "p.csv"})
    s = Scene.from_dict(d, source=tmp_path / "scene.toml")
    assert isinstance(s.profile, TableProfile)
    assert s.scaling.length == pytest.approx(19e-7)
    assert s.to_dict()["punch"]["file"] == str((tmp_path / "p.csv").resolve())
    Scene.from_dict(s.to_dict())  # the echo holds the resolved path


def test_a_table_with_a_byte_order_mark_is_read(tmp_path):
    """A profile CSV saved as "UTF-8 with BOM" (Excel's CSV UTF-8) was refused: "must start with the header
    row 'r,f'", which it did (the summits file of a [surface] was mended so already). Reference: the same
    rows without the BOM."""
    rows = "r,f\n" + "\n".join(f"{i * 1e-7},{(i * 1e-7) ** 2 / 2e-5}" for i in range(20)) + "\n"
    (tmp_path / "plain.csv").write_text(rows)
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbf" + rows.encode())
    src = tmp_path / "scene.toml"
    plain, bom = (Scene.from_dict(si_scene(punch={"profile": "table", "file": f}), source=src).input_profile
                  for f in ("plain.csv", "bom.csv"))
    assert (bom.r, bom.f) == (plain.r, plain.f)


def test_table_errors(tmp_path):
    src = tmp_path / "scene.toml"
    d = si_scene(punch={"profile": "table", "file": "missing.csv"})
    assert "cannot read" in scene_error(d, "punch.file", src)
    (tmp_path / "bad.csv").write_text("r,f\n0,0\n1e-7,1e-9\n2e-7,5e-10\n3e-7,2e-9\n4e-7,3e-9\n")
    d["punch"]["file"] = "bad.csv"
    assert "monotone" in scene_error(d, "punch.file", src)
    (tmp_path / "nohead.csv").write_text("0,0\n1,1\n")
    d["punch"]["file"] = "nohead.csv"
    assert "header" in scene_error(d, "punch.file", src)
    (tmp_path / "text.csv").write_text("r,f\n0,0\n1e-7,x\n")
    d["punch"]["file"] = "text.csv"
    assert "line 3" in scene_error(d, "punch.file", src)


def test_a_table_out_of_order_names_the_files_line(tmp_path):
    """The order errors named the table's row ("row 7"), while every other error of the reader names the
    file's line; with a header and a comment above, row 7 is line 9 (the hunt of session 13). Reference: the
    file as written."""
    src = tmp_path / "scene.toml"
    r = [i * 1e-7 for i in range(10)]
    lines = ["r,f", "# measured"] + [f"{x},{x * x / 2e-5}" for x in r]
    lines[8] = f"{r[5]},{r[6] ** 2 / 2e-5}"  # line 9 repeats the radius of line 8 (r not increasing)
    (tmp_path / "order.csv").write_text("\n".join(lines) + "\n")
    d = si_scene(punch={"profile": "table", "file": "order.csv"})
    text = scene_error(d, "punch.file", src)
    assert "line 9 of" in text and "r must increase strictly (r=5e-07)" in text and "row" not in text
    lines = ["r,f", "# measured"] + [f"{x},{x * x / 2e-5}" for x in r]
    lines[6] = f"{r[4]},0"  # line 7: f falls
    (tmp_path / "falls.csv").write_text("\n".join(lines) + "\n")
    d["punch"]["file"] = "falls.csv"
    text = scene_error(d, "punch.file", src)
    assert "line 7 of" in text and "f must be monotone non-decreasing (f=0.0); for measured" in text


# ------------------------------------------------------- liquid controls


def test_volume_control():
    p = Scene.from_dict(si_scene()).problem()
    assert p.V is not None and p.P0 is None and p.control == "Q" and p.value == 0.0


def test_laplace_pressure_control():
    d = si_scene(liquid={"surface_tension": SIGMA, "laplace_pressure": 3e7})
    s = Scene.from_dict(d)
    assert s.problem().P0 == pytest.approx(3e7 / (math.pi * E / (1 - NU**2)), rel=1e-14)
    assert s.problem().V is None


def test_kelvin_control():
    liquid = {"surface_tension": SIGMA, "relative_humidity": 0.4, "temperature": 298.15, "molar_volume": 1.807e-5}
    s = Scene.from_dict(si_scene(liquid=liquid))
    p0 = 8.314462618 * 298.15 / 1.807e-5 * math.log(1 / 0.4)
    assert R_GAS == 8.314462618
    assert kelvin_pressure(0.4, 298.15, 1.807e-5) == pytest.approx(p0, rel=1e-15)
    assert s.liquid.laplace_pressure == pytest.approx(p0, rel=1e-15)
    assert s.problem().P0 == pytest.approx(p0 / s.scaling.pressure, rel=1e-15)
    d = si_scene(liquid={"surface_tension": SIGMA, "relative_humidity": 0.4, "temperature": 298.15})
    scene_error(d, "liquid.molar_volume")


def test_paper_units_controls():
    p = Scene.from_dict(paper_scene()).problem()
    assert (p.K, p.V, p.P0, p.value) == (1e-4, 1e-4, None, 0.0)
    p = Scene.from_dict(paper_scene(liquid={"K": 1e-4, "P0": 0.5}, load={"alpha": 0.1})).problem()
    assert (p.P0, p.control, p.value) == (0.5, "alpha", 0.1)


def test_contact_angle_and_gamma():
    d = si_scene(liquid={"surface_tension": SIGMA, "volume": 6e-22, "contact_angle": 60}, load={"gamma": 0.3})
    p = Scene.from_dict(d).problem()
    assert p.cos_theta == pytest.approx(0.5) and (p.control, p.value) == ("gamma", 0.3)


# ---------------------------------------------------------------- effects


def test_effects_switch_through():
    s = Scene.from_dict(si_scene(effects={"outer_deformation": False, "azimuthal_curvature": True}))
    e = s.problem().effects
    assert (e.meniscus, e.outer_deformation, e.azimuthal_curvature) == (True, False, True)
    dry = Scene.from_dict(si_scene(liquid=None, effects={"meniscus": False}, load={"force": 1e-6}))
    p = dry.problem()
    assert not p.effects.meniscus and p.V is None and p.P0 is None
    assert Scene.from_dict(si_scene()).to_dict()["effects"] == {
        "meniscus": True, "outer_deformation": True, "azimuthal_curvature": False}


def test_dry_scene_rejects_gamma_and_wet_scene_needs_liquid():
    scene_error(si_scene(liquid=None, effects={"meniscus": False}, load={"gamma": 0.5}), "load.gamma")
    scene_error(si_scene(liquid=None), "liquid")


def test_numerics():
    s = Scene.from_dict(paper_scene(numerics={"method": "analytic", "tol": 1e-6, "rings": 8, "degree": 12}))
    assert s.method == "analytic" and s.problem().numerics.rings == 8 and s.numerics.tol == 1e-6
    assert "analytic" in scene_error(paper_scene(punch={"profile": "power", "n": 1.5},
                                                 numerics={"method": "analytic"}), "numerics.method")
    scene_error(si_scene(punch={"profile": "sphere", "radius": 1e-5}, numerics={"method": "analytic"}),
                "numerics.method")
    # what the series does not cover runs the BEM alone; asking for the series there is an error, not a BEM
    # run labelled "analytic" (until session 9 an approach [load] under the series was solved as a load)
    series = {"method": "analytic"}
    assert "approach [load]" in scene_error(paper_scene(numerics=series, load={"C": 0.0}), "numerics.method")
    assert "approach sweep" in scene_error(paper_scene(numerics=series, load=None,
                                                       sweep={"C": [-0.02, 0.001], "points": 20}), "numerics.method")
    Scene.from_dict(paper_scene(numerics=series, load=None, sweep={"alpha": [0.01, 0.15], "points": 4}))
    # a quantity sweep under the series is checked where it leaves the paper's case: a contact angle, an n
    # that steps through 1.5 (until session 9 these failed row by row, after the solves)
    for quantity, values in (("contact_angle", [0, 30]), ("n", [1, 2])):
        sweep = {"quantity": quantity, "range": values, "points": 3}
        scene_error(paper_scene(numerics=series, load=None, sweep=sweep), "numerics.method")
    Scene.from_dict(paper_scene(numerics=series, load=None, sweep={"quantity": "n", "range": [1, 3], "points": 3}))
    Scene.from_dict(paper_scene(numerics=series, load=None, sweep={"Q": [-1e-4, 1e-4], "points": 4}))
    scene_error(paper_scene(numerics={"degree": 41}), "numerics.degree")
    scene_error(paper_scene(numerics={"tol": 1.0}), "numerics.tol")


# -------------------------------------------------------- scaling


def test_power_law_matches_section_2_by_hand():
    n, A, nu, sigma, v, q, a = 2.0, 1e18, 0.3, 0.05, 3e-21, -2e-6, 120e-9
    d = {"punch": {"profile": "power", "n": n, "A": A}, "solid": {"E": E, "nu": nu},
         "liquid": {"surface_tension": sigma, "volume": v}, "load": {"force": q}}
    p_star = math.pi * E / (1 - nu**2)
    s = Scene.from_dict(d)
    p = s.problem()
    e = 1 / (2 * n - 1)
    assert s.scaling.pressure == pytest.approx(p_star, rel=1e-15)
    assert p.value == pytest.approx(A ** (2 * e) * q / p_star, rel=1e-13)  # Q
    assert p.K == pytest.approx(A**e * sigma / p_star, rel=1e-13)  # K (paper prints sigma/p*; the A factor is L)
    assert p.V == pytest.approx(A ** (3 * e) * v, rel=1e-13)
    assert p.profile.A == pytest.approx(1.0, rel=1e-13)
    d["load"] = {"contact_radius": a}
    assert Scene.from_dict(d).problem().value == pytest.approx(A**e * a, rel=1e-13)  # alpha
    d["liquid"] = {"surface_tension": sigma, "laplace_pressure": 2e7}
    assert Scene.from_dict(d).problem().P0 == pytest.approx(2e7 / p_star, rel=1e-15)


def test_scaling_round_trip_and_identity():
    sc = Scaling(2e-5, 2.26e11)
    pairs = [("length", 3.7e-7), ("pressure", 4e7), ("force", -9e-6), ("volume", 6e-22), ("surface_tension", 0.072)]
    for name, x in pairs:
        y = getattr(sc, f"{name}_from_paper")(getattr(sc, f"{name}_to_paper")(x))
        assert abs(y - x) <= 2 * math.ulp(x), name
    assert sc.force == pytest.approx(2.26e11 * 4e-10) and sc.surface_tension == pytest.approx(2.26e11 * 2e-5)
    one = Scaling.paper()
    for name, x in pairs:
        assert getattr(one, f"{name}_to_paper")(x) == x
    with pytest.raises(ValueError):
        Scaling(0.0, 1.0)


def test_echo_is_json_and_round_trips():
    for d in (si_scene(), paper_scene(), si_scene(load=None, sweep={"force": [-5e-6, 5e-6], "points": 5})):
        s = Scene.from_dict(d)
        echo = s.to_dict()
        json.dumps(echo)
        again = Scene.from_dict(echo)
        assert again.to_dict() == echo
        assert again == s


def test_sweep():
    s = Scene.from_dict(si_scene(load=None, sweep={"contact_radius": [20e-9, 300e-9], "points": 4}))
    assert s.sweep.control == "alpha" and s.sweep.points == 4
    assert s.sweep.lo == pytest.approx(20e-9 / 20e-6) and len(s.sweep.values()) == 4
    p = s.problem(control="alpha", value=0.005)
    assert isinstance(p, Problem) and p.value == 0.005
    scene_error(si_scene(load=None, sweep={"contact_radius": [3e-7, 2e-8], "points": 4}), "sweep.contact_radius")
    scene_error(si_scene(load=None, sweep={"force": [0, 1e-6], "points": 1}), "sweep.points")
    scene_error(si_scene(sweep={"force": [0, 1e-6], "points": 3}), "sweep")
    with pytest.raises(SceneError):
        s.problem()


def test_builtin_demo_and_examples():
    demo = builtin_scene()
    p = demo.problem()
    assert demo.units == "paper" and (p.K, p.V, p.profile) == (1e-4, 1e-4, PowerProfile(1.0, 1.0))
    with pytest.raises(SceneError):
        builtin_scene("nope")
    files = sorted(EXAMPLES.glob("*.toml"))
    assert len(files) >= 9
    kinds, controls = set(), set()
    for f in files:
        s = load_scene(f)
        kinds.add(type(s.profile).__name__)
        if s.liquid:
            controls.add(s.liquid.control)
        s.problem() if s.sweep is None else s.problem(s.sweep.control, s.sweep.lo)
    assert kinds == {"PowerProfile", "SphereProfile", "PolynomialProfile", "TableProfile"}
    assert controls == {"volume", "relative_humidity", "laplace_pressure"}


def test_load_scene_file_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("units = \n")
    with pytest.raises(SceneError, match="TOML"):
        load_scene(bad)
    with pytest.raises(SceneError, match="cannot read"):
        load_scene(tmp_path / "none.toml")


# ------------------------------------------------- issue 5's error classes


@pytest.mark.parametrize(
    "mutate, key, words",
    [
        # unknown keys and sections, with the valid ones listed
        (lambda d: d["punch"].update(rdius=1e-5), "punch.rdius", "valid keys"),
        (lambda d: d.update(lod={"force": 0}), "lod", "valid keys"),
        (lambda d: d["effects"].update(gravity=True) if "effects" in d else d.update(effects={"gravity": True}),
         "effects.gravity", "meniscus"),
        # conflicting keys
        (lambda d: d["load"].update(contact_radius=1e-7), "load.contact_radius", "conflict"),
        (lambda d: d["solid"].update(reduced_modulus=7e10), "solid.reduced_modulus", "conflict"),
        (lambda d: d["liquid"].update(laplace_pressure=1e7), "liquid.laplace_pressure", "conflict"),
        (lambda d: d["liquid"].update(K=1e-4), "liquid.K", "units"),
        (lambda d: d["load"].update(Q=0.0), "load.Q", "force"),
        (lambda d: d["punch"].update(A=1e4), "punch.radius", "conflict"),
        (lambda d: d["solid"].update(nu=None) or d["solid"].pop("E") and d["solid"].update(reduced_modulus=7e10),
         "solid.nu", "conflict"),
        # missing keys
        (lambda d: d["liquid"].pop("surface_tension"), "liquid.surface_tension", "required"),
        (lambda d: d["liquid"].pop("volume"), "liquid", "meniscus control"),
        (lambda d: d["solid"].pop("nu"), "solid.nu", "required"),
        (lambda d: d.pop("solid"), "solid", "required"),
        (lambda d: d.pop("load"), "load", "[sweep]"),
        (lambda d: d["punch"].pop("profile"), "punch.profile", "required"),
        # wrong types: bool and strings are not numbers, numbers not booleans
        (lambda d: d["solid"].update(E=True), "solid.E", "boolean"),
        (lambda d: d["liquid"].update(volume="6e-22"), "liquid.volume", "string"),
        (lambda d: d.update(effects={"meniscus": 1}), "effects.meniscus", "true or false"),
        (lambda d: d.update(punch=3), "punch", "table"),
        (lambda d: d.update(units="SI"), "units", '"paper"'),
        (lambda d: d["punch"].update(profile="cone"), "punch.profile", '"sphere"'),
        # NaN and inf
        (lambda d: d["load"].update(force=float("nan")), "load.force", "finite"),
        (lambda d: d["liquid"].update(volume=float("inf")), "liquid.volume", "finite"),
        # non-positive moduli, volumes, surface tensions; nu outside (-1, 0.5]; n <= 0.5
        (lambda d: d["solid"].update(E=0.0), "solid.E", "positive"),
        (lambda d: d["liquid"].update(volume=-1e-22), "liquid.volume", "positive"),
        (lambda d: d["liquid"].update(surface_tension=0), "liquid.surface_tension", "positive"),
        (lambda d: d["solid"].update(nu=0.51), "solid.nu", "(-1, 0.5]"),
        (lambda d: d["solid"].update(nu=-1.0), "solid.nu", "(-1, 0.5]"),
        (lambda d: d["punch"].update(n=0.5, A=1.0) or d["punch"].pop("radius"), "punch.n", "> 0.5"),
        (lambda d: d["punch"].update(n=2), "punch.radius", "n = 1"),
        (lambda d: d["liquid"].update(contact_angle=90), "liquid.contact_angle", "[0, 90)"),
        (lambda d: d["load"].update(force=None) or d["load"].pop("force") or d["load"].update(gamma=1.0),
         "load.gamma", "(0, 1)"),
        (lambda d: d["load"].pop("force") or d["load"].update(contact_radius=-1e-9), "load.contact_radius",
         "positive"),
    ],
)
def test_si_error_classes(mutate, key, words):
    d = si_scene()
    mutate(d)
    assert words in scene_error(d, key)


@pytest.mark.parametrize(
    "mutate, key, words",
    [
        (lambda d: d["punch"].update(A=2.0), "punch.A", "paper units A = 1"),
        (lambda d: d.update(solid={"E": 1e9, "nu": 0.3}), "solid", "SI only"),
        (lambda d: d["liquid"].update(surface_tension=0.07), "liquid.surface_tension", "units"),
        (lambda d: d["liquid"].pop("V") and d["liquid"].update(relative_humidity=0.5), "liquid.relative_humidity",
         "SI only"),
        (lambda d: d["load"].update(force=0.0), "load.force", "units"),
        (lambda d: d["load"].pop("Q") is None or d["load"].update(alpha=0.0), "load.alpha", "positive"),
    ],
)
def test_paper_error_classes(mutate, key, words):
    d = paper_scene()
    mutate(d)
    assert words in scene_error(d, key)


def test_polynomial_and_kelvin_value_errors():
    scene_error(si_scene(punch={"profile": "polynomial", "terms": [[1.0, 1.0]]}), "punch.terms")
    scene_error(si_scene(punch={"profile": "polynomial", "terms": [[-1.0, 2]]}), "punch.terms")
    scene_error(si_scene(punch={"profile": "polynomial", "terms": []}), "punch.terms")
    scene_error(si_scene(punch={"profile": "sphere", "radius": 1e-5, "n": 1}), "punch.n")
    liquid = {"surface_tension": SIGMA, "relative_humidity": 1.0, "temperature": 300, "molar_volume": 1.8e-5}
    scene_error(si_scene(liquid=liquid), "liquid.relative_humidity")
    scene_error(si_scene(liquid={"surface_tension": SIGMA, "volume": 1e-22, "temperature": 300}),
                "liquid.temperature")


# ------------------------------------------------------------------ map


def map_scene(x, y, record=("fa_rel_diff", "p0_rel_diff"), **sections):
    d = paper_scene(**sections)
    d["map"] = {"x": x, "y": y, "record": list(record)}
    return d


QAX = {"quantity": "Q", "range": [-1e-3, 1e-3], "count": 5}
KAX = {"quantity": "K", "range": [1e-5, 1e-3], "count": 3, "spacing": "log"}


def test_map_parses_and_builds_points():
    s = Scene.from_dict(map_scene(QAX, KAX))
    assert s.map.x.values() == pytest.approx((-1e-3, -5e-4, 0.0, 5e-4, 1e-3))
    assert s.map.y.values() == pytest.approx((1e-5, 1e-4, 1e-3))
    assert s.map.record == ("fa_rel_diff", "p0_rel_diff")
    p = s.map_problem(5e-4, 1e-4)
    assert (p.control, p.value, p.K, p.V) == ("Q", 5e-4, 1e-4, 1e-4)
    nax = {"quantity": "n", "range": [1, 3], "count": 3}
    s = Scene.from_dict(map_scene(nax, {"quantity": "V", "range": [1e-5, 1e-3], "count": 2}, record=["pulloff"],
                                  load=None))
    assert s.map_problem(2.0, 1e-3, control="alpha", value=0.1).profile == PowerProfile(2.0, 1.0)
    with pytest.raises(SceneError):
        s.map_problem(2.0, 1e-3)
    si = si_scene(punch={"profile": "power", "n": 1, "A": 5e4})
    si["map"] = {"x": nax, "y": {"quantity": "volume", "range": [1e-22, 1e-21], "count": 2}, "record": ["fa"]}
    s = Scene.from_dict(si)
    p = s.map_problem(2.0, 1e-21)
    L = 5e4 ** (-1 / 3)
    assert p.V == pytest.approx(1e-21 / L**3, rel=1e-12) and p.profile.A == pytest.approx(1.0, rel=1e-12)
    assert set(RECORD_QUANTITIES) >= {"fa_rel_diff", "p0_rel_diff", "alpha_rel_diff", "pulloff",
                                      "fa_over_rigid", "iterations"}


@pytest.mark.parametrize(
    "x, y, record, key, words",
    [
        ({"quantity": "E", "range": [1, 2], "count": 2}, KAX, ["fa"], "map.x.quantity", '"alpha"'),
        ({**QAX, "count": 0}, KAX, ["fa"], "map.x.count", "in 1.."),
        (QAX, {**KAX, "range": [-1e-5, 1e-3]}, ["fa"], "map.y.range", "crosses 0"),
        (QAX, {**KAX, "range": [0.0, 1e-3]}, ["fa"], "map.y.range", "crosses 0"),
        ({**QAX, "spacing": "log"}, KAX, ["fa"], "map.x.range", "crosses 0"),
        (QAX, {**KAX, "spacing": "geometric"}, ["fa"], "map.y.spacing", '"log"'),
        (QAX, {**KAX, "quantity": "alpha"}, ["fa"], "map.y", "conflict"),
        (QAX, QAX, ["fa"], "map.y", "conflict"),
        (QAX, {**KAX, "quantity": "volume"}, ["fa"], "map.y.quantity", "units"),
        (QAX, KAX, ["fa", "speed"], "map.record", "fa_rel_diff"),
        (QAX, KAX, [], "map.record", "non-empty"),
        (QAX, KAX, ["fa", "fa"], "map.record", "twice"),
        (QAX, {"quantity": "n", "range": [0.5, 2], "count": 3}, ["fa"], "map.y.range", "> 0.5"),
    ],
)
def test_map_errors(x, y, record, key, words):
    assert words in scene_error(map_scene(x, y, record), key)


@pytest.mark.parametrize("d, key", [
    (map_scene({**QAX, "range": [-1e308, 1e308]}, KAX), "map.x.range"),
    (paper_scene(load=None, sweep={"Q": [-1e308, 1e308], "points": 3}), "sweep.Q"),
    (paper_scene(sweep={"quantity": "Q", "range": [-1e308, 1e308], "points": 3}, load=None), "sweep.range"),
])
def test_a_range_whose_width_overflows_is_a_scene_error(d, key):
    """map.x.range = [-1e308, 1e308] (each end finite) was accepted and np.linspace made its points nan, inf,
    inf, ...: the map ran at Q = nan and wrote rows of nan and inf coordinates with exit 0."""
    assert "hi - lo overflows" in scene_error(d, key)


def test_map_cross_checks():
    nax = {"quantity": "n", "range": [1, 2], "count": 3}
    # a map is the BEM's alone (its records are BEM solves): under the series it is an error, not a silent BEM run
    assert "[map]" in scene_error(map_scene(nax, KAX, numerics={"method": "analytic"}), "numerics.method")
    scene_error(map_scene(KAX, {**QAX, "quantity": "alpha", "range": [0.1, 0.2]}, liquid=None,
                          effects={"meniscus": False}), "map.x.quantity")
    scene_error(map_scene(KAX, {"quantity": "V", "range": [1e-5, 1e-3], "count": 2}, load=None), "load")
    si = si_scene()
    si["map"] = {"x": nax, "y": {"quantity": "force", "range": [0, 1e-6], "count": 2}, "record": ["fa"]}
    scene_error(si, "map.x.quantity")  # n = 1 was given through radius


# ------------------------------------------------------------------ fuzz

_VALID = [si_scene(), paper_scene(), map_scene(QAX, KAX),
          si_scene(load=None, sweep={"force": [-1e-6, 1e-6], "points": 3}),
          si_scene(liquid={"surface_tension": SIGMA, "relative_humidity": 0.5, "temperature": 300.0,
                           "molar_volume": 1.8e-5}, effects={"azimuthal_curvature": True}),
          si_scene(punch={"profile": "table", "file": "table_profile.csv"}),
          si_scene(punch={"profile": "polynomial", "terms": [[5e4, 2], [5e16, 4]]}, solid={"reduced_modulus": 7e10})]

_NAMES = ["units", "punch", "solid", "liquid", "load", "sweep", "effects", "numerics", "map", "profile", "n", "A",
          "radius", "terms", "file", "E", "nu", "reduced_modulus", "surface_tension", "K", "contact_angle", "volume",
          "V", "relative_humidity", "temperature", "molar_volume", "laplace_pressure", "P0", "force", "Q",
          "contact_radius", "alpha", "gamma", "points", "meniscus", "outer_deformation", "azimuthal_curvature",
          "method", "tol", "rings", "degree", "x", "y", "record", "quantity", "range", "count", "spacing", "bogus"]
_scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10, 10), st.integers(-(10**400), 10**400),
    st.floats(allow_nan=True, allow_infinity=True), st.floats(-2.0, 2.0), st.floats(1e-25, 1e12),
    st.sampled_from(["si", "paper", "power", "sphere", "polynomial", "table", "bem", "analytic", "log", "linear",
                     "Q", "K", "V", "n", "alpha", "volume", "force", "fa", "pulloff", "", "x\x00y", "nope.csv"]),
)
_values = st.one_of(_scalars, st.lists(_scalars, max_size=3), st.lists(st.lists(_scalars, max_size=3), max_size=2),
                    st.dictionaries(st.sampled_from(_NAMES), _scalars, max_size=3))


def _mutate(d, data):
    """Apply a few random edits (delete, set, add) at random depths of the scene dict."""
    for _ in range(data.draw(st.integers(1, 3))):
        node = d
        while isinstance(node, dict) and node and data.draw(st.booleans()):
            child = node[data.draw(st.sampled_from(sorted(node, key=str)))]
            if not isinstance(child, dict):
                break
            node = child
        if not isinstance(node, dict):
            continue
        op = data.draw(st.sampled_from(["set", "set", "delete", "add"]))
        if op == "delete" and node:
            del node[data.draw(st.sampled_from(sorted(node, key=str)))]
        elif op == "set" and node:
            node[data.draw(st.sampled_from(sorted(node, key=str)))] = data.draw(_values)
        else:
            node[data.draw(st.sampled_from(_NAMES))] = data.draw(_values)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_fuzz_mutations_parse_or_raise_scene_error(data):
    d = copy.deepcopy(data.draw(st.sampled_from(_VALID)))
    _mutate(d, data)
    try:
        s = Scene.from_dict(d, source=EXAMPLES / "fuzz.toml")
    except SceneError as exc:
        assert str(exc)
        return
    json.dumps(s.to_dict(), allow_nan=False)
    if s.load is not None:
        assert isinstance(s.problem(), Problem)
    if s.sweep is not None:
        assert isinstance(s.problem(s.sweep.control, s.sweep.hi), Problem)
    if s.map is not None and s.load is not None:
        assert isinstance(s.map_problem(s.map.x.values()[-1], s.map.y.values()[0]), Problem)
