"""Exponential asymptotics on the exact core: the tail the late-order terms switch on, built on the
exact eta = 0 solitary wave instead of the KdV leading order.

The travelling wave solves ``L(kappa) r^ = -B(kappa) N^`` (numerics.nanopteron's symbols): ``L = A +
B D`` is the rest state's linear symbol and ``N`` the forces' nonlinear remainder ``F(delta - s r) -
F(delta) + s F'(delta) r``. Its outer expansion in eta (the series of 2:govser1-2:govser2, whose
terms grow factorially, 2:ansatz) is the response away from the resonance ``det L(q) = 0``; the
Stokes jump it switches on across the core (3:Seq) is the residue of the response at the resonance,

    tail = 2 i T(q) rho (l^H (-B N^(q))) / (l^H L'(q) rho)

(``rho``, ``l``: the right and left null vectors of ``L(q)``, ``T`` the tail signal's symbol), with
``N`` evaluated on the core, the leading order of the outer expansion. For one light oscillator
driven by a core with a simple pole ``a / (xi - xi_0)`` (3:Seq, the formula's model in
numerics.driven) the residue is ``q`` times the core's transform ``2 pi a e^{-q Im xi_0}``: that is
e:woodpile_sn. On the lattice ``l^H B N^(q) = -l^H A r^(q)`` holds only for a core that solves the
eta = 0 equations exactly, so the residue is taken on the exact core (the KdV core, which does not,
would give a residue of its own truncation error). The finite-eta corrections: the residue at the
phase-matched ``q`` (where ``omega = c q`` meets the optical branch) and the core at the mass-loaded
speed, each switchable (:class:`Corrections`).

What it leaves out: the core's own O(eta^2) correction (u_1 of 2:govser1) and the core's scattering
of the tail; where the light particles' equation is nonlinear (the diatomic chain, e:diatomic1) the
inner problem at the singularity is nonlinear too, which a residue on the core does not capture.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import nanopteron as tw

DERIVATIVE_STEP = 1e-6  # relative step of the central difference for L'(q): error ~1e-12 relative


@dataclass(frozen=True)
class Corrections:
    """The finite-eta corrections of the prediction, each switchable.

    ``loaded_speed``: the core at the speed of the eta = 0 wave as wide as the finite-eta one (the
    light masses' loading, ``Problem.loaded_speed``), else at the wave's own speed;
    ``matched_wavenumber``: the transform at the resonance ``det L(q) = 0``, else at the formula's
    wavenumber (the residue's other factors stay at the resonance)."""

    loaded_speed: bool = True
    matched_wavenumber: bool = True


@dataclass(frozen=True)
class StokesTail:
    """The predicted one-sided tail at one resonant wavenumber: the tail signal's ``amplitude`` and
    complex ``phasor`` (``Re(phasor e^{i q x})`` behind the core, ``x`` from the core's centre), the
    wavenumber ``q``, the one the core's transform was taken at (``transform_q``), the core's speed."""

    amplitude: float
    phasor: complex
    q: float
    transform_q: float
    core_speed: float


def core_strains(problem: tw.Problem, speed: float, precision: str = "double") -> tuple[np.ndarray, np.ndarray, float]:
    """The finite-eta strains of the exact eta = 0 solitary wave at ``speed`` on the solver's grid
    (centred ``x``, strains (n, N), grid step): Newton as in the solver, lifted by the generated map
    (``Problem.lift``)."""
    dtype = np.longdouble if precision == "long" else np.float64
    _, start, h, length = tw.layout(problem, precision)
    grid = tw.grid_for(h, length, dtype)
    x = tw.centred(grid)
    tol = tw.NEWTON_TOL * float(np.finfo(dtype).eps)
    eta0 = tw.effective_core(problem, speed, grid, start, tol).y
    lifted = tw.lift_core(problem, tw.Collocation(problem.system, grid), eta0)
    return x, lifted, float(grid.h)


def nonlinear_remainder(system: tw.AdvanceDelay, strains: np.ndarray) -> np.ndarray:
    """``N_f = F(delta - s r_j) - F(delta) + s F'(delta) r_j`` for every force ``(j, s)``: what the
    forces hold beyond the rest state's linear symbol."""
    d0 = float(system.dforce(np.zeros(1))[0])
    return np.stack([system.force(s * strains[j]) - d0 * s * strains[j] for j, s in system.forces]).astype(float)


def null_vectors(system: tw.AdvanceDelay, q: float) -> tuple[np.ndarray, np.ndarray]:
    """Right and left null vectors of ``L(q)`` (its smallest singular value's vectors)."""
    U, _, Vh = np.linalg.svd(system.linearised(np.array([q]))[..., 0])
    return Vh[-1].conj(), U[:, -1]


def resonant_residue(system: tw.AdvanceDelay, tail: tw.Symbol, forcing: np.ndarray, q: float) -> complex:
    """The tail signal's phasor ``2 i T(q) rho l^H (-B(q) N^) / (l^H L'(q) rho)`` of a forcing
    ``N^`` (the nonlinear remainder's transform) at the resonance ``q`` (module docstring)."""
    rho, left = null_vectors(system, q)
    dq = DERIVATIVE_STEP * q
    dL = (system.linearised(np.array([q + dq]))[..., 0] - system.linearised(np.array([q - dq]))[..., 0]) / (2 * dq)
    B = system.nonlinear(np.array([q]))[..., 0]
    T = np.asarray(np.broadcast_to(tail(np.array([q])), (system.size, 1)))[:, 0]
    return complex(2j * (T @ rho) * (left.conj() @ (-B @ forcing)) / (left.conj() @ dL @ rho))


def stokes_tails(problem: tw.Problem, corrections: Corrections = Corrections(),
                 formula_wavenumber: float | None = None, precision: str = "double") -> list[StokesTail]:
    """The predicted one-sided tail at every resonance of ``problem`` (the solver's wavenumbers):
    the residue of the response driven by the core's nonlinear remainder, with the corrections
    switched as ``corrections`` says (``formula_wavenumber`` is needed where the matched one is off)."""
    if not corrections.matched_wavenumber and formula_wavenumber is None:
        raise ValueError("the formula's wavenumber is needed where the matched wavenumber is switched off")
    system = problem.system
    speed = problem.loaded_speed() if corrections.loaded_speed else problem.speed
    x, strains, h = core_strains(problem, speed, precision)
    N = nonlinear_remainder(system, strains)
    out = []
    for q in tw.tail_wavenumbers(system, tw.WAVENUMBER_REACH):
        qt = q if corrections.matched_wavenumber else float(formula_wavenumber)
        forcing = h * (N @ np.exp(-1j * qt * x.astype(float)))
        phasor = resonant_residue(system, problem.tail, forcing, q)
        out.append(StokesTail(abs(phasor), phasor, q, qt, speed))
    return out
