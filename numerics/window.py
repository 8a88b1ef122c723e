"""The moving window (e:window) that keeps the far field from wrapping round the periodic domain.

The window multiplies the state once a sample interval (``SimulationConfig.sample_dt``), at the end
of each span the schemes advance, not at every time step as in the paper (s:woodnum): applied every
step, the damping it does in its ramp per unit time grows with the number of steps, so a time-step
refinement changes the absorber with the scheme and converges to no one problem. Once a sample, every
scheme and every step solves the same windowed problem (and DOP853's adaptive steps no longer differ
from the fixed-step schemes in how often they are windowed).
"""
from __future__ import annotations

import numpy as np


def window(K: np.ndarray, M: int) -> np.ndarray:
    """``W(K)``: 1 for ``|K| <= 5M/16``, a linear ramp to 0 by ``|K| = 7M/16``, then 0 (e:window)."""
    a = np.abs(K)
    ramp = 1.0 - (8.0 / M) * (a - 5 * M / 16)
    return np.clip(np.where(a <= 5 * M / 16, 1.0, ramp), 0.0, 1.0)


def window_at(n_max: float, M: int, sites: np.ndarray) -> np.ndarray:
    """Window at particle positions ``sites`` of a domain of ``M`` particles, centred ``M/8`` behind
    the pulse maximum ``n_max`` (e:window); distances are periodic, so it follows the pulse round."""
    K = (sites - n_max + M / 8 + M / 2) % M - M / 2
    return window(K, M)


class MovingWindow:
    """``window_at`` for one run or a batch (``n_max`` a scalar or one per member), kept between steps.

    The pulse maximum sits on a bond midpoint ``j + 1/2`` and the sites are integers, so the window
    is a function of the integer ``(site - j) mod M``: it is tabulated once, and each step only
    looks its entries up, for the members whose maximum has moved to another bond."""

    def __init__(self, M: int, sites: np.ndarray) -> None:
        self.M, self.sites = M, sites.astype(int)
        self.table = window_at(0.5, M, np.arange(M, dtype=float))  # offsets d = site - j, j = 0
        self.at: np.ndarray | None = None
        self.w: np.ndarray | None = None

    def _lookup(self, n_max: np.ndarray) -> np.ndarray:
        j = np.floor(n_max).astype(int)
        if np.any(n_max - j != 0.5):
            return window_at(n_max[..., None], self.M, self._rows(n_max))  # off a bond midpoint: direct
        return self.table[(self._rows(n_max) - j[..., None]) % self.M]

    def _rows(self, n_max: np.ndarray) -> np.ndarray:
        """The sites shaped ``(2, ..., M)`` to broadcast against one ``n_max`` per member (chains' layout)."""
        return self.sites.reshape(2, *(1,) * n_max.ndim, self.sites.shape[-1])

    def __call__(self, n_max: float | np.ndarray) -> np.ndarray:
        if np.ndim(n_max) == 0 and self.w is not None and self.at.ndim == 0 and n_max == self.at:
            return self.w  # one run, the pulse on the same bond: most steps, so no array work
        n_max = np.asarray(n_max, float)
        if self.at is None or self.at.shape != n_max.shape:
            self.at, self.w = n_max.copy(), self._lookup(n_max)
            return self.w
        moved = self.at != n_max
        if moved.any():
            if n_max.ndim == 0:
                self.w = self._lookup(n_max)
            else:
                self.w[:, moved] = self._lookup(n_max[moved])
            self.at = n_max.copy()
        return self.w
