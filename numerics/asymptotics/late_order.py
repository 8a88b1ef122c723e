"""The outer expansion's late-order terms at the core's centre, and those of simple poles: the
factorial-over-power growth of 2:ansatz read off an exact core."""
from __future__ import annotations

import math

import numpy as np

from .. import nanopteron
from ..spectral import fourier_coefficients, round_off_plateau, series_weights

LATE_PLATEAU = 1e3  # the late-order sums keep the wavenumbers whose coefficients stand 1e3 above round-off


def outer_terms(strain: np.ndarray, grid: nanopteron.Grid, ratio: nanopteron.Symbol, eta: float,
                orders: int) -> np.ndarray:
    """The outer expansion's late-order terms at the core's centre: the j-th order's term of the
    eliminated strain (the light strain of the woodpile, 2:govser2), ``sum_kappa r^(kappa)
    (ratio(kappa) / eta^2)^j`` for ``j = 1 .. orders``, from the kept strain's spectrum above its
    round-off plateau (whose high wavenumbers the large orders would otherwise amplify)."""
    coef = fourier_coefficients(strain)
    mag = np.abs(coef)
    keep = mag > LATE_PLATEAU * round_off_plateau(mag)
    per = np.asarray(np.broadcast_to(ratio(grid.kappa), coef.shape))[keep] / eta**2
    c = (coef * series_weights(grid.N))[keep]
    return np.array([float(np.sum(c * per**j).real) for j in range(1, orders + 1)])


def simple_pole_terms(pole: complex, scale: float, orders: int) -> np.ndarray:
    """The same terms for an even strain with simple poles of unit residue at ``pole`` (upper half
    plane, ``Re >= 0``) and its mirror images: the factorial-over-power growth of 2:ansatz with
    ``beta = 1`` (1:u0loc), ``scale`` the coefficient of ``kappa^2`` in ``ratio / eta^2`` (the late
    terms are ``(-scale d^2/dx^2)^j`` of the strain: ``(2j)! (-scale)^j`` over the poles' powers)."""
    poles = ((pole, 1.0), (-pole.conjugate(), -1.0), (pole.conjugate(), 1.0), (-pole, -1.0))
    return np.array([float((math.factorial(2 * j) * (-scale)**j * sum(s / (-p)**(2 * j + 1) for p, s in poles)).real)
                     for j in range(1, orders + 1)])
