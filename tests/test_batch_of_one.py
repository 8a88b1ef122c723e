"""A single run and a batch share one stepping, sampling and counting path: bit for bit, each way.

:class:`~nanoptera.numerics.simulate.Simulation` against a :class:`~nanoptera.numerics.batch.Batch`
of one, and each member of a batch against a lone run at the batch's ``dt``, over both chains, both
kernels, the schemes and precisions a run takes, with the window on and off; and the force count,
which must be the steps times the scheme's evaluations a step, plus the one force that starts a run.
The starting wave is a smooth compressive kink, not a travelling-wave solution: any pulse serves a
bit-for-bit comparison.
"""
from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest
from conftest import needs_numba

from nanoptera.numerics import compiled
from nanoptera.numerics.batch import Batch
from nanoptera.numerics.integrators import SPLITTINGS
from nanoptera.numerics.simulate import Record, Simulation, SimulationConfig


def kink(x: np.ndarray) -> np.ndarray:
    return -(1.0 + np.tanh(x / 2.0))


def dkink(x: np.ndarray) -> np.ndarray:
    return -0.5 / np.cosh(x / 2.0) ** 2


WAVE = (kink, dkink, kink, dkink, 1.5)  # u0, du0, v0, dv0, c: bond strains down to -0.5
BASE = {"woodpile": SimulationConfig(1.5, 5.0, 0.3, 0.3, 1.0, sites=64, t_final=20.0, dt_per_period=12.0),
        "diatomic": SimulationConfig(1.5, 5.0, 0.5, 0.5, chain="diatomic", sites=64, t_final=20.0,
                                     sample_dt=0.25, dt_per_period=12.0)}
NEEDS_NUMBA = needs_numba
KERNELS = ["numpy", pytest.param("compiled", marks=NEEDS_NUMBA)]
# schemes and precisions beyond the compiled kick-drift ones, numpy only: (chain, changes)
EXTRA = [("woodpile", {"precision": "longdouble"}),
         ("diatomic", {"precision": "longdouble", "integrator": "blanes_moan4"}),
         ("woodpile", {"integrator": "resonator4"}),
         ("woodpile", {"integrator": "resonator", "precision": "longdouble", "window": False}),
         ("diatomic", {"integrator": "dop853", "rtol": 1e-8, "t_final": 5.0})]


def single(cfg: SimulationConfig) -> tuple[Simulation, Record]:
    sim = Simulation.start(cfg, *WAVE)
    sim.advance(cfg.t_final, progress=False)
    return sim, sim.record()


def batch(cfgs: list[SimulationConfig]) -> tuple[Batch, list[Record]]:
    runs = Batch.start(cfgs, [WAVE] * len(cfgs))
    runs.advance(cfgs[0].t_final)
    return runs, runs.records()


def assert_same_record(a: Record, b: Record) -> None:
    """Every field but the wall time equal, arrays in value, dtype and shape."""
    for name in (f.name for f in fields(Record) if f.name != "wall_s"):
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y), name
        else:
            assert x == y, name


def configs() -> list:
    grid = [pytest.param(chain, kernel, {"integrator": scheme, "window": window},
                         id=f"{chain}-{kernel}-{scheme}-{'window' if window else 'open'}",
                         marks=[NEEDS_NUMBA] if kernel == "compiled" else [])
            for chain in BASE for kernel in ("numpy", "compiled") for scheme in ("verlet", "blanes_moan4")
            for window in (True, False)]
    extra = [pytest.param(chain, "numpy", change, id=f"{chain}-" + "-".join(map(str, change.values())))
             for chain, change in EXTRA]
    return grid + extra


@pytest.mark.parametrize("chain, kernel, change", configs())
def test_simulation_is_a_batch_of_one(chain, kernel, change):
    cfg = replace(BASE[chain], kernel=kernel, **change)
    sim, one = single(cfg)
    runs, (member,) = batch([cfg])
    assert runs.dt == sim.dt and runs.x.dtype == sim.x.dtype
    assert np.array_equal(runs.x[:, 0], sim.x) and np.array_equal(runs.p[:, 0], sim.p)
    assert_same_record(one, member)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("chain, scheme, members", [
    ("woodpile", "verlet", [{}, {"delta": 4.0, "k": 2.0}, {"eps": 0.25}]),
    ("woodpile", "blanes_moan4", [{"k": 1.3}, {"delta": 6.0}]),
    ("diatomic", "verlet", [{}, {"delta": 4.0, "eps": 0.4}]),
])
def test_batch_member_is_a_lone_simulation_at_the_batch_dt(chain, scheme, members, kernel):
    cfgs = [replace(BASE[chain], integrator=scheme, kernel=kernel, **m) for m in members]
    runs, records = batch(cfgs)
    assert runs.size == len(cfgs)
    for b, (cfg, rec) in enumerate(zip(cfgs, records)):
        sim, one = single(replace(cfg, dt=runs.dt))
        assert np.array_equal(runs.x[:, b], sim.x) and np.array_equal(runs.p[:, b], sim.p)
        assert_same_record(one, rec)  # dt too: the lone run's forced dt is the batch's


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("scheme", list(SPLITTINGS))
def test_force_evaluations_are_steps_times_evaluations_a_step(scheme, kernel):
    """One force starts the run; after it each step costs the splitting's evaluations and each sample
    one more (the force at the state the window left, :mod:`numerics.window`), the force being
    carried from one sample, and from one ``advance``, to the next (first same as last)."""
    if kernel == "compiled" and scheme not in compiled.SCHEMES:
        pytest.skip(f"{scheme} has no compiled kernel")
    cfg = replace(BASE["woodpile"], integrator=scheme, kernel=kernel, t_final=10.0)
    sim = Simulation.start(cfg, *WAVE)
    sim.advance(4.0, progress=False)
    sim.advance(6.0, progress=False)
    rec = sim.record()
    assert rec.steps == round(cfg.t_final / rec.dt) == round(cfg.sample_dt / rec.dt) * (len(rec.times) - 1)
    spans = len(rec.times) - 1
    assert rec.force_evals == rec.steps * SPLITTINGS[scheme].evaluations + spans + 1
    _, (member, _) = batch([cfg, replace(cfg, delta=4.0)])  # each batched evaluation covers every member
    assert member.force_evals == member.steps * SPLITTINGS[scheme].evaluations + len(member.times) - 1 + 1
