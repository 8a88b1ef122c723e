"""A model's published-style formula: the far field on its KdV leading order, one class per family.

The resonator family's is the woodpile's (e:woodpile_sn, ``derive.woodpile``), with its light equation's
linear inner problem; the period-two family's sums the switched-on exponentials of the singularities
(e:4singularities, e:diatomicamp; ``derive.far_field``), where each inner problem gives Lambda in closed
form. Either predicts the one-sided tail of ``v`` at a wave's ``eps`` and speed.
"""
from __future__ import annotations

from dataclasses import dataclass

from nanoptera.derive import far_field
from nanoptera.derive.generate import FarFieldFunctions, WoodpileFunctions
from nanoptera.derive.numeric import far_field_functions, woodpile
from nanoptera.errors import ParameterError, PredictionError


@dataclass(frozen=True)
class KdVFormula:
    """A far-field formula on the KdV leading order: its generated ``functions`` and equation ``label``."""

    functions: WoodpileFunctions | FarFieldFunctions
    label = ""

    def c_eps(self, law: dict[str, float], eps: float) -> float:
        """The leading order's speed (1:u00, e:leading), at which the formula's wave moves."""
        return float(self.functions.c_eps(**law, epsilon=eps))

    def antiresonances(self, law: dict[str, float], eps: float, eta_min: float, eta_max: float) -> list[float]:
        """The eta in ``[eta_min, eta_max]`` where the formula's tail vanishes at c_eps (e:ortho): none
        where one pair of singularities makes it, so ParameterError unless a family's formula has two."""
        raise ParameterError(f"the {self.label} formula's tail has one pair of singularities: it never vanishes, "
                             "there is no orthogonality condition (e:ortho is the period-two family's)")


@dataclass(frozen=True)
class ResonatorFormula(KdVFormula):
    """e:woodpile_sn on the KdV leading order, for any law of the resonator family."""

    functions: WoodpileFunctions
    label = "e:woodpile_sn"

    def predict(self, law: dict[str, float], eps: float, eta: float, k: float, speed: float) -> dict:
        """The one-sided tail of ``v`` at ``eps`` and ``speed``, its wavenumber, exponent and Lambda."""
        f = self.functions
        q = float(f.wavenumber(eta=eta, k=k, c=speed))
        return {"speed": speed, "wavenumber": q, "frequency": speed * q,
                "exponent": float(f.exponent(epsilon=eps, eta=eta, k=k, c=speed)),
                "Lambda": complex(f.Lambda(**law, k=k, c=speed)),
                "amplitude_v": float(f.amplitude(**law, epsilon=eps, eta=eta, k=k, c=speed))}


@dataclass(frozen=True)
class PeriodTwoFormula(KdVFormula):
    """e:diatomicamp for any law of the period-two family whose inner problems give Lambda."""

    functions: FarFieldFunctions
    label = "e:diatomicamp"

    def predict(self, law: dict[str, float], eps: float, eta: float, k: float, speed: float) -> dict:
        """The tail of ``v`` at ``eps`` and ``speed`` (``k`` unused: no resonator), its wavenumber,
        exponent, the interference angle ``theta`` and Lambda at ``xi_1-``."""
        ff = far_field.far_field(self.functions, law, eps, eta, speed)
        if ff.amplitude == 0.0:
            raise PredictionError(f"the formula's tail is 10^{ff.log10_amplitude:.1f}, below the smallest double "
                                  f"(exponent Re(chi)/eta = {ff.exponent:.4g})")
        return {"speed": speed, "wavenumber": ff.wavenumber, "frequency": speed * ff.wavenumber,
                "exponent": ff.exponent, "theta": ff.phase_difference, "Lambda": next(iter(ff.Lambda.values())),
                "amplitude_v": ff.amplitude}

    def antiresonances(self, law: dict[str, float], eps: float, eta_min: float, eta_max: float) -> list[float]:
        """Where the two upper singularities' contributions cancel at c_eps (e:ortho, derive.far_field)."""
        return far_field.antiresonances(self.functions, law, eps, self.c_eps(law, eps), eta_min, eta_max)


Formula = ResonatorFormula | PeriodTwoFormula


def formula_of(spec, linear_light: bool) -> Formula | None:
    """The model's formula by its family; None where the derivation gives no far field
    (derive.numeric.far_field_absence says why)."""
    if linear_light:
        return ResonatorFormula(woodpile(spec))
    functions = far_field_functions(spec)
    return None if functions is None else PeriodTwoFormula(functions)
