"""Many runs as one array: a batch dimension over parameters that share a time step.

The members of a :class:`Batch` are :class:`~numerics.simulate.SimulationConfig` s of one chain that
differ only in ``delta``, ``eps`` or ``k`` (the woodpile's spring). Their states are stacked into
``x[2, b, C]`` (the chains' layout, :mod:`numerics.chains`) and every step evaluates one kernel on
the whole stack, with the parameters that differ as columns ``(B, 1)``, so numpy's per-call
overhead is paid once per step, not once per run. The time
step is the smallest of the members' (:func:`~numerics.simulate.time_step`); each is ``sample_dt``
over an integer, so the smallest divides ``sample_dt`` too. Each member keeps its own moving window
and pulse track, and :meth:`Batch.records` gives one :class:`~numerics.simulate.Record` per member,
measured like a single run's (``numerics.measure``). A member run alone with the batch's ``dt``
gives the same numbers: the kernels are elementwise, and a broadcast column does what a scalar does.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, fields, replace

import numpy as np

from .chains import Profile
from .integrators import Counter, Scheme, force_for
from .simulate import PulseLocator, Record, SimulationConfig, scheme_for, time_step, unwrap
from .window import MovingWindow

BATCHED = ("delta", "eps", "k")  # what may differ between members

Wave = tuple[Profile, Profile, Profile, Profile, float]  # u0, du0, v0, dv0, c of one member


def batched_chain(cfgs: list[SimulationConfig]):
    """One chain object whose :data:`BATCHED` parameters that differ between members are columns
    ``(B, 1)``, one row per member; the others are the members' common scalars (a pass against a
    broadcast column costs ~2x one against a scalar, and the kernels keep their scalar fast paths)."""
    chains = [c.lattice() for c in cfgs]
    kind = type(chains[0])

    def value(name: str):
        column = np.array([[getattr(ch, name)] for ch in chains])
        return column if name in BATCHED and np.any(column != column[0]) else getattr(chains[0], name)
    return kind(**{f.name: value(f.name) for f in fields(kind)})


def check_members(cfgs: list[SimulationConfig]) -> None:
    """Members must differ only in :data:`BATCHED` parameters (ValueError otherwise)."""
    if not cfgs:
        raise ValueError("an empty batch")
    first = replace(cfgs[0], **{name: 0.0 for name in BATCHED})
    for cfg in cfgs[1:]:
        if replace(cfg, **{name: 0.0 for name in BATCHED}) != first:
            raise ValueError(f"batch members may differ only in {', '.join(BATCHED)}")


@dataclass
class Batch:
    """Runs in progress as one array: ``x[:, b]`` is member ``b``'s state (see module docstring)."""

    cfgs: list[SimulationConfig]
    chain: object
    x: np.ndarray
    p: np.ndarray
    dt: float
    counter: Counter
    moving_window: MovingWindow
    scheme: Scheme
    times: list = field(default_factory=list)
    signal: list = field(default_factory=list)
    pulse: list = field(default_factory=list)
    minimum: list = field(default_factory=list)
    steps: int = 0
    wall_s: float = 0.0
    a: np.ndarray | None = None  # the force at x, carried from one sample to the next
    locators: list[PulseLocator] = field(default_factory=list)  # one per member, from its own pulse's width

    @classmethod
    def start(cls, cfgs: list[SimulationConfig], waves: list[Wave]) -> "Batch":
        """Each member from its leading-order wave at ``M/4``; the batch's ``dt`` is the smallest of
        the members' (or the ``dt`` they all force)."""
        check_members(cfgs)
        singles = [c.lattice() for c in cfgs]
        M = cfgs[0].sites
        states = [ch.initial_state(*w, M, M / 4) for ch, w in zip(singles, waves)]
        dt = min(time_step(ch, c, float(np.max(np.abs(x)))) for ch, c, (x, _) in zip(singles, cfgs, states))
        chain = batched_chain(cfgs)
        x = np.stack([s[0] for s in states], axis=1)
        p = np.stack([s[1] for s in states], axis=1)
        window = MovingWindow(M, singles[0].sites(M))
        locators = [PulseLocator.for_strain(ch.strain(s[0])[1]) for ch, s in zip(singles, states)]
        batch = cls(cfgs, chain, x, p, dt, force_for(chain, cfgs[0].integrator), window,
                    scheme_for(cfgs[0], chain, window), locators=locators)
        batch._sample(0.0)
        return batch

    @property
    def size(self) -> int:
        return len(self.cfgs)

    @property
    def t(self) -> float:
        return self.times[-1]

    def _sample(self, t: float) -> None:
        positions, strain = self.chain.strain(self.x)
        M = self.cfgs[0].sites
        last = (self.pulse[-1], self.minimum[-1]) if self.pulse else (None, None)
        located = np.array([locate(positions, s) for locate, s in zip(self.locators, strain)])
        self.times.append(t)
        self.signal.append(self.chain.tail_signal(self.x)[1].copy())
        self.pulse.append(unwrap(located, last[0], M))  # per member
        self.minimum.append(unwrap(positions[np.argmin(strain, axis=-1)], last[1], M))

    def _window(self, xs: np.ndarray, ps: np.ndarray) -> None:
        """Each member's window (e:window) about its own strain minimum."""
        positions, strain = self.chain.strain(xs)
        n_max = positions[np.argmin(strain, axis=-1)]
        w = self.moving_window(n_max)
        xs *= w
        ps *= w

    def advance(self, duration: float) -> None:
        """Integrate every member ``duration`` more time units, sampling every ``sample_dt``."""
        cfg = self.cfgs[0]
        hook = self._window if cfg.window else None
        start = time.perf_counter()
        for _ in range(int(round(duration / cfg.sample_dt))):
            self.x, self.p, _, self.a = self.scheme(self.counter, self.x, self.p, cfg.sample_dt, self.dt, hook,
                                                    a=self.a)
            self.steps += int(round(cfg.sample_dt / self.dt))
            bad = ~np.all(np.isfinite(self.x), axis=(0, -1))
            if bad.any():
                raise FloatingPointError(f"non-finite state of members {np.flatnonzero(bad).tolist()} by "
                                         f"t = {self.t + cfg.sample_dt:.4g}: the time step is unstable")
            self._sample(self.t + cfg.sample_dt)
        self.wall_s += time.perf_counter() - start

    def records(self) -> list[Record]:
        """One record per member; ``force_evals`` counts batched evaluations (each covers every member)
        and ``wall_s`` is the member's share, the batch's wall time over its size."""
        sites = self.chain.tail_signal(self.x)[0]
        strain_sites, strain = self.chain.strain(self.x)
        times, signal, pulse, minimum = (np.array(a) for a in (self.times, self.signal, self.pulse, self.minimum))
        return [Record(times, signal[:, b], sites, pulse[:, b], strain_sites, strain[b].copy(),
                       self.cfgs[0].sites, self.dt, self.steps, self.counter.calls, self.wall_s / self.size,
                       minimum[:, b]) for b in range(self.size)]


def simulate_batch(cfgs: list[SimulationConfig], waves: list[Wave]) -> list[Record]:
    """Run every member ``t_final`` (they must share it) and return their records."""
    batch = Batch.start(cfgs, waves)
    batch.advance(cfgs[0].t_final)
    return batch.records()
