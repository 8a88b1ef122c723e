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
    nominal parameters, the nominal speed, the strain model ``strain(zeta, eps)`` for the fit, the
    pulse width, and how the chain's tail is measured (``settle`` fraction, band-pass ``bandwidth``)."""

    u0: Profile
    du0: Profile
    v0: Profile
    dv0: Profile
    c: float
    strain: Callable
    width: float
    settle: float = 0.75
    bandwidth: float | None = None


STEADY_CHANGE = 0.01  # steady: the run cut at 3/4 of its length gives the same amplitude to 1%


@dataclass(frozen=True)
class Measured:
    """A finished run: its record, pulse and tail, run length, and ``change``, the relative
    difference between the tail amplitude of the whole run and of its first 3/4."""

    record: Record
    pulse: PulseMeasurement
    tail: TailMeasurement
    t_run: float
    change: float

    @property
    def steady(self) -> bool:
        return self.change < STEADY_CHANGE


def run_until_steady(cfg: SimulationConfig, prof: Profiles, candidates: Callable[[float], list[float]],
                     progress: bool = True) -> Measured:
    """Run ``t_final``; while the tail is not steady, extend by ``t_final/2`` up to ``t_max``.

    Steady means the tail amplitude measured on the whole run and on its first 3/4 agree to
    ``STEADY_CHANGE``; an unresolved tail is not extended. ``candidates(speed)`` gives the wavenumbers near which the line is searched.
    """
    sim = Simulation.start(cfg, prof.u0, prof.du0, prof.v0, prof.dv0, prof.c)
    sim.advance(cfg.t_final, progress)
    while True:
        rec = sim.record()
        pulse = measure_pulse(rec, prof.strain, cfg.eps)
        tails = [measure_tail(r, candidates(pulse.speed), pulse.speed, prof.width, sim.chain.tail_to_v,
                              prof.settle, prof.bandwidth) for r in (rec, rec.until(0.75))]
        change = abs(tails[0].amplitude_v - tails[1].amplitude_v) / max(tails[0].amplitude_v, 1e-300)
        # an unresolved tail stays unresolved: extend only a resolved one that still drifts
        if change < STEADY_CHANGE or not tails[0].resolved or sim.t + cfg.t_final / 2 > cfg.t_max + 1e-9:
            return Measured(rec, pulse, tails[0], sim.t, change)
        sim.advance(cfg.t_final / 2, progress)
