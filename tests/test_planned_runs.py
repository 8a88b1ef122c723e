"""Runs planned from an accuracy target (numerics.control.RunController.run_to_target) and extended precision.

A planned run's error estimate is checked against an independent, finer computation, not against
itself; the domain it picks against the tail segment's geometry.
"""

import numpy as np
import pytest
from conftest import wave
from conftest import woodpile_controller as controller

from nanoptera.numerics.integrators import SCHEMES
from nanoptera.numerics.measure import SEGMENT_SITES, smallest_domain, tail_segment
from nanoptera.numerics.simulate import Simulation, SimulationConfig
from nanoptera.numerics import control

A, D, E, H, K = 1.5, 10.0, 0.3, 0.25, 1.0  # a tail of ~4e-4, far above its floor
PLANNED = control.PLANNED_START
TARGET = 1e-2


@pytest.fixture(scope="module")
def planned():
    """One planned run to TARGET, shared by the tests of what it promises and what it records."""
    cfg = SimulationConfig(A, D, E, H, K, target=TARGET, **PLANNED)
    return controller(cfg).run(cfg)


@pytest.mark.parametrize("width,bandpassed", [(1 / 0.2, False), (1 / 0.3, False), (2 / 0.5, True)])
def test_smallest_domain_holds_the_segment(width, bandpassed):
    M = smallest_domain(width, bandpassed)
    lo, hi = tail_segment(M, width, bandpassed)
    assert hi - lo >= SEGMENT_SITES
    assert tail_segment(M - 64, width, bandpassed)[1] - tail_segment(M - 64, width, bandpassed)[0] < SEGMENT_SITES


def test_planned_run_meets_its_target_against_a_finer_run(planned):
    m, target = planned, TARGET
    assert m.converged and m.error <= target
    lengths = [p["t"] for p in m.plan[2:]]  # after the time-step check, the extensions only lengthen the run
    assert lengths == sorted(lengths)
    # independent reference: twice the domain, four times the steps a period, twice the run
    ref_cfg = SimulationConfig(A, D, E, H, K, sites=2 * m.cfg.sites, integrator="blanes_moan4",
                               dt_per_period=12.0, t_final=2 * m.t_run)
    ref = controller(ref_cfg).run_until_steady(ref_cfg)
    actual = abs(m.tail.amplitude_v - ref.tail.amplitude_v) / ref.tail.amplitude_v
    print(f"planned: M = {m.cfg.sites}, N = {m.cfg.dt_per_period}, T = {m.t_run}: error estimate "
          f"{m.error:.1e}, actual {actual:.1e} against M = {ref_cfg.sites}, N = 12, T = {ref.t_run}")
    assert actual <= target  # the estimate's promise, checked independently


def test_planned_time_step_is_refined_from_a_coarse_start():
    # 2.2 steps a period is near Blanes-Moan's stability limit (omega dt = 2.86 < 3.16) and far from
    # a 1e-4 time-step error: the check must halve the step at least once
    cfg = SimulationConfig(A, D, E, H, K, target=1e-4, **(PLANNED | {"dt_per_period": 2.2, "sites": 640}))
    sim = Simulation.start(cfg, *wave(cfg))
    sim.advance(cfg.t_final, progress=False)
    sim, error, seen, _ = controller(cfg).converge_time_step(sim)
    assert seen and sim.cfg.dt_per_period > 2.2
    assert error <= control.BUDGET["time_step"] * 1e-4


def test_planned_result_records_its_plan(planned):
    out = planned.summary()  # what a cached result holds
    assert out["sites"] == smallest_domain(1 / E, False)  # this tail needed no larger domain
    # the error is the sum of its three estimates: the same doubles summed, to round-off
    assert out["error"] == pytest.approx(out["change"] + out["dt_error"] + out["floor_error"], rel=1e-12)
    assert out["plan"][-1]["t"] == out["t_run"] and out["plan"][-1]["sites"] == out["sites"]


def test_planned_run_refuses_an_adaptive_scheme():
    cfg = SimulationConfig(A, D, E, H, K, target=1e-2, **(PLANNED | {"integrator": "dop853"}))
    with pytest.raises(ValueError, match="fixed-step"):
        controller(cfg).run_to_target(cfg)


def reversal_error(precision: str) -> float:
    """Verlet forward 2000 steps and back (dt -> -dt): a symmetric scheme returns exactly but for
    round-off, so what is left measures the arithmetic's precision through the kernel."""
    cfg = SimulationConfig(1.5, 5.0, 0.3, 0.2, K, sites=256, precision=precision)
    sim = Simulation.start(cfg, *wave(cfg))
    x0 = sim.x.copy()
    x, p, _, _ = SCHEMES["verlet"](sim.chain.relative, sim.x, sim.p, 20.0, 0.01, None)
    x, p, _, _ = SCHEMES["verlet"](sim.chain.relative, x, p, -20.0, -0.01, None)
    assert x.dtype == np.dtype(np.longdouble if precision == "longdouble" else float)
    return float(np.max(np.abs(x - x0)) / np.max(np.abs(x0)))


def test_longdouble_carries_extended_precision_through_the_kernel():
    double, extended = reversal_error("double"), reversal_error("longdouble")
    print(f"reversal error: double {double:.1e}, longdouble {extended:.1e}")
    if np.finfo(np.longdouble).eps == np.finfo(float).eps:
        pytest.skip("numpy's longdouble is double on this platform")
    # round-off scales with the unit round-off: 2^-52 against 2^-63, a factor 2048; allow 100
    assert extended < double / 100


def test_longdouble_needs_a_fixed_step_scheme():
    cfg = SimulationConfig(1.5, 5.0, 0.3, 0.2, K, sites=256, precision="longdouble", integrator="dop853")
    with pytest.raises(ValueError, match="fixed-step"):
        Simulation.start(cfg, *wave(cfg))
