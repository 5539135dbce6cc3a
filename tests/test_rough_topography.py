"""Measured topographies (issue 15): capbem.rough.summits on surfaces whose summits were placed, and the
examples/rough_topography.toml scene through SurfaceTopography (skipped without capbem[topography])."""

from pathlib import Path
import shutil

import numpy as np
import pytest

from capbem.errors import SceneError
from capbem.rough.summits import bin_radii, example_bumps, find_summits, synthetic_topography

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
N, SIZE = 64, 2e-6
STEP = SIZE / N
BUMPS = ((10.5 * STEP, 12.5 * STEP, 20e-9, 1e-6), (40.5 * STEP, 20.5 * STEP, 15e-9, 2e-6),
         (30.5 * STEP, 50.5 * STEP, 25e-9, 0.5e-6))


def _sorted(z, r):
    k = np.argsort(z)
    return z[k], r[k]


def test_unfiltered_summits_are_the_placed_caps():
    # placed: three paraboloid caps z0 - r**2/(2R) centred on grid points; a paraboloid is exactly the fitted
    # quadratic, so heights (plus the removed mean) and radii come back to round-off
    h = synthetic_topography(BUMPS, N, SIZE)
    z, r = _sorted(*find_summits(h, STEP, STEP, lowpass=0.0))
    want = sorted(BUMPS, key=lambda b: b[2])
    assert z + h.mean() == pytest.approx([b[2] for b in want], rel=1e-12)
    assert r == pytest.approx([b[3] for b in want], rel=1e-9)


def test_the_gaussian_low_pass_keeps_the_radii_and_lowers_the_tops_by_s2_over_r():
    # derived: a 2-D Gaussian of std s convolved with -r**2/(2R) gives -(r**2 + 2 s**2)/(2R), the same
    # curvature and a top lower by s**2/R, where the cap is wide against s (cap radius sqrt(2 R z0) >= 141 nm
    # here against 3 s = 94 nm)
    h = synthetic_topography(BUMPS, N, SIZE)
    s = STEP
    z, r = _sorted(*find_summits(h, STEP, STEP, lowpass=s))
    from scipy.ndimage import gaussian_filter

    mean = gaussian_filter(h, s / STEP, mode="nearest").mean()
    want = sorted(BUMPS, key=lambda b: b[2])
    assert z + mean == pytest.approx([b[2] - s * s / b[3] for b in want], rel=2e-3)
    assert r == pytest.approx([b[3] for b in want], rel=1e-3)


def test_a_flat_map_has_no_summits_and_bins_take_the_geometric_mean():
    z, r = find_summits(np.zeros((8, 8)), 1e-8, 1e-8)
    assert z.size == 0 and r.size == 0
    # two classes over [1, 4]: {1, 1.21} and {4}; geometric mean of the first sqrt(1 * 1.21) = 1.1
    assert list(bin_radii([1.0, 1.21, 4.0], 2)) == pytest.approx([1.1, 1.1, 4.0], rel=1e-15)


def test_the_example_file_is_what_the_generator_writes_and_the_scene_runs(tmp_path):
    pytest.importorskip("SurfaceTopography")
    from capbem.rough.summits import read_topography, write_example_topography
    import capbem
    from capbem.scene.scene import load_scene

    h = write_example_topography(tmp_path / "rough_topography.nc")
    shutil.copy(EXAMPLES / "rough_topography.toml", tmp_path)
    back, dx, dy = read_topography(tmp_path / "rough_topography.nc")
    assert np.array_equal(back, h) and dx == pytest.approx(STEP, rel=1e-7) and dy == pytest.approx(STEP, rel=1e-7)
    assert np.array_equal(read_topography(EXAMPLES / "rough_topography.nc")[0], h)
    scene = load_scene(tmp_path / "rough_topography.toml")
    result = capbem.sweep(scene)
    assert result.summits == len(example_bumps()) == 16
    dry = next(r for r in result.rows if r.law == "dry")
    # at zero separation from the mean plane all 16 tops (5 to 20 nm above it) touch: Hertz on each
    assert dry.contacting[0] == 16 and dry.force[0] > 0 and not result.warnings


def _dry_scan_scene(tmp_path, nominal_area):
    """A dry SI scene on the topography file scan.nc in ``tmp_path``, at zero separation."""
    scene = tmp_path / "s.toml"
    scene.write_text(f'units = "si"\n[solid]\nE = 70e9\nnu = 0.17\n[surface]\nnominal_area = {nominal_area}\n'
                     'topography = "scan.nc"\nlaws = ["dry"]\n[effects]\nmeniscus = false\n'
                     '[load]\nseparation = 0.0\n')
    return scene


def test_a_topography_that_fails_to_read_gives_the_readers_message_exit_2(tmp_path):
    pytest.importorskip("SurfaceTopography")
    from capbem.apps.cli import main

    bad = tmp_path / "scan.nc"
    bad.write_text("not a netcdf file\n")
    scene = _dry_scan_scene(tmp_path, 1e-12)
    import capbem

    with pytest.raises(SceneError, match="cannot read the topography") as exc:
        capbem.solve(str(scene))
    assert exc.value.key == "surface.topography"
    assert main(["solve", str(scene)]) == 2


@pytest.mark.parametrize("make, why", [(lambda p: p.mkdir(), "is a directory"), (lambda p: p.write_bytes(b""), "is empty")])
def test_a_topography_that_is_a_directory_or_empty_says_so(tmp_path, make, why):
    """topography = "." read as SurfaceTopography's "file topo not found", and an empty file as "the file
    gives no physical size and no length unit": neither said what was wrong with the file."""
    import capbem

    make(tmp_path / "scan.nc")
    with pytest.raises(SceneError) as exc:
        capbem.solve(str(_dry_scan_scene(tmp_path, 1e-12)))
    assert exc.value.key == "surface.topography" and f"scan.nc': it {why}" in str(exc.value)


def test_undefined_points_of_a_measured_map_are_refused_not_read_as_their_fill_value(tmp_path):
    """A map with undefined (masked) points, as a measurement with dropouts: np.asarray kept the file's fill value
    (1e20 m in a NetCDF) as heights, and the run went on with them; now they are NaN and the scene error says so."""
    st = pytest.importorskip("SurfaceTopography")
    from capbem.rough.summits import read_topography
    import capbem

    h = synthetic_topography(example_bumps(), N, SIZE)
    masked = np.ma.masked_array(h, mask=np.zeros(h.shape, dtype=bool))
    masked.mask[30, 40] = True  # one dropout away from every cap
    st.Topography(masked, (SIZE, SIZE), unit="m").to_netcdf(str(tmp_path / "scan.nc"))
    back = read_topography(tmp_path / "scan.nc")[0]
    assert np.isnan(back[30, 40]) and np.isnan(back).sum() == 1
    assert np.array_equal(np.delete(back.ravel(), 30 * N + 40), np.delete(h.ravel(), 30 * N + 40))
    scene = _dry_scan_scene(tmp_path, 4e-12)
    with pytest.raises(SceneError, match="undefined") as exc:
        capbem.solve(str(scene))
    assert exc.value.key == "surface.topography"


def test_a_height_matrix_without_size_or_unit_is_refused_with_what_to_do(tmp_path):
    """A plain matrix (.npy, text) carries no scan size or unit. SurfaceTopography's own message asked to "provide
    it", which no scene key can; the error now says what the file lacks and how to write one that has it."""
    pytest.importorskip("SurfaceTopography")
    import capbem

    np.save(tmp_path / "scan.npy", synthetic_topography(example_bumps(), N, SIZE))
    scene = tmp_path / "s.toml"
    scene.write_text('units = "si"\n[solid]\nE = 70e9\nnu = 0.17\n[surface]\nnominal_area = 4e-12\n'
                     'topography = "scan.npy"\nlaws = ["dry"]\n[effects]\nmeniscus = false\n'
                     '[load]\nseparation = 0.0\n')
    with pytest.raises(SceneError, match="gives no physical size and no length unit") as exc:
        capbem.solve(str(scene))
    assert exc.value.key == "surface.topography" and "to_netcdf" in str(exc.value)
