"""`capbem figures` on a reduced point count: every file written, and the plotted data are the solver's."""

import os

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from capbem.apps import figdata as fd
from capbem.series import equilibria as analytic
from capbem.apps.cli import main
from capbem.apps.plots.figures import FIGURES
from capbem.equilibrium.ladder import initial_state, solve_at

POINTS = 6


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    folder = tmp_path_factory.mktemp("figures")
    assert main(["figures", "--out", str(folder), "--points", str(POINTS), "--quiet"]) == 0
    return folder


def test_every_figure_is_written(out):
    for name in FIGURES:
        path = out / f"{name}.png"
        assert path.stat().st_size > 10_000, name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [f for f in os.listdir(out) if f.startswith(".capbem-")]


def test_existing_files_are_kept_without_force(out, capsys):
    before = (out / "fig2.png").stat().st_mtime_ns
    assert main(["figures", "--out", str(out), "--points", str(POINTS), "--quiet"]) == 1
    assert "--force" in capsys.readouterr().err
    assert (out / "fig2.png").stat().st_mtime_ns == before


@pytest.mark.parametrize("name, key, index", [("fig4", None, 0), ("fig6", "b", 1)])
def test_plotted_curves_are_the_solvers(out, name, key, index):
    data = fd.figure_data(name, POINTS)  # the cached objects the figure drew
    block = data if key is None else data[key]
    for curve in block["curves"][index][1]:
        for i in (1, curve.ipull, curve.alpha.size - 2):
            prob = fd.figure_problem(curve.n, curve.K, curve.V, curve.approach, value=float(curve.alpha[i]))
            sol = solve_at(prob, initial_state(prob, prob.value), check=False, stability=False)
            scale = abs(sol.state.response.q_dry) + abs(sol.p0 * sol.state.response.q_p)
            assert abs(curve.Q[i] - sol.q) <= 1e-6 * scale
            assert curve.P0[i] == pytest.approx(sol.p0, rel=1e-6)
            assert curve.Fa[i] == pytest.approx(sol.fa, rel=1e-6)
            ref = analytic.solve_alpha(curve.alpha[i], curve.n, curve.K, curve.V, curve.approach)
            assert abs(curve.Q[i] - ref.Q) <= 1e-5 * scale
            assert curve.P0[i] == pytest.approx(ref.P0, rel=1e-5)
        assert curve.Q[curve.ipull] == pytest.approx(curve.series_pull.Q, rel=1e-5)
        assert not curve.stable[: curve.ipull].any() and curve.stable[curve.ipull:].all()


def test_plotted_fields_are_the_series(out):
    for n in fd.FIG2["ns"]:
        for eq in fd.figure_data("fig2", POINTS)[n]:
            assert eq.alpha == pytest.approx(eq.series.alpha, rel=1e-6)
            off_step = np.abs(eq.rho_p - eq.beta / eq.alpha) > 1e-6  # the pressure jumps at rho = delta
            P, P_series = eq.P[off_step], eq.P_series[off_step]
            assert np.max(np.abs(P - P_series)) <= 1e-4 * np.max(np.abs(P_series))
            assert np.max(np.abs(eq.P_dry - eq.P_dry_series)) <= 1e-4 * np.max(np.abs(eq.P_dry_series))
            assert np.max(np.abs(eq.U - eq.U_series)) <= 1e-4 * np.max(np.abs(eq.U_series))


@pytest.mark.parametrize("points", ["0", "-5"])
def test_points_must_be_a_positive_integer(tmp_path, capsys, points):
    """--points 0 drew the figures with the default 60 and -5 with the floor of 3: both are refused now."""
    with pytest.raises(SystemExit) as exc:
        main(["figures", "--out", str(tmp_path / "f"), "--points", points, "--quiet"])
    assert exc.value.code == 2
    assert "--points" in capsys.readouterr().err and not (tmp_path / "f").exists()


def test_render_refuses_a_non_positive_point_count(tmp_path):
    from capbem.apps.plots.figures import render

    with pytest.raises(ValueError, match="points = 0"):
        render(str(tmp_path / "f"), points=0)
