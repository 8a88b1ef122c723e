"""Anti-resonances of a period-two chain measured: eta where the far-field tail changes sign.

A sweep evenly spaced in ``1/eta``, a zero wherever the phase of the tail against the pulse jumps
between neighbours, each refined by bisection and reported with what was measured at its bracket's
ends. Runs whose tail lies under the float64 round-off level are repeated in extended precision.

The search runs nothing itself: it is a :data:`~reports.sweep.Search`, a generator that yields the
configurations it needs next (every bracket's next midpoint at once) and is sent their measured
results, so whoever drives it runs them where it likes -- the command line and the report on a pool,
through the cache (:func:`reports.sweep.search`: each run joined with the formula and the
nanopteron solver's tail at its measured speed). Nothing here is cached, so the search can change
without making any simulation stale.

A run that failed (a :class:`~reports.sweep.Failure` in its place) is a run whose sign is unknown: it
closes no bracket, the sweep's neighbours on either side of it are paired instead, a failed midpoint
is replaced by the quarter points as one at the floor is, it is not repeated in long double, and its
sweep row carries its error line (``failed``).
"""
from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np

from nanoptera.numerics import compiled
from nanoptera.numerics.integrators import SPLITTINGS
from nanoptera.numerics.simulate import SimulationConfig

from . import registry
from .adapter import Chain
from .sweep import Search, failed, gather, run_once


def phase_axis(phases: list[float]) -> float:
    """The axis ``phi_ref`` (mod pi) about which tail phases cluster: ``arg(mean e^{2 i phi}) / 2``.

    A tail stationary in the pulse frame has its phase at the pulse fixed up to the sign of its
    amplitude, so across a sweep the phases sit near ``phi_ref`` or ``phi_ref + pi``; the sign of
    ``cos(phi - phi_ref)`` is the sign of the amplitude, and it flips at an anti-resonance.
    """
    return float(np.angle(np.mean(np.exp(2j * np.array(phases)))) / 2)


SIGN_ERROR = 0.5  # a run's sign is trusted while its amplitude's error estimate is below half of it


def error_estimate(result: dict) -> float | None:
    """The relative error of a run's tail amplitude: a planned run's own estimate; for an unplanned
    run the sum of what it measured of it -- the change over its last quarter, the floor over the
    amplitude and the difference between the two measurements (None where one is missing)."""
    if result.get("error") is not None:
        return result["error"]
    parts = [result.get(key) for key in ("change", "floor_error", "measurements_difference")]
    return None if any(p is None for p in parts) else float(sum(parts))


def _sign_known(result: dict) -> bool:
    """Converged, or resolved with an error estimate (:func:`error_estimate`) below ``SIGN_ERROR``:
    short of its target, a tail whose error is a fraction of itself still has a certain sign, all a
    root search needs. A failed run's is unknown."""
    if failed(result):
        return False
    error = error_estimate(result)
    return result["amplitude_v"] is not None or (result["resolved"] and error is not None and error < SIGN_ERROR)


def _signed(result: dict, axis: float) -> float | None:
    if not _sign_known(result):
        return None
    return float(result["raw_amplitude_v"] * np.sign(np.cos(result["phase"] - axis)))


ROUNDOFF_TAIL = 1e-13  # 100x the float64 round-off floor at the tail's frequency (~1e-15, the per-site scatter)
# a tail under it that double cannot converge is run again with an extended-precision state (the
# compiled double-double where it runs, else numpy's long double: numerics.compiled.extended_precision):
# not planned, whose time-step checks at this level take tens of minutes, but on the domain the plan
# ended with, Blanes-Moan at 6 steps a period from t = 1200, extended until steady to 1% and both
# measurements agree; a root's bracket ends get a time-step check of their own (:func:`_end`)
ROUNDOFF_RUN = {"target": None, "integrator": "blanes_moan4", "dt_per_period": 6.0, "t_final": 1200.0}


def roundoff_run(cfg: SimulationConfig, sites: int) -> SimulationConfig:
    """``cfg`` as ``ROUNDOFF_RUN`` on ``sites``, in the extended precision its chain runs best."""
    run = replace(cfg, sites=sites, **ROUNDOFF_RUN)
    return replace(run, precision=compiled.extended_precision(run.lattice(), run.integrator, run.kernel))


def eta_grid(eta_min: float, eta_max: float, points: int) -> np.ndarray:
    """``points`` values of eta, evenly spaced in ``1/eta``: the tail falls as ``exp(-Re chi/eta)`` and
    its zeros come evenly spaced in ``1/eta`` (e:ortho), so a sweep spends its runs evenly on both."""
    return np.sort(1.0 / np.linspace(1.0 / eta_max, 1.0 / eta_min, points))


def measured_tail(cfg: SimulationConfig) -> Search[dict]:
    """A run of ``cfg``, carried in extended precision where double cannot converge it: a run that
    is not converged with its tail under ``ROUNDOFF_TAIL`` is repeated as ``ROUNDOFF_RUN``."""
    result = yield from run_once(cfg)
    if failed(result) or result["converged"] or cfg.precision != "double" or result["raw_amplitude_v"] >= ROUNDOFF_TAIL:
        return result
    return (yield from run_once(roundoff_run(cfg, result["sites"])))


def numerical_antiresonances(chain: Chain, wave: dict, eta_min: float, eta_max: float,
                             points: int, refine: int, base: dict) -> Search[dict]:
    """Sweep eta (:func:`eta_grid`) at the wave's other parameters ``wave`` (the chain's ``config``
    keywords: eps and the force law's), find sign changes of the signed tail amplitude between
    resolved neighbours and refine each by bisection; a root is the midpoint of its last bracket, +-
    half its width, with what was measured at the bracket's ends (amplitude, floor, time-step error,
    precision) and the solver's zero between them."""
    tail = lambda h: measured_tail(chain.config(**wave, eta=float(h), **base))
    grid = eta_grid(eta_min, eta_max, points)
    sweep = yield from gather([tail(h) for h in grid])
    resolved = [r["phase"] for r in sweep if not failed(r) and r["amplitude_v"] is not None]
    if not resolved:
        return {"roots": [], "phase_axis": None, "sweep": _sweep_rows(grid, sweep, 0.0)}
    axis = phase_axis(resolved)
    ran = [(h, r) for h, r in zip(grid, sweep) if not failed(r)]  # a failed run hides no zero: its neighbours pair
    pairs = zip(ran, ran[1:])
    brackets = yield from gather([_bisect(lo, hi, refine, tail) for lo, hi in pairs if _flips(lo[1], hi[1])])
    roots = yield from _merge(brackets, axis)
    return {"roots": roots, "phase_axis": axis, "sweep": _sweep_rows(grid, sweep, axis)}


Point = tuple[float, dict]  # an eta and its run


def _bisect(lo: Point, hi: Point, refine: int, tail: Callable[[float], Search[dict]]) -> Search[tuple[Point, Point]]:
    """Halve the bracket ``refine`` times about a sign change. A midpoint whose sign is unknown (its
    tail at the floor: the zero is near) is replaced by the two quarter points: the bracket becomes
    the quarter that flips, or the middle half about the unknown point; unknown quarters end it."""
    for _ in range(refine):
        mid = 0.5 * (lo[0] + hi[0])
        m = (mid, (yield from tail(mid)))
        if _sign_known(m[1]):
            lo, hi = (lo, m) if _flips(lo[1], m[1]) else (m, hi)
            continue
        etas = (0.5 * (lo[0] + mid), 0.5 * (mid + hi[0]))
        q1, q3 = zip(etas, (yield from gather([tail(h) for h in etas])))
        if not (_sign_known(q1[1]) and _sign_known(q3[1])):
            break
        lo, hi = next(((a, b) for a, b in ((lo, q1), (q3, hi)) if _flips(a[1], b[1])), (q1, q3))
    return lo, hi


def _flips(a: dict, b: dict) -> bool:
    """The tail changes sign between two runs whose signs are known: their phases against the pulse
    differ by more than pi/2 (neighbours, not a sweep-wide axis, so a phase that drifts slowly with
    eta does not read as a sign change)."""
    return _sign_known(a) and _sign_known(b) and np.cos(b["phase"] - a["phase"]) < 0


def _end(eta_: float, result: dict, axis: float) -> Search[dict]:
    """What a root's bracket end measured: the signed tail, its floor, its time-step error (a planned
    run's own estimate; for a run without one, against the same run at twice the steps a period,
    Richardson at the scheme's order; None where that run failed, its line under ``dt_check_failed``),
    the precision, the nanopteron solver's tail at its measured speed; and for an end with that finer
    run, whether its sign held there (``sign_at_finer_step``: the finer run's phase within pi/2 of the
    end's; None without one). Near a zero the tail's relative time-step error grows as the tail
    falls, but the zero stays in its bracket while each end keeps its sign. (An end's own run is one
    whose sign is known, so never a failed one.)"""
    dt_error, check = result["dt_error"], {"sign_at_finer_step": None}
    if dt_error is None:
        cfg = registry.chain(result["config"]["chain"]).reconfigured(result["config"])
        fine = yield from run_once(replace(cfg, dt_per_period=2 * cfg.dt_per_period))
        gain = 2 ** SPLITTINGS[cfg.integrator].order
        if failed(fine):
            check = {"dt_check_failed": fine.line(), "sign_at_finer_step": None}
        else:
            dt_error = abs(result["raw_amplitude_v"] - fine["raw_amplitude_v"]) / fine["raw_amplitude_v"] * gain / (gain - 1)
            check["sign_at_finer_step"] = bool(_sign_known(fine) and np.cos(fine["phase"] - result["phase"]) > 0)
    return check | {
            "eta": float(eta_), "signed_amplitude": _signed(result, axis), "noise_floor": result["noise_floor"],
            "dt_error": dt_error, "error": result["error"], "converged": result["converged"],
            "precision": result["config"]["precision"], "amplitude_v_sites": result.get("amplitude_v_sites"),
            "solver_raw_amplitude_v": result["solver_raw_amplitude_v"], "solver_phase": result["solver_phase"],
            "solver_resolved": result["solver_resolved"]}


def _merge(brackets: list[tuple[Point, Point]], axis: float) -> Search[list[dict]]:
    """Brackets that touch or lie within one bracket width of each other are one root whose sign
    could not be resolved between them (the amplitude there is at the floor): report their span."""
    merged: list[list] = []
    for lo, hi in sorted(brackets, key=lambda b: b[0][0]):
        if merged and lo[0] - merged[-1][1][0] <= hi[0] - lo[0]:
            merged[-1][1] = hi
        else:
            merged.append([lo, hi])
    ends = yield from gather([_end(*point, axis) for pair in merged for point in pair])
    return [{"eta": 0.5 * (lo[0] + hi[0]), "uncertainty": 0.5 * (hi[0] - lo[0]), "ends": ends[2 * i:2 * i + 2],
             "solver_eta": solver_zero(*ends[2 * i:2 * i + 2]), "held_at_finer_step": _held(ends[2 * i:2 * i + 2])}
            for i, (lo, hi) in enumerate(merged)]


def _held(ends: list[dict]) -> bool | None:
    """Whether the bracket holds its zero at twice the steps a period: every end that has a finer
    run kept its sign there (None where neither has one: planned ends, whose step error is their plan's)."""
    checked = [e["sign_at_finer_step"] for e in ends if e["sign_at_finer_step"] is not None]
    return all(checked) if checked else None


def solver_zero(lo: dict, hi: dict) -> float | None:
    """The nanopteron solver's zero in a bracket (the solver at each end's measured speed): where its
    tail at the ends, as phasors, points opposite ways (phases more than pi/2 apart), the zero of the
    line through their projections on the lower end's direction; None where the solver's tail does not
    change sign in the bracket (or is unresolved at an end)."""
    if not (lo["solver_resolved"] and hi["solver_resolved"]):
        return None
    a = lo["solver_raw_amplitude_v"]
    b = hi["solver_raw_amplitude_v"] * np.cos(hi["solver_phase"] - lo["solver_phase"])
    if b >= 0:
        return None
    return float(lo["eta"] + (hi["eta"] - lo["eta"]) * a / (a - b))


def _sweep_rows(grid: np.ndarray, sweep: list[dict], axis: float) -> list[dict]:
    keys = ("raw_amplitude_v", "amplitude_v_sites", "measurements_difference", "noise_floor", "resolved",
            "converged", "error", "dt_error", "phase", "stopped", "predicted_amplitude")
    def row(h: float, r) -> dict:  # a failed run: every measured key None, its line under "failed"
        if failed(r):
            return {"eta": float(h), "signed_amplitude": None, "precision": None, **dict.fromkeys(keys),
                    "failed": r.line()}
        return {"eta": float(h), "signed_amplitude": _signed(r, axis), "precision": r["config"]["precision"],
                **{k: r.get(k) for k in keys}}
    return [row(h, r) for h, r in zip(grid, sweep)]
