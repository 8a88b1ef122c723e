"""The measured woodpile tail against independent converged computations, and the formula's ratio recorded.

The spectral fit on a written-down tail is checked in test_pulse_and_tail.py."""
import pytest
from conftest import measured, printed_amplitude

from nanoptera.numerics.simulate import SimulationConfig

CASE = dict(alpha=1.5, delta=5.0, eps=0.3, eta=0.2, k=1.0)  # sqrt(k)/eta = 5 above the acoustic band edge 3.7


@pytest.fixture(scope="module")
def runs():
    # measured(): the chain adapter's result, computed once a session (test_pulse_and_tail.py runs this case too)
    return measured(SimulationConfig(**CASE)), measured(SimulationConfig(**CASE, dt_per_period=80.0))


def test_tail_resolved_and_steady(runs):
    base, _ = runs
    assert base["resolved"] and base["amplitude_v"] > 10 * base["noise_floor"]  # a factor 10: 10% at most from the floor
    assert base["drift"] < 0.05  # the two halves of the averaging window agree to 5%


def test_tail_against_finer_time_step(runs):
    base, fine = runs
    # Verlet's error falls as dt^2; 2% bounds the change from 40 to 80 steps a period (this code: 0.7%,
    # t = 1600, 'nanoptera simulate'); the wavenumber is fixed by the speed, to the line's resolution 1e-3
    assert base["amplitude_v"] == pytest.approx(fine["amplitude_v"], rel=0.02)
    assert base["wavenumber"] == pytest.approx(fine["wavenumber"], rel=1e-3)


def test_formula_ratio_is_recorded(runs, record_property):
    """The formula over the measured tail, recorded (not asserted near 1: see the issue's comparison),
    and checked to be what it says: the paper's printed one-sided amplitude (e:woodpile_sn at the
    printed c_eps below 1:u00, evaluated here from ``nanoptera.paper``) over the measured amplitude."""
    base, _ = runs
    record_property("ratio_nominal", float(base["ratio_nominal"]))
    record_property("ratio_measured", float(base["ratio_measured"]))
    print(f"formula / measured: nominal {base['ratio_nominal']:.3g}, measured parameters {base['ratio_measured']:.3g}")
    # the adapter's generated functions against the printed expression, both in double: 1e-12 bounds
    # their round-off (a product of powers and an exp of O(10))
    expected = printed_amplitude(SimulationConfig(**CASE)) / base["amplitude_v"]
    assert base["ratio_nominal"] == pytest.approx(expected, rel=1e-12)


@pytest.mark.slow  # ~35 s: a DOP853 measured run to t = 1600
def test_tail_against_dop853(runs):
    """DOP853 (rtol 1e-11) against Verlet's Richardson limit from 40 and 80 steps a period."""
    base, fine = runs
    dop = measured(SimulationConfig(**CASE, integrator="dop853"))
    richardson = fine["amplitude_v"] + (fine["amplitude_v"] - base["amplitude_v"]) / 3  # second order
    # an independent integrator; measured agreement 1e-5 (a T = 800 study); 1e-3 allows for the
    # spectral fit's own resolution
    assert dop["amplitude_v"] == pytest.approx(richardson, rel=1e-3)


def test_unsteady_run_is_extended():
    short = measured(SimulationConfig(**CASE, t_final=200.0, t_max=600.0))
    assert short["t_run"] > 200.0  # at t = 200 the two halves of the average differ by ~30%
    # extensions are by a third of the run: it stops steady, or where one more would pass t_max
    assert short["steady"] or 4 * short["t_run"] / 3 > 600.0
