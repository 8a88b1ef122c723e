"""The run controller: a chain run from its leading order until its tail is measured to what is asked.

A run either keeps its configuration's domain and step and is extended until its tail is steady
(:meth:`RunController.run_until_steady`), or, given an accuracy target, is planned from it: domain,
time step and run length are each grown until their error estimate fits its share of the target
(:meth:`RunController.run_to_target`). One controller serves one wave of one chain: what is
chain-specific (the generated profiles, the leading-order strain model, the tail's dispersion branch)
is handed to it, so it knows nothing of SymPy or of which chain it runs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from nanoptera.errors import ParameterError

from .chains import Profile
from .integrators import SPLITTINGS
from .measure import (PulseMeasurement, SiteTailMeasurement, TailBranch, TailMeasurement, measure_pulse,
                      measure_tail, measure_tail_sites, pulse_speed, smallest_domain, tail_segment)
from .simulate import Record, Simulation, SimulationConfig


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


STEADY_CHANGE = 0.01  # unplanned runs: steady when the run cut at 3/4 of its length gives the same amplitude to 1%
# a planned run's error budget, fractions of its target: the run is extended, and its step refined,
# until those estimates are within their shares; converged means their sum is within the target
BUDGET = {"run_length": 0.5, "time_step": 0.25, "floor": 0.25}
PLANNED_MAX_SITES = 2048  # the largest domain a planned run grows to (twice the paper's M = 1024)
MAX_REFINEMENTS = 3  # time-step halvings a planned run may take
FOLLOW_CUTS = 4  # cuts of a run (at (3/4)^k of its length) the speed-following test reads: three predict the fourth
SPEED_RESOLVED = 10.0  # a slowing pulse: each cut's speed under the one before by this many standard errors (the larger)
RADIATION_SPREAD = 0.5  # a pulse slowed by its tail: deceleration / A^2 the same between the cuts within 50%
# where a planned run starts (run_to_target grows it from here): Blanes-Moan, the best scheme of
# `nanoptera bench`, from 3 steps a period, a first check at t = 400 at the earliest (later where the
# start-up's tail has not yet left the segment, see first_check) and the smallest domain that holds
# the tail segment (sites = 0: no larger starting domain asked for)
PLANNED_START = {"integrator": "blanes_moan4", "dt_per_period": 3.0, "t_final": 400.0, "sites": 0}


@dataclass(frozen=True)
class Cut:
    """A run measured on its first part (or whole): the time that part ends and the middle of the
    samples its tail is averaged over, the pulse's speed fitted over those samples, with its standard
    error, and the tail."""

    t: float
    t_mid: float
    speed: float
    speed_stderr: float
    tail: TailMeasurement


def follow_error(cuts: list[Cut]) -> float | None:
    """How far the last of successive cuts of a run is from following its slowing pulse's speed:
    ``ln A`` on the parabola in the speed through the three cuts before it, at the last one's speed,
    against its own (relative). None where a cut is unresolved or the speed does not fall from each
    cut to the next by ``SPEED_RESOLVED`` standard errors of either.

    A pulse that radiates a large tail slows as it goes and its tail, the travelling wave's at the
    pulse's speed, falls with it: no run length makes it steady, but the tail of each quarter of the
    run is the tail at that quarter's speed. The cuts at ``(3/4)^k`` of a run are each averaged over
    their own last quarter, so their samples follow each other without overlap; ``ln A`` is smooth
    in the speed, so a parabola through three cuts predicts the fourth's. Only a slowing pulse is
    asked: radiation takes energy from it, and a solitary wave of these chains carries more the
    faster it goes. A pulse whose speed rises is still relaxing from its start, and its tail may
    meet the parabola while off the travelling wave's; nor is every slowing radiation's (a pulse
    also slows as it relaxes from its start while its tail is small), so the slowing must be the
    tail's (:func:`radiation_spread`)."""
    cuts = cuts[-FOLLOW_CUTS:]
    if len(cuts) < FOLLOW_CUTS or not all(c.tail.resolved and math.isfinite(c.tail.amplitude_v) for c in cuts):
        return None
    slowing = [b.speed < a.speed - SPEED_RESOLVED * max(a.speed_stderr, b.speed_stderr) for a, b in zip(cuts, cuts[1:])]
    if not all(slowing) or radiation_spread(cuts) > RADIATION_SPREAD:
        return None
    speeds, logs = np.array([c.speed for c in cuts]), np.log([c.tail.amplitude_v for c in cuts])
    x, known = speeds[-1], speeds[:-1]  # Lagrange's form: exact where the speeds differ by only 1e-7
    weights = [np.prod([(x - b) / (a - b) for j, b in enumerate(known) if j != i]) for i, a in enumerate(known)]
    return float(abs(np.expm1(np.dot(weights, logs[:-1]) - logs[-1])))


def radiation_spread(cuts: list[Cut]) -> float:
    """How far the pulse's deceleration between successive cuts is from following its tail's square:
    ``max/min - 1`` of ``(c_k - c_{k+1}) / (tau_{k+1} - tau_k) / (A_k A_{k+1})``, ``tau`` the middle of
    each cut's averaged samples. The far field is linear, so the energy the tail
    carries off is ``A^2`` times what the chain's linear wave and the pulse's speed set, and the pulse
    loses it at ``E'(c)`` per unit of speed; over a run whose speed hardly moves those hardly change,
    so a pulse slowed by its tail decelerates as ``A^2`` (within ``RADIATION_SPREAD``). A pulse
    relaxing from its start decelerates at the relaxation's pace instead, whatever its tail."""
    mid = np.array([c.t_mid for c in cuts])
    speeds, amps = np.array([c.speed for c in cuts]), np.array([c.tail.amplitude_v for c in cuts])
    rate = -np.diff(speeds) / np.diff(mid) / (amps[:-1] * amps[1:])
    return float(rate.max() / rate.min() - 1)


@dataclass(frozen=True)
class Measured:
    """A finished run: its record, pulse and tail, run length, and the error estimates of its tail
    amplitude: of the run length, ``change``, between the whole run and its first 3/4, or, for a
    tail that follows its slowing pulse, ``follow_error`` (:func:`follow_error`; None where not
    asked or not applicable); ``dt_error``, of the time step (planned runs only, else None);
    ``floor_error``, noise floor over amplitude. ``cuts`` are the parts of the run measured, oldest
    first (the whole run last). ``sites`` is the second, independent measurement of the tail (site
    by site in time, without the pulse position; None where the run is too short for it); ``stopped`` says why the run
    ended. ``cfg`` is the configuration it ran with (a planned run's chosen domain and step);
    ``plan``, for a planned run, every trial it made (domain, steps a period, run length,
    amplitude, floor)."""

    cfg: SimulationConfig
    record: Record
    pulse: PulseMeasurement
    tail: TailMeasurement
    t_run: float
    change: float
    dt_error: float | None = None
    plan: tuple[dict, ...] = ()
    sites: SiteTailMeasurement | None = None
    stopped: str = ""
    follow_error: float | None = None
    cuts: tuple[Cut, ...] = ()

    @property
    def floor_error(self) -> float:
        return self.tail.noise_floor / max(self.tail.amplitude_v, 1e-300)

    @property
    def disagreement(self) -> float | None:
        """Relative difference of the two measurements of the tail amplitude (None without the second)."""
        if self.sites is None:
            return None
        return abs(self.sites.amplitude_v - self.tail.amplitude_v) / max(self.tail.amplitude_v, 1e-300)

    @property
    def tolerance(self) -> float:
        """What the run must reach: its target, or ``STEADY_CHANGE`` for an unplanned run."""
        return STEADY_CHANGE if self.cfg.target is None else self.cfg.target

    @property
    def agree(self) -> bool:
        """Both measurements resolved, their amplitudes within :attr:`tolerance` of each other."""
        return self.sites is not None and self.sites.resolved and self.disagreement <= self.tolerance

    @property
    def error(self) -> float | None:
        """Sum of the three estimates (planned runs), an estimate of the amplitude's relative error."""
        return None if self.dt_error is None else self.run_length_error + self.dt_error + self.floor_error

    @property
    def within_target(self) -> bool:
        """A planned run's :attr:`error` within its target (an unplanned run has none: True)."""
        return self.error is None or self.error <= self.cfg.target

    @property
    def run_length_error(self) -> float:
        """What a longer run would still change: ``follow_error`` for a tail that follows its pulse's
        speed (and is not steady), else ``change``."""
        return self.follow_error if self.follows_speed and not self.steady else self.change

    def summary(self) -> dict:
        """The run's measurements and error estimates as a plain dict (what a cached result holds)."""
        tail, pulse, rec = self.tail, self.pulse, self.record
        return {"raw_amplitude_v": tail.amplitude_v, "resolved": tail.resolved, "noise_floor": tail.noise_floor,
                "drift": tail.drift, "steady": self.steady, "change": self.change, "dt_error": self.dt_error,
                "follows_speed": self.follows_speed, "follow_error": self.follow_error,
                "cuts": [{"t": c.t, "speed": c.speed, "amplitude_v": c.tail.amplitude_v} for c in self.cuts],
                "floor_error": self.floor_error, "error": self.error, "converged": self.converged,
                "sites": self.cfg.sites, "dt_per_period": self.cfg.dt_per_period, "plan": list(self.plan),
                "t_run": self.t_run, "stopped": self.stopped, "phase": tail.phase, "wavenumber": tail.wavenumber,
                "amplitude_v_sites": None if self.sites is None else self.sites.amplitude_v,
                "sites_noise_floor": None if self.sites is None else self.sites.noise_floor,
                "sites_stderr": None if self.sites is None else self.sites.stderr,
                "sites_resolved": self.sites is not None and self.sites.resolved,
                "measurements_difference": self.disagreement, "measurements_agree": self.agree,
                "frequency": tail.frequency, "speed": pulse.speed, "speed_stderr": pulse.speed_stderr,
                "eps_measured": pulse.eps, "dt": rec.dt, "steps": rec.steps, "force_evals": rec.force_evals,
                "wall_s": rec.wall_s}

    @property
    def run_length_tolerance(self) -> float:
        """1%, or a planned run's share of its target."""
        return STEADY_CHANGE if self.cfg.target is None else BUDGET["run_length"] * self.cfg.target

    @property
    def steady(self) -> bool:
        """The change between the run and its first 3/4 within :attr:`run_length_tolerance`."""
        return self.change < self.run_length_tolerance

    @property
    def follows_speed(self) -> bool:
        """The tail follows the pulse's changing speed within :attr:`run_length_tolerance`
        (:func:`follow_error`)."""
        return self.follow_error is not None and self.follow_error < self.run_length_tolerance

    @property
    def converged(self) -> bool:
        """Resolved, within its target (planned runs) or steady or following its speed (unplanned), and
        the two independent measurements agree within the same tolerance."""
        within = (self.steady or self.follows_speed) if self.cfg.target is None else self.error <= self.cfg.target
        return self.tail.resolved and within and self.agree


class RunController:
    """Runs of one wave of one chain, measured and controlled to what is asked of them.

    Holds what every step of a run needs: the wave's ``profiles`` (leading order, strain model, how
    its tail is measured), the tail's dispersion ``branch`` (its candidate wavenumbers at a pulse
    speed, its group velocity) and whether to show ``progress``. A planned run records every trial
    it makes (domain, steps a period, run length, amplitude, floor) in :attr:`trials`.
    """

    def __init__(self, profiles: Profiles, branch: TailBranch, progress: bool = True):
        self.prof = profiles
        self.branch = branch
        self.progress = progress
        self.trials: list[dict] = []
        self._planning = False

    def run(self, cfg: SimulationConfig) -> Measured:
        """:meth:`run_to_target` when ``cfg.target`` is set, else :meth:`run_until_steady`."""
        return self.run_until_steady(cfg) if cfg.target is None else self.run_to_target(cfg)

    def start(self, cfg: SimulationConfig) -> Simulation:
        prof = self.prof
        return Simulation.start(cfg, prof.u0, prof.du0, prof.v0, prof.dv0, prof.c)

    def measure(self, sim: Simulation, fraction: float = 1.0) -> tuple[PulseMeasurement, TailMeasurement]:
        """Pulse and tail of ``sim`` so far (of its first ``fraction``, :meth:`measure_record`); a
        planned run's whole-run measurement is a trial (:attr:`trials`)."""
        pulse, tail = self.measure_record(sim.record(), sim.cfg.eps, sim.chain.tail_to_v, fraction)
        if self._planning and fraction == 1.0:
            self.trials.append({"sites": sim.cfg.sites, "dt_per_period": sim.cfg.dt_per_period, "t": sim.t,
                                "amplitude_v": tail.amplitude_v, "noise_floor": tail.noise_floor,
                                "wall_s": sim.wall_s})
        return pulse, tail

    def measure_record(self, rec: Record, eps: float, to_v: Callable[[float], float],
                       fraction: float = 1.0) -> tuple[PulseMeasurement, TailMeasurement]:
        """Pulse and tail of a record (of its first ``fraction``: the speed is that part's, the eps the
        record's last strain profile's, the one a record keeps), ``to_v`` the chain's conversion of a
        signal amplitude to one of ``v``. The pulse's speed is fitted over the samples the tail is
        averaged over: a pulse that radiates a large tail slows as it goes, and its tail,
        exponentially sensitive to the speed, follows the speed of the same samples, not of a longer
        stretch."""
        prof = self.prof
        pulse = measure_pulse(rec, prof.strain, eps, 1 - prof.settle)  # over the tail's samples
        if fraction < 1:
            rec = rec.until(fraction)
            pulse = replace(pulse, **dict(zip(("speed", "speed_stderr"), pulse_speed(rec, 1 - prof.settle))))
        tail = measure_tail(rec, self.branch(pulse.speed), pulse.speed, prof.width, to_v, prof.settle,
                            prof.bandwidth, self.branch.resonance(pulse.speed))
        return pulse, tail

    def cut(self, sim: Simulation, fraction: float = 1.0,
            measured: tuple[PulseMeasurement, TailMeasurement] | None = None) -> Cut:
        """``sim`` so far measured on its first ``fraction`` (``measured``: its whole-run pulse and
        tail, when already measured), as a :class:`Cut`."""
        pulse, tail = measured or self.measure(sim, fraction)
        t = sim.record().until(fraction).times[-1] if fraction < 1 else sim.t
        return Cut(t, t * (1 + self.prof.settle) / 2, pulse.speed, pulse.speed_stderr, tail)

    def sites(self, sim: Simulation) -> SiteTailMeasurement | None:
        """The second measurement of ``sim``'s tail (:func:`~numerics.measure.measure_tail_sites`), None
        where the averaged part of the run is too short for a site's whole pass through the segment."""
        prof = self.prof
        try:
            return measure_tail_sites(sim.record(), self.branch, prof.width, sim.chain.tail_to_v, prof.settle,
                                      prof.bandwidth)
        except ParameterError:  # the averaged part too short for a whole pass
            return None

    def extend_until_steady(self, sim: Simulation, tolerance: float, dt_error: float | None = None,
                            measured: tuple[PulseMeasurement, TailMeasurement] | None = None) -> Measured:
        """Extend ``sim`` by a third of its length while its tail is resolved but neither steady to
        ``tolerance`` nor following its pulse's speed to it, or unresolved (a longer average lowers the
        floor, and the start-up's tail leaves the segment), as long as the run stays within ``t_max``.
        Steady: the amplitude of the whole run against that of its first 3/4, which after an extension
        by a third is the run measured before it (before the first extension, the run cut at 3/4).
        Following its speed (:func:`follow_error`, asked of a resolved tail that is not steady): the
        whole run against the three cuts before it, at 27/64 and 9/16 of the run measured once where
        the extensions have not yet made them. ``measured``: ``sim``'s pulse and tail as they stand,
        when already measured. The result carries the second measurement of the tail and why the run
        stopped."""
        cfg = sim.cfg
        pulse, tail = measured or self.measure(sim)
        cuts = [self.cut(sim, 0.75), self.cut(sim, measured=(pulse, tail))]
        while True:
            change = _relative(cuts[-2].tail, tail)
            # a NaN change (the 3/4 cut holds no samples to average: a run of ~100 on the diatomic
            # chain, whose band-pass drops its last 40) is not below the tolerance: not steady, extended
            steady = tail.resolved and change < tolerance
            following = None
            if tail.resolved and not steady:
                cuts = [self.cut(sim, 0.75**k) for k in range(FOLLOW_CUTS - 1, len(cuts) - 1, -1)] + cuts
                following = follow_error(cuts)
            settled = steady or (following is not None and following < tolerance)
            m = Measured(cfg, sim.record(), pulse, tail, sim.t, change, dt_error, tuple(self.trials),
                         self.sites(sim) if settled else None, follow_error=following, cuts=tuple(cuts))
            # a longer run averages both measurements further, and lowers a floor over its share (a
            # doubled domain would keep a steady run's floor where it is)
            done = settled and m.agree and m.within_target
            if done or 4 * sim.t / 3 > cfg.t_max + 1e-9:
                return replace(m, sites=m.sites or self.sites(sim), stopped=_stop_reason(m, done))
            sim.advance(sim.t / 3, self.progress)
            pulse, tail = self.measure(sim)
            cuts.append(self.cut(sim, measured=(pulse, tail)))

    def run_until_steady(self, cfg: SimulationConfig) -> Measured:
        """Run ``t_final``, then extend until the tail is steady to ``STEADY_CHANGE`` (an unplanned run:
        fixed domain and step)."""
        self.trials, self._planning = [], False
        sim = self.start(cfg)
        sim.advance(cfg.t_final, self.progress)
        return self.extend_until_steady(sim, STEADY_CHANGE)

    def converge_time_step(self, sim: Simulation) -> tuple[Simulation, float, bool, tuple]:
        """Check ``sim``'s step against a run of the same length at twice as many steps a period: the
        time-step error of the coarser is ``|A_h - A_{h/2}| 2^p / (2^p - 1)`` (order ``p``, Richardson).
        While it exceeds its share of the target the finer run goes on as the main one and is itself
        checked against a step halved again. The tail's time-step error is set by dispersion of pulse
        and tail, present from the start, so a check on the first part of a run stands for all of it.
        Returns the run, the error, whether the check saw a tail (both runs resolved), and the run's
        pulse and tail measurements."""
        order = SPLITTINGS[sim.cfg.integrator].order
        coarse = self.measure(sim)
        for _ in range(MAX_REFINEMENTS + 1):
            fine = self.start(replace(sim.cfg, dt_per_period=2 * sim.cfg.dt_per_period))
            fine.advance(sim.t, self.progress)
            finer = self.measure(fine)
            a, b = coarse[1], finer[1]
            error = _relative(a, b) * 2**order / (2**order - 1)
            seen = a.resolved and b.resolved
            if error <= BUDGET["time_step"] * sim.cfg.target or not seen:
                return sim, error, seen, coarse
            sim, coarse = fine, finer
        return sim, error, seen, coarse

    def first_check(self, cfg: SimulationConfig) -> float:
        """When a planned run is first measured: ``cfg.t_final``, or later, once the tail in the averaged
        samples was all emitted after the start-up.

        Tail emitted at time ``tau`` falls back from the pulse at ``drift = c - v_g`` (the group velocity
        of the tail's branch at its wavenumber, :meth:`TailBranch.drift`), so at time ``t`` it sits at
        ``zeta = -drift (t - tau)``. The samples averaged at a check at ``T`` are those after
        ``settle T``, and the segment reaches back to ``lo``: the oldest tail they hold was emitted at
        ``settle T - |lo| / drift``. The start-up is taken as the first ``|lo| / drift`` time units, the
        time its own tail needs to cross the segment (the leading order relaxes to the lattice's wave
        while it radiates, at a rate that is the chain's, not the segment's; taking the crossing time is
        the conservative end), so ``T >= 2 |lo| / (drift settle)``."""
        lo = tail_segment(cfg.sites, self.prof.width, bool(self.prof.bandwidth))[0]
        drift = self.branch.drift(self.prof.c)
        if drift <= 0:  # the tail keeps up with the pulse: it never leaves, only the run budget bounds the wait
            return cfg.t_max
        return max(cfg.t_final, 2 * abs(lo) / (drift * self.prof.settle))

    def planned_run(self, cfg: SimulationConfig) -> Measured:
        """One domain of :meth:`run_to_target`: to :meth:`first_check`, the time-step check, then the
        extension; a tail that only appeared during the extension has its step checked again on the
        whole run."""
        sim = self.start(cfg)
        sim.advance(min(self.first_check(cfg), cfg.t_max), self.progress)
        sim, dt_error, seen, measured = self.converge_time_step(sim)
        tolerance = BUDGET["run_length"] * cfg.target
        m = self.extend_until_steady(sim, tolerance, dt_error, measured)
        if m.tail.resolved and not seen:
            again = self.start(m.cfg)  # a fresh run of m's configuration to its length (m keeps no state)
            again.advance(m.t_run, self.progress)
            sim, dt_error, _, measured = self.converge_time_step(again)
            m = self.extend_until_steady(sim, tolerance, dt_error, measured)
        return m

    def run_to_target(self, cfg: SimulationConfig) -> Measured:
        """A run planned from ``cfg.target``, the relative error allowed in the tail amplitude.

        Domain: from ``cfg.sites`` (at least the smallest whose tail segment holds
        ``numerics.measure.SEGMENT_SITES``), doubled while a resolved tail misses the target with its
        noise floor over its share, or not settled (steady or following its speed) by ``t_max``, up to
        ``PLANNED_MAX_SITES`` (a doubling restarts the run: the floor estimate scatters by ~2x between checks,
        so it is not grown for a floor that still fits the target); the result is the last domain's
        run (the first converged, else the largest: an unconverged run's error estimate says little),
        its plan every trial.
        Time step: :meth:`converge_time_step`. Run length: extended until the amplitude is steady to its
        share of the target (:meth:`extend_until_steady`). The shares are ``BUDGET``; the run's
        :attr:`Measured.error` adds the three estimates, and :attr:`Measured.plan` lists every trial.
        """
        if cfg.integrator not in SPLITTINGS:
            raise ParameterError(f"a planned run needs a fixed-step scheme, not {cfg.integrator!r}")
        if not 0 < cfg.target < 1:
            raise ParameterError(f"a target is a relative error in (0, 1), not {cfg.target!r}")
        sites = max(cfg.sites, smallest_domain(self.prof.width, bool(self.prof.bandwidth)))
        sites += sites % 2  # the diatomic chain needs an even number of particles
        self.trials, self._planning = [], True
        while True:
            m = self.planned_run(replace(cfg, sites=sites))
            # a longer segment lowers a resolved tail's floor (an unresolved one has had its run extended),
            # and a larger domain clears what the start-up leaves in it at another pace: grown when the
            # run misses its target with its floor over its share or its tail neither steady nor
            # following its speed by t_max
            unsettled = not (m.steady or m.follows_speed)
            grow = m.tail.resolved and not m.converged and (m.floor_error > BUDGET["floor"] * cfg.target or unsettled)
            if not grow or 2 * sites > PLANNED_MAX_SITES:
                return replace(m, plan=tuple(self.trials))
            sites *= 2


def _relative(a: TailMeasurement, b: TailMeasurement) -> float:
    return abs(a.amplitude_v - b.amplitude_v) / max(b.amplitude_v, 1e-300)


def _stop_reason(m: Measured, done: bool) -> str:
    """Why :meth:`RunController.extend_until_steady` stopped ``m``: steady or following its speed with
    both measurements agreeing, or what was still missing when one more third would have passed
    ``t_max``."""
    steady = m.tail.resolved and m.steady
    if done and steady:
        return "steady, both measurements agree"
    if done:
        first, last = m.cuts[-FOLLOW_CUTS], m.cuts[-1]
        return (f"follows its speed (changed by {m.change:.2g} since 3/4 of the run, its speed by "
                f"{last.speed / first.speed - 1:.2g} from t = {first.t:.6g}), both measurements agree")
    if not m.tail.resolved:
        missing = "unresolved"
    elif not (steady or m.follows_speed):
        missing = (f"not steady (changed by {m.change:.2g}"
                   + ("" if m.follow_error is None else f", its speed's trend missed by {m.follow_error:.2g}") + ")"
                   if not math.isnan(m.change) else "not steady (the run cut at 3/4 is too short to compare)")
    elif m.sites is None:
        missing = "too short for the site-by-site measurement"
    elif not m.agree:
        missing = f"the two measurements differ by {m.disagreement:.2g}"
    else:
        missing = f"error {m.error:.2g} over the target {m.cfg.target:g} (its floor {m.floor_error:.2g})"
    return f"{missing} at t = {m.t_run:.6g}: one more third would pass t_max = {m.cfg.t_max:g}"
