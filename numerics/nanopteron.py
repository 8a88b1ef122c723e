"""Travelling waves computed directly, without time stepping: the nanopteron solver.

A chain's travelling wave solves the advance-delay system ``A(kappa) r^ + B(kappa) G^ = 0`` of its
strains (:mod:`.advance_delay`), by Fourier collocation and bordered Newton on the
mirror-symmetric waves (:mod:`.collocation`). This module lays out the domains (the far field
starts where the core has decayed past the working precision; a dozen of the slowest tail's
wavelengths on each side), reaches a first symmetric wave from the eta = 0 core (the effective
heavy chain's solitary wave, lifted to the strains at finite eta), by continuation in eta and in the
speed where Newton's method does not converge from it directly, solves three domains a third of the
fastest tail's wavelength apart in length, and reads the one-sided tail off the three symmetric
members they hold (:mod:`.one_sided`).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Callable

import numpy as np

from nanoptera.errors import NoWaveError, SolverError

from .advance_delay import AdvanceDelay, Symbol, core_decay, same_decay, tail_wavenumbers
from .collocation import Collocation, centred, far_window, grid_for, newton
from .one_sided import Solution, Tail, one_sided_tails, residual_error, tail_phasors
from .spectral import Grid, Spectral, band_level

__all__ = [
    "AdvanceDelay", "Collocation", "Grid", "NEWTON_TOL", "Nanopteron", "Problem", "SPECTRAL_MARGIN", "SolverError",
    "Symbol", "TAIL_WAVELENGTHS", "Tail", "WAVENUMBER_REACH", "centred", "core_decay", "effective_core",
    "far_window", "grid_for", "layout", "lift_core", "newton", "off_rest", "profile_table", "quietest", "solve",
    "tail_wavenumbers",
]

FAR_MARGIN = 1.15  # the far field starts where the core has decayed 15% past the working precision
TAIL_WAVELENGTHS = 12  # wavelengths of the slowest tail in the far field on each side
SPECTRAL_MARGIN = 3.0  # grid wavenumbers reach 3x the largest tail wavenumber (its square's harmonic at 2q)
NEWTON_TOL = 4.0  # converged at a residual of 4 ulp of the largest force term (else: until it stops falling)
WAVENUMBER_REACH = 40.0  # tails are sought up to q = 40 (eta >= ~0.02 at the chains' speeds)
MAX_STEP = 0.5  # grid step at most half a site (the solver's finer where its eta = 0 core needs it)
# the eta = 0 core is resolved where its spectrum over the grid's last quarter of wavenumbers (CORE_BAND
# on) is under 1e3 ulp of double (what its spectrum shows) of its largest coefficient
CORE_RESOLVED = 1e3 * float(np.finfo(np.float64).eps)
CORE_BAND = 0.75
CORE_TRIES = 4  # grid steps tried down from the tails' before the last is taken
MAX_POINTS = 12000  # unknowns (strains x points): the dense Newton matrix, half that squared, is ~300 MB
# the domains' lengths, in the fastest tail's wavelengths past the first: three a third apart, then
# three more between them, tried where one of the first is too close to the singular member
DOMAIN_PHASES = (0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0 / 6.0, 1.0 / 2.0, 5.0 / 6.0)
MEMBERS = 3
# (start, steps): first directly from the eta = 0 core, then by continuation from 0.6 eta in 4 steps,
# from 0.4 eta in 10
CONTINUATION = ((1.0, 0), (0.6, 4), (0.4, 10))
CORE_STEPS = (0, 4, 12)  # the eta = 0 core: directly, or from nearer the sound speed in 4 or 12 steps
REST_FRACTION = 0.05  # a wave whose largest strain is 5% of its guess's has fallen onto the rest state
SOUND_DECAY = 1e-3  # the speed whose core decays this slowly stands for the sound speed


@dataclass(frozen=True)
class Problem:
    """What the solver is handed: the system at the speed as a function of eta (``family``) and the
    wave's ``eta``, the eta = 0 ``effective`` system, ``lift`` (``r_j^ = lift_j(kappa) r^`` from the eta = 0 strain), the ``tail`` signal's
    symbol, a first guess of the eta = 0 strain (``guess(x, speed)``, the KdV leading order), and the
    speed; ``effective(speed)`` is the eta = 0 system at a speed."""

    family: Callable[[float, float], AdvanceDelay]
    eta: float
    effective: Callable[[float], AdvanceDelay]
    lift: Symbol
    tail: Symbol
    guess: Callable[[np.ndarray, float], np.ndarray]
    speed: float

    @property
    def system(self) -> AdvanceDelay:
        return self.family(self.eta, self.speed)

    def loaded_speed(self) -> float:
        """The speed of the eta = 0 wave as wide as this one: its decay rate equals the finite-eta
        rest state's (:func:`core_decay`), so the light masses' loading of the core is in it."""
        return same_decay(self.effective, core_decay(self.system), self.speed)

    def at(self, eta: float) -> "Problem":
        """The wave at another eta with the same decay rate (so the same width: a path in eta and
        speed along which the solution changes smoothly)."""
        speed = same_decay(lambda s: self.family(eta, s), core_decay(self.system), self.speed)
        return replace(self, eta=eta, speed=speed)


@dataclass(frozen=True)
class Nanopteron:
    """The solver's answer at one speed: the tails (one per wavenumber), the core's decay rate, the
    three symmetric members, the eta = 0 core, Newton iterations, largest residual, wall time."""

    speed: float
    tails: tuple[Tail, ...]
    decay: float
    members: tuple[Solution, ...]
    core: Solution
    iterations: int
    residual: float
    wall_s: float
    precision: str


def _resample(sol: Solution, grid: Grid) -> np.ndarray:
    """``sol``'s strains on another grid: trigonometric interpolation at each point's nearest image
    of the origin, zero past the old domain's half (where the core has decayed)."""
    old, x = sol.grid, centred(grid)
    return np.where(np.abs(x) <= old.L / 2, Spectral(old).at(sol.y, x), 0.0)


def layout(problem: Problem, precision: str) -> tuple[list[float], float, float, float]:
    """Tail wavenumbers, the far field's start, grid step and base domain length for ``precision``:
    the far field starts where the core ``exp(-lambda |x|)`` has decayed past the working precision;
    ``TAIL_WAVELENGTHS`` of the slowest tail on each side; grid wavenumbers up to
    ``SPECTRAL_MARGIN`` times the fastest tail's."""
    eps = float(np.finfo(np.longdouble if precision == "longdouble" else np.float64).eps)
    decay = core_decay(problem.system)
    q = tail_wavenumbers(problem.system, WAVENUMBER_REACH)
    if not q:
        raise NoWaveError(f"no tail: omega = c q meets no branch of the linear chain below q = {WAVENUMBER_REACH:g}")
    start = FAR_MARGIN * math.log(1 / eps) / decay
    h = min(math.pi / (SPECTRAL_MARGIN * max(q)), MAX_STEP)
    length = 2 * start + 2 * TAIL_WAVELENGTHS * 2 * math.pi / min(q)
    if len(q) > 1 and min(np.diff(q)) < 4 * 2 * math.pi / length:
        raise SolverError(f"two tail wavenumbers {min(np.diff(q)):.2g} apart, closer than the domain resolves: "
                          "omega = c q nearly touches a band edge there")
    if problem.system.size * length / h > MAX_POINTS:
        raise SolverError(f"the wave needs {problem.system.size * length / h:.0f} unknowns, more than {MAX_POINTS}: "
                          f"its core decays too slowly (rate {decay:.2g}) or its tail is too short (q = {max(q):.3g})")
    return q, start, h, length


def core_step(problem: Problem, h: float, length: float, start: float, precision: str) -> float:
    """The grid step, ``h`` or smaller, on which the eta = 0 core at the loaded speed is resolved
    (``CORE_RESOLVED``). A collocation's error is the part of the wave its grid drops, which the
    spectrum over the grid's last quarter bounds where it falls geometrically (as an analytic core's
    does, at the rate of its nearest complex singularity's distance from the axis). The tails'
    wavenumbers set ``h``; a strongly nonlinear core, narrow and its singularities near the axis, is
    aliased on that grid. Each step down moves the last wavenumber as far as the spectrum's decay
    rate says the level needs. Returns ``h`` where there is no core at that speed (the solver then
    reaches the wave by continuation in eta, or says why not)."""
    dtype = np.longdouble if precision == "longdouble" else np.float64
    tol = NEWTON_TOL * float(np.finfo(dtype).eps)
    for _ in range(CORE_TRIES):
        grid = grid_for(h, length, dtype)
        try:
            core = loaded_core(problem, grid, min(start, 0.3 * grid.L), tol).y[0]
        except SolverError:
            return h
        level, rate = band_level(np.asarray(core, float), grid.h, CORE_BAND)
        if level <= CORE_RESOLVED:
            return h
        nyquist = math.pi / h
        reach = math.log(level / CORE_RESOLVED) / rate / CORE_BAND if rate > 0 else nyquist
        h = math.pi / (nyquist + min(max(reach, 0.25 * nyquist), 3 * nyquist))
    return h


def solve(problem: Problem, precision: str = "double") -> Nanopteron:
    """The one-sided nanopteron at ``problem.speed``: the eta = 0 core, three symmetric members on
    domains a third of the fastest tail's wavelength apart (the first reached by continuation in eta
    where Newton's method does not converge from the core directly), the one-sided tails from them;
    on the tails' grid (:func:`layout`), refined where the eta = 0 core needs it (:func:`core_step`)."""
    t0 = time.perf_counter()
    dtype = np.longdouble if precision == "longdouble" else np.float64
    tol = NEWTON_TOL * float(np.finfo(dtype).eps)
    q, start, h, base = layout(problem, precision)
    first = grid_for(core_step(problem, h, base, start, precision), base, dtype)
    y, core, it = continued(problem, first, start, tol)
    members, last, previous = [], None, None
    for phase in DOMAIN_PHASES:
        grid = Grid(first.N, (first.L + 2 * np.pi * phase / max(q)) / first.N, dtype)
        col = Collocation(problem.system, grid)
        try:  # from the previous member, stretched, with its matrix; else from the core again
            try:
                y_new, steps, res = newton(col, y, far_window(grid, start), tol, previous)
                off_rest(y_new, float(np.max(np.abs(y))))
            except SolverError:
                y_new, _, steps = continued(problem, grid, start, tol)
                res = newton(col, y_new, far_window(grid, start), tol)[2]
        except SolverError as exc:  # a domain near the singular member (its tail unbounded): the next one
            last = exc
            continue
        y, previous = y_new, col.lu
        Z, misfit = tail_phasors(col, y, q, start)
        members.append(Solution(grid, y, steps + it, res, Z, misfit, residual_error(col, y, far_window(grid, start), q, start)))
        it = 0
        if len(members) == MEMBERS:
            break
    if len(members) < MEMBERS:
        raise SolverError(f"{last} (on {len(DOMAIN_PHASES) - len(members)} of {len(DOMAIN_PHASES)} domains)")
    tails = one_sided_tails(problem.system, problem.tail, members, q)
    return Nanopteron(problem.speed, tails, core_decay(problem.system), tuple(members), core,
                      sum(m.iterations for m in members), max(m.residual for m in members),
                      time.perf_counter() - t0, precision)


def continued(problem: Problem, grid: Grid, start: float, tol: float) -> tuple[np.ndarray, Solution, int]:
    """The symmetric wave on ``grid`` at the problem's eta, by Newton from the lifted eta = 0 core
    (:func:`effective_core` at the loaded speed); where that fails, by continuation from a smaller eta
    (``CONTINUATION``). Along the path the domain shrinks with the tail's wavelength (``N`` fixed), so
    that each domain holds the same member of the family (the same phase of the tail at its ends)
    and the previous solution, stretched, is the next guess. Returns the strains, the eta = 0 core
    the path started from, and the Newton steps taken."""
    q_end = max(tail_wavenumbers(problem.system, WAVENUMBER_REACH))
    last: SolverError | None = None
    for fraction, steps in CONTINUATION:
        try:
            path = problem.eta * (fraction + (1 - fraction) * np.arange(steps + 1) / max(steps, 1))
            grids, systems = [], []
            for eta in path:
                systems.append(problem.at(float(eta)).system if eta != problem.eta else problem.system)
                q = tail_wavenumbers(systems[-1], WAVENUMBER_REACH)
                if not q:
                    raise SolverError(f"no tail at eta = {eta:g} on the continuation path")
                grids.append(Grid(grid.N, grid.h * q_end / max(q), grid.dtype))
            first = problem.at(float(path[0])) if path[0] != problem.eta else problem
            core = loaded_core(first, grids[0], min(start, 0.3 * grids[0].L), tol)
            y, total = lift_core(problem, Collocation(systems[0], grids[0]), core.y), core.iterations
            size = float(np.max(np.abs(y)))
            for system, g in zip(systems, grids):
                y, it, _ = newton(Collocation(system, g), y, far_window(g, min(start, 0.3 * g.L)), tol)
                total += it
                off_rest(y, size)
            return y, core, total
        except SolverError as exc:
            last = exc
    raise SolverError(f"{last} (also by continuation in eta from {problem.eta * CONTINUATION[-1][0]:g})")


def off_rest(y: np.ndarray, size: float) -> None:
    """SolverError where Newton's method has fallen onto the rest state (a solution too, with no core):
    the strains' largest is below ``REST_FRACTION`` of the guess's ``size``."""
    if not float(np.max(np.abs(y))) > REST_FRACTION * size:
        raise SolverError("Newton's method fell onto the rest state, not the travelling wave")


def effective_core(problem: Problem, speed: float, grid: Grid, start: float, tol: float) -> Solution:
    """The eta = 0 solitary wave (the effective heavy chain) at ``speed`` on ``grid``: Newton from the
    problem's ``guess`` (the KdV leading order) at ``speed``, else by continuation in the speed from
    nearer the sound speed, where the KdV wave is closer to the exact one (``CORE_STEPS``)."""
    weight = far_window(grid, start)
    x = centred(grid)
    sound = same_decay(problem.effective, SOUND_DECAY, speed)
    last: SolverError | None = None
    for steps in CORE_STEPS:
        path = np.linspace(speed if not steps else (sound + speed) / 2, speed, steps + 1)
        y, total = problem.guess(x, float(path[0]))[None, :], 0
        try:
            for s in path:
                y, it, res = newton(Collocation(problem.effective(float(s)), grid), y, weight, tol)
                total += it
        except SolverError as exc:
            last = exc
            continue
        if not np.max(np.abs(y)) > 1e-3 * np.max(np.abs(problem.guess(x, speed))):
            raise SolverError("Newton's method fell onto the rest state, not the eta = 0 solitary wave")
        return Solution(grid, y, total, res, np.zeros((1, 0), complex), np.zeros(1), np.zeros((1, 0)))
    raise SolverError(f"no eta = 0 solitary wave at speed {speed:.6g}: {last}")


@lru_cache(maxsize=4)
def loaded_core(problem: Problem, grid: Grid, start: float, tol: float) -> Solution:
    """:func:`effective_core` at the problem's loaded speed, kept for the calls of one solve that ask
    for it on one grid (:func:`core_step`, then :func:`continued`); a problem is its own key (its
    functions compare by identity), so another problem computes its own."""
    return effective_core(problem, problem.loaded_speed(), grid, start, tol)


def lift_core(problem: Problem, col: Collocation, core: np.ndarray) -> np.ndarray:
    """The finite-eta strains of the eta = 0 wave on ``col``'s grid."""
    op = Spectral(col.grid)
    return op.filtered(core[0], np.asarray(np.broadcast_to(problem.lift(op.kappa), (col.system.size, op.kappa.size))))


def quietest(sol: Nanopteron) -> Solution:
    """The symmetric member whose far-field tail is smallest: the closest of the three to the
    solitary part of the wave."""
    return min(sol.members, key=lambda m: float(np.max(np.abs(m.Z))) if m.Z.size else 0.0)


def profile_table(sol: Nanopteron) -> tuple[str, np.ndarray]:
    """CSV header and columns of a solution's profile, sorted by ``x`` (centred on the core): each
    strain of the symmetric member whose tail is smallest (its far field holds that member's
    two-sided tail) and the eta = 0 core's heavy strain on the same grid."""
    member = quietest(sol)
    x = centred(member.grid)
    order = np.argsort(x)
    core = _resample(sol.core, member.grid)[0]
    cols = [x] + [row.astype(float) for row in member.y] + [core]
    names = ["x"] + [f"r{j + 1}" for j in range(member.y.shape[0])] + ["r_eta0"]
    return ",".join(names), np.stack(cols, axis=1)[order]
