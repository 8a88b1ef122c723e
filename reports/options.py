"""The command line's option parsers: a number checked for what it must be (finite, its bounds, an
integer of any size), named in one line when it is not; the options every wave or sweep command
shares; choices computed on first use; a parser whose errors are
:class:`~nanoptera.errors.ParameterError` (one line, exit 2)."""
from __future__ import annotations

import argparse
import math
from functools import cached_property
from typing import Callable, Iterable, Iterator

from nanoptera.errors import ParameterError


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


def wave_args(p: argparse.ArgumentParser, with_eta: bool = True, with_eps: bool = True) -> None:
    p.add_argument("--alpha", type=number("alpha", 1.0), default=None,
                   help="contact exponent, > 1 (where the chain's asymptotics fix it, that value)")
    p.add_argument("--delta", type=number("delta", 0.0), default=None, help="precompression, > 0 (the Hertzian chains')")
    if with_eps:
        p.add_argument("--eps", type=number("eps", 0.0), required=True, help="long-wave parameter, > 0")
    if with_eta:
        p.add_argument("--eta", type=number("eta", 0.0), required=True, help="sqrt of the mass ratio, > 0")
    p.add_argument("--k", type=number("k", 0.0), default=None,
                   help="resonator spring of the woodpile family (default 1; the paper does not state it)")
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
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter of the model's force law not named by an option (repeatable)")


def model_values(args: argparse.Namespace) -> dict[str, float]:
    """The model parameters given on the command line: the shared options that were given and every
    ``--param NAME=VALUE``; ParameterError for a malformed one."""
    given = {name: getattr(args, name, None) for name in ("alpha", "delta", "eta", "k")}
    for item in args.param:
        name, sep, text = item.partition("=")
        if not sep or not name.isidentifier():
            raise ParameterError(f"--param must be NAME=VALUE, got {item!r}")
        try:
            given[name] = number(name)(text)
        except argparse.ArgumentTypeError as exc:
            raise ParameterError(str(exc)) from None
    return {name: value for name, value in given.items() if value is not None}


def law_values(args: argparse.Namespace) -> dict[str, float]:
    """The force law's parameters among :func:`model_values`: every one but the family's ``eta`` and ``k``."""
    return {name: value for name, value in model_values(args).items() if name not in ("eta", "k")}
