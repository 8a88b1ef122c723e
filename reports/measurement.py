"""Run a chain from its leading order until the tail is steady, and measure pulse and tail.

Shared by the woodpile and the diatomic chain: the chain-specific parts (generated profiles, the
leading-order strain model, the candidate tail wavenumbers) are passed in.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from numerics.chains import Profile
from numerics.measure import PulseMeasurement, TailMeasurement, measure_pulse, measure_tail
from numerics.simulate import Record, Simulation, SimulationConfig


@dataclass(frozen=True)
class Profiles:
    """Generated leading-order displacements (heavy ``u0``, light ``v0``) and their derivatives at
    nominal parameters, the nominal speed, and the strain model ``strain(zeta, eps)`` for the fit."""

    u0: Profile
    du0: Profile
    v0: Profile
    dv0: Profile
    c: float
    strain: Callable
    width: float


@dataclass(frozen=True)
class Measured:
    record: Record
    pulse: PulseMeasurement
    tail: TailMeasurement
    t_run: float


def run_until_steady(cfg: SimulationConfig, prof: Profiles, candidates: Callable[[float], list[float]],
                     progress: bool = True) -> Measured:
    """Run ``t_final``; while the tail is not steady, extend by ``t_final/2`` up to ``t_max``.

    ``candidates(speed)`` gives the wavenumbers near which the tail line is searched.
    """
    sim = Simulation.start(cfg, prof.u0, prof.du0, prof.v0, prof.dv0, prof.c)
    sim.advance(cfg.t_final, progress)
    while True:
        rec = sim.record()
        pulse = measure_pulse(rec, prof.strain, cfg.eps)
        tail = measure_tail(rec, candidates(pulse.speed), pulse.speed, prof.width,
                            sim.chain.tail_to_v, sim.chain.tail_spacing)
        if tail.steady or sim.t + cfg.t_final / 2 > cfg.t_max + 1e-9:
            return Measured(rec, pulse, tail, sim.t)
        sim.advance(cfg.t_final / 2, progress)
