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

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import brentq, least_squares

from .simulate import Record

RESOLVED_FACTOR = 5.0  # a tail counts as resolved above 5x the spectral floor (a 14 dB margin)
FLOOR_OFFSETS = (6, 7, 8, 9, 10, 11, 12)  # spectral bins off the line: outside the BH main lobe (4 bins)
BH_COEFFS = (0.35875, 0.48829, 0.14128, 0.01168)  # 4-term Blackman-Harris, -92 dB sidelobes (Harris 1978)
FILTER_EDGE = 0.7  # width of the band-pass's tanh edges, rad per time unit
FILTER_SETTLE = 40.0  # time units dropped at the end of a band-passed record (filter edge effects)


def blackman_harris(u: np.ndarray) -> np.ndarray:
    """Blackman-Harris window as a function of ``u`` in [0, 1], so it follows a moving segment smoothly."""
    a0, a1, a2, a3 = BH_COEFFS
    x = 2 * np.pi * u
    return a0 - a1 * np.cos(x) + a2 * np.cos(2 * x) - a3 * np.cos(3 * x)


def bandpass(signal: np.ndarray, dt: float, lo: float, hi: float) -> np.ndarray:
    """Band-pass each column's time series to ``lo < omega < hi`` (FFT, 2x zero padding so that the
    start of the run does not wrap into its end, tanh edges of width ``FILTER_EDGE``)."""
    n = 2 * signal.shape[0]
    spec = np.fft.rfft(signal, n=n, axis=0)
    omega = 2 * np.pi * np.fft.rfftfreq(n, dt)
    gain = 0.25 * (1 + np.tanh(3 * (omega - lo) / FILTER_EDGE)) * (1 - np.tanh(3 * (omega - hi) / FILTER_EDGE))
    return np.fft.irfft(spec * gain[:, None], n=n, axis=0)[: signal.shape[0]]


@dataclass(frozen=True)
class PulseMeasurement:
    """Propagating pulse: speed (slope of position over the late run), its standard error, and the
    ``eps`` whose leading-order profile fits the late r1 profile best."""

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
    s0 = int(len(record.times) * (1 - late))
    tt, xx = record.times[s0:], record.pulse[s0:]
    coef, cov = np.polyfit(tt, xx, 1, cov=True)
    zeta = frame(record.strain_sites, record.pulse[-1], record.length)
    near = np.abs(zeta) < 8 / eps_guess
    r1 = record.strain[near]

    def resid(par):
        return r1_model(zeta[near] - par[1], par[0]) - r1

    fit = least_squares(resid, x0=[eps_guess, 0.0], x_scale=[eps_guess, 1.0])
    return PulseMeasurement(float(coef[0]), float(np.sqrt(cov[0, 0])), float(fit.x[0]))


def _demodulate(record: Record, signal: np.ndarray, samples: np.ndarray, lo: float, hi: float,
                q: np.ndarray) -> np.ndarray:
    """Complex amplitudes ``Z[s, i]`` of ``signal`` at wavenumbers ``q[i]`` over ``lo <= zeta <= hi``,
    windowed by a Blackman-Harris function of the pulse-frame coordinate ``zeta``.

    The signal sites are evenly spaced, ``n_j = n_0 + h j``, so in each sample the segment is a
    run of consecutive sites (periodic) from the first one at or past ``lo``, and on it
    ``zeta = zeta_0 + h j``: each sample's sum is then one row of a matrix product with
    ``exp(-i q h j)``, times ``exp(-i q zeta_0)``."""
    sites = record.signal_sites
    n0, h = sites[0], sites[1] - sites[0]
    X = record.pulse[samples]
    first = np.ceil((lo + X - n0) / h)  # unwrapped index of the first site with zeta >= lo
    zeta0 = n0 + h * first - X
    j = np.arange(int(np.ceil((hi - lo) / h)) + 1)
    zeta = zeta0[:, None] + h * j[None, :]
    w = np.where(zeta <= hi, blackman_harris((zeta - lo) / (hi - lo)), 0.0)
    idx = (first.astype(int)[:, None] + j[None, :]) % sites.size
    wy = w * np.take_along_axis(signal[samples], idx, axis=1)
    Z = (wy @ np.exp(-1j * h * np.outer(j, q))) * np.exp(-1j * np.outer(zeta0, q))
    return 2 * Z / w.sum(axis=1)[:, None]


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
                 bandwidth: float | None = None) -> TailMeasurement:
    """Spectral fit of the tail (module docstring) over the samples after ``settle`` of the run.

    The line is the largest time-averaged demodulated amplitude within 10% of the candidate
    wavenumbers (e.g. the formula's and the optical-branch crossing). The demodulation uses the
    full wavenumber ``q``, not its alias on the lattice: the spatial pattern of ``q`` and of
    ``q + 2 pi/spacing`` is the same, but only the one with ``omega = speed * q`` is stationary in
    the pulse frame, so the time average picks it. ``to_v(q)`` converts a signal amplitude to one
    of ``v``. With ``bandwidth``, each site's signal is first band-passed to within ``bandwidth`` of
    the candidate frequencies ``speed * q``; the segment then starts 40 sites inside the window's
    zero zone and the last ``FILTER_SETTLE`` time units are dropped, where the filter rings.
    """
    L = record.length
    lo, hi = tail_segment(L, pulse_width, bool(bandwidth))
    if hi - lo < MIN_SEGMENT:
        raise ValueError("domain too short for a tail segment behind the pulse: increase sites")
    t = record.times
    end = t[-1] - (FILTER_SETTLE if bandwidth else 0.0)
    samples = np.flatnonzero((t >= t[0] + settle * (t[-1] - t[0])) & (t <= end + 1e-9))
    signal = record.signal
    if bandwidth:
        dt = t[1] - t[0]
        omegas = [speed * q_ for q_ in candidates]
        if max(omegas) + bandwidth > np.pi / dt:
            raise ValueError(f"sample interval {dt:g} too long for the tail frequency {max(omegas):.3g}")
        signal = bandpass(signal, dt, min(omegas) - bandwidth, max(omegas) + bandwidth)
    bin_width = 2 * np.pi / (hi - lo)
    band = np.arange(0.9 * min(candidates), 1.1 * max(candidates), bin_width / 4)
    # band-passed, what remains rotates slowly in the pulse frame: ~400 snapshots locate the line
    stride = max(1, samples.size // 400) if bandwidth else 1
    spectrum = np.abs(_time_average(_demodulate(record, signal, samples[::stride], lo, hi, band)))
    i = int(np.clip(np.argmax(spectrum), 1, band.size - 2))
    a, b, c = np.log(spectrum[i - 1: i + 2] + 1e-300)
    q = float(band[i] + 0.5 * (a - c) / (a - 2 * b + c) * (band[1] - band[0]))
    offsets = np.array(FLOOR_OFFSETS, float)
    qs = np.concatenate([[q], q + offsets * bin_width, q - offsets * bin_width])
    Z = _demodulate(record, signal, samples, lo, hi, qs)
    mean = _time_average(Z)
    half = len(samples) // 2
    first, second = abs(_time_average(Z[:half, :1])[0]), abs(_time_average(Z[half:, :1])[0])
    amp = float(abs(mean[0]))
    floor = float(np.sqrt(np.mean(np.abs(mean[1:]) ** 2)))
    scale = to_v(q)
    return TailMeasurement(
        amplitude_v=amp * scale,
        amplitude_signal=amp,
        noise_floor=floor * scale,
        resolved=bool(amp > RESOLVED_FACTOR * floor),
        wavenumber=q,
        frequency=speed * q,
        drift=float(abs(second - first) / max(second, 1e-300)),
        phase=float(np.angle(mean[0])),
        segment=(lo, hi),
    )


def resonant_wavenumber(branch: Callable[[np.ndarray], np.ndarray], speed: float, q_max: float) -> float:
    """Wavenumber where ``omega = speed * q`` crosses the branch ``omega(q) = sqrt(branch(q))``;
    ``branch`` takes arrays (a generated function): the bracket is found on a grid in one call."""
    f = lambda q: float(speed * q - np.sqrt(branch(q)))
    grid = np.linspace(1e-6, q_max, 4000)
    vals = speed * grid - np.sqrt(branch(grid))
    i = np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))
    if i.size == 0:
        raise ValueError("the line omega = c q does not cross this branch")
    return float(brentq(f, grid[i[0]], grid[i[0] + 1]))
