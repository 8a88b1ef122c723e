"""The light particles' turning points on an exact core, and the tail they switch on.

Where a light particle sits between two contacts (e:diatomic2) its stiffness ``K`` follows the core's
compression, and vanishes where the heavy strain reaches the level at which the contacts open. On
the real axis that never happens, but the core continued into the complex plane reaches it at
turning points ``xi_*``. There the outer expansion's light offsets (2:govern2: ``v_1 = -F / K``,
``v_(j+1) = -c^2 v_j'' / K`` for the light response linearised about the outer motion) are
singular while the core is analytic, so the late-order terms are born there:

    v_j ~ Lambda Gamma(2j + beta) / (sqrt(chi') chi^(2j + beta)),    chi' = i sqrt(K) / c,

``chi`` measured from ``xi_*`` (e:chisquare's singulant, e:chiint's integral started at the turning
point instead of the KdV core's pole). Lambda comes from the inner problem at ``xi_*``
(derive.inner.TurningPointInner: ``Lambda = U (F / c^2) zeta^e chi^beta sqrt(chi')``), with the
branches continued from the real axis and ``chi^beta`` real on the Stokes line. Across that line
(``Im chi = 0``, crossed from ahead of the wave, where ``arg chi > 0``, to behind it) the Borel sum of
``sum_j eta^(2j) Gamma(2j + beta) / chi^(2j + beta)`` picks up ``-pi i eta^(-beta) e^(-chi / eta)``
(the pole of its Borel transform at ``chi / eta`` crossing the integration path from above), so
behind the wave the light offset carries

    w ~ -pi i Lambda eta^(-beta) e^(-chi / eta) / sqrt(chi') + c.c.

summed over the turning points and their mirror images. The core is known on the real axis by its
samples; it is continued by its Fourier series restricted to the wavenumbers resolved above the
round-off plateau (:class:`Continuation`), whose first dropped coefficient bounds the error.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from .brent import brentq
from .spectral import wavenumbers

RESOLVED = 1e3  # a coefficient is resolved where it stands 1e3 above the spectrum's round-off plateau
LAST_BAND = 0.9  # the continuation's error: what the resolved band's last tenth adds
HORNER_POINTS = 64  # from this many points on, Horner's rule (a numpy pass a term, over the points);
# below, one exponential a term and point in one vectorised pass, without the loop over terms
PATH_POINTS = 20001  # points on the path from the real axis to a turning point (branch tracking, Simpson)
LOCAL = 1e-3  # |xi - xi_*| where the inner problem's Lambda is read (its corrections are O(zeta))


@dataclass(frozen=True)
class Continuation:
    """A periodic function sampled on a uniform grid, continued off the real axis by its Fourier
    series restricted to the resolved wavenumbers (``coef`` at ``kappa``). What is dropped is
    estimated by what the last tenth of the resolved band adds (bounded without cancellation,
    ``sum |coef| exp(|kappa| |Im z|)`` over ``|kappa| > 0.9 max |kappa|``): as large as the dropped
    rest where the spectrum falls geometrically, and growing with the distance from the real axis as
    the series' own convergence fails."""

    coef: np.ndarray
    kappa: np.ndarray
    step: float  # the wavenumbers' spacing, 2 pi / L: each kappa a whole multiple of it

    @classmethod
    def of(cls, x: np.ndarray, f: np.ndarray) -> "Continuation":
        """From samples ``f`` at the uniform periodic grid ``x`` (any order); a long-double ``f`` is
        transformed in long double (a direct sum: numpy's FFT works in double)."""
        order = np.argsort(x)
        xs, fs = np.asarray(x)[order], np.asarray(f)[order]
        N = xs.size
        kappa = wavenumbers(N, float(xs[1] - xs[0]), one_sided=False)
        if fs.dtype == np.longdouble:  # the phases by index, exact in long double (not by the double x)
            n = np.arange(N)
            turn = 2 * np.longdouble(np.pi) / N * ((np.outer(n, n) % N).astype(np.longdouble))
            coef = (np.exp(-1j * turn) @ fs.astype(np.clongdouble)) / N
        else:
            coef = np.fft.fft(fs.astype(float)) / N
        coef = coef * np.exp(-1j * kappa * float(xs[0]))  # about x = 0 (the shift's rounding is relative)
        plateau = float(np.median(np.abs(coef[N // 2 - N // 20: N // 2 + N // 20])))
        keep = np.abs(coef) > RESOLVED * plateau
        return cls(coef[keep].astype(complex), kappa[keep], float(kappa[1]))

    def __call__(self, z, derivative: int = 0) -> np.ndarray:
        """The series (its ``derivative``-th derivative) at ``z``: term by term at a few points; at
        many (a path), by Horner's rule in ``w = exp(i step z)`` and ``1 / w`` (one exponential a
        point, not one a term)."""
        z = np.asarray(z, complex)
        coef = self.coef * (1j * self.kappa) ** derivative
        if z.size < HORNER_POINTS:
            return np.sum(coef * np.exp(1j * self.kappa * z[..., None]), axis=-1)
        k = np.rint(self.kappa / self.step).astype(int)
        w = np.exp(1j * self.step * z)
        ahead, behind = _dense(coef[k >= 0], k[k >= 0]), _dense(coef[k < 0], -k[k < 0])
        return _horner(ahead, w) + _horner(behind, 1 / w)  # behind[0] = 0: no kappa = 0 term twice

    def error(self, z) -> np.ndarray:
        band = np.abs(self.kappa) > LAST_BAND * np.max(np.abs(self.kappa))
        y = np.abs(np.asarray(z, complex).imag)
        return np.sum(np.abs(self.coef[band]) * np.exp(np.abs(self.kappa[band]) * y[..., None]), axis=-1)

    def reach(self, tolerance: float) -> float:
        """The largest ``|Im z|`` at which the error estimate stays below ``tolerance``."""
        if not self.error(0.0) < tolerance:
            return 0.0
        top = math.log(tolerance / float(self.error(0.0))) / float(LAST_BAND * np.max(np.abs(self.kappa)))
        return float(brentq(lambda y: float(self.error(1j * y)) - tolerance, 0.0, top))


def _dense(coef: np.ndarray, powers: np.ndarray) -> np.ndarray:
    """The coefficients of the polynomial ``sum coef w^powers`` (``powers`` >= 0), lowest first."""
    out = np.zeros(int(powers.max(initial=0)) + 1, complex)
    out[powers] = coef
    return out


def _horner(coef: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``sum_j coef[j] w^j`` by Horner's rule."""
    out = np.full(w.shape, coef[-1])
    for c in coef[-2::-1]:
        out = out * w + c
    return out


def level_crossings(f: Callable, df: Callable, level: float, box: tuple[float, float, float, float],
                    grid: int = 24, tol: float = 1e-12) -> list[complex]:
    """The points ``z`` in ``box`` (``Re`` from, to, ``Im`` from, to) where the analytic ``f(z) =
    level``, by Newton's method from a grid of starts, each once."""
    found: list[complex] = []
    for re in np.linspace(box[0], box[1], grid):
        for im in np.linspace(box[2], box[3], grid):
            z = complex(re, im)
            for _ in range(60):
                with np.errstate(all="ignore"):  # a start off in the far field diverges: it is dropped
                    step = complex((f(z) - level) / df(z))
                z -= step
                if not np.isfinite(z) or abs(step) < tol * max(1.0, abs(z)):
                    break
            inside = box[0] <= z.real <= box[1] and box[2] <= z.imag <= box[3]
            if np.isfinite(z) and inside and abs(f(z) - level) < 1e-9 * max(1.0, abs(level)) \
                    and all(abs(z - w) > 1e-6 for w in found):
                found.append(z)
    return sorted(found, key=lambda w: (w.imag, w.real))


def continued(values: np.ndarray, period: int) -> np.ndarray:
    """Principal-branch values of a power with ``period`` branches (``z^(1/period)`` and its powers),
    rotated by ``exp(2 pi i n / period)`` point by point to continue the first one continuously."""
    roots = np.exp(2j * np.pi * np.arange(period) / period)
    out = np.empty_like(values)
    prev = values[0]
    for i, v in enumerate(values):
        cand = v * roots
        prev = out[i] = cand[np.argmin(np.abs(cand - prev))]
    return out


@dataclass(frozen=True)
class TurningPoint:
    """One singular point ``location`` of the light response on a core (a turning point, where the
    light stiffness vanishes, or a branch point of its forcing): the singulant ``chi0`` from it to the
    core's centre (e:chiint started there), ``Lambda`` of its inner problem and the late-order
    ``beta``, ``sqrt_slope`` (``sqrt(chi')`` at the centre on the branch continued from the point),
    the forcing's singular part ``forcing`` at the point where Lambda is read, where its Stokes line
    meets the real axis (``stokes_crossing``) and the continuation's error estimate there."""

    location: complex
    chi0: complex
    Lambda: complex
    beta: float
    sqrt_slope: complex
    forcing: complex
    stokes_crossing: float
    continuation_error: float


class InnerConstants(Protocol):
    """What the inner problem at one kind of singular point hands the numerics (derive.generate.
    LocalInnerConstants): the branches of the stiffness ``K ~ zeta^gamma`` and of the forcing's
    singular part ``S ~ zeta^phi`` (the denominators of ``gamma`` and ``phi``), ``chi ~ zeta^p``, the
    late-order ``beta``, and ``power`` and ``universal`` ``U`` of ``Lambda = U (S / c^2) zeta^power
    chi^beta sqrt(chi')``."""

    branches: int
    forcing_branches: int
    p: float
    beta: float
    power: int
    universal: float


def turning_point(location: complex, stiffness: Callable, forcing: Callable, speed: float,
                  inner: InnerConstants, error: float = 0.0) -> TurningPoint:
    """:class:`TurningPoint` at ``location`` for the continued stiffness ``stiffness(z)`` and the
    forcing's singular part ``forcing(z)`` (principal branches; continued here along the straight path
    from the centre, where both are real)."""
    from scipy.integrate import simpson  # on use: slow to import

    u = np.linspace(1.0, 0.0, PATH_POINTS)
    path = location * (1 - u**4)  # dense near the point, where chi' ~ zeta^(gamma/2) is not smooth
    K = continued(np.asarray(stiffness(path), complex), inner.branches)
    sqrtK = continued(np.sqrt(K), 2)
    slope = 1j * sqrtK / speed  # chi' on the path
    sqrt_slope = continued(np.sqrt(slope), 2)
    dxi_du = -4 * u**3 * location
    chi0 = complex(simpson((slope * dxi_du)[::-1], x=u[::-1]))  # int from the point to 0 of chi'
    k = int(np.argmin(np.abs(np.abs(path - location) - LOCAL * abs(location))))
    zeta = path[k] - location
    chi_local = complex(simpson((slope * dxi_du)[k:][::-1], x=u[k:][::-1]))
    crossing = _stokes_crossing(stiffness, speed, chi0)
    log_chi = _log_on_stokes_line(chi_local, zeta, crossing - location, inner.p)
    S = continued(np.asarray(forcing(path[: k + 1]), complex), inner.forcing_branches)[k]
    Lam = inner.universal * S / speed**2 * zeta**inner.power * np.exp(inner.beta * log_chi) * sqrt_slope[k]
    return TurningPoint(location, chi0, complex(Lam), inner.beta, complex(sqrt_slope[0]), complex(S), crossing, error)


def _stokes_crossing(stiffness: Callable, speed: float, chi0: complex) -> float:
    """The real ``x`` where ``Im chi(x) = 0``: ``chi(x) = chi(0) + i int_0^x sqrt(K) / c``."""
    from scipy.integrate import simpson  # on use: slow to import

    phase = lambda x: float(simpson(np.sqrt(np.real(stiffness(np.linspace(0, x, 2001)))), x=np.linspace(0, x, 2001))) / speed
    return float(brentq(lambda x: chi0.imag + phase(x), -60.0, 60.0))


def _log_on_stokes_line(chi: complex, zeta: complex, toward: complex, p: float) -> complex:
    """``log chi`` at ``xi_* + zeta`` on the branch that is real on the Stokes line: the Stokes line
    leaves ``xi_*`` in the direction (nearest ``toward``, the real axis' crossing) where ``chi ~
    zeta^p`` is real and positive; turning from ``zeta`` to it adds ``p`` times the angle to ``arg chi``."""
    target = np.angle(toward / zeta)
    turns = [(-np.angle(chi) + 2 * math.pi * n) / p for n in range(-4, 5)]
    turn = min((t for t in turns if -math.pi < t <= math.pi), key=lambda t: abs(t - target))
    return math.log(abs(chi)) - 1j * p * turn


def far_field(points: list[TurningPoint], eta: float, speed: float, stiffness_inf: float) -> float:
    """The light offset's far-field amplitude behind the wave, signed as :func:`numerics.asymptotics.
    light_tail`'s (the coefficient of ``cos theta``, ``theta = int_0^x sqrt(K) / (eta c)``): twice
    the real part of ``-pi i Lambda eta^(-beta) e^(-chi0 / eta) / sqrt(chi'_inf)`` summed over the
    singular points in the upper half plane (the lower ones are their conjugates)."""
    slope_inf = 1j * math.sqrt(stiffness_inf) / speed
    total = 0j
    for tp in points:
        root = np.sqrt(slope_inf)
        root = root if abs(root - tp.sqrt_slope) < abs(root + tp.sqrt_slope) else -root
        total += -math.pi * 1j * tp.Lambda * eta**-tp.beta * np.exp(-tp.chi0 / eta) / root
    return float(2 * total.real)


def light_forcing(heavy: Callable, mean: tuple[tuple[float, float], ...], spacing: float,
                  strain: Callable, z: np.ndarray) -> np.ndarray:
    """``c^2 V_0''(z)`` off the real axis: the heavy accelerations ``heavy(r0, 0, r1, 0)`` (a
    LightSystem's, at ``w = 0``) of the continued ``strain`` at the light sites, averaged as the eta = 0
    light position ``V_0 = sum_j mean_j U(z + shift_j)`` (e:diatomic22)."""
    z = np.asarray(z, complex)
    zero = np.zeros_like(z)
    accel = lambda p: heavy(strain(p), zero, strain(p + spacing), zero)  # c^2 U''(p + h/2)
    return sum(weight * accel(z + shift - spacing / 2) for weight, shift in mean)


class LightSingularities(Protocol):
    """The inner problems of the light response's singular points (derive.generate.
    TurningPointConstants): at the stiffness's zero (``turning``), at the forcing's branch points
    (``branch``), and the heavy acceleration's singular part ``(h, phi)`` in each of its strains (``laws``)."""

    turning: InnerConstants
    branch: InnerConstants
    laws: tuple


def core_turning_points(x: np.ndarray, strain: np.ndarray, stiffness: Callable, heavy: Callable,
                        mean: tuple[tuple[float, float], ...], spacing: float, level: float, speed: float,
                        inner: LightSingularities, tolerance: float = 1e-3) -> list[TurningPoint]:
    """The singular points of the light response in the upper half plane on a core sampled as
    ``strain`` at ``x`` (mirror-symmetric: each found at ``Re >= 0`` with its image at ``-conj``), out
    to where the continuation's error reaches ``tolerance`` times the level, those whose Stokes jumps
    are largest (smallest ``Re chi0``) first: the turning points ``xi_*`` (``strain = level``) and the
    forcing's branch points, where a strain ``heavy`` reads at a shift from the light site reaches
    the level (``stiffness(r)``: the light stiffness ``-d light / d w`` at ``w = 0``; ``heavy``: the
    heavy accelerations)."""
    cont = Continuation.of(x, strain)
    reach = cont.reach(tolerance * abs(level))
    width = float(np.max(np.abs(x))) / 4
    roots = level_crossings(cont, lambda z: cont(z, 1), level, (0.0, width, 0.02 * reach, reach))
    roots += [-z.conjugate() for z in roots if z.real > 1e-9]
    K = lambda p: stiffness(cont(p))
    force = lambda p: light_forcing(heavy, mean, spacing, cont, p)
    points = [turning_point(z, K, force, speed, inner.turning, float(cont.error(z))) for z in roots]
    branches = {o: a for o, a in _forcing_branches(mean, spacing, inner.laws).items()
                if abs(a) > 1e-12}  # two strains at one shift with opposite laws cancel
    if 0.0 in branches:
        raise ArithmeticError("the forcing is singular at the turning point itself: no inner problem for that")
    phi = next((ph for h, ph in inner.laws if h != 0), 0.0)
    for z in roots:
        for offset, coef in branches.items():
            S = lambda p, o=offset, a=coef: a * np.power(level - cont(np.asarray(p, complex) + o) + 0j, phi)
            points.append(turning_point(z - offset, K, S, speed, inner.branch, float(cont.error(z))))
    return sorted(points, key=lambda tp: tp.chi0.real)


def _forcing_branches(mean: tuple[tuple[float, float], ...], spacing: float, laws: tuple) -> dict[float, float]:
    """The forcing's branch points as offsets ``o`` from a turning point (at ``xi_* - o`` the strain at
    ``z + o`` reaches the level) with their coefficients: ``c^2 V_0''(z) = sum_j mean_j
    heavy(r(z + s_j - h/2), 0, r(z + s_j + h/2), 0)``, each strain's singular part ``h (level - r)^phi``."""
    out: dict[float, float] = {}
    for weight, shift in mean:
        for (h, _), o in zip(laws, (shift - spacing / 2, shift + spacing / 2)):
            out[o] = out.get(o, 0.0) + weight * h
    return out


RESPONSE_RTOL = 1e-13  # DOP853's tolerance for the exact linear response (its tails reach ~1e-12 of the forcing)
TABLE_STEP = 0.005  # the real-axis tables' step: cubic-spline error ~1e-12 of the core's scale
RESPONSE_ATOL = 1e-20  # absolute: far under the tails the response is compared at (>= 1e-12 here)


@dataclass(frozen=True)
class LinearResponse:
    """The light offset's far field behind the wave from its linear response integrated exactly on a
    fixed core: ``w ~ cos_part cos theta + sin_part sin theta`` (``theta`` as :func:`far_field`'s;
    the wave's symmetry makes ``sin_part`` vanish, so its size is the integration's error)."""

    cos_part: float
    sin_part: float


def linear_response(stiffness: Callable, forcing: Callable, mass: float, speed: float, half_width: float) -> LinearResponse:
    """``mass (F + c^2 w'') + K w = 0`` (the light equation linearised about the outer offset, 2:govern2)
    integrated by DOP853 from ahead of the wave (``w = 0`` at ``x = half_width``) to behind it, ``K`` and
    ``F`` (``c^2 V_0''``) real on the real axis and tabulated there; the far field is fitted over the
    last three units behind. The independent check of :func:`far_field` on one core."""
    from scipy.integrate import cumulative_simpson, solve_ivp
    from scipy.interpolate import CubicSpline

    x = np.arange(-half_width, half_width + TABLE_STEP / 2, TABLE_STEP)
    K, F = CubicSpline(x, np.real(stiffness(x))), CubicSpline(x, np.real(forcing(x)))
    rhs = lambda s, y: [y[1], -(K(s) * y[0] / mass + F(s)) / speed**2]
    sol = solve_ivp(rhs, (x[-1], x[0]), [0.0, 0.0], method="DOP853", rtol=RESPONSE_RTOL, atol=RESPONSE_ATOL,
                    dense_output=True)
    if not sol.success:
        raise RuntimeError(f"the linear response did not integrate: {sol.message}")
    phase = cumulative_simpson(np.sqrt(K(x)), x=x, initial=0.0)
    phase = (phase - np.interp(0.0, x, phase)) / (speed * math.sqrt(mass))
    behind = x < x[0] + 3.0
    basis = np.column_stack([np.cos(phase[behind]), np.sin(phase[behind])])
    (cos_part, sin_part), *_ = np.linalg.lstsq(basis, sol.sol(x[behind])[0], rcond=None)
    return LinearResponse(float(cos_part), float(sin_part))
