"""Sweeps: many computations of a scene on a ``concurrent.futures`` executor, each through the cache.

A :class:`Job` is a run (``measure``, ``timeseries``), a check of a run at its measured speed
(``reports.adapter.CHECKS``), a table of a wave or a zero search near a measured zero, each kind
cached apart on its own code; :func:`measure` runs a scene's runs, then their checks, and joins them
as the scene reads them. The executor is a local process pool or a Dask cluster (the ``cluster``
extra). Cached results are not recomputed and each computed one is stored as it completes, so an
interrupted sweep resumes. A run that raises is a :class:`Failure` in its place, the others go on; a
search (:data:`Search`, a generator of the runs it needs next) that reads one raises :class:`RunFailed`.
"""
from __future__ import annotations

import json
import os
import signal
import time
from concurrent.futures import BrokenExecutor, Executor, ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import Callable, Generator, TypeVar

from tqdm import tqdm
from tqdm.std import TqdmDefaultWriteLock

from nanoptera.errors import SettingError
from nanoptera.numerics.simulate import SimulationConfig

from . import cache, registry, zeros
from .adapter import CHECK_KEYS, CHECKS, check_key, wave_key


class MissingExtra(SettingError):
    """An optional dependency is not installed (one line for the command line)."""


class SchedulerUnreachable(MissingExtra):
    """No Dask scheduler answers at ``--scheduler`` within ``CONNECT_TIMEOUT_S`` (one line; a
    :class:`MissingExtra`, so that the command line prints it as one)."""


CONNECT_TIMEOUT_S = 5.0  # a scheduler that answers at all answers in well under a second


class RunFailed(RuntimeError):
    """A failed run's result was read (:meth:`Failure.__getitem__`): its one line."""


def error_line(exc: BaseException, limit: int = 300) -> str:
    """``Type: message``, the message's first line, at most ``limit`` characters."""
    text = str(exc).strip().splitlines()
    line = f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__
    return line if len(line) <= limit else line[:limit - 3] + "..."


@dataclass(frozen=True)
class Job:
    """One computation a scene needs, on the pool and through the cache: ``task`` is ``"measure"``
    (simulate until steady, measure pulse and tail), ``"timeseries"`` (record the tail signal of the
    cell ``probe`` cells ahead of the initial pulse, f:numerics), a check of a measured run at its
    measured ``speed`` (``"solver"``, ``"exact"``) or of its launch (``"settled"``;
    ``reports.adapter.CHECKS``), a table of the wave
    at ``cfg`` (``"structure"``, ``"late-order"``, ``"turning-points"``), or a zero search near the
    measured zero ``cfg.eta`` (``"exact-zero"``, ``"solver-zero"``: ``reports.zeros``)."""

    task: str
    cfg: SimulationConfig
    probe: int = 0
    speed: float | None = None

    @property
    def kind(self) -> str:
        """Cache folder; ``measure`` shares its entries with ``nanoptera simulate``, and so do the checks."""
        chain = registry.chain(self.cfg.chain)
        return chain.cache_kind if self.task == "measure" else chain.kind(self.task)

    def params(self) -> dict:
        """The cache key's parameters: what the task's result depends on besides its code."""
        return KEYS.get(self.task, _job_key)(self)


def _job_key(job: Job) -> dict:
    return asdict(job) | {"cfg": _chain(job).run_key(job.cfg)}


def _chain(job: Job):
    return registry.chain(job.cfg.chain)


def _measure(job: Job) -> dict:
    return _chain(job).simulation(job.cfg)


def _timeseries(job: Job) -> dict:
    from nanoptera.numerics.simulate import simulate
    cfg = job.cfg
    p = _chain(job).profiles(cfg)
    rec = simulate(cfg, p.u0, p.du0, p.v0, p.dv0, p.c, progress=False)
    cell = cfg.sites // 4 + job.probe  # the initial pulse is at M/4 (Simulation.start)
    return {"config": cfg.key(), "probe": job.probe, "times": rec.times.tolist(),
            "signal": rec.signal[:, cell].tolist(), "wall_s": rec.wall_s}


def _check(job: Job) -> dict:
    return _chain(job).check(job.task, job.cfg, job.speed)


def _zero(search: Callable) -> Callable[[Job], dict]:
    return lambda job: search(_chain(job), job.cfg.delta, job.cfg.eps, zeros.zero_start(job.cfg.eta))


TASKS: dict[str, Callable[[Job], dict]] = {
    "measure": _measure, "timeseries": _timeseries, **{name: _check for name in CHECKS},
    "structure": lambda job: _chain(job).core_structure(job.cfg),
    "late-order": lambda job: {"terms": _chain(job).late_order_terms(job.cfg)},
    "turning-points": lambda job: {"turning_points": _chain(job).turning_points(job.cfg, check=True)},
    "exact-zero": _zero(zeros.exact_core_zero), "solver-zero": _zero(zeros.solver_zero_near)}
KEYS: dict[str, Callable[[Job], dict]] = {
    "measure": lambda job: _chain(job).run_key(job.cfg),
    **{name: lambda job: check_key(job.task, job.cfg, job.speed) for name in CHECKS},
    **{name: lambda job: wave_key(job.cfg) for name in ("structure", "late-order", "turning-points")},
    **{name: lambda job: zeros.zero_key(job.cfg.delta, job.cfg.eps, job.cfg.eta)
       for name in ("exact-zero", "solver-zero")}}

# what every result of each kind holds (reports.cache.SCHEMAS; a cached one that does not is recomputed)
_CORE = cache.record({"distance": cache.NUMBER, "power": cache.NUMBER, "band": cache.list_of(cache.NUMBER),
                      "fit_residual": cache.optional(cache.NUMBER), "aaa_pole": cache.COMPLEX,
                      "aaa_spread": cache.optional(cache.NONNEGATIVE), "aaa_stable": cache.FLAG})
_TERMS = cache.record({"orders": cache.list_of(cache.COUNT), "pole": cache.COMPLEX,
                       "kdv": cache.list_of(cache.NUMBER), "exact": cache.list_of(cache.NUMBER)})
_TURNING = cache.record({"location": cache.COMPLEX, "chi0": cache.COMPLEX, "Lambda": cache.COMPLEX,
                         "continuation_error": cache.optional(cache.NONNEGATIVE), "zero_spacing": cache.NUMBER,
                         "ratio": cache.NUMBER, "universal_error": cache.NONNEGATIVE})
_ZERO = {"eta": cache.optional(cache.NUMBER), "uncertainty": cache.optional(cache.NONNEGATIVE),
         "error": cache.optional(cache.TEXT)}
cache.SCHEMAS |= {
    "timeseries": lambda: {"config": cache.CONFIG, "probe": cache.NUMBER, "times": cache.list_of(cache.NUMBER),
                           "signal": cache.list_of(cache.NUMBER), "wall_s": cache.NONNEGATIVE},
    "structure": lambda: {"loaded_speed": cache.NUMBER, "kdv": _CORE, "exact": _CORE},
    "late-order": lambda: {"terms": cache.optional(_TERMS)},
    "turning-points": lambda: {"turning_points": cache.optional(_TURNING)},
    "exact-zero": lambda: _ZERO, "solver-zero": lambda: _ZERO}


@dataclass(frozen=True)
class Failure:
    """A run that raised, in its place in a sweep's results: its cache ``kind``, ``params`` (as the
    cache keys it) and ``error`` (:func:`error_line`). Reading it as a result raises
    :class:`RunFailed` with :meth:`line`."""

    kind: str
    params: dict
    error: str

    def line(self) -> str:
        return f"{self.kind} {json.dumps(self.params, sort_keys=True, default=str)}: {self.error}"

    def __getitem__(self, key):
        raise RunFailed(f"the run {self.line()}")

    def get(self, key, default=None):
        raise RunFailed(f"the run {self.line()}")


def failed(result) -> bool:
    """``result`` is a :class:`Failure`."""
    return isinstance(result, Failure)


def compute(job: Job) -> dict:
    """Run one job (in a worker process or on a Dask worker) and time it (``compute_s``); the
    caller stores the result."""
    start = time.perf_counter()
    result = TASKS[job.task](job)
    return result | {"compute_s": time.perf_counter() - start}


class Stopped(BaseException):
    """The pool was stopped (an interrupt, SIGTERM): what waited on it ends, and nothing is retried."""


def _worker_signals() -> None:
    """A local worker leaves Ctrl-C to the command (which stops the pool) and dies of SIGTERM: the
    handlers it was forked with would turn both into exceptions inside its run."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@lru_cache(maxsize=1)
def _progress_lock_across_forks() -> None:
    """Hold tqdm's thread lock across every fork of this process, from its first local pool on: a
    worker forked while another thread writes a progress bar (a report builds scenes while its pool
    starts) would copy the lock held by a thread it does not have, and wait on it at its first bar
    for ever. Where processes are not forked (no ``os.register_at_fork``), nothing is held."""
    lock = TqdmDefaultWriteLock.th_lock
    if hasattr(os, "register_at_fork"):
        os.register_at_fork(before=lock.acquire, after_in_parent=lock.release, after_in_child=lock.release)


class Pool:
    """A lazily started executor: a process pool of ``workers`` (default all cores), the Dask
    cluster at ``scheduler``, or a given ``executor`` (any ``concurrent.futures.Executor``, not shut
    down here). No process starts until a sweep has a run that is not cached; a ``scheduler`` is
    connected to at once (:class:`SchedulerUnreachable` within ``CONNECT_TIMEOUT_S``), so a wrong
    address fails before any work, not after the cached part of a sweep. Left by an interrupt (or
    :meth:`stop`), the local workers are terminated at once rather than waited for."""

    def __init__(self, scheduler: str | None = None, workers: int | None = None, executor: Executor | None = None):
        self.scheduler = scheduler
        self.workers = workers or os.cpu_count() or 1
        self._given = executor
        self._executor: Executor | None = None
        self._client = None
        self.stopped = False
        if scheduler is not None:
            self._client = _connect(_distributed(), scheduler)

    def executor(self) -> Executor:
        if self.stopped:
            raise Stopped
        if self._given is not None:
            return self._given
        if self._executor is None:
            if self.scheduler is None:
                _progress_lock_across_forks()
                self._executor = ProcessPoolExecutor(max_workers=self.workers, initializer=_worker_signals)
            else:
                if self._client is None:  # closed and used again
                    self._client = _connect(_distributed(), self.scheduler)
                self._executor = self._client.get_executor()
        return self._executor

    @property
    def local(self) -> bool:
        """Whether its workers are this machine's processes, started here (not a given executor or
        a cluster): they share the machine's caches, the compiled loops' among them."""
        return self._given is None and self.scheduler is None

    def start(self) -> None:
        """Start the workers now, from the calling thread. A local pool forks all its workers at its
        first submission, and a child forked while another thread of this process holds a lock (a
        module's while it is imported, a progress bar's, a file's) would wait on it for ever: a caller
        that runs threads beside the pool (the report) starts it first. A given executor or a
        cluster is left as it is."""
        if self.local:
            self.executor().submit(os.getpid)

    def broken(self) -> None:
        """The local process pool lost a worker (killed, out of memory): the next submission starts
        a fresh one. A given executor or a cluster is left as it is."""
        if self._given is None and self._client is None and self._executor is not None:
            self._executor.shutdown(wait=False, cancel_futures=True)
            self._executor = None

    def stop(self) -> None:
        """End the work now: terminate the local workers (their runs are lost; those stored are kept),
        cancel what is queued, and refuse every later submission (:class:`Stopped`)."""
        self.stopped = True
        if isinstance(self._executor, ProcessPoolExecutor):
            processes = getattr(self._executor, "_processes", None) or {}  # the pool's own, by pid
            for process in list(processes.values()):
                process.terminate()
            self._executor.shutdown(wait=False, cancel_futures=True)
            self._executor = None
        self.close()

    def describe(self) -> str:
        if self._given is not None:
            return type(self._given).__name__
        return f"Dask cluster at {self.scheduler}" if self.scheduler else f"local process pool, {self.workers} workers"

    def close(self) -> None:
        if self._client is not None:
            if self._executor is not None:
                self._executor.shutdown(wait=True)  # Dask's executor has no cancel_futures
            self._client.close()
        elif self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
        self._executor = self._client = None

    def __enter__(self) -> "Pool":
        return self

    def __exit__(self, kind, exc, tb) -> None:
        if kind is not None and not issubclass(kind, Exception):  # KeyboardInterrupt, Terminated, SystemExit
            self.stop()
        else:
            self.close()


def _distributed():
    try:
        import distributed
    except ImportError:
        raise MissingExtra("--scheduler needs dask.distributed, which is not installed: "
                           "pip install 'nanoptera[cluster]'") from None
    return distributed


def _connect(distributed, scheduler: str):
    """A client of the scheduler at ``scheduler``, or :class:`SchedulerUnreachable` (one line)."""
    try:
        return distributed.Client(scheduler, timeout=CONNECT_TIMEOUT_S)
    except Exception as exc:  # OSError (timed out, refused), ValueError (no port), ...: all one line
        raise SchedulerUnreachable(f"--scheduler {scheduler}: no Dask scheduler answered within "
                                   f"{CONNECT_TIMEOUT_S:g} s ({error_line(exc)})") from None


@dataclass(frozen=True)
class SweepStats:
    """What one sweep did: runs in all (``total = cached + computed + failed``), served from the
    cache, computed now, failed (``failures``, in job order); its wall time and the summed wall time
    of the runs it computed (``run_s``)."""

    desc: str
    total: int
    cached: int
    computed: int
    wall_s: float
    run_s: float
    failed: int = 0
    failures: tuple[Failure, ...] = ()


def sweep(jobs: list[Job], pool: Pool, desc: str = "sweep", progress: bool = True,
          needs: tuple[str, ...] = (),
          done: Callable[[int], None] | None = None) -> tuple[list[dict | Failure], SweepStats]:
    """Results of ``jobs`` in order: cached ones read back, the others computed on ``pool``; a run
    that raised is a :class:`Failure` in its place (and in ``stats.failures``).

    Each computed result is stored in the cache as soon as it arrives, so an interrupted sweep
    loses only the runs in flight; a failed run stores nothing and stops nothing. A local worker
    that dies (killed, out of memory) breaks the pool under every run in flight: those go to a
    fresh pool, and a run that sees ``WORKER_DEATHS`` pools die is a failure. ``needs``: keys
    the caller reads, besides those of every result of a job's kind: a cached entry without one
    is recomputed. The cache folder is checked before any run is submitted
    (:class:`~reports.cache.CacheError`). ``done(i)`` is called as the ``i``-th job's result is in
    the cache (a cached one's at once), and as it fails.
    """
    start = time.perf_counter()
    keys = [(j.kind, j.params()) for j in jobs]
    results: list[dict | Failure | None] = [cache.lookup(kind, params, needs) for kind, params in keys]
    pending = [i for i, r in enumerate(results) if r is None]
    hits = len(jobs) - len(pending)
    done = done or (lambda i: None)
    for i in (i for i, r in enumerate(results) if r is not None):
        done(i)
    bar = tqdm(total=len(jobs), initial=hits, desc=desc, unit="run", disable=not progress or not jobs)
    bar.set_postfix(cached=hits, computed=0)
    run_s, computed, failures = 0.0, 0, {}
    if pending:
        for kind in dict.fromkeys(keys[i][0] for i in pending):
            cache.check_writable(kind)  # before any work: a result that cannot be kept is not computed
        for attempt in range(WORKER_DEATHS):
            broken = []
            for i, outcome in _outcomes(jobs, keys, pending, pool):
                if isinstance(outcome, BrokenExecutor) and attempt + 1 < WORKER_DEATHS:
                    broken.append(i)  # a worker died: this run, or one beside it; it goes to a fresh pool
                    continue
                if isinstance(outcome, Exception):
                    failures[i] = Failure(*keys[i], error_line(outcome))
                else:
                    results[i] = outcome
                    run_s += outcome["compute_s"]
                    computed += 1
                done(i)
                bar.update()
                bar.set_postfix(cached=hits, computed=computed, **({"failed": len(failures)} if failures else {}))
            if not broken:
                break
            pool.broken()
            pending = broken
    bar.close()
    for i, f in failures.items():
        results[i] = f
    stats = SweepStats(desc, len(jobs), hits, computed, time.perf_counter() - start, run_s, len(failures),
                       tuple(failures[i] for i in sorted(failures)))
    return results, stats


WORKER_DEATHS = 2  # pools a run may see die under it: the second time, it is the run's failure


def _outcomes(jobs: list[Job], keys: list[tuple[str, dict]], pending: list[int], pool: Pool):
    """``(index, stored result or the exception it raised)`` for each pending job as it finishes on
    ``pool``; a pool stopped meanwhile ends this with :class:`Stopped`."""
    ex, futures = pool.executor(), {}
    for i in pending:
        try:
            futures[ex.submit(compute, jobs[i])] = i
        except Exception as exc:  # e.g. a job that does not pickle, a pool already broken
            yield i, exc
    for fut in as_completed(futures):
        if pool.stopped:
            raise Stopped
        i = futures[fut]
        try:
            yield i, cache.store(*keys[i], fut.result())  # TypeError: a result JSON cannot hold
        except Exception as exc:
            yield i, exc


def combined(desc: str, rounds: list[SweepStats], start: float) -> SweepStats:
    """The stats of several sweeps as one (``start``: when the first began)."""
    total = lambda field: sum(getattr(r, field) for r in rounds)
    return SweepStats(desc, total("total"), total("cached"), total("computed"), time.perf_counter() - start,
                      total("run_s"), total("failed"), tuple(f for r in rounds for f in r.failures))


# what a join adds to a measured run (the formula's keys, every check's): never asked of its entry
JOINED = frozenset().union(*CHECK_KEYS.values(), *(c.compare_keys for c in registry.CHAINS.values()))


def measure(jobs: list[Job], pool: Pool, desc: str = "sweep", progress: bool = True, needs: tuple[str, ...] = (),
            checks: tuple[str, ...] = ()) -> tuple[list[dict | Failure], SweepStats]:
    """Results of ``jobs`` as a scene reads them (:func:`sweep`), each measured run joined
    (``Chain.join``) with the formula at its speed and with each check of ``checks``
    (``reports.adapter.CHECKS``) at its measured speed: the checks are a second wave of jobs on
    ``pool``, after the runs they depend on, each cached apart. A run whose check failed is that
    check's :class:`Failure`; other tasks' results are as computed. ``needs``: what the caller reads
    of the joined result (the part the run's entry holds is asked of it)."""
    start = time.perf_counter()
    runs, first = sweep(jobs, pool, desc, progress, tuple(set(needs) - JOINED))
    measured = [i for i, (job, r) in enumerate(zip(jobs, runs)) if job.task == "measure" and not failed(r)]
    wanted = [(i, Job(name, jobs[i].cfg, speed=runs[i]["speed"])) for i in measured for name in checks]
    found, second = sweep([job for _, job in wanted], pool, f"{desc}: checks", progress)
    results = list(runs)
    by_run: dict[int, dict] = {i: {} for i in measured}
    for (i, job), result in zip(wanted, found):
        by_run[i][job.task] = result
    for i, got in by_run.items():
        bad = next((r for r in got.values() if failed(r)), None)
        results[i] = bad or registry.chain(jobs[i].cfg.chain).join(jobs[i].cfg, runs[i], got)
    return results, combined(desc, [first, second], start)


T = TypeVar("T")
Request = list[SimulationConfig]  # the runs a search needs next
# yields what it needs, is sent their results (a failed run's: its Failure), returns T
Search = Generator[Request, list[dict], T]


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
    """The measured result of one run (a :class:`Failure` where it failed)."""
    (result,) = yield [cfg]
    return result


SEARCH_CHECKS = ("solver",)  # what a search is sent with each run: the solver's tail beside it (antiresonance)


def search(run: Search[T], pool: Pool, desc: str = "search", progress: bool = True) -> tuple[T, SweepStats]:
    """Drive ``run`` on ``pool``: each request is one sweep of ``measure`` jobs, each run joined with
    the formula and ``SEARCH_CHECKS`` (:func:`measure`); the stats add up. A failed run is sent to
    the search as its :class:`Failure`."""
    start, rounds = time.perf_counter(), []

    def answer(request: Request) -> list[dict]:
        results, stats = measure([Job("measure", cfg) for cfg in request], pool, f"{desc} ({len(rounds) + 1})",
                                 progress, checks=SEARCH_CHECKS)
        rounds.append(stats)
        return results

    value = drive(run, answer)
    return value, combined(desc, rounds, start)
