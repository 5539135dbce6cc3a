"""The asperity law over its Kelvin parameter (capbem.rough.family, issue 15): one table for every summit.

References: fresh solves of the reference summit (bridge_at_radius, solve_at_radius) at Kelvin parameters
between the family's nodes, and the 1-D table (capbem.rough.table.build_table) of a physical summit
built directly at its own K, P0 and cos(theta), which the family reaches only through the similarity.
"""

import math

import numpy as np
import pytest

import capbem
import capbem.api.rough as rough_api
from capbem.apps.roughout import TableStore, table_map
from capbem.equilibrium.bridge import bridge_at_radius
from capbem.equilibrium.continuation import solve_at_radius
from capbem.errors import NoEquilibrium
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.rough.family import build_family, kelvin_parameter, reference_problem
from capbem.rough.laws import Summit
from capbem.rough.table import build_table

M_LO, M_HI, C_CAP = 4e-3, 0.04, 0.02  # about 35 % to 80 % RH on the example's silica summit


@pytest.fixture(scope="module", params=[True, False], ids=["exact", "simplified"])
def family(request):
    return build_family(request.param, M_LO, M_HI, C_CAP)


def test_the_measured_error_is_below_the_tolerance(family):
    assert len(family.errors) == len(family.nodes) - 1
    assert 0 < family.error <= 1e-6
    assert (family.m_lo, family.m_hi) == pytest.approx((M_LO, M_HI), rel=1e-12)  # nodes span the range exactly


def test_between_its_nodes_the_family_equals_fresh_solves(family):
    rng = np.random.default_rng(7)
    outer = family.grid.outer_deformation
    for m in np.exp(rng.uniform(math.log(M_LO), math.log(M_HI), 4)):
        problem = reference_problem(float(m), outer)
        table = family.reference_table(float(m))
        bridge, contact = table.pieces
        fresh = [bridge_at_radius(problem, float(b)) for b in rng.uniform(bridge.s[0], bridge.s[-1], 8)]
        fresh += [solve_at_radius(problem, float(a))
                  for a in np.exp(rng.uniform(math.log(1e-3 * bridge.b[-1]), math.log(contact.a[-2]), 8))]
        fresh = [s for s in fresh if s.c <= table.c_max]
        q = table.evaluate(np.array([s.c for s in fresh]))[0]
        ref = np.array([s.q for s in fresh])
        assert np.max(np.abs(q - ref) / np.maximum(np.abs(ref), table.q_scale)) <= 1e-6


def test_a_summit_gets_its_own_table_by_the_similarity(family):
    # the summit has cos(theta) = 0.7 and its own K, P0; the family knows only h_K = 2 K cos / P0 and m
    outer = family.grid.outer_deformation
    K, P0, cos = 1.6e-7, 4.2e-4, 0.7  # about the example's summit at 50 % RH, with another contact angle
    m, l2 = kelvin_parameter(K, P0, cos)
    assert M_LO < m < M_HI
    got = family.table(K, P0, cos)
    direct = build_table(Problem(PowerProfile(1.0), "C", 0.0, K=K, P0=P0, cos_theta=cos,
                                 effects=Effects(outer_deformation=outer), numerics=Numerics(tol=1e-10)),
                         0.5 * l2 * C_CAP)
    # the fold is solved afresh (equal to rounding); the contact's start is interpolated in ln m, as its q is:
    # measured 1e-7 of itself (q is continuous there for exact, so the shift of 6e-12 in C is not seen in q)
    assert got.breaks[0] == pytest.approx(direct.breaks[0], rel=1e-14)
    assert got.breaks[1] == pytest.approx(direct.breaks[1], rel=2e-7)
    assert got.q_scale == pytest.approx(direct.q_scale, rel=1e-9)
    c = np.linspace(max(direct.c_lo, got.c_lo), 0.5 * l2 * C_CAP, 2001)  # the folds differ by rounding
    q1, q2 = got.evaluate(c)[0], direct.evaluate(c)[0]
    # each is within 1e-6 of max(|q|, |q_touch|) of the truth (the error both measure is that of q)
    assert np.max(np.abs(q1 - q2) / np.maximum(np.abs(q2), direct.q_scale)) <= 2e-6


def test_outside_its_range_the_family_refuses(family):
    with pytest.raises(ValueError, match="outside the family"):
        family.reference_table(0.5 * family.m_lo)
    with pytest.raises(ValueError, match="positive and ascending"):
        build_family(True, 0.0, 1e-2, C_CAP)
    with pytest.raises(ValueError, match="positive and ascending"):
        build_family(True, 2e-2, 1e-2, C_CAP)


def test_a_soft_solid_is_a_named_error_not_a_table():
    # m = 0.6: the bridge's approach is not monotone (more stable branches), which neither table follows
    with pytest.raises(NoEquilibrium, match="not monotone"):
        build_family(True, 0.5, 0.7, C_CAP)


@pytest.fixture
def caches(monkeypatch):
    monkeypatch.setattr(rough_api, "_CACHE", {})
    monkeypatch.setattr(rough_api, "_FAMILIES", {})


def summits(p0s):
    return [Summit(1e-6, 72e9, 0.072, 1.0, p0) for p0 in p0s]


def test_several_humidities_share_one_family_and_match_their_own_tables(caches, monkeypatch):
    # p0 = 2 sigma / h_K for h_K = 1.4, 2.0, 2.8 nm on a 1 um summit: m from 0.011 to 0.031; three humidities
    # stand for FAMILY_FROM of them (12: the build is the family's, whatever the count)
    monkeypatch.setattr(rough_api, "FAMILY_FROM", 3)
    needs = [("exact", s, 3e-9) for s in summits([2 * 0.072 / h for h in (1.4e-9, 2.0e-9, 2.8e-9)])]
    laws = rough_api.build_laws(needs)
    families = {id(law.family) for law in laws.values()}
    assert len(families) == 1 and None not in {law.family for law in laws.values()}
    for (name, summit), law in laws.items():
        own = rough_api.make_law(name, summit, 3e-9)
        assert own.family is None
        c = np.linspace(max(law.c_lo, own.c_lo), 3e-9, 501)
        q1, q2 = law.evaluate(c)[0], own.evaluate(c)[0]
        scale = own.table.q_scale * summit.force_unit
        assert np.max(np.abs(q1 - q2) / np.maximum(np.abs(q2), scale)) <= 2e-6
    # fewer than FAMILY_FROM Kelvin parameters: the family while this process holds one that covers them,
    # else a table per summit
    assert all(law.family is not None for law in rough_api.build_laws(needs[:2]).values())
    monkeypatch.setattr(rough_api, "_FAMILIES", {})
    assert all(law.family is None for law in rough_api.build_laws(needs[:2]).values())


@pytest.fixture(scope="module")
def small():
    """The reference for the executors: a small simplified family built here."""
    return build_family(False, 1e-2, 2e-2, 5e-3)


def assert_same_family(a, b):
    assert [n.x for n in a.nodes] == [n.x for n in b.nodes]
    for p, q in zip(a.nodes, b.nodes):
        assert np.array_equal(p.bridge, q.bridge) and np.array_equal(p.contact, q.contact)
    assert a.errors == b.errors and a.midpoints == b.midpoints


def test_a_process_pool_builds_the_serial_family(small):
    assert_same_family(small, build_family(False, 1e-2, 2e-2, 5e-3, map_tasks=table_map(workers=2)))


def test_a_dask_cluster_builds_the_serial_family(small):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as cluster:
        got = build_family(False, 1e-2, 2e-2, 5e-3, map_tasks=table_map(scheduler=cluster.scheduler_address))
    assert_same_family(small, got)


def test_a_family_survives_its_arrays_bit_for_bit(family):
    again = type(family).from_arrays(family.to_arrays())
    assert again.errors == family.errors and again.midpoints == family.midpoints
    for m in (M_LO, 0.0123, M_HI):
        c = np.linspace(family.reference_table(m).c_lo, C_CAP, 301)
        assert all(np.array_equal(u, v) for u, v in zip(again.reference_table(m).evaluate(c),
                                                         family.reference_table(m).evaluate(c)))
    with pytest.raises(ValueError, match="format"):
        type(family).from_arrays(dict(family.to_arrays(), format=np.array(99)))


SCENE = ('units = "si"\n[solid]\nE = 70e9\nnu = 0.17\n[liquid]\nsurface_tension = 0.072\nrelative_humidity = 0.5\n'
         'temperature = 298.15\nmolar_volume = 1.807e-5\n[surface]\nnominal_area = 1e-8\nasperity_radius = 1e-6\n'
         'asperity_density = 1e12\nheights = "gaussian"\nheight_std = 0.3e-9\nlaws = ["simplified"]\n'
         '[sweep]\nseparation = [-0.5e-9, 2e-9]\npoints = 11\n')


def test_tables_kept_in_a_directory_serve_the_next_run(tmp_path, caches, monkeypatch, capsys):
    # one humidity (m = 0.0153): with --tables the law comes from a family, built once over the store's range
    from capbem.apps.cli import main

    monkeypatch.setattr(rough_api, "STORE_RANGE", (1e-2, 2e-2))
    monkeypatch.setattr(rough_api, "STORE_REACH", 5e-3)
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    store = tmp_path / "tables"
    assert main(["sweep", str(scene), "-o", str(tmp_path / "a.csv"), "--tables", str(store)]) == 0
    assert [p.name for p in store.iterdir()] == ["simplified_tol1e-06.npz"]
    monkeypatch.setattr(rough_api, "_FAMILIES", {})

    def no_build(*args, **kwargs):
        raise AssertionError("the stored family covers this run: nothing is built")

    monkeypatch.setattr(rough_api, "build_family", no_build)
    assert main(["sweep", str(scene), "-o", str(tmp_path / "b.csv"), "--tables", str(store)]) == 0
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    # without the store one humidity gets its own table: the same curve within the two tables' errors
    monkeypatch.setattr(rough_api, "_FAMILIES", {})
    own = capbem.sweep(str(scene)).rows[0]
    fam = capbem.sweep(str(scene), store=TableStore(str(store))).rows[0]
    scale = np.max(np.abs(own.force))
    assert np.max(np.abs(fam.force - own.force)) <= 2e-6 * scale


def test_a_broken_store_file_is_named_and_kept(tmp_path, caches, capsys):
    from capbem.apps.cli import main

    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    store = tmp_path / "tables"
    store.mkdir()
    bad = store / "simplified_tol1e-06.npz"
    bad.write_bytes(b"not a zip")
    assert main(["sweep", str(scene), "-o", str(tmp_path / "a.csv"), "--tables", str(store)]) != 0
    assert "simplified_tol1e-06.npz is not a law family" in capsys.readouterr().err
    assert bad.read_bytes() == b"not a zip" and not (tmp_path / "a.csv").exists()


def test_tables_on_a_scene_without_a_surface_are_refused(tmp_path, capsys):
    from capbem.apps.cli import main

    scene = tmp_path / "p.toml"
    scene.write_text('units = "paper"\n[punch]\nprofile = "power"\nn = 1\n[liquid]\nK = 1e-4\nV = 1e-4\n'
                     '[load]\nalpha = 0.1\n')
    assert main(["solve", str(scene), "--tables", str(tmp_path / "t")]) == 2
    assert "this scene has no [surface]" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()


def test_a_humidity_sweep_through_the_family_equals_its_one_humidity_tables(tmp_path, caches, monkeypatch):
    scene = tmp_path / "rh.toml"
    scene.write_text(SCENE.split("[sweep]")[0] + '[sweep]\nquantity = "relative_humidity"\nrange = [0.3, 0.6]\n'
                     'points = 3\nseparation = [-0.5e-9, 2e-9]\nseparation_points = 11\n')
    monkeypatch.setattr(rough_api, "FAMILY_FROM", 3)
    through = capbem.sweep(str(scene)).rows
    assert len(rough_api._FAMILIES) == 1
    monkeypatch.setattr(rough_api, "FAMILY_FROM", 4)
    monkeypatch.setattr(rough_api, "_CACHE", {})
    monkeypatch.setattr(rough_api, "_FAMILIES", {})
    own = capbem.sweep(str(scene)).rows
    for a, b in zip(through, own):
        assert a[:4] == b[:4] and a[5:8] == b[5:8]  # law, RH, h_K, its flag; separation, end flag, flooding
        assert a[4] == pytest.approx(b[4], rel=2e-6)  # the pull-off, within the two tables' errors
