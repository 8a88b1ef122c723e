"""The work-precision benchmark's cases and runs, and what one point of it measures.

Each case is a leading-order wave the report simulates (an easy and a hard one per chain); each
scheme runs it at a step a period (``solve_ivp`` at a tolerance) with a kernel (numpy, or the
compiled one where numba is installed and it applies). A point records the relative error of the
tail amplitude of ``v`` against a Blanes-Moan reference at ``REF_STEPS`` (by the pulse-frame
measurement and, independently, site by site in time), the energy error of the scheme's step in
absolute coordinates (no window), and the run's cost: steps, force evaluations, wall time.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from nanoptera.errors import ParameterError

from nanoptera.numerics import compiled
from nanoptera.numerics.chains import Diatomic, Woodpile
from nanoptera.numerics.control import Profiles, RunController
from nanoptera.numerics.integrators import SCHEMES, SPLITTINGS, Counter, force_for
from nanoptera.numerics.measure import SiteTailMeasurement, TailBranch, TailMeasurement, measure_tail_sites
from nanoptera.numerics.simulate import Record, Simulation, SimulationConfig

from .registry import DIATOMIC, WOODPILE, chain

REF_STEPS = 48.0  # Blanes-Moan steps a period for the reference (its error estimate: reference())
CASE_LEVELS = ("easy", "hard")  # each chain's cases, named CHAIN-LEVEL


@dataclass(frozen=True)
class Case:
    name: str
    cfg: SimulationConfig


def cases(quick: bool, model: str | None = None) -> list[Case]:
    """The paper's chains' cases, or a shipped ``model``'s: easy at the largest eta of its report sweep,
    hard at the smallest (reports.scenes.models.SWEEPS). Easy: a tail far above its noise floor at moderate stiffness (woodpile delta = 10, eta = 0.25,
    even at the quick M = 512); hard: stiffer light particles and a smaller tail (woodpile delta = 5,
    eta = 0.2, sqrt(k)/eta just above the acoustic band; diatomic eta = 0.36, midway in 1/eta between
    two anti-resonances, so that its tail is small but far enough from a zero to converge with the
    step to below TARGET). The diatomic runs are sampled as the report samples them
    (``reports.diatomic.Diatomic.config``)."""
    size = dict(sites=512, t_final=400.0) if quick else dict(sites=1024, t_final=1600.0)
    # quick diatomic: long enough at M = 512 for a steady tail (the report's test: its first 3/4 within 1%)
    size_d = dict(size, t_final=500.0) if quick else size
    if model is not None:
        from .registry import chain
        from .scenes.models import SWEEPS

        if model not in SWEEPS:
            raise ParameterError(f"--model {model}: bench takes one of {', '.join(SWEEPS)} (the paper's chains are "
                                 "its default cases)")
        sw, ch = SWEEPS[model], chain(model)
        return [Case(f"{model}-{what}", ch.config(eps=sw.eps, eta=h, **size_d))
                for what, h in zip(CASE_LEVELS, (sw.eta_max, sw.eta_min))]
    return [Case("woodpile-easy", WOODPILE.config(alpha=1.5, delta=10.0, eps=0.3, eta=0.25, **size)),
            Case("woodpile-hard", WOODPILE.config(alpha=1.5, delta=5.0, eps=0.3, eta=0.2, **size)),
            Case("diatomic-easy", DIATOMIC.config(delta=5.0, eps=0.5, eta=0.5, **size_d)),
            Case("diatomic-hard", DIATOMIC.config(delta=5.0, eps=0.5, eta=0.36, **size_d))]


def settings(quick: bool) -> dict[str, list[float]]:
    """Steps a period (fixed-step schemes, above each one's stability limit) or rtol (solve_ivp)."""
    if quick:
        return {"verlet": [10, 20, 40, 80, 160], "yoshida4": [6, 12, 24], "blanes_moan4": [3, 6, 12, 24],
                "resonator": [10, 20, 40, 80], "resonator4": [6, 12, 24], "dop853": [1e-6, 1e-8, 1e-10],
                "rk45": [1e-6, 1e-8]}
    return {"verlet": [10, 20, 40, 80, 160, 320], "yoshida4": [6, 12, 24, 48],
            "blanes_moan4": [3, 6, 12, 24, 48], "resonator": [10, 20, 40, 80, 160],
            "resonator4": [6, 12, 24, 48], "dop853": [1e-6, 1e-8, 1e-10, 1e-12], "rk45": [1e-6, 1e-8, 1e-10]}


def configure(cfg: SimulationConfig, scheme: str, setting: float) -> SimulationConfig:
    if scheme in SPLITTINGS:
        return replace(cfg, integrator=scheme, dt_per_period=float(setting))
    return replace(cfg, integrator=scheme, rtol=float(setting))


def wave(cfg: SimulationConfig) -> tuple[Profiles, tuple]:
    prof = chain(cfg.chain).profiles(cfg)
    return prof, (prof.u0, prof.du0, prof.v0, prof.dv0, prof.c)


def integrate(cfg: SimulationConfig) -> Simulation:
    sim = Simulation.start(cfg, *wave(cfg)[1])
    sim.advance(cfg.t_final, progress=False)
    return sim


def candidates(cfg: SimulationConfig) -> TailBranch:
    """The chain's tail branch (its candidate wavenumbers at a pulse speed), as its adapter gives it."""
    return chain(cfg.chain).branch(cfg)


def tail(cfg: SimulationConfig, rec: Record) -> TailMeasurement:
    """The tail of ``v`` on a whole run, measured as ``numerics.control.RunController.run_until_steady`` does."""
    return RunController(wave(cfg)[0], candidates(cfg), False).measure_record(rec, cfg.eps, cfg.lattice().tail_to_v)[1]


def tail_sites(cfg: SimulationConfig, rec: Record) -> SiteTailMeasurement:
    """The same tail by the second, independent measurement (site by site in time, no pulse locator)."""
    prof = wave(cfg)[0]
    return measure_tail_sites(rec, candidates(cfg), prof.width, cfg.lattice().tail_to_v, prof.settle, prof.bandwidth)


def absolute_state(chain: Woodpile | Diatomic, r: np.ndarray,
                   pr: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Absolute ``u``, ``v``, their velocities and the twist (``u(n + M) = u(n) + twist``) of a relative
    state, with the first particle at 0 and the centre of mass at rest. The woodpile's rows are the
    differences of ``u`` and of ``v``; the diatomic's interleave, and their site-ordered strains
    (:meth:`Diatomic.strain`) are the differences of the particles ``u(0), v(1), u(2), ...``."""
    cum = lambda y: np.concatenate([np.zeros((*y.shape[:-1], 1)), np.cumsum(y, axis=-1)[..., :-1]], axis=-1)
    if isinstance(chain, Diatomic):
        rows = lambda y: cum(chain.strain(y)[1]).reshape(-1, 2).T  # particle 2n + j in row j
        x, p, twist = rows(r), rows(pr), float(np.sum(r))
    else:
        x, p, twist = cum(r), cum(pr), float(np.sum(r[0]))
    mass = np.array([[1.0], [chain.eta**2]])
    p -= np.sum(mass * p) / (np.sum(mass) * p.shape[-1])
    return x, p, twist


def energy_error(cfg: SimulationConfig, sites: int = 128, t: float = 50.0) -> float | None:
    """Largest relative energy error over ``t`` of the chain in absolute coordinates, no window, at
    the scheme's step (the springs' accelerations are removed for the exact-linear splittings); None
    for an adaptive scheme, whose energy error follows its tolerance and is not measured."""
    if cfg.rtol is not None:
        return None
    chain = cfg.lattice()
    x, p, twist = absolute_state(chain, *chain.initial_state(*wave(cfg)[1], sites, sites / 2))
    full = lambda y: chain.absolute(y, twist)
    accel = force_for(chain, cfg.integrator)
    if accel.flow is not None:
        accel = Counter(lambda y: full(y) + np.stack([chain.k * (y[0] - y[1]), -chain.k * (y[0] - y[1]) / chain.eta**2]),
                        flow=accel.flow)
    else:
        accel = full
    dt = Simulation.start(replace(cfg, sites=sites), *wave(cfg)[1]).dt
    scheme = SCHEMES[cfg.integrator]
    e0, worst = chain.energy_absolute(x, p, twist), 0.0
    for _ in range(int(t)):
        x, p, _, _ = scheme(accel, x, p, 1.0, dt, None)
        worst = max(worst, abs(chain.energy_absolute(x, p, twist) - e0) / e0)
    return worst


def error(value: float, ref: float) -> float:
    return float(abs(value - ref) / abs(ref))


def reference(case: Case) -> tuple[TailMeasurement, SiteTailMeasurement, float]:
    """Blanes-Moan at REF_STEPS: its tail by both measurements, and the error estimate of the first
    from REF_STEPS/2 (difference / (2^4 - 1))."""
    fine, half = (integrate(configure(case.cfg, "blanes_moan4", s)) for s in (REF_STEPS, REF_STEPS / 2))
    ref = tail(case.cfg, fine.record())
    return ref, tail_sites(case.cfg, fine.record()), error(tail(case.cfg, half.record()).amplitude_v, ref.amplitude_v) / 15.0


def timed_kernels() -> tuple[str, ...]:
    """The kernels the bench times: numpy, and the compiled one where numba is installed (asked
    here, not at import: importing numba is slow, and only a bench run needs it)."""
    return ("numpy", "compiled") if compiled.available() else ("numpy",)


def kernels(cfg: SimulationConfig) -> tuple[str, ...]:
    """The kernels a run of ``cfg`` is timed with: numpy, and the compiled one where it applies."""
    return tuple(k for k in timed_kernels() if k == "numpy" or
                 compiled.unsupported(cfg.lattice(), cfg.integrator, cfg.precision) is None)


def series(p: dict) -> str:
    """A point's curve: its scheme, and the kernel when it is not numpy."""
    return p["scheme"] if p.get("kernel", "numpy") == "numpy" else f"{p['scheme']}-{p['kernel']}"


def point(case: Case, scheme: str, setting: float, ref: float, kernel: str = "numpy",
          ref_sites: float | None = None) -> dict:
    """One run of ``scheme`` at ``setting`` with ``kernel``: its tail-amplitude error against ``ref``
    (``amplitude_v``: for the diatomic chain its magnitude, as the report's amplitude, not its sign;
    and, given ``ref_sites``, the second measurement's against the reference's second measurement),
    energy error (fixed-step schemes), cost."""
    cfg = replace(configure(case.cfg, scheme, setting), kernel=kernel)
    sim = integrate(cfg)
    rec = sim.record()
    sites = {} if ref_sites is None else {"error_sites": error(tail_sites(cfg, rec).amplitude_v, ref_sites)}
    return {"case": case.name, "scheme": scheme, "kernel": kernel, "setting": setting, "dt": rec.dt,
            "steps": rec.steps, "force_evals": rec.force_evals, "wall_s": rec.wall_s, **sites,
            "error": error(tail(cfg, rec).amplitude_v, ref), "energy_error": energy_error(cfg),
            "ns_per_site_step": 1e9 * rec.wall_s / max(rec.steps, 1) / (2 * sim.x.shape[-1])}
