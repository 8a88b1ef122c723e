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
(up to ~3x, measured against the solver). Where they are not (the diatomic chain, e:diatomic1: each light particle sits between two
contacts) the core is the eta = 0 wave at the mass-loaded speed, and the residue, linearised about
the rest state, misses the inner problem at the singularity, which is nonlinear (e:Lambda).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from . import nanopteron as tw

DERIVATIVE_STEP = 1e-6  # relative step of the central difference for L'(q): error ~1e-12 relative
MAX_ORDER = 24  # outer orders tried: past the optimal truncation N_opt = |chi| / (2 eta) (e:optimal_result) of
# the tails the solver resolves (|chi| / eta up to ~40)
PAST_OPTIMAL = 2  # orders whose differences grow in a row: the series is past its smallest term
# no prediction where the chosen order still changes the tail by more than 3% of it: what is left is up
# to ~3x the last change (the orders converge algebraically; tests/test_asymptotics), so 3% keeps the
# prediction's error within the 10% it is held to
UNCONVERGED = 0.03


@dataclass(frozen=True)
class Corrections:
    """The finite-eta corrections of the prediction, each switchable.

    ``outer``: the core from the outer expansion in eta^2, truncated where its orders stop converging
    (where the chain has one), else the eta = 0 core; ``loaded_speed``: the eta = 0 core at the speed of the eta = 0 wave
    as wide as the finite-eta one (``Problem.loaded_speed``), else at the wave's own speed;
    ``matched_wavenumber``: the transform at the resonance ``det L(q) = 0``, else at the formula's
    wavenumber (the residue's other factors stay at the resonance)."""

    outer: bool = True
    loaded_speed: bool = True
    matched_wavenumber: bool = True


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


def optimal_truncation(orders) -> tuple[int, list[complex], list[float]]:
    """From ``(order, residues)`` at successive orders: the order where successive orders' residues
    differ least (summed over the wavenumbers), its residues and that difference per wavenumber.
    It stops ``PAST_OPTIMAL`` orders after the differences start to grow."""
    best, previous, last_change, growing = None, None, math.inf, 0
    for order, values in orders:
        if previous is not None:
            diff = [abs(a - b) for a, b in zip(values, previous)]
            change = sum(diff)
            if best is None or change < best[3]:
                best = (order, values, diff, change)
            growing = growing + 1 if change > last_change else 0
            last_change = change
            if growing >= PAST_OPTIMAL:
                break
        previous = values
    if best is None:
        raise tw.SolverError("the outer expansion's core exists at fewer than two orders (Newton's method fails "
                             "past the first): the tail is not exponentially small here")
    return best[0], best[1], best[2]


class StokesPredictor:
    """The predicted one-sided tails of one wave (``problem``) with any choice of corrections, each
    core computed once however many choices ask for it: the wave's resonances, the loaded speed, the
    eta = 0 core at each speed and the outer expansion's orders at each transform wavenumber.
    ``formula_wavenumber`` is needed where the matched wavenumber is switched off; ``outer``, the
    chain's outer expansion, where it has one."""

    def __init__(self, problem: tw.Problem, formula_wavenumber: float | None = None, precision: str = "double",
                 outer: OuterSystem | None = None):
        self.problem, self.formula_wavenumber, self.precision, self.outer = problem, formula_wavenumber, precision, outer
        self.resonances = tw.tail_wavenumbers(problem.system, tw.WAVENUMBER_REACH)
        self._loaded: float | None = None
        self._cores: dict[float, Core] = {}
        self._outer: dict[tuple, tuple] = {}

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

    def tails(self, corrections: Corrections = Corrections()) -> list[StokesTail]:
        """The tail at every resonance: the residue of the response driven by the core's nonlinear
        remainder, with the corrections switched as ``corrections`` says."""
        if not corrections.matched_wavenumber and self.formula_wavenumber is None:
            raise ValueError("the formula's wavenumber is needed where the matched wavenumber is switched off")
        pairs = tuple((q, q if corrections.matched_wavenumber else float(self.formula_wavenumber))
                      for q in self.resonances)
        if corrections.outer and self.outer is not None:
            order, values, errors = self._truncated(pairs)
            worst = max(e / abs(v) for e, v in zip(errors, values))
            if not worst < UNCONVERGED:
                raise tw.SolverError(f"the outer expansion does not converge: its last orders change the tail by "
                                     f"{worst:.0%} (the tail is not exponentially small here)")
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
