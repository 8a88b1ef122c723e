"""Woodpile predictions and simulations, composed from the generated functions and the simulator."""
from __future__ import annotations

import numpy as np

from nanoptera.derive.woodpile import dispersion, numeric
from nanoptera.numerics.driven import driven_tail_amplitude
from nanoptera.numerics.measure import TailBranch, resonant_wavenumber
from nanoptera.numerics.simulate import SimulationConfig

from . import cache
from .measurement import Profiles, run_measured


def predict(alpha: float, delta: float, eps: float, eta: float, k: float = 1.0,
            two_sided: bool = False, c: float | None = None) -> dict:
    """Every predicted quantity of the woodpile asymptotics at one parameter set (e:woodpile_sn).

    ``c`` defaults to ``c_eps`` (1:u00); pass a measured speed to evaluate the formula there.
    """
    f = numeric()
    speed = float(f.c_eps(alpha, delta, eps)) if c is None else c
    amp = f.amplitude_two_sided if two_sided else f.amplitude
    q = float(f.wavenumber(eta, k, speed))
    return {
        "c": speed,
        "wavenumber": q,
        "frequency": speed * q,
        "exponent": float(f.exponent(eps, eta, k, speed)),
        "Lambda": complex(f.Lambda(alpha, delta, k, speed)),
        "amplitude": float(amp(alpha, delta, eps, eta, k, speed)),
        "two_sided": two_sided,
    }


def optical_crossing(alpha: float, delta: float, eta: float, k: float, speed: float) -> float:
    """Wavenumber where ``omega = speed q`` meets the optical branch of the linear chain."""
    return candidates(alpha, delta, eta, k).crossing(speed)


def candidates(alpha: float, delta: float, eta: float, k: float) -> TailBranch:
    """The woodpile's tail: sought near the formula's wavenumber (e:woodpile_sn) and the optical
    crossing, on the optical branch of the linear chain."""
    f, branch = numeric(), dispersion()[1]
    optical = lambda q: branch(q, alpha, delta, k, eta)
    return TailBranch(lambda s: [float(f.wavenumber(eta, k, s)), resonant_wavenumber(optical, s, 4 * np.pi)], optical)


def driven_oscillator(alpha: float, delta: float, eps: float, eta: float, k: float) -> float:
    """Tail of one light oscillator driven by the generated u_0 at c_eps (numerics.driven)."""
    f = numeric()
    c = float(f.c_eps(alpha, delta, eps))
    return driven_tail_amplitude(lambda x: f.u0(x, alpha, delta, eps), lambda x: f.du0(x, alpha, delta, eps),
                                 c, eta, k, 1 / eps)


def profiles(alpha: float, delta: float, eps: float) -> Profiles:
    """Generated woodpile leading order (1:u0, 1:v0: u_0 = v_0) and its bond strain."""
    f = numeric()
    u0 = lambda x: f.u0(x, alpha, delta, eps)
    du0 = lambda x: f.du0(x, alpha, delta, eps)
    strain = lambda z, e: f.u0(z + 0.5, alpha, delta, e) - f.u0(z - 0.5, alpha, delta, e)
    return Profiles(u0, du0, u0, du0, float(f.c_eps(alpha, delta, eps)), strain, 1 / eps)


def _measure(cfg: SimulationConfig, progress: bool) -> dict:
    f = numeric()
    a, d, e = cfg.alpha, cfg.delta, cfg.eps
    prof = profiles(a, d, e)
    tail_branch = candidates(a, d, cfg.eta, cfg.k)
    m = run_measured(cfg, prof, tail_branch, progress)
    pulse, tail = m.pulse, m.tail
    q_formula, q_optical = tail_branch(pulse.speed)
    nominal = predict(a, d, e, cfg.eta, cfg.k)
    measured = predict(a, d, pulse.eps, cfg.eta, cfg.k, c=pulse.speed)
    return m.summary() | {
        "config": cfg.key(),
        "amplitude_v": tail.amplitude_v if tail.resolved else None,
        "amplitude_r2": tail.amplitude_signal if tail.resolved else None,
        "wavenumber_formula": q_formula,
        "frequency_formula": pulse.speed * q_formula,
        "wavenumber_optical": q_optical,
        "c_eps": prof.c,
        "predicted_nominal": nominal["amplitude"],
        "predicted_measured": measured["amplitude"],
        "ratio_nominal": nominal["amplitude"] / tail.amplitude_v if tail.resolved else None,
        "ratio_measured": measured["amplitude"] / tail.amplitude_v if tail.resolved else None,
    }


def simulate_and_measure(cfg: SimulationConfig, progress: bool = True, use_cache: bool = True) -> dict:
    """Simulate, measure pulse and tail, and compare with the formula; cached on disk."""
    if not use_cache:
        return _measure(cfg, progress)
    return cache.cached("woodpile-simulation", cfg.key(), lambda: _measure(cfg, progress))
