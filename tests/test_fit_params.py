"""capbem fit's parameter map (capbem.apps.fitparams): every trial point inside the scene's domain.

n was fitted as x = ln(n / start) with no bound, so a step of the optimiser below n = 0.5 ended
the fit midway with a SceneError. The domains below are the scene's (SCENE_QUANTITIES, from
capbem/scene/axes.py and punch.N_MAX); the scene itself (with_values) is the judge of each value.
"""

import math

import numpy as np
import pytest

import capbem
from capbem.apps.fit import fit_model, fit_scene, fit_summary, parameters_for
from capbem.apps.fitdata import FitData
from capbem.apps.fitmodels import curve_model
from capbem.errors import SceneError
from capbem.scene.axes import scene_quantity

PAPER = """units = "paper"
[punch]
profile = "power"
n = {n}
[liquid]
K = 1e-4
V = 1e-4
contact_angle = {theta}
[sweep]
C = [-0.03, 0.005]
points = 20
formation = "bridge"
"""


def _scene(tmp_path, n=1, theta=30):
    p = tmp_path / "p.toml"
    p.write_text(PAPER.format(n=n, theta=theta))
    return capbem.load_scene(p)


def _data(x, y):
    return FitData("curve", np.asarray(x, float), np.asarray(y, float), ("approach",) * len(x), "synthetic")


X = np.linspace(0.2, 3.0, 15)


def _profile_model(scene, seen):
    """The punch profile f = rho**(2 n) (A = 1, closed form) at X; the scene judges each n first."""
    def predict(v):
        seen.append(v["n"])
        scene.with_values({"n": v["n"]}, blame="--fit")  # SceneError outside (0.5, N_MAX]
        return X ** (2 * v["n"]) + v.get("baseline", 0.0)
    return predict


@pytest.mark.parametrize("name", ["n", "contact_angle", "V", "K"])
def test_the_map_sends_every_x_inside_the_domain(tmp_path, name):
    scene = _scene(tmp_path)
    (p,) = parameters_for(scene, _data(X, X), [name])
    q = scene_quantity(name)
    xs = [-1e6, -800.0, -40.0, -1.0, 0.0, 1e-4, 1.0, 40.0, 700.0]
    if q.hi is not None:
        xs += [800.0, 1e6]  # an upper bound keeps the map finite; a positive quantity overflows there
    values = [p.value(x) for x in xs]
    for x, v in zip(xs, values):
        assert q.contains(v) and (q.lo is None or v > q.lo) and (q.hi is None or v < q.hi), (x, v)
        scene.with_values({name: v}, blame="--fit")  # the scene accepts it
    assert all(a <= b for a, b in zip(values, values[1:]))
    assert p.value(0.0) == pytest.approx(p.start, rel=1e-14)
    for x in (-3.0, 0.5, 2.0):
        assert p.x_of(p.value(x)) == pytest.approx(x, rel=1e-9, abs=1e-12)


def test_a_start_on_a_closed_end_is_refused(tmp_path):
    """contact_angle = 0 is in the domain [0, 90), but the map only reaches its inside."""
    scene = _scene(tmp_path, theta=0)
    with pytest.raises(SceneError, match=r"contact_angle starts at 0.*\[0, 90\)") as exc:
        parameters_for(scene, _data(X, X), ["contact_angle"])
    assert exc.value.key == "--fit"


def test_a_fit_asking_for_n_below_its_domain_ends_at_the_edge(tmp_path):
    """Data of n = 0.4 (a profile the scene refuses) from the start n = 1: the optimiser steps
    toward n < 0.5; before the map that was a SceneError midway ('--fit holds 0.418...')."""
    scene, seen = _scene(tmp_path), []
    data = _data(X, X ** 0.8)
    res = fit_model(_profile_model(scene, seen), data, parameters_for(scene, data, ["n"]))
    assert all(v > 0.5 for v in seen) and min(seen) < 0.5 + 1e-6  # it went to the edge, never past it
    p = res["parameters"]["n"]
    assert p["at_edge"] and not p["identifiable"] and p["stderr"] is None
    assert p["value"] == pytest.approx(0.5, abs=1e-6)
    line = fit_summary({**res, "comparisons": {}}, si=False)[0]
    assert "unidentifiable, at the edge of its domain (0.5, 100]" in line


def test_the_stderr_of_a_mapped_parameter_is_in_its_own_units(tmp_path):
    """n (logistic map) and the baseline fitted to noisy f = rho**(2 n) at n = 0.6. Reference: the
    linearised covariance s**2 (J^T J)^-1 with J the central difference of the model in n and the
    baseline themselves (not in x), at the fitted values; s**2 = RSS / (m - 2). Reporting sigma_x
    instead would be off by the map's slope, ~(n - 0.5) = 0.1."""
    scene, seen = _scene(tmp_path), []
    rng = np.random.default_rng(5)
    data = _data(X, X ** 1.2 + rng.normal(0.0, 0.02, X.size))
    model = _profile_model(scene, seen)
    res = fit_model(model, data, parameters_for(scene, data, ["n", "baseline"]))
    n, b = res["parameters"]["n"]["value"], res["parameters"]["baseline"]["value"]
    assert 0.55 < n < 0.65
    h = 1e-6
    J = np.column_stack([(model({"n": n + h, "baseline": b}) - model({"n": n - h, "baseline": b})) / (2 * h),
                         np.ones_like(X)])
    r = model({"n": n, "baseline": b}) - data.y
    cov = (r @ r) / (X.size - 2) * np.linalg.inv(J.T @ J)
    assert res["parameters"]["n"]["stderr"] == pytest.approx(math.sqrt(cov[0, 0]), rel=1e-3)
    assert res["parameters"]["baseline"]["stderr"] == pytest.approx(math.sqrt(cov[1, 1]), rel=1e-3)


@pytest.mark.slow
def test_a_bem_fit_asking_for_n_below_its_domain_ends_at_the_edge(tmp_path):
    """capbem's own BEM curve, extrapolated past n = 0.501 away from n = 0.52 (y(0.501) + 2 (y(0.501)
    - y(0.52)), data that ask for n < 0.5), fitted from n = 1 (~16 s). Before the map: SceneError
    '--fit holds 0.482..., outside the domain of n'."""
    scene = _scene(tmp_path)
    xb = np.linspace(-0.025, 0.004, 20)
    model = curve_model(scene, _data(xb, np.zeros_like(xb)), 1e-7)
    y1, y2 = model({"n": 0.501}), model({"n": 0.52})
    res = fit_scene(scene, _data(xb, y1 + 2 * (y1 - y2)), ["n"], fix=("offset", "baseline"), comparisons=False)
    p = res["parameters"]["n"]
    assert p["at_edge"] and p["stderr"] is None and p["value"] == pytest.approx(0.5, abs=1e-6)
