"""Hard cases: each runs without NaN or silent garbage and says what it could and could not resolve."""
from dataclasses import replace

import numpy as np
import pytest

from nanoptera.numerics.chains import Woodpile
from nanoptera.numerics.integrators import SCHEMES
from nanoptera.numerics.measure import measure_pulse, measure_tail
from nanoptera.numerics.simulate import Simulation, SimulationConfig
from nanoptera.reports.registry import WOODPILE

A, D, E, K = 1.5, 5.0, 0.3, 1.0
ETA_SMALL = 0.06  # formula tail ~1e-17 of a pulse of strain ~0.3: below double round-off


def start(cfg):
    prof = WOODPILE.profiles(cfg)
    return Simulation.start(cfg, prof.u0, prof.du0, prof.v0, prof.dv0, prof.c), prof


def test_small_eta_tail_below_round_off_is_reported_unresolved(record_property):
    cfg = SimulationConfig(A, D, E, ETA_SMALL, K, sites=512, t_final=300.0)
    sim, prof = start(cfg)
    sim.advance(cfg.t_final, progress=False)
    rec = sim.record()
    pulse = measure_pulse(rec, prof.strain, E)
    q = WOODPILE.optical_crossing(cfg, pulse.speed)
    tail = measure_tail(rec, [q], pulse.speed, prof.width, cfg.lattice().tail_to_v)
    predicted = WOODPILE.predict(cfg)["amplitude"]
    record_property("predicted", predicted)
    record_property("noise_floor", tail.noise_floor)
    print(f"eta = {ETA_SMALL}: predicted {predicted:.2e}, measured {tail.amplitude_v:.2e}, floor {tail.noise_floor:.2e}, "
          f"resolved {tail.resolved}, drift {tail.drift:.2f}")
    assert np.isfinite(tail.noise_floor) and tail.noise_floor > 0
    # the formula gives ~1e-18, below double round-off of the O(0.3) strain; the floor this short run
    # reaches (~2e-8, set by the start-up transient) is what is reported, not a number for the tail
    assert predicted < 1e-3 * tail.noise_floor
    assert not tail.resolved  # reported as a floor, not as a number


def absolute(chain_delta, eta, M=128, kick=0.0, seed=0):
    """Absolute state of the woodpile wave (delta = 5 profile) on a chain of precompression
    ``chain_delta``, velocities perturbed by ``kick``: a looser chain, so bonds open."""
    prof = WOODPILE.profiles(SimulationConfig(A, D, E, ETA_SMALL, K))
    chain = Woodpile(A, chain_delta, K, eta)
    r, pr = chain.initial_state(prof.u0, prof.du0, prof.v0, prof.dv0, prof.c, M, M / 2)
    cum = lambda y: np.concatenate([np.zeros((2, 1)), np.cumsum(y, axis=1)[:, :-1]], axis=1)
    x, p = cum(r), cum(pr) + kick * np.random.default_rng(seed).normal(size=(2, M))
    return chain, x, p - p.mean(axis=1, keepdims=True), float(np.sum(r[0]))


@pytest.mark.parametrize("scheme", ["verlet", "blanes_moan4"])
def test_small_delta_open_contacts_conserve_energy(scheme, record_property):
    chain, x, p, twist = absolute(0.05, 0.4, kick=0.3)
    accel = lambda y: chain.absolute(y, twist)
    e0 = chain.energy_absolute(x, p, twist)
    opened, worst = 0, 0.0
    for _ in range(40):
        x, p, _, _ = SCHEMES[scheme](accel, x, p, 1.0, 0.01, None)
        r1 = np.roll(x[0], -1) - x[0]
        r1[-1] += twist
        opened = max(opened, int(np.sum(r1 > chain.delta)))
        worst = max(worst, abs(chain.energy_absolute(x, p, twist) - e0) / e0)
    record_property("open_bonds", opened)
    record_property("energy_error", worst)
    print(f"delta = 0.05, {scheme}: up to {opened} of 128 bonds open, energy error {worst:.1e}")
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(p))
    assert opened > 10  # [.]_+ is active: a real test of contact loss
    # the potential is C^2 at contact loss (alpha + 1 = 2.5), so a symplectic step keeps the energy
    # error bounded; measured 1e-6 (Verlet) and 1e-9 (Blanes-Moan) at dt = 0.01
    assert worst < 1e-4


def test_large_eps_alpha_near_one_prediction_and_mismatch(record_property):
    cfg = SimulationConfig(1.1, D, 0.8, 0.4, K, sites=512, t_final=200.0, t_max=200.0)
    out = WOODPILE.measure(cfg, progress=False, use_cache=False)
    assert np.isfinite(out["predicted_nominal"]) and out["predicted_nominal"] > 0  # still computed
    assert np.isfinite(out["raw_amplitude_v"]) and np.isfinite(out["speed"])
    mismatch = out["ratio_nominal"]
    record_property("ratio_nominal", mismatch)
    record_property("eps_measured", out["eps_measured"])
    print(f"alpha = 1.1, eps = 0.8: formula/measured = {mismatch}, fitted eps {out['eps_measured']:.3g}, "
          f"speed {out['speed']:.4g} vs c_eps {out['c_eps']:.4g}; resolved={out['resolved']}")
    # weakly nonlinear assumptions fail: the speed departs from c_eps by more than at eps = 0.3
    assert abs(out["speed"] / out["c_eps"] - 1) > 1e-3


def test_stiff_light_particles_default_step_is_stable():
    cfg = SimulationConfig(A, D, E, 0.05, K, sites=256, t_final=20.0)
    sim, _ = start(cfg)
    omega = sim.chain.fastest_frequency(float(np.max(np.abs(sim.x))))
    assert omega * sim.dt < 2 * np.pi / 40 * 1.0001  # 40 steps of the fastest period
    sim.advance(cfg.t_final, progress=False)
    assert np.all(np.isfinite(sim.x))


def test_stiff_light_particles_forced_unstable_step_refused():
    cfg = SimulationConfig(A, D, E, 0.05, K, sites=256, t_final=20.0)
    chain = cfg.lattice()
    omega = chain.fastest_frequency(0.5)  # above the wave's largest compression, ~0.3
    bad = cfg.sample_dt / np.floor(cfg.sample_dt * omega / 2.2)  # omega dt >= 2.2: beyond Verlet's 2
    with pytest.raises(ValueError, match="unstable for verlet"):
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
