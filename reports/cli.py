"""The ``nanoptera`` command line.

Every number printed comes from the generated functions of ``derive`` or from ``numerics``. Bad
input, and anything else the user can mend (a :class:`~nanoptera.errors.NanopteraError`), gives one
line on stderr and exit status 2, before anything is computed where it can be checked first; a run
that could not finish or fit is refused the same way. Any other exception is a bug and is said to be
one (exit status 1). Output is strict JSON (RFC 8259): a number that is not
finite is printed as null, with the reason in ``warnings``; every warning (and every assumption of
the asymptotics that fails at the parameters given) is also one line on stderr. Ctrl-C: one line,
exit status 130; SIGTERM: one line, exit status 143 (reports.interrupts).
"""
from __future__ import annotations

import argparse
import os
import sys
import traceback
import warnings as pywarnings
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

from nanoptera.errors import NanopteraError, ParameterError

from .interrupts import INTERRUPTED, TERMINATED, Terminated, stopped
from .options import LazyChoices, Parser, model_arg, named_model, number, pool_args, sweep_args, wave_args

if TYPE_CHECKING:  # the commands' modules (.commands) are imported once a command line is parsed
    from nanoptera.derive.lattice import Model

    from .output import Answer

def corrections() -> list[str]:
    """--without's names (:func:`.commands.corrections`)."""
    from .commands import corrections as names
    return list(names())


def with_command(command: str) -> list[str]:
    from .registry import with_command as chains
    return chains(command)


def integrators() -> list[str]:
    from nanoptera.numerics.integrators import SCHEMES
    return sorted(SCHEMES)


def precisions() -> list[str]:
    from nanoptera.numerics.simulate import PRECISIONS
    return sorted(PRECISIONS)


def kernels() -> tuple[str, ...]:
    from nanoptera.numerics.compiled import KERNELS
    return KERNELS

EXAMPLES = {  # one command line each subcommand's help ends with
    "derive": "nanoptera derive woodpile --latex",
    "predict": "nanoptera predict woodpile --alpha 1.5 --delta 5 --eta 0.2 --eps 0.3 --core exact",
    "simulate": "nanoptera simulate woodpile --alpha 1.5 --delta 5 --eta 0.2 --eps 0.3 --target 1e-2",
    "nanopteron": "nanoptera nanopteron woodpile --alpha 1.5 --delta 5 --eta 0.2 --speed 1.82106",
    "lambda": "nanoptera lambda diatomic --terms 200",
    "turning-point": "nanoptera turning-point diatomic --delta 5 --eps 0.5 --eta 0.3 --check",
    "antiresonance": "nanoptera antiresonance diatomic --delta 5 --eps 0.5 --eta-min 0.18 --eta-max 0.45",
    "keys": "nanoptera keys raw_amplitude_v settled",
    "scenes": "nanoptera scenes",
    "run": "nanoptera run woodpile-timeseries --quick",
    "report": "nanoptera report --quick",
    "bench": "nanoptera bench --quick",
}


ANTIRESONANCE_METHODS = ("solver", "asymptotic", "simulation", "condition")

# Bounds on the work one command may ask for, checked before it starts; each well above what the
# report's own runs need, so only a run that could not finish or fit is refused.
MAX_SITES = 16384  # 8x the largest domain a planned run grows to (numerics.control.PLANNED_MAX_SITES); the tail
# fit's demodulation matrix grows as the segment squared (numerics.measure._demodulate, ~1 GB at this size)
MAX_T_FINAL = 1e5  # ~15x the longest the report's runs are extended to (SimulationConfig.t_max = 6400)
MAX_TERMS = 2000  # lambda --terms: ~1 min; past ~400 terms the 50-digit working precision of
# derive.inner.extrapolate_diatomic_lambda loses digits (error estimate 1e-16 at 400, 8e-12 at 800), so more never helps


def settled_arg(p: Parser) -> None:
    """``--settled/--no-settled``: the wave a run launched at ``--eps`` settles into, beside the one
    asked (by default where the wave is asked by eps)."""
    p.add_argument("--settled", action=argparse.BooleanOptionalAction, default=None,
                   help="the slower wave a simulation launched at --eps settles into, its speed and tail (the "
                        "solver's wave that holds the launch's energy): given by default with --eps (seconds the "
                        "first time, then cached); --no-settled leaves it out")


def command(sub, name: str, summary: str) -> Parser:
    """The subcommand ``name``: ``summary`` in the command list and atop its help, its example below."""
    return sub.add_parser(name, help=summary, description=summary, epilog="example: " + EXAMPLES[name])


def build_parser(argv: Sequence[str] = (), model: Model | None = None) -> Parser:
    """The parser of command line ``argv``: a wave command's options include the parameters of the
    model it names (``model``, where given as an object, else :func:`.options.named_model`)."""
    spec = model if model is not None else named_model(argv)
    if spec is not None:
        from nanoptera.derive.models import parameters

        params = parameters(spec)
    else:
        params = None
    parser = Parser(prog="nanoptera", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)

    d = command(sub, "derive", "print a derivation step by step")
    model_arg(d)
    d.add_argument("--latex", action="store_true",
                   help="print a LaTeX fragment instead: amsmath align environments, labelled MODEL:N")

    p = command(sub, "predict", "the asymptotic prediction at one parameter set")
    model_arg(p)
    wave_args(p, params, with_eps=False)
    p_speed = p.add_mutually_exclusive_group(required=True)
    p_speed.add_argument("--eps", type=number("eps", 0.0), help="long-wave parameter: the wave at the speed c_eps "
                                                                 "it stands for (1:u00, e:leading)")
    p_speed.add_argument("--speed", type=number("speed", 0.0), help="wave speed c")
    settled_arg(p)
    p.add_argument("--two-sided", action="store_true",
                   help="symmetric two-sided nanopteron, half the amplitude (the woodpile's formula, e:woodpile_sn)")
    p.add_argument("--core", choices=("kdv", "exact"), default="kdv",
                   help="kdv (default): the published formula on the KdV leading order; exact: the Stokes jump "
                        "on the exact eta = 0 core (numerics.asymptotics)")
    p.add_argument("--without", choices=LazyChoices(corrections), action="append", default=[], metavar="CORRECTION",
                   help="with --core exact: switch a finite-eta correction off (repeatable): %(choices)s")

    s = command(sub, "simulate", "simulate, measure the tail and compare with the prediction")
    model_arg(s)
    wave_args(s, params)
    s.add_argument("--integrator", choices=LazyChoices(integrators), default=None, metavar="NAME",
                   help="time integrator, %(choices)s (default verlet; blanes_moan4 with --target)")
    s.add_argument("--target", type=number("target", 0.0), default=None,
                   help="relative error allowed in the tail amplitude: plan domain, step and run length from it")
    s.add_argument("--precision", choices=LazyChoices(precisions), default="double", metavar="PRECISION",
                   help="float type of the state, %(choices)s (longdouble, numpy's; double-double, compiled: lower "
                        "round-off floors)")
    s.add_argument("--dt-per-period", type=number("dt-per-period", 2.0), default=None,
                   help="time steps per shortest linear period (default 40; with --target, 3 to start)")
    s.add_argument("--sites", type=number("sites", 256, strict=False, integer=True, high=MAX_SITES,
                                           why=" (8x the largest domain a planned run takes)"), default=None,
                   help="cells in the periodic domain (default 1024, the paper's M; with --target, the "
                        "smallest that holds the tail segment)")
    s.add_argument("--t-final", type=number("t-final", 0.0, high=MAX_T_FINAL,
                                             why=" (~15x the longest the report's runs are extended to)"), default=None,
                   help="run length (default 1600: the tail amplitude is then steady to 1e-3; with --target, "
                        "400, the first check)")
    s.add_argument("--t-max", type=number("t-max", 0.0, high=MAX_T_FINAL,
                                           why=" (~15x the longest the report's runs are extended to)"), default=None,
                   help="longest a run whose tail is not yet steady is extended to (default 6400)")
    s.add_argument("--kernel", choices=LazyChoices(kernels), default="auto", metavar="KERNEL",
                   help="%(choices)s; auto (default): the compiled span where numba is installed and the scheme "
                        "has one (the same numbers bit for bit), else numpy")
    s.add_argument("--no-cache", action="store_true", help="recompute even if a cached result exists")
    s.add_argument("--settled", action="store_true",
                   help="also the wave the launch is predicted to settle into, without simulating (settled_*: "
                        "the solver's wave that holds the launch's energy), beside the speed the run measured")

    tw = command(sub, "nanopteron", "the travelling wave solved directly: its exact one-sided tail")
    model_arg(tw)
    wave_args(tw, params, with_eps=False)
    speed = tw.add_mutually_exclusive_group(required=True)
    speed.add_argument("--speed", type=number("speed", 0.0), help="wave speed c (e.g. a simulation's measured speed)")
    speed.add_argument("--eps", type=number("eps", 0.0),
                       help="long-wave parameter: the speed c_eps it stands for (1:u00, e:leading)")
    settled_arg(tw)
    tw.add_argument("--precision", choices=("double", "longdouble"), default="double",
                    help="working precision of the residual (longdouble: numpy's long double, a lower round-off floor)")
    tw.add_argument("--profile", default=None, metavar="FILE",
                    help="write the wave's profile as CSV: x, each strain r1, r2 (the measured tail is a combination "
                         "of them, as the simulator's), the eta = 0 core r_eta0")

    lam = command(sub, "lambda", "Lambda_1- c^2/delta^(3/2) from the inner problem (e:Lambda)")
    lam.add_argument("chain", choices=LazyChoices(lambda: with_command("lambda")), metavar="CHAIN",
                     help="a chain with the inner problem's Lambda: %(choices)s")
    lam.add_argument("--terms", type=number("terms", 20, strict=False, integer=True, high=MAX_TERMS,
                                             why=" (past ~400 the working precision loses digits)"), default=200,
                     help="terms of the inner problem's series before its Richardson extrapolation (default 200)")
    lam.add_argument("--json", action="store_true", help="print one JSON object")

    tp = command(sub, "turning-point", "the light response's turning point on the exact eta = 0 core: "
                                              "its singulant, Lambda and the tail it switches on")
    tp.add_argument("chain", choices=LazyChoices(lambda: with_command("turning-point")), metavar="CHAIN",
                    help="a chain whose light response has turning points: %(choices)s")
    wave_args(tp, params)
    tp.add_argument("--check", action="store_true",
                    help="also integrate the same core's linear response exactly (DOP853, seconds) and give the ratio")

    ar = command(sub, "antiresonance", "the mass ratios at which the tail of a period-two chain vanishes "
                                              "(anti-resonances, e:ortho)")
    model_arg(ar)
    wave_args(ar, params, with_eta=False, with_eps=False)
    ar_speed = ar.add_mutually_exclusive_group(required=True)
    ar_speed.add_argument("--eps", type=number("eps", 0.0), help="long-wave parameter: the wave at the speed c_eps "
                                                                  "it stands for (1:u00, e:leading), and where the "
                                                                  "simulations are launched")
    ar_speed.add_argument("--speed", type=number("speed", 0.0), help="wave speed c (the solver's and the "
                                                                      "asymptotics' zeros at it)")
    ar.add_argument("--eta-min", type=number("eta-min", 0.0), required=True,
                    help="the range's lower end: eta = sqrt(light mass / heavy mass)")
    ar.add_argument("--eta-max", type=number("eta-max", 0.0), required=True, help="the range's upper end")
    ar.add_argument("--method", choices=ANTIRESONANCE_METHODS, default="solver",
                    help="how the zeros are found: solver (default, under a minute): the nanopteron solver's tail at "
                         "the wave's speed; asymptotic: the exact-core prediction's (minutes: an outer expansion at "
                         "each eta); simulation: planned simulations launched at --eps, bisected (minutes a point); condition: the orthogonality condition "
                         "(e:ortho) of the formula: the derived phase, and the paper's for its diatomic chain")
    # the report's sweep takes 15 points and 4 halvings; each point is a planned run of up to minutes,
    # and 20 halvings bracket a zero to 1e-6 of the spacing, far under any run's time-step resolution
    ar.add_argument("--points", type=number("points", 2, strict=False, integer=True, high=200,
                                             why=" (each point is a planned run)"), default=12,
                    help="etas sampled evenly across the range for the tail's sign (default 12)")
    ar.add_argument("--refine", type=number("refine", 0, strict=False, integer=True, high=20,
                                             why=" (halvings of a bracket)"), default=4,
                    help="with --method simulation: halvings of each bracket (default 4)")
    pool_args(ar)

    kg = command(sub, "keys", "what every key of the commands' answers means (their --json objects)")
    kg.add_argument("key", nargs="*", help="only these keys (default: every key)")
    kg.add_argument("--json", action="store_true", help="print one JSON object, key -> meaning")
    command(sub, "scenes", "list the scenes (figures, tables, checks): runs quick/full, summary")
    r = command(sub, "run", "build one scene, or all")
    r.add_argument("scene", help="scene name from 'nanoptera scenes', or 'all'")
    sweep_args(r)
    rep = command(sub, "report", "build every scene into reports/build/nanoptera.tex and compile it")
    rep.add_argument("--model", default=None, metavar="NAME",
                     help="only this shipped model's part (its scenes, 'nanoptera scenes' lists them)")
    sweep_args(rep)
    rep.add_argument("--no-pdf", action="store_true", help="write the .tex only")
    b = command(sub, "bench", "work-precision benchmark of the integrators (reports.bench)")
    b.add_argument("--quick", action="store_true", help="smaller domain and shorter runs (a few minutes)")
    b.add_argument("--model", default=None, metavar="NAME",
                   help="a shipped model's cases instead of the paper's chains' (easy and hard: its report sweep's ends)")
    b.add_argument("--json", action="store_true", help="print one JSON object with every point")
    return parser


def answer(argv: list[str], model: Model | None = None) -> Answer:
    """A wave command's answer (the Python API's, :mod:`nanoptera.reports.api`): ``argv`` parsed as
    the command line's, the model object ``model`` in place of the one it names where given; a
    :class:`~nanoptera.errors.NanopteraError` for bad input, as the command line's one line."""
    args = build_parser(argv, model).parse_args(argv)
    if model is not None:
        args.chain = model
    import numpy as np

    from .commands import run
    from .output import Answer
    with np.errstate(all="ignore"):  # a number that is not finite is in the answer's warnings
        out = run(args)
    if not isinstance(out, Answer):
        raise ParameterError(f"{args.command} prints as it goes; it has no answer to return")
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the command line; the exit status: 0 done, 2 a :class:`~nanoptera.errors.NanopteraError`
    (one line on stderr), 130 interrupted, 1 a bug (any other exception: one line saying so, the
    traceback where ``NANOPTERA_TRACEBACK`` is set)."""
    try:
        # floating-point warnings would be extra lines on stderr: a number that is not finite is
        # reported in the output's warnings instead (emit)
        if sys.stdout is None:  # started with stdout closed (>&-): the answer would be lost
            print("nanoptera: error: stdout is closed: nothing could be printed", file=sys.stderr)
            return 1
        with pywarnings.catch_warnings():
            pywarnings.filterwarnings("ignore", category=RuntimeWarning, module=r"numpy\.|scipy\.")
            pywarnings.showwarning = _show_warning  # a warning (an unwritable derivation cache) is one line
            argv = sys.argv[1:] if argv is None else argv
            args = build_parser(argv).parse_args(argv)  # before the commands' modules: --help imports none
            import numpy as np

            from .commands import run
            from .output import Answer, emit
            with np.errstate(all="ignore"):
                status = run(args)
            if isinstance(status, Answer):
                emit(status, args.json)
                status = 0
            sys.stdout.flush()  # a full disk or a closed pipe shows here, while it can still be said
            return status
    except NanopteraError as exc:
        print(f"nanoptera: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print("nanoptera: error: out of memory: ask for fewer --sites or a shorter --t-final", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # results computed so far are in the cache already (each stored when done)
        stopped("interrupted")
        return INTERRUPTED
    except Terminated:
        stopped("terminated")
        return TERMINATED
    except BrokenPipeError:  # the reader stopped early (| head): no traceback; stdout goes nowhere from here
        _drop_stdout()
        return 1
    except OSError as exc:
        if exc.filename is None:  # a write with no path of its own: to stdout (full disk, closed pipe)
            _drop_stdout()
            print(f"nanoptera: error: the output could not be written to stdout ({exc.strerror or exc})",
                  file=sys.stderr)
            return 1
        print(f"nanoptera: error: {exc.filename}: {exc.strerror or exc}", file=sys.stderr)  # a file it was asked for
        return 2
    except Exception as exc:  # a bug of the workbench, not bad input: said as one
        print(f"nanoptera: internal error (a bug, not your input): {_one_line(exc)}; please report it with the "
              f"command line to the nanoptera developers (NANOPTERA_TRACEBACK=1 prints the traceback)", file=sys.stderr)
        if os.environ.get("NANOPTERA_TRACEBACK"):
            traceback.print_exc()
        return 1


def _drop_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's own flush at exit raises nothing more."""
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as one line on stderr (restored with the rest of the warnings state on return)."""
    print(f"nanoptera: warning: {message}", file=sys.stderr if file is None else file)


def _one_line(exc: BaseException) -> str:
    """The error's message on one line; a bug's says what kind and where it was raised."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    if isinstance(exc, NanopteraError):
        return text
    frame = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    where = f" at {Path(frame.filename).name}:{frame.lineno}" if frame else ""
    return f"{type(exc).__name__}: {text}{where}"


if __name__ == "__main__":
    raise SystemExit(main())
