"""Force kernels of the chains, written once and shared by every integrator.

A chain's state is an array ``x`` of shape ``(2, ..., C)``: two rows of ``C`` cells on a periodic
domain, with any batch dimensions between, so that each row ``x[0]``, ``x[1]`` is one contiguous
block (an elementwise pass over a strided row costs ~2x more). A kernel returns the accelerations,
same shape. Contact is ``[.]_+^alpha``: a bond that opens carries no force, never a NaN. Each chain
also says where its entries sit on the particle index (for the window and the pulse frame), which
bond strains locate the pulse, and which signal carries the light particles' tail.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np

from nanoptera.errors import ParameterError

from .lawprogram import LawProgram

Profile = Callable[[np.ndarray], np.ndarray]


HALF_INTEGER_MAX = 8  # contact exponents m/2 up to this are evaluated by products and one sqrt


def half_integer(alpha: float) -> tuple[int, int] | None:
    """``(whole, half)`` with ``alpha = whole + half/2``, for the exponents :func:`contact` evaluates
    by products and one square root (``m/2`` up to ``HALF_INTEGER_MAX``); None for any other."""
    twice = 2.0 * float(alpha)
    if twice != round(twice) or not 1 <= twice <= 2 * HALF_INTEGER_MAX:
        return None
    return divmod(int(round(twice)), 2)


def contact(compression: np.ndarray, alpha: float) -> np.ndarray:
    """Hertzian contact force ``[compression]_+^alpha`` (1:gov1): zero, not NaN, once contact is lost.

    For a half-integer or integer ``alpha`` (the Hertzian 3/2, the woodpile's 5/2, ...) the power is
    a product of the base with one square root, about 3x cheaper than ``np.power`` and equal to it
    to a few ulp (tests/test_numerics_woodpile.py); other exponents use ``np.power``.
    """
    c = np.maximum(compression, 0.0)
    split = half_integer(alpha)
    if split is None:
        return c ** alpha
    whole, half = split
    out = np.sqrt(c) if half else np.ones_like(c)
    for _ in range(whole):
        out *= c
    return out


@lru_cache(maxsize=16)
def bond_midpoints(bonds: int) -> np.ndarray:
    """``j + 1/2`` for ``j < bonds`` (read-only): where the strains sit, built once per domain, not per step."""
    out = np.arange(bonds) + 0.5
    out.flags.writeable = False
    return out


def neighbour_difference(f: np.ndarray, weight: float | np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``weight f_n - f_{n-1} - f_{n+1}`` on the periodic last axis, without ``np.roll``'s copies
    (into ``out`` when given)."""
    out = np.multiply(f, weight, out=out)
    out[..., 1:] -= f[..., :-1]
    out[..., :1] -= f[..., -1:]
    out[..., :-1] -= f[..., 1:]
    out[..., -1:] -= f[..., :1]
    return out


def shifted_difference(a: np.ndarray, b: np.ndarray, shift: int) -> np.ndarray:
    """``a_n - b_{n - shift}`` (periodic, ``shift`` = +1 or -1) on the last axis, without a roll."""
    out = a.copy()
    if shift == 1:
        out[..., 1:] -= b[..., :-1]
        out[..., :1] -= b[..., -1:]
    else:
        out[..., :-1] -= b[..., 1:]
        out[..., -1:] -= b[..., :1]
    return out


def from_start(y: np.ndarray) -> np.ndarray:
    """The values a row of differences ``y`` (last axis) adds up to, from 0 at the first entry: the
    displacements (velocities) of particles from their bonds' strains (strain rates)."""
    return np.concatenate([np.zeros((*y.shape[:-1], 1)), np.cumsum(y, axis=-1)[..., :-1]], axis=-1)


@dataclass(frozen=True)
class Law:
    """A generated force law (derive.numeric.model_functions, bound to its parameters), in place of
    the Hertzian contact: ``force(r)`` a bond's compressive force ``-T(r)`` at strain ``r``,
    ``stiffness(r) = T'(r)``, ``potential(r)`` with ``potential' = T - T(0)``; ``lattice``: the family's
    chain in :data:`LATTICES` (``woodpile``: the resonator family, ``diatomic``: the period-two one).
    The simulator works with compression pulses: a law whose solitary waves are extensions is handed
    mirrored (``u -> -u``, ``T(r) -> -T(-r)``)."""

    force: Callable[[np.ndarray], np.ndarray]
    stiffness: Callable[[np.ndarray], np.ndarray]
    potential: Callable[[np.ndarray], np.ndarray]
    lattice: str
    program: LawProgram | None = None  # ``force`` as the compiled kernels run it (numerics.lawprogram)
    why: str = "none was made"  # why there is no program


class Bonds:
    """What both families' bonds share: the force of a bond at its strain, the Hertzian contact
    ``[delta - r]_+^alpha`` (1:gov1) unless a generated :class:`Law` is given, its stiffness at the
    largest compression and its potential energy; where a contact opens (``delta``, never for a law)."""

    alpha: float
    delta: float
    law: Law | None

    def compression(self, r: np.ndarray) -> np.ndarray:
        """The compressive force of bonds at strains ``r``."""
        return contact(self.delta - r, self.alpha) if self.law is None else self.law.force(r)

    def stiffest(self, max_compression: float) -> float:
        """``|T'|`` at the largest compression: the bonds' stiffness there."""
        if self.law is None:
            return self.alpha * (self.delta + max_compression) ** (self.alpha - 1)
        return float(self.law.stiffness(-max_compression))

    def bond_energy(self, r: np.ndarray) -> np.ndarray:
        """The potential energy of bonds at strains ``r`` (e:potential with c = 1/(alpha+1) for the contact)."""
        if self.law is None:
            return np.maximum(self.delta - r, 0.0) ** (self.alpha + 1) / (self.alpha + 1)
        return self.law.potential(r)

    def excess_energy(self, r: np.ndarray) -> np.ndarray:
        """The potential energy of bonds at strains ``r`` above its tangent at rest, ``W(r) - W(0) -
        W'(0) r`` (``W'(0) = -delta^alpha`` for the contact; a law's potential is already so): what
        the chain conserves less ``T(0)`` times the total strain, itself conserved, so that a small
        wave's share is quadratic in its amplitude."""
        if self.law is None:
            return self.bond_energy(r) - self.bond_energy(np.zeros_like(r)) + self.delta**self.alpha * r
        return self.law.potential(r)

    @property
    def opening(self) -> float:
        """The strain past which a bond carries no force: ``delta`` for the contact, none for a law."""
        return self.delta if self.law is None else np.inf


@dataclass(frozen=True)
class Woodpile(Bonds):
    """Woodpile chain (1:gov1)-(1:gov2): precompression ``delta``, spring ``k``, mass ratio ``eta^2``.

    Rows: ``r1 = u(n+1) - u(n)`` and ``r2 = v(n+1) - v(n)``; ``M`` cells, each a heavy particle with
    its resonator, at index ``n``.
    """

    alpha: float
    delta: float
    k: float
    eta: float
    law: Law | None = None

    name = "woodpile"
    kernel_code = 0  # the chain a compiled span integrates (numerics._kernels.force)

    @classmethod
    def of(cls, alpha: float, delta: float, eta: float, k: float, law: Law | None = None) -> "Woodpile":
        """The chain of a configuration's parameters (:meth:`numerics.simulate.SimulationConfig.lattice`)."""
        return cls(alpha, delta, k, eta, law)

    def cells(self, M: int) -> int:
        return M

    def relative(self, x: np.ndarray) -> np.ndarray:
        """``r1'' = 2 F(delta - r1_n) - F(delta - r1_{n-1}) - F(delta - r1_{n+1}) - k (r1 - r2)``,
        ``eta^2 r2'' = k (r1 - r2)`` (the equations below e:window)."""
        r1, r2 = x[0], x[1]
        out = np.empty_like(x)
        spring = np.subtract(r1, r2, out=out[1])
        spring *= self.k
        neighbour_difference(self.compression(r1), 2.0, out=out[0])
        out[0] -= spring
        spring /= self.eta**2
        return out

    def contact_accel(self, x: np.ndarray) -> np.ndarray:
        """:meth:`relative` without the resonator springs: the contact forces alone (on ``r1``)."""
        out = np.zeros_like(x)
        neighbour_difference(self.compression(x[0]), 2.0, out=out[0])
        return out

    def resonator_flow(self, x: np.ndarray, p: np.ndarray, h: float) -> None:
        """Exact flow over ``h``, in place, of the springs alone: ``r1'' = -k w``, ``eta^2 r2'' = k w``,
        ``w = r1 - r2``. The centre ``(r1 + eta^2 r2)/(1 + eta^2)`` moves freely and ``w`` rotates at
        ``Omega = sqrt(k (1 + eta^-2))``. The same equations hold for ``u``, ``v`` themselves."""
        m = self.eta**2
        omega = np.sqrt(self.k * (1.0 + 1.0 / m))
        cos, sin = np.cos(omega * h), np.sin(omega * h)
        s, ps = (x[0] + m * x[1]) / (1 + m), (p[0] + m * p[1]) / (1 + m)
        w, pw = x[0] - x[1], p[0] - p[1]
        s = s + h * ps
        w, pw = cos * w + (sin / omega) * pw, cos * pw - (omega * sin) * w
        x[0], x[1] = s + (m / (1 + m)) * w, s - w / (1 + m)
        p[0], p[1] = ps + (m / (1 + m)) * pw, ps - pw / (1 + m)

    def contact_frequency(self, max_compression: float) -> float:
        """Gershgorin bound on the contact part's linear frequencies (what the ``resonator``
        splittings must resolve; the springs are exact)."""
        return float(np.sqrt(4 * self.stiffest(max_compression)))

    def absolute(self, x: np.ndarray, twist: float = 0.0) -> np.ndarray:
        """Accelerations of ``u``, ``v`` themselves (1:gov1)-(1:gov2), ``u(n + M) = u(n) + twist``."""
        uu, vv = x[0], x[1]
        r1 = np.roll(uu, -1, axis=-1) - uu
        r1[..., -1] += twist
        f = self.compression(r1)  # force in bond (n, n+1)
        spring = self.k * (uu - vv)
        a1 = np.roll(f, 1, axis=-1) - f - spring
        return np.stack([a1, spring / self.eta**2])

    def energy_absolute(self, x: np.ndarray, p: np.ndarray, twist: float = 0.0) -> float:
        """Total energy of the absolute-coordinate chain (potential of e:potential with c = 1/(alpha+1))."""
        uu, vv = x[0], x[1]
        r1 = np.roll(uu, -1, axis=-1) - uu
        r1[..., -1] += twist
        kinetic = 0.5 * np.sum(p[0] ** 2 + self.eta**2 * p[1] ** 2, axis=-1)
        return kinetic + np.sum(self.bond_energy(r1), axis=-1) + 0.5 * self.k * np.sum((uu - vv) ** 2, axis=-1)

    def energy(self, r: np.ndarray, pr: np.ndarray) -> float:
        """The energy above rest (:meth:`excess_energy`) of the relative state ``(r, pr)`` of an open
        chain whose first cell is at rest, undisplaced (the chain ahead of a pulse)."""
        (u, v), (pu, pv) = from_start(r), from_start(pr)
        kinetic = 0.5 * np.sum(pu**2 + self.eta**2 * pv**2)
        return float(kinetic + np.sum(self.excess_energy(r[0])) + 0.5 * self.k * np.sum((u - v) ** 2))

    def bond_positions(self, M: int, x0: float) -> np.ndarray:
        """Where each row's strains sit, centred at ``x0``: both rows' at the bond midpoints ``n + 1/2``."""
        return np.stack([np.arange(M) + 0.5 - x0] * 2)

    def fastest_frequency(self, max_compression: float) -> float:
        """Gershgorin bound on the linear frequencies at the largest compression in the chain."""
        return float(np.sqrt(4 * self.stiffest(max_compression) + 3 * self.k + self.k / self.eta**2))

    def sites(self, M: int) -> np.ndarray:
        """Particle index of every entry: both rows at cell ``n``."""
        return np.stack([np.arange(M), np.arange(M)]).astype(float)

    def strain(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Heavy-chain bond strains ``r1`` at their bond midpoints ``n + 1/2``."""
        return bond_midpoints(x.shape[-1]), x[0]

    def initial_state(self, u0: Profile, du0: Profile, v0: Profile, dv0: Profile, c: float,
                      M: int, x0: float) -> tuple[np.ndarray, np.ndarray]:
        """Relative coordinates of the travelling wave ``u_0``, ``v_0`` centred at ``x0`` (1:u0, 1:v0)."""
        n = np.arange(M, dtype=float)
        rows = [(u0, du0), (v0, dv0)]
        x = np.stack([f(n + 1 - x0) - f(n - x0) for f, _ in rows])
        p = np.stack([-c * (df(n + 1 - x0) - df(n - x0)) for _, df in rows])
        return x, p

    def tail_signal(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``r2`` at its cells: the light particles' tail, in relative form."""
        return np.arange(x.shape[-1]).astype(float), x[1]

    def tail_to_v(self, q: float) -> float:
        """Amplitude of ``v`` per amplitude of ``r2 = v(n+1) - v(n)`` at wavenumber ``q``."""
        return 1.0 / (2 * abs(np.sin(q / 2)))



@dataclass(frozen=True)
class Diatomic(Bonds):
    """Diatomic chain (e:diatomic1)-(e:diatomic2), contact exponent ``alpha``, mass ratio ``eta^2``.

    Heavy particles on even sites, light on odd. Rows: ``r(2n) = v(2n+1) - u(2n)`` and
    ``r(2n+1) = u(2n+2) - v(2n+1)``; ``M`` particles make ``M/2`` cells.
    """

    alpha: float
    delta: float
    eta: float
    law: Law | None = None

    name = "diatomic"
    kernel_code = 1

    @classmethod
    def of(cls, alpha: float, delta: float, eta: float, k: float, law: Law | None = None) -> "Diatomic":
        """The chain of a configuration's parameters; ``k``, a woodpile's spring, is not one of them."""
        return cls(alpha, delta, eta, law)

    def cells(self, M: int) -> int:
        if M % 2:
            raise ParameterError("a diatomic chain needs an even number of sites")
        return M // 2

    def relative(self, x: np.ndarray) -> np.ndarray:
        """The relative-coordinate equations below e:diatomicamp:
        ``r(2n)'' = (1 + eta^-2) F(r(2n)) - F(r(2n-1)) - eta^-2 F(r(2n+1))``,
        ``r(2n+1)'' = (1 + eta^-2) F(r(2n+1)) - eta^-2 F(r(2n)) - F(r(2n+2))``, ``F(r) = [delta - r]_+^alpha``."""
        fe = self.compression(x[0])
        fo = self.compression(x[1])
        w = 1.0 / self.eta**2
        out = np.empty_like(x)
        out[0] = shifted_difference((1 + w) * fe, fo, 1)
        out[0] -= w * fo
        out[1] = shifted_difference((1 + w) * fo, fe, -1)
        out[1] -= w * fe
        return out

    def absolute(self, x: np.ndarray, twist: float = 0.0) -> np.ndarray:
        """Accelerations of ``u(2n)``, ``v(2n+1)`` themselves (e:diatomic1)-(e:diatomic2)."""
        uu, vv = x[0], x[1]
        unext = np.roll(uu, -1, axis=-1)
        unext[..., -1] += twist
        fe = self.compression(vv - uu)  # bond (2n, 2n+1)
        fo = self.compression(unext - vv)  # bond (2n+1, 2n+2)
        au = np.roll(fo, 1, axis=-1) - fe
        av = (fe - fo) / self.eta**2
        return np.stack([au, av])

    def energy_absolute(self, x: np.ndarray, p: np.ndarray, twist: float = 0.0) -> float:
        """Total energy of the absolute-coordinate chain whose accelerations are :meth:`absolute`:
        kinetic (light mass ``eta^2``) plus ``[delta - r]_+^(alpha+1)/(alpha+1)`` over both bonds."""
        uu, vv = x[0], x[1]
        unext = np.roll(uu, -1, axis=-1)
        unext[..., -1] += twist
        kinetic = 0.5 * np.sum(p[0] ** 2 + self.eta**2 * p[1] ** 2, axis=-1)
        bonds = self.bond_energy(vv - uu) + self.bond_energy(unext - vv)  # bonds (2n, 2n+1) and (2n+1, 2n+2)
        return kinetic + np.sum(bonds, axis=-1)

    def energy(self, r: np.ndarray, pr: np.ndarray) -> float:
        """The energy above rest (:meth:`excess_energy`) of the relative state ``(r, pr)`` of an open
        chain whose first particle is at rest, undisplaced (the chain ahead of a pulse)."""
        strains, rates = self.strain(r)[1], self.strain(pr)[1]
        p = from_start(rates)
        kinetic = 0.5 * np.sum(p[0::2] ** 2 + self.eta**2 * p[1::2] ** 2)
        return float(kinetic + np.sum(self.excess_energy(strains)))

    def bond_positions(self, M: int, x0: float) -> np.ndarray:
        """Where each row's strains sit, centred at ``x0``: ``2m + 1/2`` and ``2m + 3/2``."""
        m = 2.0 * np.arange(M // 2) - x0
        return np.stack([m + 0.5, m + 1.5])

    def fastest_frequency(self, max_compression: float) -> float:
        """Gershgorin bound on the linear frequencies at the largest compression."""
        return float(np.sqrt(2 * self.stiffest(max_compression) * (2 + 2 / self.eta**2)))

    def sites(self, M: int) -> np.ndarray:
        """Particle index of every entry: bond ``r(2n)`` at ``2n``, ``r(2n+1)`` at ``2n+1``."""
        m = np.arange(M // 2)
        return np.stack([2 * m, 2 * m + 1]).astype(float)

    def strain(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All bond strains in site order, at the bond midpoints ``j + 1/2``."""
        return bond_midpoints(2 * x.shape[-1]), np.stack([x[0], x[1]], axis=-1).reshape(*x.shape[1:-1], -1)

    def initial_state(self, u0: Profile, du0: Profile, v0: Profile, dv0: Profile, c: float,
                      M: int, x0: float) -> tuple[np.ndarray, np.ndarray]:
        """Relative coordinates of the leading order (e:leading) centred at ``x0``."""
        m = np.arange(M // 2, dtype=float)
        e, o, e2 = 2 * m - x0, 2 * m + 1 - x0, 2 * m + 2 - x0
        x = np.stack([v0(o) - u0(e), u0(e2) - v0(o)])
        p = -c * np.stack([dv0(o) - du0(e), du0(e2) - dv0(o)])
        return x, p

    def tail_signal(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``v(2n+1) - (u(2n) + u(2n+2))/2 = (r(2n) - r(2n+1))/2`` at the light sites: zero at leading
        order (e:diatomic22), so it isolates the light particles' oscillation."""
        return 2 * np.arange(x.shape[-1]) + 1.0, 0.5 * (x[0] - x[1])

    def tail_to_v(self, q: float) -> float:
        """The signal is the light displacement against its neighbours' mean: no conversion."""
        return 1.0


LATTICES: dict[str, type[Woodpile] | type[Diatomic]] = {c.name: c for c in (Woodpile, Diatomic)}  # by name
