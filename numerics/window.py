"""The moving window (e:window) that keeps the far field from wrapping round the periodic domain."""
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
