"""Many runs as one array: a batch dimension over parameters that share a time step.

The members of a :class:`Batch` are :class:`~numerics.simulate.SimulationConfig` s of one chain that
differ only in ``delta``, ``eps`` or ``k`` (the woodpile's spring). Their states are stacked into
``x[2, b, C]`` (the chains' layout, :mod:`numerics.chains`) and every step evaluates one kernel on
the whole stack, with the parameters that differ as columns ``(B, 1)``, so numpy's per-call
overhead is paid once per step, not once per run. The time step is the smallest of the members'
(:func:`~numerics.simulate.time_step`); each is ``sample_dt`` over an integer, so the smallest
divides ``sample_dt`` too. A batch is a :class:`~numerics.simulate.Run` with an axis of members,
stepped, sampled and counted by the code a :class:`~numerics.simulate.Simulation` (a run of one)
takes: each member keeps its own moving window and pulse track, and :meth:`Batch.records` gives one
:class:`~numerics.simulate.Record` per member, measured like a single run's (``numerics.measure``).
A member run alone with the batch's ``dt`` gives the same numbers: the kernels are elementwise, and
a broadcast column does what a scalar does.
"""
from __future__ import annotations

from dataclasses import fields, replace
from functools import partial

import numpy as np

from .chains import Diatomic, Woodpile
from .simulate import Record, Run, SimulationConfig, Wave

BATCHED = ("delta", "eps", "k")  # what may differ between members


def batched_chain(cfgs: list[SimulationConfig]) -> Woodpile | Diatomic:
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


class Batch(Run):
    """Runs in progress as one array: ``x[:, b]`` is member ``b``'s state (see module docstring)."""

    @classmethod
    def start(cls, cfgs: list[SimulationConfig], waves: list[Wave]) -> "Batch":
        """Each member from its leading-order wave at ``M/4``; the batch's ``dt`` is the smallest of
        the members' (or the ``dt`` they all force)."""
        check_members(cfgs)
        return cls._from_waves(cfgs, waves, batched_chain(cfgs), partial(np.stack, axis=1))


def simulate_batch(cfgs: list[SimulationConfig], waves: list[Wave]) -> list[Record]:
    """Run every member ``t_final`` (they must share it) and return their records."""
    batch = Batch.start(cfgs, waves)
    batch.advance(cfgs[0].t_final)
    return batch.records()
