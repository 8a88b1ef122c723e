"""On-disk cache of results that cost seconds to minutes, keyed by parameters and code version.

Entries are JSON files written atomically (serialised first, then a temporary file in the same
folder, then ``os.replace``), so an interrupted run leaves either the old entry or the new one and a
sweep resumes where it stopped. The key includes a hash of the sources that compute a result
(``derive``, ``numerics`` and the chains' adapters in ``reports``), so a code change makes old
entries stale; an entry that does not parse, whose stored key differs, or whose result lacks what
every result of its kind has (:func:`required_keys`: a measured run has the keys of
``Measured.summary()`` and its ``config``) is recomputed, never used.

The folder is ``$NANOPTERA_CACHE``, or ``.nanoptera-cache`` in the working directory when the
variable is unset or empty (as ``derive/cache.py`` reads it). Before anything is computed for an
entry that is missing, the folder is checked by writing to it (:func:`check_writable`): one that
cannot be written (a file, ``/dev/null``, read-only, under a file) raises :class:`CacheError`, one
line, before the work. A write that fails after the work (the disk full, a folder in an entry's
place) never loses the result: it is returned, and one line on stderr says it was not cached.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

ROOT = Path(__file__).resolve().parent.parent  # where derive/, numerics/ and reports/ are installed
SOURCES = ("derive/*.py", "numerics/*.py", "reports/adapter.py", "reports/woodpile.py",
           "reports/diatomic.py")  # the code a cached result depends on: derivations, simulator, adapters
DEFAULT = ".nanoptera-cache"  # relative to the working directory


class CacheError(ValueError):
    """The cache folder cannot be used (``NANOPTERA_CACHE`` names a file, a read-only folder...): one
    line, raised before anything is computed. A ``ValueError``: a bad setting, which the command
    line prints as one line."""


def cache_dir() -> Path:
    """``$NANOPTERA_CACHE``; unset or empty: ``.nanoptera-cache`` in the working directory."""
    return Path(os.environ.get("NANOPTERA_CACHE") or DEFAULT)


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


# ---------------------------------------------------------------- what an entry must hold


class _Anything:
    """Stands in for every attribute of a finished run, so that ``Measured.summary`` can be called
    without one to list the keys it writes (:func:`measured_keys`)."""

    def __getattr__(self, name: str) -> "_Anything":
        if name.startswith("__"):
            raise AttributeError(name)
        return self

    def __call__(self, *args, **kwargs) -> "_Anything":
        return self

    def __iter__(self):
        return iter(())

    def __bool__(self) -> bool:
        return False

    def __float__(self) -> float:
        return 0.0

    def __int__(self) -> int:
        return 0

    def _same(self, *other) -> "_Anything":
        return self

    __add__ = __radd__ = __sub__ = __rsub__ = __mul__ = __rmul__ = __truediv__ = __rtruediv__ = _same
    __pow__ = __rpow__ = __neg__ = __abs__ = __round__ = __getitem__ = _same
    __lt__ = __le__ = __gt__ = __ge__ = _same


@lru_cache(maxsize=1)
def measured_keys() -> frozenset[str]:
    """The keys of every measured run (a ``*-simulation`` entry): what ``Measured.summary()``
    writes, read from that method itself, and the run's ``config`` (the adapter adds it)."""
    from nanoptera.numerics.control import Measured
    return frozenset(Measured.summary(_Anything())) | {"config"}


# the keys every result of a kind has, by the kind's last word ("woodpile-simulation" -> "simulation");
# reports.sweep adds its time series
SCHEMAS: dict[str, Callable[[], frozenset[str]]] = {"simulation": measured_keys}


def required_keys(kind: str) -> frozenset[str]:
    """What every result of ``kind`` holds (none for a kind without a schema)."""
    schema = SCHEMAS.get(kind.rpartition("-")[2])
    return schema() if schema is not None else frozenset()


def valid(kind: str, result, needs=()) -> bool:
    """``result`` is a dict with every key of its kind (:func:`required_keys`) and of ``needs``, its
    ``config``, where it has one, a dict."""
    return (isinstance(result, dict) and (required_keys(kind) | set(needs)) <= result.keys()
            and isinstance(result.get("config", {}), dict))


# ---------------------------------------------------------------- entries


def key_of(kind: str, params: dict) -> dict:
    return {"kind": kind, "params": params, "code": code_version()}


def path_of(kind: str, params: dict) -> Path:
    digest = hashlib.sha256(json.dumps(key_of(kind, params), sort_keys=True).encode()).hexdigest()[:24]
    return cache_dir() / kind / f"{digest}.json"


def lookup(kind: str, params: dict, needs=()) -> dict | None:
    """The stored result, or ``None`` when the entry is missing, unreadable, corrupted, stale, or
    lacks a key of its kind or of ``needs`` (:func:`valid`)."""
    path = path_of(kind, params)
    try:
        if not path.is_file():  # missing, or a folder, a pipe or a device in an entry's place
            return None
        entry = json.loads(path.read_text())
        if (isinstance(entry, dict) and entry.get("key") == key_of(kind, params)
                and valid(kind, entry.get("result"), needs)):
            return entry["result"]
    except (OSError, ValueError, RecursionError):  # ValueError: bad JSON or bytes
        pass
    return None


def check_writable(kind: str) -> None:
    """Raise :class:`CacheError` unless an entry of ``kind`` can be written: the folder is made and
    a file created in it and removed (the one test that is right for every cause, root included)."""
    folder = cache_dir() / kind
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        setting = os.environ.get("NANOPTERA_CACHE")
        now = f"it is {setting!r}" if setting else f"unset, it is {DEFAULT}"
        raise CacheError(f"cache folder {folder} cannot be written ({exc.strerror or exc}): set NANOPTERA_CACHE "
                         f"to a writable folder ({now})") from None


_warned: set[str] = set()  # cache folders already reported as unwritable by this process


def _not_cached(path: Path, exc: OSError) -> None:
    """One line on stderr, once a cache folder, for a result computed but not written."""
    root = str(cache_dir())
    if root in _warned:
        return
    _warned.add(root)
    print(f"nanoptera: warning: result not cached, {path} cannot be written ({exc.strerror or exc}); "
          f"it is returned as computed (further failures to write under {root} are not reported)", file=sys.stderr)


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.is_dir() and not path.is_symlink():
        path.rmdir()  # an empty folder in an entry's place is damage; a full one is not removed (OSError)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def store(kind: str, params: dict, result: dict) -> dict:
    """Write ``result`` atomically and return it as it reads back (plain JSON types). A write that
    fails returns it all the same, with one warning on stderr (:func:`_not_cached`)."""
    text = json.dumps({"key": key_of(kind, params), "result": result}, default=plain)
    path = path_of(kind, params)
    try:
        _write(path, text)
    except OSError as exc:
        _not_cached(path, exc)
    return json.loads(text)["result"]


def cached(kind: str, params: dict, compute: Callable[[], dict]) -> dict:
    """Return the cached result for ``(kind, params, code_version())`` or compute and store it; a
    folder that cannot be written raises :class:`CacheError` before computing."""
    hit = lookup(kind, params)
    if hit is not None:
        return hit | {"cached": True}
    check_writable(kind)
    return store(kind, params, compute()) | {"cached": False}
