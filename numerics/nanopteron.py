"""Travelling waves computed directly, without time stepping: the nanopteron solver.

A chain's travelling wave solves the advance-delay system ``A(kappa) r^ + B(kappa) G^ = 0`` of its
strains ``r_j(x)`` (derive.travelling_wave; handed here as functions of ``kappa``). It is solved by
Fourier collocation on a periodic domain ``x_l = l h``, ``l < N``, where the shifts of the system are
exact phase factors, by Newton's method on the mirror-symmetric waves (``r_j(x) = r_mirror[j](-x)``:
this fixes the translation). The rest state's equations at ``kappa = 0`` are dependent (the
background strain is free); one of them is replaced by the condition that the strain averages to
zero far from the core (a bordered Newton system).

On a periodic domain a symmetric wave has a two-sided tail, and which member of the two-sided family
a domain holds depends on its length: the tails of the family, as phasors ``Z`` of the tail signal
``Re(Z e^{i q x})`` ahead of the core, lie on a line ``Z = Z_p + gamma Z_e`` (``Z_e``: the even
solution of the equations linearised about the core, ``gamma`` set by the domain). The physical,
one-sided wave is the symmetric member whose tail is smallest (its phasor perpendicular to
``Z_e``), plus the odd homogeneous solution that cancels the tail ahead and doubles it behind: its
amplitude is twice the distance of that line from the origin (Boyd 1998, Weakly Nonlocal Solitary
Waves and Beyond-All-Orders Asymptotics, ch. 10; exact up to the core's reflection of the tail,
exponentially small, and to terms quadratic in the tail). Three domains a third of a tail
wavelength apart in length give the line and a check of it (the spread of its three estimates).

Precision: the residual is evaluated in the working precision (``float64`` or numpy's
``longdouble``, whose FFT runs in long double); the Newton matrix is always double, so a long-double
solve is iterative refinement. The resolution floor of a tail is what of the far field a sinusoid
does not fit (round-off, the core's remnant, the domain's truncation of the spectrum), and the spread
of the line's three estimates.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
from scipy.linalg import lu_factor, lu_solve
from scipy.optimize import brentq

from nanoptera.errors import NoWaveError, ParameterError, SolverError

from .spectral import Grid, Spectral, fourier_coefficients, series_weights

Symbol = Callable[[np.ndarray], np.ndarray]  # kappa -> (rows, columns, len(kappa)) complex

TAIL_OVER_MISFIT = 10.0  # a tail counts as resolved above 10x its floor (the floor is an rms misfit, not a bound)
# the residual's share of the floor: 10x the tail error it leaves (the next Newton correction's
# far-field tail), so a resolved tail is 100x above what the residual can move
RESIDUAL_MARGIN = 10.0
FAR_MARGIN = 1.15  # the far field starts where the core has decayed 15% past the working precision
TAIL_WAVELENGTHS = 12  # wavelengths of the slowest tail in the far field on each side
SPECTRAL_MARGIN = 3.0  # grid wavenumbers reach 3x the largest tail wavenumber (its square's harmonic at 2q)
MAX_NEWTON = 60
LINE_SEARCH = (1.0, 0.5, 0.25, 0.125, 0.0625)  # step fractions tried until the residual falls
NEWTON_TOL = 4.0  # converged at a residual of 4 ulp of the largest force term (else: until it stops falling)
ACCEPT = 1e-9  # a residual that stops falling above this is no solution
WAVENUMBER_REACH = 40.0  # tails are sought up to q = 40 (eta >= ~0.02 at the chains' speeds)
MAX_STEP = 0.5  # grid step at most half a site: the core's spectrum ends near pi/0.5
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
MAX_DECAY = 20.0  # the fastest core decay a site the solver's grid resolves (its spacing is far below a site)


@dataclass(frozen=True)
class AdvanceDelay:
    """A travelling-wave system with its parameters bound: ``linear(kappa)`` is ``A`` (rows x strains),
    ``nonlinear(kappa)`` is ``B`` (rows x forces); force ``f`` is ``force(scale_f r_{strain_f})``
    (``F(delta - y) - F(delta)``), with derivative ``dforce``; ``contact``: the strain at which a
    bond of scale 1 opens (``delta``); ``mirror``: the strain reflection maps each onto."""

    linear: Symbol
    nonlinear: Symbol
    forces: tuple[tuple[int, float], ...]
    force: Callable[[np.ndarray], np.ndarray]
    dforce: Callable[[np.ndarray], np.ndarray]
    contact: float
    mirror: tuple[int, ...]

    @property
    def size(self) -> int:
        return len(self.mirror)

    def linearised(self, kappa: np.ndarray) -> np.ndarray:
        """``A + B D`` about the rest state: (strains, strains, len(kappa))."""
        d0 = float(self.dforce(np.zeros(1))[0])
        B = self.nonlinear(kappa)
        out = np.array(self.linear(kappa), dtype=complex)
        for f, (j, scale) in enumerate(self.forces):
            out[:, j] += B[:, f] * scale * d0
        return out


def dispersion_determinant(system: AdvanceDelay, kappa: np.ndarray) -> np.ndarray:
    """``det(A + B D)(kappa)``: zero where ``omega = c kappa`` meets a branch of the linear chain
    (real for real ``kappa``: the symbol is Hermitian)."""
    M = system.linearised(np.atleast_1d(kappa))
    return np.linalg.det(np.moveaxis(M, -1, 0))


def tail_wavenumbers(system: AdvanceDelay, reach: float, samples: int = 4000) -> list[float]:
    """Every ``q`` in ``(0, reach]`` where the rest state's symbol is singular: the tails' wavenumbers."""
    k = np.linspace(reach / samples, reach, samples)
    d = dispersion_determinant(system, k).real
    f = lambda q: float(dispersion_determinant(system, np.array([q]))[0].real)
    return [brentq(f, k[i], k[i + 1], xtol=1e-14) for i in np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)[0]]


def core_decay(system: AdvanceDelay) -> float:
    """The core's decay rate ``lambda``: ``det(A + B D)(i lambda) = 0``, its smallest root (a solitary
    wave decays as ``exp(-lambda |x|)``). NoWaveError when there is none: the speed is not above the
    chain's long-wave sound speed, so there is no solitary wave; ParameterError when the root lies
    past ``MAX_DECAY``: the speed is so far above it that the grid cannot resolve the core."""
    root = _first_decay_root(system, np.geomspace(1e-4, MAX_DECAY, 400))
    if root is not None:
        return root
    beyond = _first_decay_root(system, np.geomspace(MAX_DECAY, MAX_DECAY * 1e6, 400))
    if beyond is not None:
        raise ParameterError(f"the speed is far above the long-wave sound speed: the core decays at {beyond:.3g} a "
                             f"site, faster than the {MAX_DECAY:g} the solver's grid resolves (ask for a lower speed)")
    raise NoWaveError("no solitary wave: the speed is not above the chain's long-wave sound speed")


def _first_decay_root(system: AdvanceDelay, grid: np.ndarray) -> float | None:
    """The smallest decay rate on ``grid`` where ``det(A + B D)(i lambda)`` changes sign, refined by
    Brent's method (None: no sign change on the grid)."""
    vals = dispersion_determinant(system, 1j * grid).real
    change = np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]
    if not change.size:
        return None
    f = lambda lam: float(dispersion_determinant(system, np.array([1j * lam]))[0].real)
    return brentq(f, grid[change[0]], grid[change[0] + 1], xtol=1e-14)


class Collocation:
    """Residual and Newton matrix of a system on a grid, on the mirror-symmetric strains."""

    def __init__(self, system: AdvanceDelay, grid: Grid):
        self.system, self.grid = system, grid
        n, N = system.size, grid.N
        kap = grid.kappa
        self.A = np.asarray(np.broadcast_to(system.linear(kap), (n, n, kap.size)))
        self.B = np.asarray(np.broadcast_to(system.nonlinear(kap), (n, len(system.forces), kap.size)))
        self.a = np.fft.irfft(self.A.astype(complex), n=N, axis=-1)  # circulant kernels, double
        self.b = np.fft.irfft(self.B.astype(complex), n=N, axis=-1)
        full = np.arange(n * N)
        j, l = np.divmod(full, N)
        mirror = np.asarray(system.mirror)[j] * N + (-l) % N
        self.rep = np.unique(np.minimum(full, mirror))
        self.partner = mirror[self.rep]
        self.level = self._level_vector()
        self.lu = None  # the last Newton matrix factorised on this grid (newton sets it)
        self._cached_blocks: tuple[np.ndarray, list[np.ndarray]] | None = None

    def _level_vector(self) -> np.ndarray:
        """The combination of equations that vanishes identically (left null vector at kappa = 0)."""
        M = np.concatenate([self.A[..., 0], self.B[..., 0]], axis=1).real.astype(float)
        u, s, _ = np.linalg.svd(M)
        if s[-1] > 1e-10 * max(s[0], 1.0):
            raise SolverError("the system has no free background strain (no dependent equation at kappa = 0)")
        return u[:, -1]

    def fold(self, y: np.ndarray) -> np.ndarray:
        return y.reshape(-1)[self.rep]

    def unfold(self, z: np.ndarray) -> np.ndarray:
        out = np.empty(self.system.size * self.grid.N, dtype=z.dtype)
        out[self.rep], out[self.partner] = z, z
        return out.reshape(self.system.size, self.grid.N)

    def forces(self, y: np.ndarray) -> np.ndarray:
        return np.stack([self.system.force(scale * y[j]) for j, scale in self.system.forces])

    def residual(self, y: np.ndarray) -> np.ndarray:
        """``c^2 r'' - rhs`` at every point (n, N), in ``y``'s precision."""
        N = self.grid.N
        yh, gh = np.fft.rfft(y, axis=-1), np.fft.rfft(self.forces(y), axis=-1)
        eh = np.einsum("ijk,jk->ik", self.A, yh) + np.einsum("ifk,fk->ik", self.B, gh)
        return np.fft.irfft(eh, n=N, axis=-1)

    def _blocks(self) -> tuple[np.ndarray, list[np.ndarray]]:
        """The Newton matrix's parts that do not change with the wave, built once per grid: the linear
        symbol's block and, per force, its symbol's block over the columns of its strain (a column
        sums an orbit's two points, whose strains are equal on a symmetric wave)."""
        if self._cached_blocks is None:
            N = self.grid.N
            ri, rl = np.divmod(self.rep, N)
            keep = self.partner != self.rep
            linear = np.zeros((self.rep.size, self.rep.size))
            forces = [np.zeros_like(linear) for _ in self.system.forces]
            for cols, mask in ((self.rep, None), (self.partner, keep)):
                cj, cl = np.divmod(cols, N)
                idx = (rl[:, None] - cl[None, :]) % N
                on = np.ones(cols.size, bool) if mask is None else mask
                linear += self.a[ri[:, None], cj[None, :], idx] * on[None, :]
                for f, (j, _) in enumerate(self.system.forces):
                    sel = (cj == j) & on
                    forces[f][:, sel] += self.b[ri[:, None], f, idx[:, sel]]
            self._cached_blocks = (linear, forces)
        return self._cached_blocks

    def matrix(self, y: np.ndarray, weight: np.ndarray) -> np.ndarray:
        """The bordered Newton matrix on the symmetric strains: the rows and columns of the orbit
        representatives, the identically vanishing combination of equations as an extra column, the
        far-field level ``weight`` as an extra row."""
        linear, forces = self._blocks()
        m = self.rep.size
        z = self.fold(y).astype(float)
        J = np.empty((m + 1, m + 1))
        J[:m, :m] = linear
        for block, (_, scale) in zip(forces, self.system.forces):
            J[:m, :m] += block * (scale * np.asarray(self.system.dforce(scale * z), dtype=float))[None, :]
        distinct = self.partner != self.rep
        J[:m, m] = self.level[self.rep // self.grid.N] * np.where(distinct, 2.0, 1.0)
        wfull = np.tile(weight, self.system.size)
        J[m, :m] = wfull[self.rep] + np.where(distinct, wfull[self.partner], 0.0)
        J[m, m] = 0.0
        return J

    def opened(self, y: np.ndarray) -> bool:
        """Whether any bond's strain reached the contact limit (the force law's bracket opens)."""
        return any(float(np.max(scale * y[j])) >= self.system.contact for j, scale in self.system.forces)


def far_window(grid: Grid, start: float) -> np.ndarray:
    """Blackman-Harris weight over the far field ``[start, L - start]`` (zero elsewhere)."""
    x = grid.x.astype(float)
    u = (x - start) / (grid.L - 2 * start)
    a0, a1, a2, a3 = (0.35875, 0.48829, 0.14128, 0.01168)
    w = a0 - a1 * np.cos(2 * np.pi * u) + a2 * np.cos(4 * np.pi * u) - a3 * np.cos(6 * np.pi * u)
    return np.where((u >= 0) & (u <= 1), w, 0.0)


@dataclass(frozen=True)
class Solution:
    """A symmetric travelling wave on one domain: strains ``y`` (n, N), Newton iterations, the final
    residual (max norm, relative to the largest force term), each strain's far-field phasors ``Z``
    (strains x tail wavenumbers) and rms ``misfit`` (:func:`tail_phasors`), and the size of the
    tail's error from the residual (``correction``, strains x wavenumbers, :func:`residual_error`)."""

    grid: Grid
    y: np.ndarray
    iterations: int
    residual: float
    Z: np.ndarray
    misfit: np.ndarray
    correction: np.ndarray


def newton(col: Collocation, y0: np.ndarray, weight: np.ndarray, tol: float,
           lu: tuple | None = None) -> tuple[np.ndarray, int, float]:
    """Newton's method from ``y0`` (made exactly symmetric), bordered, with a backtracking line search
    on the residual's max norm. The matrix is reused while a step still divides the residual by 4
    (chord steps) and refreshed when not. It stops at a relative residual below ``tol``, or where a
    fresh step no longer divides it by 4 below ``ACCEPT`` (the round-off floor). Returns the strains,
    the steps taken and the relative residual (max norm over the largest force). ``lu``: a
    factorised matrix of a neighbouring problem (the previous domain's) to start with chord steps."""
    y = col.unfold(col.fold(np.asarray(y0, dtype=col.grid.dtype)))
    scale = max(float(np.max(np.abs(col.forces(y)))), 1e-300)
    levels = np.tile(weight, col.system.size)

    def error(z: np.ndarray) -> tuple[np.ndarray, float]:
        if col.opened(z):
            raise SolverError("contacts open: a bond's strain reached delta, the travelling wave loses contact")
        r = col.residual(z)
        e = float(np.max(np.abs(r))) / scale
        return r, e if math.isfinite(e) else math.inf

    r, err = error(y)
    if not math.isfinite(err):
        raise SolverError("Newton's method started from a wave that is not finite")
    refresh, col.lu = lu is None, lu
    for it in range(1, MAX_NEWTON + 1):
        if err <= tol:
            return y, it - 1, err
        fresh = refresh or lu is None
        if fresh:
            J = col.matrix(y, weight)
            if not np.all(np.isfinite(J)):
                raise SolverError("the Newton matrix is not finite (a strain at the contact limit, or a diverged iterate)")
            lu = col.lu = lu_factor(J, check_finite=False)
        rhs = np.concatenate([col.fold(r).astype(float), [float(levels @ y.reshape(-1).astype(float))]])
        step = col.unfold(lu_solve(lu, -rhs)[:-1].astype(col.grid.dtype))
        for t in LINE_SEARCH:
            try:
                r_new, err_new = error(y + t * step)
            except SolverError:  # a step that opens contacts: a shorter one
                continue
            if err_new < err:
                break
        else:
            if not fresh:  # a matrix from another point or grid: factorise this one's and try again
                refresh = True
                continue
            if err <= ACCEPT:  # no step lowers the residual: round-off
                return y, it - 1, err
            raise SolverError(f"Newton's method does not converge (relative residual {err:.1e} after {it - 1} steps)")
        gain = err / err_new
        y, r, err = y + t * step, r_new, err_new
        if fresh and gain < 4 and err <= ACCEPT:  # a fresh step barely helps: the round-off floor
            return y, it, err
        refresh = gain < 4  # keep the matrix while its (chord) steps divide the residual by 4
    if err <= ACCEPT:
        return y, MAX_NEWTON, err
    raise SolverError(f"Newton's method does not converge in {MAX_NEWTON} steps (relative residual {err:.1e})")


def residual_error(col: Collocation, y: np.ndarray, weight: np.ndarray, q: list[float], start: float) -> np.ndarray:
    """How far the residual left at ``y`` moves the tail: the next Newton correction (with the last
    matrix Newton's method factorised), fitted in the far field as the tail is: the size of its phasor
    per strain and wavenumber (strains x wavenumbers)."""
    r = col.residual(y)
    levels = np.tile(weight, col.system.size)
    rhs = np.concatenate([col.fold(r).astype(float), [float(levels @ y.reshape(-1).astype(float))]])
    lu = col.lu if col.lu is not None else lu_factor(col.matrix(y, weight))
    step = col.unfold(lu_solve(lu, -rhs)[:-1])
    return np.abs(tail_phasors(col, step, q, start)[0])


def tail_phasors(col: Collocation, y: np.ndarray, q: list[float], start: float) -> tuple[np.ndarray, np.ndarray]:
    """Least squares ``r_j ~ a_j + sum_k Re(Z_jk e^{i q_k x})`` of each strain over the far field
    ahead of the core, ``start <= x <= L/2``: the phasors ``Z`` (strains x wavenumbers) and each
    strain's rms misfit."""
    x = col.grid.x.astype(float)
    far = (x >= start) & (x <= col.grid.L / 2)
    cols = [np.ones(far.sum())]
    for qk in q:
        cols += [np.cos(qk * x[far]), -np.sin(qk * x[far])]
    M = np.stack(cols, axis=1)
    s = y[:, far].astype(float).T
    coef, *_ = np.linalg.lstsq(M, s, rcond=None)
    misfit = np.sqrt(np.mean((M @ coef - s) ** 2, axis=0))
    return (coef[1::2] + 1j * coef[2::2]).T, misfit


def signal_phasor(tail: Symbol, Z: np.ndarray, misfit: np.ndarray, q: float, k: int) -> tuple[complex, float]:
    """The tail signal's phasor at wavenumber ``q`` (the ``k``-th) from the strains' phasors through
    the signal's symbol at ``q`` (the simulator's ``tail_signal`` and ``tail_to_v``), and its misfit."""
    T = np.asarray(np.broadcast_to(tail(np.array([q])), (Z.shape[0], 1)))[:, 0]
    return complex(np.sum(T * Z[:, k])), float(np.sqrt(np.sum(np.abs(T) ** 2 * misfit**2)))


@dataclass(frozen=True)
class Tail:
    """The one-sided tail at one wavenumber: ``amplitude`` (unsigned, of the tail signal), ``signed``
    (its sign by the orientation of the family's line, see :func:`one_sided`), ``phase`` (of the
    smallest symmetric member's tail ahead of the core, at its centre), the three members' ``spread``
    of the estimate, ``floor``, ``resolved``."""

    wavenumber: float
    amplitude: float
    signed: float
    phase: float
    spread: float
    floor: float
    resolved: bool


def free_direction(system: AdvanceDelay, tail: Symbol, q: float) -> complex:
    """The tail-signal phasor of the even homogeneous solution of the rest state at wavenumber ``q``
    (``r_j = Re(w_j e^{i q x})`` with ``w_j = conj(w_mirror[j])``), with its sign fixed by
    ``Re w_0 > 0``: the direction the family's line takes when the core does not scatter the tail."""
    M = system.linearised(np.array([q]))[..., 0]
    e = np.linalg.svd(M)[2][-1].conj()
    j = int(np.argmax(np.abs(e)))
    w = e * np.exp(0.5j * np.angle(np.conj(e[system.mirror[j]]) / e[j]))
    w *= np.sign(w[j].real) or 1.0
    T = np.asarray(np.broadcast_to(tail(np.array([q])), (system.size, 1)))[:, 0]
    return complex(np.sum(T * w))


def one_sided(Z: np.ndarray, floor: float, free: complex) -> tuple[float, float, float] | None:
    """From the tail phasors ``Z`` of three symmetric members at one wavenumber: the one-sided tail,
    twice the distance of their line from the origin, signed by the side of the line the origin lies
    on (the line's normal oriented by ``free``, :func:`free_direction`, turned by 90 degrees); the
    phase of the smallest member's phasor (the signed distance times the normal: independent of the
    orientation, it turns by pi where the tail goes through zero); the spread of the pairs'
    estimates. None where fewer than two pairs of members differ above ``floor`` (the line, and so
    the tail, is then below the floor).

    The sign alone also changes where the normal turns past 90 degrees from ``free`` (the core
    turns the tail's phase as eta changes): across a sweep, zeros are where neighbours' phases differ
    by more than pi/2, as for the simulations (reports.antiresonance)."""
    estimates, normals = [], []
    for i, j in ((0, 1), (0, 2), (1, 2)):
        d = Z[j] - Z[i]
        if abs(d) <= floor:
            continue
        normal = 1j * d / abs(d)
        normal *= np.sign((normal * np.conj(1j * free)).real) or 1.0
        estimates.append(float((Z[i] * np.conj(normal)).real))
        normals.append(normal)
    if len(estimates) < 2:
        return None
    est = 2 * np.array(estimates)
    signed = float(np.median(est))
    phase = float(np.angle(signed * normals[int(np.argmin(np.abs(est - signed)))]))
    return signed, phase, float(est.max() - est.min())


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


def same_decay(system: Callable[[float], AdvanceDelay], decay: float, speed: float) -> float:
    """The speed at which ``system(speed)``'s core decays at rate ``decay`` (bracketed from ``speed``)."""
    def f(s: float) -> float:
        try:
            return core_decay(system(s)) - decay
        except NoWaveError:  # subsonic: no decay at all
            return -decay
    lo, hi = speed, speed
    while f(hi) < 0:
        hi *= 1.05
    while f(lo) > 0:
        lo /= 1.05
    return brentq(f, lo, hi, xtol=1e-13 * speed)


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


def grid_for(h: float, length: float, dtype) -> Grid:
    N = int(math.ceil(length / h / 2)) * 2
    return Grid(N, length / N, dtype)


def centred(grid: Grid) -> np.ndarray:
    x = grid.x.astype(float)
    return np.where(x > grid.L / 2, x - grid.L, x)


def _resample(sol: Solution, grid: Grid) -> np.ndarray:
    """``sol``'s strains on another grid: trigonometric interpolation at each point's nearest image
    of the origin, zero past the old domain's half (where the core has decayed)."""
    old, x = sol.grid, centred(grid)
    coef = fourier_coefficients(sol.y.astype(float)) * series_weights(old.N)
    vals = (np.exp(1j * np.outer(x, old.kappa.astype(float))) @ coef.T).real.T
    return np.where(np.abs(x) <= old.L / 2, vals, 0.0)


def layout(problem: Problem, precision: str) -> tuple[list[float], float, float, float]:
    """Tail wavenumbers, the far field's start, grid step and base domain length for ``precision``:
    the far field starts where the core ``exp(-lambda |x|)`` has decayed past the working precision;
    ``TAIL_WAVELENGTHS`` of the slowest tail on each side; grid wavenumbers up to
    ``SPECTRAL_MARGIN`` times the fastest tail's."""
    eps = float(np.finfo(np.longdouble if precision == "long" else np.float64).eps)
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


def solve(problem: Problem, precision: str = "double") -> Nanopteron:
    """The one-sided nanopteron at ``problem.speed``: the eta = 0 core, three symmetric members on
    domains a third of the fastest tail's wavelength apart (the first reached by continuation in eta
    where Newton's method does not converge from the core directly), the one-sided tails from them."""
    t0 = time.perf_counter()
    dtype = np.longdouble if precision == "long" else np.float64
    tol = NEWTON_TOL * float(np.finfo(dtype).eps)
    q, start, h, base = layout(problem, precision)
    first = grid_for(h, base, dtype)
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
    tails = []
    for k, qk in enumerate(q):
        signals = [signal_phasor(problem.tail, m.Z, m.misfit, qk, k) for m in members]
        from_residual = max(signal_phasor(problem.tail, m.Z, m.correction[:, k], qk, k)[1] for m in members)
        floor = max(max(f for _, f in signals), RESIDUAL_MARGIN * from_residual)
        Zk = np.array([z for z, _ in signals])
        found = one_sided(Zk, floor, free_direction(problem.system, problem.tail, qk))
        if found is None:  # below the floor: the smallest member's tail bounds the line's distance
            tails.append(Tail(qk, 2 * float(np.min(np.abs(Zk))), float("nan"), float("nan"), 0.0, 2 * floor, False))
            continue
        signed, phase, spread = found
        total = max(2 * floor, spread)
        tails.append(Tail(qk, abs(signed), signed, phase, spread, total, abs(signed) > TAIL_OVER_MISFIT * total))
    return Nanopteron(problem.speed, tuple(tails), core_decay(problem.system), tuple(members), core,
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
            core = effective_core(first, first.loaded_speed(), grids[0], min(start, 0.3 * grids[0].L), tol)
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


def lift_core(problem: Problem, col: Collocation, core: np.ndarray) -> np.ndarray:
    """The finite-eta strains of the eta = 0 wave on ``col``'s grid."""
    op = Spectral(col.grid)
    return op.filtered(core[0], np.asarray(np.broadcast_to(problem.lift(op.kappa), (col.system.size, op.kappa.size))))


def profile_table(sol: Nanopteron) -> tuple[str, np.ndarray]:
    """CSV header and columns of a solution's profile, sorted by ``x`` (centred on the core): each
    strain of the symmetric member whose tail is smallest (its far field holds that member's
    two-sided tail) and the eta = 0 core's heavy strain on the same grid."""
    member = min(sol.members, key=lambda m: float(np.max(np.abs(m.Z))) if m.Z.size else 0.0)
    x = centred(member.grid)
    order = np.argsort(x)
    core = _resample(sol.core, member.grid)[0]
    cols = [x] + [row.astype(float) for row in member.y] + [core]
    names = ["x"] + [f"r{j + 1}" for j in range(member.y.shape[0])] + ["r_eta0"]
    return ",".join(names), np.stack(cols, axis=1)[order]
