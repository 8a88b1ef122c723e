"""The travelling wave a launched pulse settles into: the member of the solver's family of waves
that holds the launch's energy.

A pulse launched from the long-wave profile is not a travelling wave of the lattice: it sheds
radiation and settles into one moving at a speed of its own. The lattice conserves its energy and
its total strain; measured above the rest state's tangent (:meth:`numerics.chains.Bonds.excess_energy`),
the energy radiation takes is quadratic in its small amplitude, while the strain and momentum it
takes are linear in it. So, to that order, the settled wave is the travelling wave whose energy is
the launch's, ``E(c) = E_launch``, ``E(c)`` the lattice energy of the solver's wave at speed ``c``.
"""
from __future__ import annotations

import math
from functools import lru_cache
from typing import Callable

import numpy as np

from nanoptera.errors import NoWaveError, SolverError

from .brent import brentq
from .chains import Diatomic, Woodpile
from .control import Profiles
from .one_sided import Solution
from .spectral import Spectral

__all__ = ["finite", "launch_energy", "settled_speed", "wave_energy"]

LAUNCH_WIDTHS = 20  # the launch's chain spans 20 pulse widths each side: a sech^2 profile is e^-40 of its peak there
FIRST_STEP = 0.01  # the first trial below the launch speed, relative: the light masses' loading is O(eta^2)
STEPS = 12  # trials below it, each twice as far, before the bracket is given up
SPEED_TOL = 1e-9  # relative: far below the O(radiation^2) error of the energy balance itself


def launch_energy(lattice: Woodpile | Diatomic, profiles: Profiles) -> float:
    """The energy above rest (:meth:`energy`) of the run's initial state: the long-wave profile
    (1:u0, e:leading) moving at its speed on a chain ``2 LAUNCH_WIDTHS`` widths long."""
    sites = 2 * math.ceil(LAUNCH_WIDTHS * profiles.width)
    p = profiles
    return finite(lattice.energy(*lattice.initial_state(p.u0, p.du0, p.v0, p.dv0, p.c, sites, sites / 2)), "launch")


def wave_energy(lattice: Woodpile | Diatomic, member: Solution, speed: float, orientation: float = 1.0) -> float:
    """The energy above rest of the travelling wave ``member`` (the solver's strains, times
    ``orientation``: -1 where the lattice runs the law mirrored) moving at ``speed``: its strains
    and their rates ``-c r_j'`` at the lattice's bonds, on the sites the solver's domain holds."""
    op = Spectral(member.grid)
    sites = 2 * int(member.grid.L // 2)
    where = lattice.bond_positions(sites, sites / 2)
    rows = [orientation * op.at(y, x) for y, x in zip(member.y, where)]
    rates = [-speed * orientation * op.at(y, x, derivative=True) for y, x in zip(member.y, where)]
    return finite(lattice.energy(np.stack(rows), np.stack(rates)), f"travelling wave at speed {speed:.6g}")


def finite(energy: float, what: str) -> float:
    """``energy``, or NoWaveError where it is not a number (a bond strained where its law's
    potential is not real: a contact opened)."""
    if not math.isfinite(energy):
        raise NoWaveError(f"the {what}'s energy is not finite: a bond is strained where its potential is not real")
    return energy


def settled_speed(energy: Callable[[float], float], target: float, launch_speed: float) -> float:
    """The speed at which ``energy(c)``, the wave's, is ``target``, the launch's, found on
    ``E^(2/3)``, near linear in the speed for a long wave (``E ~ (c - c_0)^(3/2)``): by the secant
    method from the launch speed and ``FIRST_STEP`` below it; where that steps past the waves there
    are, by Brent's method in a bracket found below the launch speed (the wave at the launch's speed
    holds more energy than the launch: the light masses load it) by steps doubling from
    ``FIRST_STEP``. NoWaveError where no speed in reach holds the launch's energy."""
    f = lru_cache(maxsize=None)(lambda c: float(np.cbrt(energy(c)) ** 2 - np.cbrt(target) ** 2))
    if f(launch_speed) <= 0:
        raise NoWaveError(f"the solver's wave at the launch speed {launch_speed:.6g} holds no more energy than the "
                          "launch: no settled wave below it")
    from scipy.optimize import root_scalar  # on use: slow to import

    try:
        found = root_scalar(f, x0=launch_speed, x1=(1 - FIRST_STEP) * launch_speed, method="secant",
                            xtol=SPEED_TOL * launch_speed)
        if found.converged and found.root < launch_speed:
            return float(found.root)
    except (NoWaveError, SolverError):  # a step below the sound speed: bracket instead
        pass
    return bracketed(f, launch_speed)


def bracketed(f: Callable[[float], float], launch_speed: float) -> float:
    """The root of ``f`` (positive at ``launch_speed``) below ``launch_speed``, by Brent's method in
    the bracket found by steps doubling from ``FIRST_STEP`` (shrunk where a step has no wave)."""

    high, step = launch_speed, FIRST_STEP * launch_speed
    for _ in range(STEPS):
        low = launch_speed - step
        try:
            if f(low) < 0:
                return float(brentq(f, low, high, xtol=SPEED_TOL * launch_speed))
        except (NoWaveError, SolverError):  # below the sound speed: the bracket's end lies between
            step /= 1.5
            continue
        high, step = low, 2 * step
    raise NoWaveError(f"no travelling wave within {step / launch_speed:.2g} of the launch speed holds the launch's energy")
