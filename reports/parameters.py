"""A chain's parameters: their limits, the run configuration of a wave, the contact exponent, the
speed eps stands for, the assumptions of the asymptotics that fail, and the checks and cost of a run
before it starts (:class:`Parameters`, the base of every chain's adapter,
:class:`~reports.adapter.Chain`).
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import replace
from typing import Callable

import numpy as np

from nanoptera.derive.generate import TravellingWaveFunctions
from nanoptera.derive.numeric import travelling_wave_functions
from nanoptera.errors import NoWaveError, ParameterError
from nanoptera.numerics import bind
from nanoptera.numerics.control import MAX_REFINEMENTS, PLANNED_MAX_SITES as MAX_SITES, Profiles
from nanoptera.numerics.measure import MIN_SEGMENT, TailBranch, smallest_domain, tail_segment
from nanoptera.numerics.simulate import Footprint, SimulationConfig, footprint

from .model import ModelWave

# The parameters the chains' generated formulas and the simulator take, (lowest, highest); alpha's
# lowest, 1, is excluded, the others' included. Outside these, products and powers of the
# parameters leave the double range in the generated functions (delta^(alpha/2) in c_eps with alpha
# up to ALPHA_MAX, 1/(c eps eta) in the tail exponent, eps^2 in the speed) before any physics is
# in question; inside, every formula is finite or underflows to zero. The asymptotics themselves
# hold in a much smaller region, which :meth:`Parameters.assumptions` reports without refusing.
ALPHA_MAX = 10.0  # contact exponents: Hertz 3/2, the woodpile's cylinders ~1 to 5/2; 10 is generous
SCALE_LIMITS = (1e-12, 1e12)  # delta, eps, eta, k: twelve decades either side of the paper's O(1) values
LIMITS: dict[str, tuple[float, float]] = {"alpha": (1.0, ALPHA_MAX), "delta": SCALE_LIMITS, "eps": SCALE_LIMITS,
                                          "eta": SCALE_LIMITS, "k": SCALE_LIMITS}
SMALL = 1.0  # eps and eta are the asymptotics' small parameters: at 1 or above they are not small
MIN_EXPONENT = 1.0  # the tail exp(-exponent) is exponentially small only for an exponent well above 1
UNDERFLOW_EXPONENT = 745.0  # exp(-745) is below the smallest double: the predicted tail underflows to 0


def wave_parameters(cfg: SimulationConfig) -> dict[str, float]:
    """The parameters of the wave of ``cfg`` that its model's travelling-wave systems take, by name
    (numerics.bind's ``params``, besides the speed)."""
    return {name: getattr(cfg, name) for name in travelling_wave_functions(cfg.chain).parameters}


class Parameters(ABC):
    """A chain's parameters and run configuration. ``name``: what configurations and the command line
    call it; ``alpha``: the contact exponent where the chain's asymptotics fix it (None where it is a
    parameter); ``limits``: the parameters' ranges (module ``LIMITS``)."""

    name: str
    alpha: float | None = None
    limits: dict[str, tuple[float, float]] = LIMITS

    @abstractmethod
    def profiles(self, cfg: SimulationConfig) -> Profiles:
        """Generated leading order at ``cfg``'s nominal parameters, its strain model and tail settings."""

    @abstractmethod
    def branch(self, cfg: SimulationConfig) -> TailBranch:
        """The tail's dispersion branch and the wavenumbers near which its line is sought."""

    @abstractmethod
    def tail_exponent(self, cfg: SimulationConfig) -> float:
        """The exponent of the predicted tail, ``Re chi / eta`` (the tail is ``~ exp(-exponent)``)."""

    def reconfigured(self, config: dict) -> SimulationConfig:
        """The configuration whose ``key()`` is ``config`` (a result's), to run it again."""
        return SimulationConfig(**config)

    def wave_values(self, cfg: SimulationConfig) -> dict[str, float]:
        """The parameters of the wave of ``cfg`` that its model's travelling-wave systems take, by name."""
        return wave_parameters(cfg)

    def kind(self, what: str) -> str:
        """The cache folder of the chain's results of kind ``what`` (``simulation``, ``solver`` ...)."""
        return f"{self.name}-{what}"

    @property
    def wave(self) -> ModelWave:
        """The chain's model's travelling waves (reports.model): the solver and the exact core."""
        return ModelWave(self.name)

    @property
    def functions(self) -> TravellingWaveFunctions:
        """The chain's generated travelling-wave systems (derive.travelling_wave), to be bound to a
        wave's numbers by numerics.bind."""
        return travelling_wave_functions(self.name)

    def check_parameters(self, **values: float | None) -> None:
        """Refuse (ParameterError naming the parameter and its limit) a value outside :attr:`limits`
        (``alpha``: above 1 and at most ``ALPHA_MAX``; the others within ``SCALE_LIMITS``), before
        anything is computed from it. None: not given."""
        for name, value in values.items():
            if value is None or name not in self.limits:
                continue
            low, high = self.limits[name]
            strict = name == "alpha"  # alpha = 1 is the linear chain: no solitary wave
            if not math.isfinite(value) or value > high or (value <= low if strict else value < low):
                bound = f"> {low:g}" if strict else f">= {low:g}"
                raise ParameterError(f"{name} must be {bound} and <= {high:g} (the range where the {self.name} "
                                     f"formulas stay within double precision), got {value:g}")

    def config(self, *, alpha: float | None = None, delta: float, eps: float, eta: float, k: float = 1.0,
               **run) -> SimulationConfig:
        """A run of this chain at ``(alpha, delta, eps, eta, k)``; ``run``: how it is run (domain, step,
        scheme, target...). Raises ParameterError for a parameter the chain does not take."""
        return SimulationConfig(self.exponent(alpha, k), delta, eps, eta, k, chain=self.name, **run)

    def exponent(self, alpha: float | None, k: float = 1.0) -> float:
        """The contact exponent of a wave given ``alpha`` (None: not given) and ``k``; ParameterError
        for a parameter the chain does not take."""
        if self.alpha is not None and alpha not in (None, self.alpha):
            raise ParameterError(f"the {self.name} asymptotics are for alpha = {self.alpha:g}")
        if self.alpha is None and alpha is None:
            raise ParameterError(f"the {self.name} chain needs alpha, the contact exponent")
        return self.alpha or alpha

    def speed(self, *, alpha: float | None = None, delta: float, eps: float) -> float:
        """The speed that eps stands for: ``c_eps`` (1:u00, e:leading), generated."""
        law = {"alpha": self.exponent(alpha), "delta": delta}
        return float(self.functions.c_eps(**{n: law[n] for n in self.functions.law_parameters}, epsilon=eps))

    def eps_of(self, *, alpha: float | None = None, delta: float, speed: float) -> float:
        """The eps whose ``c_eps`` (1:u00, e:leading) is ``speed`` (numerics.bind.eps_of): the formula's
        eps of a wave asked by its speed; NoWaveError for a speed not above the sound speed."""
        law = {"alpha": self.exponent(alpha), "delta": delta}
        return bind.eps_of(self.functions.c_eps, {n: law[n] for n in self.functions.law_parameters}, speed=speed)

    def wave_speed(self, cfg: SimulationConfig, c: float | None = None) -> float:
        """``c``, or where None the speed that ``cfg``'s eps stands for (:meth:`speed`)."""
        return self.speed(alpha=cfg.alpha, delta=cfg.delta, eps=cfg.eps) if c is None else c

    def named(self, cfg: SimulationConfig,
              wavenumbers: Callable[[float], list[float]]) -> Callable[[float], list[float]]:
        """``wavenumbers(speed)`` whose NoWaveError (no crossing of the tail's branch) names the chain
        and the parameters of ``cfg`` that set the branch."""
        names = ("alpha", "delta", "eta", "k") if self.alpha is None else ("delta", "eta")

        def at(speed: float) -> list[float]:
            try:
                return wavenumbers(speed)
            except NoWaveError as exc:
                given = ", ".join(f"{n} = {getattr(cfg, n):g}" for n in names)
                raise NoWaveError(f"{exc}: the {self.name} tail has no wavenumber at {given}") from None
        return at

    def assumptions(self, cfg: SimulationConfig) -> list[str]:
        """The assumptions of the chain's asymptotics that fail at ``cfg``, one line each (none: all
        hold). The prediction is still computed; these say why not to trust it. Shared by both
        chains: eps small (the long-wave expansion), eta small (the exponential asymptotics), weak
        nonlinearity (the leading order's peak strain, ~eps^2/(alpha - 1) of delta, below delta, so
        the contacts stay closed as the analysis assumes, derive.lattice.without_contact), and an
        exponentially small, representable tail."""
        out = []
        fails = lambda what, why: out.append(f"assumption fails: {what}: {why}")
        if cfg.eps >= SMALL:
            fails("eps small (the long-wave, KdV expansion is in powers of eps)", f"eps = {cfg.eps:g} >= {SMALL:g}")
        if cfg.eta >= SMALL:
            fails("eta small (the exponential asymptotics are for eta -> 0, mass ratio eta^2)",
                  f"eta = {cfg.eta:g} >= {SMALL:g}")
        with np.errstate(all="ignore"):
            ratio = abs(float(self.profiles(cfg).strain(0.0, cfg.eps))) / cfg.delta
        if not ratio < 1:
            fails("weak nonlinearity, alpha > 1 by more than eps^2 (the leading order's peak strain, "
                  "~eps^2/(alpha - 1) of delta, below delta)",
                  f"it is {ratio:.3g} delta at alpha = {cfg.alpha:.10g}, eps = {cfg.eps:g}")
        with np.errstate(all="ignore"):
            exponent = float(self.tail_exponent(cfg))
        if not exponent >= MIN_EXPONENT:
            fails("an exponentially small tail (exponent Re chi/eta >> 1)",
                  f"exponent = {exponent:.3g} at eps = {cfg.eps:g}, eta = {cfg.eta:g}")
        elif not exponent < UNDERFLOW_EXPONENT:
            fails(f"a tail within double precision (exponent Re chi/eta below {UNDERFLOW_EXPONENT:g})",
                  f"exponent = {exponent:.3g} at delta = {cfg.delta:g}, eps = {cfg.eps:g}, eta = {cfg.eta:g}: "
                  "the predicted amplitude underflows (to 0 or nearly)")
        return out

    def check_run(self, cfg: SimulationConfig) -> None:
        """Refuse (ParameterError naming the parameters; NoWaveError for the branch) a run that could
        only fail once it has run: a domain whose tail segment is shorter than ``MIN_SEGMENT``
        (numerics.measure.measure_tail), or a tail branch that the line ``omega = c q`` does not
        cross at the nominal speed."""
        prof = self.profiles(cfg)
        if cfg.target is None:  # a planned run grows its domain to hold the segment (run_to_target)
            lo, hi = tail_segment(cfg.sites, prof.width, bool(prof.bandwidth))
            if not hi - lo >= MIN_SEGMENT:
                need = smallest_domain(prof.width, bool(prof.bandwidth), MIN_SEGMENT, multiple=2)
                raise ParameterError(f"sites = {cfg.sites} is too few for a {MIN_SEGMENT}-site tail segment behind "
                                     f"the {self.name} pulse at eps = {cfg.eps:g}: at least {need} sites")
        self.branch(cfg)(prof.c)  # both candidate wavenumbers: raises naming the chain's parameters

    def footprint(self, cfg: SimulationConfig) -> tuple[Footprint, SimulationConfig]:
        """The cost of the longest run ``cfg`` may become, estimated before it starts
        (numerics.simulate.footprint), and that run's configuration. Unplanned: extended up to
        ``t_max`` (or run to a longer ``t_final``). Planned: its finest and largest trial, the domain
        grown to ``MAX_SITES`` (or the segment's smallest, if larger) and the step halved
        ``MAX_REFINEMENTS + 1`` times."""
        prof = self.profiles(cfg)
        longest = cfg
        if cfg.target is not None:
            sites = max(cfg.sites, smallest_domain(prof.width, bool(prof.bandwidth)), MAX_SITES)
            longest = replace(cfg, sites=sites + sites % 2,
                              dt_per_period=cfg.dt_per_period * 2 ** (MAX_REFINEMENTS + 1))
        with np.errstate(all="ignore"):
            compression = abs(float(prof.strain(0.0, cfg.eps)))
        return footprint(longest, compression, max(cfg.t_final, cfg.t_max)), longest
