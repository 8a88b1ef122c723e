"""What the command line and the bench print: strict JSON (RFC 8259), a number that is not finite
being null with its reason in the result's ``warnings``."""
from __future__ import annotations

import json
import math
import sys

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


def emit(result: dict, as_json: bool, warnings: list[str] = ()) -> None:
    """Print ``result`` as one strict JSON object (RFC 8259: no NaN or Infinity), or a line a key
    (complex numbers as ``[re, im]``), with a ``warnings`` list: ``warnings`` given, the result's own
    and one for each number that is not finite (printed as null). Each warning is also a line on stderr."""
    notes = list(warnings) + list(result.get("warnings") or [])
    out = strict({k: v for k, v in result.items() if k != "warnings"}, "", notes)
    out["warnings"] = notes
    text = json.dumps(out, default=plain, allow_nan=False)
    for note in notes:
        print(f"nanoptera: warning: {note}", file=sys.stderr)
    if as_json:
        print(text)
        return
    for key, val in out.items():
        print(f"{key:>22}: {val}")
