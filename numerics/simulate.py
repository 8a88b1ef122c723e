"""Run a windowed lattice simulation from the leading-order travelling wave and record it."""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np
from tqdm import tqdm

from .chains import Woodpile
from .integrators import SCHEMES, Counter
from .window import window_at

Profile = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class SimulationConfig:
    """Parameters of one woodpile run (the paper's names; ``sites`` is the paper's M)."""

    alpha: float
    delta: float
    eps: float
    eta: float
    k: float = 1.0
    sites: int = 1024
    dt_per_period: float = 40.0
    t_final: float = 1600.0
    sample_dt: float = 0.5
    integrator: str = "verlet"
    window: bool = True

    def key(self) -> dict:
        return asdict(self)


@dataclass
class Record:
    """Snapshots of a run: ``states[s]`` is ``(r1, r2)`` at ``times[s]``; ``pulse[s]`` the pulse
    position (unwrapped cell index of the r1 minimum, sub-cell by a parabola)."""

    times: np.ndarray
    states: np.ndarray
    pulse: np.ndarray
    dt: float
    steps: int
    force_evals: int
    wall_s: float


def initial_state(u0: Profile, du0: Profile, c: float, M: int, x0: float) -> tuple[np.ndarray, np.ndarray]:
    """Relative coordinates of the leading-order wave ``u_0 = v_0`` centred at ``x0`` (1:u0, 1:v0).

    ``r(n) = u_0(n + 1 - x0) - u_0(n - x0)``, ``r'(n) = -c (u_0'(n + 1 - x0) - u_0'(n - x0))``.
    """
    n = np.arange(M, dtype=float)
    r = u0(n + 1 - x0) - u0(n - x0)
    rdot = -c * (du0(n + 1 - x0) - du0(n - x0))
    return np.stack([r, r]), np.stack([rdot, rdot])


def pulse_position(r1: np.ndarray) -> float:
    """Sub-cell position of the compression maximum (minimum of r1), by a three-point parabola."""
    M = r1.size
    i = int(np.argmin(r1))
    ym, y0, yp = r1[(i - 1) % M], r1[i], r1[(i + 1) % M]
    denom = ym - 2 * y0 + yp
    return i + (0.5 * (ym - yp) / denom if denom != 0 else 0.0)


def time_step(chain: Woodpile, cfg: SimulationConfig, max_compression: float) -> float:
    """At most the shortest linear period at the largest compression / ``dt_per_period``, and an
    exact divisor of ``sample_dt`` so that the samples fall on the recorded times."""
    dt = 2 * np.pi / chain.fastest_frequency(max_compression) / cfg.dt_per_period
    return cfg.sample_dt / np.ceil(cfg.sample_dt / dt)


def simulate(cfg: SimulationConfig, u0: Profile, du0: Profile, c: float, progress: bool = True) -> Record:
    """Integrate the woodpile chain from the leading-order wave and sample it every ``sample_dt``."""
    chain = Woodpile(cfg.alpha, cfg.delta, cfg.k, cfg.eta)
    M = cfg.sites
    x, p = initial_state(u0, du0, c, M, x0=M / 4)
    dt = time_step(chain, cfg, float(np.max(np.abs(x))))
    accel = Counter(chain.relative)
    track = {"n_max": float(np.argmin(x[0]))}

    def apply_window(xs: np.ndarray, ps: np.ndarray) -> None:
        track["n_max"] = float(np.argmin(xs[0]))
        w = window_at(track["n_max"], M)
        xs *= w
        ps *= w

    hook = apply_window if cfg.window else None
    scheme = SCHEMES[cfg.integrator]
    n_samples = int(round(cfg.t_final / cfg.sample_dt))
    times = np.arange(n_samples + 1) * cfg.sample_dt
    states = np.empty((n_samples + 1, 2, M))
    pulse = np.empty(n_samples + 1)
    states[0], pulse[0] = x, pulse_position(x[0])
    steps = 0
    start = time.perf_counter()
    bar = tqdm(total=n_samples, desc=f"simulate {cfg.integrator}", unit="sample",
               disable=not progress, delay=3.0, leave=False)
    for s in range(1, n_samples + 1):
        x, p, _ = scheme(accel, x, p, cfg.sample_dt, dt, hook)
        steps += int(round(cfg.sample_dt / dt))
        states[s] = x
        raw = pulse_position(x[0])
        pulse[s] = raw + M * np.round((pulse[s - 1] - raw) / M)  # unwrap round the periodic domain
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f"non-finite state at t = {times[s]:.3g}: the time step is unstable")
        bar.update()
    bar.close()
    return Record(times, states, pulse, dt, steps, accel.calls, time.perf_counter() - start)
