"""The one interface through which the command line, sweeps, the bench and the scenes reach a chain.

A chain's adapter composes its derivation (``nanoptera.derive``) with the simulator and the run
controller (``nanoptera.numerics``): its run configuration, generated leading-order profiles, tail
branch, asymptotic prediction and measured comparison, and the cache folder of its runs. Every
method takes the wave as a :class:`~numerics.simulate.SimulationConfig` (the chain's parameters and
how it is run). The adapters are registered once, in :mod:`nanoptera.reports.registry`; a new chain
is one adapter there and one model in ``derive/``.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

from nanoptera.numerics.control import Measured, Profiles, RunController
from nanoptera.numerics.measure import TailBranch
from nanoptera.numerics.simulate import SimulationConfig

from . import cache


class Chain(ABC):
    """A chain's adapter. ``name``: what configurations and the command line call it; ``title``: its
    part of the report; ``alpha``: the contact exponent where the chain's asymptotics fix it (None
    where it is a parameter); ``commands``: the chain-specific commands and options it answers
    (``lambda``, ``antiresonance``, ``two-sided``)."""

    name: str
    title: str
    alpha: float | None = None
    commands: frozenset[str] = frozenset()

    def config(self, delta: float, eps: float, eta: float, alpha: float | None = None, k: float = 1.0,
               **run) -> SimulationConfig:
        """A run of this chain at ``(alpha, delta, eps, eta, k)``; ``run``: how it is run (domain, step,
        scheme, target...). Raises ``ValueError`` for a parameter the chain does not take."""
        if self.alpha is not None and alpha not in (None, self.alpha):
            raise ValueError(f"the {self.name} asymptotics are for alpha = {self.alpha:g}")
        if self.alpha is None and alpha is None:
            raise ValueError(f"the {self.name} chain needs alpha, the contact exponent")
        return SimulationConfig(self.alpha or alpha, delta, eps, eta, k, chain=self.name, **run)

    @abstractmethod
    def profiles(self, cfg: SimulationConfig) -> Profiles:
        """Generated leading order at ``cfg``'s nominal parameters, its strain model and tail settings."""

    @abstractmethod
    def branch(self, cfg: SimulationConfig) -> TailBranch:
        """The tail's dispersion branch and the wavenumbers near which its line is sought."""

    @abstractmethod
    def predict(self, cfg: SimulationConfig, c: float | None = None) -> dict:
        """Every predicted quantity of the chain's asymptotics at ``cfg`` (at speed ``c``, default c_eps)."""

    @abstractmethod
    def compare(self, cfg: SimulationConfig, m: Measured, branch: TailBranch) -> dict:
        """The chain's part of a measured result: the tail it reports, the formula's wavenumbers and
        predictions next to it."""

    @abstractmethod
    def derivation(self, argv: list[str]) -> int:
        """Print the derivation step by step (``nanoptera derive``)."""

    def extras(self, cfg: SimulationConfig) -> dict:
        """What ``nanoptera simulate`` prints besides the measured result (none by default)."""
        return {}

    @property
    def cache_kind(self) -> str:
        """Cache folder of the chain's measured runs (shared by ``simulate`` and the sweeps)."""
        return f"{self.name}-simulation"

    def measure(self, cfg: SimulationConfig, progress: bool = True, use_cache: bool = True) -> dict:
        """Simulate, measure pulse and tail, compare with the prediction; cached on disk."""
        compute = lambda: self._measured(cfg, progress)
        return cache.cached(self.cache_kind, cfg.key(), compute) if use_cache else compute()

    def _measured(self, cfg: SimulationConfig, progress: bool) -> dict:
        prof, branch = self.profiles(cfg), self.branch(cfg)
        m = RunController(prof, branch, progress).run(cfg)
        return m.summary() | {"config": cfg.key(), "c_eps": prof.c} | self.compare(cfg, m, branch)
