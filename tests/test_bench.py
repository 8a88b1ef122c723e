"""The bench's absolute-coordinate chains: state, the diatomic energy and its conservation by Verlet."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import relative_from_absolute as relative_of
from conftest import relative_state, woodpile

from nanoptera.numerics.chains import Diatomic, Woodpile
from nanoptera.numerics.simulate import Simulation, SimulationConfig
from nanoptera.reports import bench
from nanoptera.reports.registry import DIATOMIC

D, E, H = 5.0, 0.5, 0.5  # the bench's easy diatomic case


def wave_state(chain: Diatomic | Woodpile, cells: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """The leading-order wave (relative state) on ``cells`` cells, centred: the bench's diatomic case,
    or the f:numerics woodpile wave."""
    if isinstance(chain, Diatomic):
        return relative_state(SimulationConfig(1.5, D, E, H, chain="diatomic"), 2 * cells, chain)
    return relative_state(woodpile(), cells, chain)


@pytest.mark.parametrize("chain", [Diatomic(1.5, D, H), Woodpile(1.5, D, 1.0, 0.4)])
def test_absolute_state_reproduces_the_relative_state(chain):
    r, pr = wave_state(chain)
    x, p, twist = bench.absolute_state(chain, r, pr)
    assert np.allclose(relative_of(chain, x, twist), r, rtol=0, atol=1e-13)  # round-off of the sums: 5e-15
    assert np.allclose(relative_of(chain, p, 0.0), pr, rtol=0, atol=1e-13)  # velocities carry no twist
    mass = np.array([[1.0], [chain.eta**2]])
    assert abs(np.sum(mass * p)) < 1e-12  # the centre of mass at rest, to round-off of 64 velocities ~0.1-1


def test_diatomic_absolute_matches_relative():
    """Bond differences of the absolute accelerations are the relative kernel's accelerations."""
    chain = Diatomic(1.5, D, H)
    r, pr = wave_state(chain)
    x, _, twist = bench.absolute_state(chain, r, pr)
    a = chain.absolute(x, twist)
    # accelerations O(1): the two differ by 1e-13 (round-off of the cumulative sums); 1e-11 bounds it
    assert np.allclose(relative_of(chain, a, 0.0), chain.relative(r), rtol=0, atol=1e-11)


def test_diatomic_absolute_is_the_gradient_of_its_energy():
    chain = Diatomic(1.5, D, H)
    x, p, twist = bench.absolute_state(chain, *wave_state(chain, cells=8))
    x = x + 0.05 * np.random.default_rng(1).normal(size=x.shape)
    x[1, 3] = x[0, 3] + chain.delta + 1.0  # opens bond (6, 7) by 1: no force, no energy there
    h = 1e-4  # central differences: truncation h^2 V'''/6 ~ 1e-9 against round-off eps E/h ~ 1e-9 (E ~ 900)
    grad = np.empty_like(x)
    for idx in np.ndindex(*x.shape):
        up, down = x.copy(), x.copy()
        up[idx] += h
        down[idx] -= h
        grad[idx] = (chain.energy_absolute(up, p, twist) - chain.energy_absolute(down, p, twist)) / (2 * h)
    force = chain.absolute(x, twist) * np.array([[1.0], [chain.eta**2]])  # mass times acceleration
    assert np.allclose(-grad, force, rtol=0, atol=1e-7)  # forces up to 61, measured difference 1e-9


@pytest.mark.parametrize("steps", [
    [20.0, 40.0, 80.0],  # the default tier's: half the work, the same checks
    pytest.param([20.0, 40.0, 80.0, 160.0], marks=pytest.mark.slow)])  # ~4 s: 300 steps a period in all
def test_diatomic_energy_error_of_verlet_is_second_order(steps):
    """The bench's energy error (absolute coordinates, no window, 50 time units) falls as dt^2."""
    cfg = DIATOMIC.config(delta=D, eps=E, eta=H, integrator="verlet")
    cfgs = [replace(cfg, dt_per_period=s) for s in steps]
    dts = [Simulation.start(replace(c, sites=128), *bench.wave(c)[1]).dt for c in cfgs]
    errs = [bench.energy_error(c) for c in cfgs]
    # bounded shadow-Hamiltonian error, no secular drift; 1e-6 a loose bound (this code gave 2.5e-7)
    assert max(errs) < 1e-6
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    # Verlet's order, 2; a max over oscillations, not exactly dt^2: 0.15 (this code gave 1.97)
    assert slope == pytest.approx(2.0, abs=0.15)


def test_a_models_bench_cases_are_its_sweeps_ends():
    """``bench --model``: the model's easy and hard cases at its report sweep's largest and smallest eta."""
    from nanoptera.reports.bench_runs import cases
    from nanoptera.reports.scenes.models import SWEEPS

    easy, hard = cases(True, "toda-woodpile")
    assert (easy.cfg.chain, easy.cfg.eta, hard.cfg.eta) == ("toda-woodpile", SWEEPS["toda-woodpile"].eta_max,
                                                           SWEEPS["toda-woodpile"].eta_min)
    assert easy.cfg.law is not None and easy.cfg.eps == SWEEPS["toda-woodpile"].eps
