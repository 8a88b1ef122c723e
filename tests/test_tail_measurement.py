"""The measured tail against an independent converged computation, and the formula's ratio recorded."""
import pytest

from nanoptera.numerics.simulate import SimulationConfig
from nanoptera.reports.registry import WOODPILE

CASE = dict(alpha=1.5, delta=5.0, eps=0.3, eta=0.2, k=1.0)  # sqrt(k)/eta = 5 above the acoustic band edge 3.7


@pytest.fixture(scope="module")
def runs():
    base = WOODPILE.measure(SimulationConfig(**CASE), progress=False, use_cache=False)
    fine = WOODPILE.measure(SimulationConfig(**CASE, dt_per_period=80.0), progress=False, use_cache=False)
    return base, fine


def test_tail_resolved_and_steady(runs):
    base, _ = runs
    assert base["resolved"] and base["amplitude_v"] > 10 * base["noise_floor"]
    assert base["drift"] < 0.05  # the two halves of the averaging window agree


def test_tail_against_finer_time_step(runs):
    base, fine = runs
    # measured: 40 vs 80 steps a period differ by 0.7% (t = 1600, 'nanoptera simulate'); 2% bounds it
    assert base["amplitude_v"] == pytest.approx(fine["amplitude_v"], rel=0.02)
    assert base["wavenumber"] == pytest.approx(fine["wavenumber"], rel=1e-3)


def test_formula_ratio_is_recorded(runs, record_property):
    base, _ = runs
    record_property("ratio_nominal", base["ratio_nominal"])
    record_property("ratio_measured", base["ratio_measured"])
    print(f"formula / measured: nominal {base['ratio_nominal']:.3g}, measured parameters {base['ratio_measured']:.3g}")
    assert base["ratio_nominal"] > 0  # recorded, not asserted near 1: see the comparison


def test_tail_against_dop853(runs):
    """DOP853 (rtol 1e-11) against Verlet's Richardson limit from 40 and 80 steps a period."""
    base, fine = runs
    dop = WOODPILE.measure(SimulationConfig(**CASE, integrator="dop853"), progress=False, use_cache=False)
    richardson = fine["amplitude_v"] + (fine["amplitude_v"] - base["amplitude_v"]) / 3  # second order
    # measured agreement 1e-5 (a T = 800 study); 1e-3 allows for the spectral fit's own resolution
    assert dop["amplitude_v"] == pytest.approx(richardson, rel=1e-3)


def test_unsteady_run_is_extended():
    short = WOODPILE.measure(SimulationConfig(**CASE, t_final=200.0, t_max=600.0), progress=False,
                                 use_cache=False)
    assert short["t_run"] > 200.0  # at t = 200 the two halves of the average differ by ~30%
    # extensions are by a third of the run: it stops steady, or where one more would pass t_max
    assert short["steady"] or 4 * short["t_run"] / 3 > 600.0


@pytest.mark.parametrize("spacing", [1, 2])  # woodpile cells; the diatomic chain's light sites 2n + 1
def test_spectral_fit_recovers_a_synthetic_tail(spacing):
    """A tail ``A cos(q zeta + phi)`` stationary behind a pulse moving round a periodic domain (so the
    segment wraps), plus an acoustic wave that is not stationary in the pulse frame: the fit returns
    A, q and phi. Independent of the simulator: the record is written down directly."""
    import numpy as np

    from nanoptera.numerics.measure import frame, measure_tail
    from nanoptera.numerics.simulate import Record

    L, speed, A, q, phi = 1024, 1.8, 3e-6, 2.85, 0.7
    sites = np.arange(spacing - 1, L, spacing, dtype=float)
    t = np.arange(0.0, 1600.0, 0.5)
    X = 100.0 + speed * t  # unwrapped pulse position: wraps the domain ~3 times
    zeta = frame(sites[None, :], X[:, None], L)
    behind = zeta < -60
    signal = np.where(behind, A * np.cos(q * zeta + phi) + 1e-5 * np.cos(1.3 * sites[None, :] - 2.0 * t[:, None]), 0.0)
    rec = Record(t, signal, sites, X, sites, np.zeros_like(sites), L, 0.05, 0, 0, 0.0)
    tail = measure_tail(rec, [q * 1.02], speed, 3.0, lambda _: 1.0)
    # the acoustic wave, 3x the tail, rotates at omega - c q = 2 - 1.8 x 1.3 in the pulse frame and is
    # averaged out by the Blackman-Harris time window (-92 dB): 1e-4 is far above what leaks in
    assert tail.amplitude_v == pytest.approx(A, rel=1e-4)
    assert tail.wavenumber == pytest.approx(q, rel=1e-4)
    assert np.cos(tail.phase - phi) == pytest.approx(1.0, abs=1e-6)
    assert tail.resolved
