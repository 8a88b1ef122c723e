"""``nanoptera report``: build every scene, write ``reports/build/nanoptera.tex`` and compile it.

One part per chain, in the registry's order; a last part records how the report was made (code
version, executor, per-scene run times, cached and computed runs, the parameters of every run, and
the estimated time of the full version from this build's mean run time).

A scene that cannot be built does not stop the report: every other scene is built, the failure is
stated in the scene's place (the scene, the parameters of each failed run, the error line), the
build record counts it, and :attr:`Report.failures` and :attr:`Report.summary` say what failed, for
the command line to print and exit non-zero. A cache folder that cannot be written or a cluster
that does not answer is no scene's failure: it stops the report, one line, before computing.
"""
from __future__ import annotations

import contextlib
import json
import platform
import sys
import threading
import time
from concurrent.futures import BrokenExecutor, Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

from nanoptera.numerics import compiled
from nanoptera.numerics.simulate import compile_kernels

from . import cache, latex, scenes
from .cache import CacheError
from nanoptera.derive.models import SHIPPED

from .registry import chain
from .scenes.base import SceneFailed, SceneFailure
from .sweep import Job, MissingExtra, Pool, error_line, failed, gather, search, sweep


@dataclass(frozen=True)
class Report:
    """``runs``: the scenes built; ``failures``: those that were not, in the report's order."""

    tex: Path
    pdf: Path | None
    message: str
    wall_s: float
    runs: list[scenes.SceneRun]
    failures: list[SceneFailure] = field(default_factory=list)
    computed_ahead: int = 0  # jobs the prefetch computed (:func:`prefetch`); the scenes then read them

    @property
    def failed_runs(self) -> int:
        """Runs that failed in scenes built without them (searches)."""
        return sum(r.stats.failed for r in self.runs)

    @property
    def ok(self) -> bool:
        return not self.failures and not self.failed_runs

    @property
    def summary(self) -> str:
        """One line: what failed (empty when nothing did)."""
        parts = []
        if self.failures:
            total = len(self.failures) + len(self.runs)
            parts.append(f"{len(self.failures)} of {total} scenes not built, stated in place in {self.tex} ("
                         + "; ".join(f.line() for f in self.failures) + ")")
        if self.failed_runs:
            names = ", ".join(r.scene.name for r in self.runs if r.stats.failed)
            parts.append(f"{self.failed_runs} runs failed in scenes built without them ({names})")
        return "; ".join(parts)


def _unique_jobs(quick: bool) -> dict[str, object]:
    """Every distinct run of the report (scenes share runs through the cache; a scene whose runs
    cannot even be listed is left out: its failure is stated in its place)."""
    jobs = {}
    for sc in scenes.SCENES.values():
        try:
            for j in sc.jobs(quick):
                jobs[json.dumps([j.kind, j.params()], sort_keys=True)] = j
        except Exception:
            continue
    return jobs


def provenance(runs: list[scenes.SceneRun], quick: bool, pool: Pool, wall_s: float,
               failures: list[SceneFailure] = ()) -> str:
    """The record of how the report was made, as LaTeX."""
    rows = [[f"\\texttt{{{latex.escape(r.scene.name)}}}", latex.escape(r.scene.label), str(r.stats.total),
             str(r.stats.cached), str(r.stats.computed), str(r.stats.failed), f"{r.stats.run_s:.1f}",
             f"{r.wall_s:.1f}"] for r in runs]
    rows += [[f"\\texttt{{{latex.escape(f.scene.name)}}} (not built)", latex.escape(f.scene.label)]
             + ([str(f.stats.total), str(f.stats.cached), str(f.stats.computed), str(f.stats.failed),
                 f"{f.stats.run_s:.1f}"] if f.stats else ["--"] * 5) + [f"{f.wall_s:.1f}"] for f in failures]
    table = latex.long_table(["scene", "paper", "jobs", "cached", "computed", "failed", "job s", "scene s"], rows,
                        "Scenes of this build: jobs (runs, the checks they are joined with, tables), cache hits, jobs "
                        "computed and failed, summed compute time of the computed jobs, and wall time of the scene "
                        "(its jobs not computed ahead, and drawing).", "llrrrrrr")
    failed = ("\\item not built: " + ", ".join(f"\\texttt{{{latex.escape(f.scene.name)}}}" for f in failures)
              + " (each failure is stated in the scene's place)\n") if failures else ""
    quick_jobs, full_jobs = _unique_jobs(True), _unique_jobs(False)
    times = [r.get("compute_s") for j in _unique_jobs(quick).values()
             if (r := cache.lookup(j.kind, j.params())) is not None and r.get("compute_s") is not None]
    mean = sum(times) / len(times) if times else None
    estimate = (f"about {len(full_jobs) * mean / pool.workers / 3600:.1f} hours on {pool.workers} workers "
                f"({len(full_jobs)} runs at this build's mean of {mean:.0f} s a run; full runs that extend "
                "towards $t_{\\max}$ take up to 4 times longer)") if mean else "unknown (no timed runs)"
    versions = ", ".join(f"{word} \\texttt{{{cache.code_version(word)}}}" for word in ("simulation", "solver", "exact"))
    return (
        "\\section{Build}\n\\begin{itemize}\n"
        f"\\item version: \\texttt{{{'quick' if quick else 'full'}}}; code versions (hashes of the sources behind "
        f"cached results): {versions}; Python {platform.python_version()}\n"
        f"\\item executor: {latex.escape(pool.describe())}; built in {wall_s:.0f} s\n"
        f"\\item simulation kernel: {latex.escape(compiled.describe())}\n"
        "\\item moving window (e:window): applied once a sample interval, not at every time step as in the "
        "paper, so that a time-step refinement keeps the absorber fixed (\\texttt{numerics/window.py})\n"
        f"\\item distinct simulations: {len(quick_jobs)} in the quick version, {len(full_jobs)} in the full one; "
        f"the full version takes {estimate}\n" + failed + "\\end{itemize}\n" + table +
        "\\section{Parameters of every run}\n" + parameter_tables(list(_unique_jobs(quick).values())))


def _flat(params: dict, prefix: str = "") -> dict[str, object]:
    """A job's parameters one level deep (a nested configuration's fields by their own names)."""
    out = {}
    for key, value in params.items():
        if isinstance(value, dict):
            out |= _flat(value, "" if key == "cfg" else f"{prefix}{key}.")
        else:
            out[prefix + key] = value
    return out


def _cell(value) -> str:
    return "--" if value is None else latex.escape(f"{value:.10g}" if isinstance(value, float) else str(value))


def parameter_tables(jobs: list) -> str:
    """The parameters of every run, a table a kind of job (its cache folder): the parameters shared
    by every run of the kind in a line, a column each for those that vary, a row a run."""
    kinds: dict[str, list[dict]] = {}
    for job in jobs:
        kinds.setdefault(job.kind, []).append(_flat(job.params()))
    out = []
    for kind, rows in kinds.items():
        names = list(dict.fromkeys(name for row in rows for name in row))
        varies = [n for n in names if len({json.dumps(row.get(n), default=str) for row in rows}) > 1]
        shared = ", ".join(f"{latex.escape(n)} = {_cell(rows[0].get(n))}" for n in names if n not in varies)
        what = f"\\texttt{{{latex.escape(kind)}}}: {len(rows)} run{'s' if len(rows) > 1 else ''}"
        if not varies:
            out.append(f"{what}, with {shared}.\n")
            continue
        out.append(latex.long_table([latex.escape(n) for n in varies], [[_cell(row.get(n)) for n in varies] for row in rows],
                                    f"{what}; every one with {shared or 'nothing in common'}.", "r" * len(varies)))
    return "\n".join(out)


FINDINGS = "findings.md"  # beside the .tex: what each scene of the build found, as Markdown


def findings(runs: list[scenes.SceneRun]) -> list[tuple[scenes.Scene, str]]:
    """Each built scene that states a finding (:attr:`.scenes.base.Output.finding`), with it."""
    return [(r.scene, r.output.finding) for r in runs if r.output.finding]


def findings_table(found: list[tuple[scenes.Scene, str]]) -> str:
    """The report's summary of :func:`findings`: a row a scene, its paper label and what it found."""
    rows = [[f"\\texttt{{{latex.escape(sc.name)}}}", latex.escape(sc.label), text] for sc, text in found]
    if not rows:
        return ""
    return "\\section*{What this build found}\n" + latex.long_table(
        ["scene", "paper", "found"], rows, "What each scene of this build found, in its own words and numbers; "
        "its section gives the evidence.", "llp{0.5\\textwidth}")


def findings_markdown(found: list[tuple[scenes.Scene, str]], quick: bool) -> str:
    """:func:`findings_table` as Markdown (``reports/build/findings.md``), for a reader without LaTeX."""
    lines = [f"# What this build found ({'quick' if quick else 'full'} report)", "",
             "Each row is computed by the scene named; its section of `nanoptera.tex` gives the evidence.", "",
             "| scene | paper | found |", "|---|---|---|"]
    lines += [f"| `{sc.name}` | {sc.label} | {latex.plain(text).replace('|', '/')} |" for sc, text in found]
    return "\n".join(lines) + "\n"


BUILD_RECORD = "build.json"  # beside the .tex: how long the build took, by phase and by scene (nanoptera bench reads it)


def build_record(quick: bool, pool: Pool, wall_s: float, phases: dict[str, float], runs: list[scenes.SceneRun],
                 failures: list[SceneFailure]) -> dict:
    """The build's times: in all (to the document written), the computing ahead by phase
    (:func:`prefetch`), and each scene's own (its jobs not computed ahead, and drawing), with its
    jobs and how many were cached, computed and failed."""
    scene = lambda b: {"scene": b.scene.name, "label": b.scene.label, "scene_s": b.wall_s,
                       "built": isinstance(b, scenes.SceneRun)} | (
        {"jobs": b.stats.total, "cached_jobs": b.stats.cached, "computed_jobs": b.stats.computed,
         "failed_jobs": b.stats.failed}
        if b.stats else {})
    return {"quick": quick, "executor": pool.describe(), "wall_s": wall_s, "ahead_s": phases,
            "scenes": [scene(b) for b in [*runs, *failures]]}


SWITCH_INTERVAL_S = 5e-4  # the interpreter's thread switch interval while a report is built (default 5e-3)


@contextlib.contextmanager
def _switching(interval: float) -> Iterator[None]:
    """The interpreter's thread switch interval (:func:`sys.setswitchinterval`) set to ``interval``
    for the block, then restored. The prefetch thread makes many short waits (a cache file read, a
    job handed to the pool) beside a thread that computes (SymPy, drawing); after each it waits for
    the computing thread to let the interpreter go, which that thread does once a switch interval,
    so that a millisecond's bookkeeping takes tens while the pool's workers wait for their jobs."""
    before = sys.getswitchinterval()
    sys.setswitchinterval(interval)
    try:
        yield
    finally:
        sys.setswitchinterval(before)


def write_report(quick: bool, pool: Pool, compile_pdf: bool = True, progress: bool = True,
                 names: list[str] | None = None) -> Report:
    """Build the scenes (all, or ``names``), write the document and its figures, compile it when
    LaTeX is available. Every scene's runs, their checks and its fixed tables are listed and computed
    ahead on the pool (:func:`prefetch`, in a thread of its own) while the scenes that need none are
    built here; then the others, from the cache. A scene that fails is stated in its place
    (:class:`SceneFailure`) and the others are built; :attr:`Report.summary` says what failed."""
    start = time.perf_counter()
    chosen = names or list(scenes.SCENES)
    ahead = [scenes.SCENES[name] for name in chosen if scenes.SCENES[name].computes]
    ready = {sc.name: threading.Event() for sc in ahead}
    pool.start()  # its workers forked before this process runs a second thread
    with _switching(SWITCH_INTERVAL_S), ThreadPoolExecutor(1) as background:
        fetched = background.submit(prefetch, ahead, pool, progress, quick, ready)
        try:
            built = {name: _build(name, quick, pool, progress) for name in chosen if scenes.SCENES[name] not in ahead}
            for sc in ahead:  # each as soon as what it reads is in the cache, while the pool computes the rest
                ready[sc.name].wait()
                built[sc.name] = _build(sc.name, quick, pool, progress)
            phases, computed_ahead = fetched.result()
        except BaseException:  # an interrupt: the prefetch waits on the pool, so stop it before waiting for that
            pool.stop()
            raise
    built = [built[name] for name in chosen]
    runs = [b for b in built if isinstance(b, scenes.SceneRun)]
    failures = [b for b in built if isinstance(b, SceneFailure)]
    text = lambda b: b.output.latex if isinstance(b, scenes.SceneRun) else b.latex()
    parts = {c.title: "".join(text(b) for b in built if b.scene.chain == c.name) for c in map(chain, SHIPPED)}
    wall = time.perf_counter() - start
    tex = scenes.base.BUILD / "nanoptera.tex"
    tex.parent.mkdir(parents=True, exist_ok=True)
    tex.write_text(latex.render(parts, provenance(runs, quick, pool, wall, failures), "Nanoptera in woodpile and "
                                "diatomic granular chains, re-derived" + (" (quick version)" if quick else ""),
                                findings_table(findings(runs))))
    (tex.parent / FINDINGS).write_text(findings_markdown(findings(runs), quick))
    (tex.parent / BUILD_RECORD).write_text(json.dumps(build_record(quick, pool, wall, phases, runs, failures), indent=1))
    pdf, message = latex.compile_pdf(tex) if compile_pdf else (None, "not compiled (--no-pdf)")
    return Report(tex, pdf, message, time.perf_counter() - start, runs, failures, computed_ahead)


def listing(names: list[str], quick: bool) -> dict[str, tuple[list[Job], list[Job]]]:
    """Each of the scenes ``names``' runs and, for a scene without a search, its tables: what
    :func:`prefetch` computes for it. Run on the pool, a model's scenes in one call: listing reads
    the model's generated functions, which one worker builds (or reads) while another builds the
    next model's and the report's own process builds the scenes that need no runs."""
    out = {}
    for name in names:
        sc = scenes.SCENES[name]
        out[name] = sc.jobs(quick), (sc.tables(quick, None) if sc.tables is not None and sc.search is None else [])
    for name in {job.cfg.chain for jobs, _ in out.values() for job in jobs}:
        chain(name).inputs_digest  # here, where the functions are loaded: the report's process reads it
    return out


def _plan(ahead: list[scenes.Scene], quick: bool,
          pool: Pool) -> tuple[dict[Job, set[str]], list[Job], dict[str, list[Job]]]:
    """What :func:`prefetch` computes for the scenes ``ahead``, listed on ``pool`` a model at a time
    (:func:`listing`): each distinct run with the checks of every scene that reads it, the tables of
    the scenes without a search, and each listed scene's runs. The scenes of a model whose jobs
    cannot all be listed are left to their builds, which state why."""
    ex = pool.executor()
    models: dict[str, list[str]] = {}
    for sc in ahead:
        models.setdefault(sc.chain, []).append(sc.name)
    listed = [ex.submit(listing, names, quick) for names in models.values()]
    plan: dict[Job, set[str]] = {}
    tables: list[Job] = []
    jobs_of: dict[str, list[Job]] = {}
    for fut in listed:
        try:
            found = fut.result()
        except Exception:
            continue
        for name, (jobs, more) in found.items():
            for job in jobs:
                plan.setdefault(job, set()).update(scenes.SCENES[name].checks)
            tables += more
            jobs_of[name] = jobs
    return plan, list(dict.fromkeys(tables)), jobs_of


def prefetch(ahead: list[scenes.Scene], pool: Pool, progress: bool, quick: bool = True,
             ready: dict[str, threading.Event] | None = None) -> tuple[dict[str, float], int]:
    """Compute into the cache every run and fixed table of the scenes ``ahead`` (:func:`_plan`) on
    ``pool`` (one sweep, so that the pool is never short of work while a scene draws); then drive
    the scenes' searches, which start from those runs; then, in one last sweep, each run's checks at
    its measured speed with the tables the searches' results call for (an anti-resonance's zeros by
    the exact core), so that the longest of them runs beside the others. It returns the wall time of
    each phase (:data:`BUILD_RECORD`) and how many jobs it computed, and fails nowhere: each scene's
    build reads its results from the cache, and a job that failed, or a search that could not be
    driven, is tried again there and stated. ``ready``: an event a scene, set once everything the
    scene reads is in the cache (all of them by the end, whatever happened), so that a scene is built
    while the pool computes the rest."""
    try:
        start = time.perf_counter()
        warming = _warm(ahead, pool)
        plan, tables, jobs_of = _plan(ahead, quick, pool)
        listing_s = time.perf_counter() - start
        # the tables first: each is one long job, which would otherwise end the sweep on one worker
        results, first = sweep([*tables, *plan], pool, "every scene: runs and tables", progress)
        runs = results[len(tables):]
        speeds = {job: r["speed"] for job, r in zip(plan, runs) if job.task == "measure" and not failed(r)}
        checks = _in_build_order(ahead, jobs_of, speeds, plan)
        # the searches' tables first: one of them (an exact-core zero) may take as long as all the checks
        start = time.perf_counter()
        found, searched = _search_tables([sc for sc in ahead if sc.search is not None], quick, pool, progress)
        searches = time.perf_counter() - start
        last_jobs = [job for more in found.values() for job in more] + checks
        waiting = {name: {Job(check, job.cfg, speed=speeds[job]) for job in jobs if job in speeds
                          for check in scenes.SCENES[name].checks} | set(found.get(name, ()))
                   for name, jobs in jobs_of.items()}
        for name in [name for name, jobs in waiting.items() if not jobs and ready]:
            ready[name].set()
        _, last = sweep(last_jobs, pool, "every scene: the searches' tables, and checks at the measured speeds",
                        progress, done=lambda i: _arrived(last_jobs[i], waiting, ready))
        _warmed(warming)
    finally:  # a scene whose jobs could not be listed, or a prefetch stopped: each build computes or states it
        for event in (ready or {}).values():
            event.set()
    return ({"listing": listing_s, "runs_and_tables": first.wall_s, "searches": searches,
             "checks_and_search_tables": last.wall_s}, first.computed + searched + last.computed)


def _in_build_order(ahead: list[scenes.Scene], jobs_of: dict[str, list[Job]], speeds: dict[Job, float],
                    plan: dict[Job, set[str]]) -> list[Job]:
    """Each measured run's checks at its measured speed (``speeds``; ``plan``: the names of those
    its scenes read), ordered by the first scene of ``ahead`` that reads each. The report's process
    builds those scenes in that order, each once what it reads is in the cache, so a scene is
    drawn while the pool computes the checks of the scenes after it, not after every check."""
    first: dict[tuple[Job, str], int] = {}
    for rank, sc in enumerate(ahead):
        for job in jobs_of.get(sc.name, ()):
            for name in sc.checks:
                first.setdefault((job, name), rank)
    wanted = sorted(((job, name) for job in speeds for name in sorted(plan[job])), key=first.__getitem__)
    return [Job(name, job.cfg, speed=speeds[job]) for job, name in wanted]


def _warm(ahead: list[scenes.Scene], pool: Pool) -> Future | None:
    """The compiled loops made ready on one worker of a local pool
    (:func:`~nanoptera.numerics.simulate.compile_kernels`), submitted before the listings where a
    scene ``ahead`` has runs: a cold machine's compilation then runs beside the listing of the
    models on the other workers, not in a first run the others' first runs wait for (the workers
    share the machine's compiled loops, :attr:`Pool.local`)."""
    return pool.executor().submit(compile_kernels) if pool.local and any(sc.measures for sc in ahead) else None


def _warmed(warming: Future | None) -> None:
    """What the warm-up raised, raised (a bug: every run takes the loops it compiles); a worker that
    died under it is the sweeps' concern, which gave its runs a fresh pool."""
    try:
        if warming is not None:
            warming.result()
    except BrokenExecutor:
        pass


def _arrived(job: Job, waiting: dict[str, set[Job]], ready: dict[str, threading.Event] | None) -> None:
    """``job``'s result is in the cache: each scene waiting on nothing else is ready to be built."""
    for name, jobs in waiting.items():
        if job in jobs:
            jobs.discard(job)
            if not jobs and ready:
                ready[name].set()


def _search_tables(searched: list[scenes.Scene], quick: bool, pool: Pool,
                   progress: bool) -> tuple[dict[str, list[Job]], int]:
    """The tables of each of the ``searched`` scenes at its search's results, the searches driven on
    ``pool`` in lockstep, and how many jobs the searches computed; none where a search cannot be
    driven (its scene's build states why)."""
    try:
        found, stats = search(gather([sc.search(quick) for sc in searched]), pool, "every scene: searches", progress)
        return ({sc.name: sc.tables(quick, result) if sc.tables is not None else []
                 for sc, result in zip(searched, found)}, stats.computed)
    except Exception:  # the scene's build meets it again and states it in the scene's place
        return {}, 0


def _build(name: str, quick: bool, pool: Pool, progress: bool) -> scenes.SceneRun | SceneFailure:
    """One scene, or why it could not be built; a setting that stops every scene (the cache folder,
    the cluster) is raised, and so is an interrupt."""
    start = time.perf_counter()
    try:
        return scenes.build(name, quick, pool, progress)
    except (CacheError, MissingExtra):
        raise
    except SceneFailed as exc:
        return exc.failure
    except Exception as exc:
        return SceneFailure(scenes.SCENES[name], quick, error_line(exc), wall_s=time.perf_counter() - start)
