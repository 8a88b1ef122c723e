"""A model's named parameters, known without SymPy: what the command line offers as options before
it builds a model (derive.models), and what a model checks its values against.

The families' own parameters are here too: the mass ratio's square root ``eta`` of both families and
the resonator spring ``k`` of the woodpile's (1:gov1-1:gov2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from nanoptera.errors import ModelError


@dataclass(frozen=True)
class Parameter:
    """A named parameter of a force law: its default, its range ``[low, high]`` (``low`` excluded
    where ``open_low``) and what it means."""

    name: str
    default: float
    low: float
    high: float
    meaning: str = ""
    open_low: bool = False

    @property
    def symbol(self):
        """The parameter's SymPy symbol (positive)."""
        import sympy as sp

        return sp.Symbol(self.name, positive=True)

    @property
    def range(self) -> str:
        """``[low, high]`` as written, ``(`` where ``low`` is excluded."""
        return f"{'(' if self.open_low else '['}{self.low:g}, {self.high:g}]"

    def check(self, value: float) -> None:
        """ModelError naming the parameter and its range for a value outside it."""
        below = value <= self.low if self.open_low else value < self.low
        if not math.isfinite(value) or below or value > self.high:
            raise ModelError(f"{self.name} must lie in {self.range}, got {value:g}")


def values(model: str, parameters: tuple[Parameter, ...], given: dict[str, float | None]) -> dict[str, float]:
    """Every one of ``parameters``' values: ``given`` where not None, else its default, each checked
    against its range; ModelError naming ``model`` for a name it does not have."""
    unknown = sorted(set(given) - {p.name for p in parameters})
    if unknown:
        raise ModelError(f"model {model} has no parameter {', '.join(unknown)} "
                         f"(its parameters: {', '.join(p.name for p in parameters)})")
    out = {p.name: p.default for p in parameters} | {name: float(x) for name, x in given.items() if x is not None}
    for p in parameters:
        p.check(out[p.name])
    return out


def check_rest_state(model: str, slope: complex, curvature: complex) -> None:
    """ModelError unless the rest state ``r = 0`` has a KdV long-wave limit: ``T'(0) = slope > 0``
    (it carries sound) and ``T''(0) = curvature != 0`` (a quadratic nonlinearity balances the
    dispersion), each a finite real number."""
    real = lambda z: z.imag == 0 and math.isfinite(z.real)
    shown = lambda z: f"{z.real:g}" if real(z) else str(z)
    slope, curvature = complex(slope), complex(curvature)
    if not (real(slope) and slope.real > 0):
        raise ModelError(f"model {model}: a KdV long-wave limit needs T'(0) > 0 (a rest state that "
                         f"carries sound); here T'(0) = {shown(slope)}")
    if not real(curvature) or curvature == 0:
        raise ModelError(f"model {model}: a KdV long-wave limit needs T''(0) != 0 (a quadratic "
                         f"nonlinearity); here T''(0) = {shown(curvature)}")


ETA = Parameter("eta", 0.3, 0.0, 1e12, "mass ratio's square root: light mass eta^2, heavy mass 1", open_low=True)
K = Parameter("k", 1.0, 0.0, 1e12, "resonator spring (the paper does not state it)", open_low=True)
FAMILY_PARAMETERS: dict[str, tuple[Parameter, ...]] = {"period-two": (ETA,), "resonator": (K, ETA)}
"""Each family's own parameters, by the family's name (derive.lattice.FAMILIES)."""
