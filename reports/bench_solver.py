"""The nanopteron solver's timings in the benchmark: over every point of the report's solver grids
(F:Woodpile, F:Diatomic) on a pool of workers, with the exact-core prediction held to it there, and
against the runs the report plans, at each run's measured speed (wall time per tail and each one's
accuracy).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from functools import partial

import numpy as np

from nanoptera.errors import NanopteraError, NoWaveError, SolverError

from .bench_runs import cases
from .registry import chain
from .scenes.exact import EXACT_ETA_MAX

SOLVER_WORKERS = 2  # the machine the timing target is for has 2 cores
QUICK_GRID = 24  # grid points per figure timed by the quick bench


def _solve_point(point: tuple) -> dict:
    """The solver at one grid point (a pool task): its wall time, resolved or not, or its error line;
    and the exact-core prediction there (``predict_exact``, every correction): its wall time and
    its ratio to the solver's tail (None where either gives none)."""
    name, d, e, h, a, k = point
    ad = chain(name)
    start = time.perf_counter()
    try:
        r = ad.nanopteron(alpha=a, delta=d, eta=h, k=k, speed=ad.speed(alpha=a, delta=d, eps=e))
        out = {"wall_s": time.perf_counter() - start, "resolved": r["resolved"], "error": None}
    except (SolverError, NoWaveError) as exc:  # no wave at this point, or none the solver reaches
        return {"wall_s": time.perf_counter() - start, "resolved": False, "error": str(exc), "exact_wall_s": None,
                "exact_ratio": None, "eta": h}
    start = time.perf_counter()
    try:
        p = ad.predict_exact(ad.config(alpha=a, delta=d, eps=e, eta=h, k=k))["amplitude_v"]
    except NanopteraError:  # the asymptotics give no number here
        p = None
    ratio = p / r["raw_amplitude_v"] if p is not None and r["resolved"] else None
    return out | {"exact_wall_s": time.perf_counter() - start, "exact_ratio": ratio, "eta": h}


def exact_summary(done: list[dict]) -> dict:
    """The exact-core prediction over a figure's points the solver resolves at eta <= 0.25: how many
    it predicts, how many within 10% and 2% of the solver, the largest and median deviation, and its
    median time a point."""
    resolved = [r for r in done if r["resolved"] and r["eta"] <= EXACT_ETA_MAX]
    dev = [abs(r["exact_ratio"] - 1) for r in resolved if r["exact_ratio"] is not None]
    walls = [r["exact_wall_s"] for r in done if r["exact_wall_s"] is not None]
    return {"points": len(resolved), "predicted": len(dev), "within_10pct": sum(d <= 0.1 for d in dev),
            "within_2pct": sum(d <= 0.02 for d in dev), "max_deviation": max(dev) if dev else None,
            "median_deviation": float(np.median(dev)) if dev else None,
            "per_point_s": float(np.median(walls)) if walls else None}


def grids() -> dict[str, Callable[[], list]]:
    """The report's figure grids the solver is timed on, by label (F:Woodpile's two and F:Diatomic),
    each a function giving its jobs."""
    from .scenes.diatomic import diatomic_jobs
    from .scenes.woodpile import WOODPILE_GRIDS, woodpile_jobs

    return {f"F:Woodpile k={g.k:g}": partial(woodpile_jobs, g, False) for g in WOODPILE_GRIDS} | {
        "F:Diatomic": partial(diatomic_jobs, False)}


def solver_grid(quick: bool) -> dict:
    """The solver over every point of the F:Woodpile grids and F:Diatomic (nominal speeds; quick: the
    first ``QUICK_GRID`` points of each), timed on ``SOLVER_WORKERS`` processes: total wall time, per
    point, resolved and failed counts; and the exact-core prediction against it (:func:`exact_summary`)."""
    from concurrent.futures import ProcessPoolExecutor

    figures = {label: jobs() for label, jobs in grids().items()}
    out = {}
    with ProcessPoolExecutor(SOLVER_WORKERS) as pool:
        list(pool.map(_solve_point, [("diatomic", 5.0, 0.5, 0.3, None, 1.0)] * SOLVER_WORKERS))  # warm the workers
        for label, jobs in figures.items():
            jobs = jobs[:QUICK_GRID] if quick else jobs
            pts = [(j.cfg.chain, j.cfg.delta, j.cfg.eps, j.cfg.eta, j.cfg.alpha, j.cfg.k) for j in jobs]
            start = time.perf_counter()
            done = list(pool.map(_solve_point, pts))
            total = time.perf_counter() - start
            out[label] = {"points": len(pts), "wall_s": total, "per_point_s": float(np.median([r["wall_s"] for r in done])),
                          "resolved": sum(r["resolved"] for r in done), "failed": sum(r["error"] is not None for r in done),
                          "errors": sorted({r["error"] for r in done if r["error"]})[:3], "exact_core": exact_summary(done)}
    return out


def solver_against_runs(quick: bool, model: str | None = None) -> dict:
    """Per case: the run the report plans to 1% (FIGURE_RUN) and the solver at the run's measured
    speed -- wall time per tail, their relative difference, and each one's accuracy (the run's error
    estimate; the solver's floor and precision), against which the timings are compared."""
    from .registry import FIGURE_RUN
    out = {}
    for case in cases(quick, model):
        ad = chain(case.cfg.chain)
        cfg = replace(case.cfg, **FIGURE_RUN)
        start = time.perf_counter()  # the whole planned run, every trial of its plan
        run = ad.measure(cfg, progress=False, use_cache=False)
        run_wall = time.perf_counter() - start
        solved = ad.wave.resolved(ad.wave_values(cfg), speed=run["speed"])
        out[case.name] = {"simulation_wall_s": run_wall, "simulation_error": run["error"],
                          "simulation_converged": run["converged"], "solver_wall_s": solved["wall_s"],
                          "solver_floor": solved["floor"], "solver_precision": solved["precision"],
                          "relative_difference": abs(solved["raw_amplitude_v"] / run["raw_amplitude_v"] - 1),
                          "speedup": run_wall / solved["wall_s"]}
    return out
