"""On-disk cache of results that cost seconds to minutes, keyed by parameters and code version.

Entries are JSON files written atomically (serialised first, then a temporary file in the same
folder, then ``os.replace``), so an interrupted run leaves either the old entry or the new one and a
sweep resumes where it stopped. The key includes a hash of the sources that compute a result
(``derive``, ``numerics`` and the chains' adapters in ``reports``), so a code change makes old
entries stale; an entry that does not parse or whose stored key differs is recomputed, never used.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

ROOT = Path(__file__).resolve().parent.parent  # where derive/, numerics/ and reports/ are installed
SOURCES = ("derive/*.py", "numerics/*.py", "reports/adapter.py", "reports/woodpile.py",
           "reports/diatomic.py")  # the code a cached result depends on: derivations, simulator, adapters


def cache_dir() -> Path:
    return Path(os.environ.get("NANOPTERA_CACHE", ".nanoptera-cache"))  # relative to the working directory


@lru_cache(maxsize=1)
def code_version() -> str:
    """Hash of every source file that computes a cached result (``SOURCES``)."""
    h = hashlib.sha256()
    for pattern in SOURCES:
        for path in sorted(ROOT.glob(pattern)):
            h.update(path.relative_to(ROOT).as_posix().encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


def plain(obj):
    """JSON form of numpy scalars and complex numbers (complex as ``[re, im]``, as ``--json`` writes it)."""
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, complex):
        return [obj.real, obj.imag]
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def key_of(kind: str, params: dict) -> dict:
    return {"kind": kind, "params": params, "code": code_version()}


def path_of(kind: str, params: dict) -> Path:
    digest = hashlib.sha256(json.dumps(key_of(kind, params), sort_keys=True).encode()).hexdigest()[:24]
    return cache_dir() / kind / f"{digest}.json"


def lookup(kind: str, params: dict) -> dict | None:
    """The stored result, or ``None`` when the entry is missing, unreadable, corrupted or stale."""
    try:
        entry = json.loads(path_of(kind, params).read_text())
        if entry.get("key") == key_of(kind, params) and isinstance(entry.get("result"), dict):
            return entry["result"]
    except (OSError, ValueError, AttributeError):
        pass
    return None


def store(kind: str, params: dict, result: dict) -> dict:
    """Write ``result`` atomically and return it as it reads back (plain JSON types)."""
    text = json.dumps({"key": key_of(kind, params), "result": result}, default=plain)
    path = path_of(kind, params)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return json.loads(text)["result"]


def cached(kind: str, params: dict, compute: Callable[[], dict]) -> dict:
    """Return the cached result for ``(kind, params, code_version())`` or compute and store it."""
    hit = lookup(kind, params)
    if hit is not None:
        return hit | {"cached": True}
    return store(kind, params, compute()) | {"cached": False}
