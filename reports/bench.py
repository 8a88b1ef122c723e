"""``nanoptera bench``: speed against error for every integrator (work-precision), and timings of the
predict path and the nanopteron solver.

For each of the cases (:mod:`.bench_runs`) every scheme runs at several steps a period
(``solve_ivp`` at several tolerances) from the same leading-order wave; each point records the
relative error of the tail amplitude of ``v`` against a Blanes-Moan reference, an energy error, wall
time and force evaluations, with the numpy kernel and, where numba is installed, the compiled one
(same errors bit for bit: ``summary.compiled_speedup.identical_errors``); the costs at a target
error and the speedups are summarised (:mod:`.bench_costs`). Also timed: ``nanoptera predict`` on a
warm cache (:func:`predict_timings`), ``nanoptera nanopteron`` on the models without an adapter
(:func:`nanopteron_timings`), the solver (:mod:`.bench_solver`), a plain C loop beside the compiled
advance (:mod:`.bench_c`), a scene's sweep on a Dask cluster of 1 and 2 workers
(:mod:`.bench_cluster`) and the report from an empty cache, by phase, scene and kind of result
(:mod:`.bench_report`: the quick version with ``--quick``, else the full one). Timings are printed,
never asserted.
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from nanoptera.numerics.integrators import EXACT_LINEAR

from .bench_cluster import cluster_scaling
from .bench_report import report_timing
from .bench_costs import TARGET, batched_points, batched_speedup_by_sites, summarise
from .bench_runs import (absolute_state, cases, configure, energy_error, error, kernels, point, reference, series,
                         settings, timed_kernels, wave)
from .bench_solver import solver_against_runs, solver_grid
from .cache import plain
from .output import strict
from .scenes.base import BUILD

__all__ = ["BUILD", "absolute_state", "benchmark", "energy_error", "figure", "predict_timings", "run", "table",
           "wave"]


def benchmark(quick: bool, progress=print, model: str | None = None) -> dict:
    points, refs, tails, speedups, by_sites = [], {}, {}, {}, {}
    for case in cases(quick, model):
        ref, ref_sites, refs[case.name] = reference(case)
        difference = error(ref_sites.amplitude_v, ref.amplitude_v)
        tails[case.name] = {"amplitude_v": ref.amplitude_v, "noise_floor": ref.noise_floor,
                            "resolved": ref.resolved, "wavenumber": ref.wavenumber,
                            "amplitude_v_sites": ref_sites.amplitude_v, "sites_resolved": ref_sites.resolved,
                            "measurements_difference": difference}
        progress(f"{case.name}: reference tail {ref.amplitude_v:.3e} (floor {ref.noise_floor:.1e}, "
                 f"resolved {ref.resolved}), error estimate {refs[case.name]:.2e}; site by site "
                 f"{ref_sites.amplitude_v:.3e}, {difference:.1e} apart")
        for scheme, values in settings(quick).items():
            if scheme in EXACT_LINEAR and not hasattr(case.cfg.lattice(), "resonator_flow"):
                continue  # a chain without a linear part to solve exactly
            for v, kernel in ((v, k) for v in values for k in kernels(configure(case.cfg, scheme, v))):
                points.append(point(case, scheme, v, ref.amplitude_v, kernel, ref_sites.amplitude_v))
                progress(f"  {series(points[-1]):23s} {v:8.2g}  error {points[-1]['error']:.2e}  "
                         f"evals {points[-1]['force_evals']:8d}  wall {points[-1]['wall_s']:7.2f}s")
        if case.name == "woodpile-easy":
            for kernel in timed_kernels():
                pt, speedups[kernel] = batched_points(case, ref.amplitude_v, 8 if quick else 16, kernel)
                points.append(pt)
                by_sites[kernel] = batched_speedup_by_sites(case, 8 if quick else 16, kernel)
    return {"quick": quick, "points": points, "reference_error": refs, "reference_tail": tails,
            "summary": summarise(points, refs, speedups, cases(quick, model)[0]) | {"batched_speedup_by_sites": by_sites}}



def table(result: dict) -> str:
    head = (f"{'case':15s} {'scheme':27s} {'setting':>8s} {'error':>9s} {'sites':>9s} {'energy':>9s} {'evals':>9s} "
            f"{'wall s':>8s}")
    rows = [head]
    for p in result["points"]:
        cell = lambda key: f"{p[key]:9.2e}" if p.get(key) is not None else f"{'-':>9s}"
        rows.append(f"{p['case']:15s} {series(p):27s} {p['setting']:8.2g} {p['error']:9.2e} {cell('error_sites')} "
                    f"{cell('energy_error')} {p['force_evals']:9d} {p['wall_s']:8.2f}")
    return "\n".join(rows)


def figure(result: dict) -> list:
    """Relative error of the tail amplitude against force evaluations (top row) and wall time (bottom
    row), one column per case, the rows sharing their error axis. A scheme has one colour in every
    panel; its compiled kernel (same errors at the same evaluations, bit for bit) is drawn only
    against wall time, dashed; the batched runs are their own labelled series. One legend for the
    figure, outside the panels; the layout checked (reports.layout)."""
    from matplotlib.ticker import LogLocator, NullFormatter

    from . import layout
    names = sorted({p["case"] for p in result["points"]})
    colour = {s: f"C{i % 10}" for i, s in enumerate(sorted({p["scheme"] for p in result["points"]}))}
    every = {series(p): p["scheme"] for p in result["points"]}  # a curve's scheme: its colour
    fig, axes = layout.subplots(2, len(names), figsize=(3.6 * len(names) + 2.2, 6.4), squeeze=False, sharey="row",
                                layout="constrained")
    for j, case in enumerate(names):
        for curve in sorted({series(p) for p in result["points"] if p["case"] == case}):
            pts = [p for p in result["points"] if p["case"] == case and series(p) == curve and p["error"] > 0]
            batched = "batched" in curve
            compiled = curve.endswith("-compiled")
            style = "D" if batched else ("s--" if compiled else "o-")
            label = f"{curve} (per run)" if batched else curve
            for row, key in enumerate(("force_evals", "wall_s")):
                if row == 0 and compiled:
                    continue  # the numpy curve's points exactly
                axes[row, j].loglog([p[key] for p in pts], [p["error"] for p in pts], style, label=label,
                                    ms=5 if batched else 3, color=colour[every[curve]],
                                    mfc="none" if batched and compiled else None)
        axes[0, j].set(title=case, xlabel="force evaluations")
        axes[1, j].set(xlabel="wall time (s)")
        for ax in axes[:, j]:
            ax.axhline(TARGET, color="0.7", lw=0.8)
            ax.xaxis.set_major_locator(LogLocator(base=10, numticks=4))
            ax.xaxis.set_minor_formatter(NullFormatter())
    for ax in axes[:, 0]:
        ax.set_ylabel("relative error of the tail amplitude")
    layout.figure_legend(fig, axes.flat)
    paths = [BUILD / f"bench_work_precision.{ext}" for ext in ("pdf", "png")]
    layout.save(fig, "bench_work_precision", paths)
    return paths


PREDICT_ARGS = {"woodpile": ["--alpha", "1.5", "--delta", "5", "--eps", "0.3", "--eta", "0.4"],
                "diatomic": ["--delta", "5", "--eps", "0.5", "--eta", "0.3"]}
# one wave of each model without an adapter of its own, solved directly (the one-wave command's budget is a second)
NANOPTERON_ARGS = {name: ["--eta", "0.3", "--speed", "1.42"] for name in ("fput-diatomic", "toda-diatomic", "toda-woodpile")}
PREDICT_REPEATS = 3  # fresh processes timed after one that warms the cache; the fastest and the median reported
# what the predict path runs in a fresh process: the command, then whether SymPy was imported
_PREDICT = "import sys, runpy; sys.argv = ['nanoptera'] + sys.argv[1:]; " \
           "code = 0\ntry: runpy.run_module('nanoptera', run_name='__main__')\n" \
           "except SystemExit as e: code = e.code\nprint('sympy' in sys.modules, file=sys.stderr); sys.exit(code)"


def fresh_process_times(argv: list[str]) -> dict:
    """Wall time of ``nanoptera ARGV`` in fresh processes, after one that warms the caches: the
    fastest and the median of ``PREDICT_REPEATS``, and whether SymPy was imported on that path."""
    import subprocess
    cmd = [sys.executable, "-c", _PREDICT, *argv]
    subprocess.run(cmd, capture_output=True, check=True)  # warms the cache
    times, sympy = [], []
    for _ in range(PREDICT_REPEATS):
        start = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, text=True, check=True)
        times.append(time.perf_counter() - start)
        sympy.append(done.stderr.strip().splitlines()[-1] == "True")
    return {"fastest_s": min(times), "median_s": float(np.median(times)), "imports_sympy": any(sympy)}


def predict_timings() -> dict:
    """``nanoptera predict CHAIN`` with a warm derivation cache (``summary.predict_warm_s``)."""
    return {name: fresh_process_times(["predict", name, *argv, "--json"]) for name, argv in PREDICT_ARGS.items()}


def nanopteron_timings() -> dict:
    """``nanoptera nanopteron MODEL`` with a warm derivation cache (``summary.nanopteron_warm_s``)."""
    return {name: fresh_process_times(["nanopteron", name, *argv, "--json"]) for name, argv in NANOPTERON_ARGS.items()}


def run(args: argparse.Namespace) -> int:
    """Run the benchmark; print the table and summary (or one JSON object); write JSON and figure."""
    quiet = lambda *_: None
    result = benchmark(args.quick, progress=quiet if args.json else print, model=args.model)
    result["summary"]["predict_warm_s"] = predict_timings()
    result["summary"]["nanopteron_warm_s"] = nanopteron_timings()
    result["summary"]["help_s"] = fresh_process_times(["--help"])  # the parser alone, no command's modules
    result["summary"]["solver"] = {"against_runs": solver_against_runs(args.quick, args.model),
                                   "grids": solver_grid(args.quick)}
    result["summary"]["cluster_scaling"] = cluster_scaling()
    result["summary"]["report"] = report_timing(args.quick)
    for skipped in (result["summary"]["cost_per_site_step"]["against_c_loop"].get("skipped"),
                    result["summary"]["cluster_scaling"].get("skipped")):
        if skipped:
            print(f"nanoptera bench: {skipped}", file=sys.stderr)
    notes: list[str] = []
    clean = strict(result, "", notes) | {"warnings": notes}  # RFC 8259: what is not finite is null
    BUILD.mkdir(parents=True, exist_ok=True)
    (BUILD / "bench.json").write_text(json.dumps(clean, default=plain, allow_nan=False))
    paths = figure(result)
    if args.json:
        print(json.dumps(clean, default=plain, allow_nan=False))
    else:
        print(table(result))
        print(json.dumps(clean["summary"], indent=1, default=plain, allow_nan=False))
        for path in [BUILD / "bench.json", *paths]:
            print(path)
    return 0
