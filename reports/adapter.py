"""The one interface through which the command line, sweeps, the bench and the scenes reach a chain.

A chain's adapter composes its derivation (``nanoptera.derive``) with the simulator and the run
controller (``nanoptera.numerics``): its run configuration, generated leading-order profiles, tail
branch, asymptotic prediction and measured comparison, and the cache folder of its runs. Every
method takes the wave as a :class:`~numerics.simulate.SimulationConfig` (the chain's parameters and
how it is run). The adapters are registered once, in :mod:`nanoptera.reports.registry`; a new chain
is one adapter there and one model in ``derive/``.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, replace

import numpy as np

from nanoptera.derive import numeric
from nanoptera.errors import NanopteraError
from nanoptera.derive.numeric import travelling_wave
from nanoptera.numerics import asymptotics, nanopteron as tw, turning_points as turning
from nanoptera.numerics.asymptotics import Corrections
from nanoptera.numerics.control import MAX_REFINEMENTS, PLANNED_MAX_SITES as MAX_SITES, Measured, Profiles, RunController
from nanoptera.numerics.measure import MIN_SEGMENT, TailBranch, smallest_domain, tail_segment
from nanoptera.numerics.simulate import Footprint, SimulationConfig, footprint

from . import cache

# The parameters the chains' generated formulas and the simulator take, (lowest, highest); alpha's
# lowest, 1, is excluded, the others' included. Outside these, products and powers of the
# parameters leave the double range in the generated functions (delta^(alpha/2) in c_eps with alpha
# up to ALPHA_MAX, 1/(c eps eta) in the tail exponent, eps^2 in the speed) before any physics is
# in question; inside, every formula is finite or underflows to zero. The asymptotics themselves
# hold in a much smaller region, which :meth:`Chain.assumptions` reports without refusing.
ALPHA_MAX = 10.0  # contact exponents: Hertz 3/2, the woodpile's cylinders ~1 to 5/2; 10 is generous
SCALE_LIMITS = (1e-12, 1e12)  # delta, eps, eta, k: twelve decades either side of the paper's O(1) values
LIMITS: dict[str, tuple[float, float]] = {"alpha": (1.0, ALPHA_MAX), "delta": SCALE_LIMITS, "eps": SCALE_LIMITS,
                                          "eta": SCALE_LIMITS, "k": SCALE_LIMITS}
SMALL = 1.0  # eps and eta are the asymptotics' small parameters: at 1 or above they are not small
MIN_EXPONENT = 1.0  # the tail exp(-exponent) is exponentially small only for an exponent well above 1
UNDERFLOW_EXPONENT = 745.0  # exp(-745) is below the smallest double: the predicted tail underflows to 0


# What a prediction refuses with where it gives no number (no resonance, no solitary wave at this
# speed, an outer expansion that does not settle): the nanoptera.errors kinds, and ValueError, which
# numerics raises for the conditions it has not yet moved to those kinds. Anything else is a bug and
# propagates.
REFUSALS = (NanopteraError, ValueError)


@dataclass(frozen=True)
class ExactVariant:
    """One exact-core prediction a measured run is joined with (:meth:`Chain.exact_check`): its
    result key, its row's label in the report's tables and the corrections it switches on."""

    key: str
    label: str
    corrections: Corrections


# cumulative: the eta = 0 core at the wave's speed, + the loaded speed, + the matched wavenumber, + the
# outer expansion, + the heavy particles' recoil, + the exact light solutions, + the recoil in the
# response's amplitude and + the light equation's residual as its forcing (where the light particles
# are kept) = every correction
EXACT_VARIANTS = (
    ExactVariant("exact_eta0_core", "exact $\\eta = 0$ core at the wave's speed",
                 Corrections(outer=False, loaded_speed=False, matched_wavenumber=False, recoil=False)),
    ExactVariant("exact_loaded_speed", "+ mass-loaded speed",
                 Corrections(outer=False, matched_wavenumber=False, recoil=False)),
    ExactVariant("exact_matched_wavenumber", "+ matched wavenumber", Corrections(outer=False, recoil=False)),
    ExactVariant("exact_outer", "+ outer expansion", Corrections(recoil=False, exact_solutions=False)),
    ExactVariant("exact_recoil", "+ recoil", Corrections(exact_solutions=False, recoil_amplitude=False)),
    ExactVariant("exact_solutions", "+ exact light solutions",
                 Corrections(recoil_amplitude=False, light_residual=False)),
    ExactVariant("exact_recoil_amplitude", "+ recoil in the amplitude", Corrections(light_residual=False)),
    ExactVariant("exact_amplitude_v", "+ light residual as the forcing (every correction)", Corrections()),
)

# the solver's tail beside a run: these keys of Chain.nanopteron (each with the type its entry holds),
# each as "solver_" + key, with "solver_error" (None, or why the solver gave no wave; then every other None)
SOLVER_FIELDS: dict[str, cache.Type] = {
    "amplitude_v": cache.NUMBER, "raw_amplitude_v": cache.NONNEGATIVE, "resolved": cache.FLAG,
    "floor": cache.NONNEGATIVE, "wavenumber": cache.NUMBER, "phase": cache.NUMBER, "wall_s": cache.NONNEGATIVE,
    "precision": cache.TEXT}
SOLVER_PRECISIONS = ("double", "long")  # the solver in double, in long double where double leaves the tail unresolved
# the predictions a measured run is joined with, each cached apart at the run's measured speed
# (Chain.check): its name -> its own part of the key (besides the wave and the speed)
CHECKS: dict[str, dict] = {"solver": {"precisions": list(SOLVER_PRECISIONS)}, "exact": {"precision": "double"}}
BOOKKEEPING = ("cached", "compute_s")  # what the cache and the pool add to a result: not joined
cache.SCHEMAS["solver"] = lambda: {"solver_error": cache.optional(cache.TEXT)} | {
    f"solver_{key}": cache.optional(t) for key, t in SOLVER_FIELDS.items()}
cache.SCHEMAS["exact"] = lambda: ({v.key: cache.optional(cache.NONNEGATIVE) for v in EXACT_VARIANTS}
                                  | {"exact_errors": cache.TEXTS})
# the keys each check adds to a joined run (the scenes that read one trigger its jobs)
CHECK_KEYS: dict[str, frozenset[str]] = {"solver": frozenset(cache.SCHEMAS["solver"]()) | {"solver_ratio"},
                                         "exact": frozenset(cache.SCHEMAS["exact"]())}


def wave_key(cfg: SimulationConfig) -> dict:
    """The wave of ``cfg`` without how it is run: what a prediction at a given speed depends on."""
    return {name: getattr(cfg, name) for name in ("chain", "alpha", "delta", "eps", "eta", "k")}


def check_key(name: str, cfg: SimulationConfig, speed: float) -> dict:
    """The cache key of the check ``name`` (``CHECKS``) of the wave at ``cfg`` at ``speed``."""
    return wave_key(cfg) | {"speed": speed} | CHECKS[name]


LATE_ORDERS = 12  # late-order terms shown: in long double the spectrum resolves them to ~1e-3 up to j ~ 9


class Chain(ABC):
    """A chain's adapter. ``name``: what configurations and the command line call it; ``title``: its
    part of the report; ``alpha``: the contact exponent where the chain's asymptotics fix it (None
    where it is a parameter); ``commands``: the chain-specific commands and options it answers
    (``lambda``, ``antiresonance``, ``two-sided``)."""

    name: str
    title: str
    alpha: float | None = None
    commands: frozenset[str] = frozenset()
    limits: dict[str, tuple[float, float]] = LIMITS  # the parameters' ranges (module LIMITS)
    signed_tail: bool = False  # whether the tail's sign is reported (it changes where the tail vanishes)
    compare_keys: frozenset[str] = frozenset()  # the keys of compare(): what a join adds besides the checks

    def check_parameters(self, **values: float | None) -> None:
        """Refuse (ValueError naming the parameter and its limit) a value outside :attr:`limits`
        (``alpha``: above 1 and at most ``ALPHA_MAX``; the others within ``SCALE_LIMITS``), before
        anything is computed from it. None: not given."""
        for name, value in values.items():
            if value is None or name not in self.limits:
                continue
            low, high = self.limits[name]
            strict = name == "alpha"  # alpha = 1 is the linear chain: no solitary wave
            if not math.isfinite(value) or value > high or (value <= low if strict else value < low):
                bound = f"> {low:g}" if strict else f">= {low:g}"
                raise ValueError(f"{name} must be {bound} and <= {high:g} (the range where the {self.name} "
                                 f"formulas stay within double precision), got {value:g}")

    def config(self, delta: float, eps: float, eta: float, alpha: float | None = None, k: float = 1.0,
               **run) -> SimulationConfig:
        """A run of this chain at ``(alpha, delta, eps, eta, k)``; ``run``: how it is run (domain, step,
        scheme, target...). Raises ``ValueError`` for a parameter the chain does not take."""
        return SimulationConfig(self.exponent(alpha, k), delta, eps, eta, k, chain=self.name, **run)

    def exponent(self, alpha: float | None, k: float = 1.0) -> float:
        """The contact exponent of a wave given ``alpha`` (None: not given) and ``k``; ValueError for a
        parameter the chain does not take."""
        if self.alpha is not None and alpha not in (None, self.alpha):
            raise ValueError(f"the {self.name} asymptotics are for alpha = {self.alpha:g}")
        if self.alpha is None and alpha is None:
            raise ValueError(f"the {self.name} chain needs alpha, the contact exponent")
        return self.alpha or alpha

    @abstractmethod
    def profiles(self, cfg: SimulationConfig) -> Profiles:
        """Generated leading order at ``cfg``'s nominal parameters, its strain model and tail settings."""

    @abstractmethod
    def branch(self, cfg: SimulationConfig) -> TailBranch:
        """The tail's dispersion branch and the wavenumbers near which its line is sought."""

    @abstractmethod
    def predict(self, cfg: SimulationConfig, c: float | None = None) -> dict:
        """Every predicted quantity of the chain's asymptotics at ``cfg`` (at speed ``c``, default c_eps)."""

    @abstractmethod
    def reported(self, m: Measured) -> dict:
        """The chain's part of a simulation's result: the tail it reports (``amplitude_v``, None where
        the chain does not take the measurement as its tail)."""

    @abstractmethod
    def compare(self, cfg: SimulationConfig, run: dict) -> dict:
        """The formula's wavenumbers and predictions beside a simulation's result ``run`` of ``cfg``
        (its measured speed and eps), in the terms the chain reports its tail in."""

    @abstractmethod
    def derivation(self, argv: list[str]) -> int:
        """Print the derivation step by step (``nanoptera derive``)."""

    def named(self, cfg: SimulationConfig, wavenumbers):
        """``wavenumbers(speed)`` whose ValueError (no crossing of the tail's branch) names the chain and
        the parameters of ``cfg`` that set the branch."""
        names = ("alpha", "delta", "eta", "k") if self.alpha is None else ("delta", "eta")

        def at(speed: float) -> list[float]:
            try:
                return wavenumbers(speed)
            except ValueError as exc:
                given = ", ".join(f"{n} = {getattr(cfg, n):g}" for n in names)
                raise ValueError(f"{exc}: the {self.name} tail has no wavenumber at {given}, eps = {cfg.eps:g}") from None
        return at

    @abstractmethod
    def tail_exponent(self, cfg: SimulationConfig) -> float:
        """The exponent of the predicted tail, ``Re chi / eta`` (the tail is ``~ exp(-exponent)``)."""

    def assumptions(self, cfg: SimulationConfig) -> list[str]:
        """The assumptions of the chain's asymptotics that fail at ``cfg``, one line each (none: all
        hold). The prediction is still computed; these say why not to trust it. Shared by both
        chains: eps small (the long-wave expansion), eta small (the exponential asymptotics), weak
        nonlinearity (the leading order's peak strain, ~eps^2/(alpha - 1) of delta, below delta, so
        the contacts stay closed as the analysis assumes, derive.models.contact_force), and an
        exponentially small, representable tail."""
        out = []
        fails = lambda what, why: out.append(f"assumption fails: {what}: {why}")
        if cfg.eps >= SMALL:
            fails("eps small (the long-wave, KdV expansion is in powers of eps)", f"eps = {cfg.eps:g} >= {SMALL:g}")
        if cfg.eta >= SMALL:
            fails("eta small (the exponential asymptotics are for eta -> 0, mass ratio eta^2)",
                  f"eta = {cfg.eta:g} >= {SMALL:g}")
        with np.errstate(all="ignore"):
            ratio = abs(float(self.profiles(cfg).strain(0.0, cfg.eps))) / cfg.delta
        if not ratio < 1:
            fails("weak nonlinearity, alpha > 1 by more than eps^2 (the leading order's peak strain, "
                  "~eps^2/(alpha - 1) of delta, below delta)",
                  f"it is {ratio:.3g} delta at alpha = {cfg.alpha:.10g}, eps = {cfg.eps:g}")
        with np.errstate(all="ignore"):
            exponent = float(self.tail_exponent(cfg))
        if not exponent >= MIN_EXPONENT:
            fails("an exponentially small tail (exponent Re chi/eta >> 1)",
                  f"exponent = {exponent:.3g} at eps = {cfg.eps:g}, eta = {cfg.eta:g}")
        elif not exponent < UNDERFLOW_EXPONENT:
            fails(f"a tail within double precision (exponent Re chi/eta below {UNDERFLOW_EXPONENT:g})",
                  f"exponent = {exponent:.3g} at delta = {cfg.delta:g}, eps = {cfg.eps:g}, eta = {cfg.eta:g}: "
                  "the predicted amplitude underflows (to 0 or nearly)")
        return out

    def check_run(self, cfg: SimulationConfig) -> None:
        """Refuse (ValueError naming the parameters) a run that could only fail once it has run: a
        domain whose tail segment is shorter than ``MIN_SEGMENT`` (numerics.measure.measure_tail), or
        a tail branch that the line ``omega = c q`` does not cross at the nominal speed."""
        prof = self.profiles(cfg)
        if cfg.target is None:  # a planned run grows its domain to hold the segment (run_to_target)
            lo, hi = tail_segment(cfg.sites, prof.width, bool(prof.bandwidth))
            if not hi - lo >= MIN_SEGMENT:
                need = smallest_domain(prof.width, bool(prof.bandwidth), MIN_SEGMENT, multiple=2)
                raise ValueError(f"sites = {cfg.sites} is too few for a {MIN_SEGMENT}-site tail segment behind the "
                                 f"{self.name} pulse at eps = {cfg.eps:g}: at least {need} sites")
        self.branch(cfg)(prof.c)  # both candidate wavenumbers: raises naming the chain's parameters

    def footprint(self, cfg: SimulationConfig) -> tuple[Footprint, SimulationConfig]:
        """The cost of the longest run ``cfg`` may become, estimated before it starts
        (numerics.simulate.footprint), and that run's configuration. Unplanned: extended up to
        ``t_max`` (or run to a longer ``t_final``). Planned: its finest and largest trial, the domain
        grown to ``MAX_SITES`` (or the segment's smallest, if larger) and the step halved
        ``MAX_REFINEMENTS + 1`` times."""
        prof = self.profiles(cfg)
        longest = cfg
        if cfg.target is not None:
            sites = max(cfg.sites, smallest_domain(prof.width, bool(prof.bandwidth)), MAX_SITES)
            longest = replace(cfg, sites=sites + sites % 2,
                              dt_per_period=cfg.dt_per_period * 2 ** (MAX_REFINEMENTS + 1))
        with np.errstate(all="ignore"):
            compression = abs(float(prof.strain(0.0, cfg.eps)))
        return footprint(longest, compression, max(cfg.t_final, cfg.t_max)), longest

    def extras(self, cfg: SimulationConfig) -> dict:
        """What ``nanoptera simulate`` prints besides the measured result (none by default)."""
        return {}

    @property
    def cache_kind(self) -> str:
        """Cache folder of the chain's measured runs (shared by ``simulate`` and the sweeps)."""
        return f"{self.name}-simulation"

    def measure(self, cfg: SimulationConfig, progress: bool = True, use_cache: bool = True) -> dict:
        """Simulate and measure pulse and tail (:meth:`simulation`), then join the formula, the
        solver's tail and the exact-core predictions at the run's measured speed (:meth:`join`):
        the run and each check cached apart (``use_cache``), so an edit to the solver or the
        asymptotics leaves the run's entry valid."""
        run = self._cached(self.cache_kind, cfg.key(), lambda: self.simulation(cfg, progress), use_cache)
        checks = {name: self._cached(f"{self.name}-{name}", check_key(name, cfg, run["speed"]),
                                    lambda name=name: self.check(name, cfg, run["speed"]), use_cache)
                  for name in CHECKS}
        return self.join(cfg, run, checks)

    @staticmethod
    def _cached(kind: str, params: dict, compute, use_cache: bool) -> dict:
        """``compute()`` through the cache (:func:`reports.cache.cached`), or directly."""
        return cache.cached(kind, params, compute) if use_cache else compute()

    def simulation(self, cfg: SimulationConfig, progress: bool = False) -> dict:
        """The run of ``cfg`` controlled to what it asks (numerics.control.RunController), measured:
        ``Measured.summary()``, its configuration, ``c_eps``, the tail as the chain reports it
        (:meth:`reported`) and what the run says against the asymptotics (``warnings``). What a
        ``*-simulation`` entry holds: nothing of the predictions, which :meth:`join` adds."""
        prof, branch = self.profiles(cfg), self.branch(cfg)
        m = RunController(prof, branch, progress).run(cfg)
        return (m.summary() | {"config": cfg.key(), "c_eps": prof.c} | self.reported(m)
                | {"warnings": contact_warnings(m)})

    def check(self, name: str, cfg: SimulationConfig, speed: float) -> dict:
        """The check ``name`` (``CHECKS``) of the wave at ``cfg`` moving at ``speed``."""
        return {"solver": self.solver_check, "exact": self.exact_check}[name](cfg, speed)

    def join(self, cfg: SimulationConfig, run: dict, checks: dict[str, dict]) -> dict:
        """A measured run as the scenes and ``nanoptera simulate`` read it: the simulation ``run`` of
        ``cfg``, the formula at its speed (:meth:`compare`, cheap: computed here, not stored) and
        the ``checks`` computed at its measured speed (name -> result, ``CHECKS``), with the
        solver's tail over the run's (``solver_ratio``: where both are resolved)."""
        out = run | self.compare(cfg, run)
        for result in checks.values():
            out |= {key: value for key, value in result.items() if key not in BOOKKEEPING}
        if "solver" in checks:
            both = run["amplitude_v"] is not None and out["solver_resolved"]
            out["solver_ratio"] = out["solver_raw_amplitude_v"] / run["raw_amplitude_v"] if both else None
        return out

    def exact_check(self, cfg: SimulationConfig, speed: float) -> dict:
        """The prediction on the exact core (:meth:`predict_exact`) at the run's measured speed, with
        the corrections added one at a time (``EXACT_VARIANTS``; ``exact_amplitude_v``: every one),
        so a report can show what each buys; one predictor, so each core is solved once. A variant
        that cannot be computed is None, with its reason in ``exact_errors`` (e.g. without the loaded
        speed, the eta = 0 core at a speed below its sound speed does not exist)."""
        out, errors = {}, {}
        try:
            predictor = self.stokes_predictor(cfg, speed)
        except REFUSALS as exc:  # no resonance, no solitary wave at this speed
            return {v.key: None for v in EXACT_VARIANTS} | {"exact_errors": {v.key: str(exc) for v in EXACT_VARIANTS}}
        for v in EXACT_VARIANTS:
            try:
                out[v.key] = max(t.amplitude for t in predictor.tails(v.corrections))
            except REFUSALS as exc:  # SolverError, or no formula wavenumber to switch the matching off
                out[v.key], errors[v.key] = None, str(exc)
        return out | {"exact_errors": errors}

    def solver_check(self, cfg: SimulationConfig, speed: float) -> dict:
        """The nanopteron solver at the run's measured speed (:meth:`nanopteron_resolved`): the second
        ground truth, sharing nothing with the run but the speed. A wave the solver cannot give is
        its error line (``solver_error``), every other key None."""
        try:
            solved = self.nanopteron_resolved(cfg.delta, cfg.eta, speed, cfg.alpha, cfg.k)
        except tw.SolverError as exc:
            return {"solver_error": str(exc), **{f"solver_{k}": None for k in SOLVER_FIELDS}}
        return {"solver_error": None, **{f"solver_{k}": solved[k] for k in SOLVER_FIELDS}}

    def nanopteron_resolved(self, delta: float, eta: float, speed: float, alpha: float | None = None,
                            k: float = 1.0) -> dict:
        """:meth:`nanopteron` in the first of ``SOLVER_PRECISIONS`` that resolves the tail (double,
        then long double, whose round-off floor is lower), the last one's where none does."""
        for precision in SOLVER_PRECISIONS:
            solved = self.nanopteron(delta, eta, speed, alpha, k, precision)
            if solved["resolved"]:
                break
        return solved

    def stokes_predictor(self, cfg: SimulationConfig, speed: float,
                         precision: str = "double") -> asymptotics.StokesPredictor:
        """The exact-core predictor (numerics.asymptotics) of the wave at ``cfg`` moving at ``speed``:
        its travelling-wave problem, the formula's wavenumber (None where it lies past the branch
        search: needed only without the matched wavenumber) and the chain's outer expansion."""
        try:
            q_formula = self.branch(cfg)(speed)[0]
        except ValueError:
            q_formula = None
        problem = self.travelling_wave(cfg.delta, cfg.eta, speed, cfg.alpha, cfg.k, precision)
        outer = self.outer_system(cfg.delta, cfg.eta, speed, cfg.alpha, cfg.k, precision)
        return asymptotics.stokes_predictor(problem, q_formula, precision, outer,
                                           self.light_system(cfg.delta, cfg.eta, cfg.alpha))

    def predict_exact(self, cfg: SimulationConfig, c: float | None = None,
                      corrections: asymptotics.Corrections = asymptotics.Corrections(),
                      precision: str = "double") -> dict:
        """The tail predicted on the exact eta = 0 core (numerics.asymptotics): the Stokes jump as the
        resonant residue of the response the core drives, at speed ``c`` (default ``c_eps``), with the
        finite-eta ``corrections`` switched as given. The keys of :meth:`predict` that it computes
        (``c``, ``wavenumber``, ``frequency``, ``amplitude``), the signed amplitude where the tail's
        phase is fixed by the wave's symmetry (the light response: its zeros in eta are sign changes),
        the core's speed, the outer order and its truncation estimate, the formula's wavenumber, every
        resonance's tail, and which corrections were on."""
        speed = self.speed(cfg.delta, cfg.eps, cfg.alpha) if c is None else c
        predictor = self.stokes_predictor(cfg, speed, precision)
        tails = predictor.tails(corrections)
        main = max(tails, key=lambda t: t.amplitude)
        outer = corrections.outer and (predictor.outer is not None or predictor.light is not None)
        return {"c": speed, "wavenumber": main.q, "frequency": speed * main.q, "amplitude": main.amplitude,
                "signed_amplitude": main.phasor.real if main.phasor.imag == 0 else None,
                "core": "exact", "core_speed": main.core_speed, "outer_order": main.order,
                "truncation_error": main.truncation_error,
                "wavenumber_formula": predictor.formula_wavenumber, "transform_wavenumber": main.transform_q,
                "tails": [{"wavenumber": t.q, "amplitude": t.amplitude, "truncation_error": t.truncation_error}
                          for t in tails],
                "warnings": [] if outer or predictor.light is None else [
                    f"without the outer expansion the {self.name} chain's tail is the residue linearised about the "
                    "rest state, which misses the light particles' compression-dependent frequency (e:chisquare); "
                    "the exact tail is `nanoptera nanopteron`'s"],
                "corrections": {"outer": outer, "loaded_speed": None if outer else corrections.loaded_speed,
                                "matched_wavenumber": corrections.matched_wavenumber,
                                **{name: getattr(corrections, name) if outer and predictor.light is not None else None
                                   for name in ("recoil", "exact_solutions", "light_residual")},
                                "recoil_amplitude": corrections.recoil_amplitude
                                if outer and predictor.light is not None and corrections.recoil else None}}

    def speed(self, delta: float, eps: float, alpha: float | None = None) -> float:
        """The speed that eps stands for: ``c_eps`` (1:u00, e:leading), generated."""
        return float(travelling_wave(self.name).c_eps(self.alpha or alpha, delta, eps))

    def travelling_wave(self, delta: float, eta: float, speed: float, alpha: float | None = None, k: float = 1.0,
                        precision: str = "double") -> tw.Problem:
        """The nanopteron solver's problem at these parameters: the generated travelling-wave systems
        (derive.travelling_wave) with the parameters bound, in the working precision, and the KdV
        leading order as the first guess."""
        f = travelling_wave(self.name)
        a = self.alpha or alpha
        real = np.longdouble if precision == "long" else np.float64
        ra, rd, rk = real(a), real(delta), real(k)
        symbols = lambda fns: (lambda kap: np.array([np.broadcast_to(g(kap, speed, a, delta, eta, k), np.shape(kap))
                                                      for g in fns]))
        return tw.Problem(lambda e, s: _bound(f.system, real(s), ra, rd, real(e), rk),
                          eta, lambda s: _bound(f.effective, real(s), ra, rd, real(0), rk),
                          symbols(f.lift), symbols(f.tail),
                          lambda x, s: f.kdv(x, a, delta, _eps_of(f.c_eps, a, delta, s)), speed)

    def _cores(self, cfg: SimulationConfig, speed: float) -> tuple:
        """The KdV and the exact eta = 0 core at the loaded speed of the wave at ``cfg`` moving at
        ``speed``, on the solver's long-double grid: ``(loaded speed, grid, centred x, {"kdv": ...,
        "exact": ...})``."""
        problem = self.travelling_wave(cfg.delta, cfg.eta, speed, cfg.alpha, cfg.k, "long")
        loaded = problem.loaded_speed()
        grid, start, tol = asymptotics.solver_grid(problem, "long")
        x = tw.centred(grid)
        return loaded, grid, x, {"kdv": np.asarray(problem.guess(x.astype(float), loaded), dtype=grid.dtype),
                         "exact": tw.effective_core(problem, loaded, grid, start, tol).y[0]}

    def core_structure(self, cfg: SimulationConfig, c: float | None = None) -> dict:
        """The analytic structure of the eta = 0 core at the loaded speed of the wave at ``cfg`` (at
        speed ``c``, default ``c_eps``), exact and KdV (1:u0, e:leading) side by side: the nearest
        singularities' distance and power from the spectrum's decay, and the nearest AAA pole with its
        spread under resampling (numerics.asymptotics)."""
        speed = self.speed(cfg.delta, cfg.eps, cfg.alpha) if c is None else c
        loaded, grid, x, cores = self._cores(cfg, speed)
        spacing = travelling_wave(self.name).spacing
        out = {"loaded_speed": loaded}
        for name, y in cores.items():
            f = asymptotics.fourier_singularity(x.astype(float), y, spacing)
            a = asymptotics.aaa_singularity(x, y, _core_width(x, y))
            out[name] = {"distance": f.distance, "power": f.power, "band": list(f.band), "fit_residual": f.residual,
                         "aaa_pole": a.pole, "aaa_spread": a.spread, "aaa_stable": a.stable}
        return out

    def turning_points(self, cfg: SimulationConfig, c: float | None = None, check: bool = False) -> dict | None:
        """The light response's turning points on the exact eta = 0 core at the loaded speed of the wave
        at ``cfg`` (at speed ``c``, default ``c_eps``): where the core continued off the real axis opens
        the light contacts (numerics.turning_points), the one whose Stokes jump is largest with its
        singulant ``chi0`` to the centre, the inner problem's Lambda (derive.inner.TurningPointInner),
        the continuation's error there, every singular point found (``singular_points``: location,
        ``chi0``, Lambda, beta; the turning points and the forcing's branch points, where a heavy
        contact opens) and the tail they switch on at ``cfg.eta`` on that core
        (``asymptotic_amplitude``); with ``check``, the same core's linear response integrated
        exactly (``linear_response``, DOP853). None where the chain's light equations are eliminated."""
        consts = numeric.turning_point_constants(self.name)
        ls = self.light_system(cfg.delta, cfg.eta, cfg.alpha)
        if consts is None or ls is None:
            return None
        speed = self.speed(cfg.delta, cfg.eps, cfg.alpha) if c is None else c
        loaded, _, x, cores = self._cores(cfg, speed)
        stiffness = lambda r: -ls.dlight(r, 0 * r)
        level = float(consts.level(self.alpha or cfg.alpha, cfg.delta))
        points = turning.core_turning_points(x, cores["exact"], stiffness, ls.heavy, ls.mean, ls.spacing, level,
                                             loaded, consts)
        if not points:
            return None
        tp = next(p for p in points if p.location.real >= 0 and p.beta == consts.turning.beta)
        eta = math.sqrt(ls.mass)
        k_inf = float(stiffness(np.zeros(1))[0])
        out = {"loaded_speed": loaded, "location": tp.location, "chi0": tp.chi0, "Lambda": tp.Lambda,
               "forcing": tp.forcing, "stokes_crossing": tp.stokes_crossing,
               "continuation_error": tp.continuation_error, "beta": tp.beta, "universal": consts.turning.universal,
               "universal_error": abs(consts.turning.universal - consts.turning.extrapolated)
               + consts.turning.error_estimate,
               "zero_spacing": math.pi / abs(tp.chi0.imag), "singular_points": [(p.location, p.chi0, p.Lambda, p.beta)
                                                                     for p in points],
               "eta": eta, "asymptotic_amplitude": turning.far_field(points, eta, loaded, k_inf)}
        if check:
            cont = turning.Continuation.of(x, cores["exact"])
            forcing = lambda z: turning.light_forcing(ls.heavy, ls.mean, ls.spacing, cont, z)
            resp = turning.linear_response(lambda z: stiffness(cont(z)), forcing, ls.mass, loaded,
                                           float(np.max(np.abs(x))) / 2)
            out |= {"linear_response": resp.cos_part, "linear_response_sin": resp.sin_part,
                    "ratio": out["asymptotic_amplitude"] / resp.cos_part}
        return out

    def late_order_terms(self, cfg: SimulationConfig, orders: int = LATE_ORDERS) -> dict | None:
        """The outer expansion's late-order terms at the core's centre (numerics.asymptotics.outer_terms)
        on the KdV and the exact eta = 0 core at the loaded speed of the wave at ``cfg`` (nominal
        speed, long double), each over the factorial-over-power form of simple poles at the KdV
        core's AAA pole (2:ansatz, beta = 1): constant where that form holds (for the KdV core its
        residue, delta/(alpha - 1) for the woodpile, 1:u0loc). None where the chain has no outer
        expansion."""
        speed = self.speed(cfg.delta, cfg.eps, cfg.alpha)
        outer = self.outer_system(cfg.delta, cfg.eta, speed, cfg.alpha, cfg.k, "long")
        if outer is None:
            return None
        _, grid, x, cores = self._cores(cfg, speed)
        pole = asymptotics.aaa_singularity(x, cores["kdv"], _core_width(x, cores["kdv"])).pole
        scale = float(np.real(outer.ratio(np.array([1.0]))[0])) / cfg.eta**2
        form = asymptotics.simple_pole_terms(pole, scale, orders)
        terms = {name: asymptotics.outer_terms(y, grid, outer.ratio, cfg.eta, orders) / form for name, y in cores.items()}
        return {"orders": list(range(1, orders + 1)), "pole": pole, **{k: [float(t) for t in v] for k, v in terms.items()}}

    def outer_system(self, delta: float, eta: float, speed: float, alpha: float | None = None, k: float = 1.0,
                     precision: str = "double") -> asymptotics.OuterSystem | None:
        """The chain's outer expansion in eta^2 (derive.travelling_wave.OuterSeries) with the
        parameters bound, None where the chain has none."""
        f = travelling_wave(self.name).outer
        if f is None:
            return None
        a = self.alpha or alpha
        real = np.longdouble if precision == "long" else np.float64
        symbol = lambda g: (lambda kap: np.broadcast_to(g(kap, speed, a, delta, eta, k), np.shape(kap)))
        return asymptotics.OuterSystem(_bound(f.system, real(speed), real(a), real(delta), real(eta), real(k)),
                                       symbol(f.coupling), symbol(f.ratio), tuple(f.kept))

    def light_system(self, delta: float, eta: float, alpha: float | None = None) -> asymptotics.LightSystem | None:
        """The light particles' equations (derive.travelling_wave.LightResponse) with the parameters
        bound, None where the chain's light equations are eliminated exactly (its outer expansion)."""
        f = travelling_wave(self.name).light
        if f is None:
            return None
        a = self.alpha or alpha
        return asymptotics.LightSystem(lambda r, w: f.light(r, w, a, delta), lambda r, w: f.dlight(r, w, a, delta),
                                       lambda r0, w0, r1, w1: f.heavy(r0, w0, r1, w1, a, delta), float(f.mass(eta)),
                                       tuple(f.mean), float(travelling_wave(self.name).spacing))

    def nanopteron(self, delta: float, eta: float, speed: float, alpha: float | None = None, k: float = 1.0,
                   precision: str = "double", solution: bool = False) -> dict:
        """The travelling wave at ``speed`` solved directly (numerics.nanopteron): its one-sided tail
        (``amplitude_v``: of the tail signal the simulator measures, signed where
        :attr:`signed_tail`; None where unresolved, with ``raw_amplitude_v`` and the ``floor`` below
        which it lies), every tail wavenumber's, and how it was solved. ``solution``: also the
        :class:`~numerics.nanopteron.Nanopteron` itself (key ``solution``)."""
        sol = tw.solve(self.travelling_wave(delta, eta, speed, alpha, k, precision), precision)
        tails = [tail_summary(t, self.signed_tail) for t in sol.tails]
        main = max(tails, key=lambda t: t["raw_amplitude_v"])
        out = {"chain": self.name, "speed": sol.speed, "eta": eta, "alpha": self.alpha or alpha, "delta": delta,
               "k": k if self.alpha is None else None, **main, "tails": tails, "residual": sol.residual,
               "iterations": sol.iterations, "decay": sol.decay, "points": sol.members[0].grid.N,
               "domain": sol.members[0].grid.L, "precision": precision, "wall_s": sol.wall_s}
        return out | ({"solution": sol} if solution else {})


def _core_width(x: np.ndarray, y: np.ndarray) -> float:
    """How far from the centre the core stands above 1e-10 of its peak (the samples AAA is given)."""
    return float(np.max(np.abs(x[np.abs(y) > 1e-10 * np.max(np.abs(y))])))


def _bound(ad, c, a, d, eta, k) -> tw.AdvanceDelay:
    """A generated :class:`~derive.generate.AdvanceDelayFunctions` at fixed parameters."""
    table = lambda rows: (lambda kap: np.array([[np.broadcast_to(f(kap, c, a, d, eta, k), np.shape(kap))
                                                  for f in row] for row in rows]))
    return tw.AdvanceDelay(table(ad.linear), table(ad.nonlinear), tuple((j, s) for j, s in ad.forces),
                           lambda y: ad.force(y, a, d), lambda y: ad.dforce(y, a, d), float(d), ad.mirror)


def _symbols(fns, c: float, cfg: SimulationConfig):
    """Generated per-strain symbols ``f(kappa, c, alpha, delta, eta, k)`` at fixed parameters."""
    return lambda kap: np.array([np.broadcast_to(f(kap, c, cfg.alpha, cfg.delta, cfg.eta, cfg.k), np.shape(kap))
                                 for f in fns])


def _eps_of(c_eps, alpha: float, delta: float, speed: float) -> float:
    """The eps whose ``c_eps`` is ``speed`` (the KdV wave of that speed, the solver's first guess)."""
    from scipy.optimize import brentq
    f = lambda e: float(c_eps(alpha, delta, e)) - speed
    if f(0.0) >= 0:
        raise tw.SolverError(f"speed {speed:.6g} is not above the long-wave sound speed {speed + f(0.0):.6g}")
    hi = 1.0
    while f(hi) < 0:
        hi *= 2
    return brentq(f, 0.0, hi, xtol=1e-14)


def tail_summary(t: tw.Tail, signed: bool) -> dict:
    """One tail of the solver as JSON: the amplitude only where resolved."""
    value = (t.signed if signed else t.amplitude) if t.resolved else None
    return {"amplitude_v": value, "raw_amplitude_v": t.amplitude, "resolved": t.resolved, "floor": t.floor,
            "spread": t.spread, "wavenumber": t.wavenumber,
            "phase": t.phase if math.isfinite(t.phase) else None}


def contact_warnings(m: Measured) -> list[str]:
    """What a finished run says against the asymptotics: contacts that opened (a bond whose strain
    exceeds delta carries no force, ``[delta - strain]_+``, numerics.chains.contact; the analysis
    assumes the chain stays in contact, derive.models.contact_force), read from the largest bond
    strain of any sample and the final state's strains."""
    rec, delta = m.record, m.cfg.delta
    largest = max(rec.max_strain if rec.max_strain is not None else -np.inf,
                  float(np.max(rec.strain)) if rec.strain.size else -np.inf)
    if not largest > delta:
        return []
    still = int(np.count_nonzero(rec.strain > delta))
    return [f"contacts opened: a bond strain reached {largest / delta:.3g} delta (delta = {delta:g}; past delta a "
            f"contact carries no force), {still} still open at the end; the asymptotics assume the chain stays in contact"]
