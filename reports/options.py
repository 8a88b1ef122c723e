"""The command line's option parsers: a number checked for what it must be (finite, its bounds, an
integer of any size), named in one line when it is not; the options every wave or sweep command
shares; choices computed on first use; a parser whose errors are
:class:`~nanoptera.errors.ParameterError` (one line, exit 2)."""
from __future__ import annotations

import argparse
import math
from functools import cached_property
from typing import TYPE_CHECKING, Callable, Iterable, Iterator, Sequence

from nanoptera.errors import ModelError, ParameterError

if TYPE_CHECKING:
    from nanoptera.derive.parameters import Parameter


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one clear line, no usage dump
        raise ParameterError(message)


class LazyChoices:
    """An option's choices computed when first asked for (a value checked, a help printed), so that
    building the parser imports none of the modules that define them; give the option a metavar, or
    argparse lists the choices as it builds."""

    def __init__(self, compute: Callable[[], Iterable[str]]) -> None:
        self._compute = compute

    @cached_property
    def _values(self) -> tuple[str, ...]:
        return tuple(self._compute())

    def __contains__(self, value: object) -> bool:
        return value in self._values

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)


def number(name: str, low: float | None = None, strict: bool = True, integer: bool = False,
           high: float | None = None, why: str = ""):
    """Parser of option ``name``: a finite number above ``low`` (at least, unless ``strict``) and at
    most ``high`` (``why``: where that limit comes from), an integer where ``integer``."""
    def parse(text: str):
        shown = text if len(text) <= 32 else f"{text[:12]}...{text[-8:]} ({len(text)} characters)"
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be {'an integer' if integer else 'a number'}, "
                                             f"got {shown!r}") from None
        if not integer and not math.isfinite(value):  # an int is finite, and may be too large for a float
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {shown!r}")
        if low is not None and (value <= low if strict else value < low):
            rel = ">" if strict else ">="
            raise argparse.ArgumentTypeError(f"{name} must be {rel} {low:g}, got {shown}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"{name} must be at most {high:g}{why}, got {shown}")
        return value
    return parse


WAVE_COMMANDS = ("derive", "predict", "simulate", "nanopteron", "lambda", "turning-point", "antiresonance")
"""The commands that answer for one model: their options include the model's parameters."""

SHARED = ("alpha", "delta", "k")
"""Parameters the paper's chains' commands read by name: None on a command line whose model has none."""


def named_model(argv: Sequence[str]) -> str | None:
    """The model a wave command's line names, found before it is parsed (its parameters are options):
    the value of ``--model``, else the first word naming a shipped model or a ``.toml`` file."""
    from nanoptera.derive.models import SHIPPED

    if not argv or argv[0] not in WAVE_COMMANDS:
        return None
    for i, word in enumerate(argv):
        if word == "--model" and i + 1 < len(argv):
            return argv[i + 1]
        if word.startswith("--model="):
            return word.partition("=")[2]
    return next((word for word in argv[1:] if word in SHIPPED or word.endswith(".toml")), None)


def wave_args(p: argparse.ArgumentParser, params: tuple[Parameter, ...] | None, with_eta: bool = True,
              with_eps: bool = True) -> None:
    """The options of a wave command on a model with parameters ``params``: each (``--NAME``, with
    its meaning, range and default) but ``eta``, then ``--eta`` (required where ``with_eta``), ``--eps``
    (where ``with_eps``) and ``--json``. Without a model (``params`` None) no parameter; the help says
    how to see them."""
    taken = {option for action in p._actions for option in action.option_strings}
    names = tuple(param.name for param in params or () if param.name != "eta")
    for param in params or ():
        if param.name == "eta":
            continue
        if f"--{param.name}" in taken:
            raise ModelError(f"the model's parameter {param.name} is an option of the command already (rename it)")
        p.add_argument(f"--{param.name}", type=number(param.name), default=None, metavar=param.name.upper(),
                       help=f"{param.meaning}, in {param.range} (default {param.default:g})")
    p.set_defaults(parameters=names, **{name: None for name in SHARED if name not in names})
    if params is None:
        p.epilog = (p.epilog or "") + "; the model's parameters are options too: 'nanoptera COMMAND MODEL --help' lists them"
    if with_eps:
        p.add_argument("--eps", type=number("eps", 0.0), required=True, help="long-wave parameter, > 0")
    if with_eta:
        p.add_argument("--eta", type=number("eta", 0.0), required=True,
                       help="sqrt of the mass ratio (light mass eta^2, heavy mass 1), > 0")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def sweep_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true", help="small, representative version")
    pool_args(p)


def pool_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the simulations on the Dask cluster at ADDRESS (needs the 'cluster' extra)")
    p.add_argument("--workers", type=number("workers", 0, integer=True, high=1024,
                                             why=" (local processes)"), default=None,
                   help="local process pool size (default: all cores)")


def model_arg(p: argparse.ArgumentParser) -> None:
    """The model a command answers for: a shipped one by name, or a user's TOML file (``--model``)."""
    from nanoptera.derive.models import SHIPPED

    p.add_argument("chain", nargs="?", default=None, metavar="MODEL",
                   help=f"a shipped model ({', '.join(SHIPPED)}) or a model file (.toml)")
    p.add_argument("--model", default=None, metavar="FILE", help="a model file (TOML: name, family, force, parameters)")
    p.set_defaults(parameters=())


def model_values(args: argparse.Namespace) -> dict[str, float]:
    """The model's parameters given on the command line (``eta`` among them where the command takes it)."""
    given = {name: getattr(args, name) for name in args.parameters + ("eta",) if hasattr(args, name)}
    return {name: value for name, value in given.items() if value is not None}


def law_values(args: argparse.Namespace) -> dict[str, float]:
    """The force law's parameters among :func:`model_values`: every one but the family's ``eta`` and ``k``."""
    return {name: value for name, value in model_values(args).items() if name not in ("eta", "k")}
