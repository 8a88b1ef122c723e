"""The Fourier series of samples (numerics/spectral.py): shifts exact on every mode a grid holds,
and the solver's grids of fast transform lengths."""
from __future__ import annotations

import numpy as np
import pytest

from nanoptera.numerics.collocation import grid_for
from nanoptera.numerics.spectral import Grid, Spectral, fast_length


@pytest.mark.parametrize("N", [8, 9])
def test_shift_is_exact_on_every_mode(N):
    """``f(x + d)`` of a trigonometric polynomial equals the polynomial shifted, to round-off, the
    Nyquist mode of an even grid included: the grid holds it as ``cos(pi x / h)`` (a sine of it
    vanishes on the grid), and it shifts as that cosine."""
    grid = Grid(N, 0.5)
    op, x, d = Spectral(grid), grid.x, 0.3 * grid.h
    modes = range(N // 2 + 1)

    def f(at):
        return sum(np.cos(2 * np.pi * m * at / grid.L) if 2 * m == N else
                   np.cos(2 * np.pi * m * at / grid.L) + np.sin(2 * np.pi * m * at / grid.L + m) for m in modes)

    nyquist = np.cos(np.pi * x / grid.h)
    assert np.max(np.abs(op.shift(f(x), d) - f(x + d))) < 1e-13  # a few ulp of the sum's N terms
    if N % 2 == 0:
        assert np.max(np.abs(op.shift(nyquist, d) - nyquist * np.cos(np.pi * d / grid.h))) < 1e-15


def test_grids_have_fast_transform_lengths():
    """Every solver grid's length is the smallest even 7-smooth number at or above what its step asks
    (checked against a brute-force factorisation), so no transform takes a large prime's pass."""
    def factors(n: int) -> set[int]:
        return {p for p in range(2, n + 1) if n % p == 0 and all(p % d for d in range(2, p))}

    smooth = [n for n in range(2, 2100, 2) if factors(n) <= {2, 3, 5, 7}]
    for n in range(1, 2000):
        assert fast_length(n) == next(m for m in smooth if m >= n)
    assert grid_for(0.1, 67.8, np.float64).N == 686  # 678 = 2 3 113 points asked


def test_band_level_reads_the_decay_of_an_analytic_spectrum():
    """sech x has the Fourier transform pi sech(pi q / 2), poles at x = +-i pi/2: on a grid that
    resolves it the band level is that transform's ratio at the band's first wavenumber to its
    value at 0, and the decay rate is pi/2 (the half-width of its strip of analyticity)."""
    from nanoptera.numerics.spectral import band_level, wavenumbers

    h, N = 0.25, 320  # q up to 4 pi: the band's coefficients ~1e-7 of the largest, far above round-off
    x = (np.arange(N) - N // 2) * h
    level, rate = band_level(1 / np.cosh(x), h, 0.75)
    q = wavenumbers(N, h)[int(0.75 * (N // 2 + 1))]
    # the discrete coefficient at q is the transform's plus its alias at 8 pi - q, exp(-pi (4 pi - q))
    # of it (5e-5 at the band's first q = 3 pi); the domain's truncation, sech 40, is far under that
    assert abs(level / (1 / np.cosh(np.pi * q / 2)) - 1) < 1e-4
    assert abs(rate - np.pi / 2) < 1e-4  # the ratio of two coefficients: pi/2 up to their aliases'
