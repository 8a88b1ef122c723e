"""The travelling-wave (advance-delay) systems the nanopteron solver is handed, and what their Fourier
symbols give before any solve: the tails' wavenumbers and the core's decay rate.

A chain's travelling wave solves ``A(kappa) r^ + B(kappa) G^ = 0`` in its strains ``r_j(x)``
(derive.travelling_wave; here as functions of ``kappa`` with the parameters bound). About the rest
state the symbol is ``A + B D``: its real zeros are where ``omega = c kappa`` meets a branch of the
linear chain (the tails' wavenumbers), its smallest zero on the imaginary axis is the solitary
core's decay rate, ``exp(-lambda |x|)``, and the speed at which that rate is a given one is how the
solver moves along a family of waves of one width.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from nanoptera.errors import NoWaveError, ParameterError

from .brent import brentq

Symbol = Callable[[np.ndarray], np.ndarray]  # kappa -> (rows, columns, len(kappa)) complex

MAX_DECAY = 20.0  # the fastest core decay a site the solver's grid resolves (its spacing is far below a site)


@dataclass(frozen=True)
class AdvanceDelay:
    """A travelling-wave system with its parameters bound: ``linear(kappa)`` is ``A`` (rows x strains),
    ``nonlinear(kappa)`` is ``B`` (rows x forces); force ``f`` is ``force(scale_f r_{strain_f})``
    (``T(0) - T(y)``, the model's force law), with derivative ``dforce``; ``contact``: the strain at
    which a bond of scale 1 opens (``delta`` for a Hertzian law, inf for one that never opens); ``mirror``: the strain reflection maps each onto."""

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
    with np.errstate(over="ignore", invalid="ignore"):  # cosh(lambda) overflows past ~700 a site: inf or NaN,
        vals = dispersion_determinant(system, 1j * grid).real  # where no sign change is read
    change = np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]
    if not change.size:
        return None
    f = lambda lam: float(dispersion_determinant(system, np.array([1j * lam]))[0].real)
    return brentq(f, grid[change[0]], grid[change[0] + 1], xtol=1e-14)


def same_decay(system: Callable[[float], AdvanceDelay], decay: float, speed: float) -> float:
    """The speed at which ``system(speed)``'s core decays at rate ``decay``: bracketed from ``speed``
    on the core's decay rate (:func:`core_decay`, the symbol's smallest root), then the speed within
    the bracket where ``det(A + B D)(i decay)`` vanishes, one determinant a trial. Where that
    determinant does not change sign across the bracket (a second root of the symbol crosses
    ``decay`` in it), the root of the decay rate itself."""
    def rate(s: float) -> float:
        try:
            return core_decay(system(s)) - decay
        except NoWaveError:  # subsonic: no decay at all
            return -decay

    def det(s: float) -> float:
        return float(dispersion_determinant(system(s), np.array([1j * decay]))[0].real)

    lo, hi = speed, speed
    while rate(hi) < 0:
        hi *= 1.05
    while rate(lo) > 0:
        lo /= 1.05
    return brentq(det if det(lo) * det(hi) < 0 else rate, lo, hi, xtol=1e-13 * speed)
