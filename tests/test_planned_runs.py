"""Runs planned from an accuracy target (numerics.control.RunController.run_to_target) and extended precision.

A planned run's error estimate is checked against an independent, finer computation, not against
itself; the domain it picks against the tail segment's geometry.
"""

import numpy as np
import pytest
from conftest import measured, wave
from conftest import woodpile_controller as controller

from nanoptera.errors import ParameterError
from nanoptera.numerics.integrators import SCHEMES
from nanoptera.numerics.measure import (SEGMENT_SITES, PulseMeasurement, SiteTailMeasurement, TailMeasurement,
                                        smallest_domain, tail_segment)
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
    with pytest.raises(ParameterError, match="fixed-step"):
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
    with pytest.raises(ParameterError, match="fixed-step"):
        Simulation.start(cfg, *wave(cfg))


def cut(speed: float, amplitude: float, t_mid: float, stderr: float = 1e-7, resolved: bool = True) -> control.Cut:
    """A cut of a run whose tail has ``amplitude`` at pulse speed ``speed``, averaged about ``t_mid``."""
    tail = TailMeasurement(amplitude, amplitude, 1e-6 * amplitude, resolved, 1.0, 1.0, 0.0, 0.0, (-272.0, -53.0))
    return control.Cut(t_mid / 0.875, t_mid, speed, stderr, tail)


def test_follow_error_is_the_miss_of_a_parabola_in_the_speed():
    """ln A a parabola in the speed, the pulse decelerating as A^2, is followed to round-off; a cubic
    term ``k (c - c0)^3`` is missed by the interpolation error of three points,
    ``k (c4 - c1)(c4 - c2)(c4 - c3)`` (the cubic's coefficient times the nodal polynomial); a pulse
    whose speed rises, or falls by less than the resolved step, or not as A^2, or a cut with an
    unresolved tail: not asked (None)."""
    c0 = 12.19
    speeds = c0 - np.array([0.0, 1.0, 2.2, 3.5]) * 1e-3  # falling, unevenly
    parabola = lambda c: -3.0 + 25.0 * (c - c0) + 400.0 * (c - c0) ** 2
    amps = np.exp(parabola(speeds))
    # the times that make the deceleration exactly A^2 (a pulse slowed by its tail): tau_{k+1} - tau_k
    # = (c_k - c_{k+1}) / (A_k A_{k+1}), from tau = 1000
    mids = 1000.0 + np.concatenate([[0.0], np.cumsum(-np.diff(speeds) / (amps[:-1] * amps[1:]))])
    cuts = lambda logs, s=speeds, t=mids, **kw: [cut(c, np.exp(a), m, **kw) for c, a, m in zip(s, logs, t)]
    assert control.radiation_spread(cuts(np.log(amps))) < 1e-12
    assert control.follow_error(cuts(np.log(amps))) < 1e-9
    k = 2e5
    cubic = cuts(parabola(speeds) + k * (speeds - c0) ** 3)
    miss = abs(np.expm1(-k * np.prod(speeds[3] - speeds[:3])))
    assert control.follow_error(cubic) == pytest.approx(miss, rel=1e-6)
    assert control.follow_error(cuts(np.log(amps), s=speeds[::-1])) is None  # speeding up
    step = speeds[0] - speeds[1]
    assert control.follow_error(cuts(np.log(amps), stderr=step / control.SPEED_RESOLVED)) is None
    assert control.follow_error([cut(c, a, m, resolved=i != 1) for i, (c, a, m) in enumerate(zip(speeds, amps, mids))]) is None
    # a deceleration falling 5x over the cuts while A^2 moves by 9% (the diatomic start-up's
    # relaxation): a slowing that is not the tail's
    relaxing = 1000.0 + np.concatenate([[0.0], np.cumsum(-np.diff(speeds) / np.array([1.0, 0.5, 0.2]))])
    relax = cuts(np.log(amps), t=relaxing)
    assert control.radiation_spread(relax) > control.RADIATION_SPREAD and control.follow_error(relax) is None


def woodpile_measured(alpha: float, delta: float, eps: float, eta: float, **run) -> dict:
    """The adapter's planned run to 1% of a woodpile wave, with the nanopteron solver's tail at its speed."""
    from nanoptera.reports.registry import WOODPILE
    return measured(WOODPILE.config(alpha=alpha, delta=delta, eps=eps, eta=eta, k=K, **(PLANNED | {"target": TARGET} | run)))


def test_a_slowing_pulse_converges_following_its_speed():
    """A tail of ~0.1 (alpha 2.5, delta 15, eps 0.3, eta 0.071) slows its pulse and falls with it, by
    2.5% a quarter at t = 400: never steady, but converged where it follows the speed; the solver at
    the run's speed (nothing shared but the speed) agrees within the target."""
    r = woodpile_measured(2.5, 15.0, 0.3, 0.0713)
    assert not r["steady"] and r["follows_speed"] and r["converged"]
    assert r["cuts"][-1]["speed"] < r["cuts"][0]["speed"]
    assert r["solver_ratio"] == pytest.approx(1.0, abs=TARGET)  # this code: 1.006


@pytest.mark.slow  # ~9 s: a planned run whose speed rises
def test_a_tail_following_a_rising_speed_is_not_converged():
    """Alpha 1.5, delta 5, eps 0.2, eta 0.267: a small tail (7e-8) still relaxing from the start while
    the pulse speeds up by 5e-5; its tail met a parabola in the speed to 0.5% at t = 2166 while 5% off
    the solver's. A rising speed is not radiation's: the run is not taken to follow it."""
    r = woodpile_measured(1.5, 5.0, 0.2, 0.2674, t_max=2200.0)
    assert abs(r["solver_ratio"] - 1) > 2 * TARGET  # not yet the travelling wave's tail
    assert r["follow_error"] is None and not r["converged"]


@pytest.mark.slow  # ~11 s: planned runs to their floor
def test_a_floor_over_its_share_is_averaged_down():
    """Alpha 2.5, delta 5, eps 0.25, eta 0.054: steady at t = 400 with its floor at 0.5% of the tail
    (over its quarter of the target), which a doubled domain keeps; the run is extended until it fits."""
    r = woodpile_measured(2.5, 5.0, 0.25, 0.0535)
    assert r["converged"] and r["t_run"] > PLANNED["t_final"]
    assert r["floor_error"] <= control.BUDGET["floor"] * TARGET
    assert r["solver_ratio"] == pytest.approx(1.0, abs=TARGET)


def planned_stub(cfg: SimulationConfig, change: float) -> control.Measured:
    """A finished planned run of ``cfg`` whose tail (1e-8, floor 1e-12, both measurements agreeing) moved
    by ``change`` since 3/4 of the run: what run_to_target decides on."""
    tail = TailMeasurement(1e-8, 1e-8, 1e-12, True, 1.0, 1.0, 0.0, 0.0, (-272.0, -53.0))
    sites = SiteTailMeasurement(1e-8, 1e-10, 1e-12, True, 1.0, 100, 20.0)
    return control.Measured(cfg, None, PulseMeasurement(1.9, 1e-8, E), tail, cfg.t_max, change, 1e-4, sites=sites)


@pytest.mark.parametrize("changes,expected", [((0.03, 0.001), 1), ((0.02, 0.05), 1), ((0.001,), 0)])
def test_a_tail_not_settled_by_t_max_grows_the_domain(monkeypatch, changes, expected):
    """A resolved tail that moved by 2-3% at t_max on the smallest domain is run again on twice the
    sites (what the start-up leaves clears at another pace there); the result is the converged run,
    else the largest domain's (MAX_SITES stops a third), not the one with the smaller estimate."""
    cfg = SimulationConfig(A, D, E, H, K, target=TARGET, **PLANNED)
    ctl = controller(cfg)
    runs = iter(changes)
    monkeypatch.setattr(ctl, "planned_run", lambda c: planned_stub(c, next(runs)))
    m = ctl.run_to_target(cfg)
    smallest = smallest_domain(1 / E, False)
    assert m.cfg.sites == smallest * 2**expected and m.change == changes[expected]
    assert m.converged == (min(changes) < control.BUDGET["run_length"] * TARGET)


@pytest.mark.slow  # ~45 s: a planned run relaxing from its start
def test_a_pulse_relaxing_from_its_start_is_not_taken_for_a_radiating_one():
    """Diatomic, delta 10, eps 0.4, eta 0.264 (a tail of 3e-12): the pulse slows by ~8e-5 as it relaxes
    from its start, its deceleration falling ~3x over the cuts while its tail hardly moves, and the
    parabola in the speed alone took it (at t = 533, 0.8% off the solver). Not the tail's slowing: the
    run goes on until steady, and the solver at its speed (sharing only the speed) agrees within 1%."""
    from nanoptera.reports.registry import DIATOMIC
    r = measured(DIATOMIC.config(delta=10.0, eps=0.4, eta=0.263793, **(PLANNED | {"target": TARGET})))
    assert r["converged"] and r["steady"] and not r["follows_speed"]
    assert r["solver_ratio"] == pytest.approx(1.0, abs=TARGET)  # this code: 0.999
