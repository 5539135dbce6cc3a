"""The command line, run in-process through ``capbem.cli.main`` on temporary files.

Reference numbers: the paper-units scene n = 1, K = 1e-4, V = 1e-4 (the
paper's Fig. 2 case) has its pull-off at Q = -5.2139e-4, which the corrected
series of :mod:`capbem.analytic` gives independently of the BEM; the SI
examples convert with L = A**(-1/(2n-1)) = 2R and p* = pi E / (1 - nu**2)
(section 2 of the paper, :mod:`capbem.units`).
"""

import dataclasses
import json
import math
from pathlib import Path
import re
import string

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import capbem
from capbem.series import equilibria as analytic
from capbem.apps.cli import main
from capbem.errors import ConvergenceError, NoEquilibrium
from capbem.scene.scene import SECTIONS

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

# issue 5: the top level of `solve --json`, and the per-solution keys besides the si/paper blocks;
# "degree" is reported next to "rings" (together they name the discretisation)
TOP_KEYS = {"method", "effects", "elapsed_s", "capbem_version", "scene", "solutions"}
SOLUTION_KEYS = {"stable", "error_estimate", "tol_met", "above_tol", "residuals", "rings", "degree", "iterations"}
SI_KEYS = {"a", "b", "p0", "q", "c", "fa", "volume"}
PAPER_KEYS = {"alpha", "beta", "gamma", "P0", "Q", "C", "Fa", "V"}
QUANTITIES = ("a", "b", "p0", "c", "q", "fa")

PAPER_N1 = """\
units = "paper"
[punch]
profile = "power"
n = 1
[liquid]
K = 1e-4
V = 1e-4
"""


def pulloff_series():
    """Pull-off of PAPER_N1 from the exact series: the load beyond it has no equilibrium."""
    with pytest.raises(NoEquilibrium) as info:
        analytic.solve_load(-1e-3, 1, 1e-4, 1e-4, "exact")
    return info.value.pulloff


def write(tmp_path, text, name="scene.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def run(capsys, *argv):
    """(exit code, stdout, stderr) of one in-process run."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


def leftovers(folder):
    """Temporary files an atomic write would leave behind on failure."""
    return [p.name for p in Path(folder).iterdir() if p.name.startswith(".capbem-")]


# ---------------------------------------------------------------- version and help


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"capbem {capbem.__version__}"


def test_help_lists_the_subcommands(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for command in ("solve", "sweep", "compare", "demo"):
        assert command in out


def test_no_subcommand_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main([])
    assert info.value.code == 2
    assert "required" in capsys.readouterr().err


# ---------------------------------------------------------------- solve


def test_solve_table(capsys):
    code, out, err = run(capsys, "solve", EXAMPLES / "paper_fig2.toml")
    assert code == 0 and err == ""
    assert out.startswith("equilibrium 1 of 1")
    assert "paper units:" in out and "SI:" not in out
    assert re.search(r"^\s+alpha = \d", out, re.M)
    assert "relative error estimate" in out and "method bem" in out
    assert "nan" not in out.lower()


THIN_MENISCUS = """\
units = "paper"
[punch]
profile = "table"
file = "thin.csv"
[liquid]
K = 0.0807709360786081
V = 6.760443357459873e-08
[load]
alpha = 0.8823244380720069
[effects]
azimuthal_curvature = false
[numerics]
tol = 1e-8
"""


def test_a_solve_short_of_tol_says_so(capsys, tmp_path):
    """The 1.4e-5-wide meniscus of tests/test_estimates.py (thin_meniscus_whose...): double precision
    resolves its p0 only to ~5e-7 (the scatter over explicit degrees there), so its estimate is above
    tol = 1e-8. The text, the JSON (tol_met, above_tol) and a note on stderr, with --json too, say so;
    the exit is 0, as the result is honest. A scene that meets tol has tol_met true and no note."""
    r = np.linspace(0.0, 4.185957344661383, 11)
    (tmp_path / "thin.csv").write_text("r,f\n" + "".join(f"{x!r},{x * x + 0.5 * x ** 4!r}\n" for x in r.tolist()))
    scene = write(tmp_path, THIN_MENISCUS)
    code, out, err = run(capsys, "solve", scene)
    assert code == 0
    assert re.search(r"^  above tol = 1e-08: .*p0 \d\.\de-0[67]", out, re.M), out
    assert "capbem: note: equilibrium 1 of 1: error estimate above tol = 1e-08" in err
    code, out, err = run(capsys, "solve", scene, "--json")
    s = json.loads(out)["solutions"][0]
    assert code == 0 and s["tol_met"] is False and "note: equilibrium 1 of 1" in err
    assert s["above_tol"] == {k: v for k, v in s["error_estimate"].items() if v > 1e-8} and "p0" in s["above_tol"]
    code, out, err = run(capsys, "solve", EXAMPLES / "paper_fig2.toml", "--json")
    s = json.loads(out)["solutions"][0]
    assert code == 0 and err == "" and s["tol_met"] is True and s["above_tol"] == {}
    assert max(s["error_estimate"].values()) <= json.loads(out)["scene"]["numerics"]["tol"]


BEYOND_THE_TABLE = """\
units = "paper"
[punch]
profile = "{profile}"
{shape}
[liquid]
K = 0.0032693356637306685
{liquid}
[load]
alpha = {alpha}
"""


@pytest.mark.parametrize("profile, shape, alpha, r_max", [
    ("table", 'file = "sphere.csv"', 0.4999, "0.45"),
    ("sphere", "radius = 0.5", 0.6, "0.5"),
])
@pytest.mark.parametrize("liquid", ["P0 = 9.700756620824373e-05", "V = 1e-3"])
def test_a_contact_radius_past_the_profile_end_is_no_equilibrium_naming_it(capsys, tmp_path, profile, shape, alpha,
                                                                           r_max, liquid):
    """hunt-edges CLI draw s034: [load] alpha past a table's last row (or a sphere's radius) with a Laplace
    pressure stopped with a ValueError from the profile ("radius 0.4999 lies beyond the profile table"), exit 1
    and a traceback; with a volume, "no meniscus radius fits the liquid", as if the liquid were the cause. The
    dry contact (the kernel's edge status) says the contact radius reaches the edge: so do these now (exit 3)."""
    r = np.linspace(0.0, 0.45, 12)
    (tmp_path / "sphere.csv").write_text("r,f\n" + "".join(f"{x!r},{0.5 - math.sqrt(0.25 - x * x)!r}\n"
                                                              for x in r.tolist()))
    text = BEYOND_THE_TABLE.format(profile=profile, shape=shape, liquid=liquid, alpha=alpha)
    code, out, err = run(capsys, "solve", write(tmp_path, text))
    assert code == 3
    assert f"NoEquilibrium: the contact radius {alpha} reaches the edge of the punch profile (r_max = {r_max}): " \
           "a smaller load or contact radius" in err


THIN_CONE = """\
units = "si"
[punch]
profile = "power"
n = 1
radius = {radius!r}
[solid]
E = 3734242.6899866443
nu = 0.35
[liquid]
surface_tension = 0.027
contact_angle = 85.77366903176241
relative_humidity = 0.1708698518663822
temperature = 307.06964976568304
molar_volume = 0.000293
[load]
force = 0.01797752585866952
[numerics]
tol = 1e-8
"""


def test_neighbouring_thin_menisci_short_of_tol_both_answer_with_a_note(capsys, tmp_path):
    """Two neighbouring radii of session 11's hunt draw 1080 (a cone under hexadecane, b/a - 1 = 4e-7): the
    first answered flagged (exit 0), the second stopped with "did not reach tol = 1e-08 by degree 28" (exit
    4), though double precision resolves both equally (tests/test_estimates.py, neighbouring_thin_menisci:
    F_a's true error 5e-7 against a tightly solved reference, under estimates of 2e-6 and 3e-6). Both now
    answer with exit 0, tol_met false, every estimate above tol (and the derived volume), and the note on
    stderr."""
    for radius in (0.000737038928271727, 0.0007431630797271651):
        scene = write(tmp_path, THIN_CONE.format(radius=radius))
        code, out, err = run(capsys, "solve", scene, "--json")
        (s,) = json.loads(out)["solutions"]
        assert code == 0 and s["tol_met"] is False and "capbem: note: equilibrium 1 of 1" in err, (radius, err)
        above = dict(s["above_tol"])
        # the volume, derived at the Kelvin pressure, is flagged with the re-check's misfit (1e-3: its
        # reciprocity sum cancels 1e7:1; tests/test_estimates.py, derived_volume)
        assert above.pop("volume") > 1e-4
        assert set(above) == set(QUANTITIES) and all(1e-6 < v < 1e-5 for v in above.values())


def test_solve_json_keys_si_power(capsys):
    """An SI power-law scene reports both blocks, related by the scales of section 2."""
    code, out, _ = run(capsys, "solve", EXAMPLES / "power_n1_radius.toml", "--json")
    assert code == 0
    d = json.loads(out)
    assert set(d) == TOP_KEYS
    assert d["method"] == "bem" and d["capbem_version"] == capbem.__version__
    assert d["effects"] == {"meniscus": True, "outer_deformation": True, "azimuthal_curvature": False}
    assert d["elapsed_s"] > 0
    assert d["scene"]["units"] == "si" and d["scene"]["punch"]["radius"] == 10e-6
    assert len(d["solutions"]) == 1
    s = d["solutions"][0]
    assert set(s) == SOLUTION_KEYS | {"si", "paper"}
    assert set(s["si"]) == SI_KEYS and set(s["paper"]) == PAPER_KEYS
    assert set(s["error_estimate"]) == set(QUANTITIES)
    assert isinstance(s["stable"], bool) and s["rings"] >= 1 and s["iterations"] >= 1
    # the example's R = 10 um, E = 70 GPa, nu = 0.17
    L = 2 * 10e-6
    p_star = math.pi * 70e9 / (1 - 0.17**2)
    si, paper = s["si"], s["paper"]
    assert si["a"] == pytest.approx(paper["alpha"] * L, rel=1e-12)
    assert si["b"] == pytest.approx(paper["beta"] * L, rel=1e-12)
    assert si["p0"] == pytest.approx(paper["P0"] * p_star, rel=1e-12)
    assert si["fa"] == pytest.approx(paper["Fa"] * p_star * L**2, rel=1e-12)
    assert si["volume"] == pytest.approx(6e-22, rel=1e-12)
    # force = 0 in the scene: the load vanishes on the scale of the adhesion force
    assert abs(si["q"]) < 1e-9 * si["fa"]


def test_solve_json_si_only_for_a_sphere(capsys):
    """The exact sphere is not a power law, so it has no paper block."""
    code, out, _ = run(capsys, "solve", EXAMPLES / "dry.toml", "--json")
    assert code == 0
    s = json.loads(out)["solutions"][0]
    assert set(s) == SOLUTION_KEYS | {"si"}
    assert json.loads(out)["effects"]["meniscus"] is False


def test_solve_json_paper_only_for_paper_units(capsys, tmp_path):
    code, out, _ = run(capsys, "solve", write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n"), "--json")
    assert code == 0
    s = json.loads(out)["solutions"][0]
    assert set(s) == SOLUTION_KEYS | {"paper"}
    assert s["paper"]["alpha"] == 0.1


def test_solve_output_file_atomic_and_force(capsys, tmp_path):
    scene = write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n")
    target = tmp_path / "result.json"
    code, out, _ = run(capsys, "solve", scene, "--json", "-o", target)
    assert code == 0 and out == ""
    first = json.loads(target.read_text())
    assert first["solutions"][0]["paper"]["alpha"] == 0.1
    assert leftovers(tmp_path) == []

    target.write_text("keep me")
    code, out, err = run(capsys, "solve", scene, "--json", "-o", target)
    assert code == 1
    assert "--force" in err and str(target) in err
    assert target.read_text() == "keep me"
    assert leftovers(tmp_path) == []

    code, _, _ = run(capsys, "solve", scene, "-o", target, "--force")
    assert code == 0
    assert target.read_text().startswith("equilibrium 1 of 1")


def test_solve_output_into_missing_folder_is_an_io_error(capsys, tmp_path):
    scene = write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n")
    code, _, err = run(capsys, "solve", scene, "-o", tmp_path / "no" / "such" / "dir.json")
    assert code == 1 and "cannot write output" in err


def _no_work(*args, **kwargs):
    raise AssertionError("the work started before the output paths were checked")


@pytest.mark.parametrize("argv, work", [
    (["solve", "{scene}", "-o", "{bad}/r.json"], "capbem.api.run.solve"),
    (["sweep", "{sweep}", "-o", "{bad}/c.csv"], "capbem.api.run.sweep"),
    (["sweep", "{sweep}", "-o", "{tmp}/c.csv", "--plot", "{bad}/c.png"], "capbem.api.run.sweep"),
    (["map", "{map}", "-o", "{bad}/m.csv"], "capbem.apps.maps.results"),
    (["map", "{map}", "-o", "{tmp}/m.csv", "--plot", "{bad}/m.png", "--resume"], "capbem.apps.maps.results"),
    (["demo", "--plot", "{bad}/x.png"], "capbem.api.run.solve"),
    (["figures", "--out", "{bad}/figs", "--force"], "capbem.apps.figdata.figure_data"),
    (["fit", "{fit_scene}", "{fit_data}", "--fit", "volume", "-o", "{bad}/fit.json"], "capbem.apps.fit.fit_scene"),
    (["fit", "{fit_scene}", "{fit_data}", "--fit", "volume", "--plot", "{bad}/f.png", "--force"],
     "capbem.apps.fit.fit_scene"),
])
@pytest.mark.parametrize("bad, why", [("nodir", "does not exist"), ("afile", "is not a folder")])
def test_an_output_into_a_missing_folder_is_refused_before_any_work(capsys, tmp_path, monkeypatch, argv, work,
                                                                    bad, why):
    """`capbem fit ... -o nodir/fit.json` (and demo --plot, ...) failed only after the whole computation."""
    if argv[0] == "figures":
        pytest.importorskip("matplotlib")  # without it, the missing plotting extra is said first
    monkeypatch.setattr(work, _no_work)
    (tmp_path / "afile").write_text("x")
    names = {"tmp": tmp_path, "bad": tmp_path / bad, "scene": write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n"),
             "sweep": write(tmp_path, SWEEP, "sweep.toml"), "map": EXAMPLES / "maps" / "n1_QK.toml",
             "fit_scene": EXAMPLES / "fit_bridge.toml", "fit_data": EXAMPLES / "fit_bridge.csv"}
    argv = [a.format(**names) for a in argv]
    code, _, err = run(capsys, *argv)
    target = next(a for a in argv if str(tmp_path / bad) in a)
    assert code == 1 and f"cannot write output {target}: its folder {tmp_path / bad} {why}" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["afile", *(p.name for p in tmp_path.glob("*.toml"))])


@pytest.mark.parametrize("argv, work", [
    (["solve", "{scene}", "-o", "{tmp}/out", "--force"], "capbem.api.run.solve"),
    (["sweep", "{sweep}", "-o", "{tmp}/out", "--force"], "capbem.api.run.sweep"),
    (["sweep", "{sweep}", "-o", "{tmp}/c.csv", "--plot", "{tmp}/out", "--force"], "capbem.api.run.sweep"),
    (["map", "{map}", "-o", "{tmp}/out", "--force"], "capbem.apps.maps.results"),
    (["map", "{map}", "-o", "{tmp}/out", "--resume"], "capbem.apps.maps.results"),
    (["fit", "{fit_scene}", "{fit_data}", "--fit", "volume", "-o", "{tmp}/out", "--force"],
     "capbem.apps.fit.fit_scene"),
])
def test_an_output_that_is_a_folder_is_refused_before_any_work(capsys, tmp_path, monkeypatch, argv, work):
    """`capbem sweep s.toml -o somefolder --force` (and solve, map, fit) ran the whole computation, then failed
    to rename its file onto the folder ("cannot write output: [Errno 21] Is a directory"); map --resume
    said the same of reading it."""
    monkeypatch.setattr(work, _no_work)
    (tmp_path / "out").mkdir()
    names = {"tmp": tmp_path, "scene": write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n"),
             "sweep": write(tmp_path, SWEEP, "sweep.toml"), "map": EXAMPLES / "maps" / "n1_QK.toml",
             "fit_scene": EXAMPLES / "fit_bridge.toml", "fit_data": EXAMPLES / "fit_bridge.csv"}
    code, _, err = run(capsys, *[a.format(**names) for a in argv])
    assert code == 1 and f"cannot write output {tmp_path / 'out'}: it is a folder" in err, err
    assert list((tmp_path / "out").iterdir()) == [] and leftovers(tmp_path) == []


def test_solve_fields(capsys, tmp_path):
    scene = write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n")
    code, out, _ = run(capsys, "solve", scene, "--json")
    assert code == 0 and "fields" not in json.loads(out)["solutions"][0]
    code, out, _ = run(capsys, "solve", scene, "--json", "--fields")
    assert code == 0
    s = json.loads(out)["solutions"][0]
    f = s["fields"]
    assert {"r_contact", "p_contact", "r", "u", "r_meniscus", "h"} <= set(f)
    assert len(f["r"]) == len(f["u"]) and len(f["r_meniscus"]) == len(f["h"])
    # the meniscus spans [a, b], and its gap vanishes at the contact edge
    assert f["r_meniscus"][0] == pytest.approx(s["paper"]["alpha"], rel=1e-14)
    assert f["r_meniscus"][-1] == pytest.approx(s["paper"]["beta"], rel=1e-14)
    assert abs(f["h"][0]) < 1e-14
    assert all(math.isfinite(x) for x in f["u"] + f["h"] + f["p_contact"])


def test_solve_fields_of_an_si_scene_are_in_si(capsys, tmp_path):
    """--fields of an SI scene printed p(r), u(r), h(r) and their radii dimensionless (r in units of L = 2R,
    p in p* = pi E*), unlabelled beside the solution's SI block. References, each in SI and independent of
    capbem's scaling: the gap closes at the axis, so u(0) = c; Laplace's law h(b) = 2 sigma cos(theta) / p0;
    the meniscus spans [a, b]; and the load is the resultant of the contact pressure (which falls to -p0 at the
    edge) and of the suction p0 on the annulus, q = 2 pi int_0^a p r dr - p0 pi (b**2 - a**2) (trapezoid on
    the 101 points; its error, about 1e-3 of the resultant, is that of the square-root fall of p at the edge)."""
    sigma, theta = 0.072, 20.0
    scene = write(tmp_path, f'units = "si"\n[punch]\nprofile = "power"\nn = 1\nradius = 1e-5\n[solid]\nE = 70e9\n'
                            f'nu = 0.17\n[liquid]\nsurface_tension = {sigma}\ncontact_angle = {theta}\nvolume = 6e-22\n'
                            '[load]\nforce = -2e-6\n[numerics]\ntol = 1e-6\n')
    code, out, _ = run(capsys, "solve", scene, "--json", "--fields")
    assert code == 0
    s = json.loads(out)["solutions"][0]
    f, si = s["fields"], s["si"]
    assert f["u"][0] == pytest.approx(si["c"], rel=1e-9)
    assert f["h"][-1] == pytest.approx(2 * sigma * math.cos(math.radians(theta)) / si["p0"], rel=1e-9)
    assert f["r_meniscus"][0] == pytest.approx(si["a"], rel=1e-14) and f["r_contact"][-1] == pytest.approx(si["a"])
    assert f["r_meniscus"][-1] == pytest.approx(si["b"], rel=1e-14) and f["r"][-1] == pytest.approx(2 * si["b"])
    r, p = np.array(f["r_contact"]), np.array(f["p_contact"])
    resultant = 2 * math.pi * np.sum(0.5 * (p[1:] * r[1:] + p[:-1] * r[:-1]) * np.diff(r))
    assert resultant - si["p0"] * math.pi * (si["b"] ** 2 - si["a"] ** 2) == pytest.approx(si["q"], abs=2e-3 * resultant)


def test_solve_on_a_sweep_scene_is_a_scene_error(capsys):
    code, _, err = run(capsys, "solve", EXAMPLES / "sweep.toml")
    assert code == 2 and "[load]" in err and "capbem sweep" in err


# ---------------------------------------------------------------- sweep


SWEEP = PAPER_N1 + "[sweep]\nalpha = [0.01, 0.15]\npoints = 8\n"


def test_sweep_csv_pulloff_and_plot(capsys, tmp_path):
    scene = write(tmp_path, SWEEP)
    csv, png = tmp_path / "curve.csv", tmp_path / "curve.png"
    code, out, _ = run(capsys, "sweep", scene, "-o", csv, "--plot", png)
    assert code == 0
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert data.dtype.names == ("alpha", "beta", "gamma", "P0", "Q", "C", "Fa", "V", "stable",
                                "alpha_error", "beta_error", "P0_error", "Q_error", "C_error", "Fa_error")
    assert len(data) == 8
    np.testing.assert_allclose(data["alpha"], np.linspace(0.01, 0.15, 8), rtol=1e-15)
    # the volume constraint (1.6) holds where Newton stops: a curve's points stop 1e-4 tol = 1e-12 from
    # their root at the default tol 1e-8 (ladder.solve_at(polish=False)); x10 for the Jacobian's conditioning
    np.testing.assert_allclose(data["V"], 1e-4, rtol=1e-11)
    # the printed pull-off agrees with the series'
    m = re.search(r"^pull-off: .*\bQ = (\S+),", out, re.M)
    assert m, out
    assert float(m.group(1)) == pytest.approx(pulloff_series(), rel=1e-8)
    assert "widen [sweep]" not in out
    # stable under load control exactly where the load rises with the contact radius
    alpha_pull = float(re.search(r"alpha = (\S+),", m.group(0)).group(1))
    assert list(data["stable"]) == [float(a > alpha_pull) for a in data["alpha"]]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 1000
    assert leftovers(tmp_path) == []


def test_sweep_csv_error_columns_bound_the_error_against_the_series(capsys, tmp_path):
    # reference: the exact series at each row's alpha (capbem.series solve_alpha, audited in
    # tests/test_analytic.py). The *_error columns are absolute (each row's relative estimate times the
    # magnitude it is relative to): each must bound the row's true error, and not by more than 10x where
    # the error is above the series' own accuracy; alpha is fixed (its error 0)
    code, _, _ = run(capsys, "sweep", write(tmp_path, SWEEP.replace("[sweep]", "[numerics]\ntol = 1e-6\n[sweep]")),
                     "-o", tmp_path / "c.csv")
    assert code == 0
    data = np.genfromtxt(tmp_path / "c.csv", delimiter=",", names=True)
    for row in data:
        ref = analytic.solve_alpha(float(row["alpha"]), 1, 1e-4, 1e-4)
        assert row["alpha_error"] == 0.0
        for name, true in (("beta", ref.beta), ("P0", ref.P0), ("C", ref.C), ("Q", ref.Q)):
            err, est = abs(row[name] - true), row[f"{name}_error"]
            floor = 1e-12 * abs(true)  # the series' own accuracy (tests/test_analytic.py)
            # measured: est / err from 1.9 to 5.0 over the 8 rows and 4 quantities
            assert err <= est + floor, (name, row["alpha"], err, est)
            assert est <= 10.0 * err + floor, (name, row["alpha"], err, est)


@pytest.mark.parametrize("control", ["alpha", "Q"])
def test_sweep_by_the_series_is_the_series(capsys, tmp_path, control):
    # reference: capbem.series itself (solve_alpha at each alpha, solve_load at each load, pulloff).
    # Until session 9 `capbem sweep` ran the BEM under method = "analytic" and labelled it "analytic"
    grid = "alpha = [0.01, 0.15]" if control == "alpha" else "Q = [-5e-4, 1e-3]"
    text = PAPER_N1 + f'[numerics]\nmethod = "analytic"\n[sweep]\n{grid}\npoints = 5\n'
    code, out, _ = run(capsys, "sweep", write(tmp_path, text), "-o", tmp_path / "c.csv", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["method"] == "analytic" and all(s["rings"] == 0 and s["error_estimate"] == {} for s in d["curve"])
    if control == "alpha":
        refs = [analytic.solve_alpha(a, 1, 1e-4, 1e-4) for a in np.linspace(0.01, 0.15, 5)]
    else:
        refs = sorted((s for Q in np.linspace(-5e-4, 1e-3, 5) for s in analytic.solve_load(Q, 1, 1e-4, 1e-4)),
                      key=lambda s: s.alpha)
    assert len(d["curve"]) == len(refs) > 4
    for s, ref in zip(d["curve"], refs):
        assert s["paper"]["alpha"] == ref.alpha and s["paper"]["Q"] == ref.Q and s["paper"]["C"] == ref.C
    assert d["pulloff"]["paper"]["Q"] == analytic.pulloff(1, 1e-4, 1e-4).Q
    # its CSV has no error columns: the series carries no estimate
    header = (tmp_path / "c.csv").read_text().splitlines()[0]
    assert header == "alpha,beta,gamma,P0,Q,C,Fa,V,stable"


def test_a_sweep_that_traces_no_point_writes_the_whole_header(capsys, tmp_path):
    """A contact-radius sweep whose trace stops at its first point (sweep.contact_radius = [1e-300, 1e-299] m:
    no meniscus radius fits there) wrote a CSV of the single line "stable": the header came from the first
    row. Reference: the header of the same scene's sweep over a range that traces (docs/scene.md, [sweep])."""
    text = (EXAMPLES / "sweep.toml").read_text(encoding="utf-8")
    empty = re.sub(r"contact_radius = \[[^]]*\]", "contact_radius = [1e-300, 1e-299]", text)
    empty = re.sub(r"points = \d+", "points = 3", empty)
    code, out, err = run(capsys, "sweep", write(tmp_path, empty), "-o", tmp_path / "c.csv")
    assert code == 4 and "0 points written" in out and "incomplete sweep" in err
    assert (tmp_path / "c.csv").read_text().splitlines() == [
        "a,b,p0,q,c,fa,volume,stable,a_error,b_error,p0_error,q_error,c_error,fa_error"]


def test_a_load_sweep_that_misses_loads_says_so_and_exits_4(capsys, tmp_path):
    # a 1 mm sphere on PDMS with 1 nL of water: the load curve is traced up to a = 0.475 L = 0.95 R (0.95 of
    # the profile's r_max, continuation._REACH), whose load lies between 2.5 N and 5 N; the loads above it have
    # no equilibrium on the traced curve (until the RH hunt the curve stopped at R/2, between 0.2 N and 0.4 N,
    # where one more 4x extension would have passed the sphere's end). Until session 9 the
    # sweep dropped them without a word and exited 0. Reference: the exit codes of docs/scene.md (4: a sweep
    # whose trace stops early, the traced part still written)
    text = """units = "si"
[punch]
profile = "sphere"
radius = 1e-3
[solid]
E = 1.5e6
nu = 0.49
[liquid]
surface_tension = 0.072
volume = 1e-12
[sweep]
force = [-1e-4, 12.5]
points = 6
"""
    csv = tmp_path / "c.csv"
    code, out, _ = run(capsys, "sweep", write(tmp_path, text), "-o", csv)
    assert code == 4
    assert "incomplete: no equilibrium found at the loads 4.99994, 7.49996, 9.99998, 12.5 N" in out
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert list(data["q"]) == pytest.approx([-1e-4, 2.49992], rel=1e-12)
    # with --json the same exit 4 says why on stderr too (it said nothing there: test_fuzz's extreme draw)
    code, out, err = run(capsys, "sweep", write(tmp_path, text), "-o", tmp_path / "j.csv", "--json")
    assert code == 4 and not json.loads(out)["complete"]
    assert err.startswith("capbem: incomplete sweep: no equilibrium found at the loads 4.99994, 7.49996")


def test_a_dry_load_sweep_names_the_loads_beyond_pulloff(capsys, tmp_path):
    # a dry smooth punch carries no tensile load (pull-off 0, ladder.solve_at): the loads <= 0 have no
    # equilibrium. Until session 9 the sweep dropped them without a word; now they are named, and kept
    # in the JSON's beyond_pulloff
    text = 'units = "paper"\n[punch]\nprofile = "power"\nn = 1\n[sweep]\nQ = [-1e-3, 1e-3]\npoints = 5\n' \
           "[effects]\nmeniscus = false\n"
    scene = write(tmp_path, text)
    code, out, _ = run(capsys, "sweep", scene, "-o", tmp_path / "c.csv")
    assert code == 0
    assert "note: 3 loads beyond pull-off have no equilibrium and are not in the CSV: -0.001, -0.0005, 0" in out
    data = np.genfromtxt(tmp_path / "c.csv", delimiter=",", names=True)
    assert list(data["Q"]) == pytest.approx([5e-4, 1e-3], rel=1e-12)
    code, out, _ = run(capsys, "sweep", scene, "-o", tmp_path / "d.csv", "--json")
    assert json.loads(out)["beyond_pulloff"] == [-1e-3, -5e-4, 0.0]


def test_a_series_pulloff_outside_the_radii_says_so(capsys, tmp_path):
    # the series' pull-off is that of the whole curve (series.equilibria.pulloff: alpha = 0.056 here)
    text = PAPER_N1 + '[numerics]\nmethod = "analytic"\n[sweep]\nalpha = [0.08, 0.2]\npoints = 4\n'
    code, out, _ = run(capsys, "sweep", write(tmp_path, text), "-o", tmp_path / "c.csv")
    assert code == 0 and "note: the pull-off lies outside the swept range of contact radii" in out


def test_an_si_no_equilibrium_gives_the_scales_of_its_numbers(capsys, tmp_path):
    # the solvers speak in units of L and p*; an SI scene's message must say so (until session 9 it gave
    # "-0.25" for an approach of -5 um with no unit). Reference: L = 2R for the paraboloid of radius R
    text = ('units = "si"\n[punch]\nprofile = "power"\nn = 1\nradius = 10e-6\n[solid]\nE = 70e9\nnu = 0.17\n'
            '[liquid]\nsurface_tension = 0.072\nvolume = 6e-22\n[load]\napproach = -5e-6\n')
    code, _, err = run(capsys, "solve", write(tmp_path, text))
    assert code == 3 and "lengths in units of L = 2e-05 m" in err


def test_sweep_json(capsys, tmp_path):
    code, out, _ = run(capsys, "sweep", write(tmp_path, SWEEP), "-o", tmp_path / "c.csv", "--json")
    assert code == 0
    d = json.loads(out)
    assert {"pulloff", "curve"} <= set(d)
    assert len(d["curve"]) == 8 and d["complete"] is True
    assert set(d["pulloff"]) >= SOLUTION_KEYS | {"paper"}
    assert d["pulloff"]["paper"]["Q"] == pytest.approx(pulloff_series(), rel=1e-8)
    assert min(p["paper"]["Q"] for p in d["curve"]) > d["pulloff"]["paper"]["Q"]


def test_sweep_refuses_to_overwrite(capsys, tmp_path):
    scene = write(tmp_path, SWEEP)
    csv = tmp_path / "c.csv"
    csv.write_text("keep me")
    code, _, err = run(capsys, "sweep", scene, "-o", csv)
    assert code == 1 and "--force" in err
    assert csv.read_text() == "keep me"
    code, _, _ = run(capsys, "sweep", scene, "-o", csv, "--force")
    assert code == 0 and csv.read_text().startswith("alpha,")


def test_sweep_says_when_the_minimum_is_at_the_range_end(capsys, tmp_path):
    """alpha in [0.07, 0.15] lies past the pull-off (alpha = 0.056), where q only rises."""
    scene = write(tmp_path, PAPER_N1 + "[sweep]\nalpha = [0.07, 0.15]\npoints = 3\n")
    code, out, _ = run(capsys, "sweep", scene, "-o", tmp_path / "c.csv")
    assert code == 0
    assert "alpha = 0.07," in out and "widen [sweep]" in out


def test_sweep_on_a_load_scene_is_a_scene_error(capsys, tmp_path):
    code, _, err = run(capsys, "sweep", EXAMPLES / "paper_fig2.toml", "-o", tmp_path / "c.csv")
    assert code == 2 and "paper_fig2.toml" in err and "capbem solve" in err
    assert not (tmp_path / "c.csv").exists()


# ---------------------------------------------------------------- compare and demo


def test_compare(capsys):
    code, out, _ = run(capsys, "compare", EXAMPLES / "paper_fig2.toml")
    assert code == 0
    assert "BEM" in out and "exact series" in out and "simplified" in out
    for name in QUANTITIES:
        assert re.search(rf"^\s+{name} ", out, re.M), name
    # the BEM and the series agree within the BEM's own estimate
    assert "exceeds" not in out


def test_compare_si_power_scene(capsys):
    """An SI paraboloid scales to A = 1 only up to rounding; compare must still accept it."""
    code, out, err = run(capsys, "compare", EXAMPLES / "power_n1_radius.toml")
    assert code == 0, err
    assert "exceeds" not in out


def test_compare_outside_the_series_is_a_scene_error(capsys):
    """The series covers the volume control only; a Laplace-pressure scene names numerics.method."""
    code, _, err = run(capsys, "compare", EXAMPLES / "power_n2_A.toml")
    assert code == 2 and "numerics.method" in err


def test_compare_at_an_approach_is_a_scene_error(capsys, tmp_path):
    # the series has no approach control; until session 9 compare set the BEM at C = 0 beside the series at
    # Q = 0 (analytic_solutions took any other control for a load) and flagged every row
    code, _, err = run(capsys, "compare", write(tmp_path, PAPER_N1 + "[load]\nC = 0.0\n"))
    assert code == 2 and "[load]" in err and "approach" in err


def test_demo_writes_its_plot(capsys, tmp_path):
    png = tmp_path / "x.png"
    code, out, _ = run(capsys, "demo", "--plot", png)
    assert code == 0
    assert "exact series" in out and f"plot written to {png}" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ---------------------------------------------------------------- every example


def _examples():
    return sorted(EXAMPLES.glob("*.toml"))


@pytest.mark.parametrize("path", _examples(), ids=lambda p: p.name)
def test_examples_run(capsys, tmp_path, path):
    """Each example (1-3 s apiece; the rough ones 10-80 s) runs with the command its table calls for."""
    if "topography =" in path.read_text():
        pytest.importorskip("SurfaceTopography")
    is_sweep = "\n[sweep]" in "\n" + path.read_text()
    if is_sweep:
        code, out, err = run(capsys, "sweep", path, "-o", tmp_path / "curve.csv")
        assert (tmp_path / "curve.csv").exists()
        assert "pull-off:" in out
    else:
        code, out, err = run(capsys, "solve", path, "--json")
        assert json.loads(out)["solutions"]
    assert code == 0, err
    assert "nan" not in out.lower()


def test_docs_complete_example_runs(capsys, tmp_path):
    """The commented scene of docs/scene.md solves, with the values the text quotes."""
    doc = (EXAMPLES.parent / "docs" / "scene.md").read_text()
    text = doc.split("## A complete example", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    code, out, err = run(capsys, "solve", write(tmp_path, text), "--json")
    assert code == 0, err
    si = json.loads(out)["solutions"][0]["si"]
    assert si["q"] == pytest.approx(-2e-6, rel=1e-9)
    # the text quotes three digits: half a unit in the last is below 2e-3 of each value
    assert si["a"] == pytest.approx(92.5e-9, rel=2e-3)
    assert si["b"] == pytest.approx(317e-9, rel=2e-3)
    assert si["p0"] == pytest.approx(30.8e6, rel=2e-3)


def test_analytic_method_on_an_si_paraboloid(capsys, tmp_path):
    """An SI n = 1 punch scales to A = 1 up to rounding; the series must accept it and agree with the BEM."""
    text = (EXAMPLES / "power_n1_radius.toml").read_text()
    code, out, err = run(capsys, "solve", write(tmp_path, text + '\n[numerics]\nmethod = "analytic"\n'), "--json")
    assert code == 0, err
    series = json.loads(out)["solutions"][0]["si"]
    code, out, _ = run(capsys, "solve", EXAMPLES / "power_n1_radius.toml", "--json")
    bem = json.loads(out)["solutions"][0]
    # the BEM estimate is ~1e-11 here; 1e-9 leaves room for the series' own truncation
    assert series["a"] == pytest.approx(bem["si"]["a"], rel=1e-9)
    assert series["fa"] == pytest.approx(bem["si"]["fa"], rel=1e-9)


def test_examples_cover_every_profile_and_control():
    texts = [p.read_text() for p in _examples()]
    for kind in ("power", "sphere", "polynomial", "table"):
        assert any(f'profile = "{kind}"' in t for t in texts), kind
    for control in ("volume", "V", "relative_humidity", "laplace_pressure"):
        assert any(re.search(rf"^{control} = ", t, re.M) for t in texts), control


# ---------------------------------------------------------------- exit codes


@pytest.mark.parametrize("text, keys", [
    (PAPER_N1 + "[load]\nQ = 0.0\ncolour = 1\n", ["load.colour"]),
    (PAPER_N1 + "[load]\nQ = 0.0\nalpha = 0.1\n", ["load.Q", "load.alpha"]),
    (PAPER_N1.replace("n = 1", "n = 0.5") + "[load]\nQ = 0.0\n", ["punch.n"]),
    (PAPER_N1.replace("K = 1e-4", 'K = "wet"') + "[load]\nQ = 0.0\n", ["liquid.K"]),
    (PAPER_N1.replace("V = 1e-4", "V = 1e-4\nP0 = 0.02") + "[load]\nQ = 0.0\n", ["liquid.V", "liquid.P0"]),
    (PAPER_N1 + "[load]\nforce = 0.0\n", ["load.force"]),
    ((EXAMPLES / "dry.toml").read_text().replace("E = 70e9", "E = -70e9"), ["solid.E"]),
    ((EXAMPLES / "dry.toml").read_text().replace("nu = 0.17", "nu = 0.7"), ["solid.nu"]),
], ids=["unknown", "conflict", "n", "type", "two-controls", "misplaced", "modulus", "nu"])
def test_scene_errors_exit_2_and_name_the_key(capsys, tmp_path, text, keys):
    path = write(tmp_path, text)
    code, out, err = run(capsys, "solve", path)
    assert code == 2 and out == ""
    assert err.startswith("capbem: SceneError: ") and path in err
    for key in keys:
        assert key in err


def test_missing_file_exits_2(capsys, tmp_path):
    path = tmp_path / "absent.toml"
    code, _, err = run(capsys, "solve", path)
    assert code == 2 and str(path) in err and "cannot read" in err


def test_bad_toml_exits_2(capsys, tmp_path):
    code, _, err = run(capsys, "solve", write(tmp_path, 'units = "si"\n[punch\n'))
    assert code == 2 and "not a valid TOML file" in err and "line 2" in err


def test_beyond_pulloff_exits_3(capsys, tmp_path):
    code, out, err = run(capsys, "solve", write(tmp_path, PAPER_N1 + "[load]\nQ = -1e-3\n"))
    assert code == 3 and out == ""
    assert "NoEquilibrium" in err and "pull-off" in err
    printed = float(re.search(r"below Q = (\S+)", err).group(1))
    assert printed == pytest.approx(pulloff_series(), rel=1e-5)  # printed to 6 digits


def test_beyond_pulloff_in_si_gives_newtons(capsys, tmp_path):
    """The pull-off of the 10 um water bridge, about 4 pi R sigma = 9.05e-6 N, reported in N."""
    text = (EXAMPLES / "power_n1_radius.toml").read_text().replace("force = 0.0", "force = -2e-5")
    code, _, err = run(capsys, "solve", write(tmp_path, text))
    assert code == 3
    pull = float(re.search(r"pull-off force is (\S+) N", err).group(1))
    assert -4 * math.pi * 10e-6 * 0.072 < pull < -0.95 * 4 * math.pi * 10e-6 * 0.072


def test_unreachable_tolerance_exits_4(capsys, tmp_path):
    """tol = 1e-15 is below the 2e-13 accuracy floor of the solver: an honest failure."""
    code, out, err = run(capsys, "solve", write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n[numerics]\ntol = 1e-15\n"))
    assert code == 4 and out == ""
    assert "ConvergenceError" in err and "residuals" in err
    assert "nan" not in err.lower()


def test_convergence_error_exits_4(capsys, monkeypatch, tmp_path):
    def fail(*args, **kwargs):
        raise ConvergenceError("Newton stalled", history=[(3e-3, 1e-4)])

    monkeypatch.setattr("capbem.equilibrium.ladder.solve_state", fail)
    code, out, err = run(capsys, "solve", write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n"), "--json")
    assert code == 4 and out == ""
    assert "Newton stalled" in err and "0.003" in err
    assert "nan" not in (out + err).lower()


@pytest.mark.parametrize("command, work", [("solve", "capbem.api.run.solve"), ("sweep", "capbem.api.run.sweep")])
def test_ctrl_c_ends_a_solve_or_sweep_with_exit_130_and_no_traceback(capsys, monkeypatch, tmp_path, command, work):
    """Ctrl-C during `capbem sweep` (or solve, fit) escaped as a KeyboardInterrupt traceback; only map said so."""
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(work, interrupted)
    scene = write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n") if command == "solve" else write(tmp_path, SWEEP)
    try:
        code, out, err = run(capsys, command, scene, "-o", tmp_path / "out.csv")
    except KeyboardInterrupt:
        code, out, err = "KeyboardInterrupt escaped", "", ""
    assert code == 130 and "interrupted" in err
    assert not (tmp_path / "out.csv").exists() and leftovers(tmp_path) == []


def test_running_out_of_memory_exits_4_with_a_message(capsys, monkeypatch, tmp_path):
    """numerics.rings = 20000 (valid: 1 ... 100000) under a 4 GB limit ended in a MemoryError traceback from
    the displacement matrix, exit 1; here the allocation failure is simulated where a solve makes it."""
    def fail(*args, **kwargs):
        raise MemoryError("Allocation failed (probably too large).")

    monkeypatch.setattr("capbem.api.run.bem_solutions", fail)
    code, out, err = run(capsys, "solve", write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n[numerics]\nrings = 20000\n"))
    assert code == 4 and out == ""
    assert "MemoryError" in err and "numerics.rings" in err


def test_non_finite_result_exits_4_without_printing_it(capsys, monkeypatch, tmp_path):
    import capbem.api.run

    real = capbem.api.run.bem_solutions
    monkeypatch.setattr(capbem.api.run, "bem_solutions", lambda p: [dataclasses.replace(s, fa=math.nan) for s in real(p)])
    code, out, err = run(capsys, "solve", write(tmp_path, PAPER_N1 + "[load]\nalpha = 0.1\n"), "--json")
    assert code == 4 and out == ""
    assert "non-finite" in err


# ---------------------------------------------------------------- fuzz: invalid scenes always exit 2


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        # TOML's \U escapes take any code point (JSON's surrogate pairs are not valid TOML)
        return '"' + "".join(c if c.isascii() and c.isprintable() and c not in '"\\' else f"\\U{ord(c):08X}"
                             for c in v) + '"'
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


def _toml(d):
    top = [f"{k} = {_toml_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    tables = [f"[{k}]\n" + "\n".join(f"{kk} = {_toml_value(vv)}" for kk, vv in v.items())
              for k, v in d.items() if isinstance(v, dict)]
    return "\n".join(top + tables) + "\n"


def _base(units):
    if units == "paper":
        return {"units": "paper", "punch": {"profile": "power", "n": 1.0},
                "liquid": {"K": 1e-4, "V": 1e-4}, "load": {"Q": 0.0}}
    return {"units": "si", "punch": {"profile": "power", "n": 1.0, "radius": 10e-6},
            "solid": {"E": 70e9, "nu": 0.17}, "liquid": {"surface_tension": 0.072, "volume": 6e-22},
            "load": {"force": 0.0}}


# values that no numeric key accepts, and per-key values out of range
_WRONG_TYPE = st.one_of(st.text(max_size=5), st.booleans(), st.lists(st.integers(), max_size=2),
                        st.just(math.nan), st.just(math.inf))
_OUT_OF_RANGE = {
    ("punch", "n"): st.floats(-10, 0.5),
    ("punch", "radius"): st.floats(-1, 0),
    ("solid", "E"): st.floats(-1e12, 0),
    ("solid", "nu"): st.one_of(st.floats(-5, -1), st.floats(0.5, 5, exclude_min=True)),
    ("liquid", "K"): st.floats(-1, 0),
    ("liquid", "V"): st.floats(-1, 0),
    ("liquid", "surface_tension"): st.floats(-1, 0),
    ("liquid", "volume"): st.floats(-1, 0),
    ("liquid", "contact_angle"): st.one_of(st.floats(-90, 0, exclude_max=True), st.floats(90, 400)),
    ("numerics", "tol"): st.one_of(st.floats(-1, 0), st.floats(1, 10)),
    ("numerics", "rings"): st.integers(-5, 0),
    ("numerics", "method"): st.text(string.ascii_lowercase, max_size=6).filter(lambda s: s not in ("bem", "analytic")),
}
_KEY = st.text(string.ascii_letters + "_", min_size=1, max_size=8)


@st.composite
def invalid_scene(draw):
    """A valid base scene with one to three mutations, each of which alone makes it invalid."""
    d = _base(draw(st.sampled_from(["si", "paper"])))
    kinds = draw(st.lists(st.sampled_from(["unknown", "type", "range", "conflict", "drop", "units"]),
                          min_size=1, max_size=3))
    # dropping a section last, so that no later mutation can put a valid one back
    for kind in sorted(kinds, key=lambda k: k == "drop"):
        if kind == "unknown":
            sec = draw(st.sampled_from([s for s in d if isinstance(d[s], dict)] + [""]))
            target = d if sec == "" else d[sec]
            name = draw(_KEY.filter(lambda k: k not in target and k not in SECTIONS
                                    and k not in ("n", "A", "radius", "E", "nu", "reduced_modulus", "K", "V",
                                                  "P0", "Q", "alpha", "gamma", "contact_angle")))
            target[name] = draw(st.one_of(st.integers(), st.text(max_size=4), st.booleans()))
        elif kind == "type":
            sec, key = draw(st.sampled_from([(s, k) for s in ("punch", "solid", "liquid", "load")
                                             if s in d for k in d[s] if k != "profile"]))
            d[sec][key] = draw(_WRONG_TYPE)
        elif kind == "range":
            options = [(s, k) for (s, k) in _OUT_OF_RANGE if s == "numerics" or (s in d and k in d[s])]
            sec, key = draw(st.sampled_from(options))
            d.setdefault(sec, {})[key] = draw(_OUT_OF_RANGE[(sec, key)])
        elif kind == "conflict":
            paper = d["units"] == "paper"
            sec, key, value = draw(st.sampled_from([
                ("load", "alpha" if paper else "contact_radius", 0.1 if paper else 1e-7),
                ("load", "gamma", 0.5),
                ("liquid", "P0" if paper else "laplace_pressure", 0.02 if paper else 3e7),
            ]))
            d[sec][key] = value
        elif kind == "drop":
            d.pop(draw(st.sampled_from(["punch", "liquid", "load"])), None)
        else:
            d["units"] = draw(st.text(max_size=6).filter(lambda u: u not in ("si", "paper")))
    return d


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(scene=invalid_scene())
def test_fuzzed_invalid_scenes_exit_2(capsys, tmp_path, scene):
    path = write(tmp_path, _toml(scene), "fuzz.toml")
    code = main(["solve", path])
    out, err = capsys.readouterr()
    assert code == 2, (scene, out, err)
    assert out == "" and err.startswith("capbem: SceneError: ")


def test_a_plain_solve_loads_no_rough_surface_code():
    # a cold `capbem solve` pays for what it imports: the rough-surface layer brings scipy.interpolate (0.5 s)
    import subprocess
    import sys

    code = ("import sys\nfrom capbem.apps.cli import main\n"
            f"main(['solve', {str(Path(__file__).parents[1] / 'examples' / 'paper_fig2.toml')!r}])\n"
            "print(sorted(m for m in sys.modules if m.startswith(('capbem.rough', 'scipy.interpolate'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
