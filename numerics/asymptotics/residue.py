"""The Stokes jump as the resonant residue of the response an exact core drives.

The travelling wave solves ``L(kappa) r^ = -B(kappa) N^`` (:mod:`numerics.nanopteron`'s symbols):
``L = A + B D`` is the rest state's linear symbol and ``N`` the forces' nonlinear remainder
``F(delta - s r) - F(delta) + s F'(delta) r``. Its outer expansion in eta (2:govser1-2:govser2, whose
terms grow factorially, 2:ansatz) is the response away from the resonance ``det L(q) = 0``; the
Stokes jump it switches on across the core (3:Seq) is the residue of the response at the resonance,

    tail = 2 i T(q) rho (l^H (-B N^(q))) / (l^H L'(q) rho)

(``rho``, ``l``: the right and left null vectors of ``L(q)``, ``T`` the tail signal's symbol), with
``N`` evaluated on the core. For one light oscillator driven by a core with a simple pole ``a / (xi -
xi_0)`` (the formula's model, :mod:`numerics.driven`) the residue is ``q`` times the core's transform
``2 pi a e^{-q Im xi_0}``: e:woodpile_sn. ``l^H B N^(q) = -l^H A r^(q)`` holds only for a core that
solves the eta = 0 equations exactly, so the residue is taken on the exact core (the KdV core's
would be a residue of its own truncation error), or on the outer expansion's core at successive
orders (:func:`outer_cores`), truncated where the orders stop converging (:func:`optimal_truncation`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from nanoptera.errors import PredictionError

from .. import nanopteron

DERIVATIVE_STEP = 1e-6  # relative step of the central difference for L'(q): its error is O(step^2), ~1e-12 relative
# outer orders tried: past the optimal truncation N_opt = |chi| / (2 eta) (e:optimal_result) of the
# tails the solver resolves (|chi| / eta up to ~40)
MAX_ORDER = 24
PAST_OPTIMAL = 2  # orders whose differences grow in a row: the series is past its smallest term
ROUND_OFF_DRAWS = 2  # white-noise perturbations of a core (round_off_floor): the floor is the larger change


@dataclass(frozen=True)
class Corrections:
    """The finite-eta corrections of the prediction, each switchable.

    ``outer``: the core from the outer expansion in eta^2, truncated where its orders stop converging
    (where the chain has one), else the eta = 0 core; ``loaded_speed``: the eta = 0 core at the speed
    of the eta = 0 wave as wide as the finite-eta one (``Problem.loaded_speed``), else at the wave's
    own speed; ``matched_wavenumber``: the transform at the resonance ``det L(q) = 0``, else at the
    formula's wavenumber (the residue's other factors stay at the resonance); ``recoil``: where the
    light particles are kept (a LightSystem), the heavy particles' recoil in their local wavenumber
    (:func:`~.recoil.recoil_terms`), else the light stiffness alone; ``exact_solutions``: there, the
    light response's homogeneous solutions integrated (:func:`~.response.homogeneous_solution`), else
    their Liouville-Green approximations; ``recoil_amplitude``: with the recoil, its part in the
    response's amplitude as well as its phase (:func:`~.response.light_tail`), else its phase alone;
    ``light_residual``: the response driven by the light equation's residual on the outer core, else
    by the heavy particles' motion alone (:func:`~.response.light_tail`)."""

    outer: bool = True
    loaded_speed: bool = True
    matched_wavenumber: bool = True
    recoil: bool = True
    exact_solutions: bool = True
    recoil_amplitude: bool = True
    light_residual: bool = True


@dataclass(frozen=True)
class OuterSystem:
    """The outer expansion (derive.travelling_wave.OuterSeries) with the wave's parameters bound:
    the kept strains' system at base symbol ``base``, ``coupling`` and ``ratio`` (kappa -> array), and
    the kept strains' indices among the finite-eta strains."""

    base: nanopteron.AdvanceDelay
    coupling: nanopteron.Symbol
    ratio: nanopteron.Symbol
    kept: tuple[int, ...]

    def truncated(self, order: int) -> nanopteron.AdvanceDelay:
        """The kept strains' system with the light response summed to ``ratio^order``: the outer
        expansion to eta^(2 order)."""
        def linear(kappa: np.ndarray) -> np.ndarray:
            x = np.asarray(self.ratio(kappa))
            return np.asarray(self.base.linear(kappa)) + np.asarray(self.coupling(kappa)) * sum(x**m for m in range(order + 1))
        return replace(self.base, linear=linear)


@dataclass(frozen=True)
class StokesTail:
    """The predicted one-sided tail at one resonant wavenumber: the tail signal's ``amplitude`` and
    complex ``phasor``, the wavenumber ``q`` and the one the core's transform was taken at
    (``transform_q``), the core's speed, the outer order it was truncated at (None: the eta = 0 core)
    and the truncation's error estimate (the last two orders' difference; None without the outer
    expansion), :attr:`Truncation.still_falling` of that truncation and the tail's round-off floor
    (:func:`round_off_floor`; None without the outer expansion)."""

    amplitude: float
    phasor: complex
    q: float
    transform_q: float
    core_speed: float
    order: int | None
    truncation_error: float | None
    still_falling: float | None = None
    floor: float | None = None


@dataclass(frozen=True)
class Core:
    """A core on the solver's grid: centred ``x``, the finite-eta forces' strains ``strains`` (only
    the strains some force reads are filled), grid step ``h``."""

    x: np.ndarray
    strains: np.ndarray
    h: float


def solver_grid(problem: nanopteron.Problem, precision: str) -> tuple[nanopteron.Grid, float, float]:
    """The grid the solver would use for ``problem``'s first domain, its far-field start and the
    Newton tolerance of ``precision``."""
    dtype = np.longdouble if precision == "longdouble" else np.float64
    _, start, h, length = nanopteron.layout(problem, precision)
    return nanopteron.grid_for(h, length, dtype), start, nanopteron.NEWTON_TOL * float(np.finfo(dtype).eps)


def eta0_core(problem: nanopteron.Problem, speed: float, precision: str = "double") -> Core:
    """The exact eta = 0 solitary wave at ``speed`` on the solver's grid, lifted to the finite-eta
    strains by the generated map (``Problem.lift``)."""
    grid, start, tol = solver_grid(problem, precision)
    eta0 = nanopteron.effective_core(problem, speed, grid, start, tol).y
    strains = nanopteron.lift_core(problem, nanopteron.Collocation(problem.system, grid), eta0)
    return Core(nanopteron.centred(grid), strains, float(grid.h))


def outer_cores(problem: nanopteron.Problem, outer: OuterSystem, first: Core, precision: str = "double"):
    """The outer expansion's core at orders 1, 2, ... ``MAX_ORDER`` at the wave's speed (a generator
    of ``(order, Core)``; order 0, the eta = 0 wave at the wave's own speed, need not exist), each by
    Newton from the previous order's, the first from ``first`` (the eta = 0 core at the loaded speed,
    on the same grid). It ends early where Newton's method fails at an order or falls onto the rest
    state."""
    grid, start, tol = solver_grid(problem, precision)
    weight = nanopteron.far_window(grid, start)
    y = first.strains[list(outer.kept)]
    full = np.zeros((problem.system.size, grid.N), dtype=y.dtype)
    size, lu = float(np.max(np.abs(y))), None
    for order in range(1, MAX_ORDER + 1):
        col = nanopteron.Collocation(outer.truncated(order), grid)
        try:
            y, _, _ = nanopteron.newton(col, y, weight, tol, lu)
            nanopteron.off_rest(y, size)
        except nanopteron.SolverError:
            return
        lu = col.lu
        full[list(outer.kept)] = y
        yield order, Core(nanopteron.centred(grid), full.copy(), float(grid.h))


def round_off_floor(values: Callable[[np.ndarray], list[complex]], y: np.ndarray, tol: float) -> list[float]:
    """How far each of ``values(y)`` moves when the core ``y`` (rows: strains) is perturbed by white
    noise of ``tol`` times each row's largest value: the round-off floor of what is computed from a
    core whose relative error is taken as ``tol``, the relative residual Newton's method stops at (an
    estimate, not a bound: the error of a solve is its residual through the inverse Jacobian). The
    larger change of ``ROUND_OFF_DRAWS`` draws, each from a fixed seed (the same floor at every call)."""
    base = np.asarray(values(y))
    scale = tol * np.max(np.abs(y), axis=-1, keepdims=True)
    floor = np.zeros(base.shape)
    for seed in range(ROUND_OFF_DRAWS):
        noise = np.random.default_rng(seed).uniform(-1.0, 1.0, np.shape(y))
        floor = np.maximum(floor, np.abs(np.asarray(values(y + scale * noise)) - base))
    return [float(f) for f in floor]


def nonlinear_remainder(system: nanopteron.AdvanceDelay, strains: np.ndarray) -> np.ndarray:
    """``N_f = F(delta - s r_j) - F(delta) + s F'(delta) r_j`` for every force ``(j, s)``: what the
    forces hold beyond the rest state's linear symbol."""
    d0 = float(system.dforce(np.zeros(1))[0])
    return np.stack([system.force(s * strains[j]) - d0 * s * strains[j] for j, s in system.forces]).astype(float)


def null_vectors(system: nanopteron.AdvanceDelay, q: float) -> tuple[np.ndarray, np.ndarray]:
    """Right and left null vectors of ``L(q)`` (its smallest singular value's vectors)."""
    U, _, Vh = np.linalg.svd(system.linearised(np.array([q]))[..., 0])
    return Vh[-1].conj(), U[:, -1]


def resonant_residue(system: nanopteron.AdvanceDelay, tail: nanopteron.Symbol, forcing: np.ndarray, q: float) -> complex:
    """The tail signal's phasor ``2 i T(q) rho l^H (-B(q) N^) / (l^H L'(q) rho)`` of a forcing
    ``N^`` (the nonlinear remainder's transform) at the resonance ``q`` (module docstring)."""
    rho, left = null_vectors(system, q)
    dq = DERIVATIVE_STEP * q
    dL = (system.linearised(np.array([q + dq]))[..., 0] - system.linearised(np.array([q - dq]))[..., 0]) / (2 * dq)
    B = system.nonlinear(np.array([q]))[..., 0]
    T = np.asarray(np.broadcast_to(tail(np.array([q])), (system.size, 1)))[:, 0]
    return complex(2j * (T @ rho) * (left.conj() @ (-B @ forcing)) / (left.conj() @ dL @ rho))


def core_residues(problem: nanopteron.Problem, core: Core, wavenumbers: list[tuple[float, float]]) -> list[complex]:
    """The residue at each resonance ``q`` of the response ``core`` drives, its transform taken at
    ``q_t`` (``wavenumbers``: pairs ``(q, q_t)``)."""
    N = nonlinear_remainder(problem.system, core.strains)
    x = core.x.astype(float)
    return [resonant_residue(problem.system, problem.tail, core.h * (N @ np.exp(-1j * qt * x)), q)
            for q, qt in wavenumbers]


@dataclass(frozen=True)
class Truncation:
    """An outer expansion truncated at ``order``: its residues there (``values``) and their error
    estimates (``errors``, the last two orders' difference per wavenumber). ``still_falling``: where
    the orders ended (the next could not be solved, or none was tried) while their changes still
    fell, the last change over the one before; then the error estimate is a lower bound on the
    series' remainder (a few times it where the ratio is near 1). None where the orders turned or
    converged."""

    order: int
    values: list[complex]
    errors: list[float]
    still_falling: float | None = None


def optimal_truncation(orders, enough: float = 0.0) -> Truncation:
    """From ``(order, residues)`` at successive orders: the order where successive orders' residues
    differ least (summed over the wavenumbers), its residues and that difference per wavenumber
    (the error estimate: past the series' smallest term the differences grow, Boyd 1999). It stops
    ``PAST_OPTIMAL`` orders after the differences start to grow, or at the first order whose change
    is below ``enough`` of its residues (summed); where the orders end before either, at the last
    order, and says how fast the changes still fell (:attr:`Truncation.still_falling`).
    PredictionError where fewer than two orders exist."""
    best, previous, last_change, growing, falling = None, None, math.inf, 0, None
    for order, values in orders:
        if previous is not None:
            diff = [abs(a - b) for a, b in zip(values, previous)]
            change = sum(diff)
            if best is None or change < best[3]:
                best = (order, values, diff, change)
            growing = growing + 1 if change > last_change else 0
            falling = change / last_change if growing == 0 and math.isfinite(last_change) and last_change else None
            last_change = change
            if growing >= PAST_OPTIMAL or change < enough * sum(abs(v) for v in values):
                falling = None
                break
        previous = values
    if best is None:
        raise PredictionError("the outer expansion's core exists at fewer than two orders (Newton's method fails "
                              "past the first): the tail is not exponentially small here")
    return Truncation(best[0], best[1], best[2], falling if best[3] == last_change else None)
