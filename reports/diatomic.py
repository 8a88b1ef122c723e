"""Diatomic predictions, simulations and anti-resonances, composed from derive and numerics."""
from __future__ import annotations

from functools import lru_cache

import mpmath
import numpy as np
import sympy as sp

from derive import inner, singulant
from derive.diatomic import amplitude_functions, profiles as derived_profiles
from derive.dispersion import dispersion_branches, q
from derive.models import delta, diatomic, eta
from numerics.measure import resonant_wavenumber
from numerics.simulate import SimulationConfig

from . import cache
from .measurement import Profiles, run_until_steady

ALPHA = 1.5  # the asymptotics are for Hertzian contact (footnote to e:diatomic02)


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
                    float(p.c_eps(delta_, eps_)), strain, 2 / eps_)


def _measure(cfg: SimulationConfig, progress: bool) -> dict:
    prof = profiles(cfg.delta, cfg.eps)
    formula_q = lambda s: float(np.sqrt(3) * cfg.delta**0.25 / (s * cfg.eta))  # chi'(-oo)/eta at speed s
    optical_q = lambda s: resonant_wavenumber(lambda x: float(_optical()(x, cfg.delta, cfg.eta)), s, 4 * np.pi)
    m = run_until_steady(cfg, prof, lambda s: [formula_q(s), optical_q(s)], progress)
    tail, pulse = m.tail, m.pulse
    pred = predict(cfg.delta, cfg.eps, cfg.eta)
    signed = tail.amplitude_v * np.sign(np.cos(tail.phase))
    ok = tail.resolved and m.steady
    return {
        "config": cfg.key(),
        "amplitude_v": tail.amplitude_v if ok else None,
        "signed_amplitude": signed if ok else None,
        "raw_amplitude_v": tail.amplitude_v,
        "resolved": tail.resolved,
        "steady": m.steady,
        "change": m.change,
        "noise_floor": tail.noise_floor,
        "phase": tail.phase,
        "t_run": m.t_run,
        "wavenumber": tail.wavenumber,
        "wavenumber_formula": formula_q(pulse.speed),
        "wavenumber_optical": optical_q(pulse.speed),
        "frequency": tail.frequency,
        "speed": pulse.speed,
        "c_eps": prof.c,
        "eps_measured": pulse.eps,
        "predicted_envelope": pred["envelope"],
        "predicted_amplitude": pred["amplitude"],
        "dt": m.record.dt,
        "steps": m.record.steps,
        "wall_s": m.record.wall_s,
    }


def simulate_and_measure(cfg: SimulationConfig, progress: bool = True, use_cache: bool = True) -> dict:
    if not use_cache:
        return _measure(cfg, progress)
    return cache.cached("diatomic-simulation", cfg.key(), lambda: _measure(cfg, progress))


def numerical_antiresonances(delta_: float, eps_: float, eta_min: float, eta_max: float, points: int,
                             refine: int, base: dict, progress: bool = True) -> dict:
    """Sweep eta, find sign changes of the measured signed amplitude between resolved neighbours and
    refine each by bisection; each root is reported as the midpoint of its last bracket +- half width."""
    run = lambda h: simulate_and_measure(SimulationConfig(ALPHA, delta_, eps_, float(h), chain="diatomic", **base),
                                         progress=False)
    grid = np.linspace(eta_min, eta_max, points)
    sweep = [run(h) for h in grid]
    roots = []
    for (h0, r0), (h1, r1) in zip(zip(grid, sweep), zip(grid[1:], sweep[1:])):
        if r0["signed_amplitude"] is None or r1["signed_amplitude"] is None:
            continue
        if np.sign(r0["signed_amplitude"]) == np.sign(r1["signed_amplitude"]):
            continue
        lo, hi, s_lo = h0, h1, np.sign(r0["signed_amplitude"])
        for _ in range(refine):
            mid = 0.5 * (lo + hi)
            s_mid = run(mid)["signed_amplitude"]
            if s_mid is None:
                break
            lo, hi = (mid, hi) if np.sign(s_mid) == s_lo else (lo, mid)
        roots.append({"eta": 0.5 * (lo + hi), "uncertainty": 0.5 * (hi - lo)})
    return {"roots": roots, "sweep": [{"eta": float(h), **{k: r[k] for k in (
        "signed_amplitude", "raw_amplitude_v", "noise_floor", "resolved", "steady", "phase")}}
        for h, r in zip(grid, sweep)]}
