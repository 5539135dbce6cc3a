"""capbem fit on AFM files (issue 17): files that afmformats itself writes (its tab and HDF5 exports).

afmformats (the optional extra capbem[afm]) writes a force-distance curve with
AFMForceDistance.export_data; capbem reads it back through afmformats.load_data. The references
are the columns the test wrote (the conversion rule of capbem.apps.fitdata.read_afm: approach =
-(height - min height), segment 0 = approach, 1 = retract) and, end to end, the parameters the
BEM data were made with (noise-free recovery, as tests/test_fit.py).
"""

import json

import numpy as np
import pytest

import capbem
from capbem.apps.cli import main
from capbem.apps.fitdata import FitData, read_data
from capbem.apps.fitmodels import curve_model

from test_fit import SCENE, TRUTH_BEM, XB

afmformats = pytest.importorskip("afmformats")
from afmformats.mod_force_distance import AFMForceDistance  # noqa: E402

TOP = 5e-6  # m: the piezo height at the data's approach c = 0 (plus the rows' approach below)


def _write(path, height, force, segment):
    """An afmformats force-distance file at ``path`` (.tab or .h5), written by afmformats itself."""
    data = {"force": np.asarray(force, float), "height (measured)": np.asarray(height, float),
            "segment": np.asarray(segment, np.uint8)}
    fd = AFMForceDistance(data, {"path": str(path), "enum": 0, "imaging mode": "force-distance"})
    fd.export_data(path, fmt="tab" if path.suffix == ".tab" else "hdf5")


@pytest.mark.parametrize("suffix, rel", [(".tab", 5e-8), (".h5", 0.0)])  # tab: "{:.8g}", HDF5: float64
def test_afm_columns_become_approach_force_and_direction(tmp_path, suffix, rel):
    z = np.concatenate([np.linspace(2.0e-6, 1.0e-6, 7), np.linspace(1.0e-6, 2.0e-6, 5)])
    f = np.concatenate([np.linspace(0.0, -3e-9, 7), np.linspace(-4e-9, 0.0, 5)])
    path = tmp_path / f"curve{suffix}"
    _write(path, z, f, [0] * 7 + [1] * 5)
    data = read_data(path)
    assert data.kind == "curve" and data.source == str(path)
    assert data.direction == ("approach",) * 7 + ("retract",) * 5
    np.testing.assert_allclose(data.x, -(z - z.min()), rtol=0, atol=2 * rel * np.max(np.abs(z)))
    np.testing.assert_allclose(data.y, f, rtol=0, atol=rel * np.max(np.abs(f)))


def test_jittered_heights_are_sorted_per_segment(tmp_path):
    """Measured heights jitter: the rows are kept, sorted into approach (rising) then retract (falling)."""
    z = np.array([2.0, 1.8, 1.85, 1.5, 1.2, 1.3, 1.7, 1.65]) * 1e-6
    f = np.arange(8.0) * -1e-10
    path = tmp_path / "jitter.h5"
    _write(path, z, f, [0, 0, 0, 0, 1, 1, 1, 1])
    data = read_data(path)
    c, d = data.x, np.array(data.direction)
    assert np.all(np.diff(c[d == "approach"]) >= 0) and np.all(np.diff(c[d == "retract"]) <= 0)
    assert sorted(zip(c.tolist(), data.y.tolist())) == sorted(zip((-(z - z.min())).tolist(), f.tolist()))


@pytest.mark.parametrize("column, row", [("force", 3), ("height (measured)", 0), ("force", 11)])
def test_a_nan_in_an_afm_file_is_refused_naming_the_row_and_column(tmp_path, capsys, column, row):
    """A NaN row was dropped without a word (the CSV reader refuses one). afmformats' readers give no
    NaN padding (its AFM Workshop reader drops a whole column with a NaN), so a NaN inside or at
    either end is refused alike: exit 2, the file, the row and the column named."""
    z = np.concatenate([np.linspace(2.0e-6, 1.0e-6, 7), np.linspace(1.0e-6, 2.0e-6, 5)])
    cols = {"height (measured)": z, "force": np.concatenate([np.linspace(0.0, -3e-9, 7), np.linspace(-4e-9, 0.0, 5)])}
    cols[column][row] = np.nan
    path = tmp_path / "curve.h5"
    _write(path, cols["height (measured)"], cols["force"], [0] * 7 + [1] * 5)
    s = tmp_path / "s.toml"
    s.write_text(SCENE)
    assert main(["fit", str(s), str(path), "--fit", "volume", "--no-comparisons"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and f"row {row}" in err and f"column {column!r} holds nan" in err, err


# The AFM Workshop text layout, as afmformats' reader documents it (fmt_workshop/ws_single.py)
WORKSHOP_HEADER = """Force-Distance Curve
File Format:    3

Date:    Wednesday, August 1, 2018
Time:    1:07:47 PM
Mode:    Single
Point:    1
X, um:    27.250000
Y, um:    27.250000

Extend Z-Sense(nm),Extend Force(nN),Retract Z-Sense(nm),Retract Force(nN)
"""


def test_an_instrument_csv_goes_to_afmformats(tmp_path):
    """A .csv whose header is not capbem's (here AFM Workshop's) is read by afmformats: approach =
    Z-Sense - max Z-Sense (afmformats takes height = -Z-Sense), forces in nN, extend then retract."""
    z = np.linspace(13000.0, 13100.0, 6)  # nm, extending towards the sample
    fe, fr = np.linspace(0.0, -5.0, 6), np.linspace(-6.0, 0.0, 6)  # nN
    rows = "".join(f"{a:.4f},{b:.4f},{c:.4f},{d:.4f}\n" for a, b, c, d in zip(z, fe, z[::-1], fr))
    path = tmp_path / "curve.csv"
    path.write_text(WORKSHOP_HEADER + rows)
    data = read_data(path)
    assert data.direction == ("approach",) * 6 + ("retract",) * 6
    np.testing.assert_allclose(data.x, 1e-9 * (np.concatenate([z, z[::-1]]) - z.max()), rtol=0, atol=1e-18)
    np.testing.assert_allclose(data.y, 1e-9 * np.concatenate([fe, fr]), rtol=1e-12)


def test_a_foreign_csv_afmformats_cannot_read_names_both(tmp_path, capsys):
    """Neither capbem's header nor an AFM file: exit 2, the header's line and afmformats' reason, no traceback."""
    d, s = tmp_path / "d.csv", tmp_path / "s.toml"
    d.write_text("foo,bar\n0,1\n")
    s.write_text(SCENE)
    assert main(["fit", str(s), str(d), "--fit", "volume"]) == 2
    err = capsys.readouterr().err
    assert "line 1" in err and "afmformats cannot read" in err and "Traceback" not in err


@pytest.mark.slow
def test_fit_of_an_afm_file_recovers_the_bem_parameters(tmp_path, capsys):
    """capbem's own BEM approach and retract curve, written as an AFM file: capbem fit returns its
    parameters to 1e-6, and the contact point moved by the reader's zero (the deepest height)."""
    s = tmp_path / "s.toml"
    s.write_text(SCENE)
    scene = capbem.load_scene(s)
    x = np.concatenate([XB, XB[::-1]])
    dirs = ("approach",) * XB.size + ("retract",) * XB.size
    force = curve_model(scene, FitData("curve", x, np.zeros_like(x), dirs, "grid"), 1e-7)(TRUTH_BEM)
    path = tmp_path / "curve.h5"
    _write(path, TOP - x, force, [0] * XB.size + [1] * XB.size)
    out = tmp_path / "fit.json"
    assert main(["fit", str(s), str(path), "--fit", "reduced_modulus,volume", "--no-comparisons", "-o", str(out)]) == 0
    got = json.loads(out.read_text())["parameters"]
    truth = {**TRUTH_BEM, "offset": TRUTH_BEM["offset"] - XB.max()}  # the reader puts c = 0 at the deepest row
    for n, v in truth.items():
        assert got[n]["value"] == pytest.approx(v, rel=1e-6), n
