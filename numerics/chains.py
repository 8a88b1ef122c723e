"""Force kernels of the chains, written once and shared by every integrator.

The state is an array ``x`` of shape ``(..., 2, M)``: the two species on a periodic chain of ``M``
cells (any leading batch dimensions). A kernel returns the accelerations, same shape. Contact is
``[.]_+^alpha``: a bond that opens carries no force, never a NaN.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def contact(compression: np.ndarray, alpha: float) -> np.ndarray:
    """Hertzian contact force ``[compression]_+^alpha`` (1:gov1): zero, not NaN, once contact is lost."""
    return np.maximum(compression, 0.0) ** alpha


@dataclass(frozen=True)
class Woodpile:
    """Woodpile chain (1:gov1)-(1:gov2) with precompression ``delta``, spring ``k``, mass ratio ``eta^2``."""

    alpha: float
    delta: float
    k: float
    eta: float

    def relative(self, x: np.ndarray) -> np.ndarray:
        """Accelerations in relative coordinates ``r1 = u(n+1) - u(n)``, ``r2 = v(n+1) - v(n)``.

        ``r1'' = 2 F(delta - r1_n) - F(delta - r1_{n-1}) - F(delta - r1_{n+1}) - k (r1 - r2)``,
        ``eta^2 r2'' = k (r1 - r2)`` (the equations below e:window).
        """
        r1, r2 = x[..., 0, :], x[..., 1, :]
        f = contact(self.delta - r1, self.alpha)
        spring = self.k * (r1 - r2)
        a1 = 2.0 * f - np.roll(f, 1, axis=-1) - np.roll(f, -1, axis=-1) - spring
        return np.stack([a1, spring / self.eta**2], axis=-2)

    def absolute(self, x: np.ndarray, twist: float = 0.0) -> np.ndarray:
        """Accelerations of the displacements ``u``, ``v`` themselves (1:gov1)-(1:gov2).

        Periodic with ``u(n + M) = u(n) + twist`` (the net strain the relative coordinates allow).
        """
        uu, vv = x[..., 0, :], x[..., 1, :]
        r1 = np.roll(uu, -1, axis=-1) - uu
        r1[..., -1] += twist
        f = contact(self.delta - r1, self.alpha)  # force in bond (n, n+1)
        spring = self.k * (uu - vv)
        a1 = np.roll(f, 1, axis=-1) - f - spring
        return np.stack([a1, spring / self.eta**2], axis=-2)

    def energy_absolute(self, x: np.ndarray, p: np.ndarray, twist: float = 0.0) -> float:
        """Total energy of the absolute-coordinate chain (potential of e:potential with c = 1/(alpha+1))."""
        uu, vv = x[..., 0, :], x[..., 1, :]
        r1 = np.roll(uu, -1, axis=-1) - uu
        r1[..., -1] += twist
        kinetic = 0.5 * np.sum(p[..., 0, :] ** 2 + self.eta**2 * p[..., 1, :] ** 2, axis=-1)
        contact_pot = np.sum(np.maximum(self.delta - r1, 0.0) ** (self.alpha + 1), axis=-1) / (self.alpha + 1)
        return kinetic + contact_pot + 0.5 * self.k * np.sum((uu - vv) ** 2, axis=-1)

    def fastest_frequency(self, max_compression: float) -> float:
        """Upper bound on the linear frequencies at the largest compression in the chain.

        Bond stiffness ``alpha (delta + |r|)^(alpha-1)`` gives at most ``4 K`` for the heavy chain;
        adding the resonator spring bounds the spectrum by Gershgorin's theorem.
        """
        stiff = self.alpha * (self.delta + max_compression) ** (self.alpha - 1)
        return float(np.sqrt(4 * stiff + 2 * self.k + self.k / self.eta**2 + self.k))
