"""Hard cases: each runs without NaN or silent garbage and says what it could and could not resolve."""
from dataclasses import replace

import numpy as np
import pytest

from conftest import (A, D, E, K, absolute_state, energy_drift, printed_amplitude, relative_state, wave,
                      woodpile_branch, woodpile_controller, woodpile_profiles)

from nanoptera.errors import ParameterError
from nanoptera.numerics.chains import Woodpile
from nanoptera.numerics.integrators import SCHEMES
from nanoptera.numerics.measure import measure_pulse, measure_tail
from nanoptera.numerics.simulate import Simulation, SimulationConfig

ETA_SMALL = 0.06  # formula tail ~1e-17 of a pulse of strain ~0.3: below double round-off


def start(cfg):
    return Simulation.start(cfg, *wave(cfg)), woodpile_profiles(cfg)


def test_small_eta_tail_below_round_off_is_reported_unresolved(record_property):
    cfg = SimulationConfig(A, D, E, ETA_SMALL, K, sites=512, t_final=300.0)
    sim, prof = start(cfg)
    sim.advance(cfg.t_final, progress=False)
    rec = sim.record()
    pulse = measure_pulse(rec, prof.strain, E)
    q = woodpile_branch(cfg).crossing(pulse.speed)
    tail = measure_tail(rec, [q], pulse.speed, prof.width, cfg.lattice().tail_to_v)
    predicted = printed_amplitude(cfg)  # e:woodpile_sn
    record_property("predicted", float(predicted))
    record_property("noise_floor", float(tail.noise_floor))
    print(f"eta = {ETA_SMALL}: predicted {predicted:.2e}, measured {tail.amplitude_v:.2e}, floor {tail.noise_floor:.2e}, "
          f"resolved {tail.resolved}, drift {tail.drift:.2f}")
    assert np.isfinite(tail.noise_floor)  # (a floor of 0 or less fails the next line: predicted > 0)
    # the formula gives ~1e-18, below double round-off (~1e-16) of the O(0.3) strain: any floor a run
    # reaches lies 100x above it, 1e-3 is safe (this short run's, set by the start-up transient: 4e-10);
    # the floor is what is reported, not a number for the tail
    assert predicted < 1e-3 * tail.noise_floor
    assert not tail.resolved  # reported as a floor, not as a number


def absolute(chain_delta, eta, M=128, kick=0.0, seed=0):
    """Absolute state of the woodpile wave (delta = 5 profile) on a chain of precompression
    ``chain_delta``, velocities perturbed by ``kick``: a looser chain, so bonds open."""
    chain = Woodpile(A, chain_delta, K, eta)
    x, p, twist = absolute_state(chain, *relative_state(SimulationConfig(A, D, E, ETA_SMALL, K), M, chain),
                                 at_rest=False)
    p = p + kick * np.random.default_rng(seed).normal(size=(2, M))
    return chain, x, p - p.mean(axis=1, keepdims=True), twist


@pytest.mark.parametrize("scheme", ["verlet", "blanes_moan4"])
def test_small_delta_open_contacts_conserve_energy(scheme, record_property):
    chain, x, p, twist = absolute(0.05, 0.4, kick=0.3)
    opened, finite = [], []

    def count_open(x, p):
        r1 = np.roll(x[0], -1) - x[0]
        r1[-1] += twist
        opened.append(int(np.sum(r1 > chain.delta)))
        finite.append(np.all(np.isfinite(x)) and np.all(np.isfinite(p)))

    worst = energy_drift(chain, x, p, twist, scheme, 0.01, 40.0, each=count_open)
    opened = max(opened)
    record_property("open_bonds", int(opened))
    record_property("energy_error", float(worst))
    print(f"delta = 0.05, {scheme}: up to {opened} of 128 bonds open, energy error {worst:.1e}")
    assert all(finite)
    assert opened > 10  # [.]_+ is active: a real test of contact loss
    # the potential is C^2 at contact loss (alpha + 1 = 2.5), so a symplectic step keeps the energy
    # error bounded; 1e-4 is a bound, not a prediction (this code gave 2.3e-5 Verlet, 1.2e-8 Blanes-Moan
    # at dt = 0.01: Verlet's error 4x under it)
    assert worst < 1e-4


def test_large_eps_alpha_near_one_prediction_and_mismatch(record_property):
    cfg = SimulationConfig(1.1, D, 0.8, 0.4, K, sites=512, t_final=200.0, t_max=200.0)
    out = woodpile_controller(cfg).run(cfg).summary()
    predicted, c_eps = printed_amplitude(cfg), wave(cfg)[-1]
    # e:woodpile_sn still evaluates, and the generated amplitude (derive.numeric, what the report uses)
    # is the printed expression here too, far from the parameters test_derive_woodpile.py checks it
    # at: both in double, 1e-12 bounds their round-off
    from nanoptera.derive import numeric
    assert np.isfinite(predicted)
    assert numeric.woodpile().amplitude(cfg.alpha, cfg.delta, cfg.eps, cfg.eta, cfg.k, c_eps) == pytest.approx(
        predicted, rel=1e-12)
    assert np.isfinite(out["raw_amplitude_v"]) and np.isfinite(out["speed"])
    mismatch = predicted / out["raw_amplitude_v"] if out["resolved"] else None
    record_property("ratio_nominal", None if mismatch is None else float(mismatch))
    record_property("eps_measured", float(out["eps_measured"]))
    print(f"alpha = 1.1, eps = 0.8: formula/measured = {mismatch}, fitted eps {out['eps_measured']:.3g}, "
          f"speed {out['speed']:.4g} vs c_eps {c_eps:.4g}; resolved={out['resolved']}")
    # weakly nonlinear assumptions fail: the speed departs from c_eps (1:u00) by more than 1e-3, the
    # pulse locator's speed error (its stderr, recorded: 1e-5 relative here) 100 times over (this code: 13%)
    record_property("speed_stderr", float(out["speed_stderr"]))
    assert abs(out["speed"] / c_eps - 1) > 1e-3


def test_stiff_light_particles_default_step_is_stable():
    cfg = SimulationConfig(A, D, E, 0.05, K, sites=256, t_final=20.0)
    sim, _ = start(cfg)
    omega = sim.chain.fastest_frequency(float(np.max(np.abs(sim.x))))
    assert omega * sim.dt < 2 * np.pi / 40 * 1.0001  # 40 steps of the fastest period (1e-4: the divisor rounding)
    sim.advance(cfg.t_final, progress=False)
    assert np.all(np.isfinite(sim.x))


def test_stiff_light_particles_forced_unstable_step_refused():
    cfg = SimulationConfig(A, D, E, 0.05, K, sites=256, t_final=20.0)
    chain = cfg.lattice()
    omega = chain.fastest_frequency(0.5)  # above the wave's largest compression, ~0.3
    bad = cfg.sample_dt / np.floor(cfg.sample_dt * omega / 2.2)  # omega dt >= 2.2: beyond Verlet's 2
    with pytest.raises(ParameterError, match="unstable for verlet"):
        start(replace(cfg, dt=bad))
    # what the refusal prevents: the same step, run regardless, grows without bound
    x, p = start(cfg)[0].x.copy(), start(cfg)[0].p.copy()
    scale = np.max(np.abs(x))
    with np.errstate(over="ignore", invalid="ignore"):
        x, _, _, _ = SCHEMES["verlet"](chain.relative, x, p, 20.0, bad, None)
    assert not np.all(np.isfinite(x)) or np.max(np.abs(x)) > 1e3 * scale


def test_stiff_light_particles_exact_resonator_takes_the_contact_step():
    cfg = SimulationConfig(A, D, E, 0.05, K, sites=256, t_final=20.0, integrator="resonator")
    sim, _ = start(cfg)
    verlet_dt = start(replace(cfg, integrator="verlet"))[0].dt
    assert sim.dt > 4 * verlet_dt  # the springs are exact: only the contact frequency limits dt
    sim.advance(cfg.t_final, progress=False)
    assert np.all(np.isfinite(sim.x))
