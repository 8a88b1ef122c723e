"""Measurements on a recorded run: the pulse (speed, eps) and the far-field tail.

The tail is a wave stationary in the pulse frame. Behind the pulse the raw signal also holds the
start-up transient and acoustic ringing, so the tail is taken by a spectral fit: a Blackman-Harris
window over a segment behind the pulse, demodulated at the tail wavenumber with the phase
referred to the pulse position, and averaged over many snapshots (what is not stationary in the
pulse frame averages out). Where slow acoustic radiation shares the tail's spatial pattern (the
diatomic chain, whose light sites alias long waves onto the tail's wavenumber), each site's time
series is first band-passed around the tail frequency. The noise floor is the same measurement at
wavenumbers just outside the tail's spectral line.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from nanoptera.errors import NoWaveError, ParameterError

from .brent import brentq
from .simulate import Record
from .spectral import fast_length, log_peak, wavenumbers

TAIL_OVER_FLOOR = 5.0  # a tail counts as resolved above 5x its spectral floor (a 14 dB margin)
FLOOR_OFFSETS = (6, 7, 8, 9, 10, 11, 12)  # spectral bins off the line: outside the BH main lobe (4 bins)
BH_COEFFS = (0.35875, 0.48829, 0.14128, 0.01168)  # 4-term Blackman-Harris, -92 dB sidelobes (Harris 1978)
FILTER_EDGE = 0.7  # width of the band-pass's tanh edges, rad per time unit
FILTER_SETTLE = 40.0  # time units a band-passed record rings at its ends: dropped, or kept outside the averaged part


def blackman_harris(u: np.ndarray) -> np.ndarray:
    """Blackman-Harris window as a function of ``u`` in [0, 1], so it follows a moving segment smoothly."""
    a0, a1, a2, a3 = BH_COEFFS
    x = 2 * np.pi * u
    return a0 - a1 * np.cos(x) + a2 * np.cos(2 * x) - a3 * np.cos(3 * x)


def bandpass(signal: np.ndarray, dt: float, lo: float, hi: float) -> np.ndarray:
    """Band-pass each column's time series to ``lo < omega < hi`` (FFT, zero padding to at least twice
    the record so that the start of the run does not wrap into its end, up to a fast transform length,
    :func:`.spectral.fast_length`; tanh edges of width ``FILTER_EDGE``)."""
    n = fast_length(2 * signal.shape[0])
    spec = np.fft.rfft(signal, n=n, axis=0)
    omega = wavenumbers(n, dt)
    return np.fft.irfft(spec * bandpass_gain(omega, lo, hi)[:, None], n=n, axis=0)[: signal.shape[0]]


def band_passed_from(signal: np.ndarray, times: np.ndarray, first: int, lo: float, hi: float) -> tuple[np.ndarray, int]:
    """:func:`bandpass` of ``signal`` from ``FILTER_SETTLE`` time units before its sample ``first`` on,
    and the sample its first row is: a measurement reads the samples from ``first`` on, and the
    filter rings at the cut as long as at the record's end, where ``FILTER_SETTLE`` is dropped."""
    head = int(np.searchsorted(times, times[first] - FILTER_SETTLE - 1e-9))
    return bandpass(signal[head:], times[1] - times[0], lo, hi), head


@dataclass(frozen=True)
class PulseMeasurement:
    """Propagating pulse: speed (slope of position over the late run, :func:`measure_pulse`), its
    standard error, and the ``eps`` whose leading-order profile fits the late r1 profile best."""

    speed: float
    speed_stderr: float
    eps: float


@dataclass(frozen=True)
class TailMeasurement:
    """Far-field tail behind the pulse.

    ``amplitude_signal`` is the amplitude of the chain's tail signal (r2 for the woodpile);
    ``amplitude_v`` the light displacement's. ``drift`` is the relative change of the amplitude between the
    two halves of the averaging window; ``noise_floor`` is in units of ``amplitude_v``.
    """

    amplitude_v: float
    amplitude_signal: float
    noise_floor: float
    resolved: bool
    wavenumber: float
    frequency: float
    drift: float
    phase: float
    segment: tuple[float, float]


def frame(sites: np.ndarray, position: float, length: int) -> np.ndarray:
    """Pulse-frame coordinate ``zeta = n - X`` of particle positions ``sites`` (periodic)."""
    return (sites - position % length + length / 2) % length - length / 2


def measure_pulse(record: Record, r1_model: Callable[[np.ndarray, float], np.ndarray],
                  eps_guess: float, late: float = 0.5) -> PulseMeasurement:
    """Speed from a line through the pulse positions of the last ``late`` fraction of the run, and
    ``eps`` by least squares of the last bond strains against ``r1_model(zeta, eps)`` (the
    leading-order strain of a bond at pulse-frame position ``zeta``)."""
    speed, stderr = pulse_speed(record, late)
    zeta = frame(record.strain_sites, record.pulse[-1], record.length)
    near = np.abs(zeta) < 8 / eps_guess
    r1 = record.strain[near]

    def resid(par):
        return r1_model(zeta[near] - par[1], par[0]) - r1

    from scipy.optimize import least_squares  # on use: slow to import
    fit = least_squares(resid, x0=[eps_guess, 0.0], x_scale=[eps_guess, 1.0])
    return PulseMeasurement(speed, stderr, float(fit.x[0]))


def pulse_speed(record: Record, late: float) -> tuple[float, float]:
    """Slope of a line through the pulse positions of the last ``late`` fraction of the record, and
    its standard error."""
    s0 = int(len(record.times) * (1 - late))
    coef, cov = np.polyfit(record.times[s0:], record.pulse[s0:], 1, cov=True)
    return float(coef[0]), float(np.sqrt(cov[0, 0]))


@dataclass(frozen=True)
class _Segments:
    """Each sample's tail segment windowed (:func:`_windowed`): the window times the signal, ``wy[s,
    j]`` at ``zeta = zeta0[s] + h j``, and each sample's window sum."""

    wy: np.ndarray
    zeta0: np.ndarray
    h: float
    j: np.ndarray
    weight: np.ndarray


def _windowed(record: Record, signal: np.ndarray, samples: np.ndarray, lo: float, hi: float,
              head: int = 0) -> _Segments:
    """The signal over ``lo <= zeta <= hi`` at ``samples``, windowed by a Blackman-Harris function of
    the pulse-frame coordinate ``zeta``, for :func:`_demodulate` at any wavenumbers (``signal``'s rows
    the record's samples from ``head`` on).

    The signal sites are evenly spaced, ``n_j = n_0 + h j``, so in each sample the segment is a
    run of consecutive sites (periodic) from the first one at or past ``lo``, and on it
    ``zeta = zeta_0 + h j``."""
    sites = record.signal_sites
    n0, h = sites[0], sites[1] - sites[0]
    X = record.pulse[samples]
    first = np.ceil((lo + X - n0) / h)  # unwrapped index of the first site with zeta >= lo
    zeta0 = n0 + h * first - X
    j = np.arange(int(np.ceil((hi - lo) / h)) + 1)
    zeta = zeta0[:, None] + h * j[None, :]
    w = np.where(zeta <= hi, blackman_harris((zeta - lo) / (hi - lo)), 0.0)
    idx = (first.astype(int)[:, None] + j[None, :]) % sites.size
    return _Segments(w * np.take_along_axis(signal[samples - head], idx, axis=1), zeta0, h, j, w.sum(axis=1))


def _demodulate(segments: _Segments, q: np.ndarray) -> np.ndarray:
    """Complex amplitudes ``Z[s, i]`` of the windowed ``segments`` at wavenumbers ``q[i]``: each
    sample's sum is one row of a matrix product with ``exp(-i q h j)``, times ``exp(-i q zeta_0)``."""
    Z = (segments.wy @ np.exp(-1j * segments.h * np.outer(segments.j, q))) * np.exp(-1j * np.outer(segments.zeta0, q))
    return 2 * Z / segments.weight[:, None]


def _time_average(Z: np.ndarray) -> np.ndarray:
    """Blackman-Harris weighted mean over samples (axis 0): what rotates in the pulse frame, e.g.
    acoustic radiation at the same spatial pattern, leaks in at -92 dB instead of a rectangle's 1/(omega T)."""
    w = blackman_harris(np.linspace(0, 1, Z.shape[0]))
    return w @ Z / w.sum()


MIN_SEGMENT = 64  # sites: the shortest tail segment measured (16 bins of the floor's offsets fit the band)
SEGMENT_SITES = 192  # sites of tail segment a planned domain holds: below ~190 the woodpile floor rises ~10x (delta = 5, eps = 0.3)


def tail_segment(length: int, pulse_width: float, bandpassed: bool) -> tuple[float, float]:
    """Pulse-frame segment ``(lo, hi)`` behind the pulse where the tail is measured: from ``10``
    pulse widths + 20 sites behind the pulse to 8 sites (40 when band-passed) inside the window's
    zero zone at ``7 length/16`` (e:window)."""
    return -(7 * length / 16 - (40 if bandpassed else 8)), -(10 * pulse_width + 20)


def smallest_domain(pulse_width: float, bandpassed: bool, segment: float = SEGMENT_SITES,
                    multiple: int = 64) -> int:
    """Fewest sites (a multiple of ``multiple``) whose :func:`tail_segment` holds ``segment`` sites
    (its length is linear in the domain's: solved from two lengths)."""
    held = lambda L: np.subtract(*tail_segment(L, pulse_width, bandpassed)[::-1])
    per_site = (held(multiple) - held(0)) / multiple
    return int(multiple * np.ceil((segment - held(0)) / per_site / multiple))


def measure_tail(record: Record, candidates: list[float], speed: float, pulse_width: float,
                 to_v: Callable[[float], float], settle: float = 0.75,
                 bandwidth: float | None = None, resonance: float | None = None) -> TailMeasurement:
    """Spectral fit of the tail (module docstring) over the samples after ``settle`` of the run.

    The line is the largest time-averaged demodulated amplitude within 10% of the candidate
    wavenumbers (e.g. the formula's and the optical-branch crossing). The demodulation uses the
    full wavenumber ``q``, not its alias on the lattice: the spatial pattern of ``q`` and of
    ``q + 2 pi/spacing`` is the same, but only the one with ``omega = speed * q`` is stationary in
    the pulse frame, so the time average picks it. ``to_v(q)`` converts a signal amplitude to one
    of ``v``. With ``bandwidth``, each site's signal is first band-passed to within ``bandwidth`` of
    the candidate frequencies ``speed * q`` (from ``FILTER_SETTLE`` before the averaged samples on,
    :func:`band_passed_from`); the segment then starts 40 sites inside the window's zero zone and the
    last ``FILTER_SETTLE`` time units are dropped, where the filter rings.

    The phase is taken at ``resonance`` where it is given and lies within one bin of the line: the
    crossing of ``omega = speed q`` with the tail's branch at the measured speed, the tail's exact
    wavenumber (the far field is linear and stationary in the pulse frame). The phase is referred from
    the segment to the pulse, hundreds of sites, so a wavenumber off by ``dq`` turns it by ``dq`` times
    the segment's distance, while the amplitude, at the top of the window's main lobe, is not moved
    by the peak's scatter.
    """
    L = record.length
    lo, hi = tail_segment(L, pulse_width, bool(bandwidth))
    if hi - lo < MIN_SEGMENT:
        raise ParameterError("domain too short for a tail segment behind the pulse: increase sites")
    t = record.times
    end = t[-1] - (FILTER_SETTLE if bandwidth else 0.0)
    samples = np.flatnonzero((t >= t[0] + settle * (t[-1] - t[0])) & (t <= end + 1e-9))
    signal, head = record.signal, 0
    if bandwidth:
        dt = t[1] - t[0]
        omegas = [speed * q_ for q_ in candidates]
        if max(omegas) + bandwidth > np.pi / dt:
            raise ParameterError(f"sample interval {dt:g} too long for the tail frequency {max(omegas):.3g}")
        first = samples[0] if samples.size else 0  # none averaged: the whole record (the amplitude is NaN)
        signal, head = band_passed_from(signal, t, first, min(omegas) - bandwidth, max(omegas) + bandwidth)
    bin_width = 2 * np.pi / (hi - lo)
    band = np.arange(0.9 * min(candidates), 1.1 * max(candidates), bin_width / 4)
    # band-passed, what remains rotates slowly in the pulse frame: ~400 snapshots locate the line
    stride = max(1, samples.size // 400) if bandwidth else 1
    segments = _windowed(record, signal, samples, lo, hi, head)
    located = segments if stride == 1 else _windowed(record, signal, samples[::stride], lo, hi, head)
    spectrum = np.abs(_time_average(_demodulate(located, band)))
    q = log_peak(spectrum, band)
    offsets = np.array(FLOOR_OFFSETS, float)
    at_resonance = resonance is not None and abs(resonance - q) < bin_width
    qs = np.concatenate([[q], q + offsets * bin_width, q - offsets * bin_width, [resonance if at_resonance else q]])
    Z = _demodulate(segments, qs)
    mean = _time_average(Z)
    phase = float(np.angle(mean[-1]))
    mean = mean[:-1]
    half = len(samples) // 2
    first, second = abs(_time_average(Z[:half, :1])[0]), abs(_time_average(Z[half:, :1])[0])
    amp = float(abs(mean[0]))
    floor = float(np.sqrt(np.mean(np.abs(mean[1:]) ** 2)))
    scale = to_v(q)
    return TailMeasurement(
        amplitude_v=amp * scale,
        amplitude_signal=amp,
        noise_floor=floor * scale,
        resolved=bool(amp > TAIL_OVER_FLOOR * floor),
        wavenumber=q,
        frequency=speed * q,
        drift=float(abs(second - first) / max(second, 1e-300)),
        phase=phase,
        segment=(lo, hi),
    )


@dataclass(frozen=True)
class SiteTailMeasurement:
    """The tail measured site by site in time (:func:`measure_tail_sites`), without the pulse locator.

    ``amplitude_v`` is the light displacement's amplitude; ``noise_floor`` the rms amplitude one
    pass of a site reads at frequencies off the line (a single site's floor, the scatter of the
    per-site amplitudes); ``stderr`` the standard error of the mean over the passes; ``visits`` how
    many (site, pass) series were analysed, each ``duration`` time units long."""

    amplitude_v: float
    noise_floor: float
    stderr: float
    resolved: bool
    frequency: float
    visits: int
    duration: float


def bandpass_gain(omega: np.ndarray | float, lo: float, hi: float) -> np.ndarray | float:
    """Gain of :func:`bandpass` at ``omega``: its tanh edges of width ``FILTER_EDGE`` at ``lo``, ``hi``."""
    return 0.25 * (1 + np.tanh(3 * (omega - lo) / FILTER_EDGE)) * (1 - np.tanh(3 * (omega - hi) / FILTER_EDGE))


def _visits(record: Record, lo: float, hi: float, first: int, last: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, float]:
    """Every pass of a signal site through the segment ``lo <= zeta <= hi`` that lies whole within
    samples ``first..last``: its column, its first sample and the time it entered, the samples a
    pass lasts, and the pulse speed (at the middle of those samples).

    Where the pulse is comes from a parabola through the most compressed bond's midpoint
    (``record.minimum``) over those samples, never from the locator: a pulse that radiates a large
    tail slows as it goes, and a straight line misses its track by up to ``a W^2 / 12`` at the ends
    of a span ``W`` (deceleration ``a``), a phase error ``q`` times that, which biases the passes'
    mean low. A site at ``n`` enters at ``zeta = hi``, when the pulse reaches ``n - hi`` (plus whole
    laps)."""
    t = record.times
    mid = 0.5 * (t[first] + t[last])
    half_accel, speed, x_mid = np.polyfit(t[first:last + 1] - mid, record.minimum[first:last + 1], 2)
    dt = t[1] - t[0]
    length = int(np.floor((hi - lo) / speed / dt))
    X0, X1 = np.polyval([half_accel, speed, x_mid], [t[first] - mid, t[last] - mid])
    n = record.signal_sites
    laps = np.arange(np.floor((X0 - n.max() + hi) / record.length), np.ceil((X1 - n.min() + hi) / record.length) + 1)
    ahead = n[:, None] + laps[None, :] * record.length - hi - x_mid  # how far the pulse has to go from x_mid
    # the parabola's root nearest mid, in the form that stays exact as the deceleration goes to 0
    entry = mid + 2 * ahead / (speed + np.sqrt(np.maximum(speed**2 + 4 * half_accel * ahead, 0.0)))
    start = np.ceil((entry - t[0]) / dt - 1e-9).astype(int)
    column = np.broadcast_to(np.arange(n.size)[:, None], start.shape)
    keep = (start >= first) & (start + length - 1 <= last)
    return column[keep], start[keep], entry[keep], length, float(speed)


def measure_tail_sites(record: Record, candidates: Callable[[float], list[float]], pulse_width: float,
                       to_v: Callable[[float], float], settle: float = 0.75,
                       bandwidth: float | None = None) -> SiteTailMeasurement:
    """The tail's amplitude from each site's own time series while the site lies in the tail segment
    (:func:`tail_segment`), a measurement that shares no input with :func:`measure_tail` but the
    record and the chain's candidate wavenumbers (``candidates(speed)``, asked at this measurement's
    own speed): no pulse locator, no window over the segment, no phase referred to the pulse.

    Each site's series is first combined with its ``NEIGHBOUR_TAPS`` neighbours' at the tail's
    wavenumber (:func:`neighbour_filter`, a known gain), which cuts what has the tail's frequency but
    another wavenumber. Each pass of a site through the segment (narrowed by the filter's reach) is
    then windowed in time (Blackman-Harris over the pass) and demodulated at frequency ``omega``,
    the phase referred to the time the site entered the segment.
    A tail ``a cos(q zeta + phi)`` stationary in the pulse frame is, at a fixed site,
    ``a cos(omega t + ...)`` with ``omega = c q``, and entered at ``zeta = hi`` every pass starts at
    the same phase of it: every pass reads the same complex amplitude ``Z`` with ``|Z| = a``, and
    their mean keeps it while what is not stationary in the pulse frame at ``omega`` (acoustic
    waves of another wavenumber at the same frequency, start-up ringing) averages out. The entry
    times come from a parabola through the most compressed bond's track (:func:`_visits`), whose
    slope ``c`` at the middle of the samples also converts ``omega`` to ``q``. ``omega`` is where the passes' mean amplitude peaks
    within 10% of ``c q`` for the candidate wavenumbers. The
    floor is the same mean just off the line (``FLOOR_OFFSETS`` bins of one pass); ``noise_floor``
    is one pass's, ``stderr`` the scatter of the passes over the root of their number. With
    ``bandwidth`` the series are band-passed as in :func:`measure_tail` and divided by the filter's
    gain at ``omega``, known in closed form (:func:`bandpass_gain`). ``to_v(q)`` converts to the
    light displacement."""
    lo, hi = tail_segment(record.length, pulse_width, bool(bandwidth))
    h = record.signal_sites[1] - record.signal_sites[0]
    reach = h * (NEIGHBOUR_TAPS // 2)  # the neighbour filter's reach: passes end that far inside the segment
    t = record.times
    dt = t[1] - t[0]
    end = t[-1] - (FILTER_SETTLE if bandwidth else 0.0)
    first = int(np.searchsorted(t, t[0] + settle * (t[-1] - t[0]) - 1e-9))
    last = int(np.searchsorted(t, end + 1e-9)) - 1
    if record.minimum is None:
        raise ValueError("the record has no track of the most compressed bond (Record.minimum)")
    column, start, entry, length, speed = _visits(record, lo + reach, hi - reach, first, last)
    if column.size < 2 or length < MIN_PASS:
        raise ParameterError("run too short for whole passes of sites through the tail segment: run longer")
    candidates = candidates(speed)
    omegas = [speed * q_ for q_ in candidates]
    signal, head, gain = record.signal, 0, lambda w: 1.0
    if bandwidth:
        band = (min(omegas) - bandwidth, max(omegas) + bandwidth)
        signal, head = band_passed_from(signal, t, first, *band)
        gain = lambda w: bandpass_gain(w, *band)
    by_site = np.ascontiguousarray(signal.T)  # each site's series contiguous (neighbour_filter)
    w = blackman_harris(np.arange(length) / (length - 1))
    w *= 2 / w.sum()
    lag = t[start] - entry  # each pass's first sample after its entry

    def passes(q: float, freqs: np.ndarray, which: slice = slice(None)) -> np.ndarray:
        """``Z[v, f]``: pass ``v`` of the series filtered at wavenumber ``q`` (:func:`neighbour_filter`)
        at frequency ``f``, its phase referred to its entry time."""
        series = neighbour_filter(by_site, start[which] - head, column[which], length, q, h)
        return ((series * w) @ np.exp(-1j * dt * np.outer(np.arange(length), freqs))
                * np.exp(-1j * np.outer(lag[which], freqs)))

    # the line: where the passes' mean amplitude peaks, on 1/8 of a pass's bins (the mean, over entries
    # spread across the run, peaks narrower than one pass's bin), from at most ~200 passes spread over
    # the run and filtered at the candidates' mean wavenumber, then refined with all; a direct sum, not
    # an FFT, since the tail's frequency may lie above the sampling's Nyquist frequency: the
    # entry-time phase tells it from its alias
    step = 2 * np.pi / (length * dt) / 8
    grid = np.arange(0.9 * min(omegas), 1.1 * max(omegas) + step, step)
    some = slice(None, None, max(1, column.size // 200))
    q_mean = float(np.mean(candidates))
    coarse = grid[int(np.argmax(np.abs(passes(q_mean, grid, some).mean(axis=0))))]
    fine = coarse + np.linspace(-1, 1, 41) * step
    mean = np.abs(passes(coarse / speed, fine).mean(axis=0))
    omega = log_peak(mean, fine)
    offsets = np.array(FLOOR_OFFSETS, float) * 2 * np.pi / (length * dt)
    Z = passes(omega / speed, np.concatenate([[omega], omega + offsets, omega - offsets]))
    scale = to_v(omega / speed) / gain(omega)
    amplitude = float(abs(Z[:, 0].mean())) * scale
    floor = float(np.sqrt(np.mean(np.abs(Z[:, 1:].mean(axis=0)) ** 2))) * scale
    stderr = float(np.std(Z[:, 0]) / np.sqrt(Z.shape[0])) * scale
    one_pass = float(np.sqrt(np.mean(np.abs(Z[:, 1:]) ** 2))) * scale
    return SiteTailMeasurement(amplitude, one_pass, stderr, bool(amplitude > TAIL_OVER_FLOOR * max(floor, stderr)),
                               omega, int(Z.shape[0]), length * dt)


MIN_PASS = 16  # samples a pass must last: a fast woodpile pulse (c ~ 11) crosses the segment in ~30 at sample_dt 0.5
NEIGHBOUR_TAPS = 33  # signal sites the neighbour filter spans: a Blackman-Harris main lobe of +-0.76 rad in q h


def neighbour_filter(by_site: np.ndarray, start: np.ndarray, column: np.ndarray, length: int, q: float,
                     h: float) -> np.ndarray:
    """The series of ``length`` samples from ``start[v]`` of the sites ``column[v]`` (``by_site[n, s]``:
    site ``n``'s signal at sample ``s``), each sample combined with its neighbours' as ``sum_m w_m
    s_{j+m} e^{i q h m} / sum_m w_m`` (``w`` Blackman-Harris over ``NEIGHBOUR_TAPS`` sites, periodic): of
    a wave ``cos(q n - omega t)`` it keeps the half ``e^{-i (q n - omega t)}/2`` (a gain known exactly),
    and cuts waves of other wavenumbers at the same frequency (acoustic waves, the start-up ringing of
    a nearly flat optical branch) to -92 dB outside the main lobe. Each tap reads every pass's
    samples of one site as one contiguous run (a window of ``by_site``'s row)."""
    taper = blackman_harris(np.arange(NEIGHBOUR_TAPS) / (NEIGHBOUR_TAPS - 1))
    m = np.arange(NEIGHBOUR_TAPS) - NEIGHBOUR_TAPS // 2
    weights = taper * np.exp(1j * q * h * m) / taper.sum()
    runs = sliding_window_view(by_site, length, axis=1)  # runs[n, s] = by_site[n, s:s + length]
    re, im = np.zeros((2, start.size, length))
    for wm, shift in zip(weights, m):  # a real sample times a complex weight: its parts, each one product
        s = runs[(column + shift) % by_site.shape[0], start]
        re += wm.real * s
        im += wm.imag * s
    out = np.empty(re.shape, complex)
    out.real, out.imag = re, im
    return out


@dataclass(frozen=True)
class TailBranch:
    """Where a run's tail is sought: ``wavenumbers(speed)``, the candidate wavenumbers at a pulse
    speed (e.g. a formula's and the optical-branch crossing), and ``branch(q)``, the squared
    frequency of the linear branch the tail lies on at the run's parameters (a generated function,
    taking arrays). Called with a speed, it gives the candidates."""

    wavenumbers: Callable[[float], list[float]]
    branch: Callable[[np.ndarray], np.ndarray]
    q_max: float = 4 * np.pi

    def __call__(self, speed: float) -> list[float]:
        return self.wavenumbers(speed)

    def crossing(self, speed: float) -> float:
        """The tail's wavenumber: where ``omega = speed q`` meets the branch."""
        return resonant_wavenumber(self.branch, speed, self.q_max)

    def resonance(self, speed: float) -> float | None:
        """:meth:`crossing`, or None where the line misses the branch (where a tail's phase is measured)."""
        try:
            return self.crossing(speed)
        except NoWaveError:
            return None

    def group_velocity(self, q: float, step: float = 1e-5) -> float:
        """``d omega / d q`` on the branch at ``q`` (central difference of ``sqrt(branch)``; it is
        smooth, so the step's error is ~1e-10 of the value)."""
        return float((np.sqrt(self.branch(q + step)) - np.sqrt(self.branch(q - step))) / (2 * step))

    def drift(self, speed: float) -> float:
        """How fast, in sites per time unit, tail emitted at the pulse falls back from it: ``speed - v_g``
        at the crossing (the tail is carried at the group velocity, the pulse at ``speed``)."""
        return speed - self.group_velocity(self.crossing(speed))


def resonant_wavenumber(branch: Callable[[np.ndarray], np.ndarray], speed: float, q_max: float) -> float:
    """Wavenumber where ``omega = speed * q`` crosses the branch ``omega(q) = sqrt(branch(q))``;
    ``branch`` takes arrays (a generated function): the bracket is found on a grid in one call,
    between neighbours where the branch is real and finite (where it is not, the parameters are
    past what double precision resolves: then NoWaveError says so)."""
    def f(q: float) -> float:
        with np.errstate(invalid="ignore", over="ignore"):
            value = float(speed * q - np.sqrt(branch(q)))
        if not math.isfinite(value):
            raise NoWaveError(f"the branch is not finite at q = {q:.4g}: its parameters are past what double "
                              "precision resolves")
        return value

    grid = np.linspace(1e-6, q_max, 4000)
    with np.errstate(invalid="ignore", over="ignore"):
        vals = speed * grid - np.sqrt(branch(grid))
    ok = np.isfinite(vals)
    i = np.flatnonzero((np.sign(vals[:-1]) != np.sign(vals[1:])) & ok[:-1] & ok[1:])
    if i.size == 0:
        lost = "" if ok.all() else f" (the branch is not finite at {np.count_nonzero(~ok)} of {grid.size} samples: " \
                                   "its parameters are past what double precision resolves)"
        raise NoWaveError(f"the line omega = c q (c = {speed:.4g}) does not cross this branch for 0 < q <= {q_max:.4g}"
                          + lost)
    return float(brentq(f, grid[i[0]], grid[i[0] + 1]))
