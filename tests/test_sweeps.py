"""Sweeps at scale: the fused trim + linearisation batch against the single-point solver,
the same table from every executor (this process, a process pool, a local Dask cluster),
stores (resume, refusal, exports) and the chunked linearisation of a table."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import sqlite3

import numpy as np
import pytest

from trimopt import linearize, load_model, trim
from trimopt.errors import InputError, SolverError
from trimopt.steady import engine
from trimopt.sweeps.grid import make_grid
from trimopt.linear.sweep import run_sweep
from trimopt.sweeps.store import SweepStore


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("TRIMOPT_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


@pytest.fixture(scope="module")
def model():
    return load_model("aerosonde")


def _grid(model, n_speed=12):
    return make_grid(np.linspace(18, 40, n_speed), [0.0, 1500.0, 3000.0],
                     flap=np.radians([-10.0, 0.0, 10.0]), mass=[9.0, 13.0], model=model)


def _single(model, cond):
    return trim(model, float(cond["speed"]), float(cond["altitude"]),
                gamma=float(cond["gamma"]), flap=float(cond["flap"]), mass=float(cond["mass"]),
                raise_on_failure=False)


def test_batch_equals_single_point_solver(model):
    grid = _grid(model)
    sw = run_sweep(model, grid, chunk_size=50)
    t, lin = sw.table, sw.linear
    assert t.shape == grid.shape and t.n == grid.size
    ok = t.status == "converged"
    assert ok.sum() > 0.8 * t.n  # the grid's corners need more than 25 deg of elevator
    rng = np.random.default_rng(1)
    for i in rng.choice(t.n, 25, replace=False):
        cond = {k: t.conditions[k][i] for k in ("speed", "altitude", "gamma", "flap", "mass")}
        r = _single(model, cond)
        assert r.status == t.status[i]
        np.testing.assert_allclose(t.x[i], r.x, rtol=0, atol=1e-9)
        np.testing.assert_allclose(t.u[i], r.u, rtol=0, atol=1e-9)
        if r.ok:
            ref = linearize(model, r)
            for name in "ABCD":
                M, R = getattr(lin, name)[i], getattr(ref, name)
                assert np.max(np.abs(M - R)) <= 1e-9 * max(1.0, np.max(np.abs(R)))
        else:
            assert np.isnan(lin.A[i]).all()


def test_failed_points_fall_back_to_single_point_solver(model, monkeypatch):
    # one fused Newton step leaves almost every point unconverged: all of them must then
    # come from trimopt.trim and agree with it
    monkeypatch.setattr(engine, "NEWTON_STEPS", 1)
    grid = make_grid(np.linspace(20, 36, 9), [0.0, 2000.0], model=model)
    sw = run_sweep(model, grid, chunk_size=8)
    assert sw.fallback > 0.8 * grid.size
    for i in range(grid.size):
        cond = {k: sw.table.conditions[k][i] for k in ("speed", "altitude", "gamma", "flap",
                                                         "mass")}
        r = _single(model, cond)
        assert sw.table.status[i] == r.status
        np.testing.assert_allclose(sw.table.x[i], r.x, rtol=0, atol=1e-9)
        np.testing.assert_allclose(sw.linear.A[i], linearize(model, r).A, rtol=1e-9,
                                   atol=1e-9)


def test_trim_table_chunked_equals_trim_table(model):
    from trimopt.steady.tables import trim_table

    axes = dict(speed=np.linspace(18, 40, 12), altitude=[0.0, 3000.0],
                flap=np.radians([-10.0, 0.0, 10.0]))
    a = trim_table(model, **axes)
    b = trim_table(model, **axes, chunk_size=7)
    assert b.shape == a.shape
    assert list(b.status) == list(a.status)
    np.testing.assert_allclose(b.x, a.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.u, a.u, rtol=0, atol=1e-12)


def test_same_table_local_process_pool_and_dask(model):
    distributed = pytest.importorskip("distributed")
    grid = _grid(model, n_speed=8)
    local = run_sweep(model, grid, chunk_size=40)
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        pooled = run_sweep(model, grid, chunk_size=40, executor=pool)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        dasked = run_sweep(model, grid, chunk_size=40, executor=client.get_executor())
    for other in (pooled, dasked):
        assert list(other.table.status) == list(local.table.status)
        for name in ("x", "u", "y", "residual"):
            np.testing.assert_allclose(getattr(other.table, name), getattr(local.table, name),
                                       rtol=0, atol=1e-12)
        for name in "ABCD":
            a, b = getattr(other.linear, name), getattr(local.linear, name)
            assert np.array_equal(np.isnan(a), np.isnan(b))
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12, equal_nan=True)


def test_worker_with_other_casadi_version_is_refused(model):
    plan = engine.TrimPlan(model, chunk_size=4)
    task = plan.task()
    task.casadi_version = "0.0.1"
    z0, c = plan.inputs(make_grid([25.0, 30.0], model=model).columns(0, 2))
    with pytest.raises(SolverError, match="CasADi"):
        task(z0, c)


def test_store_resume_refuse_and_export(model, tmp_path):
    pytest.importorskip("xarray")
    grid = _grid(model, n_speed=6)
    ref = run_sweep(model, grid, chunk_size=20)
    db = tmp_path / "s.sqlite"
    done = []
    with pytest.raises(KeyboardInterrupt):
        def stop_after_two(k, n):
            done.append(k)
            if k == 2:
                raise KeyboardInterrupt
        run_sweep(model, grid, chunk_size=20, store=db, progress=stop_after_two)
    with SweepStore(db) as st:
        assert st.done() == {0, 1}
        assert not st.complete
    with pytest.raises(InputError, match="resume"):
        run_sweep(model, grid, chunk_size=20, store=db)  # an existing store needs resume
    with pytest.raises(InputError, match="another grid"):
        run_sweep(model, _grid(model, n_speed=7), chunk_size=20, store=db, resume=True)
    with pytest.raises(InputError, match="chunk_size"):
        run_sweep(model, grid, chunk_size=21, store=db, resume=True)
    other = load_model("aerosonde-adaptive")
    with pytest.raises(InputError, match="another model"):
        run_sweep(other, grid, chunk_size=20, store=db, resume=True)
    sw = run_sweep(model, grid, chunk_size=20, store=db, resume=True)
    assert sw.skipped == 2 and sw.computed == sw.chunks - 2
    assert sw.table.to_csv() == ref.table.to_csv()
    np.testing.assert_array_equal(sw.linear.A, ref.linear.A)
    # one row per chunk, chunks tile the grid exactly once
    con = sqlite3.connect(db)
    rows = con.execute("SELECT idx, start, stop FROM chunks ORDER BY idx").fetchall()
    con.close()
    assert [r[0] for r in rows] == list(range(sw.chunks))
    assert all(rows[k][2] == rows[k + 1][1] for k in range(len(rows) - 1))
    assert rows[0][1] == 0 and rows[-1][2] == grid.size
    from trimopt.steady.exports import store_dataset

    ds = store_dataset(db)
    assert ds["A"].shape == (*grid.shape, 4, 4)
    np.testing.assert_array_equal(ds["A"].values.reshape(-1, 4, 4), ref.linear.A)
    np.testing.assert_array_equal(ds["alpha_rad"].values.ravel(), ref.table.x[:, 1])


def test_chunked_linearize_table_on_executor(model):
    from trimopt.linear.linearization import linearize_table
    from trimopt.steady.tables import trim_table

    t = trim_table(model, speed=np.linspace(18, 40, 23), altitude=[0.0, 3000.0])
    a = linearize_table(model, t)
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        b = linearize_table(model, t, executor=pool, chunk_size=10)
    np.testing.assert_allclose(b.A, a.A, rtol=0, atol=1e-12, equal_nan=True)
    assert list(b.status) == list(a.status)


def test_bad_inputs(model):
    with pytest.raises(InputError, match="chunk_size"):
        engine.TrimPlan(model, chunk_size=0)
    with pytest.raises(InputError, match="speed"):
        make_grid([], model=model)
    with pytest.raises(InputError, match="not both"):
        from trimopt.sweeps.executors import open_executor

        with open_executor(workers=2, scheduler="tcp://127.0.0.1:1"):
            pass


def test_flap_schedule_on_a_process_pool_equals_serial():
    from trimopt import flap_schedule

    m = load_model("aerosonde-adaptive")
    speeds = [22.0, 26.0, 30.0, 34.0]
    serial = flap_schedule(m, speeds, 200.0, mass=11.0, scan=0)
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        pooled = flap_schedule(m, speeds, 200.0, mass=11.0, scan=0, executor=pool,
                               chunk_size=2)
    assert pooled.status == serial.status
    np.testing.assert_array_equal(pooled.speed, serial.speed)
    # the same KKT points (warm starts differ at each chunk's first speed): Ipopt's tol
    np.testing.assert_allclose(pooled.flap, serial.flap, rtol=0, atol=1e-7)
    np.testing.assert_allclose(pooled.value, serial.value, rtol=1e-9)


def test_schedule_cli_workers(tmp_path, capsys):
    import json

    from trimopt.cli import main

    assert main(["schedule", "--model", "aerosonde-adaptive", "--speed", "24:30:3",
                 "--altitude", "200", "--mass", "11", "--scan-points", "0", "--json"]) == 0
    serial = json.loads(capsys.readouterr().out)
    assert main(["schedule", "--model", "aerosonde-adaptive", "--speed", "24:30:3",
                 "--altitude", "200", "--mass", "11", "--scan-points", "0", "--json",
                 "--workers", "2"]) == 0
    pooled = json.loads(capsys.readouterr().out)
    assert [p["speed_m_s"] for p in pooled["points"]] == [24, 27, 30]
    for a, b in zip(pooled["points"], serial["points"]):
        assert abs(a["flap_deg"] - b["flap_deg"]) < 1e-5


def test_engine_model_residualised_shaft_speed():
    # the engine model: omega residualised (quasi-steady) in the matrices, and points the
    # five fused steps do not finish go to the single-point solver
    from trimopt.linear.linearization import linearize_table
    from trimopt.steady.tables import trim_table

    m = load_model("aerosonde", propulsion="engine")
    grid = make_grid(np.linspace(22, 34, 5), [0.0, 300.0], flap=np.radians([-5.0, 5.0]),
                     model=m)
    sw = run_sweep(m, grid, chunk_size=8)
    t = trim_table(m, speed=grid.values["speed"], altitude=grid.values["altitude"],
                   flap=grid.values["flap"])
    assert list(sw.table.status) == list(t.status)
    ok = sw.table.status == "converged"
    assert ok.sum() >= 16 and sw.linear.residualized == ("omega",)
    np.testing.assert_allclose(sw.table.x[ok], t.x[ok], rtol=1e-11, atol=1e-9)
    ref = linearize_table(m, t)
    np.testing.assert_allclose(sw.linear.A[ok], ref.A[ok], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(sw.linear.B[ok], ref.B[ok], rtol=1e-9, atol=1e-9)


def test_not_a_store_is_refused(tmp_path):
    bad = tmp_path / "x.sqlite"
    bad.write_bytes(b"this is not a database" * 100)
    with pytest.raises(InputError, match="not a trimopt sweep store"):
        SweepStore(bad)


def test_store_counts_converged_rewrites_in_one_go_and_exports_one_header(tmp_path):
    """The store's own contract, without a sweep: each chunk row counts its converged
    points (status 0), ``rewrite`` replaces chunks and metadata together (and both
    survive a reopen), and the CSV export writes the header once, then every chunk."""
    path = tmp_path / "s.sqlite"
    meta = {"model": "m", "model_hash": "h", "grid_digest": "g", "options": {"tol": 1e-10},
            "n_points": 5, "chunk_size": 3, "n_chunks": 2}
    with SweepStore(path, meta) as st:
        st.put(0, 0, 3, {"status": np.array([0, 1, 0]), "x": np.array([0.0, 1.0, 2.0])})
        st.put(1, 3, 5, {"status": np.array([2, 0]), "x": np.array([3.0, 4.0])})
        assert dict(st.db.execute("SELECT idx, converged FROM chunks")) == {0: 2, 1: 1}
        st.rewrite({1: {"status": np.array([0, 0]), "x": np.array([7.0, 8.0])}},
                   meta={"retried": [1]})
        assert dict(st.db.execute("SELECT idx, converged FROM chunks")) == {0: 2, 1: 2}
        assert st.meta["retried"] == [1]
    with SweepStore(path) as st:
        assert st.meta["retried"] == [1]
        assert st.chunk(1)[2]["x"].tolist() == [7.0, 8.0]
        out = tmp_path / "o.csv"
        n = st.write_csv(out, lambda arr, head: ("x\n" if head else "")
                         + "".join(f"{v:g}\n" for v in arr["x"]))
    assert n == 5
    assert out.read_text() == "x\n0\n1\n2\n7\n8\n"


def test_preflight_refuses_what_the_store_would_before_any_model_is_built(tmp_path):
    """The file-only checks of ``--store``: a missing or empty (0-byte) file is a new
    store; an existing one needs ``resume``, and is refused with other chunk size or load
    factor, naming the option, the store's value and the new one."""
    from trimopt.sweeps.store import preflight

    path = tmp_path / "s.sqlite"
    preflight(path, resume=False, chunk_size=3)
    path.write_bytes(b"")
    preflight(path, resume=False, chunk_size=3)
    path.unlink()
    meta = {"model": "m", "model_hash": "h", "grid_digest": "g",
            "options": {"chunk_size": 3, "load_factor": 1.0}, "n_points": 3,
            "chunk_size": 3, "n_chunks": 1}
    with SweepStore(path, meta) as st:
        st.put(0, 0, 3, {"status": np.array([0, 0, 0])})
    with pytest.raises(InputError, match="exists: pass --resume"):
        preflight(path, resume=False)
    preflight(path, resume=True, chunk_size=3, load_factor=1.0)
    with pytest.raises(InputError, match=r"chunk_size = 3 in the store, 4 now; refusing"):
        preflight(path, resume=True, chunk_size=4)
    with pytest.raises(InputError, match=r"load_factor = 1.0 in the store, 2.5 now"):
        preflight(path, resume=True, load_factor=2.5)


def test_a_new_store_creates_its_folders(tmp_path):
    """``--store runs/2026/s.sqlite`` in folders that do not exist yet: they are made."""
    path = tmp_path / "runs" / "2026" / "s.sqlite"
    meta = {"model": "m", "model_hash": "h", "grid_digest": "g", "options": {},
            "n_points": 1, "chunk_size": 1, "n_chunks": 1}
    with SweepStore(path, meta) as st:
        st.put(0, 0, 1, {"status": np.array([0])})
    with SweepStore(path) as st:
        assert st.chunk(0)[2]["status"].tolist() == [0]
