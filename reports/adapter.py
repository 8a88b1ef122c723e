"""The one interface through which the command line, sweeps, the bench and the scenes reach a chain.

A chain's adapter composes its derivation (``nanoptera.derive``) with the simulator and the run
controller (``nanoptera.numerics``): its run configuration, generated leading-order profiles, tail
branch, asymptotic prediction and measured comparison, and the cache folder of its runs. Every
method takes the wave as a :class:`~numerics.simulate.SimulationConfig` (the chain's parameters and
how it is run). Its layers: the parameters, their limits and the run's configuration
(:mod:`.parameters`), the exact-core analyses (:mod:`.exact_core`); here, the measurement pipeline:
a run, the checks it is joined with at its measured speed (the nanopteron solver, the exact-core
prediction) and the join; the results' JSON is shaped in :mod:`.results`. A prediction that gives no
number refuses with a :class:`~nanoptera.errors.NanopteraError` (no resonance, no solitary wave at
this speed, an outer expansion that does not settle); anything else is a bug and propagates. The
adapters are registered once, in :mod:`nanoptera.reports.registry`; a new chain
is one adapter there and one model in ``derive/``.
"""
from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass
from functools import cached_property

from nanoptera.derive import cache as derived
from nanoptera.errors import NanopteraError, NoWaveError, SolverError
from nanoptera.numerics import asymptotics, settled
from nanoptera.numerics.asymptotics import Corrections
from nanoptera.numerics.control import Measured, RunController
from nanoptera.numerics.nanopteron import quietest
from nanoptera.numerics.simulate import SimulationConfig

from . import cache, results
from .exact_core import ExactCore
from .model import SOLVER_PRECISIONS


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
# the predictions a measured run is joined with, each cached apart at the run's measured speed
# (Chain.check): its name -> its own part of the key (besides the wave and the speed)
CHECKS: dict[str, dict] = {"solver": {"precisions": list(SOLVER_PRECISIONS)}, "exact": {"precision": "double"},
                           "settled": {"precisions": list(SOLVER_PRECISIONS)}}
RUN_CHECKS = ("solver", "exact")  # what a measured run is joined with unless more is asked
LAUNCH_CHECKS = frozenset({"settled"})  # checks of the run's launch, not of its measured speed (keyed without it)
# the wave a run's launch settles into (Chain.settled_check), each as "settled_" + key, with "settled_error":
# its speed, the launch's speed and energy, and the solver's tail at its speed (keys of Chain.nanopteron)
SETTLED_FIELDS: dict[str, cache.Type] = {
    "speed": cache.NONNEGATIVE, "launch_speed": cache.NONNEGATIVE, "launch_energy": cache.NONNEGATIVE,
    **{key: SOLVER_FIELDS[key] for key in ("amplitude_v", "raw_amplitude_v", "resolved", "floor", "wavenumber",
                                           "precision")}}
BOOKKEEPING = ("cached", "compute_s")  # what the cache and the pool add to a result: not joined
cache.SCHEMAS["solver"] = lambda: {"solver_error": cache.optional(cache.TEXT)} | {
    f"solver_{key}": cache.optional(t) for key, t in SOLVER_FIELDS.items()}
cache.SCHEMAS["exact"] = lambda: ({v.key: cache.optional(cache.NONNEGATIVE) for v in EXACT_VARIANTS}
                                  | {"exact_errors": cache.TEXTS}
                                  | {key: cache.optional(cache.NONNEGATIVE)
                                     for key in ("exact_truncation_error", "exact_still_falling",
                                                 "exact_round_off_floor")})
cache.SCHEMAS["settled"] = lambda: {"settled_error": cache.optional(cache.TEXT)} | {
    f"settled_{key}": cache.optional(t) for key, t in SETTLED_FIELDS.items()}
# the keys each check adds to a joined run (the scenes that read one trigger its jobs)
CHECK_KEYS: dict[str, frozenset[str]] = {"solver": frozenset(cache.SCHEMAS["solver"]()) | {"solver_ratio"},
                                         "exact": frozenset(cache.SCHEMAS["exact"]()),
                                         "settled": frozenset(cache.SCHEMAS["settled"]())}


def wave_key(cfg: SimulationConfig) -> dict:
    """The wave of ``cfg`` without how it is run: what a prediction at a given speed depends on (a
    generated law's parameters where there are any)."""
    out = {name: getattr(cfg, name) for name in ("chain", "alpha", "delta", "eps", "eta", "k")}
    return out | ({"params": cfg.params} if cfg.params else {})


def check_key(name: str, cfg: SimulationConfig, speed: float) -> dict:
    """The cache key of the check ``name`` (``CHECKS``) of the wave at ``cfg`` at ``speed``."""
    return wave_key(cfg) | ({} if name in LAUNCH_CHECKS else {"speed": speed}) | CHECKS[name]


class Chain(ExactCore):
    """A chain's adapter. ``name``: what configurations and the command line call it; ``title``: its
    part of the report; ``alpha``: the contact exponent where the chain's asymptotics fix it (None
    where it is a parameter); ``commands``: the chain-specific commands and options it answers
    (``lambda``, ``antiresonance``, ``two-sided``)."""

    title: str
    commands: frozenset[str] = frozenset()
    signed_tail: bool = False  # whether the tail's sign is reported (it changes where the tail vanishes)
    compare_keys: frozenset[str] = frozenset()  # the keys of compare(): what a join adds besides the checks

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
    def run_inputs(self) -> tuple:
        """The generated functions a run of the chain reads: its launch (the leading order and its
        speed), its force law and the branches and wavenumbers its tail is sought at. With the
        simulation's sources they are all a run depends on (:meth:`run_key`)."""

    def run_key(self, cfg: SimulationConfig) -> dict:
        """What names a run of ``cfg`` in the cache: its configuration's key and the digest of the
        generated functions it reads (:meth:`run_inputs`; ``reports.cache.BY_INPUTS``), not the
        ``derive`` sources: an edit of the derivation that leaves those functions alone leaves every
        run valid."""
        return cfg.key() | {"derived": self.inputs_digest}

    @cached_property
    def inputs_digest(self) -> str:
        """The digest of :meth:`run_inputs`, kept in the derived cache beside them (an entry of its own,
        computed where they are loaded), so that a process that only reads runs' keys, as the report's
        own does, reads it instead of rebuilding the functions."""
        return derived.cached(self.kind("run-inputs"), self._digest_of_inputs)

    def _digest_of_inputs(self) -> str:
        return derived.value_digest(self.run_inputs())[:16]

    def extras(self, cfg: SimulationConfig) -> dict:
        """What ``nanoptera simulate`` prints besides the measured result (none by default)."""
        return {}

    @property
    def cache_kind(self) -> str:
        """Cache folder of the chain's measured runs (shared by ``simulate`` and the sweeps)."""
        return self.kind("simulation")

    def measure(self, cfg: SimulationConfig, progress: bool = True, use_cache: bool = True,
                checks: tuple[str, ...] = RUN_CHECKS) -> dict:
        """Simulate and measure pulse and tail (:meth:`simulation`), then join the formula and the
        ``checks`` (``CHECKS``: by default the solver's tail and the exact-core predictions at the
        run's measured speed; ``settled``, the wave its launch settles into) (:meth:`join`): the run
        and each check cached apart (``use_cache``), so an edit to the solver or the asymptotics
        leaves the run's entry valid."""
        run = self._cached(self.cache_kind, self.run_key(cfg), lambda: self.simulation(cfg, progress), use_cache)
        checks = {name: self._cached(self.kind(name), check_key(name, cfg, run["speed"]),
                                    lambda name=name: self.check(name, cfg, run["speed"]), use_cache)
                  for name in checks}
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
                | {"warnings": results.contact_warnings(m)})

    def check(self, name: str, cfg: SimulationConfig, speed: float) -> dict:
        """The check ``name`` (``CHECKS``) of the wave at ``cfg`` moving at ``speed``."""
        return {"solver": self.solver_check, "exact": self.exact_check, "settled": self.settled_check}[name](cfg, speed)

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
        the corrections added one at a time (``EXACT_VARIANTS``; ``exact_amplitude_v``: every one,
        ``exact_truncation_error`` its outer expansion's error estimate), so a report can show what
        each buys; one predictor, so each core is solved once. A variant
        that cannot be computed is None, with its reason in ``exact_errors`` (e.g. without the loaded
        speed, the eta = 0 core at a speed below its sound speed does not exist);
        ``exact_still_falling``: the full prediction's :attr:`asymptotics.Truncation.still_falling`;
        the full prediction alone is held to its round-off floor (``StokesPredictor.tails``;
        ``exact_round_off_floor``)."""
        tops, errors = {}, {}
        try:
            predictor = self.stokes_predictor(cfg, speed)
        except NanopteraError as exc:  # no resonance, no solitary wave at this speed
            return ({v.key: None for v in EXACT_VARIANTS}
                    | {"exact_errors": {v.key: str(exc) for v in EXACT_VARIANTS}, "exact_truncation_error": None})
        for v in EXACT_VARIANTS:
            try:
                floor = v.key == "exact_amplitude_v"  # the prediction's floor; a variant shows what a correction moves
                tops[v.key] = max(predictor.tails(v.corrections, floor), key=lambda t: t.amplitude)
            except NanopteraError as exc:  # SolverError, or no formula wavenumber to switch the matching off
                errors[v.key] = str(exc)
        every = tops.get("exact_amplitude_v")
        return ({v.key: tops[v.key].amplitude if v.key in tops else None for v in EXACT_VARIANTS}
                | {"exact_errors": errors, "exact_truncation_error": every.truncation_error if every else None,
                   "exact_still_falling": every.still_falling if every else None,
                   "exact_round_off_floor": every.floor if every else None})

    def solver_check(self, cfg: SimulationConfig, speed: float) -> dict:
        """The nanopteron solver at the run's measured speed (:meth:`nanopteron_resolved`): the second
        ground truth, sharing nothing with the run but the speed. A wave the solver cannot give (it
        does not converge, or there is none at this speed) is its error line (``solver_error``),
        every other key None."""
        try:
            solved = self.wave.resolved(self.wave_values(cfg), speed=speed)
        except (SolverError, NoWaveError) as exc:
            return {"solver_error": str(exc), **{f"solver_{k}": None for k in SOLVER_FIELDS}}
        return {"solver_error": None, **{f"solver_{k}": solved[k] for k in SOLVER_FIELDS}}

    def orientation(self, cfg: SimulationConfig) -> float:
        """The sign that takes the solver's strains to the simulator's: 1 (a chain whose solitary
        waves are compressions, run as they are)."""
        return 1.0

    def settled(self, cfg: SimulationConfig, use_cache: bool = True) -> dict:
        """The travelling wave a pulse launched at ``cfg`` settles into (:meth:`settled_check`, cached:
        the entry the run's check shares), each key without its prefix; NoWaveError where there is none."""
        out = self._cached(self.kind("settled"), check_key("settled", cfg, None), lambda: self.settled_check(cfg),
                           use_cache)
        if out["settled_error"] is not None:
            raise NoWaveError(out["settled_error"])
        return {key.removeprefix("settled_"): value for key, value in out.items()
                if key.startswith("settled_") and key != "settled_error"}

    def settled_check(self, cfg: SimulationConfig, speed: float | None = None) -> dict:
        """The travelling wave the pulse launched at ``cfg`` settles into, predicted without
        simulating (numerics.settled): the solver's wave holding the launch's energy, at its speed,
        with its tail as :meth:`nanopteron_resolved` gives it, and the launch's speed and energy
        (``SETTLED_FIELDS``, each ``settled_`` + key); a launch with no such wave is its error line
        (``settled_error``), every other key None. ``speed``, a run's, is not used: the prediction is
        the launch's."""
        lattice, values, sign = cfg.lattice(), self.wave_values(cfg), self.orientation(cfg)
        launch = self.profiles(cfg)
        target = settled.launch_energy(lattice, launch)
        energy = lambda c: settled.wave_energy(lattice, quietest(self.wave.solve(values, speed=c)), c, sign)
        try:
            found = settled.settled_speed(energy, target, launch.c)
            tail = self.wave.resolved(values, speed=found)
        except (SolverError, NoWaveError) as exc:
            return {"settled_error": str(exc), **{f"settled_{key}": None for key in SETTLED_FIELDS}}
        out = {"speed": found, "launch_speed": launch.c, "launch_energy": target} | tail
        return {"settled_error": None, **{f"settled_{key}": out[key] for key in SETTLED_FIELDS}}

    def nanopteron_resolved(self, *, alpha: float | None = None, delta: float, eta: float, k: float = 1.0,
                            speed: float) -> dict:
        """The solver's wave in the first of ``SOLVER_PRECISIONS`` that resolves the tail (double, then
        long double, whose round-off floor is lower), the last one's where none does
        (:meth:`reports.model.ModelWave.resolved`)."""
        given = {"alpha": self.exponent(alpha, k), "delta": delta, "eta": eta, "k": k}
        return self.wave.resolved({name: given[name] for name in self.functions.parameters}, speed=speed)

    def stokes_predictor(self, cfg: SimulationConfig, speed: float,
                         precision: str = "double") -> asymptotics.StokesPredictor:
        """The exact-core predictor (numerics.asymptotics) of the wave at ``cfg`` moving at ``speed``:
        its travelling-wave problem, the formula's wavenumber (None where it lies past the branch
        search: needed only without the matched wavenumber), the chain's outer expansion and its
        light particles' equations (numerics.bind)."""
        try:
            q_formula = self.branch(cfg)(speed)[0]
        except NoWaveError:
            q_formula = None
        return self.wave.predictor(self.wave_values(cfg), speed, precision, q_formula)

    def predict_exact(self, cfg: SimulationConfig, c: float | None = None,
                      corrections: asymptotics.Corrections = asymptotics.Corrections(),
                      precision: str = "double") -> dict:
        """The tail predicted on the exact eta = 0 core (numerics.asymptotics): the Stokes jump as the
        resonant residue of the response the core drives, at speed ``c`` (default ``c_eps``), with the
        finite-eta ``corrections`` switched as given (:func:`reports.results.exact_prediction`: the
        keys of :meth:`predict` that it computes, ``c``, ``wavenumber``, ``frequency``,
        ``amplitude``, with the signed amplitude where the tail's phase is fixed by the wave's
        symmetry, the core's speed, the outer order and its truncation estimate, the formula's
        wavenumber, every resonance's tail, and which corrections were on)."""
        speed = self.wave_speed(cfg, c)
        return results.exact_prediction(self.name, speed, self.stokes_predictor(cfg, speed, precision), corrections)

    def nanopteron(self, *, alpha: float | None = None, delta: float, eta: float, k: float = 1.0, speed: float,
                   precision: str = "double", solution: bool = False) -> dict:
        """The travelling wave at ``speed`` solved directly (numerics.nanopteron): its one-sided tail
        (``amplitude_v``: of the tail signal the simulator measures, signed where
        :attr:`signed_tail`; None where unresolved, with ``raw_amplitude_v`` and the ``floor`` below
        which it lies), every tail wavenumber's, and how it was solved. ``solution``: also the
        :class:`~numerics.nanopteron.Nanopteron` itself (key ``solution``)."""
        a = self.exponent(alpha, k)
        given = {"alpha": a, "delta": delta, "eta": eta, "k": k}
        sol = self.wave.solve({name: given[name] for name in self.functions.parameters}, speed=speed,
                              precision=precision)
        wave = {"chain": self.name, "alpha": a, "delta": delta, "eta": eta, "k": k if self.alpha is None else None}
        return results.solved_wave(sol, self.signed_tail, wave) | ({"solution": sol} if solution else {})
