"""The predicted one-sided tails of one wave with any choice of corrections (:class:`Corrections`),
each core computed once however many choices ask for it: on the eta = 0 core
(:class:`StokesPredictor`), on the outer expansion of linear light equations
(:class:`OuterSeriesPredictor`, the woodpile) or with the light equations kept
(:class:`LightResponsePredictor`, the diatomic chain), the last two truncated where their orders stop
converging (:func:`~.residue.optimal_truncation`). :func:`stokes_predictor` picks the one a chain has.
"""
from __future__ import annotations

import itertools
import math
from abc import ABC, abstractmethod
from dataclasses import replace

from nanoptera.errors import ParameterError, PredictionError

from .. import nanopteron
from ..spectral import Spectral
from .light import LightSystem, light_offset, light_outer_cores
from .residue import (MAX_ORDER, Core, Corrections, OuterSystem, StokesTail, Truncation, core_residues, eta0_core,
                      optimal_truncation, outer_cores, round_off_floor, solver_grid)
from .response import light_tail

# no prediction where the chosen order still changes the tail by more than 3% of it: the orders
# converge algebraically, so what is left is a few times the last change, and 3% keeps the
# prediction within the 10% it is held to; each order is a new Newton solve, so where the tail is at
# the round-off of the core it is computed on, the orders' changes show it
UNCONVERGED = 0.03
# the light response's orders stop once one changes the tail by less than 1e-3 of it (each order costs a
# Newton solve; past that the response's own approximation, not the truncation, sets the error)
LIGHT_ENOUGH = 1e-3
# a prediction stands only above 10x its round-off floor (residue.round_off_floor: the larger change of
# two draws, a spread, not a bound), as a solved tail above 10x its floor (one_sided.TAIL_OVER_MISFIT)
ROUND_OFF_MARGIN = 10.0

Pairs = tuple[tuple[float, float], ...]  # (resonance q, wavenumber the core's transform is taken at)


class StokesPredictor:
    """The tails of ``problem``'s wave on the exact eta = 0 core (:func:`~.residue.eta0_core`), at the
    loaded speed or the wave's own: the base of the predictors, whose ``outer`` and ``light`` (the
    chain's outer expansion, its light equations) are None. ``formula_wavenumber`` is needed where the
    matched wavenumber is switched off."""

    outer: OuterSystem | None = None
    light: LightSystem | None = None

    def __init__(self, problem: nanopteron.Problem, formula_wavenumber: float | None = None, precision: str = "double"):
        self.problem, self.formula_wavenumber, self.precision = problem, formula_wavenumber, precision
        self.resonances = nanopteron.tail_wavenumbers(problem.system, nanopteron.WAVENUMBER_REACH)
        self._loaded: float | None = None
        self._cores: dict[float, Core] = {}

    @property
    def loaded_speed(self) -> float:
        """``Problem.loaded_speed``, once."""
        if self._loaded is None:
            self._loaded = self.problem.loaded_speed()
        return self._loaded

    def core(self, speed: float) -> Core:
        """The eta = 0 core at ``speed`` (:func:`~.residue.eta0_core`), once."""
        if speed not in self._cores:
            self._cores[speed] = eta0_core(self.problem, speed, self.precision)
        return self._cores[speed]

    def pairs(self, corrections: Corrections) -> Pairs:
        """Each resonance with the wavenumber its transform is taken at: itself, or the formula's
        without the matched wavenumber (ParameterError where there is no formula's wavenumber)."""
        if not corrections.matched_wavenumber and self.formula_wavenumber is None:
            raise ParameterError("the formula's wavenumber is needed where the matched wavenumber is switched off")
        return tuple((q, q if corrections.matched_wavenumber else float(self.formula_wavenumber))
                     for q in self.resonances)

    def tails(self, corrections: Corrections = Corrections(), floor: bool = True) -> list[StokesTail]:
        """The tail at every resonance: the residue of the response driven by the eta = 0 core's
        nonlinear remainder, the core at the speed ``corrections`` says (``floor``: for the outer
        expansion's, :class:`_SeriesPredictor`)."""
        pairs = self.pairs(corrections)
        speed = self.loaded_speed if corrections.loaded_speed else self.problem.speed
        values = core_residues(self.problem, self.core(speed), list(pairs))
        return [StokesTail(abs(P), P, q, qt, speed, None, None) for (q, qt), P in zip(pairs, values)]


class _SeriesPredictor(StokesPredictor, ABC):
    """A predictor with an outer expansion: with ``corrections.outer`` the tails at its chosen order
    (:meth:`truncated`), refused where that order still changes them by ``UNCONVERGED`` of
    themselves; without it, the eta = 0 core's."""

    def tails(self, corrections: Corrections = Corrections(), floor: bool = True) -> list[StokesTail]:
        """The tail at every resonance, from the outer expansion's chosen order with
        ``corrections.outer`` (PredictionError where its orders do not converge or, with ``floor``,
        where the largest tail is within ``ROUND_OFF_MARGIN`` of its round-off floor; without
        ``floor`` none is computed: a few more responses at the chosen order), else
        :meth:`StokesPredictor.tails`."""
        if not corrections.outer:
            return super().tails(corrections)
        pairs = self.pairs(corrections)
        cut = self.truncated(pairs, corrections)
        worst = max(e / abs(v) if v else math.inf for e, v in zip(cut.errors, cut.values))  # a tail of 0: unresolved
        if not worst < UNCONVERGED:
            raise PredictionError(f"the outer expansion does not converge: its last orders change the tail by "
                                  f"{worst:.0%} (the tail is not exponentially small here, or is at the round-off "
                                  f"its orders are computed to)")
        floors = self.round_off(pairs, corrections, cut.order) if floor else [None] * len(pairs)
        largest = max(range(len(pairs)), key=lambda i: abs(cut.values[i]))
        if floor and not abs(cut.values[largest]) > ROUND_OFF_MARGIN * floors[largest]:
            raise PredictionError(f"the predicted tail {abs(cut.values[largest]):.2e} is within {ROUND_OFF_MARGIN:g}x "
                                  f"of its round-off floor {floors[largest]:.1e} (what the core's round-off at "
                                  f"Newton's tolerance moves it by): below what its orders are computed to")
        return [StokesTail(abs(P), P, q, qt, self.problem.speed, cut.order, err, cut.still_falling, below)
                for (q, qt), P, err, below in zip(pairs, cut.values, cut.errors, floors)]

    @abstractmethod
    def truncated(self, pairs: Pairs, corrections: Corrections) -> Truncation:
        """The outer expansion's residues at its chosen order, with their error estimates."""

    @abstractmethod
    def round_off(self, pairs: Pairs, corrections: Corrections, order: int) -> list[float]:
        """The round-off floor of each residue at ``order`` (:func:`~.residue.round_off_floor`), once
        per truncation."""


class OuterSeriesPredictor(_SeriesPredictor):
    """The tails on the outer expansion's core of a chain whose light equations are linear (the
    woodpile, 1:gov2): the light response eliminated as a series in eta^2 (``outer``,
    derive.travelling_wave.OuterSeries), a system with no resonance at every order ``M``, solved by
    Newton from the eta = 0 core at the loaded speed (:func:`~.residue.outer_cores`)."""

    def __init__(self, problem: nanopteron.Problem, outer: OuterSystem, formula_wavenumber: float | None = None,
                 precision: str = "double"):
        super().__init__(problem, formula_wavenumber, precision)
        self.outer = outer
        self._truncations: dict[Pairs, Truncation] = {}
        self._outer: dict[int, Core] = {}
        self._floors: dict[Pairs, list[float]] = {}

    def truncated(self, pairs: Pairs, corrections: Corrections = Corrections()) -> Truncation:
        """The residues at the chosen order, once per transform wavenumbers (the light response's
        corrections do not apply); the orders' cores are kept for :meth:`round_off`."""
        if pairs not in self._truncations:
            start = self.core(self.loaded_speed)
            self._truncations[pairs] = optimal_truncation(
                (m, core_residues(self.problem, self._outer.setdefault(m, core), list(pairs)))
                for m, core in outer_cores(self.problem, self.outer, start, self.precision))
        return self._truncations[pairs]

    def round_off(self, pairs: Pairs, corrections: Corrections, order: int) -> list[float]:
        """The residues' change when the outer core at ``order`` moves by Newton's tolerance."""
        if pairs not in self._floors:
            core, tol = self._outer[order], solver_grid(self.problem, self.precision)[2]
            self._floors[pairs] = round_off_floor(
                lambda s: core_residues(self.problem, replace(core, strains=s), list(pairs)), core.strains, tol)
        return self._floors[pairs]


class LightResponsePredictor(_SeriesPredictor):
    """The tails of a chain whose light particle sits between two contacts (the diatomic chain,
    e:diatomic1), where the residue linearised about the rest state misses the light particles'
    compression-dependent frequency (e:chisquare): the light equations kept (``light``), the outer
    expansion's heavy strain and light offset at each order (:func:`~.light.light_outer_cores`), and
    the tail the light particles' linear response to it (:func:`~.response.light_tail`), in double
    precision. Each order is solved once however many responses read it."""

    def __init__(self, problem: nanopteron.Problem, light: LightSystem, formula_wavenumber: float | None = None,
                 precision: str = "double"):
        super().__init__(problem, formula_wavenumber, precision)
        self.light = light
        self._truncations: dict[tuple, Truncation] = {}
        self._floors: dict[tuple, list[float]] = {}
        self._read: dict[tuple, list] = {}
        self._light_cores: list = []
        self._source = None

    def light_orders(self, corrections: Corrections = Corrections(), up_to: int = MAX_ORDER) -> list[tuple[int, float]]:
        """The light response at the resonance, signed, at every order the outer expansion has
        (``(order, tail)``, up to ``up_to`` or where Newton's method fails), not only those
        :meth:`truncated` reads to choose its own."""
        key = (tuple((q, q) for q in self.resonances), self._options(corrections))
        return [(m, float(values[0].real)) for m, values in self._orders(key, up_to)]

    @staticmethod
    def _options(corrections: Corrections) -> tuple[bool, bool, bool, bool]:
        """:func:`~.response.light_tail`'s switches (``recoil_amplitude`` only with ``recoil``)."""
        return (corrections.recoil, corrections.exact_solutions, corrections.recoil and corrections.recoil_amplitude,
                corrections.light_residual)

    def truncated(self, pairs: Pairs, corrections: Corrections = Corrections()) -> Truncation:
        """The light response at its chosen order, once per transform wavenumbers and switches (one
        resonance: the optical branch's); the orders read on the way are kept (:meth:`light_orders`)."""
        key = (pairs, self._options(corrections))
        if key not in self._truncations:
            self._truncations[key] = optimal_truncation(self._orders(key), LIGHT_ENOUGH)
        return self._truncations[key]

    def round_off(self, pairs: Pairs, corrections: Corrections, order: int) -> list[float]:
        """The light responses' change when the heavy strain at ``order`` moves by Newton's tolerance,
        its light offset recomputed from it (:func:`~.light.light_offset`, as the orders are)."""
        key = (pairs, self._options(corrections))
        if key not in self._floors:
            _, r, _, grid = next(core for core in self._light_cores if core[0] == order)
            op, c, tol = Spectral(grid), self.problem.speed, solver_grid(self.problem, "double")[2]
            response = lambda y: self._values(key, (order, y[0], light_offset(self.light, op, y[0], c, order), grid))[1]
            self._floors[key] = round_off_floor(response, r[None, :], tol)
        return self._floors[key]

    def _orders(self, key: tuple, up_to: int = MAX_ORDER):
        """Each order's light response at ``key = (pairs, options)`` (:meth:`_values`), up to ``up_to``,
        each read once however many readers ask: a generator over those read so far, then new ones."""
        read = self._read.setdefault(key, [])
        yield from itertools.takewhile(lambda values: values[0] <= up_to, list(read))
        for core in itertools.takewhile(lambda core: core[0] <= up_to, self._outer_cores()):
            if not read or core[0] > read[-1][0]:
                read.append(self._values(key, core))
                yield read[-1]

    def _values(self, key: tuple, core: tuple) -> tuple[int, list[complex]]:
        """One order's light response at each transform wavenumber of ``key = (pairs, options)``."""
        (pairs, options), (m, r, w, g) = key, core
        return m, [complex(light_tail(self.light, g, r, w, self.problem.speed, qt, *options)) for _, qt in pairs]

    def _outer_cores(self):
        """:func:`~.light.light_outer_cores` from the eta = 0 core at the loaded speed, each order
        solved once (a generator over the orders kept so far, then new ones)."""
        if self._source is None:
            grid, start, tol = solver_grid(self.problem, "double")
            first = nanopteron.effective_core(self.problem, self.loaded_speed, grid, start, tol).y[0].astype(float)
            self._source = light_outer_cores(self.problem, self.light, first)
        yield from self._light_cores
        for core in self._source:
            self._light_cores.append(core)
            yield core


def stokes_predictor(problem: nanopteron.Problem, formula_wavenumber: float | None = None, precision: str = "double",
                     outer: OuterSystem | None = None, light: LightSystem | None = None) -> StokesPredictor:
    """The predictor of ``problem``'s wave for a chain with the outer expansion ``outer`` (its light
    equations linear) or the light equations ``light`` (kept), or neither (the eta = 0 core only)."""
    if light is not None:
        return LightResponsePredictor(problem, light, formula_wavenumber, precision)
    if outer is not None:
        return OuterSeriesPredictor(problem, outer, formula_wavenumber, precision)
    return StokesPredictor(problem, formula_wavenumber, precision)
