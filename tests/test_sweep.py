"""Sweeps and the result cache: resume, corrupted and stale entries, failed runs (in a sweep, a search and the
root search), a run on a real Dask cluster and one that does not answer."""
import json
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from tqdm import tqdm
from tqdm.std import TqdmDefaultWriteLock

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


def test_done_is_called_once_a_job_as_its_result_is_in_the_cache(echo):
    """The report builds a scene as soon as its jobs are done (reports.report.prefetch): ``done(i)``
    once for each job, a cached one's at once, and only once its result can be read back."""
    listed, seen = jobs(3), []

    def record(i: int) -> None:
        seen.append((i, cache.lookup(listed[i].kind, listed[i].params()) is not None))
    with ThreadPoolExecutor(2) as ex:
        sweep.sweep(listed[:1], Pool(executor=ex), progress=False)
        sweep.sweep(listed, Pool(executor=ex), progress=False, done=record)
    assert seen[0] == (0, True) and sorted(seen) == [(0, True), (1, True), (2, True)]


def _bars() -> int:
    tqdm.write("a worker's line")
    return sum(1 for _ in tqdm(range(3), disable=False))


@pytest.mark.skipif(sys.platform != "linux", reason="the local pool forks its workers on Linux")
def test_a_worker_forked_while_a_progress_bar_is_written_writes_its_own():
    """The report's pool starts while its own process writes progress bars: a worker forked while
    another thread holds tqdm's lock must not copy it held (it would wait on it for ever)."""
    held = threading.Event()

    def writer():
        with TqdmDefaultWriteLock.th_lock:
            held.set()
            time.sleep(0.5)
    thread = threading.Thread(target=writer)
    thread.start()
    held.wait()
    pool = Pool(workers=1)
    try:
        assert pool.executor().submit(_bars).result(timeout=30) == 3
    finally:  # a worker that waits for ever is terminated, not waited for
        pool.stop()
        thread.join()


@pytest.mark.skipif(sys.platform != "linux", reason="the local pool forks its workers on Linux")
def test_a_started_pool_has_forked_every_worker():
    """The report starts its pool before its own threads (reports.report.write_report): every worker
    is forked then, none later from a thread while another imports a module."""
    pool = Pool(workers=2)
    try:
        pool.start()
        assert len(pool.executor()._processes) == 2
    finally:
        pool.stop()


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


BAD = SimulationConfig(1.5, 10.0, 0.3, 0.3, sites=512, t_final=100.0, t_max=100.0, dt=0.5)  # unstable: fails at once


def test_a_failing_job_does_not_stop_the_sweep(echo):
    """Four good jobs and one that raises (a real run at an unstable dt = 0.5): the four are cached,
    the failed one is a Failure in its place with its parameters and error line, and counted."""
    runs = jobs(2) + [Job("measure", BAD)] + jobs(4)[2:]
    with ThreadPoolExecutor(2) as ex:
        results, stats = sweep.sweep(runs, Pool(executor=ex), progress=False)
    assert (stats.total, stats.cached, stats.computed, stats.failed) == (5, 0, 4, 1)
    bad = results[2]
    assert sweep.failed(bad) and stats.failures == (bad,)
    assert bad.kind == "woodpile-simulation" and bad.params == Job("measure", BAD).params()
    assert bad.error.startswith("ParameterError: dt = 0.5 is unstable") and "\n" not in bad.line()
    assert [r["eta"] for r in results if not sweep.failed(r)] == [j.cfg.eta for j in runs if j.task == "echo"]
    assert all(cache.lookup(j.kind, j.params()) is not None for j in runs if j.task == "echo")
    assert cache.lookup(bad.kind, bad.params) is None  # nothing stored for it
    echo.clear()
    with ThreadPoolExecutor(2) as ex:
        again, stats = sweep.sweep(runs, Pool(executor=ex), progress=False)
    assert (stats.cached, stats.computed, stats.failed, echo) == (4, 0, 1, [])  # only the failed one is tried again
    with pytest.raises(sweep.RunFailed, match="dt = 0.5 is unstable"):
        again[2]["speed"]  # a failed run read as a result: its one line


def test_a_search_is_sent_a_failed_run(echo, monkeypatch):
    monkeypatch.setitem(sweep.TASKS, "measure", lambda job: sweep.TASKS["echo"](job) if job.cfg.dt is None
                        else 1 / 0)
    from nanoptera.reports.adapter import Chain
    monkeypatch.setattr(sweep, "SEARCH_CHECKS", ())  # the echo's runs have no speed to check at
    monkeypatch.setattr(sweep.cache, "invalid", lambda kind, result, needs=(): None)  # ... nor a run's keys
    monkeypatch.setattr(Chain, "join", lambda self, cfg, run, checks: run)  # ... nor the formula
    good = SimulationConfig(1.5, 5.0, 0.3, 0.2)

    def both():
        results = yield [good, BAD]
        return [sweep.failed(r) for r in results]
    with ThreadPoolExecutor(1) as ex:
        found, stats = sweep.search(both(), Pool(executor=ex), progress=False)
        assert found == [False, True] and (stats.computed, stats.failed) == (1, 1)
        assert stats.failures[0].error == "ZeroDivisionError: division by zero"
        with pytest.raises(sweep.RunFailed, match="ZeroDivisionError"):  # a search that does not expect it stops
            sweep.search(sweep.run_once(BAD), Pool(executor=ex), progress=False)[0]["speed"]


def _tail(h: float, zero: float = 0.5) -> dict:
    """A converged run of eta ``h`` whose tail changes sign at ``zero``."""
    return {"converged": True, "amplitude_v": 1e-9, "raw_amplitude_v": 1e-9, "resolved": True, "error": 0.005,
            "dt_error": 1e-3, "noise_floor": 1e-12, "phase": 0.0 if h < zero else 3.14159,
            "config": SimulationConfig(1.5, 5.0, 0.5, h, chain="diatomic").key(), "amplitude_v_sites": 1e-9,
            "solver_raw_amplitude_v": 1e-9, "solver_phase": 0.0 if h < zero else 3.14159, "solver_resolved": True}


def test_the_root_search_takes_a_failed_run_as_one_whose_sign_is_unknown():
    from nanoptera.reports import antiresonance
    from nanoptera.reports.registry import DIATOMIC
    fail = lambda h: sweep.Failure("diatomic-simulation", {"eta": h}, "ValueError: broken")
    # a failed midpoint is replaced by the quarter points, which close the bracket round the zero
    run = lambda h: fail(h) if h == 0.5 else _tail(h, zero=0.6)
    lo, hi = sweep.drive(antiresonance._bisect((0.0, run(0.0)), (1.0, run(1.0)), 3, sweep.run_once),
                         lambda etas: [run(h) for h in etas])
    assert lo[0] < 0.6 < hi[0] and hi[0] - lo[0] <= 0.25
    # a failed run of the sweep next to the zero hides nothing: its neighbours pair across it
    grid = antiresonance.eta_grid(0.3, 0.8, 6)
    broken = grid[np.searchsorted(grid, 0.5)]
    search = antiresonance.numerical_antiresonances(DIATOMIC, {"delta": 5.0, "eps": 0.5}, 0.3, 0.8, 6, 2, {})
    out = sweep.drive(search, lambda cfgs: [fail(c.eta) if c.eta == broken else _tail(c.eta) for c in cfgs])
    assert len(out["roots"]) == 1 and abs(out["roots"][0]["eta"] - 0.5) <= out["roots"][0]["uncertainty"]
    (row,) = [r for r in out["sweep"] if r["eta"] == broken]
    assert "ValueError: broken" in row["failed"] and row["signed_amplitude"] is None
    json.dumps(out)  # what `antiresonance --numerical --json` prints


def test_a_zero_holds_in_its_bracket_only_where_its_ends_keep_their_sign_at_twice_the_steps():
    from nanoptera.reports import antiresonance
    # unplanned ends (no step error of their own) get a run at twice the steps a period; a finer run
    # at an end whose phase turns by pi has lost the end's sign, so the zero may have left the bracket
    unplanned = lambda h, zero: _tail(h, zero) | {"dt_error": None, "error": None}
    for zero_when_fine, held in ((0.5, True), (0.45, False)):
        def run(cfgs):
            return [_tail(c.eta, zero_when_fine) if c.dt_per_period > 40 else unplanned(c.eta, 0.5) for c in cfgs]
        lo, hi = (0.4, unplanned(0.4, 0.5)), (0.47, unplanned(0.47, 0.5))  # at the finer step the zero is at 0.45
        (root,) = sweep.drive(antiresonance._merge([(lo, hi)], 0.0), run)
        assert root["held_at_finer_step"] is held
        assert [e["sign_at_finer_step"] for e in root["ends"]] == [True, held]
    planned = sweep.drive(antiresonance._merge([((0.4, _tail(0.4)), (0.6, _tail(0.6)))], 0.0), lambda cfgs: [])
    assert planned[0]["held_at_finer_step"] is None  # planned ends carry their plan's own step error


@pytest.mark.slow  # ~5 s: waits out the connect timeout
def test_an_unreachable_scheduler_is_one_line_at_once():
    pytest.importorskip("distributed", reason="dask.distributed not installed: pip install '.[cluster]'")
    import time
    start = time.perf_counter()
    with pytest.raises(sweep.SchedulerUnreachable) as exc:  # a MissingExtra: one line on the command line
        Pool(scheduler="tcp://127.0.0.1:1")  # nothing listens on port 1
    assert time.perf_counter() - start < sweep.CONNECT_TIMEOUT_S + 5 and sweep.CONNECT_TIMEOUT_S <= 10
    assert isinstance(exc.value, sweep.MissingExtra) and "\n" not in str(exc.value) and "127.0.0.1:1" in str(exc.value)
