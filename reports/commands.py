"""The work of each ``nanoptera`` command, once its command line is parsed (:mod:`.cli`): a wave
command returns its :class:`~.output.Answer` (computed by the chain's adapter, ``reports.registry``,
or for a model with none, from its generated functions, ``reports.model``); ``derive``, the scenes and
the report print as they go and return an exit status. Bad input is refused
(:class:`~nanoptera.errors.NanopteraError`) before anything is computed where it can be checked first;
a run that could not finish or fit is refused the same way.
"""
from __future__ import annotations

import argparse
import os
import sys
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from nanoptera.derive.models import SHIPPED, parameters
from nanoptera.errors import NoWaveError, ParameterError, SettingError
from nanoptera.numerics import bind, compiled
from nanoptera.numerics.asymptotics import Corrections
from nanoptera.numerics.control import PLANNED_START
from nanoptera.numerics.integrators import SPLITTINGS
from nanoptera.paths import probe_writable

from . import cache, registry
from .adapter import RUN_CHECKS
from .model import ModelWave
from .modelchain import ModelChain
from .options import law_values, model_values
from .output import Answer
from .registry import FIGURE_RUN

# Bounds on the work one command may ask for, checked before it starts; each well above what the
# report's own runs need, so only a run that could not finish or fit is refused.
MAX_CELL_STEPS = 2e10  # time steps x cells: ~40x the report's largest runs (2048 sites to t = 6400 at ~40 steps a
# period, ~5e8), some 5 to 15 minutes at the 2e7 to 6e7 cell-steps a second a compiled run makes here
DEFAULT_MEMORY = 8 * 2**30  # what a run may hold where the machine's physical memory cannot be read

def memory_limit() -> float:
    """Bytes a run may hold: this machine's physical memory (``DEFAULT_MEMORY`` where unknown)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return float(DEFAULT_MEMORY)


def corrections() -> dict[str, str]:
    """--without's names for the finite-eta corrections of --core exact: the fields of
    numerics.asymptotics.Corrections, spelled with hyphens."""
    return {f.name.replace("_", "-"): f.name for f in fields(Corrections)}


def run(args: argparse.Namespace) -> Answer | int:
    """The command ``args`` asks for: a wave command's :class:`~.output.Answer`, or the exit status
    of one that prints as it goes (``derive``, ``bench``, the scenes)."""
    if args.command == "bench":
        from . import bench
        return bench.run(args)
    if args.command in ("scenes", "run", "report"):
        return run_scenes(args)
    if args.command == "keys":
        return glossary(args)
    spec = model_spec(args)
    adapter = registry.CHAINS.get(spec)
    if getattr(args, "settled", None) and args.eps is None:
        raise ParameterError("--settled asks for --eps: the launch whose pulse settles")
    if adapter is None:  # a model with no adapter of its own: the commands its generated functions answer
        answer = model_command(ModelWave(spec), args)
    else:
        defaults = {p.name: p.default for p in parameters(adapter.name)}
        for name in getattr(args, "parameters", ()):  # a parameter not given: the model's default, as the Python API's
            if getattr(args, name) is None:
                setattr(args, name, defaults[name])
        answer = chain_command(adapter, args)
    if args.command in ("predict", "nanopteron") and args.eps is not None and args.settled is not False:
        answer = with_settled(answer, adapter or ModelChain(spec), args)
    return answer


def with_settled(answer: Answer, chain, args: argparse.Namespace) -> Answer:
    """``answer`` with the wave a pulse launched at ``--eps`` settles into (``settled``); where there
    is none, the reason: an error where ``--settled`` asked for it, else a warning and ``settled`` None."""
    try:
        found = chain.settled(launch(chain, args))
    except NoWaveError as exc:
        if args.settled:
            raise
        return replace(answer, values=answer.values | {"settled": None},
                       assumptions=answer.assumptions + (f"no settled wave predicted: {exc}",))
    return replace(answer, values=answer.values | {"settled": found})


def run_checks(args: argparse.Namespace) -> tuple[str, ...]:
    """What ``simulate`` joins its run with: the solver and the exact core at its measured speed, and
    with ``--settled`` the wave its launch is predicted to settle into (keys ``settled_*``)."""
    return RUN_CHECKS + (("settled",) if args.settled else ())


def launch(chain, args: argparse.Namespace):
    """The run a simulation at ``--eps`` would make of the wave the command names (its configuration)."""
    if isinstance(chain, ModelChain):
        return chain.config(eps=args.eps, eta=args.eta, k=args.k, params=law_values(args))
    return chain.config(alpha=args.alpha, delta=args.delta, eps=args.eps, eta=args.eta, k=spring(args))


def glossary(args: argparse.Namespace) -> int:
    """``nanoptera keys``: each key asked (default every key) and its meaning (reports.keys), a line
    each or one JSON object; ParameterError naming a key no answer holds."""
    import json

    from .keys import glossary as every

    known = every()
    unknown = [key for key in args.key if key not in known]
    if unknown:
        raise ParameterError(f"no answer has the key {unknown[0]!r} ('nanoptera keys' lists them)")
    asked = {key: known[key] for key in args.key or known}
    if args.json:
        print(json.dumps(asked))
    else:
        for key, meaning in asked.items():
            print(f"{key:>26}  {meaning}")
    return 0


def model_spec(args: argparse.Namespace) -> str:
    """The model a command names: its positional name or file, or ``--model FILE`` (one of them)."""
    given = [x for x in (args.chain, getattr(args, "model", None)) if x is not None]
    if len(given) != 1:
        raise ParameterError("name one model: a shipped one (" + ", ".join(SHIPPED) + ") or --model FILE")
    return given[0]


def speed_from(args: argparse.Namespace) -> str:
    """Where the wave's speed comes from: given (``--speed``), or the speed c_eps ``--eps`` stands for."""
    return "given" if args.eps is None else f"c_eps(eps = {args.eps:g}) (1:u00, e:leading)"


def spring(args: argparse.Namespace) -> float:
    """``--k``, the woodpile's resonator spring: 1 where not given (the paper does not state it)."""
    return 1.0 if args.k is None else args.k


def chain_command(chain, args: argparse.Namespace) -> Answer | int:
    """A command on one of the paper's chains, through its adapter (reports.adapter.Chain)."""
    if args.command == "derive":
        return derivation(chain.name, args.latex)
    if args.command == "lambda":
        return Answer(args.command, chain.lambda_estimate(args.terms))
    if args.command == "antiresonance":
        if "antiresonance" not in chain.commands:
            raise ParameterError(f"antiresonance: the {chain.name} chain's tail has no anti-resonances")
        return antiresonances(chain, args)
    if args.command == "turning-point":
        chain.check_parameters(alpha=args.alpha, delta=args.delta, eps=args.eps, eta=args.eta)
        cfg = chain.config(alpha=args.alpha, delta=args.delta, eps=args.eps, eta=args.eta, k=spring(args))
        out = chain.turning_points(cfg, check=args.check)
        if out is None:
            raise NoWaveError("no turning point within the continuation's reach of the exact core")
        return Answer(args.command, out, tuple(chain.assumptions(cfg)))
    if args.command == "nanopteron":
        return nanopteron(chain, args)
    wave = dict(alpha=args.alpha, delta=args.delta, eps=args.eps, eta=args.eta, k=spring(args))
    chain.check_parameters(**wave)  # before anything is computed from them
    if args.command == "predict":
        if args.two_sided and "two-sided" not in chain.commands:
            raise ParameterError(f"--two-sided: the {chain.name} asymptotics are one-sided")
        cfg = chain.config(**wave | {"eps": formula_eps(chain, args)})
        out = {"speed_from": speed_from(args)} | prediction(chain, cfg, args)
        return Answer(args.command, out, () if cfg.eps is None else tuple(chain.assumptions(cfg)))
    cfg = simulation(chain, args)
    out = chain.measure(cfg, progress=True, use_cache=not args.no_cache, checks=run_checks(args))
    return Answer(args.command, out | chain.extras(cfg), tuple(chain.assumptions(cfg)))


def model_command(wave: ModelWave, args: argparse.Namespace) -> Answer | int:
    """``derive``, ``predict --core exact`` and ``nanopteron`` on a model with no adapter of its own
    (reports.model): from its generated functions alone."""
    if args.command == "derive":
        return derivation(wave.spec, args.latex)
    if args.command == "simulate":
        return model_simulation(ModelChain(wave.spec), args)
    if args.command not in ("predict", "nanopteron", "antiresonance"):
        raise ParameterError(f"{args.command} is not yet available for the {wave.name} model "
                             "(derive, predict --core exact, nanopteron, antiresonance and simulate are)")
    values = wave.values(model_values(args))
    speed = args.speed if args.eps is None else wave.speed(values, args.eps)
    out = {"speed_from": speed_from(args)}
    if args.command == "antiresonance":
        for option in ("eta_min", "eta_max"):
            wave.values(values | {"eta": getattr(args, option)})  # its range, before any solve
        check_eta_range(args)
        if args.method == "condition":
            law = {name: values[name] for name in wave.functions.law_parameters}
            zeros = ModelChain(wave.spec).predicted_antiresonances(law, condition_eps(args), args.eta_min, args.eta_max)
            return Answer(args.command, out | {"method": args.method, "condition": {"derived": zeros}})
        if args.method == "simulation":
            launch = {"eps": eps_of_runs(args), "params": law_values(args)} | ({} if args.k is None else {"k": args.k})
            return Answer(args.command, out | {"method": args.method,
                                               "simulation": simulated_antiresonances(ModelChain(wave.spec), launch, args)})
        return Answer(args.command, out | wave.antiresonances(values, speed=speed, eta_min=args.eta_min,
                                                              eta_max=args.eta_max, points=args.points, method=args.method))
    if args.command == "predict":
        if args.two_sided:
            raise ParameterError(f"--two-sided: the {wave.name} predictions are one-sided")
        if args.core == "kdv":
            if args.without:
                raise ParameterError("--without switches corrections of --core exact; the formula has none")
            chain = ModelChain(wave.spec)
            eps = args.eps if args.eps is not None else bind.eps_of(wave.functions.c_eps, {
                name: values[name] for name in wave.functions.law_parameters}, speed=speed)
            law = {name: values[name] for name in wave.functions.law_parameters}
            cfg = chain.config(eps=eps, eta=values["eta"], k=values.get("k"), params=law)
            return Answer(args.command, out | chain.predict(cfg, c=speed), tuple(chain.assumptions(cfg)))
        off = {corrections()[name]: False for name in args.without}
        return Answer(args.command, out | wave.predict_exact(values, speed=speed, corrections=Corrections(**off)))
    if args.profile is not None:
        check_writable_file(args.profile)
    out |= wave.nanopteron(values, speed=speed, precision=args.precision, solution=args.profile is not None)
    if args.profile is not None:
        write_profile(args.profile, out.pop("solution"))
        out["profile"] = args.profile
    return Answer(args.command, out)


def check_eta_range(args: argparse.Namespace) -> None:
    if not args.eta_min < args.eta_max:
        raise ParameterError("eta-min must be below eta-max")


def condition_eps(args: argparse.Namespace) -> float:
    """``--eps``, at whose c_eps the orthogonality condition is stated; ParameterError where none was given."""
    if args.eps is None:
        raise ParameterError("--method condition asks for --eps: the condition is stated at c_eps")
    return args.eps


def eps_of_runs(args: argparse.Namespace) -> float:
    """``--eps``, where the simulations are launched; ParameterError where the zeros were asked by speed."""
    if args.eps is None:
        raise ParameterError("--method simulation asks for --eps: the runs' launch (a pulse settles at its own speed)")
    return args.eps


def simulated_antiresonances(chain, launch: dict, args: argparse.Namespace) -> dict:
    """``antiresonance --method simulation``: planned runs launched at ``launch`` (the wave keywords
    of ``chain.config`` but eta), their tail's sign changes in eta bisected, with the solver's zero in
    each bracket (reports.antiresonance), on the process pool or the Dask cluster."""
    from . import antiresonance
    from .sweep import Pool, search

    run = antiresonance.numerical_antiresonances(chain, launch, args.eta_min, args.eta_max, args.points, args.refine,
                                                 FIGURE_RUN)
    cache.check_writable(chain.cache_kind)
    with Pool(args.scheduler, args.workers) as pool:
        return search(run, pool, desc="anti-resonance search")[0]


def model_simulation(chain: ModelChain, args: argparse.Namespace) -> Answer:
    """``nanoptera simulate`` on a model with no adapter of its own (reports.modelchain)."""
    cfg = simulation(chain, args, dict(eps=args.eps, eta=args.eta, k=args.k, params=law_values(args)))
    out = chain.measure(cfg, progress=True, use_cache=not args.no_cache, checks=run_checks(args))
    return Answer(args.command, out, tuple(chain.assumptions(cfg)))


def derivation(spec, latex: bool) -> int:
    """``nanoptera derive``: each step of the model's fullest derivation with its paper label, as text
    or as a LaTeX fragment (``align`` environments labelled by the model's name), printed once and
    kept in the derived cache (derive.numeric.printed_derivation)."""
    from nanoptera.derive.numeric import printed_derivation
    from nanoptera.derive.steps import format_step, latex_fragment

    steps = printed_derivation(spec)
    if latex:
        print(latex_fragment(steps, model_name(spec)))
        return 0
    for step in steps:
        print(format_step(step, False))
    return 0


def model_name(spec) -> str:
    """A model's name without building it: a shipped one's, a file's stem, a Model's own."""
    if isinstance(spec, str):
        return spec if spec in SHIPPED else Path(spec).stem
    return spec.name


def formula_eps(chain, args: argparse.Namespace) -> float | None:
    """The eps of ``predict``'s wave: ``--eps``; for a wave asked by ``--speed``, the eps whose c_eps
    is that speed where the published formula (in eps) is asked, None for the exact core (the core
    at the speed itself, which may lie below the long-wave sound speed: a settled pulse's does)."""
    if args.eps is not None or args.core == "exact":
        return args.eps
    try:
        return chain.eps_of(alpha=args.alpha, delta=args.delta, speed=args.speed)
    except NoWaveError as exc:
        raise NoWaveError(f"{exc}, where the published formula (in eps) has no eps: --core exact predicts at "
                          "any speed with a tail") from None


def prediction(chain, cfg, args: argparse.Namespace) -> dict:
    """``nanoptera predict``: the published formula (``--core kdv``) or the Stokes jump on the exact
    core with the corrections not named in ``--without``."""
    if args.core == "kdv":
        if args.without:
            raise ParameterError("--without switches corrections of --core exact; the published formula has none")
        return chain.predict(cfg, c=args.speed, **({"two_sided": True} if args.two_sided else {}))
    if args.two_sided:
        raise ParameterError("--two-sided: --core exact predicts the one-sided tail")
    off = {corrections()[name]: False for name in args.without}
    return chain.predict_exact(cfg, c=args.speed, corrections=Corrections(**off))


def antiresonances(chain, args: argparse.Namespace) -> Answer:
    """``nanoptera antiresonance`` on a paper chain: the zeros in ``[eta-min, eta-max]`` by
    ``--method`` (the solver's and the asymptotics' through the chain's wave, reports.model; the
    simulations'; the orthogonality condition's, e:ortho, with the derived and the paper's phase);
    the asymptotics' assumptions that fail at the range's end (the largest eta) are warned of."""
    chain.check_parameters(alpha=args.alpha, delta=args.delta, eps=args.eps, k=spring(args))
    alpha = chain.exponent(args.alpha, spring(args))  # refuses a parameter the chain does not take
    for option in ("eta_min", "eta_max"):
        try:
            chain.check_parameters(eta=getattr(args, option))
        except ParameterError as exc:
            raise ParameterError(str(exc).replace("eta", option.replace("_", "-"), 1)) from None
    check_eta_range(args)
    out = {"speed_from": speed_from(args), "method": args.method}
    if args.method in ("condition", "simulation"):
        eps = eps_of_runs(args) if args.method == "simulation" else condition_eps(args)
        assumptions = chain.assumptions(chain.config(alpha=args.alpha, delta=args.delta, eps=eps, eta=args.eta_max,
                                                     k=spring(args)))
        found = (chain.predicted_antiresonances(args.delta, eps, args.eta_min, args.eta_max)
                 if args.method == "condition" else simulated_antiresonances(chain, {"delta": args.delta, "eps": eps}, args))
        return Answer(args.command, out | {args.method: found}, tuple(assumptions))
    speed = args.speed if args.eps is None else chain.speed(alpha=args.alpha, delta=args.delta, eps=args.eps)
    given = {"alpha": alpha, "delta": args.delta, "k": spring(args)}
    values = {name: given[name] for name in chain.functions.parameters if name != "eta"}
    out |= chain.wave.antiresonances(values, speed=speed, eta_min=args.eta_min, eta_max=args.eta_max,
                                     points=args.points, method=args.method)
    return Answer(args.command, out, tuple(wave_assumptions(chain, args, args.eta_max)))


def nanopteron(chain, args: argparse.Namespace) -> Answer:
    """``nanoptera nanopteron``: the solver at ``--speed``, or at the c_eps of ``--eps``."""
    chain.check_parameters(alpha=args.alpha, delta=args.delta, eps=args.eps, eta=args.eta, k=spring(args))
    if args.profile is not None:
        check_writable_file(args.profile)
    chain.exponent(args.alpha, spring(args))  # refuses a parameter the chain does not take
    speed = args.speed if args.eps is None else chain.speed(alpha=args.alpha, delta=args.delta, eps=args.eps)
    out = {"speed_from": speed_from(args)}
    out |= chain.nanopteron(alpha=args.alpha, delta=args.delta, eta=args.eta, k=spring(args), speed=speed,
                            precision=args.precision, solution=args.profile is not None)
    if args.profile is not None:
        write_profile(args.profile, out.pop("solution"))
        out["profile"] = args.profile
    return Answer(args.command, out, tuple(wave_assumptions(chain, args, args.eta)))


def wave_assumptions(chain, args: argparse.Namespace, eta: float) -> list[str]:
    """The asymptotics' assumptions that fail for the wave at ``eta`` where it is asked by ``--eps``
    (they are stated in eps; a wave asked by ``--speed`` is the solver's alone)."""
    if args.eps is None:
        return []
    return chain.assumptions(chain.config(alpha=args.alpha, delta=args.delta, eps=args.eps, eta=eta, k=spring(args)))


def check_writable_file(path: str) -> None:
    """Refuse (:class:`~nanoptera.errors.SettingError`) a ``--profile`` path that is empty, a folder,
    or in a folder that does not exist or cannot be written, before the wave is solved."""
    folder = os.path.dirname(os.path.abspath(path))
    if not path:
        raise SettingError("--profile: the file name is empty")
    if os.path.isdir(path):
        raise SettingError(f"--profile: {path} is a folder, not a file")
    if not os.path.isdir(folder) or not os.access(folder, os.W_OK):
        raise SettingError(f"--profile: cannot write to {folder}")


def write_profile(path: str, sol) -> None:
    """The smallest-tailed symmetric member's strains and the eta = 0 core (the effective chain's
    strain), on the member's grid, as CSV with a header; a write that fails
    (a full disk, a device) is one line naming the path."""
    from nanoptera.numerics.nanopteron import profile_table
    header, table = profile_table(sol)
    try:
        np.savetxt(path, table, delimiter=",", header=header, comments="")
    except OSError as exc:
        raise SettingError(f"--profile: {path} could not be written ({exc.strerror or exc})") from None


def simulation(chain, args: argparse.Namespace, wave: dict | None = None):
    """The run ``nanoptera simulate`` asked for: planned from ``--target``, or the paper's settings;
    ``wave``: the configuration's wave keywords (default: the paper's chains' options)."""
    planned = args.target is not None
    given = {name: getattr(args, name) for name in ("sites", "t_final", "t_max", "dt_per_period", "integrator")
             if getattr(args, name) is not None}
    # unset settings: where a planned run starts, or SimulationConfig's defaults (the paper's)
    run = (PLANNED_START if planned else {"integrator": "verlet"}) | given
    run |= dict(precision=args.precision, target=args.target, kernel=args.kernel)
    if planned and args.target >= 1:
        raise ParameterError(f"target must be a relative error below 1, got {args.target:g}")
    if planned and run["integrator"] not in SPLITTINGS:
        raise ParameterError(f"--target plans fixed-step runs: {run['integrator']} is adaptive")
    if args.precision != "double" and run["integrator"] not in SPLITTINGS:
        raise ParameterError(f"--precision {args.precision} needs a fixed-step integrator, not {run['integrator']}")
    if wave is None:
        wave = dict(alpha=args.alpha, delta=args.delta, eps=args.eps, eta=args.eta, k=spring(args))
    cfg = chain.config(**wave, **run)
    if not args.no_cache and cache.lookup(chain.cache_kind, chain.run_key(cfg)) is None:
        cache.check_writable(chain.cache_kind)  # before the derivation and the run; a cached run is only read
    if cfg.t_final < 100 * cfg.sample_dt:
        raise ParameterError(f"t-final must be at least {100 * cfg.sample_dt:g} to average a tail")
    if args.kernel == "compiled":  # checked here, before the cache, which does not know the kernel
        why = compiled.unsupported(cfg.lattice(), cfg.integrator, cfg.precision)
        if why is not None:
            raise ParameterError(f"--kernel compiled: {why}")
    chain.check_run(cfg)  # a domain too small for the tail segment, a branch the tail cannot lie on
    check_work(chain, cfg)
    return cfg


def check_work(chain, cfg) -> None:
    """Refuse a run that could not finish (``MAX_CELL_STEPS``) or fit in memory (:func:`memory_limit`),
    from the estimate of the longest it may become (:meth:`Chain.footprint`), before it starts."""
    foot, longest = chain.footprint(cfg)
    length = max(cfg.t_final, cfg.t_max)
    how = (f"{longest.sites} sites to t = {length:g}"
           + ("" if length == cfg.t_final else f" (a run not yet steady is extended up to --t-max {cfg.t_max:g})")
           + (" (a planned run's largest domain and finest step)" if cfg.target is not None else ""))
    if not foot.cell_steps <= MAX_CELL_STEPS:
        raise ParameterError(f"the run would take ~{foot.steps:.3g} time steps on {how}, {foot.cell_steps:.3g} cell-steps "
                       f"over the limit of {MAX_CELL_STEPS:g}: ask for fewer --sites, a shorter --t-final or --t-max, "
                       f"a smaller --dt-per-period (or parameters with slower linear frequencies)")
    memory = memory_limit()
    if not foot.bytes <= memory:
        raise ParameterError(f"the run would hold ~{foot.bytes / 2**30:.3g} GiB (state and recorded samples) on {how}, "
                       f"more than this machine's {memory / 2**30:.3g} GiB: ask for fewer --sites or a shorter --t-final or --t-max")


def check_build_folder(folder: Path) -> None:
    """Refuse (:class:`~nanoptera.errors.SettingError`) a build folder (``NANOPTERA_BUILD``) that
    cannot be made or written, before any scene is built (:func:`nanoptera.paths.probe_writable`)."""
    try:
        probe_writable(folder)
    except OSError as exc:
        raise SettingError(f"build folder {folder} cannot be written ({exc.strerror or exc}): set NANOPTERA_BUILD "
                           "to a writable folder") from None


def run_scenes(args: argparse.Namespace) -> int:
    from . import scenes
    from .sweep import Pool
    if args.command == "scenes":
        for sc in scenes.SCENES.values():
            print(sc.line())
        return 0
    check_build_folder(scenes.base.BUILD)
    if args.command == "report":
        from .report import write_report
        names = None
        if args.model is not None:
            names = [name for name, sc in scenes.SCENES.items() if sc.chain == args.model]
            if not names:
                raise ParameterError(f"--model {args.model}: no part of the report; 'nanoptera scenes' lists them")
        with Pool(args.scheduler, args.workers) as pool:
            rep = write_report(args.quick, pool, compile_pdf=not args.no_pdf, names=names)
        hits = sum(r.stats.cached for r in rep.runs)
        computed = sum(r.stats.computed for r in rep.runs)
        print(f"{rep.tex} ({rep.wall_s:.0f} s; {rep.computed_ahead} jobs computed ahead of the scenes, which "
              f"read {hits} results from the cache and computed {computed})")
        print(rep.message)
        if not rep.ok:  # scenes not built or runs failed; each is stated in place in the .tex
            print(f"nanoptera: error: {rep.summary}", file=sys.stderr)
            return 1
        return 0 if rep.pdf is not None or args.no_pdf or "no latexmk" in rep.message else 1
    from .scenes.base import SceneFailed
    names = list(scenes.SCENES) if args.scene == "all" else [args.scene]
    unknown = [n for n in names if n not in scenes.SCENES]
    if unknown:
        raise ParameterError(f"unknown scene {unknown[0]!r}; 'nanoptera scenes' lists them")
    failed = 0
    with Pool(args.scheduler, args.workers) as pool:
        for name in names:
            try:
                files = scenes.build(name, args.quick, pool).output.files
            except SceneFailed as exc:
                print(f"nanoptera: error: {exc}", file=sys.stderr)
                failed += 1
                continue
            for path in files:
                print(path)
    return 1 if failed else 0
