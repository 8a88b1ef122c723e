"""The outer expansion with the light particles' equations kept, for a chain whose light particle
sits between two contacts (the diatomic chain, e:diatomic1-e:diatomic2), where they cannot be
eliminated: the light offset solved from the light equation with its inertia from the previous order
(2:govern2, :func:`light_offset`) and the heavy strain solved with it by Newton's method
(:class:`LightCollocation`, :func:`light_outer_cores`).
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from .. import nanopteron
from ..spectral import Grid, Spectral
from .residue import MAX_ORDER, solver_grid

LIGHT_NEWTON = 12  # pointwise Newton steps at most for the light offset (quadratic from the linear guess)
COMPLEX_STEP = 1e-30  # the complex-step derivative's step: exact to round-off for an analytic force law
MASS_STEPS = (0.25, 0.5, 0.75, 1.0)  # the light mass's fractions of the continuation where Newton fails directly
# a direct Newton attempt that stalls below this relative residual (its tolerance is ~1e-15) is at its
# order's round-off floor: past the optimal order the outer equations lose their solution there
STALLED = 1e-6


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


def heavy_accelerations(ls: LightSystem, op: Spectral, r: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``c^2 r''`` and ``c^2 V_0''`` at the light sites from the heavy particles' accelerations
    ``H(x) = c^2 U''(x + h/2)``: ``r'' = U''(x + h/2) - U''(x - h/2)``, ``V_0 = sum mean_j U(x + s_j)``."""
    H, F = _heavy(ls, op, r, w)
    return _strain(ls, op, H, F), _mean(ls, op, F)


def _heavy(ls: LightSystem, op: Spectral, r: np.ndarray, w: np.ndarray,
           ahead: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The heavy accelerations ``H`` at the light sites and their spectrum; ``ahead``: ``r`` shifted
    by the spacing, where the caller has it."""
    H = ls.heavy(r, w, op.shift(r, ls.spacing) if ahead is None else ahead, op.shift(w, ls.spacing))
    return H, op.spectrum(H)


def _strain(ls: LightSystem, op: Spectral, H: np.ndarray, spectrum: np.ndarray) -> np.ndarray:
    """``c^2 r''`` from the heavy accelerations ``H`` and their spectrum."""
    return H - op.shifted(spectrum, -ls.spacing)


def _mean(ls: LightSystem, op: Spectral, spectrum: np.ndarray) -> np.ndarray:
    """``c^2 V_0''`` from the spectrum of the heavy accelerations."""
    return sum(weight * op.shifted(spectrum, s - ls.spacing / 2) for weight, s in ls.mean)


def partials(f: Callable[..., np.ndarray], *args: np.ndarray) -> list[np.ndarray]:
    """Each partial derivative of a pointwise (generated) function at ``args``, by the complex step."""
    out = []
    for i in range(len(args)):
        z = [np.asarray(a, dtype=complex) for a in args]
        z[i] = z[i] + 1j * COMPLEX_STEP
        out.append(np.asarray(f(*z)).imag / COMPLEX_STEP)
    return out


def heavy_increment(ls: LightSystem, op: Spectral, r: np.ndarray, w: np.ndarray,
                    dr: tuple[np.ndarray, np.ndarray], dw: tuple[np.ndarray, np.ndarray] | None,
                    ahead: np.ndarray | None = None) -> np.ndarray:
    """The heavy accelerations ``H`` linearised at ``(r, w)``, applied to the directions ``dr``,
    ``dw`` (rows; None: no offset's), each handed with itself shifted by the spacing (a direction that
    stays fixed is shifted once for every call; one spectrum serves a direction's shift and its
    derivatives); ``ahead``: ``r`` shifted by the spacing, where the caller has it."""
    h = ls.spacing
    g = partials(ls.heavy, r, w, op.shift(r, h) if ahead is None else ahead, op.shift(w, h))
    if dw is None:
        return g[0] * dr[0] + g[2] * dr[1]
    return g[0] * dr[0] + g[1] * dw[0] + g[2] * dr[1] + g[3] * dw[1]


def _light_step(ls: LightSystem, op: Spectral, r: np.ndarray, w: np.ndarray, speed: float,
                ahead: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """One order of the light offset: ``light(r, w_new) = mass c^2 (V_0'' + w'')`` solved pointwise,
    by Newton's method to 4 ulp of the offset, from the linear guess (``stiffness``: ``dlight`` at no
    offset; ``ahead``: ``r`` shifted by the spacing)."""
    target = ls.mass * (_mean(ls, op, _heavy(ls, op, r, w, ahead)[1]) + speed**2 * op.d2(w))
    new = target / stiffness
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
    return light_offsets(ls, op, r, speed, order)[-1]


def light_offsets(ls: LightSystem, op: Spectral, r: np.ndarray, speed: float, order: int) -> list[np.ndarray]:
    """:func:`light_offset` at every order from 0 to ``order`` (each step's start, which its tangent
    reads, :func:`light_offset_tangent`)."""
    w, ahead, stiffness = [np.zeros_like(r)], op.shift(r, ls.spacing), ls.dlight(r, np.zeros_like(r))
    for _ in range(order):
        w.append(_light_step(ls, op, r, w[-1], speed, ahead, stiffness))
    return w


def light_offset_tangent(ls: LightSystem, op: Spectral, r: np.ndarray, speed: float, offsets: list[np.ndarray],
                         dr: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """The derivative of the light offset (:func:`light_offsets` on ``r``, its last order's) in the
    directions ``dr`` (rows, with themselves shifted by the spacing), order by order."""
    dw, ahead = None, op.shift(r, ls.spacing)
    for w, new in zip(offsets, offsets[1:]):
        if dw is None:  # the first order's, from no offset: its shift and its inertia are zero
            moved, inertia = None, 0.0
        else:
            spectrum = op.spectrum(dw)
            moved, inertia = (dw, op.shifted(spectrum, ls.spacing)), op.spectrum_filtered(spectrum, -op.kappa**2)
        dmean = _mean(ls, op, op.spectrum(heavy_increment(ls, op, r, w, dr, moved, ahead)))
        lr, lw = partials(ls.light, r, new)
        dw = (ls.mass * (dmean + speed**2 * inertia) - lr * dr[0]) / lw
    return np.zeros_like(dr[0]) if dw is None else dw


class LightCollocation(nanopteron.Collocation):
    """The eta = 0 heavy chain's collocation with the light particles' offsets of the outer expansion
    at ``order`` put back into the heavy forces: the outer expansion's heavy strain at that order
    solves it. The Newton matrix adds the offsets' part, linearised order by order
    (:func:`light_offset_tangent`), in every symmetric unknown's direction at once."""

    def __init__(self, system: nanopteron.AdvanceDelay, grid: Grid, ls: LightSystem, speed: float, order: int):
        super().__init__(system, grid)
        self.ls, self.speed, self.order, self.op = ls, speed, order, Spectral(grid)
        self._directions: tuple[np.ndarray, np.ndarray] | None = None
        self._offsets: tuple[bytes, list[np.ndarray]] | None = None

    def offsets(self, r: np.ndarray) -> list[np.ndarray]:
        """:func:`light_offsets` on the heavy strain ``r``, kept for the last ``r``: Newton's matrix at
        an iterate reads the offsets its residual solved for."""
        if self._offsets is None or self._offsets[0] != r.tobytes():
            self._offsets = r.tobytes(), light_offsets(self.ls, self.op, r, self.speed, self.order)
        return self._offsets[1]

    def extra(self, r: np.ndarray) -> np.ndarray:
        """What the offsets add to ``c^2 r''`` (rows: one heavy strain); not finite where a trial
        strain opens a contact (Newton's line search then takes a shorter step)."""
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            w, ahead = self.offsets(r)[-1], self.op.shift(r, self.ls.spacing)
            strain = lambda offset: _strain(self.ls, self.op, *_heavy(self.ls, self.op, r, offset, ahead))
            return strain(w) - strain(0 * r)

    def residual(self, y: np.ndarray) -> np.ndarray:
        return super().residual(y) - self.extra(y[0].astype(float))[None, :].astype(y.dtype)

    def directions(self) -> tuple[np.ndarray, np.ndarray]:
        """Every symmetric unknown's direction as a strain (rows), and shifted by the spacing: the
        same at every Newton step, so computed once."""
        if self._directions is None:
            dr = np.stack([self.unfold(e)[0] for e in np.eye(self.rep.size)])
            self._directions = dr, self.op.shift(dr, self.ls.spacing)
        return self._directions

    def strain_tangent(self, r: np.ndarray, w: np.ndarray, dw: tuple[np.ndarray, np.ndarray] | None,
                       ahead: np.ndarray) -> np.ndarray:
        """``c^2 r''`` of :func:`heavy_accelerations` linearised at ``(r, w)`` in the directions, the
        light offsets' ``dw`` (with itself shifted by the spacing; None: no offset's); ``ahead``: ``r``
        shifted by the spacing."""
        dH = heavy_increment(self.ls, self.op, r, w, self.directions(), dw, ahead)
        return _strain(self.ls, self.op, dH, self.op.spectrum(dH))

    def at(self, order: int, ls: LightSystem | None = None) -> LightCollocation:
        """This collocation at ``order`` (and the light equations ``ls``, of the same spacing): the
        same grid and heavy system, so the Newton matrix's fixed blocks and the directions, built
        here, are shared."""
        self._blocks(), self.directions()
        other = copy.copy(self)
        other.order, other.ls, other.lu, other._offsets = order, ls or self.ls, None, None
        return other

    def matrix(self, y: np.ndarray, weight: np.ndarray) -> np.ndarray:
        J = super().matrix(y, weight)
        r, m = y[0].astype(float), self.rep.size
        dr = self.directions()
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            offsets = self.offsets(r)
            dw = light_offset_tangent(self.ls, self.op, r, self.speed, offsets, dr)
            ahead = self.op.shift(r, self.ls.spacing)
            D = (self.strain_tangent(r, offsets[-1], (dw, self.op.shift(dw, self.ls.spacing)), ahead)
                 - self.strain_tangent(r, 0 * r, None, ahead))
        J[:m, :m] -= D[:, self.rep].T
        return J


def light_outer_cores(problem: nanopteron.Problem, ls: LightSystem, first: np.ndarray):
    """The outer expansion's heavy strain and light offset at orders 1, 2, ... ``MAX_ORDER`` at the
    wave's speed, in double precision (a generator of ``(order, r, w, grid)``), each by Newton from
    the previous order's, the first from ``first`` (the eta = 0 strain at the loaded speed on the
    solver's grid). It ends where Newton's method fails or falls onto the rest state."""
    grid, start, tol = solver_grid(problem, "double")
    weight = nanopteron.far_window(grid, start)
    y, size = np.asarray(first, float)[None, :], float(np.max(np.abs(first)))
    col = LightCollocation(problem.effective(problem.speed), grid, ls, problem.speed, 1)
    op = Spectral(grid)
    for order in range(1, MAX_ORDER + 1):
        try:
            y = _light_newton(col.at(order), (y, first[None, :]), weight, tol)
            nanopteron.off_rest(y, size)
        except nanopteron.SolverError:
            return
        yield order, y[0], light_offset(ls, op, y[0], problem.speed, order), grid


def _light_newton(col: LightCollocation, guesses: tuple[np.ndarray, np.ndarray], weight: np.ndarray,
                  tol: float) -> np.ndarray:
    """The heavy strain at ``col``'s order by Newton from ``guesses[0]`` (the previous order's); where
    that fails, by continuation in the light mass (``MASS_STEPS``) from ``guesses[1]`` (the eta = 0
    core), unless it stalled below ``STALLED``: then the order's equations have no nearer solution in
    double, and the continuation's last step would stall there too."""
    y, first = guesses
    try:
        return nanopteron.newton(col, y, weight, tol)[0]
    except nanopteron.SolverError as exc:
        if exc.residual is not None and exc.residual < STALLED:
            raise
        y = first
        for fraction in MASS_STEPS:
            lighter = col.at(col.order, replace(col.ls, mass=col.ls.mass * fraction))
            y = nanopteron.newton(lighter, y, weight, tol)[0]
        return y
