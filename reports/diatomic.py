"""Diatomic predictions, simulations and anti-resonances, composed from derive and numerics."""
from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import mpmath
import numpy as np
import sympy as sp
from tqdm import tqdm

from derive import inner, singulant
from derive.diatomic import amplitude_functions, profiles as derived_profiles
from derive.dispersion import dispersion_branches, q
from derive.models import delta, diatomic, eta
from numerics.integrators import SPLITTINGS
from numerics.measure import TailBranch, resonant_wavenumber
from numerics.simulate import SimulationConfig

from . import cache
from .measurement import Profiles, run_measured

ALPHA = 1.5  # the asymptotics are for Hertzian contact (footnote to e:diatomic02)
BANDWIDTH = 1.5  # band-pass half width around the tail frequency: the acoustic band ends near 2.6, the tail near 9
SETTLE = 0.5  # average over the second half: the optical start-up transient leaves the window by t ~ 200


@lru_cache(maxsize=1)
def lambda_scaled() -> float:
    return float(inner.diatomic_lambda().value)


def predict(delta_: float, eps_: float, eta_: float) -> dict:
    """Every predicted quantity of e:diatomicamp at one parameter set (c = c_eps)."""
    c = float(derived_profiles().c_eps(delta_, eps_))
    ex = singulant.stokes_exponents(delta_, eps_, c)
    f = amplitude_functions()
    lam = lambda_scaled()
    args = (delta_, eta_, c, lam, ex.re_chi, ex.theta)
    return {
        "c": c,
        "Lambda_scaled": lam,
        "Lambda_1m": complex(lam * delta_**1.5 / c**2),
        "re_chi": ex.re_chi,
        "theta": ex.theta,
        "phase_offset": f.offset,
        "envelope": float(f.envelope(*args)),
        "amplitude": float(f.amplitude(*args)),
        "amplitude_paper_phase": float(f.amplitude_paper_phase(*args)),
    }


def lambda_estimate(terms: int) -> dict:
    est = inner.diatomic_lambda(terms=terms)
    return {"value": float(est.value), "error_estimate": float(est.error_estimate), "terms": est.terms,
            "digits": mpmath.nstr(est.value, 20)}


def predicted_antiresonances(delta_: float, eps_: float, eta_min: float, eta_max: float) -> dict:
    """Zeros of the interference factor: derived phase, and the paper's e:ortho0 phase (+pi/4)."""
    f = amplitude_functions()
    pick = lambda off: singulant.anti_resonant_eta(delta_, eps_, eta_min, eta_max, sp.nsimplify(off / np.pi) * sp.pi)
    return {"derived": pick(f.offset), "paper_e_ortho0": pick(f.paper_offset)}


@lru_cache(maxsize=1)
def _optical():
    return sp.lambdify((q, delta, eta), dispersion_branches(diatomic())[1], "numpy")


def profiles(delta_: float, eps_: float) -> Profiles:
    """Generated diatomic leading order (e:leading). The strain fit uses the heavy profile's
    differences, the continuum strain of the effective chain (e:diatomic12)."""
    p = derived_profiles()
    strain = lambda z, e: p.u0(z + 0.5, delta_, e) - p.u0(z - 0.5, delta_, e)
    return Profiles(lambda x: p.u0(x, delta_, eps_), lambda x: p.du0(x, delta_, eps_),
                    lambda x: p.v0(x, delta_, eps_), lambda x: p.dv0(x, delta_, eps_),
                    float(p.c_eps(delta_, eps_)), strain, 2 / eps_, SETTLE, BANDWIDTH)


def sample_interval(delta_: float, eta_: float) -> float:
    """Largest ``1/m`` sample interval whose Nyquist frequency clears the top of the optical branch
    (at ``q = pi/2``) plus the band-pass width, so the tail's frequency is not aliased."""
    top = float(np.sqrt(_optical()(np.pi / 2, delta_, eta_)))
    return 1.0 / np.ceil((top + 2 * BANDWIDTH) / np.pi)


def config(delta_: float, eps_: float, eta_: float, **kw) -> SimulationConfig:
    """A diatomic run at alpha = 3/2 sampled finely enough for the band-passed tail."""
    return SimulationConfig(ALPHA, delta_, eps_, eta_, chain="diatomic",
                            sample_dt=sample_interval(delta_, eta_), **kw)


def candidates(delta_: float, eta_: float) -> TailBranch:
    """Wavenumbers near which the tail's line is searched, at pulse speed ``s``: the formula's
    (e:diatomicamp) and where ``omega = s q`` crosses the optical branch, the tail's branch."""
    formula = lambda s: float(amplitude_functions().wavenumber(delta_, eta_, s))
    optical = lambda x: _optical()(x, delta_, eta_)
    return TailBranch(lambda s: [formula(s), resonant_wavenumber(optical, s, 4 * np.pi)], optical)


def _measure(cfg: SimulationConfig, progress: bool) -> dict:
    prof = profiles(cfg.delta, cfg.eps)
    cands = candidates(cfg.delta, cfg.eta)
    m = run_measured(cfg, prof, cands, progress)
    tail, pulse = m.tail, m.pulse
    q_formula, q_optical = cands(pulse.speed)
    pred = predict(cfg.delta, cfg.eps, cfg.eta)
    return m.summary() | {
        "config": cfg.key(),
        "amplitude_v": tail.amplitude_v if m.converged else None,
        "wavenumber_formula": q_formula,
        "wavenumber_optical": q_optical,
        "c_eps": prof.c,
        "predicted_envelope": pred["envelope"],
        "predicted_amplitude": pred["amplitude"],
    }


def simulate_and_measure(cfg: SimulationConfig, progress: bool = True, use_cache: bool = True) -> dict:
    if not use_cache:
        return _measure(cfg, progress)
    return cache.cached("diatomic-simulation", cfg.key(), lambda: _measure(cfg, progress))


def phase_axis(phases: list[float]) -> float:
    """The axis ``phi_ref`` (mod pi) about which tail phases cluster: ``arg(mean e^{2 i phi}) / 2``.

    A tail stationary in the pulse frame has its phase at the pulse fixed up to the sign of its
    amplitude, so across a sweep the phases sit near ``phi_ref`` or ``phi_ref + pi``; the sign of
    ``cos(phi - phi_ref)`` is the sign of the amplitude, and it flips at an anti-resonance.
    """
    return float(np.angle(np.mean(np.exp(2j * np.array(phases)))) / 2)


SIGN_ERROR = 0.5  # a planned run's sign is trusted while its amplitude's error estimate is below half of it


def _sign_known(result: dict) -> bool:
    """Converged, or resolved with an error estimate below ``SIGN_ERROR``: short of its target, a
    tail whose error is a fraction of itself still has a certain sign, all a root search needs."""
    error = result.get("error")
    return result["amplitude_v"] is not None or (result["resolved"] and error is not None and error < SIGN_ERROR)


def _signed(result: dict, axis: float) -> float | None:
    if not _sign_known(result):
        return None
    return float(result["raw_amplitude_v"] * np.sign(np.cos(result["phase"] - axis)))


ROUNDOFF_TAIL = 1e-13  # 100x the float64 round-off floor at the tail's frequency (~1e-15, the per-site scatter)
# a tail under it that double cannot converge is run again with the state in long double (numpy's
# kernel, ~10x slower a step than the compiled one): not planned, whose time-step checks at this level
# take tens of minutes, but on the domain the plan ended with, Blanes-Moan at 6 steps a period from
# t = 1200, extended until steady to 1% and both measurements agree; a root's bracket ends get a
# time-step check of their own (:func:`_end`)
ROUNDOFF_RUN = {"precision": "longdouble", "target": None, "integrator": "blanes_moan4", "dt_per_period": 6.0,
                "t_final": 1200.0}


def eta_grid(eta_min: float, eta_max: float, points: int) -> np.ndarray:
    """``points`` values of eta, evenly spaced in ``1/eta``: the tail falls as ``exp(-Re chi/eta)`` and
    its zeros come evenly spaced in ``1/eta`` (e:ortho), so a sweep spends its runs evenly on both."""
    return np.sort(1.0 / np.linspace(1.0 / eta_max, 1.0 / eta_min, points))


def measured_tail(cfg: SimulationConfig, progress: bool = False) -> dict:
    """A run of ``cfg``, carried in extended precision where double cannot converge it: a run that
    is not converged with its tail under ``ROUNDOFF_TAIL`` is repeated as ``ROUNDOFF_RUN``."""
    result = simulate_and_measure(cfg, progress=progress)
    if result["converged"] or cfg.precision != "double" or result["raw_amplitude_v"] >= ROUNDOFF_TAIL:
        return result
    return simulate_and_measure(replace(cfg, sites=result["sites"], **ROUNDOFF_RUN), progress=progress)


def numerical_antiresonances(delta_: float, eps_: float, eta_min: float, eta_max: float, points: int,
                             refine: int, base: dict, progress: bool = True) -> dict:
    """Sweep eta (:func:`eta_grid`), find sign changes of the signed tail amplitude between resolved
    neighbours and refine each by bisection; a root is the midpoint of its last bracket, +- half its
    width, with what was measured at the bracket's ends (amplitude, floor, time-step error, precision)."""
    run = lambda h: measured_tail(config(delta_, eps_, float(h), **base))
    grid = eta_grid(eta_min, eta_max, points)
    sweep = [run(h) for h in tqdm(grid, desc="anti-resonance sweep", unit="run", disable=not progress)]
    resolved = [r["phase"] for r in sweep if r["amplitude_v"] is not None]
    if not resolved:
        return {"roots": [], "phase_axis": None, "sweep": _sweep_rows(grid, sweep, 0.0)}
    axis = phase_axis(resolved)
    roots = []
    for (h0, r0), (h1, r1) in zip(zip(grid, sweep), zip(grid[1:], sweep[1:])):
        if not _flips(r0, r1):
            continue
        lo, hi = (h0, r0), (h1, r1)
        for _ in range(refine):
            mid = 0.5 * (lo[0] + hi[0])
            r_mid = run(mid)
            if not (_sign_known(r_mid)):
                break
            lo, hi = (lo, (mid, r_mid)) if _flips(lo[1], r_mid) else ((mid, r_mid), hi)
        roots.append((lo, hi))
    return {"roots": _merge(roots, axis), "phase_axis": axis, "sweep": _sweep_rows(grid, sweep, axis)}


def _flips(a: dict, b: dict) -> bool:
    """The tail changes sign between two runs whose signs are known: their phases against the pulse
    differ by more than pi/2 (neighbours, not a sweep-wide axis, so a phase that drifts slowly with
    eta, as it does below eta ~ 0.2, does not read as a sign change)."""
    return _sign_known(a) and _sign_known(b) and np.cos(b["phase"] - a["phase"]) < 0


def _end(eta_: float, result: dict, axis: float) -> dict:
    """What a root's bracket end measured: the signed tail, its floor, its time-step error (a planned
    run's own estimate; for a run without one, against the same run at twice the steps a period,
    Richardson at the scheme's order), the precision."""
    dt_error = result["dt_error"]
    if dt_error is None:
        cfg = SimulationConfig(**result["config"])
        fine = simulate_and_measure(replace(cfg, dt_per_period=2 * cfg.dt_per_period), progress=False)
        gain = 2 ** SPLITTINGS[cfg.integrator].order
        dt_error = abs(result["raw_amplitude_v"] - fine["raw_amplitude_v"]) / fine["raw_amplitude_v"] * gain / (gain - 1)
    return {"eta": float(eta_), "signed_amplitude": _signed(result, axis), "noise_floor": result["noise_floor"],
            "dt_error": dt_error, "error": result["error"], "converged": result["converged"],
            "precision": result["config"]["precision"], "amplitude_v_sites": result.get("amplitude_v_sites")}


def _merge(brackets: list[tuple[tuple[float, dict], tuple[float, dict]]], axis: float) -> list[dict]:
    """Brackets that touch or lie within one bracket width of each other are one root whose sign
    could not be resolved between them (the amplitude there is at the floor): report their span."""
    merged: list[list] = []
    for lo, hi in sorted(brackets, key=lambda b: b[0][0]):
        if merged and lo[0] - merged[-1][1][0] <= hi[0] - lo[0]:
            merged[-1][1] = hi
        else:
            merged.append([lo, hi])
    return [{"eta": 0.5 * (lo[0] + hi[0]), "uncertainty": 0.5 * (hi[0] - lo[0]),
             "ends": [_end(*lo, axis), _end(*hi, axis)]} for lo, hi in merged]


def _sweep_rows(grid: np.ndarray, sweep: list[dict], axis: float) -> list[dict]:
    keys = ("raw_amplitude_v", "amplitude_v_sites", "measurements_difference", "noise_floor", "resolved",
            "converged", "error", "dt_error", "phase", "stopped", "predicted_amplitude")
    return [{"eta": float(h), "signed_amplitude": _signed(r, axis), "precision": r["config"]["precision"],
             **{k: r.get(k) for k in keys}} for h, r in zip(grid, sweep)]
