"""The pulse locator and the two independent tail measurements, on real runs of both chains.

A measurement is checked with what the code computes in use: the locator's own pulse positions,
never the exact ones; and one measurement against the other, which shares none of its inputs but
the record (``numerics.measure.measure_tail_sites`` uses no pulse position and no spatial window).
"""
from dataclasses import replace

import numpy as np
import pytest
from conftest import line_deviation, measured

from nanoptera.numerics.measure import TailBranch, frame, measure_tail, measure_tail_sites, pulse_speed
from nanoptera.numerics.sampling import PulseLocator
from nanoptera.numerics.simulate import Record
from nanoptera.numerics.control import RunController
from nanoptera.reports import antiresonance
from nanoptera.reports.registry import CHAINS

WAVES = {"woodpile": dict(alpha=1.5, delta=5.0, eps=0.3, eta=0.2),  # a tail of ~7e-6 far above its floor (~1e-9)
         "diatomic": dict(delta=5.0, eps=0.5, eta=0.3)}


def run(chain: str, eta: float | None = None, **kw) -> dict:
    wave = WAVES[chain] | ({} if eta is None else {"eta": eta})
    return measured(CHAINS[chain].config(**wave, **kw))


@pytest.mark.parametrize("chain", ["woodpile", "diatomic"])
def test_pulse_track_is_a_straight_line_on_a_steady_run(chain):
    cfg = CHAINS[chain].config(**WAVES[chain], t_final=1600.0)
    sim = RunController(CHAINS[chain].profiles(cfg), CHAINS[chain].branch(cfg), progress=False).start(cfg)
    sim.advance(cfg.t_final, progress=False)
    rec = sim.record()
    late = slice(len(rec.times) // 2, None)  # the pulse has shed its start-up: steady
    # 0.01 sites: the bound a phase error q dX (q ~ 3-4) must stay under for a 0.5% tail; the
    # strain minimum's own bond is off the line by ~0.3 sites (diatomic: pairs of bonds, ~0.6)
    assert line_deviation(rec.times[late], rec.pulse[late]) < 0.01
    assert line_deviation(rec.times[late], rec.minimum[late]) > 0.1


# a written-down tail: amplitude, wavenumber and phase, behind a pulse of this speed and width
L, SPEED, AMP, Q, PHI, WIDTH = 1024, 1.8, 3e-6, 2.85, 0.7, 3.0


def synthetic_record(spacing: int, located: bool) -> Record:
    """A sech^2 pulse on bonds whose two members of a cell differ (the diatomic chain's alternation,
    5%), moving round a periodic domain (so the segment wraps, ~3 times), the tail
    ``AMP cos(Q zeta + PHI)`` stationary behind it and an acoustic wave 3x larger that is not.
    The pulse track is the exact one, or (``located``) the :class:`PulseLocator`'s own output."""
    bonds = np.arange(L) + 0.5
    alternation = 1 + 0.05 * (-1) ** np.arange(L)
    t = np.arange(0.0, 1600.0, 0.5)
    X = 100.0 + SPEED * t  # unwrapped pulse position
    strain = lambda x: -0.2 * alternation / np.cosh(frame(bonds, x, L) / WIDTH) ** 2
    locate = PulseLocator.for_strain(strain(X[0]))
    track = np.unwrap([locate(bonds, strain(x)) for x in X], period=L) if located else X
    minimum = np.unwrap([bonds[np.argmin(strain(x))] for x in X], period=L)
    sites = np.arange(spacing - 1, L, spacing, dtype=float)
    zeta = frame(sites[None, :], X[:, None], L)
    signal = np.where(zeta < -60, AMP * np.cos(Q * zeta + PHI)
                      + 1e-5 * np.cos(1.3 * sites[None, :] - 2.0 * t[:, None]), 0.0)
    return Record(t, signal, sites, track, bonds, strain(X[-1]), L, 0.05, 0, 0, 0.0, minimum)


@pytest.mark.parametrize("spacing", [1, 2])  # woodpile cells; the diatomic chain's light sites 2n + 1
def test_spectral_fit_recovers_a_synthetic_tail(spacing):
    """Behind the exact pulse track the spectral fit returns the written-down amplitude, wavenumber
    and phase: the fit alone, independent of the simulator and of the locator."""
    tail = measure_tail(synthetic_record(spacing, located=False), [Q * 1.02], SPEED, WIDTH, lambda _: 1.0)
    # the acoustic wave, 3x the tail, rotates at omega - c q = 2 - 1.8 x 1.3 in the pulse frame and is
    # averaged out by the Blackman-Harris time window (-92 dB): 1e-4 is far above what leaks in
    assert tail.amplitude_v == pytest.approx(AMP, rel=1e-4)
    assert tail.wavenumber == pytest.approx(Q, rel=1e-4)
    assert np.cos(tail.phase - PHI) == pytest.approx(1.0, abs=1e-6)  # a phase error under 1.4e-3 rad
    assert tail.resolved


@pytest.mark.parametrize("spacing", [1, 2])
def test_tail_measured_behind_a_located_pulse(spacing):
    """With the locator's own track both measurements return the tail."""
    rec = synthetic_record(spacing, located=True)
    tail = measure_tail(rec, [Q * 1.02], SPEED, WIDTH, lambda _: 1.0)
    sites_tail = measure_tail_sites(rec, lambda _: [Q * 1.02], WIDTH, lambda _: 1.0)
    # the acoustic wave averages out as above; the locator's error (<1e-4 sites here) turns into a
    # phase error q dX under 1e-3, so amplitude to 1e-3 and cos(phase error) to 1e-4 (error < 0.014 rad)
    assert tail.amplitude_v == pytest.approx(AMP, rel=1e-3)
    assert np.cos(tail.phase - PHI) == pytest.approx(1.0, abs=1e-4)
    assert sites_tail.amplitude_v == pytest.approx(AMP, rel=1e-3)
    # the frequency of a stationary tail is c q; the site-by-site line over 1600 time units resolves it to 1e-4
    assert sites_tail.frequency == pytest.approx(SPEED * Q, rel=1e-4)
    assert tail.resolved and sites_tail.resolved


@pytest.mark.slow  # ~9 s: 24 spectral fits of a 1600-unit record
def test_tail_phase_is_taken_at_the_exact_wavenumber():
    """A tail ~30x its floor (white noise added): the fitted peak's wavenumber scatters by ~4e-4, which
    over the ~250 sites from the segment to the pulse turns the phase by ~0.1 rad; taken at the
    resonance, the phase error is what the floor leaves, ~floor/amplitude. As in use: the locator's
    track, the speed fitted to it over the tail's samples, the resonance the crossing of omega = c q
    with a branch (flat, omega = SPEED Q, as the woodpile's resonator far above the band)."""
    rec = synthetic_record(1, located=True)
    speed = pulse_speed(rec, 0.25)[0]
    branch = TailBranch(lambda c: [Q * 1.02], lambda q: np.full(np.shape(q), (SPEED * Q) ** 2))
    fitted, exact, noise = [], [], []
    for seed in range(12):
        noisy = replace(rec, signal=rec.signal + 1.5e-5 * np.random.default_rng(seed).standard_normal(rec.signal.shape))
        at_peak = measure_tail(noisy, branch(speed), speed, WIDTH, lambda _: 1.0)
        at_q = measure_tail(noisy, branch(speed), speed, WIDTH, lambda _: 1.0, resonance=branch.resonance(speed))
        fitted.append(np.angle(np.exp(1j * (at_peak.phase - PHI))))
        exact.append(np.angle(np.exp(1j * (at_q.phase - PHI))))
        noise.append(at_q.noise_floor / at_q.amplitude_v)
        assert at_q.amplitude_v == at_peak.amplitude_v  # the amplitude stays the peak's
    rms = lambda e: float(np.sqrt(np.mean(np.square(e))))
    # a noise phasor of the floor's size turns the line by up to floor/amplitude: 1.5x its rms for 12 draws
    assert rms(exact) < 1.5 * rms(noise)
    assert rms(fitted) > 2 * rms(exact)  # this code: 0.08 against 0.03


@pytest.mark.parametrize("chain,eta", [
    ("woodpile", None),  # ~3 s (its run shared with test_tail_measurement.py): the same checks
    pytest.param("diatomic", 0.23, marks=pytest.mark.slow),  # ~40 s: a diatomic measured run
    pytest.param("diatomic", 0.3, marks=pytest.mark.slow),  # ~30 s: a diatomic measured run
    pytest.param("diatomic", 0.4, marks=pytest.mark.slow)])  # ~25 s: a diatomic measured run
def test_both_measurements_agree_on_real_runs(chain, eta):
    r = run(chain, eta)
    assert r["resolved"] and r["sites_resolved"]
    # 0.5%: half the 1% (numerics.control.STEADY_CHANGE) within which an unplanned run's two independent
    # measurements must agree to count as converged
    assert r["measurements_difference"] < 5e-3
    assert r["converged"]


@pytest.mark.slow  # ~7 s: 640 sites to t = 5328
def test_both_measurements_agree_on_a_decelerating_pulse():
    """A pulse radiating a large tail (~0.05: alpha 2.5, delta 15, eps 0.3, eta 0.071) slows as it goes
    and its tail falls with it; the site-by-site measurement, whose entry times follow a parabola
    through the minimum's track, agrees with the spectral fit behind the locator's track."""
    chain = CHAINS["woodpile"]
    cfg = chain.config(alpha=2.5, delta=15.0, eps=0.3, eta=0.0713, integrator="blanes_moan4", sites=640, dt_per_period=3.0, t_final=5328.0)
    controller = RunController(chain.profiles(cfg), chain.branch(cfg), progress=False)
    sim = controller.start(cfg)
    sim.advance(cfg.t_final, progress=False)
    tail, before = controller.measure(sim)[1], controller.measure(sim, 0.75)[1]
    assert before.amplitude_v > 1.1 * tail.amplitude_v  # this run: 14% in its last quarter
    sites = controller.sites(sim)
    # 0.5% as in test_both_measurements_agree_on_real_runs (this code: 0.14%; on a straight line, 4.2%)
    assert sites.amplitude_v == pytest.approx(tail.amplitude_v, rel=5e-3)


@pytest.mark.slow  # ~30 s: a diatomic measured run at 80 steps a period (and the one at 40)
def test_diatomic_tail_against_a_finer_step_run():
    """The diatomic tail, both measurements, at 40 against 80 Verlet steps a period (the woodpile's is
    in test_tail_measurement.py)."""
    coarse, fine = run("diatomic", 0.3), run("diatomic", 0.3, dt_per_period=80.0)
    # Verlet's error at 40 steps a period is ~1e-4 of this tail (the bench's diatomic line); 0.5% as above
    assert coarse["raw_amplitude_v"] == pytest.approx(fine["raw_amplitude_v"], rel=5e-3)
    assert fine["amplitude_v_sites"] == pytest.approx(coarse["amplitude_v_sites"], rel=5e-3)


@pytest.mark.slow  # ~55 s: three diatomic measured runs
def test_tail_sign_flips_at_a_zero():
    """Across the zero near eta = 0.2495 (delta 5, eps 0.5) the tail's phase against the pulse jumps
    by pi, and its amplitude falls through zero continuously: small at the point nearest the zero,
    its signed value between its neighbours'."""
    # regression snapshot: value of this code at delta 5, eps 0.5 (a zero between eta = 0.2494 and
    # 0.25), not an independent check; the paper's eta ~ 0.25 (text below F:Diatomic) places it to 2 digits
    runs = {h: run("diatomic", h) for h in (0.249, 0.2494, 0.25)}
    phases = [r["phase"] for r in runs.values()]
    # cos within 0.01 of -1 / +1: the phase within 0.14 rad of a jump of pi / of no jump
    assert abs(np.cos(phases[2] - phases[0]) + 1) < 0.01  # a jump of pi before 0.25
    assert abs(np.cos(phases[1] - phases[0]) - 1) < 0.01  # no jump before 0.2494
    axis = antiresonance.phase_axis(phases)
    signed = [antiresonance._signed(r, axis) for r in runs.values()]
    assert signed[0] * signed[1] > 0 > signed[1] * signed[2]  # the sign (its convention is the sweep's axis) flips
    assert (signed[0] - signed[1]) * (signed[1] - signed[2]) > 0  # monotone through the zero
    assert abs(signed[1]) < 0.5 * min(abs(signed[0]), abs(signed[2]))  # nearest the zero: the smallest by 2x


def test_cache_key_covers_the_locator_and_both_measurements():
    """A result measured with another locator or measurement is stale: the files that define them are
    among the sources hashed into every cache key (reports.cache.SOURCES)."""
    import inspect
    from pathlib import Path

    from nanoptera.numerics.measure import measure_tail_sites
    from nanoptera.reports import cache
    from nanoptera.reports.adapter import Chain

    hashed = {p.resolve() for patterns in cache.SOURCES.values() for pattern in patterns
              for p in cache.ROOT.glob(pattern)}
    for code in (PulseLocator, measure_tail, measure_tail_sites, RunController, Chain, *Chain.__mro__[1:-2],
                 *map(type, CHAINS.values())):
        assert Path(inspect.getsourcefile(code)).resolve() in hashed


def test_band_pass_from_the_averaged_part_is_the_whole_records():
    """A measurement band-passes its record from FILTER_SETTLE before the samples it averages
    (band_passed_from), not from the start: on those samples the two filters agree to the ringing the
    cut leaves after FILTER_SETTLE. The gain's tanh edges have their poles pi FILTER_EDGE / 6 off the
    real axis, so that ringing decays as exp(-pi FILTER_EDGE FILTER_SETTLE / 6), ~4e-7 of the signal:
    within that of its largest value, on a tone in the band and one outside it, random-phased across
    8 sites."""
    from nanoptera.numerics.measure import FILTER_EDGE, FILTER_SETTLE, band_passed_from, bandpass

    rng = np.random.default_rng(3)
    t = np.arange(0.0, 2000.0, 0.25)
    phase = rng.uniform(0, 2 * np.pi, (2, 8))
    signal = np.cos(3.0 * t[:, None] + phase[0]) + 0.5 * np.cos(1.2 * t[:, None] + phase[1])
    first = t.size * 3 // 4
    cut, head = band_passed_from(signal, t, first, 2.5, 3.5)
    whole = bandpass(signal, 0.25, 2.5, 3.5)
    assert t[first] - t[head] >= FILTER_SETTLE
    ringing = np.exp(-np.pi * FILTER_EDGE * FILTER_SETTLE / 6)
    assert np.max(np.abs(cut[first - head:] - whole[first:])) < ringing * np.max(np.abs(signal))


def test_band_pass_padded_to_a_fast_length_is_the_twice_padded_one():
    """bandpass pads a record to the fast transform length at or above twice its length, not to twice
    it exactly. Past twice the record the padding only moves where the filter's periodic kernel wraps,
    and that kernel decays as exp(-pi FILTER_EDGE t / 6) (test above): at the record's length, 500 time
    units here, it is far below round-off. So the two agree to round-off: 1e-12 of the signal's
    largest value, above the error of a transform pair of a few thousand points (~1e-15) with room for
    the generic pass of the reference's prime factor. The record's length, 1371 = 3 457, makes twice
    it a slow length (2742 = 2 3 457), the case the fast length is for."""
    from nanoptera.numerics.measure import bandpass, bandpass_gain
    from nanoptera.numerics.spectral import fast_length, wavenumbers

    rng = np.random.default_rng(5)
    dt, n = 0.365, 1371
    t = dt * np.arange(n)
    signal = np.cos(3.0 * t[:, None] + rng.uniform(0, 2 * np.pi, 4)) + 0.3 * rng.standard_normal((n, 4))
    assert fast_length(2 * n) > 2 * n
    gain = bandpass_gain(wavenumbers(2 * n, dt), 2.5, 3.5)[:, None]
    twice = np.fft.irfft(np.fft.rfft(signal, n=2 * n, axis=0) * gain, n=2 * n, axis=0)[:n]
    assert np.max(np.abs(bandpass(signal, dt, 2.5, 3.5) - twice)) < 1e-12 * np.max(np.abs(signal))
