"""A measured (noisy) table profile: the smoothing fit of [punch] smoothing = sigma against exact interpolation.

The synthetic tip is a paraboloid f = r**2 / (2R), R = 20 nm, tabulated on [0, 20 nm] with Gaussian noise
of RMS sigma added to the heights (f(0) = 0 kept). A dry contact pressed with 0.5 uN on E* = 72 GPa has a
contact radius of about 4.7 nm; the noise-free table gives the reference.
"""

import math

import numpy as np
import pytest

from capbem.api.run import solve
from capbem.errors import SceneError
from capbem.model.profiles import TableFitError, TableProfile
from capbem.scene.scene import Scene

R, R_MAX = 20e-9, 20e-9


def paraboloid(n):
    r = np.linspace(0.0, R_MAX, n)
    return r, r * r / (2 * R)


def noisy(n, sigma, seed):
    r, f = paraboloid(n)
    f = f + sigma * np.random.default_rng(seed).standard_normal(n)
    f[0] = 0.0
    return r, f


def write(path, r, f):
    path.write_text("# synthetic AFM tip\nr,f\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(r, f)))
    return path


def scene(path, smoothing=None, numerics=None, **punch):
    p = {"profile": "table", "file": str(path), **punch}
    if smoothing is not None:
        p["smoothing"] = smoothing
    return Scene.from_dict({"units": "si", "punch": p, "solid": {"reduced_modulus": 72e9},
                            "effects": {"meniscus": False}, "load": {"force": 5e-7},
                            "numerics": numerics or {"tol": 1e-4, "degree": 8}})


def contact_radius(s):
    return solve(s).solutions[0].a


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    path = write(tmp_path_factory.mktemp("clean") / "clean.csv", *paraboloid(81))
    return contact_radius(scene(path))


def test_exact_interpolation_stays_the_default(tmp_path):
    s = scene(write(tmp_path / "t.csv", *paraboloid(41)))
    assert s.input_profile.smoothing is None and s.input_profile.fit_rms == 0.0
    assert s.to_dict()["punch"] == {"profile": "table", "file": str(tmp_path / "t.csv")}
    r, f = paraboloid(41)
    # at its nodes the interpolant gives the table back to rounding of the spline's evaluation (scipy 1.17
    # returns 1e-28 rather than 0 at the apex), so relative to the profile's scale
    assert np.allclose(s.input_profile(r), f, rtol=1e-12, atol=1e-14 * np.max(np.abs(f)))


def test_a_dense_noisy_table_is_rejected_exactly_and_solved_smoothed(tmp_path, clean):
    """201 rows, noise 1e-11 m (0.1 % of the 10 nm rim height): the heights are not monotone."""
    sigma = 1e-11
    worst = 0.0
    for seed in range(3):
        path = write(tmp_path / f"n{seed}.csv", *noisy(201, sigma, seed))
        with pytest.raises(SceneError, match=r"punch\.file.*monotone"):
            scene(path)
        s = scene(path, sigma)
        p = s.input_profile
        assert 0.9 * sigma < p.fit_rms < 1.5 * sigma  # measured 1.001-1.006 sigma
        assert float(p(0.0)) == pytest.approx(0.0, abs=1e-25) and p.derivative(0.0) == pytest.approx(0, abs=1e-12)
        assert np.all(np.diff(p(np.linspace(0, R_MAX, 4000))) >= -1e-25)
        echo = s.to_dict()["punch"]
        assert echo["smoothing"] == sigma and echo["fit_rms"] == p.fit_rms
        again = Scene.from_dict(s.to_dict())
        assert again.input_profile.fit_rms == p.fit_rms and again.to_dict() == s.to_dict()
        worst = max(worst, abs(contact_radius(s) / clean - 1))
    assert worst < 5e-3  # measured 1.6e-3


def test_smoothing_beats_exact_interpolation_over_an_ensemble(tmp_path, clean):
    """81 rows, noise 3e-13 m: exact interpolation is mostly accepted; the smoothed profiles' contact
    radii are closer to the noise-free one (RMS over the seeds where both solve)."""
    sigma, exact, smooth = 3e-13, [], []
    for seed in range(8):
        path = write(tmp_path / f"e{seed}.csv", *noisy(81, sigma, seed))
        try:
            e = contact_radius(scene(path))
        except SceneError:
            continue  # the interpolant through the noise is not monotone
        exact.append(e / clean - 1)
        smooth.append(contact_radius(scene(path, sigma)) / clean - 1)
    assert len(exact) >= 5
    rms = lambda v: math.sqrt(np.mean(np.square(v)))
    assert rms(smooth) < 0.75 * rms(exact)  # measured 2.6e-4 against 5.9e-4


def test_the_fit_scales_with_the_length_unit(tmp_path):
    r, f = noisy(101, 1e-11, 4)
    p = TableProfile(tuple(r), tuple(f), 1e-11)
    L = 2e-8
    q = p.scaled(L)
    rho = np.linspace(0, 1, 57)
    assert np.allclose(q(rho), p(L * rho) / L, rtol=1e-9, atol=1e-12)
    assert q.fit_rms == pytest.approx(p.fit_rms / L, rel=1e-9)


@pytest.mark.parametrize("make, smoothing, words", [
    (lambda: paraboloid(41), 1e-6, "flatten the whole profile"),
    (lambda: paraboloid(41), -1e-12, "punch.smoothing"),
    # a real dip of 1 nm at r = 10-12 nm survives smoothing at 1 pm noise
    (lambda: (paraboloid(41)[0], paraboloid(41)[1] - 1e-9 * ((paraboloid(41)[0] > 10e-9) &
                                                             (paraboloid(41)[0] < 12e-9))), 1e-12, "not monotone"),
    # 201 heights offset by 1 nm from the apex row: the fit misses f(0) = 0 by far more than 5 sigma
    (lambda: (paraboloid(201)[0], paraboloid(201)[1] + 1e-9 * (paraboloid(201)[0] > 0)), 1e-10, "apex"),
])
def test_a_bad_fit_is_a_scene_error_on_punch_smoothing(tmp_path, make, smoothing, words):
    path = write(tmp_path / "bad.csv", *make())
    with pytest.raises(SceneError, match="punch.smoothing") as info:
        scene(path, smoothing)
    assert words in str(info.value)


def test_fit_rms_is_an_echo_only_key(tmp_path):
    path = write(tmp_path / "t.csv", *paraboloid(41))
    with pytest.raises(SceneError, match="punch.fit_rms"):
        scene(path, fit_rms=1e-12)
    assert scene(path, 1e-12, fit_rms=123.0).input_profile.fit_rms < 1e-11


def test_table_fit_errors_are_value_errors():
    r, f = paraboloid(41)
    with pytest.raises(TableFitError):
        TableProfile(tuple(r), tuple(f), 1e-6)
    assert issubclass(TableFitError, ValueError)


def test_paper_units_smoothing(tmp_path):
    """In paper units smoothing is in units of L; f = rho**2 (R = 1/2) with noise 1e-3 on [0, 1]."""
    rho = np.linspace(0.0, 1.0, 81)
    f = rho ** 2 + 1e-3 * np.random.default_rng(1).standard_normal(81)
    f[0] = 0.0
    s = Scene.from_dict({"units": "paper", "punch": {"profile": "table", "file": str(write(tmp_path / "p.csv", rho, f)),
                                                     "smoothing": 1e-3},
                         "effects": {"meniscus": False}, "load": {"alpha": 0.2},
                         "numerics": {"tol": 1e-4, "degree": 8}})
    assert s.profile.fit_rms == pytest.approx(1e-3, rel=0.3)
    # Hertz in paper units: Q = 4 alpha**3 / (3 pi R) with R = 1/2
    assert solve(s).solutions[0].q == pytest.approx(8 * 0.2 ** 3 / (3 * math.pi), rel=2e-2)
