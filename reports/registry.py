"""Every chain's adapter (:class:`~reports.adapter.Chain`), registered once, by name."""
from __future__ import annotations

from functools import lru_cache

from nanoptera.derive.models import SHIPPED
from nanoptera.errors import ParameterError
from nanoptera.numerics.control import PLANNED_START

from .adapter import Chain
from .modelchain import ModelChain
from .diatomic import DIATOMIC
from .woodpile import WOODPILE

CHAINS: dict[str, Chain] = {chain.name: chain for chain in (WOODPILE, DIATOMIC)}


def chain(name: str) -> Chain:
    """The adapter of the chain called ``name`` (a configuration's ``chain``): the paper's chain's own,
    or for any other shipped model the generated one (reports.modelchain)."""
    if name in CHAINS:
        return CHAINS[name]
    if name in SHIPPED:
        return _model_chain(name)
    raise ParameterError(f"unknown chain {name!r}; known: {', '.join(SHIPPED)}")


@lru_cache(maxsize=None)
def _model_chain(name: str) -> Chain:
    return ModelChain(name)


def with_command(command: str) -> list[str]:
    """The chains that answer a chain-specific command (``lambda``, ``antiresonance``)."""
    return [name for name, c in CHAINS.items() if command in c.commands]


FIGURE_TARGET = 1e-2  # tail-amplitude error of a figure's run: 1% is a twentieth of a marker on its log axis
FIGURE_RUN = PLANNED_START | {"target": FIGURE_TARGET}  # every figure's run is planned; the CLI's sweeps share them
