"""``nanoptera report``: build every scene, write ``reports/build/nanoptera.tex`` and compile it.

One part per chain, in the registry's order; a last part records how the report was made (code
version, executor, per-scene run times, cached and computed runs, the parameters of every run, and
the estimated time of the full version from this build's mean run time).
"""
from __future__ import annotations

import json
import platform
import time
from dataclasses import dataclass
from pathlib import Path

from nanoptera.numerics import compiled

from . import cache, latex, scenes
from .registry import CHAINS
from .sweep import Pool



@dataclass(frozen=True)
class Report:
    tex: Path
    pdf: Path | None
    message: str
    wall_s: float
    runs: list[scenes.SceneRun]


def _unique_jobs(quick: bool) -> dict[str, object]:
    """Every distinct run of the report (scenes share runs through the cache)."""
    jobs = {}
    for sc in scenes.SCENES.values():
        for j in sc.jobs(quick):
            jobs[json.dumps([j.kind, j.params()], sort_keys=True)] = j
    return jobs


def provenance(runs: list[scenes.SceneRun], quick: bool, pool: Pool, wall_s: float) -> str:
    """The record of how the report was made, as LaTeX."""
    rows = [[f"\\texttt{{{latex.escape(r.scene.name)}}}", latex.escape(r.scene.label), str(r.stats.total),
             str(r.stats.cached), str(r.stats.computed), f"{r.stats.run_s:.1f}", f"{r.wall_s:.1f}"] for r in runs]
    table = latex.table(["scene", "paper", "runs", "cached", "computed", "run s", "scene s"], rows,
                        "Scenes of this build: runs, cache hits, summed compute time of the computed runs, "
                        "and wall time of the scene (sweep and drawing).", "llrrrrr")
    quick_jobs, full_jobs = _unique_jobs(True), _unique_jobs(False)
    times = [r.get("compute_s") for j in _unique_jobs(quick).values()
             if (r := cache.lookup(j.kind, j.params())) is not None and r.get("compute_s") is not None]
    mean = sum(times) / len(times) if times else None
    estimate = (f"about {len(full_jobs) * mean / pool.workers / 3600:.1f} hours on {pool.workers} workers "
                f"({len(full_jobs)} runs at this build's mean of {mean:.0f} s a run; full runs that extend "
                "towards $t_{\\max}$ take up to 4 times longer)") if mean else "unknown (no timed runs)"
    params = "\n".join(f"\\item \\texttt{{{latex.escape(json.dumps(j.params(), sort_keys=True))}}}"
                       for j in _unique_jobs(quick).values())
    return (
        "\\section{Build}\n\\begin{itemize}\n"
        f"\\item version: \\texttt{{{'quick' if quick else 'full'}}}; code version (hash of the sources behind "
        f"cached results): \\texttt{{{cache.code_version()}}}; Python {platform.python_version()}\n"
        f"\\item executor: {latex.escape(pool.describe())}; built in {wall_s:.0f} s\n"
        f"\\item simulation kernel: {latex.escape(compiled.describe())}\n"
        f"\\item distinct simulations: {len(quick_jobs)} in the quick version, {len(full_jobs)} in the full one; "
        f"the full version takes {estimate}\n\\end{{itemize}}\n" + table +
        "\\section{Parameters of every run}\n{\\scriptsize\\begin{itemize}\n" + params + "\n\\end{itemize}}\n")


def write_report(quick: bool, pool: Pool, compile_pdf: bool = True, progress: bool = True,
                 names: list[str] | None = None) -> Report:
    """Build the scenes (all, or ``names``), write the document and its figures, compile it when
    LaTeX is available."""
    start = time.perf_counter()
    runs = [scenes.build(name, quick, pool, progress) for name in names or scenes.SCENES]
    parts = {c.title: "".join(r.output.latex for r in runs if r.scene.chain == name) for name, c in CHAINS.items()}
    wall = time.perf_counter() - start
    tex = scenes.BUILD / "nanoptera.tex"
    tex.write_text(latex.render(parts, provenance(runs, quick, pool, wall), "Nanoptera in woodpile and diatomic "
                                "granular chains, re-derived" + (" (quick version)" if quick else "")))
    pdf, message = latex.compile_pdf(tex) if compile_pdf else (None, "not compiled (--no-pdf)")
    return Report(tex, pdf, message, time.perf_counter() - start, runs)
