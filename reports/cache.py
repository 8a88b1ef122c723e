"""On-disk cache of results that cost seconds to minutes, keyed by parameters and code version.

Entries are JSON files written atomically (serialised first, then a temporary file in the same
folder, then ``os.replace``), so an interrupted run leaves either the old entry or the new one and a
sweep resumes where it stopped. The key includes a hash of the sources that compute a result of its
kind (:data:`SOURCES`, one declaration a kind: a simulation hashes the lattice kernels, schemes,
stepping, window, measurement and controller, the solver's tail its solver, the exact-core
predictions the asymptotics) and the generated functions' own key (``derive.cache.code_version``),
so a code change makes stale only the entries of the kinds it computes: an edit to the asymptotics
leaves every simulation valid. A simulation names the generated functions it reads by their digest
instead (:data:`BY_INPUTS`), so an edit of the derivation leaves it valid unless it changes them. An
entry that does not parse or whose stored key differs is recomputed, never used; so is one whose
result is not what every result of its kind is
(:data:`SCHEMAS`: each key's type and range, e.g. a measured run's ``resolved`` a bool, its
``config`` the configuration's fields), with one warning on stderr naming the entry.

The folder is the workbench's one cache root (:mod:`nanoptera.paths`), each kind a folder in it,
as the derived functions' ``derived``. Before anything is computed for an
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
from dataclasses import dataclass, fields
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

from nanoptera.derive import cache as derived
from nanoptera.errors import CacheError
from nanoptera.paths import CACHE_ENV, cache_root, cache_setting, probe_writable

__all__ = ["CacheError", "cache_dir", "cached", "check_writable", "code_version", "lookup", "store"]

ROOT = Path(__file__).resolve().parent.parent  # where derive/, numerics/ and reports/ are installed

# what a simulation runs: the lattice kernels, the schemes, the stepping and its compiled spans (double or
# double-double, with a
# generated law's program), the samples, the moving window, the measurements and the run controller,
# the Fourier and root-finding helpers they use, and the chains' adapters (the paper's two and the
# generated one), whose profiles (the initial condition), tail branch and force law it is handed
SIMULATION = ("numerics/chains.py", "numerics/integrators.py", "numerics/simulate.py", "numerics/sampling.py",
              "numerics/window.py", "numerics/compiled.py", "numerics/_kernels.py", "numerics/_double_double.py",
              "numerics/doubleword.py", "numerics/lawprogram.py",
              "numerics/measure.py", "numerics/control.py", "numerics/spectral.py", "numerics/brent.py",
              "reports/woodpile.py", "reports/diatomic.py", "reports/modelchain.py")
# the generated symbols bound, and the adapters' layers that compose and shape what they give
ADAPTERS = ("numerics/bind.py", "reports/model.py", "reports/adapter.py", "reports/parameters.py",
            "reports/exact_core.py", "reports/results.py", "reports/woodpile.py", "reports/diatomic.py")
SOLVER = ("numerics/nanopteron.py", "numerics/advance_delay.py", "numerics/collocation.py", "numerics/one_sided.py",
          "numerics/spectral.py", "numerics/brent.py", *ADAPTERS)  # the travelling wave solved directly
ASYMPTOTICS = (*SOLVER, "numerics/asymptotics/**/*.py")  # on the exact core
ROOTS = ("reports/zeros.py", "reports/roots.py")  # the zero searches of the anti-resonance scene
# the sources of each kind, by the words after its chain ("woodpile-simulation" -> "simulation"); the
# generated functions' key is in every kind's (:func:`code_version`)
SOURCES: dict[str, tuple[str, ...]] = {
    "simulation": SIMULATION,
    "timeseries": SIMULATION,
    "solver": SOLVER,
    "exact": ASYMPTOTICS,
    "structure": ASYMPTOTICS,
    "late-order": ASYMPTOTICS,
    "turning-points": (*ASYMPTOTICS, "numerics/turning_points.py"),
    "settled": (*SOLVER, "numerics/settled.py", "numerics/chains.py", "numerics/control.py", "reports/modelchain.py"),
    "solver-zero": (*SOLVER, *ROOTS),
    "exact-zero": (*ASYMPTOTICS, *ROOTS),
}
EVERYTHING = ("numerics/**/*.py", *ADAPTERS, *ROOTS)  # a kind not declared above: every source it could use
# the kinds whose parameters name the generated functions they read by their digest (Chain.run_key), so
# their key holds no hash of the derive sources: an edit of the derivation leaves them valid unless it
# changes those functions
BY_INPUTS = frozenset({"simulation", "timeseries"})


def cache_dir() -> Path:
    """The workbench's cache root (:func:`nanoptera.paths.cache_root`): every kind is a folder in it."""
    return cache_root()


def kind_word(kind: str) -> str:
    """What a kind is, without its chain or model: ``"diatomic-exact-zero"`` -> ``"exact-zero"``,
    ``"fput-diatomic-simulation"`` -> ``"simulation"`` (the longest declared kind it ends with; an
    undeclared one: what follows the first hyphen)."""
    declared = [word for word in SOURCES if kind.endswith("-" + word)]
    return max(declared, key=len) if declared else kind.partition("-")[2] or kind


def sources(kind: str) -> tuple[str, ...]:
    """The source globs (relative to :data:`ROOT`) that compute a result of ``kind``."""
    return SOURCES.get(kind_word(kind), EVERYTHING)


@lru_cache(maxsize=None)
def code_version(kind: str) -> str:
    """Hash of every source file that computes a result of ``kind`` (:func:`sources`, each file once,
    by its path and bytes) and, but for the kinds that name what they read in their parameters
    (:data:`BY_INPUTS`), of the generated functions' key (``derive.cache.code_version``: the
    ``derive/`` sources and the SymPy version), which sets every prediction's symbols."""
    h = hashlib.sha256(b"" if kind_word(kind) in BY_INPUTS else derived.code_version().encode())
    files = sorted({path for pattern in sources(kind) for path in ROOT.glob(pattern)})
    for path in files:
        h.update(b"\0" + path.relative_to(ROOT).as_posix().encode() + b"\0")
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


@dataclass(frozen=True)
class Type:
    """What one key of a result must hold: ``test`` says whether a value does, ``what`` names it in
    the warning for an entry that does not."""

    what: str
    test: Callable[[object], bool]


Schema = dict[str, Type]  # a result's keys and what each must hold


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def optional(t: Type) -> Type:
    """``t`` or None (JSON null)."""
    return Type(f"{t.what} or null", lambda v: v is None or t.test(v))


def list_of(t: Type) -> Type:
    return Type(f"a list of {t.what}", lambda v: isinstance(v, list) and all(t.test(x) for x in v))


def record(fields_: Schema) -> Type:
    """A JSON object holding every key of ``fields_``, each of its type."""
    what = "an object of " + ", ".join(fields_)
    return Type(what, lambda v: isinstance(v, dict) and fields_.keys() <= v.keys()
                and all(t.test(v[key]) for key, t in fields_.items()))


ANY = Type("anything", lambda v: True)
NUMBER = Type("a number", _number)
# a size, an amplitude, an error: not below 0 (NaN, a measurement that gave none, is not below 0)
NONNEGATIVE = Type("a number >= 0", lambda v: _number(v) and not v < 0)
COUNT = Type("a whole number >= 0", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 0)
FLAG = Type("true or false", lambda v: isinstance(v, bool))
TEXT = Type("text", lambda v: isinstance(v, str))
RECORD = Type("a JSON object", lambda v: isinstance(v, dict))
COMPLEX = Type("a complex number [re, im]", lambda v: isinstance(v, list) and len(v) == 2 and all(map(_number, v)))
TEXTS = Type("an object of texts", lambda v: isinstance(v, dict) and all(isinstance(x, str) for x in v.values()))


@lru_cache(maxsize=1)
def config_keys() -> frozenset[str]:
    """The fields of a run's configuration as a cached result holds it (``SimulationConfig.key``: a
    generated law's ``params`` only where there are any)."""
    from nanoptera.numerics.simulate import SimulationConfig
    return frozenset(f.name for f in fields(SimulationConfig)) - {"kernel", "law", "params"}


CONFIG = Type("a run's configuration (every field of SimulationConfig.key)",
              lambda v: isinstance(v, dict) and v.keys() - {"params"} == config_keys())

# the type of each key of Measured.summary(); a key written there and not typed here is only required
# (tests/test_cache_split.py holds the two together)
MEASURED: dict[str, Type] = {
    "raw_amplitude_v": NONNEGATIVE, "resolved": FLAG, "noise_floor": NONNEGATIVE, "drift": optional(NUMBER),
    "steady": FLAG, "change": optional(NONNEGATIVE), "dt_error": optional(NONNEGATIVE), "follows_speed": FLAG,
    "follow_error": optional(NONNEGATIVE), "cuts": list_of(RECORD), "floor_error": optional(NONNEGATIVE),
    "error": optional(NONNEGATIVE), "converged": FLAG, "sites": COUNT, "dt_per_period": optional(NONNEGATIVE),
    "plan": list_of(RECORD), "t_run": NONNEGATIVE, "stopped": TEXT, "phase": optional(NUMBER),
    "wavenumber": optional(NUMBER), "amplitude_v_sites": optional(NONNEGATIVE),
    "sites_noise_floor": optional(NONNEGATIVE), "sites_stderr": optional(NONNEGATIVE), "sites_resolved": FLAG,
    "measurements_difference": optional(NONNEGATIVE), "measurements_agree": FLAG, "frequency": optional(NUMBER),
    "speed": NUMBER, "speed_stderr": optional(NONNEGATIVE), "eps_measured": optional(NUMBER),
    "dt": optional(NONNEGATIVE), "steps": COUNT, "force_evals": COUNT, "wall_s": NONNEGATIVE}
# what the adapter adds to the summary in a simulation's result (reports.adapter.Chain.simulation)
SIMULATION_EXTRA: dict[str, Type] = {"config": CONFIG, "c_eps": NUMBER, "amplitude_v": optional(NONNEGATIVE),
                                     "warnings": list_of(TEXT)}

def measured_schema() -> Schema:
    """A measured run: every key of ``Measured.summary()`` (:func:`measured_keys`), typed by
    ``MEASURED``, and what the adapter adds (``SIMULATION_EXTRA``)."""
    return {key: MEASURED.get(key, ANY) for key in measured_keys()} | SIMULATION_EXTRA


# what every result of a kind holds, by the words after its chain (as SOURCES): the simulation's
# here; the modules that compute the others add theirs (reports.sweep, reports.adapter)
SCHEMAS: dict[str, Callable[[], Schema]] = {"simulation": measured_schema}


def schema(kind: str) -> Schema:
    """What every result of ``kind`` holds, key by key (nothing for a kind without a schema)."""
    declared = SCHEMAS.get(kind_word(kind))
    return declared() if declared is not None else {}


def required_keys(kind: str) -> frozenset[str]:
    """The keys every result of ``kind`` holds."""
    return frozenset(schema(kind))


def invalid(kind: str, result, needs=()) -> str | None:
    """Why ``result`` is not a result of ``kind`` (a key of its kind or of ``needs`` missing, a value
    not of its key's type: :func:`schema`), or None where it is one."""
    if not isinstance(result, dict):
        return f"a {type(result).__name__}, not a JSON object"
    missing = sorted((required_keys(kind) | set(needs)) - result.keys())
    if missing:
        return f"no {', '.join(missing)}"
    wrong = [f"{key} is {result[key]!r:.40}, not {t.what}"
             for key, t in schema(kind).items() if not t.test(result[key])]
    return "; ".join(wrong) or None


def valid(kind: str, result, needs=()) -> bool:
    """``result`` is a result of ``kind`` holding ``needs`` (:func:`invalid`)."""
    return invalid(kind, result, needs) is None


# ---------------------------------------------------------------- entries


def key_of(kind: str, params: dict) -> dict:
    return {"kind": kind, "params": params, "code": code_version(kind)}


def path_of(kind: str, params: dict) -> Path:
    digest = hashlib.sha256(json.dumps(key_of(kind, params), sort_keys=True).encode()).hexdigest()[:24]
    return cache_dir() / kind / f"{digest}.json"


_bad: set[Path] = set()  # entries already reported as holding a bad result by this process


def _bad_entry(path: Path, why: str) -> None:
    """One line on stderr, once an entry, for a current entry whose result is not of its kind."""
    if path in _bad:
        return
    _bad.add(path)
    print(f"nanoptera: warning: cache entry {path} is not a valid result ({why}); it is recomputed",
          file=sys.stderr)


def lookup(kind: str, params: dict, needs=()) -> dict | None:
    """The stored result, or ``None`` when the entry is missing, unreadable, corrupted, stale, or
    not a result of its kind holding ``needs`` (:func:`invalid`; an entry of the current key that
    is not says so on stderr, once)."""
    path = path_of(kind, params)
    try:
        if not path.is_file():  # missing, or a folder, a pipe or a device in an entry's place
            return None
        entry = json.loads(path.read_text())
    except (OSError, ValueError, RecursionError):  # ValueError: bad JSON or bytes
        return None
    if not (isinstance(entry, dict) and entry.get("key") == key_of(kind, params)):
        return None
    why = invalid(kind, entry.get("result"), needs)
    if why is None:
        return entry["result"]
    if invalid(kind, entry.get("result")) is not None:  # bad, not merely without what this caller reads
        _bad_entry(path, why)
    return None


def check_writable(kind: str) -> None:
    """Raise :class:`CacheError` unless an entry of ``kind`` can be written (:func:`nanoptera.paths.probe_writable`)."""
    folder = cache_dir() / kind
    try:
        probe_writable(folder)
    except OSError as exc:
        raise CacheError(f"cache folder {folder} cannot be written ({exc.strerror or exc}): set {CACHE_ENV} to a "
                         f"writable folder ({cache_setting()})") from None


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
    fails returns it all the same, with one warning on stderr (:func:`_not_cached`). A result that
    is not one of its kind (:func:`invalid`), which every later read would refuse, is a bug of the
    code that computed it: TypeError, and nothing is written."""
    text = json.dumps({"key": key_of(kind, params), "result": result}, default=plain)
    readback = json.loads(text)["result"]
    why = invalid(kind, readback)
    if why is not None:
        raise TypeError(f"a computed {kind} result is not one of its kind ({why}): a bug, not stored")
    path = path_of(kind, params)
    try:
        _write(path, text)
    except OSError as exc:
        _not_cached(path, exc)
    return readback


def cached(kind: str, params: dict, compute: Callable[[], dict]) -> dict:
    """Return the cached result for ``(kind, params, code_version(kind))`` or compute and store it; a
    folder that cannot be written raises :class:`CacheError` before computing."""
    hit = lookup(kind, params)
    if hit is not None:
        return hit | {"cached": True}
    check_writable(kind)
    return store(kind, params, compute()) | {"cached": False}
