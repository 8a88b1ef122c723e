"""Exponential asymptotics on the exact core: the tail the late-order terms switch on, built on the
exact eta = 0 solitary wave instead of the KdV leading order.

The travelling wave solves ``L(kappa) r^ = -B(kappa) N^`` (numerics.nanopteron's symbols): ``L = A +
B D`` is the rest state's linear symbol and ``N`` the forces' nonlinear remainder ``F(delta - s r) -
F(delta) + s F'(delta) r``. Its outer expansion in eta (the series of 2:govser1-2:govser2, whose
terms grow factorially, 2:ansatz) is the response away from the resonance ``det L(q) = 0``; the
Stokes jump it switches on across the core (3:Seq) is the residue of the response at the resonance,

    tail = 2 i T(q) rho (l^H (-B N^(q))) / (l^H L'(q) rho)

(``rho``, ``l``: the right and left null vectors of ``L(q)``, ``T`` the tail signal's symbol), with
``N`` evaluated on the core, the leading order of the outer expansion. For one light oscillator
driven by a core with a simple pole ``a / (xi - xi_0)`` (3:Seq, the formula's model in
numerics.driven) the residue is ``q`` times the core's transform ``2 pi a e^{-q Im xi_0}``: that is
e:woodpile_sn. On the lattice ``l^H B N^(q) = -l^H A r^(q)`` holds only for a core that solves the
eta = 0 equations exactly, so the residue is taken on the exact core (the KdV core, which does not,
would give a residue of its own truncation error). The finite-eta corrections: the residue at the
phase-matched ``q`` (where ``omega = c q`` meets the optical branch) and the core at the mass-loaded
speed, each switchable (:class:`Corrections`).

The tail is exponentially sensitive to the core (a 0.13% change in the core's speed moves it by 15%
at alpha 1.5, delta 10, eps 0.5, eta 0.2, k 4), so the core's finite-eta corrections count to all
orders: where the light particles' equations are linear (the woodpile, 1:gov2) the outer expansion
of the light response (derive.travelling_wave.OuterSeries) gives the core at every order ``M`` in
eta^2 as a system with no resonance. The residue is taken on it at successive orders until their
differences grow (past the series' smallest term, Boyd 1999) or Newton's method fails at the next
order (the truncated symbol grows as ratio^M at short wavelengths); the smallest difference is the
error estimate. The orders converge algebraically, so what is left is larger than that difference
(up to ~3x, measured against the solver). Where they are not (the diatomic chain, e:diatomic1: each
light particle sits between two contacts) the residue, linearised about the rest state, misses the
light particles' compression-dependent frequency (e:chisquare). There the light equations are kept
(:class:`LightSystem`): the outer expansion is the light offset solved from the light equation with
its inertia from the previous order (2:govern2) and the heavy strain solved with it by Newton's method
(:class:`LightCollocation`), and the tail is the light particles' linear response to that heavy motion
by variation of parameters (:func:`light_tail`) on the solutions of the light equation whose local
wavenumber holds the heavy particles' recoil (:func:`recoil_terms`), integrated by Numerov's method
from their Liouville-Green form in the far field, whose phase is the singulant of e:chiint on the
outer core: both singularities of e:4singularities and their interference at once; the recoil makes
the light equation an advance-delay one, so the response is projected on its adjoint's solutions and
the residue is the light mode's, ``c / (c - v_g)`` times the oscillator's; the forcing is the light
equation's residual on the outer core, the response the first correction to the outer state. It
linearises the light particle about its outer motion and keeps the recoil at its leading order in
eta^2 (README: 0.96 of the solver's tail at delta 5, eps 0.5, eta 0.2, 1.02 at 0.3).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from . import nanopteron as tw

DERIVATIVE_STEP = 1e-6  # relative step of the central difference for L'(q): error ~1e-12 relative
MAX_ORDER = 24  # outer orders tried: past the optimal truncation N_opt = |chi| / (2 eta) (e:optimal_result) of
# the tails the solver resolves (|chi| / eta up to ~40)
PAST_OPTIMAL = 2  # orders whose differences grow in a row: the series is past its smallest term
# no prediction where the chosen order still changes the tail by more than 3% of it: what is left is up
# to ~3x the last change (the orders converge algebraically; tests/test_asymptotics), so 3% keeps the
# prediction's error within the 10% it is held to; each order is a new Newton solve, so where the tail is
# at the round-off of the core it is computed on (the diatomic's below ~1e-13) the orders' changes show it
UNCONVERGED = 0.03


@dataclass(frozen=True)
class Corrections:
    """The finite-eta corrections of the prediction, each switchable.

    ``outer``: the core from the outer expansion in eta^2, truncated where its orders stop converging
    (where the chain has one), else the eta = 0 core; ``loaded_speed``: the eta = 0 core at the speed of the eta = 0 wave
    as wide as the finite-eta one (``Problem.loaded_speed``), else at the wave's own speed;
    ``matched_wavenumber``: the transform at the resonance ``det L(q) = 0``, else at the formula's
    wavenumber (the residue's other factors stay at the resonance); ``recoil``: where the light
    particles are kept (a LightSystem), the heavy particles' recoil in their local wavenumber
    (:func:`recoil_terms`), else the light stiffness alone; ``exact_solutions``: there, the light
    response's homogeneous solutions integrated (:func:`homogeneous_solution`), else their
    Liouville-Green approximations; ``recoil_amplitude``: with the recoil, its part in the response's
    amplitude as well as its phase (the response projected on the adjoint equation's solutions, the
    light amplitude's change across the recoil's shifts, and the resonance's residue by the light
    mode's symbol: :func:`light_tail`), else its phase alone; ``light_residual``: the response driven by
    the light equation's residual on the outer core (the outer offset's own recoil and nonlinearity
    are then not counted twice: :func:`light_tail`), else by the heavy particles' motion alone."""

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

    base: tw.AdvanceDelay
    coupling: tw.Symbol
    ratio: tw.Symbol
    kept: tuple[int, ...]

    def truncated(self, order: int) -> tw.AdvanceDelay:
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
    expansion)."""

    amplitude: float
    phasor: complex
    q: float
    transform_q: float
    core_speed: float
    order: int | None
    truncation_error: float | None


@dataclass(frozen=True)
class Core:
    """A core on the solver's grid: centred ``x``, the finite-eta forces' strains ``strains`` (only
    the strains some force reads are filled), grid step ``h``."""

    x: np.ndarray
    strains: np.ndarray
    h: float


def solver_grid(problem: tw.Problem, precision: str) -> tuple[tw.Grid, float, float]:
    """The grid the solver would use for ``problem``'s first domain, its far-field start and the
    Newton tolerance of ``precision``."""
    dtype = np.longdouble if precision == "long" else np.float64
    _, start, h, length = tw.layout(problem, precision)
    return tw.grid_for(h, length, dtype), start, tw.NEWTON_TOL * float(np.finfo(dtype).eps)


def eta0_core(problem: tw.Problem, speed: float, precision: str = "double") -> Core:
    """The exact eta = 0 solitary wave at ``speed`` on the solver's grid, lifted to the finite-eta
    strains by the generated map (``Problem.lift``)."""
    grid, start, tol = solver_grid(problem, precision)
    eta0 = tw.effective_core(problem, speed, grid, start, tol).y
    return Core(tw.centred(grid), tw.lift_core(problem, tw.Collocation(problem.system, grid), eta0), float(grid.h))


def outer_cores(problem: tw.Problem, outer: OuterSystem, first: Core, precision: str = "double"):
    """The outer expansion's core at orders 1, 2, ... ``MAX_ORDER`` at the wave's speed (a generator
    of ``(order, Core)``; order 0, the eta = 0 wave at the wave's own speed, need not exist), each by
    Newton from the previous order's, the first from ``first`` (the eta = 0 core at the loaded speed,
    on the same grid). It ends early where Newton's method fails at an order or falls onto the rest
    state."""
    grid, start, tol = solver_grid(problem, precision)
    weight = tw.far_window(grid, start)
    y = first.strains[list(outer.kept)]
    full = np.zeros((problem.system.size, grid.N), dtype=y.dtype)
    size, lu = float(np.max(np.abs(y))), None
    for order in range(1, MAX_ORDER + 1):
        col = tw.Collocation(outer.truncated(order), grid)
        try:
            y, _, _ = tw.newton(col, y, weight, tol, lu)
            tw.off_rest(y, size)
        except tw.SolverError:
            return
        lu = col.lu
        full[list(outer.kept)] = y
        yield order, Core(tw.centred(grid), full.copy(), float(grid.h))


def nonlinear_remainder(system: tw.AdvanceDelay, strains: np.ndarray) -> np.ndarray:
    """``N_f = F(delta - s r_j) - F(delta) + s F'(delta) r_j`` for every force ``(j, s)``: what the
    forces hold beyond the rest state's linear symbol."""
    d0 = float(system.dforce(np.zeros(1))[0])
    return np.stack([system.force(s * strains[j]) - d0 * s * strains[j] for j, s in system.forces]).astype(float)


def null_vectors(system: tw.AdvanceDelay, q: float) -> tuple[np.ndarray, np.ndarray]:
    """Right and left null vectors of ``L(q)`` (its smallest singular value's vectors)."""
    U, _, Vh = np.linalg.svd(system.linearised(np.array([q]))[..., 0])
    return Vh[-1].conj(), U[:, -1]


def resonant_residue(system: tw.AdvanceDelay, tail: tw.Symbol, forcing: np.ndarray, q: float) -> complex:
    """The tail signal's phasor ``2 i T(q) rho l^H (-B(q) N^) / (l^H L'(q) rho)`` of a forcing
    ``N^`` (the nonlinear remainder's transform) at the resonance ``q`` (module docstring)."""
    rho, left = null_vectors(system, q)
    dq = DERIVATIVE_STEP * q
    dL = (system.linearised(np.array([q + dq]))[..., 0] - system.linearised(np.array([q - dq]))[..., 0]) / (2 * dq)
    B = system.nonlinear(np.array([q]))[..., 0]
    T = np.asarray(np.broadcast_to(tail(np.array([q])), (system.size, 1)))[:, 0]
    return complex(2j * (T @ rho) * (left.conj() @ (-B @ forcing)) / (left.conj() @ dL @ rho))


def core_residues(problem: tw.Problem, core: Core, wavenumbers: list[tuple[float, float]]) -> list[complex]:
    """The residue at each resonance ``q`` of the response ``core`` drives, its transform taken at
    ``q_t`` (``wavenumbers``: pairs ``(q, q_t)``)."""
    N = nonlinear_remainder(problem.system, core.strains)
    x = core.x.astype(float)
    return [resonant_residue(problem.system, problem.tail, core.h * (N @ np.exp(-1j * qt * x)), q) for q, qt in wavenumbers]


def optimal_truncation(orders, enough: float = 0.0) -> tuple[int, list[complex], list[float]]:
    """From ``(order, residues)`` at successive orders: the order where successive orders' residues
    differ least (summed over the wavenumbers), its residues and that difference per wavenumber.
    It stops ``PAST_OPTIMAL`` orders after the differences start to grow, or at the first order
    whose change is below ``enough`` of its residues (summed)."""
    best, previous, last_change, growing = None, None, math.inf, 0
    for order, values in orders:
        if previous is not None:
            diff = [abs(a - b) for a, b in zip(values, previous)]
            change = sum(diff)
            if best is None or change < best[3]:
                best = (order, values, diff, change)
            growing = growing + 1 if change > last_change else 0
            last_change = change
            if growing >= PAST_OPTIMAL or change < enough * sum(abs(v) for v in values):
                break
        previous = values
    if best is None:
        raise tw.SolverError("the outer expansion's core exists at fewer than two orders (Newton's method fails "
                             "past the first): the tail is not exponentially small here")
    return best[0], best[1], best[2]


@dataclass(frozen=True)
class LightSystem:
    """The light particles' equations (derive.travelling_wave.LightResponse) with the wave's
    parameters bound, for a chain whose light particle sits between two contacts (e:diatomic2):
    ``light(r0, w0)`` the light particle's force and ``dlight`` its derivative in the offset ``w0``,
    ``heavy(r0, w0, r1, w1)`` the heavy particle's acceleration times ``c^2`` (r, w at the light
    sites ``x`` and ``x + spacing``), the light ``mass``, the eta = 0 light position's ``mean``
    ((weight, shift) over the heavy displacements) and the heavy ``spacing``."""

    light: Callable[[np.ndarray, np.ndarray], np.ndarray]
    dlight: Callable[[np.ndarray, np.ndarray], np.ndarray]
    heavy: Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
    mass: float
    mean: tuple[tuple[float, float], ...]
    spacing: float


class Spectral:
    """Exact shifts and second derivatives of periodic samples on ``grid`` (along the last axis)."""

    def __init__(self, grid: tw.Grid):
        self.N, self.kappa = grid.N, grid.kappa.astype(float)

    def shift(self, f: np.ndarray, d: float) -> np.ndarray:
        F = np.fft.rfft(f, axis=-1) * np.exp(1j * self.kappa * d)
        if self.N % 2 == 0:  # the Nyquist mode of a real signal shifts as a cosine
            F[..., -1] = F[..., -1].real * np.cos(self.kappa[-1] * d)
        return np.fft.irfft(F, n=self.N, axis=-1)

    def d2(self, f: np.ndarray) -> np.ndarray:
        return np.fft.irfft(np.fft.rfft(f, axis=-1) * -self.kappa**2, n=self.N, axis=-1)


def heavy_accelerations(ls: LightSystem, op: Spectral, r: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``c^2 r''`` and ``c^2 V_0''`` at the light sites from the heavy particles' accelerations
    ``H(x) = c^2 U''(x + h/2)``: ``r'' = U''(x + h/2) - U''(x - h/2)``, ``V_0 = sum mean_j U(x + s_j)``."""
    h = ls.spacing
    H = ls.heavy(r, w, op.shift(r, h), op.shift(w, h))
    mean = sum(weight * op.shift(H, s - h / 2) for weight, s in ls.mean)
    return H - op.shift(H, -h), mean


LIGHT_NEWTON = 12  # pointwise Newton steps at most for the light offset (quadratic from the linear guess)
COMPLEX_STEP = 1e-30  # the complex-step derivative's step: exact to round-off for an analytic force law


def partials(f: Callable[..., np.ndarray], *args: np.ndarray) -> list[np.ndarray]:
    """Each partial derivative of a pointwise (generated) function at ``args``, by the complex step."""
    out = []
    for i in range(len(args)):
        z = [np.asarray(a, dtype=complex) for a in args]
        z[i] = z[i] + 1j * COMPLEX_STEP
        out.append(np.asarray(f(*z)).imag / COMPLEX_STEP)
    return out


def heavy_tangent(ls: LightSystem, op: Spectral, r: np.ndarray, w: np.ndarray,
                  dr: np.ndarray, dw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`heavy_accelerations` linearised at ``(r, w)``, applied to ``(dr, dw)`` (rows: directions)."""
    h = ls.spacing
    g = partials(ls.heavy, r, w, op.shift(r, h), op.shift(w, h))
    dH = g[0] * dr + g[1] * dw + g[2] * op.shift(dr, h) + g[3] * op.shift(dw, h)
    mean = sum(weight * op.shift(dH, s - h / 2) for weight, s in ls.mean)
    return dH - op.shift(dH, -h), mean


def _light_step(ls: LightSystem, op: Spectral, r: np.ndarray, w: np.ndarray, speed: float) -> np.ndarray:
    """One order of the light offset: ``light(r, w_new) = mass c^2 (V_0'' + w'')`` solved pointwise."""
    target = ls.mass * (heavy_accelerations(ls, op, r, w)[1] + speed**2 * op.d2(w))
    new = target / ls.dlight(r, np.zeros_like(r))
    for _ in range(LIGHT_NEWTON):
        step = (ls.light(r, new) - target) / ls.dlight(r, new)
        new = new - step
        if not np.max(np.abs(step)) > 4 * np.finfo(float).eps * max(float(np.max(np.abs(new))), 1e-300):
            break
    return new


def light_offset(ls: LightSystem, op: Spectral, r: np.ndarray, speed: float, order: int) -> np.ndarray:
    """The outer expansion's light offset ``w`` at ``order`` in eta^2 on the heavy strain ``r``: the light
    equation ``light(r, w) = mass c^2 (V_0'' + w'')`` solved pointwise for ``w`` with its inertia taken
    from the previous order (``w = 0`` at order 0, e:diatomic22; each step one order of 2:govern2)."""
    w = np.zeros_like(r)
    for _ in range(order):
        w = _light_step(ls, op, r, w, speed)
    return w


def light_offset_tangent(ls: LightSystem, op: Spectral, r: np.ndarray, speed: float, order: int,
                         dr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`light_offset` and its derivative in the directions ``dr`` (rows), order by order."""
    w, dw = np.zeros_like(r), np.zeros_like(dr)
    for _ in range(order):
        dmean = heavy_tangent(ls, op, r, w, dr, dw)[1]
        new = _light_step(ls, op, r, w, speed)
        lr, lw = partials(ls.light, r, new)
        dw = (ls.mass * (dmean + speed**2 * op.d2(dw)) - lr * dr) / lw
        w = new
    return w, dw


class LightCollocation(tw.Collocation):
    """The eta = 0 heavy chain's collocation with the light particles' offsets of the outer expansion
    at ``order`` put back into the heavy forces: the outer expansion's heavy strain at that order
    solves it. The Newton matrix adds the offsets' part, linearised order by order
    (:func:`light_offset_tangent`), in every symmetric unknown's direction at once."""

    def __init__(self, system: tw.AdvanceDelay, grid: tw.Grid, ls: LightSystem, speed: float, order: int):
        super().__init__(system, grid)
        self.ls, self.speed, self.order, self.op = ls, speed, order, Spectral(grid)

    def extra(self, r: np.ndarray) -> np.ndarray:
        """What the offsets add to ``c^2 r''`` (rows: one heavy strain); not finite where a trial
        strain opens a contact (Newton's line search then takes a shorter step)."""
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            w = light_offset(self.ls, self.op, r, self.speed, self.order)
            return heavy_accelerations(self.ls, self.op, r, w)[0] - heavy_accelerations(self.ls, self.op, r, 0 * r)[0]

    def residual(self, y: np.ndarray) -> np.ndarray:
        return super().residual(y) - self.extra(y[0].astype(float))[None, :].astype(y.dtype)

    def matrix(self, y: np.ndarray, weight: np.ndarray) -> np.ndarray:
        J = super().matrix(y, weight)
        r, m = y[0].astype(float), self.rep.size
        dr = np.stack([self.unfold(e)[0] for e in np.eye(m)])
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            w, dw = light_offset_tangent(self.ls, self.op, r, self.speed, self.order, dr)
            D = (heavy_tangent(self.ls, self.op, r, w, dr, dw)[0]
                 - heavy_tangent(self.ls, self.op, r, 0 * r, dr, 0 * dr)[0])
        J[:m, :m] -= D[:, self.rep].T
        return J


def light_outer_cores(problem: tw.Problem, ls: LightSystem, first: np.ndarray):
    """The outer expansion's heavy strain and light offset at orders 1, 2, ... ``MAX_ORDER`` at the
    wave's speed, in double precision (a generator of ``(order, r, w, grid)``), each by Newton from
    the previous order's, the first from ``first`` (the eta = 0 strain at the loaded speed on the
    solver's grid). It ends where Newton's method fails or falls onto the rest state."""
    grid, start, tol = solver_grid(problem, "double")
    weight = tw.far_window(grid, start)
    effective = problem.effective(problem.speed)
    y, size = np.asarray(first, float)[None, :], float(np.max(np.abs(first)))
    op = Spectral(grid)
    for order in range(1, MAX_ORDER + 1):
        try:
            y = _light_newton(effective, grid, ls, problem.speed, order, (y, first[None, :]), weight, tol)
            tw.off_rest(y, size)
        except tw.SolverError:
            return
        yield order, y[0], light_offset(ls, op, y[0], problem.speed, order), grid


MASS_STEPS = (0.25, 0.5, 0.75, 1.0)  # the light mass's fractions of the continuation where Newton fails directly


def _light_newton(effective: tw.AdvanceDelay, grid: tw.Grid, ls: LightSystem, speed: float, order: int,
                  guesses: tuple[np.ndarray, np.ndarray], weight: np.ndarray, tol: float) -> np.ndarray:
    """The heavy strain at ``order`` by Newton from ``guesses[0]`` (the previous order's); where that
    fails, by continuation in the light mass (``MASS_STEPS``) from ``guesses[1]`` (the eta = 0 core)."""
    y, first = guesses
    try:
        return tw.newton(LightCollocation(effective, grid, ls, speed, order), y, weight, tol)[0]
    except tw.SolverError:
        y = first
        for fraction in MASS_STEPS:
            lighter = replace(ls, mass=ls.mass * fraction)
            y = tw.newton(LightCollocation(effective, grid, lighter, speed, order), y, weight, tol)[0]
        return y


# the light response's orders stop once one changes the tail by less than 1e-3 of it (each order costs a
# Newton solve; past that the response's own approximation, not the truncation, sets the error)
LIGHT_ENOUGH = 1e-3
LIGHT_RESOLUTION = 16  # samples a local wavelength in the response integral (trapezoid: spectrally accurate)


def light_tail(ls: LightSystem, grid: tw.Grid, r: np.ndarray, w: np.ndarray, speed: float, q: float,
               recoil: bool = False, exact: bool = False, amplitude: bool = False, residual: bool = False) -> float:
    """The light offset's far-field amplitude (signed) that the outer expansion's core drives in the
    light particles' linear response, by variation of parameters on the solutions ``u`` of
    ``w'' + k^2 w = -V_0''``, with ``exact`` the homogeneous equation's (:func:`homogeneous_solution`,
    matched to ``u = k^(-1/2) exp(i int_0^x k)`` in the far field), else that Liouville-Green (WKB)
    approximation throughout:

        A = k_inf^(-1/2) int (-V_0'') Im(u) dx,
        k = q sqrt((K - mass G) / (K_inf - mass G_inf)),

    ``K = -d light / d w`` the local stiffness (``sqrt(K / mass) / c`` is the singulant's derivative,
    e:chisquare), ``q`` the resonance the far field is matched to (``K_inf`` its far-field value) and,
    with ``recoil``, ``G`` the heavy particles' recoil (:func:`recoil_terms` on the phase of ``k``
    itself, :func:`_recoil`; ``G_inf`` on the rest state at ``q``), else 0. ``G`` is complex (its
    imaginary part odd in ``x`` on the symmetric wave), ``k`` with it: ``Im(k^(-1/2) exp(i int k))``
    is the real solution ``(w_+ - w_-) / 2i`` (``w_- = conj(w_+)`` on the real axis). The integral is
    exponentially small (the exponent is the singulant, e:chiint: both singularities of
    e:4singularities at once, with their interference); the trapezoid rule on a grid resolving the
    local wavelength is spectrally accurate for the decaying, analytic integrand. Liouville-Green's
    ``u`` is singular where ``k`` vanishes (the turning points off the real axis, where the tail is
    born), the exact one is not: it changes the tail by 11% at eta 0.2 (README).

    The recoil makes the light equation an advance-delay one, ``mass c^2 w'' + K w - mass G[w] =
    -mass c^2 V_0''``, whose tail is the forcing projected on the homogeneous solution of the
    *adjoint* equation (the Green's function's dependence on its source point), normalised by the
    light mode's symbol ``D(k) = -mass (c^2 k^2 - K / mass + G(k))`` at the resonance, ``1 / D'(q)``.
    With ``amplitude`` (and ``recoil``) both are kept at O(eta), the order the recoil brings to the
    amplitude: ``G`` is the adjoint's (``recoil_terms(adjoint=True)``) with the amplitude's change
    ``(k(x) / k(x + s))^(1/2)`` across each shift (its transport equation), and

        A -> A q / kappa_inf,    kappa_inf = q + G'(q) / (2 c^2) = q (1 - v_g / c),

    ``G'(q)`` the rest-state recoil's slope (:func:`rest_recoil`), ``v_g`` the optical branch's group
    velocity to O(mass^2) (tests): the tail is left behind at the relative speed ``c - v_g``.
    Without it ``G`` acts on ``u`` by its phase alone and the residue is the light oscillator's,
    ``1 / (2 mass c^2 q)``.

    With ``residual`` the forcing is the light equation's residual on the outer core,

        R = mass c^2 (V_0'' + w'') - light(r, w)

    (the outer offset ``w`` solves it to its order only; the heavy strain solves its own equations),
    and the tail is that of the first correction ``dw`` to the outer state, ``mass c^2 dw'' + K dw -
    mass G[dw] = -R``. The heavy motion alone, ``-mass c^2 V_0''``, is ``-R`` plus ``light(r, w) - mass
    c^2 w''``, which the operator's solutions see as the outer offset's own recoil ``mass G[w]`` and
    the light force's nonlinear part in ``w``: counted a second time, as the core's heavy motion holds
    them already. The outer offset's content at the resonance does not fall with the order (its
    series in ``mass c^2 kappa^2 / K`` diverges there), so that count drifts the tail by about the
    recoil's relative strength an order (README); the residual's orders agree. Either forcing keeps
    only its content up to ``FORCING_BAND`` times the largest local wavenumber (:func:`band_limited`)."""
    from scipy.integrate import cumulative_simpson

    op = Spectral(grid)
    with np.errstate(invalid="ignore"):  # an opened contact: refused below, with its reason
        forcing = heavy_accelerations(ls, op, r, w)[1] / speed**2
        K = -ls.dlight(r, w)
        if residual:
            forcing = forcing + op.d2(w) - ls.light(r, w) / (ls.mass * speed**2)
    if not (np.all(np.isfinite(K)) and np.all(np.isfinite(forcing))):
        raise tw.SolverError("the light response is not finite: a contact opens on the outer expansion's core")
    K_inf = float(-ls.dlight(np.zeros(1), np.zeros(1))[0])
    forcing = band_limited(op, forcing, FORCING_BAND * q * math.sqrt(float(np.max(K)) / K_inf))
    G, G_inf = _recoil(ls, op, r, w, K, q, amplitude) if recoil else (np.zeros_like(K), 0.0)
    samples = LIGHT_RESOLUTION * (NUMEROV_REFINEMENT if exact else 1)
    fine = max(1, int(math.ceil(samples * q * math.sqrt(float(np.max(K)) / K_inf) * grid.h / (2 * math.pi))))
    x, (K, forcing, G_re, G_im) = _refined(grid, (K, forcing, G.real, G.imag), fine)
    k = q * np.sqrt((K - ls.mass * (G_re + 1j * G_im)) / (K_inf - ls.mass * G_inf))
    h = float(x[1] - x[0])
    phase = cumulative_simpson(k, dx=h, initial=0.0)
    phase -= np.interp(0.0, x, phase.real) + 1j * np.interp(0.0, x, phase.imag)
    u = np.exp(1j * phase) / np.sqrt(k)
    if exact:
        u = homogeneous_solution(k**2, h, u[-2:])
    tail = float(np.sum(-forcing * u.imag) * h / math.sqrt(q))
    if recoil and amplitude:
        tail *= q / (q + rest_recoil(ls, q, derivative=1) / (2 * speed**2))
    if not math.isfinite(tail):
        raise tw.SolverError("the light response is not finite: its homogeneous solution overflows across the core "
                             "(its local wavenumber's imaginary part grows it past the floating-point range)")
    return tail


# the forcing's content above twice the response's largest local wavenumber is dropped: the response's
# solutions have none there (their spectrum falls as exp(-kappa Im xi) past it, ~1e-12 of the tail's), while
# the outer expansion's round-off grows there by (mass c^2 kappa^2 / K)^m, 4x to 9x an order at 2 to 3 q
# (measured 5x to 10x: tests)
FORCING_BAND = 2.0


def band_limited(op: Spectral, f: np.ndarray, reach: float) -> np.ndarray:
    """Periodic samples ``f`` with their Fourier content above wavenumber ``reach`` removed."""
    F = np.fft.rfft(f)
    F[op.kappa > reach] = 0.0
    return np.fft.irfft(F, n=op.N)


NUMEROV_REFINEMENT = 4  # Numerov's grid: 4x the response integral's (64 samples a wavelength: (k h)^4 / 240 ~ 4e-7)


def homogeneous_solution(k2: np.ndarray, h: float, end: np.ndarray) -> np.ndarray:
    """The solution of ``u'' + k^2 u = 0`` on a uniform grid of spacing ``h`` (``k2`` its samples,
    complex allowed) through its last two samples ``end``, by Numerov's method backwards,

        (1 + h^2 k_{n-1}^2 / 12) u_{n-1} = 2 (1 - 5 h^2 k_n^2 / 12) u_n - (1 + h^2 k_{n+1}^2 / 12) u_{n+1},

    fourth order (its local error is h^6 u^(6) / 240)."""
    a = (h * h / 12.0) * np.asarray(k2, complex)
    outer, middle = (1.0 + a).tolist(), (2.0 * (1.0 - 5.0 * a)).tolist()
    u = [0j] * len(outer)
    u[-2], u[-1] = complex(end[0]), complex(end[1])
    for n in range(len(u) - 2, 0, -1):
        u[n - 1] = (middle[n] * u[n] - outer[n + 1] * u[n + 1]) / outer[n - 1]
    return np.array(u)


class _Uniform:
    """Shifts on a uniform state (the rest state): the identity."""

    def shift(self, f: np.ndarray, d: float) -> np.ndarray:
        return f


def recoil_terms(ls: LightSystem, op: Spectral | _Uniform, r: np.ndarray,
                 w: np.ndarray, adjoint: bool = False) -> list[tuple[np.ndarray, float]]:
    """The heavy particles' recoil on the light particles' oscillation ``dw ~ exp(i theta)`` about the
    outer state ``(r, w)``, as terms ``(g, s)`` of ``G[dw](x) = sum g(x) dw(x + s)``. Linearised, the
    lattice equations (e:diatomic1-e:diatomic2, as LightSystem writes them) are

        mass c^2 (dV_0'' + dw'') = L_r dr - K dw,
        c^2 dU''(x + h/2) = H_w0(x) dw(x) + H_w1(x) dw(x + h) + O(dr),

    (``L_r`` the light force's partial in the strain, ``H_w0``, ``H_w1`` the heavy accelerations' in
    the light offsets at ``x`` and ``x + h``; the strain terms are ``mass`` smaller). As ``theta' ~
    sqrt(K / mass) / c``, the heavy response is ``dU(y) = -mass sum H dw(z) / K(z)`` over the light
    sites ``z`` that drive it, so ``mass c^2 dw'' + K dw = mass G[dw]`` with, from ``dV_0 = sum_j
    mean_j dU(x + s_j)`` and ``dr(x) = dU(x + h/2) - dU(x - h/2)``,

        G[dw](x) = -sum_j mean_j (H_w0 dw + H_w1 dw(. + h))(x + s_j - h/2)
                   - L_r(x) (H_w0 dw / K + H_w1 dw(. + h) / K(. + h))(x)
                   + L_r(x) (H_w0 dw / K + H_w1 dw(. + h) / K(. + h))(x - h).

    On the rest state with ``theta = q x`` this is the optical branch's dispersion relation to
    O(mass^2) (tests); ``L_r`` vanishes with ``w`` for a light particle between two equal contacts.
    With ``adjoint``, the adjoint operator's terms, ``G^T[v](x) = sum g(x - s) v(x - s)``."""
    h = ls.spacing
    _, Hw0, _, Hw1 = partials(ls.heavy, r, w, op.shift(r, h), op.shift(w, h))
    Lr = partials(ls.light, r, w)[0]
    K = -ls.dlight(r, w)
    terms = [(-weight * op.shift(H, s - h / 2), s - h / 2 + lag)
             for weight, s in ls.mean for H, lag in ((Hw0, 0.0), (Hw1, h))]
    terms += [(-Lr * Hw0 / K, 0.0), (-Lr * Hw1 / op.shift(K, h), h),
              (Lr * op.shift(Hw0 / K, -h), -h), (Lr * op.shift(Hw1, -h) / K, 0.0)]
    return [(op.shift(g, -s), -s) for g, s in terms] if adjoint else terms


# the recoil's local wavenumber is iterated to this relative change (it contracts by 0.1 to 0.15 a step at
# eta 0.2 to 0.4: 11 to 14 steps)
RECOIL_TOL = 1e-12
RECOIL_ITERATIONS = 30


def _recoil(ls: LightSystem, op: Spectral, r: np.ndarray, w: np.ndarray, K: np.ndarray,
            q: float, amplitude: bool = False) -> tuple[np.ndarray, float]:
    """The recoil ``G`` on its own phase: ``G(x) = sum g(x) exp(i (theta(x + s) - theta(x)))`` of
    :func:`recoil_terms` for ``theta' = k = q sqrt((K - mass G) / (K_inf - mass G_inf))``, iterated
    from the light stiffness alone's ``k`` (``G = 0``) to a fixed point; and ``G_inf``, its
    rest-state value at ``theta = q x``. ``k`` is complex where ``G`` is; its phase differences are
    spectral (periodic), real and imaginary parts alike. With ``amplitude``, the adjoint's terms,
    each with the Liouville-Green amplitude's ratio ``(k(x) / k(x + s))^(1/2)`` (:func:`light_tail`)."""
    K_inf = float(-ls.dlight(np.zeros(1), np.zeros(1))[0])
    G_inf, terms = rest_recoil(ls, q), recoil_terms(ls, op, r, w, adjoint=amplitude)
    k = q * np.sqrt(K / K_inf).astype(complex)
    shift = lambda f, s: op.shift(f.real, s) + 1j * op.shift(f.imag, s)
    for _ in range(RECOIL_ITERATIONS):
        mean_k = complex(np.mean(k))
        P = _antiderivative(op, (k - mean_k).real) + 1j * _antiderivative(op, (k - mean_k).imag)
        logk = np.log(k) if amplitude else np.zeros_like(k)
        G = sum(g * np.exp(1j * (mean_k * s + shift(P, s) - P) - 0.5 * (shift(logk, s) - logk)) for g, s in terms)
        k, previous = q * np.sqrt((K - ls.mass * G) / (K_inf - ls.mass * G_inf)), k
        if np.max(np.abs(k - previous)) < RECOIL_TOL * q:
            return G, G_inf
    raise tw.SolverError("the recoil's local wavenumber does not settle (its fixed-point iteration does not contract)")


def _antiderivative(op: Spectral, f: np.ndarray) -> np.ndarray:
    """The periodic antiderivative of a zero-mean real ``f`` (spectral), zero-mean."""
    F = np.fft.rfft(f)
    F[1:] /= 1j * op.kappa[1:]
    F[0] = 0.0
    return np.fft.irfft(F, n=op.N)


def rest_recoil(ls: LightSystem, q: float, derivative: int = 0) -> float:
    """:func:`recoil_terms` on the rest state for ``dw = exp(i q x)``: ``k^2 = (K_inf - mass G) / (mass
    c^2)`` is then the optical branch near ``q`` (real: the rest state is mirror-symmetric); with
    ``derivative``, that many derivatives in ``q``."""
    rest = np.zeros(1)
    return complex(sum(complex(g[0]) * (1j * s) ** derivative * np.exp(1j * q * s)
                       for g, s in recoil_terms(ls, _Uniform(), rest, rest))).real


def _refined(grid: tw.Grid, fields: tuple[np.ndarray, ...], factor: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """Periodic samples interpolated (trigonometrically) onto a grid ``factor`` times finer, centred and sorted."""
    N, M = grid.N, grid.N * factor
    out = []
    for f in fields:
        F = np.fft.rfft(np.asarray(f, float))
        G = np.zeros(M // 2 + 1, complex)
        G[:F.size - 1] = F[:-1]  # the Nyquist mode dropped (its samples alias)
        out.append(np.fft.irfft(G, n=M) * factor)
    x = np.arange(M) * (grid.L / M)
    x = np.where(x > grid.L / 2, x - grid.L, x)
    order = np.argsort(x)
    return x[order], [f[order] for f in out]


class StokesPredictor:
    """The predicted one-sided tails of one wave (``problem``) with any choice of corrections, each
    core computed once however many choices ask for it: the wave's resonances, the loaded speed, the
    eta = 0 core at each speed and the outer expansion's orders at each transform wavenumber.
    ``formula_wavenumber`` is needed where the matched wavenumber is switched off; ``outer``, the
    chain's outer expansion, where it has one."""

    def __init__(self, problem: tw.Problem, formula_wavenumber: float | None = None, precision: str = "double",
                 outer: OuterSystem | None = None, light: LightSystem | None = None):
        self.problem, self.formula_wavenumber, self.precision, self.outer = problem, formula_wavenumber, precision, outer
        self.light = light
        self.resonances = tw.tail_wavenumbers(problem.system, tw.WAVENUMBER_REACH)
        self._loaded: float | None = None
        self._cores: dict[float, Core] = {}
        self._outer: dict[tuple, tuple] = {}
        self._light_core_list: list | None = None
        self._light_read: dict[tuple, list] = {}
        self._light_core_source = None

    @property
    def loaded_speed(self) -> float:
        if self._loaded is None:
            self._loaded = self.problem.loaded_speed()
        return self._loaded

    def core(self, speed: float) -> Core:
        """The eta = 0 core at ``speed`` (:func:`eta0_core`), once."""
        if speed not in self._cores:
            self._cores[speed] = eta0_core(self.problem, speed, self.precision)
        return self._cores[speed]

    def _truncated(self, pairs: tuple) -> tuple:
        """The outer expansion's residues at its chosen order, once per transform wavenumbers."""
        if pairs not in self._outer:
            start = self.core(self.loaded_speed)
            self._outer[pairs] = optimal_truncation(
                (m, core_residues(self.problem, core, list(pairs)))
                for m, core in outer_cores(self.problem, self.outer, start, self.precision))
        return self._outer[pairs]

    def light_truncated(self, corrections: Corrections = Corrections()) -> tuple[float, float, int]:
        """The light response at its chosen order at the resonance, signed, with its truncation error
        and the order, whether or not the error is below the tail (a zero's neighbourhood needs both);
        the recoil and the exact solutions as ``corrections`` says."""
        if self.light is None:
            raise ValueError("the chain's light equations are eliminated exactly: no light response")
        pairs = tuple((q, q) for q in self.resonances)
        order, values, errors = self._light_truncated(pairs, corrections)
        return float(values[0].real), float(errors[0]), order

    def light_orders(self, corrections: Corrections = Corrections()) -> list[tuple[int, float]]:
        """The light response at the resonance, signed, at every order the outer expansion has
        (``(order, tail)``, up to ``MAX_ORDER`` or where Newton's method fails), not only those
        :meth:`light_truncated` reads to choose its own."""
        if self.light is None:
            raise ValueError("the chain's light equations are eliminated exactly: no light response")
        pairs = tuple((q, q) for q in self.resonances)
        key = (pairs, self._options(corrections))
        self._light_truncated(pairs, corrections)
        read = self._light_read[key]
        read += [self._light_values(key, core) for core in self._light_cores() if core[0] > read[-1][0]]
        return [(m, float(values[0].real)) for m, values in read]

    @staticmethod
    def _options(corrections: Corrections) -> tuple[bool, bool, bool, bool]:
        return (corrections.recoil, corrections.exact_solutions, corrections.recoil and corrections.recoil_amplitude,
                corrections.light_residual)

    def _light_truncated(self, pairs: tuple, corrections: Corrections) -> tuple:
        """The light particles' response on the outer expansion's core at its chosen order, once per
        transform wavenumbers, recoil and solutions (one resonance: the optical branch's); the orders
        read on the way are kept (:meth:`light_orders`)."""
        key = (pairs, self._options(corrections))
        if key not in self._outer:
            read = self._light_read[key] = []

            def orders():
                for core in self._light_cores():
                    read.append(self._light_values(key, core))
                    yield read[-1]
            self._outer[key] = optimal_truncation(orders(), LIGHT_ENOUGH)
        return self._outer[key]

    def _light_values(self, key: tuple, core: tuple) -> tuple[int, list[complex]]:
        """One order's light response at each transform wavenumber of ``key = (pairs, options)``."""
        (pairs, options), (m, r, w, g) = key, core
        return m, [complex(light_tail(self.light, g, r, w, self.problem.speed, qt, *options)) for _, qt in pairs]

    def _light_cores(self):
        """:func:`light_outer_cores` from the eta = 0 core at the loaded speed, each order solved once
        however many responses read it (a generator over the orders kept so far, then new ones)."""
        if self._light_core_list is None:
            grid, start, tol = solver_grid(self.problem, "double")
            first = tw.effective_core(self.problem, self.loaded_speed, grid, start, tol).y[0].astype(float)
            self._light_core_list, self._light_core_source = [], light_outer_cores(self.problem, self.light, first)
        yield from self._light_core_list
        for core in self._light_core_source:
            self._light_core_list.append(core)
            yield core

    def tails(self, corrections: Corrections = Corrections()) -> list[StokesTail]:
        """The tail at every resonance: the residue of the response driven by the core's nonlinear
        remainder, with the corrections switched as ``corrections`` says."""
        if not corrections.matched_wavenumber and self.formula_wavenumber is None:
            raise ValueError("the formula's wavenumber is needed where the matched wavenumber is switched off")
        pairs = tuple((q, q if corrections.matched_wavenumber else float(self.formula_wavenumber))
                      for q in self.resonances)
        if corrections.outer and (self.light is not None or self.outer is not None):
            order, values, errors = (self._light_truncated(pairs, corrections) if self.light is not None
                                     else self._truncated(pairs))
            worst = max(e / abs(v) if v else math.inf for e, v in zip(errors, values))  # a tail of 0: unresolved
            if not worst < UNCONVERGED:
                raise tw.SolverError(f"the outer expansion does not converge: its last orders change the tail by "
                                     f"{worst:.0%} (the tail is not exponentially small here, or is at the round-off "
                                     f"its orders are computed to)")
            return [StokesTail(abs(P), P, q, qt, self.problem.speed, order, err)
                    for (q, qt), P, err in zip(pairs, values, errors)]
        speed = self.loaded_speed if corrections.loaded_speed else self.problem.speed
        values = core_residues(self.problem, self.core(speed), list(pairs))
        return [StokesTail(abs(P), P, q, qt, speed, None, None) for (q, qt), P in zip(pairs, values)]


AAA_STABLE = 1e-3  # a pole that moves less than 1e-3 (relative) under resampling and halving the domain
SPECTRUM_DROP = 1e-3  # the decay fit starts where the spectrum has fallen 1e3 below its low-wavenumber value
PLATEAU = 1e3  # and stops where it is within 1e3 of its round-off plateau (the top 5% of wavenumbers)


@dataclass(frozen=True)
class FourierSingularity:
    """The nearest singularities' distance from the real axis from the decay of the displacement's
    spectrum, ``|U^(kappa)| ~ C kappa^power exp(-distance kappa)`` (a pole of order m: power m - 1),
    fitted over ``band``, with the fit's rms residual in ``log |U^|``."""

    distance: float
    power: float
    band: tuple[float, float]
    residual: float


@dataclass(frozen=True)
class AAASingularity:
    """The AAA pole of the strain nearest the real axis in the upper half plane (``pole``), its
    relative ``spread`` across the samplings tried (every sample, every 2nd, every 3rd, half the
    domain) and whether that is below ``AAA_STABLE`` (an isolated pole stays put; a branch point
    shows as a line of poles along its cut, whose nearest end moves with the sampling)."""

    pole: complex
    spread: float
    stable: bool


def fourier_singularity(x: np.ndarray, strain: np.ndarray, spacing: float) -> FourierSingularity:
    """:class:`FourierSingularity` of a strain over one heavy ``spacing`` sampled on a periodic grid:
    its spectrum divided by the lattice factor ``2 sin(kappa spacing / 2)`` (the strain of a
    displacement ``U``: ``U(x + h/2) - U(x - h/2)``), whose zeros would otherwise cut the band."""
    h = float(np.diff(np.sort(x))[0])
    Y = np.abs(np.fft.rfft(np.asarray(strain)[np.argsort(x)].astype(float))) * h
    kappa = 2 * np.pi * np.fft.rfftfreq(len(x), h)
    with np.errstate(divide="ignore"):
        U = Y / np.abs(2 * np.sin(kappa * spacing / 2))
    floor = float(np.median(U[-max(U.size // 20, 4):]))
    good = np.nonzero((U > PLATEAU * floor) & (kappa > 0))[0]
    top = kappa[good.max()]
    start = kappa[np.nonzero((U < SPECTRUM_DROP * U[1]) & (kappa > 0))[0].min()]
    band = (kappa >= start) & (kappa <= top) & np.isfinite(U)
    A = np.column_stack([np.ones(band.sum()), np.log(kappa[band]), -kappa[band]])
    coef, *_ = np.linalg.lstsq(A, np.log(U[band]), rcond=None)
    residual = float(np.sqrt(np.mean((A @ coef - np.log(U[band])) ** 2)))
    return FourierSingularity(float(coef[2]), float(coef[1]), (float(start), float(top)), residual)


def _nearest_pole(x: np.ndarray, y: np.ndarray) -> complex:
    from scipy.interpolate import AAA

    poles = AAA(x, y, rtol=1e-13).poles()
    upper = poles[(poles.imag > 1e-9) & (poles.real >= -1e-9)]
    if not upper.size:
        raise tw.SolverError("AAA found no pole in the upper half plane")
    return complex(upper[np.argmin(upper.imag)])


def aaa_singularity(x: np.ndarray, strain: np.ndarray, width: float) -> AAASingularity:
    """:class:`AAASingularity` of a strain from its samples within ``width`` of the core's centre
    (``scipy.interpolate.AAA``, Nakatsukasa, Sete & Trefethen 2018)."""
    order = np.argsort(x)
    xs, ys = np.asarray(x, float)[order], np.asarray(strain, float)[order]
    near = np.abs(xs) <= width
    xs, ys = xs[near], ys[near]
    half = np.abs(xs) <= width / 2
    samples = [_nearest_pole(xs[::s], ys[::s]) for s in (1, 2, 3)] + [_nearest_pole(xs[half], ys[half])]
    spread = max(abs(p - samples[0]) for p in samples) / abs(samples[0])
    return AAASingularity(samples[0], float(spread), spread < AAA_STABLE)


LATE_PLATEAU = 1e3  # the late-order sums keep the wavenumbers whose coefficients stand 1e3 above round-off


def outer_terms(strain: np.ndarray, grid: tw.Grid, ratio: tw.Symbol, eta: float, orders: int) -> np.ndarray:
    """The outer expansion's late-order terms at the core's centre: the j-th order's term of the
    eliminated strain (the light strain of the woodpile, 2:govser2), ``sum_kappa r^(kappa)
    (ratio(kappa) / eta^2)^j`` for ``j = 1 .. orders``, from the kept strain's spectrum above its
    round-off plateau (whose high wavenumbers the large orders would otherwise amplify)."""
    coef = np.fft.rfft(strain) / grid.N
    weight = np.full(coef.size, 2.0)
    weight[0] = 1.0
    if grid.N % 2 == 0:
        weight[-1] = 1.0
    mag = np.abs(coef)
    keep = mag > LATE_PLATEAU * float(np.median(mag[-max(mag.size // 20, 4):]))
    per = np.asarray(np.broadcast_to(ratio(grid.kappa), coef.shape))[keep] / eta**2
    c = (coef * weight)[keep]
    return np.array([float(np.sum(c * per**j).real) for j in range(1, orders + 1)])


def simple_pole_terms(pole: complex, scale: float, orders: int) -> np.ndarray:
    """The same terms for an even strain with simple poles of unit residue at ``pole`` (upper half
    plane, ``Re >= 0``) and its mirror images: the factorial-over-power growth of 2:ansatz with
    ``beta = 1`` (1:u0loc), ``scale`` the coefficient of ``kappa^2`` in ``ratio / eta^2`` (the late
    terms are ``(-scale d^2/dx^2)^j`` of the strain: ``(2j)! (-scale)^j`` over the poles' powers)."""
    poles = ((pole, 1.0), (-pole.conjugate(), -1.0), (pole.conjugate(), 1.0), (-pole, -1.0))
    return np.array([float((math.factorial(2 * j) * (-scale)**j * sum(s / (-p)**(2 * j + 1) for p, s in poles)).real)
                     for j in range(1, orders + 1)])
