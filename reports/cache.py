"""On-disk cache of results that cost seconds to minutes, keyed by parameters and code version.

Entries are JSON files written atomically (temporary file, then ``os.replace``). The key includes a
hash of the source of ``derive`` and ``numerics``, so a code change makes old entries stale; an entry
that does not parse or whose stored key differs is recomputed, never used.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from functools import lru_cache
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parent.parent  # where derive/ and numerics/ are installed


def cache_dir() -> Path:
    return Path(os.environ.get("NANOPTERA_CACHE", ".nanoptera-cache"))  # relative to the working directory


@lru_cache(maxsize=1)
def code_version() -> str:
    """Hash of every source file of ``derive`` and ``numerics``."""
    h = hashlib.sha256()
    for pkg in ("derive", "numerics"):
        for path in sorted((ROOT / pkg).glob("*.py")):
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


def cached(kind: str, params: dict, compute: Callable[[], dict]) -> dict:
    """Return the cached result for ``(kind, params, code_version())`` or compute and store it."""
    key = {"kind": kind, "params": params, "code": code_version()}
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:24]
    path = cache_dir() / kind / f"{digest}.json"
    try:
        entry = json.loads(path.read_text())
        if entry.get("key") == key:
            return entry["result"] | {"cached": True}
    except (OSError, ValueError, KeyError, TypeError):
        pass
    result = compute()
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump({"key": key, "result": result}, fh)
    os.replace(tmp, path)
    return result | {"cached": False}
