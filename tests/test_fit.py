"""capbem fit (issue 17): the least-squares core, the data reader's errors, identifiability.

The noise coverage uses the closed-form DMT comparison model through the same fit_model code
(100 BEM fits would take minutes); the BEM curve model has its own smoothness (Jacobian) and
noise-free recovery tests.
"""

import math

import numpy as np
import pytest

import capbem
from capbem.apps.cli import main
from capbem.apps.fit import STEP, fit_model, fit_scene, parameters_for
from capbem.apps.fitdata import FitData, read_csv
from capbem.apps.fitcompare import comparison_model
from capbem.apps.fitmodels import curve_model

SCENE = """units = "si"
[punch]
profile = "power"
n = 1
radius = 10e-6
[solid]
reduced_modulus = 60e6
[liquid]
surface_tension = 0.072
volume = 1e-18
[sweep]
approach = [-0.9e-6, 20e-9]
points = 20
formation = "bridge"
"""


@pytest.fixture()
def scene(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(SCENE)
    return capbem.load_scene(p)


def _data(x, y):
    return FitData("curve", np.asarray(x, float), np.asarray(y, float), ("approach",) * len(x), "synthetic")


X = np.linspace(-40e-9, 60e-9, 40)
TRUTH = {"reduced_modulus": 50e6, "surface_tension": 0.06, "offset": 3e-9, "baseline": 2e-9}


def _dmt(scene):
    return comparison_model(scene, _data(X, np.zeros_like(X)), "dmt")


def test_closed_form_noise_free_recovery(scene):
    model = _dmt(scene)
    data = _data(X, model(TRUTH))
    names = list(TRUTH)
    res = fit_model(model, data, parameters_for(scene, data, names))
    for n in names:
        assert res["parameters"][n]["value"] == pytest.approx(TRUTH[n], rel=1e-6, abs=1e-15)


@pytest.mark.slow
def test_closed_form_coverage(scene):
    """1-sigma coverage over 100 noisy realisations: expected 68 %, accepted 60-76 %."""
    rng = np.random.default_rng(17)
    model = _dmt(scene)
    y0 = model(TRUTH)
    names = ["reduced_modulus", "surface_tension", "offset"]
    hits = {n: 0 for n in names}
    for _ in range(100):
        data = _data(X, y0 - TRUTH["baseline"] + rng.normal(0, 0.01 * np.ptp(y0), X.size))
        res = fit_model(model, data, parameters_for(scene, data, names), fixed={"baseline": 0.0})
        for n in names:
            p = res["parameters"][n]
            hits[n] += abs(p["value"] - TRUTH[n]) <= p["stderr"]
    for n in names:
        assert 60 <= hits[n] <= 76, (n, hits)


XB = np.linspace(-0.8e-6, 15e-9, 20)  # the bridge, its touch-down and the contact of the SCENE
TRUTH_BEM = {"reduced_modulus": 50e6, "volume": 1.1e-18, "offset": 2e-9, "baseline": 1e-8}


def _columns(model, at, names, step=STEP):
    """Forward-difference Jacobian columns in x = ln(value) (as fit_model's), one per name."""
    f0 = model(at)
    return [(model({**at, n: at[n] * np.exp(step)}) - f0) / step for n in names]


def test_bem_jacobian_is_stable_under_the_tolerance(scene):
    """The tolerance rule: columns at tol 1e-8 and 1e-10 agree to 1e-3 of their size (the BEM model is
    smooth in the parameters: each data point is its own equilibrium, no moving nodes), and a 10x
    larger step changes them by its truncation error only (< 2 %), not by noise."""
    data = _data(XB, np.zeros_like(XB))
    names = ["reduced_modulus", "volume"]
    at = {"reduced_modulus": 60e6, "volume": 1e-18}
    loose, tight = (_columns(curve_model(scene, data, tol), at, names) for tol in (1e-8, 1e-10))
    big = _columns(curve_model(scene, data, 1e-10), at, names, step=10 * STEP)
    for a, b, c in zip(loose, tight, big):
        size = np.max(np.abs(b))
        assert size > 0
        assert np.max(np.abs(a - b)) <= 1e-3 * size
        assert np.max(np.abs(c - b)) <= 2e-2 * size


@pytest.mark.slow
def test_bem_noise_free_recovery(scene):
    """Noise-free data from capbem's own BEM curve: the fit returns its parameters to 1e-6."""
    data = _data(XB, curve_model(scene, _data(XB, np.zeros_like(XB)), 1e-7)(TRUTH_BEM))
    res = fit_scene(scene, data, ["reduced_modulus", "volume"], comparisons=False)
    for n, v in TRUTH_BEM.items():
        assert res["parameters"][n]["value"] == pytest.approx(v, rel=1e-6), n
        assert res["parameters"][n]["identifiable"]


def test_unidentifiable_is_reported(scene):
    """The rigid law has no modulus: E's Jacobian column is zero, so no stderr is reported."""
    model = comparison_model(scene, _data(X, np.zeros_like(X)), "rigid")
    data = _data(X, model({"volume": 1.1e-18}))
    res = fit_model(model, data, parameters_for(scene, data, ["reduced_modulus", "volume"]))
    E = res["parameters"]["reduced_modulus"]
    assert E["identifiable"] is False and E["stderr"] is None
    assert res["parameters"]["volume"]["identifiable"]


@pytest.mark.parametrize("text, where", [
    ("approach,force\n0,1\n2,nan\n3,1\n", "line 3"),
    ("approach,force\n0,1\n2,1\n1,1\n", "line 4"),
    ("approach,force\n0,1\nx,1\n3,1\n", "line 3"),
    ("foo,bar\n0,1\n", "line 1"),
])
def test_bad_data_exits_2_naming_the_line(tmp_path, capsys, scene, text, where):
    d = tmp_path / "d.csv"
    d.write_text(text)
    s = tmp_path / "s.toml"
    s.write_text(SCENE)
    assert main(["fit", str(s), str(d), "--fit", "volume"]) == 2
    assert where in capsys.readouterr().err


def test_unknown_name_exits_2_naming_the_key(tmp_path, capsys):
    d = tmp_path / "d.csv"
    d.write_text("approach,force\n0,1\n1,1\n2,1\n")
    s = tmp_path / "s.toml"
    s.write_text(SCENE)
    assert main(["fit", str(s), str(d), "--fit", "stiffness"]) == 2
    err = capsys.readouterr().err
    assert "--fit" in err and "stiffness" in err


def test_unreadable_afm_file_exits_2(tmp_path, capsys):
    pytest.importorskip("afmformats")
    d = tmp_path / "curve.jpk-force"
    d.write_bytes(b"not a jpk file")
    s = tmp_path / "s.toml"
    s.write_text(SCENE)
    assert main(["fit", str(s), str(d), "--fit", "volume"]) == 2
    assert "afmformats cannot read" in capsys.readouterr().err


@pytest.mark.parametrize("name, why", [("curve.jpk-force", "does not exist"), ("gone.csv", "does not exist"),
                                       ("folder.jpk-force", "is a directory"), ("folder.csv", "is a directory")])
def test_a_missing_data_file_or_a_directory_exits_2_saying_so(tmp_path, capsys, name, why):
    """A missing curve.jpk-force, or a directory, was reported as afmformats' "Could not determine file
    format recipe" (or "Unsupported file extension"), which does not say that there is no such file."""
    (tmp_path / "folder.jpk-force").mkdir()
    (tmp_path / "folder.csv").mkdir()
    s = tmp_path / "s.toml"
    s.write_text(SCENE)
    assert main(["fit", str(s), str(tmp_path / name), "--fit", "volume"]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / name} {why}" in err and "afmformats" not in err, err


def test_a_data_file_with_a_byte_order_mark_is_read(tmp_path):
    """A data CSV saved as "UTF-8 with BOM" was refused: "header ['\\ufeffapproach', 'force'] is neither
    ...". Reference: the same rows without the BOM."""
    text = "approach,force,direction\n0,1,approach\n1,2,approach\n1,2,retract\n"
    (tmp_path / "plain.csv").write_text(text)
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbf" + text.encode())
    plain, bom = read_csv(tmp_path / "plain.csv"), read_csv(tmp_path / "bom.csv")
    assert bom.x.tolist() == plain.x.tolist() and bom.y.tolist() == plain.y.tolist()
    assert bom.direction == plain.direction


def test_reader_accepts_directions(tmp_path):
    d = tmp_path / "d.csv"
    d.write_text("approach,force,direction\n0,1,approach\n1,2,approach\n1,2,retract\n0,1,retract\n")
    data = read_csv(d)
    assert data.direction == ("approach", "approach", "retract", "retract")


def test_fit_plot_draws_data_fits_and_residuals(tmp_path):
    pytest.importorskip("matplotlib")
    from capbem.apps.plots.fitplot import plot_fit

    x = np.linspace(-50e-9, 10e-9, 7)
    data = _data(x, -1e-9 * np.ones_like(x))
    res = {"fitted": list(data.y), "residual_norm": 0.0, "values": {"offset": 1e-9, "baseline": 0.0},
           "curve": [("approach", float(z), -1e-9) for z in x],
           "comparisons": {"dmt": {"fitted": list(data.y * 1.1), "residual_norm": 1e-10},
                           "rigid": {"failed": "no"}}}
    out = tmp_path / "fit.png"
    plot_fit(res, data, out)
    assert out.stat().st_size > 1000


def test_fit_refuses_an_existing_plot(tmp_path, capsys):
    d = tmp_path / "d.csv"
    d.write_text("approach,force\n0,1\n1,1\n2,1\n")
    s = tmp_path / "s.toml"
    s.write_text(SCENE)
    png = tmp_path / "fit.png"
    png.write_bytes(b"x")
    assert main(["fit", str(s), str(d), "--fit", "volume", "--plot", str(png)]) != 0
    assert "exists" in capsys.readouterr().err and png.read_bytes() == b"x"


def test_jacobian_step_is_absolute_at_an_optimum_near_zero():
    """A constant model fitted to alternating +-d noise: the baseline lands at x ~ 0, where a step
    relative to |x| (scipy's diff_step) vanishes. Its stderr must be the closed form of a mean,
    sqrt(RSS / (m - 1)) / sqrt(m)."""
    m, d = 10, 1e-3
    e = d * (-1.0) ** np.arange(m)
    data = _data(np.arange(m, dtype=float), 1.0 + e)
    res = fit_model(lambda v: 1.0 + v["baseline"] + 0.0 * data.x, data, parameters_for(None, data, ["baseline"]))
    p = res["parameters"]["baseline"]
    assert p["identifiable"] and abs(p["value"]) < 1e-12
    assert p["stderr"] == pytest.approx(math.sqrt(e @ e / (m - 1)) / math.sqrt(m), rel=1e-6)


IN_RANGE = "approach,force\n-3e-7,-1e-6\n-2e-7,-2e-6\n-1e-7,-3e-6\n"  # inside the SCENE's [sweep] approach


@pytest.mark.parametrize("args, named", [
    (["--fit", "reduced_modulus,volume", "--fix", "volume"], "--fix 'volume'"),  # was: volume silently not fitted
    (["--fit", "offset", "--fix", "offset"], "--fix 'offset' and --fit 'offset'"),  # was: silently fixed
    (["--fit", "volume,volume"], "volume more than once"),
    (["--fit", "volume", "--fix", "offset,offset"], "--fix names offset more than once"),  # was: taken once, silently
    (["--fit", ","], "--fit names no parameter"),  # was: a fit of offset and baseline alone
])
def test_contradictory_or_empty_requests_exit_2_naming_the_key(tmp_path, capsys, args, named):
    d = tmp_path / "d.csv"
    d.write_text(IN_RANGE)
    s = tmp_path / "s.toml"
    s.write_text(SCENE)
    assert main(["fit", str(s), str(d), "--no-comparisons", *args]) == 2
    assert named in capsys.readouterr().err


def test_a_load_control_is_no_fit_parameter(tmp_path, capsys):
    """The force model traces the approach: a [load] force changes nothing (it came back 'unidentifiable')."""
    d = tmp_path / "d.csv"
    d.write_text(IN_RANGE)
    s = tmp_path / "s.toml"
    s.write_text(SCENE.split("[sweep]")[0] + "[load]\nforce = 1e-9\n")
    assert main(["fit", str(s), str(d), "--fit", "force,volume", "--no-comparisons"]) == 2
    err = capsys.readouterr().err
    assert "--fit = 'force'" in err and "[load]" in err


def test_rows_beyond_the_traced_range_are_refused(scene):
    """Rows beyond [sweep] approach = [-0.9 um, 20 nm] were given the path's end force (the same value
    at 20, 40 and 80 nm, deep in the contact where the force rises): now a SceneError naming the key,
    at the start and for a fitted offset that moves rows off the path."""
    from capbem.errors import SceneError

    x = np.array([-100e-9, 0.0, 10e-9, 40e-9, 80e-9])
    with pytest.raises(SceneError, match=r"2 data rows .* beyond the \[sweep\] approach range") as exc:
        curve_model(scene, _data(x, np.zeros_like(x)), 1e-7)
    assert exc.value.key == "sweep.approach"
    model = curve_model(scene, _data(x[:3], np.zeros(3)), 1e-7)
    model.check_range({"offset": 5e-9})  # 10 nm - 5 nm: inside
    with pytest.raises(SceneError, match="shifted by the fitted offset -1.5e-08"):
        model.check_range({"offset": -15e-9})  # 10 nm + 15 nm = 25 nm > 20 nm


def test_fit_without_matplotlib_still_writes_the_json(tmp_path, capsys, monkeypatch):
    """--plot without matplotlib: the fit's JSON is written and the command succeeds (as capbem sweep does);
    it used to raise MissingDependency before writing it (exit 1, the fit lost)."""
    import json

    import capbem.apps.fit
    import capbem.apps.plots.fitplot
    from capbem.apps.output import NO_MATPLOTLIB, MissingDependency

    def no_matplotlib():
        raise MissingDependency(NO_MATPLOTLIB)

    fake = {"parameters": {"volume": {"value": 1e-18, "stderr": 1e-20, "identifiable": True}},
            "residual_norm": 1.0, "aic": 0.0, "bic": 0.0, "comparisons": {}, "curve": []}
    monkeypatch.setattr(capbem.apps.fit, "fit_scene", lambda *a, **k: dict(fake))
    monkeypatch.setattr(capbem.apps.plots.fitplot, "pyplot", no_matplotlib)
    d, s, out = tmp_path / "d.csv", tmp_path / "s.toml", tmp_path / "fit.json"
    d.write_text(IN_RANGE)
    s.write_text(SCENE)
    assert main(["fit", str(s), str(d), "--fit", "volume", "-o", str(out), "--plot", str(tmp_path / "f.png")]) == 0
    assert json.loads(out.read_text())["parameters"]["volume"]["value"] == 1e-18
    assert "matplotlib is not installed" in capsys.readouterr().err
    assert not (tmp_path / "f.png").exists()


def test_humidity_data_on_a_scene_without_the_kelvin_control_name_the_data_and_the_liquid(tmp_path, capsys):
    """Pull-offs against humidity fitted on a fixed-volume scene (`--fit volume`) failed with "--fit =
    'relative_humidity': relative_humidity needs the Kelvin control": it blamed a --fit name never given."""
    d, s = tmp_path / "rh.csv", tmp_path / "s.toml"
    d.write_text("relative_humidity,pulloff\n0.1,-1e-7\n0.2,-1.1e-7\n0.3,-1.2e-7\n")
    s.write_text(SCENE)
    assert main(["fit", str(s), str(d), "--fit", "volume"]) == 2
    err = capsys.readouterr().err
    assert "[liquid]" in err and f"{d} holds pull-offs against relative_humidity" in err
    assert "liquid.volume" in err and "--fit" not in err, err


def test_order_error_prints_plain_numbers(tmp_path):
    """The message quoted numpy's repr, 'np.float64(1.0) after np.float64(2.0)'."""
    from capbem.errors import SceneError

    d = tmp_path / "d.csv"
    d.write_text("approach,force\n0,1\n2,1\n1,1\n")
    with pytest.raises(SceneError) as exc:
        read_csv(d)
    assert "approach = 1.0 after 2.0" in str(exc.value) and "np." not in str(exc.value)


def test_positive_pulloff_is_refused_naming_the_line(tmp_path):
    """Pull-offs given as magnitudes (positive) made the fit run E off to a ConvergenceError (exit 4)."""
    from capbem.errors import SceneError

    d = tmp_path / "h.csv"
    d.write_text("relative_humidity,pulloff\n0.2,-1.5e-8\n0.4,1.6e-8\n0.6,-1.7e-8\n")
    with pytest.raises(SceneError, match=r"pulloff = 1.6e-08: the pull-off is the most tensile load, negative") as exc:
        read_csv(d)
    assert exc.value.key == "line 3"


def test_printed_summary_has_units_and_every_comparison(tmp_path, capsys, monkeypatch):
    """The values were printed without their units, and a skipped or failed comparison was left out."""
    import capbem.apps.fit

    fake = {"parameters": {"volume": {"value": 1e-18, "stderr": 1e-20, "identifiable": True},
                           "contact_angle": {"value": 1.0, "stderr": None, "identifiable": False},
                           "offset": {"value": 2e-9, "stderr": 1e-10, "identifiable": True}},
            "residual_norm": 1e-7, "aic": 0.0, "bic": 0.0, "curve": [],
            "comparisons": {"rigid": {"skipped": "needs force-distance data"}, "jkr": {"failed": "every start failed"},
                            "dmt": {"residual_norm": 2e-7, "aic": 1.0, "bic": 2.0}}}
    monkeypatch.setattr(capbem.apps.fit, "fit_scene", lambda *a, **k: dict(fake))
    d, s = tmp_path / "d.csv", tmp_path / "s.toml"
    d.write_text(IN_RANGE)
    s.write_text(SCENE)
    assert main(["fit", str(s), str(d), "--fit", "volume,contact_angle"]) == 0
    out = capsys.readouterr().out
    for line in ("volume = 1e-18 +- 1e-20 m**3", "contact_angle = 1 degrees, unidentifiable", "offset = 2e-09 +- 1e-10 m",
                 "residual_norm = 1e-07 N", "rigid: skipped, needs force-distance data", "jkr: every start failed",
                 "dmt: residual_norm 2e-07 N"):
        assert line in out, line


def test_one_path_for_the_json_and_the_plot_is_refused(tmp_path, capsys, monkeypatch):
    """-o f --plot ./f: the plot replaced the JSON with --force (and refused itself without it)."""
    import capbem.apps.fit

    monkeypatch.setattr(capbem.apps.fit, "fit_scene", lambda *a, **k: pytest.fail("fitted before the refusal"))
    d, s = tmp_path / "d.csv", tmp_path / "s.toml"
    d.write_text(IN_RANGE)
    s.write_text(SCENE)
    out = tmp_path / "fit.out"
    monkeypatch.chdir(tmp_path)
    assert main(["fit", str(s), str(d), "--fit", "volume", "-o", str(out), "--plot", "./fit.out", "--force"]) == 2
    assert "are the same file" in capsys.readouterr().err and not out.exists()


@pytest.mark.parametrize("spring, label", [(None, "approach c, nm"), (0.1, "base position Z = c + q/k, nm")])
def test_fit_plot_names_the_spring_base_position(tmp_path, monkeypatch, spring, label):
    """On a spring the model reads the data's column as the base position Z (the path's control); the
    axis said 'approach c' for both."""
    pytest.importorskip("matplotlib")
    import capbem.apps.plots.fitplot as fitplot

    seen = {}
    monkeypatch.setattr(fitplot, "save_figure", lambda fig, path, force: seen.update(x=fig.axes[1].get_xlabel()))
    x = np.linspace(-50e-9, 10e-9, 5)
    data = _data(x, -1e-9 * np.ones_like(x))
    res = {"fitted": list(data.y), "residual_norm": 0.0, "values": {}, "curve": [], "comparisons": {},
           "model": {"spring": spring}}
    fitplot.plot_fit(res, data, tmp_path / "f.png")
    assert seen["x"].startswith(label)


def test_spring_model_reads_the_base_position(tmp_path):
    """examples/afm_force_distance.toml (k = 0.1 N/m): the model at capbem sweep's `position` column gives
    its `q` (the same trace, independently run by approach_retract), where Z - c reaches tens of nm."""
    import pathlib

    scene = capbem.load_scene(pathlib.Path(__file__).parent.parent / "examples" / "afm_force_distance.toml")
    curve = capbem.sweep(scene)
    rows = [r for r in curve.rows() if r["direction"] == "approach" and r["branch"] == "contact"][::25]
    Z, q = np.array([r["position"] for r in rows]), np.array([r["q"] for r in rows])
    assert np.max(Z - np.array([r["c"] for r in rows])) > 10e-9
    model = curve_model(scene, _data(Z, np.zeros_like(Z)), 1e-7)
    assert model.spring == pytest.approx(0.1)
    assert np.max(np.abs(model({}) - q)) <= 1e-6 * np.ptp(q)


def test_closed_forms_are_not_compared_on_a_spring():
    """The closed forms take the data's column as c; on a spring it is Z = c + q/k (10s of nm apart on
    examples/afm_force_distance.toml): they were fitted anyway, now they are skipped, saying why."""
    import pathlib

    from capbem.apps.fit import _comparisons
    from capbem.apps.fitcompare import COMPARISONS, unsupported

    scene = capbem.load_scene(pathlib.Path(__file__).parent.parent / "examples" / "afm_force_distance.toml")
    data = _data(X, np.zeros_like(X))
    assert comparison_model(scene, data, "dmt") is None
    assert "spring" in unsupported(scene, data)
    out = _comparisons(scene, data, [], {})
    assert set(out) == set(COMPARISONS) and all("spring" in c["skipped"] for c in out.values())
