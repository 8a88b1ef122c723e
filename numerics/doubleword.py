"""The double-double numbers' part that needs no compiler: the double-double nearest an exact value,
for the parameters and constants the compiled double-double loops (:mod:`numerics._double_double`)
are handed."""
from __future__ import annotations

from fractions import Fraction


def nearest(value: Fraction) -> tuple[float, float]:
    """``value`` rounded to a double-double: its nearest double and the nearest double to the rest."""
    hi = float(value)
    return hi, float(value - Fraction(hi))
