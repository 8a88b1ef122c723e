"""Fourier series of sampled fields, and the parabolic refinement of a sampled peak.

A periodic field sampled on a uniform :class:`Grid` is its discrete Fourier series: shifts,
derivatives, antiderivatives and band limits are exact on it (multiplications of its spectrum by a
symbol of the wavenumber), and a finer grid interpolates it trigonometrically (zero-padding). Every
module of ``numerics`` that transforms samples does it through these functions; what a caller does
with a transform that is not one of these operations (the nanopteron solver's circulant kernels, the
continuation of a core off the real axis) stays with it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    """``N`` points ``x_l = l h`` on a periodic domain of length ``L = N h``, in precision ``dtype``."""

    N: int
    h: float
    dtype: type = np.float64

    @property
    def L(self) -> float:
        return self.N * self.h

    @property
    def x(self) -> np.ndarray:
        return np.arange(self.N, dtype=self.dtype) * self.dtype(self.h)

    @property
    def kappa(self) -> np.ndarray:
        return 2 * self.dtype(np.pi) * np.arange(self.N // 2 + 1, dtype=self.dtype) / self.dtype(self.L)


FAST_FACTORS = (2, 3, 5, 7)  # pocketfft's real transforms: radix passes for 2, 3, 4, 5; 7 by its generic pass


def fast_length(n: int) -> int:
    """The smallest even length ``>= n`` whose prime factors are all in ``FAST_FACTORS``. A prime
    factor ``p`` outside pocketfft's radix passes costs a generic pass of ``O(p)`` operations a
    point, so a length with a large one (678 = 2 3 113) costs ``O(p)`` where its smooth neighbours
    (686 = 2 7^3) cost a few operations a point a factor."""
    m = max(2, n + n % 2)
    while not _smooth(m):
        m += 2
    return m


def _smooth(n: int) -> bool:
    """Whether ``n``'s prime factors are all in ``FAST_FACTORS``."""
    for p in FAST_FACTORS:
        while n % p == 0:
            n //= p
    return n == 1


def wavenumbers(n: int, spacing: float, one_sided: bool = True) -> np.ndarray:
    """The angular wavenumbers (or frequencies) of an ``n``-point transform of samples ``spacing``
    apart: of ``np.fft.rfft`` (``one_sided``) or of ``np.fft.fft``."""
    return 2 * np.pi * (np.fft.rfftfreq(n, spacing) if one_sided else np.fft.fftfreq(n, spacing))


def fourier_coefficients(f: np.ndarray) -> np.ndarray:
    """The one-sided discrete Fourier coefficients of real samples (along the last axis), ``rfft / N``."""
    return np.fft.rfft(f, axis=-1) / np.shape(f)[-1]


def series_weights(N: int) -> np.ndarray:
    """The weights that make :func:`fourier_coefficients` the series ``f(x) = Re sum_k w_k c_k exp(i
    kappa_k x)`` of a real field: 2, except 1 for the mean and (``N`` even) the Nyquist mode."""
    weight = np.full(N // 2 + 1, 2.0)
    weight[0] = 1.0
    if N % 2 == 0:
        weight[-1] = 1.0
    return weight


def round_off_plateau(magnitudes: np.ndarray) -> float:
    """The level a one-sided spectrum's magnitudes settle to at round-off: their median over the top
    5% of wavenumbers (at least the last 4)."""
    return float(np.median(magnitudes[-max(magnitudes.size // 20, 4):]))


def band_level(f: np.ndarray, spacing: float, band: float) -> tuple[float, float]:
    """How far a grid resolves real samples ``f``: the largest magnitude of their spectrum over its
    wavenumbers from the fraction ``band`` of the last on, relative to the largest, and the rate
    (per unit wavenumber) at which the spectrum falls from the largest over its middle tenth to that,
    each at its own wavenumber (an analytic function's falls as ``exp(-a q)``, ``a`` the half-width of
    its strip of analyticity)."""
    s = np.abs(fourier_coefficients(f))
    s, q = s / s.max(), wavenumbers(f.size, spacing)
    last, mid, tenth = int(band * s.size), s.size // 2, s.size // 20
    i = last + int(np.argmax(s[last:]))
    j = mid - tenth + int(np.argmax(s[mid - tenth: mid + tenth + 1]))
    return float(s[i]), math.log(s[j] / s[i]) / (q[i] - q[j]) if s[i] > 0 else 0.0


class Spectral:
    """Exact operations on periodic samples on ``grid`` (along the last axis), each a multiplication
    of their spectrum by a symbol of the wavenumber, in double precision."""

    def __init__(self, grid: Grid):
        self.grid, self.N, self.kappa = grid, grid.N, grid.kappa.astype(float)

    def filtered(self, f: np.ndarray, symbol: np.ndarray) -> np.ndarray:
        """The samples whose spectrum is ``symbol`` (its values at ``kappa``) times ``f``'s."""
        return self.spectrum_filtered(np.fft.rfft(f, axis=-1), symbol)

    def spectrum_filtered(self, spectrum: np.ndarray, symbol: np.ndarray) -> np.ndarray:
        """:meth:`filtered` from ``f``'s :meth:`spectrum`."""
        return np.fft.irfft(symbol * spectrum, n=self.N, axis=-1)

    def spectrum(self, f: np.ndarray) -> np.ndarray:
        """The one-sided spectrum of real samples, for several :meth:`shifted` of one ``f``."""
        return np.fft.rfft(f, axis=-1)

    def shifted(self, spectrum: np.ndarray, d: float) -> np.ndarray:
        """``f(x + d)`` from ``f``'s :meth:`spectrum`: the spectrum times ``exp(i kappa d)``."""
        symbol = np.exp(1j * self.kappa * d)
        if self.N % 2 == 0:  # a real signal's Nyquist mode shifts as a cosine: its samples are real
            symbol[-1] = np.cos(self.kappa[-1] * d)
        return self.spectrum_filtered(spectrum, symbol)

    def shift(self, f: np.ndarray, d: float) -> np.ndarray:
        """``f(x + d)``."""
        return self.shifted(self.spectrum(f), d)

    def d2(self, f: np.ndarray) -> np.ndarray:
        """``f''``: the spectrum times ``-kappa^2``."""
        return self.filtered(f, -self.kappa**2)

    def antiderivative(self, f: np.ndarray) -> np.ndarray:
        """The zero-mean periodic antiderivative of a zero-mean real ``f``: the spectrum over ``i kappa``."""
        F = np.fft.rfft(f)
        F[1:] /= 1j * self.kappa[1:]
        F[0] = 0.0
        return np.fft.irfft(F, n=self.N)

    def at(self, f: np.ndarray, points: np.ndarray, derivative: bool = False) -> np.ndarray:
        """The trigonometric series of real samples ``f`` (along the last axis) evaluated at any
        ``points`` (``x`` on the grid's coordinate, periodic), or its derivative there."""
        coef = fourier_coefficients(np.asarray(f, float)) * series_weights(self.N)
        if derivative:
            coef = coef * (1j * self.kappa)
        return (np.exp(1j * np.outer(np.asarray(points, float), self.kappa)) @ coef.T).real.T

    def band_limited(self, f: np.ndarray, reach: float) -> np.ndarray:
        """``f`` with its Fourier content above wavenumber ``reach`` removed."""
        F = np.fft.rfft(f)
        F[self.kappa > reach] = 0.0
        return np.fft.irfft(F, n=self.N)

    def refined(self, fields: tuple[np.ndarray, ...], factor: int) -> tuple[np.ndarray, list[np.ndarray]]:
        """``fields`` interpolated trigonometrically (zero-padding their spectra) onto a grid
        ``factor`` times finer, centred on ``x = 0`` and sorted: its points and the fields on them.
        The Nyquist mode is dropped (its samples alias)."""
        M, L = self.N * factor, self.grid.L
        out = []
        for f in fields:
            F = np.fft.rfft(np.asarray(f, float))
            G = np.zeros(M // 2 + 1, complex)
            G[:F.size - 1] = F[:-1]
            out.append(np.fft.irfft(G, n=M) * factor)
        x = np.arange(M) * (L / M)
        x = np.where(x > L / 2, x - L, x)
        order = np.argsort(x)
        return x[order], [f[order] for f in out]


def vertex_offset(three: np.ndarray) -> np.ndarray:
    """Offset, in grid steps, of the vertex of the parabola through three equally spaced values
    along ``three``'s first axis (one parabola, or one a column); 0 where they lie on a line."""
    ym, y0, yp = three
    denom = ym - 2 * y0 + yp
    curved = denom != 0
    return np.where(curved, 0.5 * (ym - yp) / np.where(curved, denom, 1.0), 0.0)


def log_peak(values: np.ndarray, grid: np.ndarray) -> float:
    """Where a positive sampled peak on the uniform ``grid`` lies: the vertex of the parabola through
    the logarithms of its largest sample and its two neighbours (exact for a Gaussian line; the
    largest sample is taken off the ends)."""
    i = int(np.clip(np.argmax(values), 1, values.size - 2))
    return float(grid[i] + vertex_offset(np.log(values[i - 1: i + 2] + 1e-300)) * (grid[1] - grid[0]))
