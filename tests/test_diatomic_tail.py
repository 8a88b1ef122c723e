"""Diatomic tail measurement: resolved and steady; one anti-resonance located; the root search's
reading of signs. The diatomic tail against a finer time step is in test_pulse_and_tail.py."""
import numpy as np
import pytest
from conftest import measured

from nanoptera import paper
from nanoptera.reports import antiresonance, roots, zeros as predicted
from nanoptera.reports.registry import DIATOMIC
from nanoptera.reports.sweep import drive, run_once

CASE = dict(delta=5.0, eps=0.5, eta=0.45)


@pytest.mark.slow  # ~13 s: a diatomic measured run to t = 800
def test_tail_resolved_and_steady():
    base = measured(DIATOMIC.config(**CASE, t_final=800.0))
    assert base["resolved"] and base["steady"]
    # a factor 100: the floor adds under 1% (band-passed floors are 1e-3 of the tail or less; this code: 1e-5)
    assert base["raw_amplitude_v"] > 100 * base["noise_floor"]
    # the tail sits at the optical-branch crossing of omega = c q (an independent root of the generated
    # branch), within 5e-3, a bound on the fitted line's wavenumber error (this code: 1.2e-3 off)
    assert base["wavenumber"] == pytest.approx(base["wavenumber_optical"], abs=5e-3)


@pytest.mark.slow  # ~40 s: the search's diatomic runs to t = 1200
def test_one_anti_resonance_located(without_light_response):
    """The signed tail changes sign between eta = 0.30 and 0.33 at delta = 5, eps = 0.5, the bracket of
    the paper's eta ~ 0.32 (text below F:Diatomic): the search driven end to end on real runs (~25 s)."""
    lo, hi = 0.30, 0.33
    assert lo < paper.printed("F:Diatomic", "antiresonances")[0] < hi
    search = antiresonance.numerical_antiresonances(DIATOMIC, {"delta": 5.0, "eps": 0.5}, lo, hi, points=2, refine=2,
                                                    base={"t_final": 1200.0})
    out = drive(search, lambda cfgs: [DIATOMIC.measure(c, progress=False) for c in cfgs])
    assert len(out["roots"]) == 1
    root = out["roots"][0]
    # two bisections of the 0.03 bracket leave 0.0075: a half-width of 0.00375
    assert lo < root["eta"] < hi and root["uncertainty"] < 0.004


def test_sign_trusted_only_while_the_error_is_a_fraction_of_the_tail():
    """A root search reads a tail's sign: from a converged run, or from a resolved planned run short
    of its target whose error estimate is below SIGN_ERROR; never from an unresolved one."""
    run = lambda **kw: {"amplitude_v": None, "raw_amplitude_v": 2e-9, "resolved": True, "error": 0.3,
                        "phase": 3.0} | kw
    axis = 0.0  # cos(3 - 0) < 0: the sign is negative
    assert antiresonance._signed(run(), axis) == -2e-9
    assert antiresonance._signed(run(amplitude_v=2e-9, error=0.004), axis) == -2e-9
    assert antiresonance._signed(run(error=antiresonance.SIGN_ERROR * 1.5), axis) is None
    assert antiresonance._signed(run(resolved=False, error=0.1), axis) is None
    assert antiresonance._signed(run(error=None), axis) is None  # unplanned and not converged
    # unplanned, not converged: its sign is known from what it measured of its error (run-length
    # change + floor over amplitude + the two measurements' difference: 0.12 + 0.01 + 0.03 < SIGN_ERROR)
    unplanned = run(error=None, change=0.12, floor_error=0.01, measurements_difference=0.03)
    assert antiresonance.error_estimate(unplanned) == pytest.approx(0.16)
    assert antiresonance._signed(unplanned, axis) == -2e-9
    assert antiresonance._signed(unplanned | {"change": 0.6}, axis) is None  # its error over SIGN_ERROR


def test_a_sign_change_is_a_phase_jump_between_neighbours():
    """A zero between two runs is a jump of their phases by more than pi/2, whatever a sweep-wide axis
    says: a phase drifting by 1 rad between neighbours is no zero, a jump by pi is."""
    run = lambda phase, **kw: {"amplitude_v": 1e-15, "raw_amplitude_v": 1e-15, "resolved": True, "error": 0.005,
                               "phase": phase} | kw
    assert not antiresonance._flips(run(0.8), run(1.8))
    assert antiresonance._flips(run(1.5), run(1.5 - np.pi))
    assert not antiresonance._flips(run(1.5), run(1.5 - np.pi, amplitude_v=None, resolved=False))


def test_bisection_steps_round_a_midpoint_at_the_floor():
    """A zero at eta = 0.5 whose neighbourhood (|eta - 0.5| < 0.05) is under the floor: each unknown
    midpoint is replaced by its quarter points, so the bracket still closes round the zero."""
    def run(h):
        known = abs(h - 0.5) >= 0.05
        return {"amplitude_v": 1e-12 if known else None, "raw_amplitude_v": 1e-12, "resolved": known,
                "error": 0.005, "phase": 0.0 if h < 0.5 else np.pi}
    search = antiresonance._bisect((0.0, run(0.0)), (1.0, run(1.0)), 4, run_once)  # a "configuration" is its eta here
    lo, hi = drive(search, lambda etas: [run(h) for h in etas])
    assert lo[0] < 0.5 < hi[0] and hi[0] - lo[0] <= 0.125


def test_zero_near_refines_the_sign_change_nearest():
    """:func:`roots.zero_near` on a tail with two zeros in reach, one sample not given and one
    under its floor (0): the zero nearest the measured one, to the tolerance, with the error over the
    slope as its uncertainty."""
    def value(h: float):
        if abs(h - 0.205) < 1e-9:
            return None
        return (h - 0.2123) * (h - 0.2279) * 1e-3, 1e-9
    found = roots.zero_near(value, 0.214)
    assert found["eta"] == pytest.approx(0.2123, abs=roots.EXACT_ZERO_XTOL)
    # error 1e-9 over the slope 1.6e-5: 6e-5, under the tolerance that bounds it below
    assert found["uncertainty"] == roots.EXACT_ZERO_XTOL
    assert roots.zero_near(lambda h: (1.0, 0.0), 0.3)["eta"] is None


def test_held_order_zero_is_the_zero_of_the_order_chosen_away_from_it():
    """:func:`roots.held_order_zero_near` on a series whose orders' zeros converge (z_m = 0.25 +
    0.02 / 2^m, m = 1 ... 6, slope 1) but whose first two orders cross at z_6 (order 1's slope
    chosen so): there the pointwise optimal truncation picks order 2 (their difference vanishes),
    negative, within 6e-4 of z_6, which would move the sign change by that much. The held order is 6
    (the smallest difference across the reach), the zero z_6 to the tolerance, the uncertainty
    z_5 - z_6."""
    zeros = {m: 0.25 + 0.02 / 2**m for m in range(1, 7)}
    slopes = {m: 1.0 for m in zeros} | {1: (zeros[2] - zeros[6]) / (zeros[1] - zeros[6])}

    def orders(h: float, up_to: int = 6):
        return [(m, slopes[m] * (h - zeros[m])) for m in sorted(zeros) if m <= up_to]
    found = roots.held_order_zero_near(orders, 0.2513)
    assert found["order"] == 6
    assert found["eta"] == pytest.approx(zeros[6], abs=roots.EXACT_ZERO_XTOL)
    assert found["uncertainty"] == pytest.approx(zeros[5] - zeros[6], abs=roots.EXACT_ZERO_XTOL)


def test_held_order_zero_uncertainty_is_what_the_later_orders_add():
    """On a series whose orders' zeros converge geometrically but slowly (z_m = 0.25 + 0.02 0.75^m,
    m = 1 ... 6: each step 0.75 of the one before), the held order's uncertainty is what the later
    orders still add, z_6 - 0.25 (three times the last step), not the last step alone; the zeros are
    exact for these straight lines (Brent's method), so only the ratio's round-off is left."""
    zeros = {m: 0.25 + 0.02 * 0.75**m for m in range(1, 7)}

    def orders(h: float, up_to: int = 6):
        return [(m, h - zeros[m]) for m in sorted(zeros) if m <= up_to]
    found = roots.held_order_zero_near(orders, zeros[6])
    assert found["order"] == 6 and found["eta"] == pytest.approx(zeros[6], abs=roots.EXACT_ZERO_XTOL)
    assert found["uncertainty"] == pytest.approx(zeros[6] - 0.25, rel=0.05)


def test_held_order_zeros_across_a_range_are_each_sign_changes():
    """:func:`roots.held_order_zeros_between` on a series with two zeros whose orders converge
    (a_m = 0.22 + 0.01 / 2^m, b_m = 0.31 - 0.01 / 2^m, m = 1 ... 6): the sign of its optimal
    truncation at 11 etas brackets both, each found at the last order (the straight lines' zeros,
    Brent's method, to the tolerance)."""
    a = {m: 0.22 + 0.01 / 2**m for m in range(1, 7)}
    b = {m: 0.31 - 0.01 / 2**m for m in range(1, 7)}

    def orders(h: float, up_to: int = 6):
        return [(m, (h - a[m]) * (h - b[m])) for m in sorted(a) if m <= up_to]
    found = roots.held_order_zeros_between(orders, 0.15, 0.40, 11)
    assert [z["order"] for z in found] == [6, 6]
    assert [z["eta"] for z in found] == pytest.approx([a[6], b[6]], abs=roots.EXACT_ZERO_XTOL)


@pytest.mark.parametrize("zero, before, expected", [
    # zeros 0.25 + 0.004 0.6^m at m = 0, 1, 2: what is left after m = 2 is the distance to their limit
    (0.25 + 0.004 * 0.36, [0.25 + 0.004 * 0.6, 0.254], 0.004 * 0.36),
    (0.25, [0.251, 0.2515], 0.001),  # steps that grow: the last step
    (0.25, [0.251, None], 0.001),  # one order before: its step
    (0.25, [None], roots.EXACT_ZERO_REACH),  # no zero before: the reach
    (0.25, [], roots.EXACT_ZERO_REACH)])
def test_order_remainder(zero, before, expected):
    assert roots.order_remainder(zero, before) == pytest.approx(expected, rel=1e-9)


@pytest.mark.slow  # ~14 s: a zero search of the solver
def test_solver_zero_is_the_measured_one(monkeypatch, tmp_path):
    """The nanopteron solver's zero at nominal speed nearest the simulations' zero near 0.315 (delta 5,
    eps 0.5: 0.3150 +- 0.0009, where this code's simulated signed tail changes sign, a regression value,
    not printed; the paper's eta ~ 0.32, text below F:Diatomic, places it to 2 digits) lies within that
    bracket: two methods that share only the parameters."""
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    found = predicted.solver_zero_near(DIATOMIC, 5.0, 0.5, 0.3150)
    assert found["eta"] == pytest.approx(0.3150, abs=0.0009)


@pytest.mark.slow  # ~30 s: the solver's tail at 12 etas and the Brent refinements of five zeros
def test_the_solvers_scan_finds_the_zero_its_near_search_finds(capsys, monkeypatch, tmp_path):
    """``nanoptera antiresonance diatomic`` (the solver's zeros across a range, its default method)
    against :func:`zeros.solver_zero_near` started from the simulations' zero near 0.315 (a bracket
    of its own, of 9 samples across +-0.02): the same zero to their two Brent tolerances; and the
    five zeros of F:Diatomic's range."""
    import json

    from nanoptera.reports.cli import main

    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    assert main(["antiresonance", "diatomic", "--delta", "5", "--eps", "0.5", "--eta-min", "0.18", "--eta-max",
                 "0.45", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    etas = [z["eta"] for z in out["zeros"]]
    assert out["method"] == "solver" and len(etas) == 5
    near = predicted.solver_zero_near(DIATOMIC, 5.0, 0.5, 0.3150)["eta"]
    assert min(abs(h - near) for h in etas) < 2 * roots.EXACT_ZERO_XTOL
