"""What a command answers, and how the command line prints it: one :class:`Answer` for both the
command line and the Python API (:mod:`nanoptera.api`).

:meth:`Answer.to_dict` is the command line's ``--json`` object (strict JSON, RFC 8259: a number that
is not finite is None, with its reason in ``warnings``); its attributes read the same values, a
nested object as a :class:`Record` of its own.
"""
from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field

import numpy as np

from .cache import plain

# why a result is not finite, where it is known (else what NaN or infinity says)
NOT_FINITE = {"change": "run too short for the 3/4 comparison",
              "drift": "too few samples for the two halves of the average",
              "measurements_difference": "the tail amplitude is not finite"}


def strict(value, key: str, notes: list[str]):
    """``value`` with every number that is not finite replaced by None, a note in ``notes`` for each
    (numpy scalars as Python's, complex numbers as ``[re, im]``, as :func:`reports.cache.plain`)."""
    if isinstance(value, dict):
        return {k: strict(v, f"{key}.{k}" if key else str(k), notes) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [strict(v, f"{key}[{i}]", notes) for i, v in enumerate(value)]
    if isinstance(value, (complex, np.complexfloating)):
        return [strict(value.real, f"{key}.re", notes), strict(value.imag, f"{key}.im", notes)]
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        name = key.rsplit(".", 1)[-1].split("[")[0]
        reason = NOT_FINITE.get(name, "undefined, NaN" if math.isnan(value) else "beyond the double range")
        notes.append(f"{key}: not finite ({reason})")
        return None
    return value


class Record:
    """Read-only attribute access to a JSON object (``record.amplitude`` is ``record["amplitude"]``);
    a nested object is a Record too, a list stays a list."""

    def __init__(self, values: dict) -> None:
        self._values = values

    def __getattr__(self, name: str):
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            value = self._values[name]
        except KeyError:
            raise AttributeError(f"no {name!r} here; the keys: {', '.join(self._values)}") from None
        return Record(value) if isinstance(value, dict) else value

    def __getitem__(self, key: str):
        return self._values[key]

    def __contains__(self, key: str) -> bool:
        return key in self._values

    def __dir__(self) -> list[str]:
        return [k for k in self._values if k.isidentifier()]

    def to_dict(self) -> dict:
        return dict(self._values)

    def __repr__(self) -> str:
        shown = ", ".join(f"{k}={_short(v)}" for k, v in self._values.items() if not isinstance(v, (dict, list)))
        return f"{type(self).__name__}({shown})"


def _short(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else repr(value)


@dataclass(frozen=True)
class Answer:
    """A command's result (``values``, as computed) and the asymptotics' assumptions that fail at
    the parameters asked (``assumptions``, each a warning before the result's own)."""

    command: str
    values: dict
    assumptions: tuple[str, ...] = field(default=())

    def to_dict(self) -> dict:
        """The answer as strict JSON: every number finite or None (a warning says why), a
        ``warnings`` list last."""
        notes = list(self.assumptions) + list(self.values.get("warnings") or [])
        out = strict({k: v for k, v in self.values.items() if k != "warnings"}, "", notes)
        out["warnings"] = notes
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), default=plain, allow_nan=False)

    def __getattr__(self, name: str):
        return getattr(Record(self.to_dict()), name)

    def __dir__(self) -> list[str]:
        return ["command", "values", "assumptions", "to_dict", "to_json"] + dir(Record(self.to_dict()))

    def __repr__(self) -> str:
        return f"<{self.command}: {repr(Record(self.to_dict()))[len('Record('):-1]}>"


# the keys a command's plain output shows, in the answer's order (--json has every key): the wave it
# answers for, the tail and how far to trust it; a command not named here shows every key
HEADLINE = {
    "predict": ("speed_from", "speed", "amplitude_v", "signed_amplitude", "envelope", "wavenumber", "core",
                "truncation_error", "settled"),
    "nanopteron": ("speed_from", "chain", "speed", "eta", "amplitude_v", "raw_amplitude_v", "resolved", "floor",
                   "wavenumber", "profile", "settled"),
    "simulate": ("raw_amplitude_v", "amplitude_v", "resolved", "noise_floor", "error", "converged", "stopped",
                 "amplitude_v_sites", "measurements_agree", "speed", "eps_measured", "solver_raw_amplitude_v",
                 "solver_ratio", "settled_speed", "settled_raw_amplitude_v"),
    "antiresonance": ("speed_from", "method", "speed", "zeros", "condition", "simulation"),
}


def emit(answer: Answer, as_json: bool) -> None:
    """Print ``answer`` as one strict JSON object (:meth:`Answer.to_dict`), or its :data:`HEADLINE`
    keys a line each with its meaning (reports.keys; complex numbers as ``[re, im]``, :func:`_shown`)
    and how many more ``--json`` has; each of its warnings is also a line on stderr."""
    out = answer.to_dict()
    text = answer.to_json()  # checked strict before anything is printed
    for note in out["warnings"]:
        print(f"nanoptera: warning: {note}", file=sys.stderr)
    if as_json:
        print(text)
        return
    from .keys import answer_keys

    meaning = answer_keys()
    shown = HEADLINE.get(answer.command, tuple(out)) + ("warnings",)
    for key, val in out.items():
        if key not in shown:
            continue
        if isinstance(val, dict):  # a nested object: its meaning, then a line a key
            print(f"{key:>22}: {'':<14}  {meaning.get(key, '')}".rstrip())
            for inner, value in val.items():
                print(f"{inner:>36} = {_shown(value)}")
        else:
            print(f"{key:>22}: {_shown(val):<14}  {meaning.get(key, '')}".rstrip())
    hidden = sum(key not in shown for key in out)
    if hidden:
        print(f"{'':>22}  ({hidden} more with --json)")


def _shown(value) -> str:
    """A value as the plain output shows it: a number to six significant figures (``--json`` has
    every digit), a nested object or list as compact JSON of such numbers."""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (dict, list)):
        return json.dumps(_rounded(value), default=plain, separators=(", ", ": "))
    return str(value)


def _rounded(value):
    """``value`` with every float in it to six significant figures (a nested object's plain form)."""
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    return float(f"{value:.6g}") if isinstance(value, float) else value
