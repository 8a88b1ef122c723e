"""Higher-order and exact-linear splittings, their stability limits, and the batched runs."""
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from conftest import A, D, E, H, K, absolute_state, energy_drift, needs_numba, relative_state, wave, woodpile

from nanoptera.errors import ParameterError
from nanoptera.numerics.batch import Batch, check_members
from nanoptera.numerics.chains import Woodpile
from nanoptera.numerics.integrators import (SCHEMES, SPLITTINGS, STORMER_VERLET, YOSHIDA4, Counter, force_for,
                                  solve_ivp_scheme, stability_limit, transfer_matrix)
from nanoptera.numerics.simulate import SimulationConfig, time_step

ORDER = {name: split.order for name, split in SPLITTINGS.items()}
# steps where each scheme's error lies between ~1e-10 (the DOP853 reference is ~1e-13) and 1e-3
DTS = {2: [0.04, 0.02, 0.01, 0.005], 4: [0.08, 0.04, 0.02, 0.01]}
DTS_BM = [0.16, 0.08, 0.04, 0.02]  # Blanes-Moan's error constant is ~4000x Yoshida's smaller


def state(M=64, chain=None):
    """The f:numerics wave on ``M`` cells (relative state)."""
    return relative_state(woodpile(), M, chain)


@pytest.mark.parametrize("name", list(SPLITTINGS))
def test_coefficients_consistent_and_symmetric(name):
    split = SPLITTINGS[name]
    # tolerances: the coefficients are doubles of O(1); a sum of up to 8 of them is exact to ~1e-15
    assert sum(split.kicks) == pytest.approx(1.0, abs=1e-14)  # consistency: the force acts for one step
    assert sum(split.drifts) == pytest.approx(1.0, abs=1e-14)
    assert split.kicks == pytest.approx(split.kicks[::-1], abs=1e-15)  # symmetric: time reversible, even order
    assert split.drifts == pytest.approx(split.drifts[::-1], abs=1e-15)


def test_yoshida_weights_cancel_the_third_order_error():
    w = YOSHIDA4.drifts  # drifts of the composed Verlet steps are the weights themselves
    # Yoshida 1990, the h^3 term; cubes of weights ~1.7 summed in double: round-off ~1e-15
    assert w[0] ** 3 + w[1] ** 3 + w[2] ** 3 == pytest.approx(0.0, abs=1e-14)


def test_stability_limit_of_verlet_is_two():
    # trace of the Verlet step on x'' = -x is 2 - h^2: stable iff h < 2 (the scan's resolution is 1e-3)
    assert stability_limit(STORMER_VERLET) == pytest.approx(2.0, abs=2e-3)


@pytest.mark.parametrize("name", list(SPLITTINGS))
def test_a_steps_matrix_has_determinant_one_and_the_limit_bounds_its_trace(name):
    """The transfer matrices of a grid of steps, as the scan takes them: each that of its step taken
    alone, of determinant 1 (a symplectic step; round-off of a few products ~1e-15 of the entries),
    and |trace| < 2 just below the stability limit, >= 2 just past it (the scan's resolution 1e-3)."""
    split = SPLITTINGS[name]
    limit = stability_limit(split)
    h = np.array([0.3, limit - 1e-3, limit, limit + 1e-3])
    stacked = transfer_matrix(split, h)
    for i, hi in enumerate(h):
        alone = transfer_matrix(split, float(hi))
        assert np.allclose(stacked[i], alone, rtol=1e-14, atol=1e-14)
        assert abs(np.linalg.det(alone) - 1) < 1e-12 * max(1.0, np.abs(alone).max() ** 2)
    traces = np.abs(np.trace(stacked, axis1=-2, axis2=-1))
    if limit < 7.99:  # unstable somewhere on the scan
        assert traces[1] < 2 and traces[3] >= 2


@pytest.mark.parametrize("name", list(SPLITTINGS))
def test_convergence_order_by_slope_fit(name):
    chain = Woodpile(A, D, K, H)
    x0, p0 = state()
    ref = solve_ivp_scheme("DOP853", chain.relative, x0.copy(), p0.copy(), 4.0, None, 1e-13, 1e-15)[0]
    dts = np.array(DTS_BM if name == "blanes_moan4" else DTS[ORDER[name]])
    errs = [np.max(np.abs(SCHEMES[name](force_for(chain, name), x0.copy(), p0.copy(), 4.0, dt, None)[0] - ref))
            for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    # the order of the scheme (its coefficients' order conditions); 0.15: the next error term shifts a
    # four-point fit by a few hundredths over these steps (this code gave 2.00-4.01)
    assert slope == pytest.approx(ORDER[name], abs=0.15)


def test_resonator_flow_is_the_exact_linear_flow():
    chain = Woodpile(A, D, 1.7, 0.3)
    rng = np.random.default_rng(0)
    x, p = rng.normal(size=(2, 5)), rng.normal(size=(2, 5))
    h = 0.37
    m = chain.eta**2
    L = np.array([[-chain.k, chain.k], [chain.k / m, -chain.k / m]])  # springs alone, one cell
    prop = expm(h * np.block([[np.zeros((2, 2)), np.eye(2)], [L, np.zeros((2, 2))]]))
    expect = prop @ np.concatenate([x, p])
    chain.resonator_flow(x, p, h)
    assert np.max(np.abs(np.concatenate([x, p]) - expect)) < 1e-13  # expm and the flow agree to round-off of O(1) entries


def scheme_energy_drift(name, dt, t=50.0):
    """Largest relative energy error of the absolute-coordinate chain (no window) over ``t``."""
    chain = Woodpile(A, D, K, H)
    x, p, twist = absolute_state(chain, *state(128))
    full = lambda y: chain.absolute(y, twist)
    accel = None
    if name in ("resonator", "resonator4"):
        def contacts(y):  # the absolute kernel less its springs, computed here independently
            spring = chain.k * (y[0] - y[1])
            return full(y) + np.stack([spring, -spring / chain.eta**2])
        accel = Counter(contacts, flow=chain.resonator_flow)
    return energy_drift(chain, x, p, twist, name, dt, t, accel)


@pytest.mark.parametrize("name", list(SPLITTINGS))
def test_energy_conserved_in_absolute_coordinates(name):
    dt = 0.04
    coarse, fine = scheme_energy_drift(name, dt), scheme_energy_drift(name, dt / 2)
    # bounded shadow-Hamiltonian error over 1250 steps, no secular drift; 1e-4 is a loose bound, not
    # a prediction (this code gave 1.7e-8 Verlet, 1e-10 Yoshida, 1e-14 Blanes-Moan at dt = 0.04)
    assert coarse < 1e-4
    # the independent check: halving dt divides the energy error by 2^order (the schemes' order
    # conditions); a max over oscillations, and Blanes-Moan's 1e-15 at dt/2 is near round-off, so
    # rel 0.4 (this code gave ratios 3.97-3.99 and 11.5-16.1)
    assert coarse / fine == pytest.approx(2.0 ** ORDER[name], rel=0.4)


def test_exact_linear_scheme_needs_a_resonator():
    with pytest.raises(ParameterError, match="resonator"):
        force_for(SimulationConfig(1.5, 5.0, 0.5, 0.5, chain="diatomic").lattice(), "resonator")
    with pytest.raises(ValueError, match="flow"):
        SCHEMES["resonator"](Woodpile(A, D, K, H).relative, *state(), 1.0, 0.1, None)


def test_forced_time_step_checked():
    cfg = SimulationConfig(A, D, E, 0.1)
    chain = cfg.lattice()
    omega = chain.fastest_frequency(1.0)
    limit = 2.0 / omega  # Verlet is stable for omega dt < 2
    stable = cfg.sample_dt / np.ceil(cfg.sample_dt / (0.9 * limit))
    assert time_step(chain, replace(cfg, dt=stable), 1.0) == stable
    with pytest.raises(ParameterError, match="unstable"):
        time_step(chain, replace(cfg, dt=cfg.sample_dt / np.floor(cfg.sample_dt / (1.1 * limit))), 1.0)
    with pytest.raises(ParameterError, match="divide"):
        time_step(chain, replace(cfg, dt=0.3), 1.0)
    coarse = replace(cfg, dt_per_period=3.0)
    # the rule of time_step's docstring, written out: a third of the period, shortened to divide sample_dt
    expected = omega * cfg.sample_dt / np.ceil(cfg.sample_dt * omega * 3.0 / (2 * np.pi))
    assert 1.57 < expected < 2.0  # between Yoshida's and Verlet's stability limits (omega dt < 2)
    assert time_step(chain, coarse, 1.0) * omega == pytest.approx(expected, rel=1e-12)  # the same doubles
    with pytest.raises(ParameterError, match="unstable"):  # but above Yoshida's limit, 1.57
        time_step(chain, replace(coarse, integrator="yoshida4"), 1.0)


@pytest.mark.parametrize("chain,integrator,members", [
    ("woodpile", "verlet", [(5.0, 0.3, 1.0), (4.0, 0.25, 1.3), (6.0, 0.3, 0.8)]),
    ("woodpile", "blanes_moan4", [(5.0, 0.3, 1.0), (5.0, 0.2, 1.0)]),
    ("diatomic", "verlet", [(5.0, 0.5, 1.0), (4.0, 0.4, 1.0)]),
])
def test_batch_step_is_its_stiffest_members(chain, integrator, members):
    """A batch steps at the smallest of its members' own steps, each at its own largest compression.
    (That each member is then the lone run at the batch's step, bit for bit, is test_batch_of_one.py's.)"""
    cfgs = [SimulationConfig(1.5, d, e, 0.4, k, sites=256, t_final=20.0, chain=chain, integrator=integrator)
            for d, e, k in members]
    batch = Batch.start(cfgs, [wave(c) for c in cfgs])
    assert batch.dt == min(time_step(c.lattice(), c, float(np.max(np.abs(batch.x[:, b]))))
                           for b, c in enumerate(cfgs))


def test_batch_members_differ_only_in_batched_parameters():
    with pytest.raises(ValueError, match="differ only"):
        check_members([SimulationConfig(A, D, E, 0.4), SimulationConfig(A, D, E, 0.3)])


@pytest.mark.parametrize("name", ["verlet", "blanes_moan4", "resonator4"])
def test_force_carried_between_spans_changes_nothing_and_saves_an_evaluation(name):
    """Two spans, the second handed the first's final force, give the same state bit for bit as two
    spans that each recompute it, with one force evaluation fewer (first same as last)."""
    chain = Woodpile(A, D, K, H)
    x0, p0 = state(chain=chain)
    scheme = SCHEMES[name]
    fresh, carried = force_for(chain, name), force_for(chain, name)
    x1, p1, n1, _ = scheme(fresh, x0.copy(), p0.copy(), 0.5, 0.05, None)
    x1, p1, n2, _ = scheme(fresh, x1, p1, 0.5, 0.05, None)
    x2, p2, m1, a = scheme(carried, x0.copy(), p0.copy(), 0.5, 0.05, None)
    x2, p2, m2, _ = scheme(carried, x2, p2, 0.5, 0.05, None, a=a)
    assert np.array_equal(x1, x2) and np.array_equal(p1, p2)
    assert fresh.calls == n1 + n2 == carried.calls + 1 == m1 + m2 + 1


@pytest.mark.parametrize("name, kernel", [("verlet", "numpy"), ("blanes_moan4", "numpy"),
                                          pytest.param("blanes_moan4", "compiled", marks=needs_numba)])
def test_windowed_run_converges_at_the_schemes_order(name, kernel):
    """The moving window acts once a sample interval, so the windowed problem is one problem whatever
    the step: the run converges to DOP853's at the scheme's order. (Windowed at every step, the
    absorption in the ramp grows with the number of steps and the differences do not fall.)"""
    from conftest import wave
    from nanoptera.numerics.simulate import Simulation
    cfg = woodpile(sites=48, t_final=4.0, integrator=name, kernel=kernel)  # 48 cells: the ramp holds the pulse's flanks
    def final(**change):
        sim = Simulation.start(replace(cfg, **change), *wave(cfg))
        sim.advance(cfg.t_final, progress=False)
        return sim.x
    ref = final(integrator="dop853", rtol=1e-13, kernel="numpy")
    # each divides sample_dt; errors between ~1e-11 and 1e-4, as DTS and DTS_BM
    dts = cfg.sample_dt / np.array([4, 8, 16, 32] if name == "blanes_moan4" else [25, 50, 100, 200])
    errs = [np.max(np.abs(final(dt=dt) - ref)) for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert slope == pytest.approx(ORDER[name], abs=0.15)  # as in test_convergence_order_by_slope_fit
