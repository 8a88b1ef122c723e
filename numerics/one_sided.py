"""The one-sided tail from three symmetric members of the two-sided family.

On a periodic domain a symmetric wave has a two-sided tail, and which member of the two-sided family
a domain holds depends on its length: the tails of the family, as phasors ``Z`` of the tail signal
``Re(Z e^{i q x})`` ahead of the core, lie on a line ``Z = Z_p + gamma Z_e`` (``Z_e``: the even
solution of the equations linearised about the core, ``gamma`` set by the domain). The physical,
one-sided wave is the symmetric member whose tail is smallest (its phasor perpendicular to
``Z_e``), plus the odd homogeneous solution that cancels the tail ahead and doubles it behind: its
amplitude is twice the distance of that line from the origin (Boyd 1998, Weakly Nonlocal Solitary
Waves and Beyond-All-Orders Asymptotics, ch. 10; exact up to the core's reflection of the tail,
exponentially small, and to terms quadratic in the tail). Three members give the line and a check
of it (the spread of its three estimates). A tail's resolution floor is what of the far field a
sinusoid does not fit (round-off, the core's remnant, the domain's truncation of the spectrum), the
tail error the residual left by Newton's method leaves, and that spread.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from .advance_delay import AdvanceDelay, Symbol
from .collocation import Collocation
from .spectral import Grid

TAIL_OVER_MISFIT = 10.0  # a tail counts as resolved above 10x its floor (the floor is an rms misfit, not a bound)
# the residual's share of the floor: 10x the tail error it leaves (the next Newton correction's
# far-field tail), so a resolved tail is 100x above what the residual can move
RESIDUAL_MARGIN = 10.0


@dataclass(frozen=True)
class Solution:
    """A symmetric travelling wave on one domain: strains ``y`` (n, N), Newton iterations, the final
    residual (max norm, relative to the largest force term), each strain's far-field phasors ``Z``
    (strains x tail wavenumbers) and rms ``misfit`` (:func:`tail_phasors`), and the size of the
    tail's error from the residual (``correction``, strains x wavenumbers, :func:`residual_error`)."""

    grid: Grid
    y: np.ndarray
    iterations: int
    residual: float
    Z: np.ndarray
    misfit: np.ndarray
    correction: np.ndarray


@dataclass(frozen=True)
class Tail:
    """The one-sided tail at one wavenumber: ``amplitude`` (unsigned, of the tail signal), ``signed``
    (its sign by the orientation of the family's line, see :func:`one_sided`), ``phase`` (of the
    smallest symmetric member's tail ahead of the core, at its centre), the three members' ``spread``
    of the estimate, ``floor``, ``resolved``."""

    wavenumber: float
    amplitude: float
    signed: float
    phase: float
    spread: float
    floor: float
    resolved: bool


def residual_error(col: Collocation, y: np.ndarray, weight: np.ndarray, q: list[float], start: float) -> np.ndarray:
    """How far the residual left at ``y`` moves the tail: the next Newton correction (with the last
    matrix Newton's method factorised), fitted in the far field as the tail is: the size of its phasor
    per strain and wavenumber (strains x wavenumbers)."""
    r = col.residual(y)
    levels = np.tile(weight, col.system.size)
    rhs = np.concatenate([col.fold(r).astype(float), [float(levels @ y.reshape(-1).astype(float))]])
    lu = col.lu if col.lu is not None else lu_factor(col.matrix(y, weight))
    step = col.unfold(lu_solve(lu, -rhs)[:-1])
    return np.abs(tail_phasors(col, step, q, start)[0])


def tail_phasors(col: Collocation, y: np.ndarray, q: list[float], start: float) -> tuple[np.ndarray, np.ndarray]:
    """Least squares ``r_j ~ a_j + sum_k Re(Z_jk e^{i q_k x})`` of each strain over the far field
    ahead of the core, ``start <= x <= L/2``: the phasors ``Z`` (strains x wavenumbers) and each
    strain's rms misfit."""
    x = col.grid.x.astype(float)
    far = (x >= start) & (x <= col.grid.L / 2)
    cols = [np.ones(far.sum())]
    for qk in q:
        cols += [np.cos(qk * x[far]), -np.sin(qk * x[far])]
    M = np.stack(cols, axis=1)
    s = y[:, far].astype(float).T
    coef, *_ = np.linalg.lstsq(M, s, rcond=None)
    misfit = np.sqrt(np.mean((M @ coef - s) ** 2, axis=0))
    return (coef[1::2] + 1j * coef[2::2]).T, misfit


def signal_phasor(tail: Symbol, Z: np.ndarray, misfit: np.ndarray, q: float, k: int) -> tuple[complex, float]:
    """The tail signal's phasor at wavenumber ``q`` (the ``k``-th) from the strains' phasors through
    the signal's symbol at ``q`` (the simulator's ``tail_signal`` and ``tail_to_v``), and its misfit."""
    T = np.asarray(np.broadcast_to(tail(np.array([q])), (Z.shape[0], 1)))[:, 0]
    return complex(np.sum(T * Z[:, k])), float(np.sqrt(np.sum(np.abs(T) ** 2 * misfit**2)))


def free_direction(system: AdvanceDelay, tail: Symbol, q: float) -> complex:
    """The tail-signal phasor of the even homogeneous solution of the rest state at wavenumber ``q``
    (``r_j = Re(w_j e^{i q x})`` with ``w_j = conj(w_mirror[j])``), with its sign fixed by
    ``Re w_0 > 0``: the direction the family's line takes when the core does not scatter the tail."""
    M = system.linearised(np.array([q]))[..., 0]
    e = np.linalg.svd(M)[2][-1].conj()
    j = int(np.argmax(np.abs(e)))
    w = e * np.exp(0.5j * np.angle(np.conj(e[system.mirror[j]]) / e[j]))
    w *= np.sign(w[j].real) or 1.0
    T = np.asarray(np.broadcast_to(tail(np.array([q])), (system.size, 1)))[:, 0]
    return complex(np.sum(T * w))


def one_sided(Z: np.ndarray, floor: float, free: complex) -> tuple[float, float, float] | None:
    """From the tail phasors ``Z`` of three symmetric members at one wavenumber: the one-sided tail,
    twice the distance of their line from the origin, signed by the side of the line the origin lies
    on (the line's normal oriented by ``free``, :func:`free_direction`, turned by 90 degrees); the
    phase of the smallest member's phasor (the signed distance times the normal: independent of the
    orientation, it turns by pi where the tail goes through zero); the spread of the pairs'
    estimates. None where fewer than two pairs of members differ above ``floor`` (the line, and so
    the tail, is then below the floor).

    The sign alone also changes where the normal turns past 90 degrees from ``free`` (the core
    turns the tail's phase as eta changes): across a sweep, zeros are where neighbours' phases differ
    by more than pi/2, as for the simulations (reports.antiresonance)."""
    estimates, normals = [], []
    for i, j in ((0, 1), (0, 2), (1, 2)):
        d = Z[j] - Z[i]
        if abs(d) <= floor:
            continue
        normal = 1j * d / abs(d)
        normal *= np.sign((normal * np.conj(1j * free)).real) or 1.0
        estimates.append(float((Z[i] * np.conj(normal)).real))
        normals.append(normal)
    if len(estimates) < 2:
        return None
    est = 2 * np.array(estimates)
    signed = float(np.median(est))
    phase = float(np.angle(signed * normals[int(np.argmin(np.abs(est - signed)))]))
    return signed, phase, float(est.max() - est.min())


def one_sided_tails(system: AdvanceDelay, tail: Symbol, members: list[Solution], q: list[float]) -> tuple[Tail, ...]:
    """The one-sided tail at each wavenumber ``q`` from the members' phasors (:func:`one_sided_tail`)."""
    return tuple(one_sided_tail(system, tail, members, qk, k) for k, qk in enumerate(q))


def one_sided_tail(system: AdvanceDelay, tail: Symbol, members: list[Solution], q: float, k: int) -> Tail:
    """The one-sided tail at wavenumber ``q`` (the ``k``-th) from the members' tail-signal phasors
    (:func:`one_sided`), its floor the larger of their far-field misfit and ``RESIDUAL_MARGIN`` times
    the tail error their residual leaves; below the floor, the smallest member's tail bounds it."""
    signals = [signal_phasor(tail, m.Z, m.misfit, q, k) for m in members]
    from_residual = max(signal_phasor(tail, m.Z, m.correction[:, k], q, k)[1] for m in members)
    floor = max(max(f for _, f in signals), RESIDUAL_MARGIN * from_residual)
    Zk = np.array([z for z, _ in signals])
    found = one_sided(Zk, floor, free_direction(system, tail, q))
    if found is None:  # below the floor: the smallest member's tail bounds the line's distance
        return Tail(q, 2 * float(np.min(np.abs(Zk))), float("nan"), float("nan"), 0.0, 2 * floor, False)
    signed, phase, spread = found
    total = max(2 * floor, spread)
    return Tail(q, abs(signed), signed, phase, spread, total, abs(signed) > TAIL_OVER_MISFIT * total)
