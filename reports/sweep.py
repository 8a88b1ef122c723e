"""Sweeps: many simulations of a scene, run in parallel through a ``concurrent.futures`` executor.

The executor is a local process pool (all cores) by default, or an existing Dask cluster
(``dask.distributed``, the optional extra ``cluster``) given its scheduler address, so a sweep that
outgrows one machine runs on a cluster unchanged. Every result goes through the on-disk cache
(:mod:`reports.cache`): cached runs are not submitted, each computed run is stored as soon as it
completes (an interrupted sweep resumes where it stopped), and a stale or corrupted entry is
recomputed. A tqdm bar counts cached and computed runs.

A sweep's runs are a list fixed in advance, or a :data:`Search`: a generator that yields the runs it
needs next, chosen from the results it has been sent (a root search's midpoints), driven on the
pool by :func:`search` like any other sweep.
"""
from __future__ import annotations

import os
import time
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from typing import Callable, Generator, TypeVar

from tqdm import tqdm

from nanoptera.numerics.simulate import SimulationConfig

from . import cache, registry


class MissingExtra(RuntimeError):
    """An optional dependency is not installed (one line for the command line)."""


@dataclass(frozen=True)
class Job:
    """One simulation a scene needs: ``task`` is ``"measure"`` (simulate until steady, measure pulse
    and tail, compare with the prediction) or ``"timeseries"`` (record the tail signal of the cell
    ``probe`` cells ahead of the initial pulse, f:numerics)."""

    task: str
    cfg: SimulationConfig
    probe: int = 0

    @property
    def kind(self) -> str:
        """Cache folder; ``measure`` shares its entries with ``nanoptera simulate``."""
        chain = registry.chain(self.cfg.chain)
        return chain.cache_kind if self.task == "measure" else f"{chain.name}-{self.task}"

    def params(self) -> dict:
        return self.cfg.key() if self.task == "measure" else asdict(self) | {"cfg": self.cfg.key()}


def _measure(job: Job) -> dict:
    return registry.chain(job.cfg.chain).measure(job.cfg, progress=False, use_cache=False)


def _timeseries(job: Job) -> dict:
    from nanoptera.numerics.simulate import simulate
    cfg = job.cfg
    p = registry.chain(cfg.chain).profiles(cfg)
    rec = simulate(cfg, p.u0, p.du0, p.v0, p.dv0, p.c, progress=False)
    cell = cfg.sites // 4 + job.probe  # the initial pulse is at M/4 (Simulation.start)
    return {"config": cfg.key(), "probe": job.probe, "times": rec.times.tolist(),
            "signal": rec.signal[:, cell].tolist(), "wall_s": rec.wall_s}


TASKS: dict[str, Callable[[Job], dict]] = {"measure": _measure, "timeseries": _timeseries}


def compute(job: Job) -> dict:
    """Run one job (in a worker process or on a Dask worker) and time it (``compute_s``); the
    caller stores the result."""
    start = time.perf_counter()
    result = TASKS[job.task](job)
    return result | {"compute_s": time.perf_counter() - start}


class Pool:
    """A lazily started executor: a process pool of ``workers`` (default all cores), the Dask
    cluster at ``scheduler``, or a given ``executor`` (any ``concurrent.futures.Executor``, not shut
    down here). Nothing starts until a sweep has a run that is not cached."""

    def __init__(self, scheduler: str | None = None, workers: int | None = None, executor: Executor | None = None):
        self.scheduler = scheduler
        self.workers = workers or os.cpu_count() or 1
        self._given = executor
        self._executor: Executor | None = None
        self._client = None
        if scheduler is not None:
            _distributed()  # fail at once, not after the cached part of a sweep

    def executor(self) -> Executor:
        if self._given is not None:
            return self._given
        if self._executor is None:
            if self.scheduler is None:
                self._executor = ProcessPoolExecutor(max_workers=self.workers)
            else:
                self._client = _distributed().Client(self.scheduler)
                self._executor = self._client.get_executor()
        return self._executor

    def describe(self) -> str:
        if self._given is not None:
            return type(self._given).__name__
        return f"Dask cluster at {self.scheduler}" if self.scheduler else f"local process pool, {self.workers} workers"

    def close(self) -> None:
        if self._client is not None:
            self._executor.shutdown(wait=True)  # Dask's executor has no cancel_futures
            self._client.close()
        elif self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
        self._executor = self._client = None

    def __enter__(self) -> "Pool":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _distributed():
    try:
        import distributed
    except ImportError:
        raise MissingExtra("--scheduler needs dask.distributed, which is not installed: "
                           "pip install 'nanoptera[cluster]'") from None
    return distributed


@dataclass(frozen=True)
class SweepStats:
    """What one sweep did: runs in all, served from the cache, computed now; its wall time and the
    summed wall time of the runs it computed (``run_s``)."""

    desc: str
    total: int
    cached: int
    computed: int
    wall_s: float
    run_s: float


def sweep(jobs: list[Job], pool: Pool, desc: str = "sweep", progress: bool = True) -> tuple[list[dict], SweepStats]:
    """Results of ``jobs`` in order: cached ones read back, the others computed on ``pool``.

    Each computed result is stored in the cache as soon as it arrives, so an interrupted sweep
    loses only the runs in flight.
    """
    start = time.perf_counter()
    results: list[dict | None] = [cache.lookup(j.kind, j.params()) for j in jobs]
    pending = [i for i, r in enumerate(results) if r is None]
    hits = len(jobs) - len(pending)
    bar = tqdm(total=len(jobs), initial=hits, desc=desc, unit="run", disable=not progress or not jobs)
    bar.set_postfix(cached=hits, computed=0)
    run_s = 0.0
    if pending:
        ex = pool.executor()
        futures = {ex.submit(compute, jobs[i]): i for i in pending}
        for n, fut in enumerate(as_completed(futures), 1):
            i = futures[fut]
            results[i] = cache.store(jobs[i].kind, jobs[i].params(), fut.result())
            run_s += results[i]["compute_s"]
            bar.update()
            bar.set_postfix(cached=hits, computed=n)
    bar.close()
    stats = SweepStats(desc, len(jobs), hits, len(pending), time.perf_counter() - start, run_s)
    return [r for r in results if r is not None], stats


T = TypeVar("T")
Request = list[SimulationConfig]  # the runs a search needs next
Search = Generator[Request, list[dict], T]  # yields what it needs, is sent their results, returns T


def drive(search: Search[T], run: Callable[[Request], list[dict]]) -> T:
    """Run ``search`` to its end, each request answered by ``run`` (results in request order)."""
    try:
        request = next(search)
        while True:
            request = search.send(run(request))
    except StopIteration as done:
        return done.value


def gather(searches: list[Search]) -> Search[list]:
    """Several searches in lockstep: each round requests all their next runs at once."""
    results: list = [None] * len(searches)
    waiting: dict[int, Request] = {}
    for i, s in enumerate(searches):
        _step(s, i, None, waiting, results)
    while waiting:
        order = list(waiting.items())
        answers = yield [cfg for _, request in order for cfg in request]
        for i, request in order:
            part, answers = answers[:len(request)], answers[len(request):]
            _step(searches[i], i, part, waiting, results)
    return results


def _step(search: Search, i: int, answer: list[dict] | None, waiting: dict[int, Request], results: list) -> None:
    """Advance ``search`` (the ``i``-th) by one answer: it waits on its next request or has ended."""
    waiting.pop(i, None)
    try:
        waiting[i] = next(search) if answer is None else search.send(answer)
    except StopIteration as done:
        results[i] = done.value


def run_once(cfg: SimulationConfig) -> Search[dict]:
    """The measured result of one run."""
    (result,) = yield [cfg]
    return result


def search(run: Search[T], pool: Pool, desc: str = "search", progress: bool = True) -> tuple[T, SweepStats]:
    """Drive ``run`` on ``pool``: each request is one sweep of ``measure`` jobs; the stats add up."""
    start, rounds = time.perf_counter(), []

    def answer(request: Request) -> list[dict]:
        results, stats = sweep([Job("measure", cfg) for cfg in request], pool, f"{desc} ({len(rounds) + 1})", progress)
        rounds.append(stats)
        return results

    value = drive(run, answer)
    total = lambda field: sum(getattr(r, field) for r in rounds)
    return value, SweepStats(desc, total("total"), total("cached"), total("computed"), time.perf_counter() - start,
                             total("run_s"))
