"""The asperity tables of a run on the executors (issue 15): the tables and forces of a 2-process pool or a Dask
cluster are those of the serial build, bit for bit, and a failing or dying worker is an error, not a wait."""

import os

import numpy as np
import pytest

import capbem
import capbem.api.rough as rough_api
from capbem.apps.cli import main
from capbem.apps.roughout import table_map
from capbem.errors import CapbemError

LIQUID = ('[liquid]\nsurface_tension = 0.072\nrelative_humidity = 0.5\ntemperature = 298.15\n'
          'molar_volume = 1.807e-5\n')
SWEEP = ('[sweep]\nquantity = "relative_humidity"\nrange = [0.3, 0.6]\npoints = 2\nseparation = [-0.5e-9, 2e-9]\n'
         'separation_points = 11\n')


def humidity_scene(path, E, law):
    """Two humidities, one tabulated law: two independent tables (small heights keep them short)."""
    path.write_text(f'units = "si"\n[solid]\nE = {E!r}\nnu = 0.17\n' + LIQUID
                    + '[surface]\nnominal_area = 1e-8\nasperity_radius = 1e-6\nasperity_density = 1e12\n'
                    f'heights = "gaussian"\nheight_std = 0.3e-9\nlaws = ["{law}"]\n' + SWEEP)
    return path


@pytest.fixture
def cache(monkeypatch):
    """An empty table cache for the test (the tables are cached for the life of the process)."""
    fresh = {}
    monkeypatch.setattr(rough_api, "_CACHE", fresh)
    monkeypatch.setattr(rough_api, "_FAMILIES", {})  # a family left by another test would serve these laws
    return fresh


def tables(cache):
    return {key: law.table for key, law in cache.items() if hasattr(law, "table")}


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The reference: the serial build in this process of a two-humidity sweep (two tables), its rows and CSV."""
    folder = tmp_path_factory.mktemp("parallel")
    scene = humidity_scene(folder / "rh.toml", 70e9, "simplified")
    with pytest.MonkeyPatch.context() as mp:
        fresh = {}
        mp.setattr(rough_api, "_CACHE", fresh)
        mp.setattr(rough_api, "_FAMILIES", {})
        rows = capbem.sweep(str(scene)).rows
        assert main(["sweep", str(scene), "-o", str(folder / "serial.csv")]) == 0  # the tables are cached now
        return scene, tables(fresh), rows, (folder / "serial.csv").read_bytes()


def assert_same_tables(ref, got):
    """Every node of every piece identical, and the splines identical on a grid through all pieces."""
    assert ref.keys() == got.keys() and len(ref) == 2
    for key, a in ref.items():
        b = got[key]
        assert len(a.pieces) == len(b.pieces)
        for p, q in zip(a.pieces, b.pieces):
            assert p.branch == q.branch
            for col in "scqab":
                assert np.array_equal(getattr(p, col), getattr(q, col)), (key, p.branch, col)
        c = np.linspace(a.c_lo, a.c_max, 997)
        assert all(np.array_equal(x, y) for x, y in zip(a.evaluate(c), b.evaluate(c)))
        assert (a.error, a.midpoints) == (b.error, b.midpoints)


def test_a_process_pool_builds_the_serial_tables_and_csv(serial, cache, tmp_path):
    # reference: the serial build (the same computation in this process); the CSV (%.17g, exact) the same bytes
    scene, ref, _, csv = serial
    out = tmp_path / "pool.csv"
    assert main(["sweep", str(scene), "-o", str(out), "--workers", "2"]) == 0
    assert_same_tables(ref, tables(cache))
    assert out.read_bytes() == csv


def test_a_dask_cluster_builds_the_serial_tables_and_rows(serial, cache):
    distributed = pytest.importorskip("distributed")
    scene, ref, ref_rows, _ = serial
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as cluster:
        rows = capbem.sweep(str(scene), map_tasks=table_map(scheduler=cluster.scheduler_address)).rows
    assert_same_tables(ref, tables(cache))
    assert rows == ref_rows  # pull-off, its separation, flooded fraction, table error: every float equal


def test_a_table_failing_in_a_worker_is_its_own_error(tmp_path, cache, capsys):
    # a very soft solid (E = 0.1 GPa): C(a) on the contact branch still falls at the end of the table's search,
    # which the table refuses (NoEquilibrium, exit 3); the message names the law and the summit
    scene = humidity_scene(tmp_path / "soft.toml", 1e8, "exact")
    assert main(["sweep", str(scene), "-o", str(tmp_path / "soft.csv"), "--workers", "2"]) == 3
    err = capsys.readouterr().err
    assert "NoEquilibrium: the exact table of the summit of radius 1e-06 m" in err
    assert "very soft solid" in err and "Traceback" not in err
    assert not (tmp_path / "soft.csv").exists()


def _die(context, code):
    os._exit(code)


def test_a_dying_worker_is_an_error_not_a_wait():
    with pytest.raises(CapbemError, match="worker process building the asperity tables died"):
        table_map(workers=2)(_die, None, [(3,), (4,)])


def test_one_worker_builds_here_and_a_scene_without_surface_refuses_workers(tmp_path, capsys):
    assert table_map() is None and table_map(workers=1) is None
    scene = tmp_path / "dry.toml"
    scene.write_text('units = "paper"\n[punch]\nprofile = "power"\nn = 1\n[effects]\nmeniscus = false\n'
                     '[load]\nQ = 0.1\n')
    assert main(["solve", str(scene), "--workers", "2"]) == 2
    assert "--workers/--scheduler" in capsys.readouterr().err
