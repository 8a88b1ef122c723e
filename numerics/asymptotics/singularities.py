"""The core's nearest singularities off the real axis, where the late-order terms are born (2:ansatz):
by the decay of its spectrum (:func:`fourier_singularity`) and by rational approximation
(:func:`aaa_singularity`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nanoptera.errors import PredictionError

from ..spectral import round_off_plateau, wavenumbers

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
    kappa = wavenumbers(len(x), h)
    with np.errstate(divide="ignore"):
        U = Y / np.abs(2 * np.sin(kappa * spacing / 2))
    floor = round_off_plateau(U)
    good = np.nonzero((U > PLATEAU * floor) & (kappa > 0))[0]
    top = kappa[good.max()]
    start = kappa[np.nonzero((U < SPECTRUM_DROP * U[1]) & (kappa > 0))[0].min()]
    band = (kappa >= start) & (kappa <= top) & np.isfinite(U)
    A = np.column_stack([np.ones(band.sum()), np.log(kappa[band]), -kappa[band]])
    coef, *_ = np.linalg.lstsq(A, np.log(U[band]), rcond=None)
    residual = float(np.sqrt(np.mean((A @ coef - np.log(U[band])) ** 2)))
    return FourierSingularity(float(coef[2]), float(coef[1]), (float(start), float(top)), residual)


def _nearest_pole(x: np.ndarray, y: np.ndarray) -> complex:
    """The AAA approximant's pole nearest the real axis in the upper half plane (``Re >= 0``)."""
    from scipy.interpolate import AAA

    poles = AAA(x, y, rtol=1e-13).poles()
    upper = poles[(poles.imag > 1e-9) & (poles.real >= -1e-9)]
    if not upper.size:
        raise PredictionError("AAA found no pole in the upper half plane")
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
