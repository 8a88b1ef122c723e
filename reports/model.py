"""Any lattice model's travelling waves: what the workbench computes for a model from its generated
functions alone, with no adapter written for it.

A :class:`ModelWave` binds a :class:`~nanoptera.derive.lattice.Model` (a shipped one by name, or a
user's) to the solver and the exact-core asymptotics: the speed eps stands for (1:u00, e:leading),
the travelling wave solved directly (numerics.nanopteron: its one-sided tail), the Stokes jump on
the exact eta = 0 core (numerics.asymptotics), and the derivation's steps
(``derive.derivation``). The paper's chains have adapters that go further
(:class:`~reports.adapter.Chain`: simulations, the published formulas, the report); their solver
goes through here too.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from nanoptera.derive.generate import TravellingWaveFunctions
from nanoptera.derive.lattice import Model
from nanoptera.derive.numeric import travelling_wave_functions
from nanoptera.errors import ParameterError
from nanoptera.numerics import asymptotics, bind, nanopteron

from . import results


@dataclass(frozen=True)
class ModelWave:
    """A model's travelling waves, by its parameters' values (``values``: every parameter by name,
    :meth:`values` fills in the defaults and checks the ranges)."""

    model: Model

    @property
    def name(self) -> str:
        return self.model.name

    @cached_property
    def functions(self) -> TravellingWaveFunctions:
        """The model's generated travelling-wave functions (derive.numeric, disk-cached)."""
        return travelling_wave_functions(self.model)

    def values(self, given: dict[str, float | None]) -> dict[str, float]:
        """Every parameter's value (:meth:`~nanoptera.derive.lattice.Model.values`): ``given`` where
        not None, else the default; ModelError for one outside its range or unknown."""
        return self.model.values(given)

    def speed(self, values: dict[str, float], eps: float) -> float:
        """``c_eps`` (1:u00, e:leading): the speed the long-wave parameter eps stands for."""
        law = {name: values[name] for name in self.functions.law_parameters}
        return float(self.functions.c_eps(**law, epsilon=eps))

    def nanopteron(self, values: dict[str, float], *, speed: float, precision: str = "double",
                   solution: bool = False) -> dict:
        """The travelling wave at ``speed`` solved directly (numerics.nanopteron): its one-sided tail
        (``amplitude_v``, signed where the family's tail changes sign; None where unresolved, with
        ``raw_amplitude_v`` and the ``floor``), every tail wavenumber's, and how it was solved;
        ``solution``: also the :class:`~numerics.nanopteron.Nanopteron` (key ``solution``)."""
        sol = nanopteron.solve(bind.problem(self.functions, values, speed=speed, precision=precision), precision)
        out = results.solved_wave(sol, self.model.family.interfering, {"chain": self.name, **values})
        return out | ({"solution": sol} if solution else {})

    def predictor(self, values: dict[str, float], speed: float, precision: str = "double",
                  formula_wavenumber: float | None = None) -> asymptotics.StokesPredictor:
        """The exact-core predictor (numerics.asymptotics) of the wave at ``speed``: its problem, the
        outer expansion or the light equations, and the formula's wavenumber where one is known
        (needed only to switch the matched wavenumber off)."""
        how = {"speed": speed, "precision": precision}
        return asymptotics.stokes_predictor(bind.problem(self.functions, values, **how), formula_wavenumber,
                                           precision, bind.outer_system(self.functions, values, **how),
                                           bind.light_system(self.functions, values))

    def predict_exact(self, values: dict[str, float], *, speed: float,
                      corrections: asymptotics.Corrections = asymptotics.Corrections()) -> dict:
        """The tail predicted on the exact eta = 0 core at ``speed`` with ``corrections``
        (:func:`reports.results.exact_prediction`). ParameterError for the matched wavenumber
        switched off: without a published formula there is no other wavenumber to take."""
        if not corrections.matched_wavenumber:
            raise ParameterError(f"the {self.name} model has no published formula's wavenumber: the exact core "
                                 "takes the matched one")
        return results.exact_prediction(self.name, speed, self.predictor(values, speed), corrections)

    def derivation(self) -> list[tuple[str, str, object]]:
        """The derivation's steps (derive.derivation): the lattice to the singulant and prefactor."""
        from nanoptera.derive.derivation import derive

        return derive(self.model).steps()
