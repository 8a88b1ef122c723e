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

from functools import cached_property
from typing import TYPE_CHECKING

from nanoptera.derive.generate import TravellingWaveFunctions
from nanoptera.derive.models import SHIPPED, parameters
from nanoptera.derive.numeric import travelling_wave_functions
from nanoptera.derive.parameters import check_rest_state
from nanoptera.derive.parameters import values as parameter_values
from nanoptera.errors import NanopteraError, ParameterError
from nanoptera.numerics import asymptotics, bind, nanopteron

from . import results

SOLVER_PRECISIONS = ("double", "longdouble")  # the solver in double, in long double where double leaves the tail unresolved

if TYPE_CHECKING:
    from nanoptera.derive.lattice import Model


class ModelWave:
    """A model's travelling waves, by its parameters' values (``values``: every parameter by name,
    :meth:`values` fills in the defaults and checks the ranges). ``spec``: a shipped model's name, a
    model file's path or a :class:`~nanoptera.derive.lattice.Model`; a shipped one's solver needs no
    SymPy once its functions are cached (the model itself is built only where asked for)."""

    def __init__(self, spec: str | Model) -> None:
        self.spec = spec

    @cached_property
    def model(self) -> Model:
        from nanoptera.derive.models import model

        return model(self.spec)

    @property
    def name(self) -> str:
        return self.spec if isinstance(self.spec, str) and self.spec in SHIPPED else self.model.name

    @cached_property
    def functions(self) -> TravellingWaveFunctions:
        """The model's generated travelling-wave functions (derive.numeric, disk-cached)."""
        return travelling_wave_functions(self.spec)

    def values(self, given: dict[str, float | None]) -> dict[str, float]:
        """Every parameter's value (:meth:`~nanoptera.derive.lattice.Model.values`, checked here on
        the generated functions): ``given`` where not None, else the default; ModelError for one
        outside its range or unknown, or where the rest state has no KdV limit at these values."""
        out = parameter_values(self.name, parameters(self.spec), given)
        law = {name: out[name] for name in self.functions.law_parameters}
        check_rest_state(self.name, *(complex(d(**law)) for d in self.functions.rest))
        return out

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
        sol = self.solve(values, speed=speed, precision=precision)
        out = results.solved_wave(sol, self.functions.interfering, {"chain": self.name, **values})
        return out | ({"solution": sol} if solution else {})

    def resolved(self, values: dict[str, float], *, speed: float) -> dict:
        """:meth:`nanopteron` in double, then in long double (its round-off floor ~1e3 lower) where
        double leaves the tail under its floor."""
        for precision in SOLVER_PRECISIONS:
            out = self.nanopteron(values, speed=speed, precision=precision)
            if out["resolved"]:
                break
        return out

    def antiresonances(self, values: dict[str, float], *, speed: float, eta_min: float, eta_max: float,
                       points: int, method: str = "solver") -> dict:
        """The etas in ``[eta_min, eta_max]`` where the tail of the wave at ``speed`` vanishes (the
        anti-resonances, e:ortho, where the family's two singularities interfere), found from its
        sign at ``points`` etas: ``method`` ``"solver"``, the solver's projected tail, each sign change
        refined by Brent's method; ``"asymptotic"``, the exact-core prediction's light response, at one
        order held through each zero (reports.roots)."""
        from .roots import held_order_zeros_between, memoized_orders, projected_tail, zeros_between

        if not self.functions.interfering:
            raise ParameterError(f"the {self.name} model's tail has one singularity's contribution: it does not "
                                 "vanish between resonances (no anti-resonances)")
        if method == "solver":
            value = projected_tail(lambda h: self.resolved(values | {"eta": h}, speed=speed))
            zeros = zeros_between(value, eta_min, eta_max, points)
        elif method == "asymptotic":
            orders = memoized_orders(lambda h, up_to: self.light_orders(values | {"eta": h}, speed, up_to),
                                     asymptotics.MAX_ORDER)
            zeros = held_order_zeros_between(orders, eta_min, eta_max, points)
        else:
            raise ParameterError(f"anti-resonances by {method!r}: a model's are found by the solver or the asymptotics")
        return {"speed": speed, "method": method, "zeros": zeros, "eta_min": eta_min, "eta_max": eta_max,
                "points": points}

    def light_orders(self, values: dict[str, float], speed: float,
                     up_to: int = asymptotics.MAX_ORDER) -> list[tuple[int, float]] | None:
        """The exact-core prediction's light response at every order of its outer expansion up to
        ``up_to`` (``StokesPredictor.light_orders``), None where there is no outer expansion at these values."""
        try:
            return self.predictor(values, speed).light_orders(up_to=up_to)
        except NanopteraError:  # Newton's method fails past the first order: no series here
            return None

    def solve(self, values: dict[str, float], *, speed: float, precision: str = "double") -> nanopteron.Nanopteron:
        """The solver's :class:`~numerics.nanopteron.Nanopteron` of the wave at ``speed``."""
        return nanopteron.solve(bind.problem(self.functions, values, speed=speed, precision=precision), precision)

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
