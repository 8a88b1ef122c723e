"""The adapter of a model with none of its own: its simulations composed from its generated functions
(``derive.numeric.model_functions``: the force law, the leading order, the linear branches) and
joined, as the paper's chains' are, with the solver and the exact-core prediction at each run's
measured speed (:class:`~reports.adapter.Chain`).

The simulator works with compression pulses (its moving window and pulse locator follow the most
compressed bond): a law whose solitary waves are extensions (``T''(0) > 0``, the FPUT law) is run
mirrored, ``u -> -u`` and ``T(r) -> -T(-r)``, the same motion, its tail the law's turned over.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from nanoptera.derive.generate import ModelFunctions, TravellingWaveFunctions
from nanoptera.derive.numeric import far_field_absence, model_functions, travelling_wave_functions
from nanoptera.errors import ParameterError, PredictionError
from nanoptera.numerics.chains import Law
from nanoptera.numerics.lawprogram import LawProgram, NoProgram, law_program
from nanoptera.numerics.control import Measured, Profiles
from nanoptera.numerics.measure import TailBranch, resonant_wavenumber
from nanoptera.numerics.simulate import SimulationConfig

from .adapter import Chain
from .formula import Formula, formula_of
from .model import ModelWave
from .parameters import SMALL


@dataclass(frozen=True)
class Measurement:
    """How a family's tail is measured (numerics.control.Profiles): the numerics chain its runs take,
    the fraction of a run the tail is averaged over and the band-pass half width around the tail's
    frequency (None: none), as for the paper's chain of that family (reports.woodpile, reports.diatomic)."""

    lattice: str
    settle: float
    bandwidth: float | None


MEASUREMENT = {"period-two": Measurement("diatomic", 0.5, 1.5), "resonator": Measurement("woodpile", 0.75, None)}
SAMPLE_GRID = 512  # wavenumbers over [0, pi] on which the optical branch's top is sought


@dataclass(frozen=True)
class LawTerm:
    """One of a model's generated law functions (``what``: ``force``, ``stiffness`` or ``potential``,
    :class:`~nanoptera.derive.generate.ModelFunctions`) at the law's parameters, mirrored (``mirror``
    -1) where the model's runs are: ``m F(m r)`` for the force, ``T'(m r)`` and ``V(m r)``. Data, so a
    run's configuration goes to a worker process and finds the function there again."""

    spec: object
    what: str
    law: tuple[tuple[str, float], ...]
    mirror: float

    def __call__(self, r: np.ndarray) -> np.ndarray:
        value = getattr(model_functions(self.spec), self.what)(r=self.mirror * r, **dict(self.law))
        return self.mirror * value if self.what == "force" else value


class ModelChain(Chain):
    """Any model's adapter (``spec``: a shipped model's name, a model file or a Model): its runs, the
    solver and the exact core at their measured speeds, and the published-style formula of its family
    where its inner problems give one (reports.formula)."""

    commands = frozenset()

    def __init__(self, spec) -> None:
        self.spec = spec

    @cached_property
    def model_wave(self) -> ModelWave:
        return ModelWave(self.spec)

    @property
    def wave(self) -> ModelWave:
        return self.model_wave

    @property
    def name(self) -> str:
        return self.wave.name

    @property
    def title(self) -> str:
        return self.wave.model.title or self.name

    @property
    def signed_tail(self) -> bool:
        return self.wave.functions.interfering

    @property
    def functions(self) -> TravellingWaveFunctions:
        return travelling_wave_functions(self.spec)

    @cached_property
    def generated(self) -> ModelFunctions:
        return model_functions(self.spec)

    @cached_property
    def formula(self) -> Formula | None:
        """The far-field formula on the KdV leading order (e:woodpile_sn or e:diatomicamp); None where
        the derivation gives no far field (:attr:`formula_absence` says why)."""
        return formula_of(self.spec, self.wave.model.family.linear_light)

    @property
    def formula_absence(self) -> str:
        """Why :attr:`formula` is None, in a clause (derive.numeric.far_field_absence: what stops the far
        field at the singularities, or its root's continuation); empty where there is a formula."""
        if self.formula is not None:
            return ""
        return far_field_absence(self.spec) or "its far field's functions were not generated from the derivation"

    @property
    def compare_keys(self) -> frozenset[str]:
        formula = {"predicted_nominal", "predicted_measured"} if self.formula is not None else set()
        return frozenset({"wavenumber_optical"} | formula)

    @property
    def measurement(self) -> Measurement:
        return MEASUREMENT[self.wave.model.family.name]

    def kind(self, what: str) -> str:
        """A shipped model's results by its name; a file's by its name and fingerprint."""
        from nanoptera.derive.models import SHIPPED

        named = self.name if self.spec in SHIPPED else f"{self.name}-{self.wave.model.fingerprint()}"
        return f"{named}-{what}"

    def law_values(self, cfg: SimulationConfig) -> dict[str, float]:
        return dict(cfg.params)

    def wave_values(self, cfg: SimulationConfig) -> dict[str, float]:
        family = {"eta": cfg.eta, "k": cfg.k}
        return {name: family[name] if name in family else dict(cfg.params)[name] for name in self.functions.parameters}

    def mirror(self, law: dict[str, float]) -> float:
        """-1 where the law's solitary waves are extensions (run mirrored), else 1."""
        return -1.0 if float(self.generated.curvature(**law)) > 0 else 1.0

    def orientation(self, cfg: SimulationConfig) -> float:
        """-1 where the law is run mirrored (:meth:`mirror`): the solver's strains are the law's own."""
        return self.mirror(self.law_values(cfg))

    def config(self, *, eps: float, eta: float, k: float | None = None, params: dict[str, float] | None = None,
               **run) -> SimulationConfig:
        """A run of the model at the law's ``params``, ``eta`` (and ``k``, the resonator family's) and
        eps, sampled finely enough for the tail (:meth:`sample_interval`)."""
        values = self.wave.values((params or {}) | {"eta": eta} | ({} if k is None else {"k": k}))
        law = {name: values[name] for name in self.functions.law_parameters}
        bound_law = tuple(law.items())
        mirror = self.mirror(law)
        term = lambda what: LawTerm(self.spec, what, bound_law, mirror)
        bound = Law(term("force"), term("stiffness"), term("potential"), self.measurement.lattice,
                    *self.program(law, mirror))
        run.setdefault("sample_dt", self.sample_interval(values))
        return SimulationConfig(0.0, 0.0, eps, values["eta"], values.get("k", 1.0), chain=self.name,
                                params=tuple(law.items()), law=bound, **run)

    def program(self, law: dict[str, float], mirror: float) -> tuple[LawProgram | None, str]:
        """The force ``mirror F(mirror r)`` as the compiled kernels run it, or why it cannot be."""
        try:
            return law_program(self.generated.force.tree, law, mirror), ""
        except NoProgram as exc:
            return None, str(exc)

    def reconfigured(self, config: dict) -> SimulationConfig:
        """The run whose ``key()`` is ``config``, its generated law bound again."""
        run = {name: value for name, value in config.items()
               if name not in ("alpha", "delta", "eps", "eta", "k", "chain", "params")}
        return self.config(eps=config["eps"], eta=config["eta"], params=dict(config.get("params", ())),
                           **({"k": config["k"]} if "k" in self.functions.parameters else {}), **run)

    def sample_interval(self, values: dict[str, float]) -> float:
        """The largest ``1/m`` sample interval whose Nyquist frequency clears the optical branch's top
        plus twice the band-pass width (the tail's frequency is not aliased)."""
        q = np.linspace(0.0, np.pi, SAMPLE_GRID)
        top = float(np.sqrt(np.max(self.generated.optical(q=q, **values))))
        return float(1.0 / np.ceil((top + 2 * (self.measurement.bandwidth or 0.0)) / np.pi))

    def check_parameters(self, **values: float | None) -> None:
        """eps within its limits; the model's parameters within their ranges (Model.values)."""
        eps = values.pop("eps", None)
        super().check_parameters(eps=eps)
        self.wave.values({n: v for n, v in values.items() if v is not None})

    def profiles(self, cfg: SimulationConfig) -> Profiles:
        """The generated leading order (1:u0, 1:v0, e:leading), mirrored where the run is, its bond
        strain (the heavy profile's differences) and the family's tail settings."""
        f, law, e = self.generated, self.law_values(cfg), cfg.eps
        m, meas = self.mirror(law), self.measurement
        at = lambda g: (lambda x: m * g(xi=x, **law, epsilon=e))
        strain = lambda z, e_: m * (f.u0(xi=z + 0.5, **law, epsilon=e_) - f.u0(xi=z - 0.5, **law, epsilon=e_))
        return Profiles(at(f.u0), at(f.du0), at(f.v0), at(f.dv0), float(f.c_eps(**law, epsilon=e)), strain,
                        self.wave.model.family.spacing / e, meas.settle, meas.bandwidth)

    def run_inputs(self) -> tuple:
        """The model's generated law, leading order and branches, and its parameters' names."""
        return self.generated, self.functions.parameters, self.functions.law_parameters

    def branch(self, cfg: SimulationConfig) -> TailBranch:
        """The tail: sought where ``omega = c q`` crosses the optical branch of the linear chain."""
        values = self.wave_values(cfg)
        optical = lambda q: self.generated.optical(q=q, **values)
        return TailBranch(lambda s: [resonant_wavenumber(optical, s, 4 * np.pi)], optical)

    def tail_exponent(self, cfg: SimulationConfig) -> float | None:
        """None: a model has no closed-form singulant (the derivation gives its equation only)."""
        return None

    def assumptions(self, cfg: SimulationConfig) -> list[str]:
        """eps and eta small (the long-wave and the exponential asymptotics' small parameters)."""
        out = []
        if cfg.eps >= SMALL:
            out.append(f"assumption fails: eps small (the long-wave, KdV expansion): eps = {cfg.eps:g} >= {SMALL:g}")
        if cfg.eta >= SMALL:
            out.append(f"assumption fails: eta small (mass ratio eta^2): eta = {cfg.eta:g} >= {SMALL:g}")
        return out

    def reported(self, m: Measured) -> dict:
        """The tail's amplitude where the run converged. A mirrored run's tail is the law's turned
        over, its phase shifted by pi at every eta alike, so the sign changes in eta the
        anti-resonance search finds in the phases are the law's own."""
        return {"amplitude_v": m.tail.amplitude_v if m.converged else None}

    def compare(self, cfg: SimulationConfig, run: dict) -> dict:
        """The optical crossing at the measured speed; the formula at nominal eps and speed, and at the
        measured eps and speed, where there is one."""
        out = {"wavenumber_optical": self.branch(cfg).crossing(run["speed"])}
        if self.formula is None:
            return out
        measured = replace(cfg, eps=run["eps_measured"])
        return out | {"predicted_nominal": self.predicted_amplitude(cfg),
                      "predicted_measured": self.predicted_amplitude(measured, c=run["speed"])}

    def predicted_amplitude(self, cfg: SimulationConfig, c: float | None = None) -> float | None:
        """The formula's tail at ``cfg``, or None where it gives no number (PredictionError: the tail
        below double's range, or no decaying tail at a run's measured eps)."""
        try:
            return self.predict(cfg, c=c)["amplitude_v"]
        except PredictionError:
            return None

    def known_formula(self) -> Formula:
        """:attr:`formula`; ParameterError where the model has none."""
        if self.formula is None:
            raise ParameterError(f"the {self.name} model has no published-style formula on its KdV leading order "
                                 f"({self.formula_absence}: nanoptera derive {self.name} shows it); its tail is the "
                                 "exact core's (predict --core exact), the solver's (nanopteron) or the runs' (simulate)")
        return self.formula

    def predicted_antiresonances(self, law: dict[str, float], eps: float, eta_min: float, eta_max: float) -> list[float]:
        """The formula's zeros in eta at c_eps (e:ortho); ParameterError where there is no formula or
        its tail never vanishes."""
        return self.known_formula().antiresonances(law, eps, eta_min, eta_max)

    def predict(self, cfg: SimulationConfig, c: float | None = None) -> dict:
        """The far-field formula on the KdV leading order at ``cfg``, at speed ``c`` (default ``c_eps``);
        ParameterError where the model has none."""
        f = self.known_formula()
        law = self.law_values(cfg)
        speed = f.c_eps(law, cfg.eps) if c is None else c
        return f.predict(law, cfg.eps, cfg.eta, cfg.k, speed)
