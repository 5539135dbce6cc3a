"""Regime maps: identical CSVs whatever the executor, resume after an interruption, failures, CLI."""

from collections import Counter
import contextlib
import csv
import os
import shutil
import sys

import pytest

from capbem.api.run import bem_solutions
from capbem.apps.cli import main
from capbem.errors import CapbemError, SceneError
from capbem.apps import mapfile, maps
from capbem.apps.maps import columns, read_map, run_map
from capbem.apps.output import MissingDependency
from capbem.scene.scene import Scene, load_scene


def toml_text(x, y, record, load=True, tol=1e-6):
    def axis(a):
        return "\n".join(f"{k} = {v!r}".replace("'", '"') for k, v in a.items())

    return ('units = "paper"\n[punch]\nprofile = "power"\nn = 1\n[liquid]\nK = 1e-4\nV = 1e-4\n'
            + ("[load]\nQ = 0.0\n" if load else "")
            + f"[numerics]\ntol = {tol!r}\n[map]\nrecord = {list(record)!r}\n".replace("'", '"')
            + f"[map.x]\n{axis(x)}\n[map.y]\n{axis(y)}\n")


ALPHA = {"quantity": "alpha", "range": [0.05, 0.2], "count": 6, "spacing": "log"}
KAX = {"quantity": "K", "range": [5e-5, 2e-4], "count": 5, "spacing": "log"}
RECORD = ["fa_rel_diff", "p0_rel_diff", "fa_over_rigid", "iterations"]


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A 30-point (alpha, K) map and its CSV computed serially."""
    folder = tmp_path_factory.mktemp("map")
    path = folder / "small.toml"
    path.write_text(toml_text(ALPHA, KAX, RECORD, load=False))
    from capbem.scene.scene import load_scene

    scene = load_scene(path)
    ref = folder / "serial.csv"
    res = run_map(scene, ref, workers=1)
    assert res.total == res.computed == 30
    return scene, path, ref


def test_serial_csv_is_complete(small):
    scene, _, ref = small
    header, rows = read_map(ref)
    assert header == columns(scene)
    assert [(int(r["iy"]), int(r["ix"])) for r in rows] == [(j, i) for j in range(5) for i in range(6)]
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) >= 25
    for r in ok:
        assert 0 <= float(r["fa_rel_diff"]) < 1 and int(r["iterations"]) > 0
        assert float(r["fa_over_rigid"]) > 0.5


def test_process_pool_gives_identical_csv(small, tmp_path):
    scene, _, ref = small
    out = tmp_path / "pool.csv"
    run_map(scene, out, workers=2, chunk=7)
    assert out.read_bytes() == ref.read_bytes()


def test_dask_cluster_gives_identical_csv(small, tmp_path):
    distributed = pytest.importorskip("distributed")
    scene, _, ref = small
    out = tmp_path / "dask.csv"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as cluster:
        run_map(scene, out, scheduler=cluster.scheduler_address)
    assert out.read_bytes() == ref.read_bytes()


class Killed(Exception):
    pass


def test_interrupted_then_resumed_equals_whole(small, tmp_path):
    scene, _, ref = small
    out = tmp_path / "part.csv"

    def stop_after_two(written, total):
        if written >= 8:
            raise Killed

    with pytest.raises(Killed):
        run_map(scene, out, workers=1, chunk=4, on_chunk=stop_after_two)
    header, rows = read_map(out)
    assert header == columns(scene) and len(rows) == 8
    assert all(len(r) == len(header) for r in rows)
    with pytest.raises(FileExistsError):
        run_map(scene, out, workers=1)
    res = run_map(scene, out, workers=2, resume=True)
    assert (res.total, res.computed) == (30, 22)
    assert out.read_bytes() == ref.read_bytes()


def test_resume_of_a_file_cut_to_whole_rows(small, tmp_path):
    scene, _, ref = small
    lines = ref.read_text().splitlines(keepends=True)
    out = tmp_path / "cut.csv"
    out.write_text("".join(lines[:1] + lines[1:4] + lines[7:]))  # three points missing in the middle
    res = run_map(scene, out, workers=1, resume=True)
    assert res.computed == 3
    assert out.read_bytes() == ref.read_bytes()
    assert run_map(scene, out, resume=True).computed == 0
    assert out.read_bytes() == ref.read_bytes()


def test_resume_refuses_a_foreign_file(small, tmp_path):
    scene, path, ref = small
    other = Scene.from_dict({**scene.to_dict(), "numerics": {"method": "bem", "tol": 1e-7}})
    out = tmp_path / "foreign.csv"
    shutil.copy(ref, out)
    with pytest.raises(SceneError, match="another scene"):
        run_map(other, out, resume=True)
    rows = list(csv.reader(ref.open()))
    rows[3][2] = "0.123"
    with out.open("w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    with pytest.raises(SceneError, match="line 4"):
        run_map(scene, out, resume=True)



def _extra_cell_on_line_2(text):
    head, first, rest = text.split("\n", 2)
    return f"{head}\n{first},extra\n{rest}"


@pytest.mark.parametrize("damage, words", [
    (lambda text: text + "\n", "line 32 holds a malformed"),  # a blank line: was KeyError 'ix'
    (_extra_cell_on_line_2, "line 2 holds a malformed"),  # was dropped, and the row kept
    (lambda text: "\udcff" + text, "not a map CSV"),  # not UTF-8: was UnicodeDecodeError
])
def test_resume_of_a_damaged_file_is_a_scene_error_naming_it(small, tmp_path, damage, words):
    """Before the fix extra cells on a row were dropped and the row kept; a blank line or a non-UTF-8 file
    crashed with a traceback; and each refusal said "pass --force" even when --force was passed."""
    scene, _, ref = small
    out = tmp_path / "damaged.csv"
    data = damage(ref.read_text()).encode("utf-8", "surrogateescape")
    out.write_bytes(data)
    with pytest.raises(SceneError, match=words) as exc:
        run_map(scene, out, resume=True, force=True)
    assert "--force without --resume" in str(exc.value) and str(out) in str(exc.value)
    assert out.read_bytes() == data  # left as it was


def test_resume_refuses_the_rows_of_an_edited_punch_table(tmp_path):
    """A table punch is named by its file in the scene; rows computed on the old table were resumed as current."""
    from capbem.scene.scene import load_scene

    table = tmp_path / "punch.csv"
    r = [i * 1e-7 for i in range(41)]
    table.write_text("r,f\n" + "".join(f"{x!r},{x * x / 20e-6!r}\n" for x in r))  # a sphere of R = 10 um
    path = tmp_path / "table.toml"
    path.write_text('units = "si"\n[punch]\nprofile = "table"\nfile = "punch.csv"\n[solid]\nE = 70e9\nnu = 0.17\n'
                    '[liquid]\nsurface_tension = 0.072\nvolume = 6e-22\n[load]\nforce = 0.0\n[numerics]\ntol = 1e-6\n'
                    '[map]\nrecord = ["alpha"]\n[map.x]\nquantity = "force"\nrange = [0.0, 0.0]\ncount = 1\n'
                    '[map.y]\nquantity = "volume"\nrange = [6e-22, 6e-22]\ncount = 1\n')
    out = tmp_path / "table.csv"
    run_map(load_scene(path), out, workers=1)
    assert run_map(load_scene(path), out, resume=True).computed == 0  # the same table resumes
    table.write_text("r,f\n" + "".join(f"{x!r},{1.5 * x * x / 20e-6!r}\n" for x in r))
    with pytest.raises(SceneError, match="another scene"):
        run_map(load_scene(path), out, resume=True)


def _rewritten(ref, out, edit):
    """``ref`` copied to ``out`` with ``edit(rows)`` applied to its rows of cells (the header first)."""
    rows = list(csv.reader(ref.open()))
    edit(rows)
    with out.open("w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)


def test_resume_of_the_same_code_keeps_its_rows(small, tmp_path):
    """Every row names the code that computed it; a resume by that code keeps them all."""
    scene, _, ref = small
    header, rows = read_map(ref)
    assert header[-1] == "code" and {r["code"] for r in rows} == {mapfile.code_digest()}
    out = tmp_path / "same.csv"
    shutil.copy(ref, out)
    assert run_map(scene, out, resume=True).computed == 0
    assert out.read_bytes() == ref.read_bytes()


def test_resume_refuses_the_rows_of_other_code(small, tmp_path, monkeypatch):
    """Rows computed by other numerics were resumed as this code's: the version string is never bumped."""
    scene, _, ref = small
    out = tmp_path / "other.csv"
    _rewritten(ref, out, lambda rows: rows[5].__setitem__(-1, "0123456789ab"))
    with pytest.raises(SceneError, match="line 6 holds a point computed by other code") as exc:
        run_map(scene, out, resume=True)
    assert "'0123456789ab'" in str(exc.value) and "--force without --resume" in str(exc.value)
    shutil.copy(ref, out)
    monkeypatch.setattr(mapfile, "code_digest", lambda: "feedfacecafe")  # this capbem's source edited since
    with pytest.raises(SceneError, match="line 2 holds a point computed by other code.*'feedfacecafe'"):
        run_map(scene, out, resume=True)
    assert out.read_bytes() == ref.read_bytes()  # left as it was


def test_resume_refuses_a_file_without_the_code_column(small, tmp_path):
    """A CSV written before rows named their code came from unknown code: refused, not resumed nor a crash."""
    scene, _, ref = small
    out = tmp_path / "old.csv"
    _rewritten(ref, out, lambda rows: [row.pop() for row in rows])
    with pytest.raises(SceneError, match="no code digest.*unknown.*--force without --resume"):
        run_map(scene, out, resume=True)


def test_a_worker_of_other_code_is_refused(small, tmp_path, monkeypatch):
    """A row from a worker of another capbem (a Dask worker, say) must not join this code's rows."""
    scene, _, _ = small
    monkeypatch.setattr(maps, "code_digest", lambda: "feedfacecafe")  # what _task, the worker's side, calls
    with pytest.raises(CapbemError, match="point \\(0, 0\\) was computed by capbem code 'feedfacecafe'"):
        run_map(scene, tmp_path / "mixed.csv", workers=1)


def test_code_digest_reads_the_source_not_its_caches_or_mtimes(tmp_path):
    """An installed and an editable copy of the same source agree; an edit of the numerics changes the digest."""
    import capbem

    package = os.path.dirname(capbem.__file__)
    copy = tmp_path / "capbem"
    shutil.copytree(package, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert mapfile.source_digest(str(copy)) == mapfile.code_digest()
    (copy / "bem" / "__pycache__").mkdir(exist_ok=True)
    (copy / "bem" / "__pycache__" / "kernels.f-1.py311.nbi").write_bytes(b"numba cache")
    (copy / "bem" / "notes.txt").write_text("not source")
    os.utime(copy / "bem" / "kernels.py", (0, 0))
    (copy / "apps" / "cli.py").write_text("# the command line computes no numbers\n")
    assert mapfile.source_digest(str(copy)) == mapfile.code_digest()
    with (copy / "bem" / "kernels.py").open("a") as fh:
        fh.write("\n# edited\n")
    assert mapfile.source_digest(str(copy)) != mapfile.code_digest()


def test_importing_capbem_computes_no_code_digest():
    import subprocess

    code = "import capbem, capbem.apps.maps as m; print(m.code_digest.cache_info().currsize)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout == "0\n"

def test_load_map_records_the_stable_root_and_failures(tmp_path):
    q = {"quantity": "Q", "range": [-8e-4, -5e-4], "count": 2, "spacing": "linear"}
    k = {"quantity": "K", "range": [1e-4, 1e-4], "count": 1, "spacing": "log"}
    path = tmp_path / "load.toml"
    path.write_text(toml_text(q, k, ["alpha", "fa_rel_diff"]))
    from capbem.scene.scene import load_scene

    scene = load_scene(path)
    run_map(scene, tmp_path / "load.csv", workers=1)
    rows = read_map(tmp_path / "load.csv")[1]
    assert rows[0]["status"] == "NoEquilibrium" and "beyond pull-off" in rows[0]["message"]
    assert rows[0]["alpha"] == rows[0]["fa_rel_diff"] == ""
    assert rows[1]["status"] == "ok"
    both = bem_solutions(scene.map_problem(-5e-4, 1e-4))
    assert len(both) == 2 and [s.stable for s in both] == [False, True]
    assert float(rows[1]["alpha"]) == both[1].a


def test_an_approach_map_records_the_stable_equilibrium(tmp_path):
    # examples/afm_force_distance.toml's tip at a spring base of -100 nm: a separated bridge (unstable under
    # the spring) and a contact (stable). Until session 9 the map recorded the first, the bridge, as "ok".
    # Reference: the equilibria of the same problem (bem_solutions) and their stability flags
    text = """units = "si"
[punch]
profile = "power"
n = 1
radius = 20e-9
[solid]
E = 3e9
nu = 0.35
[liquid]
surface_tension = 0.072
relative_humidity = 0.4
temperature = 298.15
molar_volume = 1.807e-5
[load]
approach = -100e-9
spring_stiffness = 0.1
[numerics]
tol = 1e-6
[map]
record = ["alpha", "q"]
[map.x]
quantity = "surface_tension"
range = [0.072, 0.072]
count = 1
[map.y]
quantity = "temperature"
range = [298.15, 298.15]
count = 1
"""
    path = tmp_path / "approach.toml"
    path.write_text(text)
    from capbem.scene.scene import load_scene

    scene = load_scene(path)
    run_map(scene, tmp_path / "approach.csv", workers=1)
    (row,) = read_map(tmp_path / "approach.csv")[1]
    sols = bem_solutions(scene.map_problem(0.072, 298.15))
    assert [s.stable for s in sols] == [False, True] and sols[0].a == 0.0
    assert row["status"] == "ok" and float(row["alpha"]) == pytest.approx(sols[1].a * scene.scaling.length, rel=1e-12)


def _cli(tmp_path, text, *extra):
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return main(["map", str(path), "-o", str(tmp_path / "m.csv"), *extra])


@pytest.mark.parametrize("x, words", [
    ({**ALPHA, "quantity": "E"}, "map.x.quantity"),
    ({**ALPHA, "count": 0}, "map.x.count"),
    ({**ALPHA, "quantity": "Q", "range": [-1e-4, 1e-4]}, "crosses 0"),
    ({**ALPHA, "range": [0.2, 0.2]}, "single point"),
    ({**ALPHA, "count": 1}, "map.x.count = 1 takes one value"),  # [0.05, 0.2] ran at 0.05 alone
])
def test_cli_invalid_map_is_a_scene_error(tmp_path, capsys, x, words):
    assert _cli(tmp_path, toml_text(x, KAX, RECORD)) == 2
    err = capsys.readouterr().err
    assert "SceneError" in err and words in err
    assert not (tmp_path / "m.csv").exists()


def test_a_grid_beyond_the_cap_is_refused_when_the_scene_is_read(tmp_path):
    """1001 x 1000 points (each axis within its own cap of 100000) would be held in memory point by point;
    read as a scene, not run (before the cap the map started on its million points)."""
    x = {**ALPHA, "count": 1001}
    (tmp_path / "big.toml").write_text(toml_text(x, {**KAX, "count": 1000}, RECORD))
    with pytest.raises(SceneError, match=r"1001 \* 1000 = 1001000 points; a map holds at most 1000000") as exc:
        load_scene(tmp_path / "big.toml")
    assert exc.value.key == "map.y"
    (tmp_path / "ok.toml").write_text(toml_text(x, {**KAX, "count": 999}, RECORD))
    assert load_scene(tmp_path / "ok.toml").map.x.count == 1001  # 999999 points: allowed


def test_cli_scene_without_map_and_bad_workers(tmp_path, capsys):
    assert _cli(tmp_path, toml_text(ALPHA, KAX, RECORD).split("[map]")[0]) == 2
    assert "no [map]" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        _cli(tmp_path, toml_text(ALPHA, KAX, RECORD), "--workers", "0")


def test_cli_map_plot_refusal_and_missing_dask(tmp_path, capsys, monkeypatch):
    one = {**ALPHA, "range": [0.1, 0.15], "count": 2}
    k = {**KAX, "count": 1, "range": [1e-4, 1e-4]}
    text = toml_text(one, k, ["fa_rel_diff", "p0_rel_diff"], load=False)
    assert _cli(tmp_path, text, "--plot", str(tmp_path / "m.png"), "--workers", "1") == 0
    out = capsys.readouterr().out
    assert "2 points" in out and (tmp_path / "m.png").stat().st_size > 1000
    assert _cli(tmp_path, text) == 1
    assert "--resume" in capsys.readouterr().err
    assert _cli(tmp_path, text, "--resume", "--plot", str(tmp_path / "m.png")) == 1
    assert _cli(tmp_path, text, "--resume", "--plot", str(tmp_path / "m.png"), "--force") == 0
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert _cli(tmp_path, text, "--force", "--scheduler", "tcp://127.0.0.1:1") == MissingDependency.exit_code
    assert "capbem[cluster]" in capsys.readouterr().err
    assert os.path.exists(tmp_path / "m.csv")


def test_cli_map_plot_onto_its_own_csv_is_refused_before_any_work(tmp_path, capsys, monkeypatch):
    """`capbem map s.toml -o m.csv --plot m.csv` computed the map, wrote the CSV, then saved the PNG over it
    (exit 0, "plot written to m.csv"): the map was lost. sweep and fit refused the same paths already."""
    monkeypatch.setattr("capbem.apps.maps.results", lambda *a, **k: pytest.fail("the map ran"))
    text = toml_text({**ALPHA, "count": 2}, {**KAX, "count": 1, "range": [1e-4, 1e-4]}, ["iterations"])
    assert _cli(tmp_path, text, "--plot", str(tmp_path / "m.csv"), "--workers", "1") == 2
    assert "are the same file" in capsys.readouterr().err
    assert not (tmp_path / "m.csv").exists()


@pytest.mark.parametrize("allowed_failures", [None, 0])
def test_dask_worker_killed_mid_map_loses_no_point(tmp_path, allowed_failures):
    """One of two worker processes is killed (SIGKILL) while it holds map points; the CSV equals a serial run.

    With the scheduler's default allowed failures Dask reschedules the lost points itself; with 0 every
    point that was running on the dead worker comes back as KilledWorker and the executor resubmits it.
    """
    distributed = pytest.importorskip("distributed")
    import dask
    import signal
    import time

    x, y = {**ALPHA, "count": 4}, {**KAX, "count": 3}
    path = tmp_path / "kill.toml"
    path.write_text(toml_text(x, y, RECORD, load=False, tol=1e-9))
    from capbem.scene.scene import load_scene

    scene = load_scene(path)
    ref, out = tmp_path / "serial.csv", tmp_path / "dask.csv"
    run_map(scene, ref, workers=1)
    config = {} if allowed_failures is None else {"distributed.scheduler.allowed-failures": allowed_failures}
    killed = []
    t0 = time.monotonic()
    with dask.config.set(config), distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=50) as cluster:
        # the scheduler runs in this process: read its state rather than open a second client
        pids = {w: ws.pid for w, ws in list(cluster.scheduler.workers.items())}

        def kill_a_busy_worker(written, total):
            if killed:
                return
            busy = [w for w, ws in list(cluster.scheduler.workers.items()) if ws.processing and w in pids]
            assert busy, "no worker holds a point to lose"
            os.kill(pids[busy[0]], signal.SIGKILL)
            killed.append((pids[busy[0]], written))

        res = run_map(scene, out, scheduler=cluster.scheduler_address, chunk=1, on_chunk=kill_a_busy_worker)
    assert killed and killed[0][1] < 12
    with pytest.raises(ProcessLookupError):
        os.kill(killed[0][0], 0)
    assert (res.total, res.computed) == (12, 12)
    assert out.read_bytes() == ref.read_bytes()
    assert time.monotonic() - t0 < 60



@pytest.mark.parametrize("workers", ["2", "1"])
def test_sigterm_mid_map_ends_the_pool_workers_and_keeps_whole_rows(tmp_path, workers):
    """`capbem map` sent SIGTERM (as by `kill` or a batch system's time limit) while its points run.

    Before the fix the main process died at once: with a pool its spawned workers waited on their queue
    forever, holding its stdout (reading it to its end never returned), and serially the finished points not
    yet written were lost. Now it exits 143 with its workers, the finished points written, and the CSV holds
    whole rows of the grid (a resume then completes it, as test_interrupted_then_resumed_equals_whole shows).
    """
    import signal
    import subprocess
    import time

    x, y = {**ALPHA, "count": 20}, {**KAX, "count": 12}
    path, out = tmp_path / "term.toml", tmp_path / "term.csv"
    path.write_text(toml_text(x, y, RECORD, load=False, tol=1e-9))
    cmd = [sys.executable, "-m", "capbem.apps.cli", "map", str(path), "-o", str(out), "--workers", workers]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    try:
        t0 = time.monotonic()
        while proc.poll() is None and time.monotonic() - t0 < 120 and len(read_map(out)[1] if out.exists() else []) < 1:
            time.sleep(0.02)  # until the first chunk of points is written
        assert proc.poll() is None, "the map ended before it could be interrupted"
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=60)  # EOF only once every process holding the pipes has ended
        assert proc.returncode == 128 + signal.SIGTERM
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)  # the orphaned workers, if any
    header, rows = read_map(out)
    assert header == columns(load_scene(path))
    assert 0 < len(rows) < 240 and all(len(r) == len(header) and r["status"] for r in rows)
    assert not [f for f in os.listdir(tmp_path) if f.startswith(".capbem-")]  # no temporary file left


def _sigterm_in_a_finaliser(scene, i):
    """A point whose garbage sends SIGTERM from its __del__, where the handler's SystemExit is swallowed."""
    import signal

    class Finaliser:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGTERM)
            sum(range(1000))  # bytecodes, at which the handler runs: here, inside __del__

    Finaliser()
    return i


def test_a_sigterm_swallowed_in_a_finaliser_still_ends_the_points(monkeypatch):
    """Python only prints "Exception ignored" for an exception raised in __del__: the handler's SystemExit was
    lost there and the map went on to its end, exit 0 (the serial case of the SIGTERM test, once in a while)."""
    from capbem.apps.executors import results

    swallowed = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: swallowed.append(u.exc_type))
    with pytest.raises(SystemExit) as exc:
        list(results(_sigterm_in_a_finaliser, None, [(i,) for i in range(5)], workers=1))
    assert exc.value.code == 143
    assert swallowed == [SystemExit]  # the handler's own exit was lost in __del__, as in the wild


# ------------------------------------------------ axes over any scene quantity, solves per record

KELVIN = {"units": "si", "punch": {"profile": "sphere", "radius": 10e-6}, "solid": {"E": 70e9, "nu": 0.17},
          "liquid": {"surface_tension": 0.072, "relative_humidity": 0.4, "temperature": 298.15,
                     "molar_volume": 1.807e-5},
          "load": {"force": 1e-6}, "numerics": {"tol": 1e-6}}


def kelvin_map(x, y, record=("alpha", "fa")):
    return {**KELVIN, "map": {"x": x, "y": y, "record": list(record)}}


RH = {"quantity": "relative_humidity", "range": [0.2, 0.8], "count": 2}
THETA = {"quantity": "contact_angle", "range": [0.0, 40.0], "count": 2}


def test_map_over_humidity_and_angle_equals_solves_of_the_overridden_scene(tmp_path):
    from capbem.api.run import solve

    scene = Scene.from_dict(kelvin_map(RH, {**THETA, "count": 1, "range": [30.0, 30.0]}, ("alpha", "fa", "p0")))
    run_map(scene, tmp_path / "rh.csv", workers=1)
    header, rows = read_map(tmp_path / "rh.csv")
    assert header[2:4] == ["relative_humidity", "contact_angle"]
    for row, rh in zip(rows, (0.2, 0.8)):
        assert row["status"] == "ok"
        direct = Scene.from_dict({**KELVIN, "liquid": {**KELVIN["liquid"], "relative_humidity": rh,
                                                       "contact_angle": 30.0}})
        sol = solve(direct).to_dict()["solutions"]
        stable = max((s for s in sol if s["stable"] is not False), key=lambda s: s["si"]["a"])
        assert float(row["alpha"]) == pytest.approx(stable["si"]["a"], rel=1e-12)
        assert float(row["fa"]) == pytest.approx(stable["si"]["fa"], rel=1e-12)
        assert float(row["p0"]) == pytest.approx(stable["si"]["p0"], rel=1e-12)
    assert float(rows[0]["p0"]) > float(rows[1]["p0"])  # Kelvin: drier air, larger suction


def test_an_E_axis_changes_the_scaling_of_the_recorded_values(tmp_path):
    from capbem.api.run import solve

    e_axis = {"quantity": "E", "range": [35e9, 70e9], "count": 2}
    scene = Scene.from_dict(kelvin_map(e_axis, {**RH, "count": 1, "range": [0.4, 0.4]}, ("alpha", "q")))
    run_map(scene, tmp_path / "e.csv", workers=1)
    rows = read_map(tmp_path / "e.csv")[1]
    for row, E in zip(rows, (35e9, 70e9)):
        direct = solve(Scene.from_dict({**KELVIN, "solid": {"E": E, "nu": 0.17}})).to_dict()["solutions"]
        a = max(s["si"]["a"] for s in direct if s["stable"] is not False)
        assert float(row["alpha"]) == pytest.approx(a, rel=1e-12)
        assert float(row["q"]) == pytest.approx(1e-6, rel=1e-9)  # the load in newtons, not p* L**2
    assert float(rows[0]["alpha"]) > float(rows[1]["alpha"])  # the softer solid, the larger contact


@pytest.fixture
def solves(monkeypatch):
    """Count the BEM solves by kind: the load solve entry (bem_solutions) and the pull-off trace."""
    import capbem.api.run
    import capbem.equilibrium.continuation

    counts = Counter()
    solve, trace = capbem.api.run.bem_solutions, capbem.equilibrium.continuation.find_pulloff

    def counted_solve(problem, *args, **kwargs):
        counts["exact" if problem.effects.outer_deformation else "simplified"] += 1
        return solve(problem, *args, **kwargs)

    def counted_trace(problem, *args, **kwargs):
        counts["pulloff" if problem.effects.outer_deformation else "simplified pulloff"] += 1
        return trace(problem, *args, **kwargs)

    monkeypatch.setattr(capbem.api.run, "bem_solutions", counted_solve)
    monkeypatch.setattr(capbem.equilibrium.continuation, "find_pulloff", counted_trace)
    return counts


@pytest.mark.parametrize("record, expected", [
    (["alpha", "fa", "fa_over_rigid", "iterations"], {"exact": 4}),
    (["fa", "p0_rel_diff"], {"exact": 4, "simplified": 4}),
    (["pulloff_over_2pik"], {"pulloff": 4}),
])
def test_a_point_runs_only_the_solves_its_records_need(tmp_path, solves, record, expected):
    from capbem.scene.sections import RECORD_QUANTITIES, record_solves

    assert all(set(r.solves) <= {"exact", "simplified", "pulloff"} for r in RECORD_QUANTITIES.values())
    assert {k for k, r in RECORD_QUANTITIES.items() if "simplified" in r.solves} == {
        k for k in RECORD_QUANTITIES if k.endswith("_rel_diff")}
    assert record_solves(record) == set(expected)
    x, y = {**ALPHA, "count": 2}, {**KAX, "count": 2}
    scene = Scene.from_dict({"units": "paper", "punch": {"profile": "power", "n": 1},
                             "liquid": {"K": 1e-4, "V": 1e-4}, "numerics": {"tol": 1e-6},
                             "map": {"x": x if "pulloff_over_2pik" not in record else {**KAX, "count": 2},
                                     "y": y if "pulloff_over_2pik" not in record else
                                     {"quantity": "V", "range": [1e-4, 2e-4], "count": 2},
                                     "record": record}})
    res = run_map(scene, tmp_path / "m.csv", workers=1)
    assert res.computed == 4 and not res.failed
    assert dict(solves) == expected


@pytest.mark.parametrize("x, y, key, words", [
    (RH, {**RH, "range": [0.3, 0.6]}, "map.y", "map.x.quantity"),
    ({**RH, "quantity": "humidity"}, THETA, "map.x.quantity", '"relative_humidity"'),
    ({**RH, "quantity": "K"}, THETA, "map.x.quantity", "surface_tension"),
    ({**RH, "range": [0.5, 1.0]}, THETA, "map.x.range", "(0, 1)"),
    (RH, {**THETA, "range": [0.0, 90.0]}, "map.y.range", "[0, 90)"),
    ({**RH, "quantity": "volume", "range": [1e-22, 1e-21]}, THETA, "map.x.quantity", "Kelvin"),
    ({**RH, "quantity": "n", "range": [1, 2]}, THETA, "map.x.quantity", 'profile = "power"'),
    ({"quantity": "E", "range": [35e9, 70e9], "count": 2}, {"quantity": "reduced_modulus", "range": [5e10, 7e10],
                                                           "count": 2}, "map.y", "reduced_modulus"),
])
def test_bad_quantity_axes_are_scene_errors(x, y, key, words):
    with pytest.raises(SceneError) as info:
        Scene.from_dict(kelvin_map(x, y))
    assert info.value.key == key and key in str(info.value) and words in str(info.value), str(info.value)


def test_points_along_a_load_axis_share_one_curve_and_find_their_own_roots(tmp_path, monkeypatch):
    # the points of one K share the bracketing curve traced to the axis' largest load; a curve traced to a
    # larger load begins with each point's own, so every row equals the one the point computes alone
    import capbem.apps.maps as maps

    q = {"quantity": "Q", "range": [-5e-4, 3e-3], "count": 4, "spacing": "linear"}
    k = {"quantity": "K", "range": [5e-5, 1e-4], "count": 2, "spacing": "log"}
    path = tmp_path / "q.toml"
    path.write_text(toml_text(q, k, ["alpha", "q", "fa_rel_diff", "p0_rel_diff"]))
    from capbem.scene.scene import load_scene

    scene = load_scene(path)
    monkeypatch.setattr(maps, "_SHARED", {})
    run_map(scene, tmp_path / "shared.csv", workers=1)
    assert len(maps._SHARED) == 4  # two K, exact and simplified
    monkeypatch.setattr(maps, "_shared_curve", lambda *args: None)
    run_map(scene, tmp_path / "alone.csv", workers=1)
    shared, alone = (read_map(tmp_path / f)[1] for f in ("shared.csv", "alone.csv"))
    assert shared == alone and sum(r["status"] == "ok" for r in shared) >= 6


@pytest.mark.parametrize("x", [{**KAX, "range": [0.0, 1e-4], "spacing": "linear"}, {**KAX, "quantity": "V", "range": [-1e-4, 1e-4],
                                                                 "spacing": "linear"}])
def test_a_paper_unit_domain_error_gives_no_si_unit(tmp_path, x):
    """K and V are dimensionless in paper units (K = sigma/p*, V = A^(3/(2n-1)) v); the message said "> 0 N/m", "> 0 m**3"."""
    with pytest.raises(SceneError) as info:
        Scene.from_dict({"units": "paper", "punch": {"profile": "power", "n": 1}, "liquid": {"K": 1e-4, "V": 1e-4},
                         "load": {"Q": 0.0}, "map": {"x": x, "y": ALPHA, "record": ["alpha"]}})
    message = str(info.value)
    assert info.value.key == "map.x.range" and message.endswith("(valid is > 0)"), message


@pytest.mark.parametrize("address", ["localhost", "http://localhost:8786"])
def test_a_scheduler_that_is_no_address_is_an_error_naming_it(tmp_path, capsys, address):
    """Dask's ValueError for a malformed address escaped as a traceback."""
    pytest.importorskip("distributed")
    text = toml_text({**ALPHA, "count": 2}, {**KAX, "count": 1, "range": [1e-4, 1e-4]}, ["alpha"], load=False)
    assert _cli(tmp_path, text, "--scheduler", address) == 1
    err = capsys.readouterr().err
    assert f"--scheduler {address!r} is not a Dask scheduler address" in err and "tcp://host:port" in err


def test_ctrl_c_ends_the_map_with_a_note_on_resume_not_a_traceback(tmp_path, capsys, monkeypatch):
    """KeyboardInterrupt escaped `capbem map` as a traceback; the finished points were written, but nothing said so."""
    import capbem.apps.maps as maps

    real, calls = maps.evaluate_point, []

    def interrupted_at_the_fifth(*args):
        calls.append(args)
        if len(calls) == 5:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(maps, "evaluate_point", interrupted_at_the_fifth)
    text = toml_text({**ALPHA, "count": 3}, {**KAX, "count": 2}, ["alpha"], load=False)
    try:
        code = _cli(tmp_path, text, "--workers", "1")
    except KeyboardInterrupt:
        code = "KeyboardInterrupt escaped"
    assert code == 130
    err = capsys.readouterr().err
    assert "interrupted" in err and "--resume" in err and "Traceback" not in err
    header, rows = read_map(tmp_path / "m.csv")
    assert len(rows) == 4 and all(len(r) == len(header) for r in rows)  # the four finished points


def test_solve_of_a_map_scene_without_load_names_capbem_map():
    """It said "a [sweep] scene is run with `capbem sweep`" of a scene that has a [map] and no [sweep]."""
    from capbem.api.run import solve

    q = {"quantity": "Q", "range": [0.0, 1e-3], "count": 2, "spacing": "linear"}
    scene = Scene.from_dict({"units": "paper", "punch": {"profile": "power", "n": 1}, "liquid": {"K": 1e-4, "V": 1e-4},
                             "map": {"x": q, "y": KAX, "record": ["alpha"]}})
    with pytest.raises(SceneError, match="a \\[map\\] scene is run with `capbem map`") as exc:
        solve(scene)
    assert exc.value.key == "load"
