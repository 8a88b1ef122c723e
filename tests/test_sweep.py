"""Sweeps and the result cache: resume, corrupted and stale entries, and a run on a real Dask cluster."""
import json
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from nanoptera.numerics.simulate import SimulationConfig
from nanoptera.reports import cache, sweep
from nanoptera.reports.sweep import Job, Pool

TINY = dict(sites=512, t_final=100.0, t_max=100.0)  # a few seconds: too short to resolve a tail


@pytest.fixture(autouse=True)
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path / "cache"))


@pytest.fixture
def echo(monkeypatch):
    """A cheap task that records its calls, so cache behaviour is checked without simulating."""
    calls = []

    def task(job):
        calls.append(job.cfg.eta)
        return {"eta": job.cfg.eta, "twice": 2 * job.cfg.eta}
    monkeypatch.setitem(sweep.TASKS, "echo", task)
    return calls


def jobs(n):
    return [Job("echo", SimulationConfig(1.5, 5.0, 0.3, 0.1 * (i + 1))) for i in range(n)]


def test_cached_runs_are_not_recomputed(echo):
    with ThreadPoolExecutor(2) as ex:
        first, s1 = sweep.sweep(jobs(3), Pool(executor=ex), progress=False)
        second, s2 = sweep.sweep(jobs(3), Pool(executor=ex), progress=False)
    assert (s1.cached, s1.computed, s2.cached, s2.computed) == (0, 3, 3, 0)
    # eta = 0.1 (i + 1) in double against decimal literals: approx's default 1e-6 is round-off with room
    assert sorted(echo) == pytest.approx([0.1, 0.2, 0.3])
    assert [r["twice"] for r in second] == pytest.approx([0.2, 0.4, 0.6])
    assert [r["eta"] for r in first] == [r["eta"] for r in second]  # in job order


def test_interrupted_sweep_resumes(echo):
    done = jobs(4)[:2]
    for j in done:  # what an interrupted sweep leaves: the completed runs, stored one by one
        cache.store(j.kind, j.params(), sweep.compute(j))
    echo.clear()
    with ThreadPoolExecutor(2) as ex:
        _, stats = sweep.sweep(jobs(4), Pool(executor=ex), progress=False)
    assert (stats.cached, stats.computed) == (2, 2) and sorted(echo) == pytest.approx([0.3, 0.4])  # as above


def test_corrupted_and_stale_entries_are_recomputed(echo, monkeypatch):
    j = jobs(1)[0]
    path = cache.path_of(j.kind, j.params())
    cache.store(j.kind, j.params(), {"eta": -1.0})
    path.write_text(path.read_text()[:-5])  # truncated
    assert cache.lookup(j.kind, j.params()) is None
    path.write_text(json.dumps({"key": cache.key_of(j.kind, j.params()) | {"code": "older"}, "result": {}}))
    assert cache.lookup(j.kind, j.params()) is None
    with ThreadPoolExecutor(1) as ex:
        (r,), stats = sweep.sweep([j], Pool(executor=ex), progress=False)
    assert stats.computed == 1 and r["eta"] == j.cfg.eta
    assert not list(path.parent.glob("*.tmp"))  # atomic writes leave no temporary files


def test_cache_stores_numpy_scalars():
    np = pytest.importorskip("numpy")
    out = cache.store("t", {"a": 1}, {"ok": np.bool_(True), "x": np.float64(0.5), "z": 1 + 2j})
    assert out == {"ok": True, "x": 0.5, "z": [1.0, 2.0]} and cache.lookup("t", {"a": 1}) == out


def test_missing_dask_is_one_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    with pytest.raises(sweep.MissingExtra, match=r"nanoptera\[cluster\]"):
        Pool(scheduler="tcp://127.0.0.1:8786")


def test_sweep_on_a_dask_local_cluster():
    distributed = pytest.importorskip("distributed", reason="dask.distributed not installed: pip install '.[cluster]'")
    runs = [Job("measure", SimulationConfig(1.5, 10.0, 0.3, h, **TINY)) for h in (0.3, 0.35)]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with Pool(scheduler=cluster.scheduler_address) as pool:
            results, stats = sweep.sweep(runs, pool, desc="dask", progress=False)
            assert pool.describe().startswith("Dask cluster")
    assert (stats.cached, stats.computed) == (0, 2)
    assert [r["config"]["eta"] for r in results] == [0.3, 0.35]
    direct = sweep.compute(runs[0])  # the same run in this process, not through the cluster
    # the same code on the same configuration: the same numbers (1e-12 allows the JSON round trip of
    # the cluster's result, which is exact for doubles, with room)
    assert results[0]["raw_amplitude_v"] == pytest.approx(direct["raw_amplitude_v"], rel=1e-12)
    assert cache.lookup(runs[1].kind, runs[1].params())["speed"] == results[1]["speed"]
