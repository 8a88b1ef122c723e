"""Diatomic predictions, simulations and anti-resonances, composed from derive and numerics."""
from __future__ import annotations

from functools import lru_cache

import mpmath
import numpy as np
import sympy as sp

from nanoptera.derive import inner, singulant
from nanoptera.derive.diatomic import amplitude_functions, profiles as derived_profiles
from nanoptera.derive.dispersion import dispersion_branches, q
from nanoptera.derive.models import delta, diatomic, eta
from nanoptera.numerics.measure import TailBranch, resonant_wavenumber
from nanoptera.numerics.simulate import SimulationConfig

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
