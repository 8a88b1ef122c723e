"""What every key of a command's answer means (``nanoptera keys``): one declaration a key, in plain
words (a paper label in parentheses), and the keys a check adds to a run generated from the
declarations they are made from (the solver's ``solver_*`` and the settled wave's ``settled_*``
from their fields, the exact-core variants from their labels, the corrections from their fields).
"""
from __future__ import annotations

import re
from dataclasses import fields
from functools import lru_cache

# a key's meaning wherever it appears (top level, or nested in the object named in parentheses)
MEANINGS: dict[str, str] = {
    # the wave asked
    "speed_from": "where the speed comes from: given (--speed), or c_eps of --eps",
    "speed": "the wave's speed c, sites per unit time (a run's: measured)",
    "chain": "the model the answer is for",
    "alpha": "contact exponent of the Hertzian force law",
    "delta": "precompression of each contact",
    "eps": "long-wave parameter of the launch (1:u00, e:leading)",
    "eta": "sqrt of the mass ratio: light mass eta^2, heavy mass 1",
    "k": "the resonator's spring (woodpile family)",
    "c_eps": "the speed eps stands for: the long-wave solitary wave's (1:u00, e:leading)",
    "warnings": "failed assumptions of the asymptotics; values that are not finite",
    "cached": "whether the result was read from the cache",
    "wall_s": "wall-clock seconds it took",
    "precision": "working precision: double, longdouble (numpy's long double) or double-double (two doubles, compiled)",
    "method": "how the zeros were found: solver, asymptotic, simulation or condition",
    # the tail
    "amplitude_v": "one-sided tail of the light displacement: predicted, solved or measured (None: unresolved)",
    "raw_amplitude_v": "tail amplitude of the light displacement, resolved or not",
    "signed_amplitude": "the tail amplitude with its sign, where the wave's symmetry fixes it",
    "amplitude_r2": "tail amplitude of the light strain r2 = v(n+1) - v(n) (woodpile)",
    "amplitude_v_sites": "the tail by the second measurement: site by site in time, no pulse locator",
    "envelope": "the tail's envelope: its amplitude without the interference factor (e:diatomicamp)",
    "amplitude_paper_phase": "the amplitude with the paper's phase in the interference factor (e:ortho0)",
    "wavenumber": "the tail's wavenumber q, where omega = c q meets the optical branch",
    "frequency": "the tail's frequency omega = c q",
    "phase": "the tail's phase against the pulse",
    "resolved": "whether the tail lies above its noise floor",
    "floor": "the solver's round-off floor: a tail below it is unresolved",
    "spread": "the solver's tail across its three domains (relative): its discretisation error",
    "tails": "every tail wavenumber's amplitude",
    "two_sided": "whether the symmetric two-sided nanopteron is asked (half the amplitude)",
    "profile": "the CSV file the wave's profile was written to",
    # the published formula and the exact core
    "exponent": "Re chi / eta: the formula's tail is ~ exp(-exponent) (e:woodpile_sn, e:diatomicamp)",
    "Lambda": "the inner problem's constant Lambda [re, im] (1:Lambda)",
    "Lambda_scaled": "Lambda_1- c^2 / delta^(3/2) (e:Lambda)",
    "Lambda_1m": "Lambda_1- of the diatomic inner problem [re, im] (e:Lambda)",
    "re_chi": "Re chi_1-: the singulant's real part, the same at both singularities (e:diatomicamp)",
    "theta": "the interference angle between the two singularities' contributions (e:ortho)",
    "phase_offset": "the derived phase in the interference factor (e:ortho)",
    "core": "kdv (the published formula) or exact (the Stokes jump on the eta = 0 core)",
    "core_speed": "speed of the eta = 0 core the prediction is made on (mass-loaded where switched on)",
    "outer_order": "order of the outer expansion at which it is truncated",
    "truncation_error": "the prediction's truncation error: the last order's change",
    "round_off_floor": ("what the core's round-off at Newton's tolerance moves the prediction by (no prediction "
                        "below asymptotics.ROUND_OFF_MARGIN times it)"),
    "wavenumber_formula": "the formula's tail wavenumber at the speed",
    "transform_wavenumber": "the wavenumber of the resonance the exact core's residue is taken at",
    "corrections": "which finite-eta corrections of the exact core were on",
    "driven_oscillator": "tail of one light oscillator driven by u0 at c_eps: the formula's own model",
    "frequency_formula": "the formula's frequency at the run's speed",
    "wavenumber_optical": "where omega = c q crosses the optical branch at the run's speed",
    "predicted_nominal": "the formula at the launch's eps and c_eps",
    "predicted_measured": "the formula at the run's measured eps and speed",
    "ratio_nominal": "predicted_nominal over the run's tail",
    "ratio_measured": "predicted_measured over the run's tail",
    "predicted_envelope": "the formula's envelope at the launch's eps (e:diatomicamp)",
    "predicted_amplitude": "the formula's amplitude at the launch's eps (e:diatomicamp)",
    # the solver
    "residual": "the solver's largest residual, relative to the largest force term",
    "iterations": "Newton steps the solver took",
    "decay": "the core's decay rate: the rest state's slowest evanescent mode",
    "points": "collocation points a domain (nanopteron); etas sampled (antiresonance); the bench's points",
    "domain": "length of the solver's periodic domain, sites",
    # a run
    "noise_floor": "the run's noise floor: a tail below it is unresolved",
    "drift": "the tail's change between the two halves of its average (relative)",
    "steady": "whether the tail no longer changes with the run's length",
    "change": "the tail's change between the whole run and its first 3/4 (relative)",
    "dt_error": "the tail's time-step error, by a run at twice the steps a period (relative)",
    "follows_speed": "whether the tail follows its slowing pulse's speed (measured cut by cut)",
    "follow_error": "the error of following the slowing pulse's speed (relative)",
    "floor_error": "the noise floor over the tail: the floor's share of the error",
    "error": "the tail's estimated relative error (run length, time step and floor)",
    "converged": "whether the run's tail is resolved and within its target (or steady)",
    "cuts": "the parts of the run measured: its end time t, speed and tail",
    "plan": "each trial of a planned run: domain, steps a period, length, tail, floor, time",
    "t": "the time a part of the run ends at",
    "t_run": "how long the run ran, time units",
    "stopped": "why the run ended",
    "sites": "cells in the run's periodic domain",
    "dt_per_period": "time steps per shortest linear period",
    "sites_noise_floor": "the second measurement's noise floor",
    "sites_stderr": "the second measurement's standard error",
    "sites_resolved": "whether the second measurement is above its floor",
    "measurements_difference": "the two measurements' relative difference",
    "measurements_agree": "whether the two measurements agree within their errors",
    "speed_stderr": "standard error of the pulse's measured speed",
    "eps_measured": "the eps of the settled pulse, fitted to its strain",
    "dt": "the time step",
    "steps": "time steps taken",
    "force_evals": "force evaluations made",
    "config": "the run's configuration (numerics.simulate.SimulationConfig)",
    "solver_ratio": "the solver's tail at the run's speed over the run's",
    "exact_errors": "why an exact-core variant gives no number, by variant",
    "exact_truncation_error": ("what the outer expansion's last orders move the exact-core prediction by "
                               "(its error estimate)"),
    "exact_round_off_floor": "the full exact-core prediction's round-off floor (round_off_floor)",
    "exact_still_falling": ("where the outer expansion's orders ended while their changes still fell, the last "
                            "change over the one before (the error estimate is then a lower bound); None where they "
                            "turned or converged"),
    # a run's configuration (config)
    "t_final": "run length, time units (a planned run's first length)",
    "t_max": "the longest a run that is not yet steady is extended to",
    "sample_dt": "time between recorded samples",
    "integrator": "the time integrator",
    "window": "whether the moving window follows the pulse",
    "rtol": "relative tolerance of an adaptive integrator",
    "target": "the relative error allowed in the tail (a planned run)",
    "params": "a generated force law's parameters",
    # anti-resonances
    "zeros": "the etas where the tail vanishes: eta, uncertainty, error",
    "uncertainty": "half the bracket the zero lies in",
    "eta_min": "the low end of the eta range searched",
    "eta_max": "the high end of the eta range searched",
    "condition": "the orthogonality condition's zeros (e:ortho): derived and the paper's phase",
    "derived": "with the derived phase",
    "paper_e_ortho0": "with the paper's phase (e:ortho0)",
    "simulation": "the zeros found by planned runs, bisected in eta",
    "roots": "each zero: its bracket's middle and half-width, its ends, the solver's zero",
    "phase_axis": "the tails' common phase axis: a tail's sign is its phase against it",
    "sweep": "each eta sampled: its run's signed tail and measurements",
    "ends": "the runs at a zero's bracket's ends",
    "solver_eta": "the solver's zero in the bracket",
    "held_at_finer_step": "whether the bracket's ends keep their signs at twice the steps a period",
    "sign_at_finer_step": "whether the end's sign holds at twice the steps a period",
    "dt_check_failed": "why the end's run at twice the steps failed",
    "failed": "why the run failed (the bench's solver grids: how many points failed)",
    # Lambda and turning points
    "value": "Lambda_1- c^2 / delta^(3/2) from the inner problem (e:Lambda)",
    "error_estimate": "the extrapolation's error estimate",
    "terms": "terms of the inner problem's series",
    "digits": "the value to its working precision's digits",
    "location": "the turning point in the complex plane [re, im]",
    "chi0": "the singulant at the turning point [re, im]",
    "forcing": "the light response's forcing coefficient at the turning point [re, im]",
    "stokes_crossing": "where the turning point's Stokes line crosses the real axis",
    "continuation_error": "the error of continuing the core off the axis",
    "beta": "the late-order exponent beta at the turning point",
    "universal": "the universal constant of the turning point's inner problem",
    "universal_error": "the universal constant's error estimate",
    "zero_spacing": "the spacing in eta of the tail's zeros the turning point predicts",
    "singular_points": "every singular point: location, chi, Lambda, beta",
    "asymptotic_amplitude": "the tail the singular points switch on at eta, on the exact core",
    "linear_response": "the same core's linear light response, integrated (DOP853): its cosine part",
    "linear_response_sin": "the linear light response's sine part",
    "ratio": "asymptotic_amplitude over linear_response",
    # the settled wave (settled)
    "settled": "the slower wave a run launched at eps settles into, from the launch's energy",
    "launch_speed": "the launch's speed c_eps",
    "launch_energy": "the launch's energy above the rest state (numerics.settled)",
}

# the bench's own keys (nanoptera bench --json); the names it keys results by are generated (bench_names)
BENCH: dict[str, str] = {
    "quick": "whether the quick version ran (the bench's: smaller domain, shorter runs; the report's: fewer points)",
    "case": "the bench case a point is of (its chain and how hard)",
    "scheme": "the time integrator a point ran",
    "kernel": "numpy, or the compiled kernel (numba)",
    "setting": "a point's steps a period (an adaptive integrator's tolerance)",
    "error_sites": "the point's tail error by the second measurement, site by site",
    "energy_error": "the scheme's relative energy error in absolute coordinates, no window",
    "ns_per_site_step": "wall nanoseconds per degree of freedom and time step",
    "reference_error": "each case's reference tail's error estimate (Blanes-Moan at 48 steps a period)",
    "reference_tail": "each case's reference tail, by both measurements",
    "summary": "the bench's summary: costs at the target error, speedups, timings",
    "force_eval_ratio_at_1e-4": "force evaluations of each scheme over the best's, at a tail error of 1e-4",
    "force_eval_ratio_at_1e-4_by_case": "force_eval_ratio_at_1e-4 case by case",
    "best_scheme_at_1e-4": "the scheme with the fewest force evaluations at a tail error of 1e-4",
    "force_evals_at_1e-4": "force evaluations each scheme needs for a tail error of 1e-4, by case",
    "extrapolated": "whether the cost is extrapolated past the points measured",
    "batched_speedup": "one-at-a-time wall time over the batched run's, numpy",
    "batched_speedup_limit": "the batched speedup and its bound from numpy's pass costs",
    "batched_by_kernel": "the batched speedup for each kernel",
    "batched_speedup_by_sites": "the batched speedup at each domain size, by kernel",
    "speedup": "one wall time over the other (the ratio its key names)",
    "members": "runs stepped together in one batch",
    "one_at_a_time_wall_s": "the batch's members' wall time run one at a time",
    "one_at_a_time_ns_per_site_step": "ns_per_site_step of the runs one at a time",
    "batched_ns_per_site_step": "ns_per_site_step of the runs batched",
    "numpy_pass_bound_ns": "the least a numpy step can cost: its array passes at the measured rates",
    "speedup_limit": "the batched speedup the numpy pass bound allows",
    "compiled_speedup": "the compiled kernel's speedup over numpy, and whether their errors are identical",
    "by_case": "the quantity case by case",
    "numpy_one_at_a_time_over_compiled_batch": "numpy one run at a time over the compiled batch, wall time",
    "identical_errors": "whether numpy and the compiled kernel give the same errors bit for bit",
    "cost_per_site_step": "the measured cost per degree of freedom and step against its bounds",
    "measured_ns_per_site_step": "ns_per_site_step measured",
    "compiled_ns_per_site_step": "ns_per_site_step of the compiled kernel",
    "against_c_loop": "the whole advance against a plain C loop of its Verlet steps, by domain size",
    "advance_ns_per_site_step": "ns_per_site_step of the whole advance (steps, window and samples)",
    "c_loop_ns_per_site_step": "ns_per_site_step of the plain C loop of the same Verlet steps",
    "over_c_loop": "the advance's cost over the C loop's",
    "skipped": "why a measurement was not made",
    "rates_ns_per_element": "numpy's measured cost per array element of a simple and a sqrt pass",
    "simple": "a simple arithmetic pass",
    "sqrt": "a square-root (power) pass",
    "passes_per_site": "array passes a Verlet step makes per site",
    "sqrt_per_site": "power evaluations a step makes per site",
    "distance": "measured cost over the pass bound",
    "extended_precision": "the extended-precision states against the double one, by domain size",
    "double_ns_per_site_step": "ns_per_site_step of the double state, numpy kernel",
    "longdouble_ns_per_site_step": "ns_per_site_step of the long-double state (numpy kernel)",
    "longdouble_over_double": "the long double's cost over the double's, numpy kernels",
    "double_double_ns_per_site_step": "ns_per_site_step of the double-double state (compiled kernel)",
    "double_double_over_compiled": "the double-double's cost over the compiled double's",
    "unit_roundoff": "each precision's unit round-off",
    "double": "of the double precision",
    "longdouble": "of numpy's long double",
    "double-double": "of the double-double",
    "predict_warm_s": "wall time of nanoptera predict on a warm cache, in fresh processes",
    "nanopteron_warm_s": "wall time of nanoptera nanopteron on a warm cache, in fresh processes",
    "cluster_scaling": "a scene's sweep on a local Dask cluster of 1 and of 2 workers, and the speedup",
    "report": "the report built from an empty cache (the quick version with --quick): its times",
    "process_s": "wall time of the report's process, start to exit, seconds",
    "build": "the report's build record (build.json beside the document)",
    "ahead_s": "wall time of the computing ahead of the scenes, by phase, seconds",
    "listing": "the scenes' runs and fixed tables listed, on the pool",
    "runs_and_tables": "the scenes' runs and fixed tables",
    "searches": "the scenes' searches (anti-resonances)",
    "checks_and_search_tables": "each run's checks at its measured speed, and the searches' tables",
    "scenes": "each scene of the build, in the report's order",
    "scene_s": "the scene's own wall time: its jobs not computed ahead, and drawing, seconds",
    "built": "whether the scene was built",
    "jobs": "the scene's jobs",
    "cached_jobs": "its jobs read from the cache",
    "computed_jobs": "its jobs computed in the scene (not ahead)",
    "failed_jobs": "its jobs that failed",
    "label": "the paper's label of what the scene reproduces",
    "executor": "what computed the jobs: a local process pool or a Dask cluster",
    "results": "results of the kind",
    "compute_s_by_kind": "compute time of the results the build computed, by kind",
    "kind": "a kind of cached result (its cache folder)",
    "sum_s": "the summed compute time, seconds",
    "max_s": "the largest compute time, seconds",
    "scene": "the report's scene (whose runs are timed, or whose times these are)",
    "runs": "the runs of the sweep",
    "computed": "the runs computed (none served from the cache)",
    "fastest_s": "the fastest of the repeats, seconds",
    "median_s": "the median of the repeats, seconds",
    "imports_sympy": "whether that path imported SymPy",
    "help_s": "wall time of nanoptera --help, in fresh processes",
    "solver": "the nanopteron solver's timings",
    "against_runs": "per case, the solver at a run's measured speed against the run planned to 1%",
    "simulation_wall_s": "the planned run's wall time, every trial of its plan",
    "simulation_error": "the planned run's error estimate",
    "simulation_converged": "whether the planned run converged",
    "relative_difference": "the solver's tail against the run's (relative)",
    "grids": "the solver over the report's figure grids",
    "per_point_s": "median wall time a point",
    "errors": "the first distinct reasons the solver gave no wave",
    "exact_core": "the exact-core prediction against the solver over the grid",
    "predicted": "points with an exact-core prediction",
    "within_10pct": "predictions within 10% of the solver",
    "within_2pct": "predictions within 2% of the solver",
    "max_deviation": "the largest relative deviation",
    "median_deviation": "the median relative deviation",
}


def bench_names() -> dict[str, str]:
    """What the bench keys its results by, from the declarations it runs: its cases (each chain's
    easy and hard one), the time integrators, the kernels, the batched runs' domain sizes, the
    figure grids the solver is timed on, the chains."""
    from nanoptera.derive.models import SHIPPED
    from nanoptera.numerics.compiled import KERNELS
    from nanoptera.numerics.integrators import SCHEMES

    from .bench_cluster import WORKERS
    from .bench_costs import BATCH_SITES, C_LOOP_SITES
    from .bench_runs import CASE_LEVELS
    from .bench_solver import grids

    return ({f"{name}-{level}": f"the bench's {level} case of the {name} chain" for name in SHIPPED
             for level in CASE_LEVELS}
            | {name: f"the time integrator {name}" for name in SCHEMES}
            | {name: f"the {name} kernel" for name in KERNELS if name != "auto"}
            | {str(sites): f"at {sites} sites" for sites in (*BATCH_SITES, *C_LOOP_SITES)}
            | {label: f"the solver over the grid of {label}" for label in grids()}
            | {name: f"the {name} chain" for name in SHIPPED}
            | {str(n): f"on {n} Dask worker{'s' if n > 1 else ''}" for n in WORKERS})


# the keys a check adds to a run, each as a prefix and what it is of
PREFIXED = {"solver": "the nanopteron solver at the run's measured speed",
            "settled": "the wave the run's launch is predicted to settle into"}


def _plain(label: str) -> str:
    """A LaTeX label's words: math delimiters and backslashes dropped (``$\\eta = 0$`` -> ``eta = 0``)."""
    return re.sub(r"[$\\{}]", "", label)


@lru_cache(maxsize=1)
def answer_keys() -> dict[str, str]:
    """Every key a wave command's answer can hold and its meaning, sorted: :data:`MEANINGS`, each
    check's fields with its prefix, each exact-core variant by its label, each correction by its
    field (what the plain output reads; no scene or bench module is imported for it)."""
    from nanoptera.numerics.asymptotics import Corrections

    from .adapter import EXACT_VARIANTS, SETTLED_FIELDS, SOLVER_FIELDS

    out = dict(MEANINGS)
    for prefix, fields_ in (("solver", SOLVER_FIELDS), ("settled", SETTLED_FIELDS)):
        out[f"{prefix}_error"] = f"why {PREFIXED[prefix]} gives no wave (None where it does)"
        out |= {f"{prefix}_{key}": f"{PREFIXED[prefix]}: {MEANINGS[key]}" for key in fields_}
    out |= {v.key: f"the exact-core prediction's tail, {_plain(v.label)}" for v in EXACT_VARIANTS}
    out |= {f.name: f"whether the exact core's correction {f.name.replace('_', '-')} was on (corrections: None "
                    "where it does not apply; --without switches it off)" for f in fields(Corrections)}
    return _sorted(out)


@lru_cache(maxsize=1)
def glossary() -> dict[str, str]:
    """Every key any command prints and its meaning, sorted (``nanoptera keys``): the answers'
    (:func:`answer_keys`), the bench's (:data:`BENCH`) and the names it keys results by."""
    return _sorted(answer_keys() | BENCH | bench_names())


def _sorted(meanings: dict[str, str]) -> dict[str, str]:
    return dict(sorted(meanings.items(), key=lambda kv: kv[0].lower()))


def keys_of(value) -> set[str]:
    """Every key of a JSON value, nested ones too."""
    if isinstance(value, dict):
        return set(value) | {k for v in value.values() for k in keys_of(v)}
    if isinstance(value, list):
        return {k for v in value for k in keys_of(v)}
    return set()
