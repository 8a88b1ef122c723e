"""Run a windowed lattice simulation from the leading-order travelling wave and record it.

A :class:`Simulation` can be advanced more than once, so a run can be extended until its tail
is steady. It records, every ``sample_dt``, the chain's tail signal and the pulse position; the
last full state is kept for the pulse-profile fit. Its stepping, sampling and counting are those of
:class:`Run`, which a :class:`~numerics.batch.Batch` of runs shares: a run is a batch of one.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, fields, replace
from functools import partial
from typing import Callable, Self

import numpy as np
from tqdm import tqdm

from nanoptera.errors import ParameterError

from . import compiled
from .chains import LATTICES, Diatomic, Law, Profile, Woodpile
from .integrators import EXACT_LINEAR, SCHEMES, SPLITTINGS, Counter, Scheme, force_for, stability_limit
from .sampling import PulseLocator, Rows, Sampled, unwrap
from .window import MovingWindow


@dataclass(frozen=True)
class SimulationConfig:
    """Parameters of one run, with the paper's names; ``sites`` is the paper's M (particles for the
    diatomic chain, cells for the woodpile). ``k`` is the woodpile's spring, unused by the diatomic
    chain; ``t_max`` bounds the extension of a run whose tail is not yet steady. ``dt``, when given,
    forces the time step (it must divide ``sample_dt`` and be stable, see :func:`time_step`); ``rtol``
    sets the tolerance of the ``solve_ivp`` schemes (``atol = rtol/100``). ``target``, when given, is
    the relative error the measured tail amplitude must reach: the run is then planned from it
    (:meth:`numerics.control.RunController.run_to_target`: ``sites``, ``dt_per_period`` and ``t_final`` are where
    the plan starts). ``precision`` is the state's float type: ``"longdouble"`` (numpy's extended
    type, 64-bit mantissa on x86) lowers the round-off floor of a tail, at the cost of scalar
    arithmetic; ``"double-double"`` (an unevaluated sum of two doubles, 106 bits, compiled only:
    :mod:`numerics._double_double`) lowers it further; fixed-step schemes only. The recorded signals are kept in double. ``kernel`` picks
    the code that integrates (:data:`numerics.compiled.KERNELS`): ``"auto"`` takes the compiled
    span where numba is installed and the scheme has one, else numpy. Both give the same numbers bit
    for bit, so the kernel is left out of :meth:`key`, which names a run's result in the cache."""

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
    chain: str = "woodpile"
    t_max: float = 6400.0
    dt: float | None = None
    rtol: float | None = None
    target: float | None = None
    precision: str = "double"
    kernel: str = "auto"
    params: tuple[tuple[str, float], ...] = ()
    law: Law | None = field(default=None, compare=False, repr=False)

    def key(self) -> dict:
        """What names the run's result in the cache: every field but the kernel (the same numbers bit
        for bit) and the law (named by the chain and ``params``, left out while empty)."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if f.name not in ("kernel", "law") and not (f.name == "params" and not self.params)}

    def lattice(self) -> Woodpile | Diatomic:
        """The chain this configuration runs (:data:`numerics.chains.LATTICES`): the paper's chain of
        its name, or the family of its generated ``law`` (whose parameters, by name, are ``params``;
        ``alpha`` and ``delta`` are then unused)."""
        name = self.chain if self.law is None else self.law.lattice
        if name not in LATTICES:
            raise ParameterError(f"unknown chain {self.chain!r}; known: {', '.join(LATTICES)}")
        return LATTICES[name].of(self.alpha, self.delta, self.eta, self.k, self.law)


PRECISIONS = {"double": np.float64, "longdouble": np.longdouble,
              compiled.DOUBLE_DOUBLE: np.float64}  # the state's array; a double-double's trailing parts are the scheme's
STATE_BYTES = {"double": 8, "longdouble": np.dtype(np.longdouble).itemsize, compiled.DOUBLE_DOUBLE: 16}


def state_type(cfg: SimulationConfig) -> type:
    """The float type of the state (ParameterError for an unknown precision or an adaptive scheme)."""
    if cfg.precision not in PRECISIONS:
        raise ParameterError(f"unknown precision {cfg.precision!r}: choose from {', '.join(PRECISIONS)}")
    if cfg.precision != "double" and cfg.integrator not in SPLITTINGS:
        raise ParameterError(f"precision {cfg.precision!r} needs a fixed-step scheme, not {cfg.integrator!r}")
    return PRECISIONS[cfg.precision]


@dataclass
class Record:
    """What a run recorded: ``signal[s]`` (the tail signal at ``signal_sites``), ``pulse[s]``
    (unwrapped pulse position from :class:`PulseLocator`, particle units) and ``minimum[s]`` (the
    unwrapped midpoint of the most compressed bond, the locator's crude input, kept for measurements
    that must not rest on the locator) at ``times[s]``; the bond strains of the final state at
    ``strain_sites``; ``length`` the domain in particle units. ``max_strain``: the largest bond strain
    of any sample (a bond strained past ``delta`` is open: it carries no force)."""

    times: np.ndarray
    signal: np.ndarray
    signal_sites: np.ndarray
    pulse: np.ndarray
    strain_sites: np.ndarray
    strain: np.ndarray
    length: int
    dt: float
    steps: int
    force_evals: int
    wall_s: float
    minimum: np.ndarray | None = None
    max_strain: float | None = None

    def until(self, fraction: float) -> "Record":
        """The record cut after ``fraction`` of its samples (tail signal and pulse tracks only)."""
        n = int(len(self.times) * fraction)
        return replace(self, times=self.times[:n], signal=self.signal[:n], pulse=self.pulse[:n],
                       minimum=None if self.minimum is None else self.minimum[:n])


def stiffest_frequency(chain: Woodpile | Diatomic, integrator: str, max_compression: float) -> float:
    """Bound on the fastest linear frequency the scheme must resolve: the whole chain's, or for the
    exact-linear splittings the contact part's alone."""
    if integrator in EXACT_LINEAR:
        if not hasattr(chain, "contact_frequency"):
            raise ParameterError(f"scheme {integrator!r} needs a chain with a linear resonator (the woodpile)")
        return chain.contact_frequency(max_compression)
    return chain.fastest_frequency(max_compression)


def time_step(chain: Woodpile | Diatomic, cfg: SimulationConfig, max_compression: float) -> float:
    """At most the shortest linear period at the largest compression / ``dt_per_period`` (or the
    forced ``cfg.dt``), and an exact divisor of ``sample_dt`` so that the samples fall on the recorded
    times. A fixed-step scheme is refused (ParameterError) where ``omega_max dt`` reaches its stability
    limit on ``x'' = -omega^2 x`` (:func:`numerics.integrators.stability_limit`)."""
    omega = stiffest_frequency(chain, cfg.integrator, max_compression)
    if cfg.dt is None:
        dt = 2 * np.pi / omega / cfg.dt_per_period
        dt = cfg.sample_dt / np.ceil(cfg.sample_dt / dt)
    else:
        dt, per_sample = cfg.dt, cfg.sample_dt / cfg.dt
        if abs(per_sample - round(per_sample)) > 1e-9 * per_sample:
            raise ParameterError(f"dt = {dt:g} must divide sample_dt = {cfg.sample_dt:g}")
    if cfg.integrator in SPLITTINGS:
        limit = stability_limit(SPLITTINGS[cfg.integrator])
        if omega * dt >= limit:
            raise ParameterError(f"dt = {dt:.4g} is unstable for {cfg.integrator}: omega_max dt = {omega * dt:.3g} "
                             f">= {limit:.3g} (omega_max = {omega:.4g}); use dt < {limit / omega:.4g}")
    return dt


# what a run holds at its peak, for the estimate before it starts (:func:`footprint`):
STATE_ARRAYS = 12  # arrays of the state's size at once: x, p, the force carried between samples, the window, a step's temporaries
RECORD_COPIES = 12  # the recorded samples at their peak: the list of samples, the record's stacked copy, the tail
# measurements' band-pass (a zero-padded complex spectrum) and per-pass series (numerics.measure); measured at
# 2048 sites to t = 1600: a band-passed diatomic run peaks at ~12x its signal's bytes, a woodpile run at ~6x


@dataclass(frozen=True)
class Footprint:
    """What a run would cost, estimated before it starts (:func:`footprint`): time ``steps``,
    ``cell_steps`` (steps times cells, the work) and the ``bytes`` its state and recorded samples
    hold at their peak. Infinite where the estimate leaves the double range."""

    steps: float
    cell_steps: float
    bytes: float


def footprint(cfg: SimulationConfig, max_compression: float, duration: float) -> Footprint:
    """Estimate of a run of ``cfg`` over ``duration`` from its largest initial compression, without
    building its state: the step of :func:`time_step` (the forced ``cfg.dt`` where given), a sample
    every ``sample_dt`` (:class:`Record`: the tail signal at every cell, three tracks). ParameterError
    for a domain the chain cannot fill or a scheme it cannot take (:func:`stiffest_frequency`)."""
    lattice = cfg.lattice()
    cells = lattice.cells(cfg.sites)
    with np.errstate(all="ignore"):  # extreme parameters: an infinite estimate, refused by the caller
        omega = stiffest_frequency(lattice, cfg.integrator, np.float64(max_compression))
        period = 2 * np.pi / np.float64(omega)
        dt = np.float64(cfg.dt) if cfg.dt is not None else np.minimum(cfg.sample_dt, period / cfg.dt_per_period)
        steps = np.float64(duration) / dt
        samples = np.float64(duration) / cfg.sample_dt + 1
        itemsize = STATE_BYTES.get(cfg.precision, 8)
        held = STATE_ARRAYS * 2.0 * cells * itemsize + RECORD_COPIES * samples * (cells + 3) * 8.0
        if not np.isfinite(steps) or steps < 0:  # NaN from a NaN compression: as costly as can be
            steps = np.inf
        return Footprint(float(steps), float(steps * cells), float(held))


def scheme_for(cfg: SimulationConfig, chain: Woodpile | Diatomic, window: MovingWindow) -> Scheme:
    """The scheme that advances a run of ``cfg``: the compiled span where ``cfg.kernel`` takes it
    (:func:`numerics.compiled.scheme_for`), else the registered numpy scheme (with ``cfg.rtol``)."""
    fast = compiled.scheme_for(cfg.kernel, chain, cfg.integrator, cfg.precision, window)
    if fast is not None:
        return fast
    if cfg.rtol is not None:
        return partial(SCHEMES[cfg.integrator], rtol=cfg.rtol, atol=cfg.rtol / 100)
    return SCHEMES[cfg.integrator]


Wave = tuple[Profile, Profile, Profile, Profile, float]  # u0, du0, v0, dv0, c of one run
SAMPLES_A_CALL = 64  # samples the compiled scheme takes in one call: the progress bar's stride


@dataclass
class Run:
    """Runs in progress on one state ``x[2, ..., C]`` (the chains' layout, :mod:`numerics.chains`):
    a :class:`Simulation` has no axis between the rows and the cells, a
    :class:`~numerics.batch.Batch` one axis of members.

    What a single run and a batch do is here, once: the steps (``scheme``, with ``cfg``'s
    ``sample_dt`` and window, at ``dt``), the moving window about each member's strain minimum, the
    samples (each member's tail signal, :class:`PulseLocator` track and ``minimum`` track), the
    count of steps and, on ``counter``, of force evaluations (one evaluation covers every member),
    and the records. The members share ``cfg``'s stepping and differ only in their chain's
    parameters, which ``chain`` holds as columns ``(B, 1)`` where they differ."""

    cfgs: list[SimulationConfig]
    chain: Woodpile | Diatomic
    x: np.ndarray
    p: np.ndarray
    dt: float
    counter: Counter
    moving_window: MovingWindow
    scheme: Scheme
    locators: list[PulseLocator]  # one per member, from its own pulse's width
    times: list = field(default_factory=list)
    signal: Rows = field(default_factory=Rows)  # a sample's tail signal a row
    pulse: list = field(default_factory=list)
    minimum: list = field(default_factory=list)
    steps: int = 0
    wall_s: float = 0.0
    a: np.ndarray | None = None  # the force at x, carried from one sample to the next
    max_strain: np.ndarray | float = -np.inf  # each member's largest bond strain over the samples (open contacts)

    @classmethod
    def _from_waves(cls, cfgs: list[SimulationConfig], waves: list[Wave], chain: Woodpile | Diatomic,
                    stack: Callable[[list[np.ndarray]], np.ndarray]) -> Self:
        """Each member from its leading-order wave at ``M/4``, in its precision (:func:`state_type`),
        its states put together by ``stack``; ``dt`` is the smallest of the members'
        (:func:`time_step`), which divides ``sample_dt`` since each is ``sample_dt`` over an integer."""
        cfg, M = cfgs[0], cfgs[0].sites
        lattices = [c.lattice() for c in cfgs]
        lattices[0].cells(M)  # refuses a domain the chain cannot fill (an odd diatomic M)
        states = [[y.astype(state_type(c)) for y in lattice.initial_state(*w, M, M / 4)]
                  for lattice, c, w in zip(lattices, cfgs, waves)]
        dt = min(time_step(lattice, c, float(np.max(np.abs(x)))) for lattice, c, (x, _) in zip(lattices, cfgs, states))
        window = MovingWindow(M, lattices[0].sites(M))
        run = cls(cfgs, chain, stack([x for x, _ in states]), stack([p for _, p in states]), dt,
                  force_for(chain, cfg.integrator), window, scheme_for(cfg, chain, window),
                  [PulseLocator.for_strain(lattice.strain(x)[1]) for lattice, (x, _) in zip(lattices, states)])
        run._record(Sampled.of_state(run.chain, run.x, run.widths), 1)
        return run

    @property
    def cfg(self) -> SimulationConfig:
        """The configuration whose stepping the members share (the first member's)."""
        return self.cfgs[0]

    @property
    def size(self) -> int:
        """The number of members."""
        return len(self.cfgs)

    @property
    def t(self) -> float:
        """The time of the last sample."""
        return self.times[-1]

    @property
    def widths(self) -> np.ndarray:
        """Each member's locator half width."""
        return np.array([locate.half_width for locate in self.locators], dtype=np.int64)

    def _record(self, sampled: Sampled, count: int) -> None:
        """Append the first ``count`` samples of ``sampled``, one ``sample_dt`` apart after the last
        (the first of a run at 0): each member's tail signal and pulse tracks, unwrapped."""
        positions, strain = self.chain.strain(self.x)
        h, shape = positions[1] - positions[0], strain.shape[:-1]
        located = np.stack([locate.centres(positions[sampled.least[:count, b]], h, sampled.member(b, count))
                            for b, locate in enumerate(self.locators)], axis=1)
        self.signal.extend(sampled.signal[:count])
        for s in range(count):
            last = (self.pulse[-1], self.minimum[-1]) if self.pulse else (None, None)
            self.times.append(self.t + self.cfg.sample_dt if self.times else 0.0)
            # one run's a scalar: cheaper to unwrap than a 0-d array
            self.pulse.append(unwrap(located[s].reshape(shape)[()], last[0], self.cfg.sites))
            self.minimum.append(unwrap(positions[sampled.least[s]].reshape(shape)[()], last[1], self.cfg.sites))
        if count:
            self.max_strain = np.maximum(self.max_strain, sampled.largest[:count].max(axis=0).reshape(shape)[()])

    def _window(self, xs: np.ndarray, ps: np.ndarray) -> None:
        """Each member's window (e:window) about its own strain minimum, once a sample (:mod:`numerics.window`)."""
        positions, strain = self.chain.strain(xs)
        w = self.moving_window(positions[np.argmin(strain, axis=-1)])
        xs *= w
        ps *= w

    def _numpy_samples(self, count: int) -> int:
        """``count`` spans of the numpy scheme, each sampled after it."""
        cfg = self.cfg
        hook = self._window if cfg.window else None
        for _ in range(count):
            self.x, self.p, _, self.a = self.scheme(self.counter, self.x, self.p, cfg.sample_dt, self.dt, hook,
                                                    a=self.a)
            self.steps += int(round(cfg.sample_dt / self.dt))
            if not np.all(np.isfinite(self.x)):
                self._non_finite()
            self._record(Sampled.of_state(self.chain, self.x, self.widths), 1)
        return count

    def _compiled_samples(self, count: int) -> int:
        """``count`` spans of the compiled scheme and their samples in one call."""
        cfg = self.cfg
        sampled = Sampled.empty(count, self.size, self.x.shape[-1], self.widths)
        self.a, done = self.scheme.samples(self.counter, self.x, self.p, cfg.sample_dt, self.dt, cfg.window,
                                           self.a, sampled)
        self.steps += (done + (done < count)) * int(round(cfg.sample_dt / self.dt))
        self._record(sampled, done)
        if done < count:
            self._non_finite()
        return done

    def _non_finite(self) -> None:
        """FloatingPointError: the last span left a non-finite state (the members it did, in a batch)."""
        bad = np.flatnonzero(~np.all(np.isfinite(self.x), axis=(0, -1)))
        members = f" of members {bad.tolist()}" if self.x.ndim > 2 else ""
        raise FloatingPointError(f"non-finite state{members} by t = {self.t + self.cfg.sample_dt:.4g}: "
                                 "the time step is unstable")

    def advance(self, duration: float, progress: bool = False) -> None:
        """Integrate every member ``duration`` more time units, sampling every ``sample_dt``; with
        ``progress``, a progress bar on stderr (shown once an advance has taken 3 s). The compiled
        scheme steps and samples ``SAMPLES_A_CALL`` samples a call."""
        cfg = self.cfg
        n = int(round(duration / cfg.sample_dt))
        batched = isinstance(self.scheme, compiled.CompiledScheme)
        start = time.perf_counter()
        with tqdm(total=n, desc=f"simulate {cfg.chain} {cfg.integrator}", unit="sample",
                  disable=not progress, delay=3.0, leave=False) as bar:
            while n > 0:
                done = (self._compiled_samples if batched else self._numpy_samples)(min(n, SAMPLES_A_CALL))
                n -= done
                bar.update(done)
        self.wall_s += time.perf_counter() - start

    def records(self) -> list[Record]:
        """One record per member; ``force_evals`` counts evaluations of the whole state (each covers
        every member) and ``wall_s`` is the member's share, the wall time over :attr:`size`."""
        n, samples = self.size, len(self.times)
        sites = self.chain.tail_signal(self.x)[0]
        strain_sites, strain = self.chain.strain(self.x)
        strain = strain.reshape(n, -1)
        signal = self.signal.array.reshape(samples, n, -1)
        pulse, minimum = (np.reshape(track, (samples, n)) for track in (self.pulse, self.minimum))
        times = np.array(self.times)
        stretched = np.reshape(self.max_strain, n).astype(float)
        return [Record(times, signal[:, b], sites, pulse[:, b], strain_sites, strain[b].astype(float),
                       self.cfg.sites, self.dt, self.steps, self.counter.calls, self.wall_s / n, minimum[:, b],
                       float(stretched[b]))
                for b in range(n)]


class Simulation(Run):
    """One run in progress, a :class:`Run` of one member: state ``x[2, C]``, time step, window and
    what has been recorded so far."""

    @classmethod
    def start(cls, cfg: SimulationConfig, u0: Profile, du0: Profile, v0: Profile, dv0: Profile,
              c: float) -> "Simulation":
        """Leading-order travelling wave (generated ``u0``, ``v0`` and derivatives) at ``M/4``."""
        return cls._from_waves([cfg], [(u0, du0, v0, dv0, c)], cfg.lattice(), lambda states: states[0])

    def advance(self, duration: float, progress: bool = True) -> None:
        """Integrate ``duration`` more time units, sampling every ``sample_dt``; a progress bar on
        stderr unless ``progress`` is false (:meth:`Run.advance`)."""
        super().advance(duration, progress)

    def record(self) -> Record:
        """What the run has recorded."""
        (record,) = self.records()
        return record


def simulate(cfg: SimulationConfig, u0: Profile, du0: Profile, v0: Profile, dv0: Profile, c: float,
             progress: bool = True) -> Record:
    """Run ``cfg.t_final`` from the leading-order wave and return the record."""
    sim = Simulation.start(cfg, u0, du0, v0, dv0, c)
    sim.advance(cfg.t_final, progress)
    return sim.record()


WARM_CELLS = 64  # the warm-up chain's cells: a short chain, as a loop is compiled once whatever its length


def compile_kernels() -> bool:
    """The compiled double-precision loops (numerics.compiled) made ready in this process: compiled,
    or loaded from numba's disk cache, by one sample of a woodpile of ``WARM_CELLS`` cells from a
    small pulse. Every fixed-step double run takes the same loops with the same argument types (the
    force's dispatch on the chain's kernel code is inside them), so a pool that runs this on one
    worker ahead of its runs has them compiled once, while its other workers do what needs none,
    instead of waiting on the compilation at their first runs (numerics._kernels.ready). Returns
    whether there are compiled loops (False, and nothing run, without numba)."""
    if not compiled.available():
        return False
    pulse = lambda z: 0.1 / np.cosh(z) ** 2
    slope = lambda z: -0.2 * np.tanh(z) / np.cosh(z) ** 2
    cfg = SimulationConfig(alpha=1.5, delta=5.0, eps=0.3, eta=0.4, sites=WARM_CELLS, t_final=0.5, sample_dt=0.5,
                           kernel="compiled")
    simulate(cfg, pulse, slope, pulse, slope, 1.0, progress=False)
    return True
