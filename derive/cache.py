"""Disk cache of what the derivations hand to numerics: generated functions and numeric constants.

An entry is one JSON file, ``cache_dir() / code_version() / (name + ".json")``:
``{"key": {"name", "version"}, "digest": ..., "value": ...}``. :func:`code_version` hashes the bytes of
every ``derive/**/*.py`` source and the SymPy version, so a change to either leaves every old entry unused.
A generated function is stored as data, the tree of :mod:`.exprdata` (the expression lambdify printed,
as nodes of a fixed set of operations), and rebuilt by that module's interpreter: no stored text is
ever executed, and no SymPy is imported, yet the rebuilt function computes what the lambdified one does,
bit for bit. mpmath numbers are stored exactly (their ``_mpf_`` tuples) and keep their precision.

Reading an entry is typed: the value must be exactly what the caller's ``build`` declares it returns
(its return annotation: a dataclass of :mod:`.generate` with fields of the types annotated there, a
tuple of functions, ...), and ``digest``, the SHA-256 of the value's canonical JSON, must match. An entry
that cannot be read, parsed, checked or rebuilt is recomputed and rewritten, with one warning naming
its file; it is never served. The key and the digest guard against damage (a truncated write, an edited
or misplaced file), not against a writer of the folder, who can store a well-formed entry of another
function with its own digest; no entry, however written, runs code.

Entries are written to a temporary file in their own folder and moved into place with
``os.replace``: concurrent processes see the old entry or a whole new one, never half of one; a
miss is built under the entry's lock file, so that processes missing it at once build it once. The
folder is ``derived`` under the workbench's one cache root (:mod:`nanoptera.paths`).
"""
from __future__ import annotations

import collections.abc
import contextlib
import dataclasses
import hashlib
import importlib.metadata
import json
import os
import tempfile
import types
import typing
import warnings
from functools import lru_cache, partial
from pathlib import Path
from typing import Any, Callable, TypeVar

import mpmath

from nanoptera.paths import cache_root, exclusive

from . import exprdata

SOURCE_DIR = Path(__file__).resolve().parent  # derive/: every *.py here is hashed into the key

T = TypeVar("T")


def cache_dir() -> Path:
    """``derived`` under the workbench's cache root (:func:`nanoptera.paths.cache_root`)."""
    return cache_root() / "derived"


@lru_cache(maxsize=1)
def sympy_version() -> str:
    """The installed SymPy's version, read from its metadata (SymPy itself is not imported)."""
    return importlib.metadata.version("sympy")


def code_version() -> str:
    """Hash of the name and bytes of every ``derive/**/*.py`` and of the SymPy version."""
    h = hashlib.sha256(sympy_version().encode())
    for path in sorted(SOURCE_DIR.glob("**/*.py")):
        h.update(b"\0" + path.name.encode() + b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def entry_path(name: str, version: str | None = None) -> Path:
    """Where the entry ``name`` of ``version`` (default: the current :func:`code_version`) is stored."""
    return cache_dir() / (version or code_version()) / f"{name}.json"


def declared_type(build: Callable) -> Any:
    """The return annotation of ``build``, resolved: the type :func:`cached` holds an entry to."""
    hints = typing.get_type_hints(build)
    if "return" not in hints:
        raise TypeError(f"{build.__qualname__} does not declare the type it returns")
    return hints["return"]


def digest(value: Any) -> str:
    """SHA-256 of the canonical JSON (sorted keys, no spaces) of an encoded value."""
    return hashlib.sha256(json.dumps(value, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def value_digest(value: Any) -> str:
    """The digest a value is stored under (:func:`digest` of :func:`encode`): the same for the same
    generated functions and numbers, whatever the sources that derived them, so a result computed
    from them can be keyed on them (``reports.cache``: a simulation's) instead of on those sources."""
    return digest(encode(value))


def cached(name: str, build: Callable[[], T], expected: Any = None) -> T:
    """The stored value of the entry ``name``, else ``build()``, stored and returned.

    Parameters
    ----------
    name
        The entry's file name (without ``.json``); it must say everything the value depends on
        besides the ``derive`` sources and the SymPy version.
    build
        Computes the value on a miss; it must return what :func:`encode` accepts.
    expected
        The type the value has (see :func:`decode`); default :func:`declared_type` of ``build``.

    Returns
    -------
    object
        The value decoded from the entry: on a miss from the one just written, so that a cold and a
        warm process evaluate the same rebuilt functions. A folder that cannot be written costs a
        warning, not the value.

    Raises
    ------
    TypeError
        If what ``build`` returned is not of the type ``expected``.
    """
    expected = declared_type(build) if expected is None else expected
    version = code_version()
    path, key = entry_path(name, version), {"name": name, "version": version}
    try:
        return _load(path, key, expected)
    except (FileNotFoundError, NotADirectoryError):  # no entry yet
        pass
    except Exception as exc:  # truncated, corrupted, misplaced or not of its type: recomputed, never served
        warnings.warn(f"derived cache entry {path} is damaged and is recomputed: {_line(exc)}", RuntimeWarning,
                      stacklevel=2)
    with _building(path):
        try:  # another process may have written it while this one waited for the lock
            return _load(path, key, expected)
        except Exception:
            pass
        return _store(name, build, expected, path, key)


def _store(name: str, build: Callable[[], T], expected: Any, path: Path, key: dict) -> T:
    """``build()``, encoded, checked against ``expected``, written to ``path`` and decoded (see
    :func:`cached`)."""
    data = encode(build())
    try:
        value = decode(data, expected)
    except ValueError as exc:
        raise TypeError(f"{name}: what {build.__qualname__} returned is not a {expected}: {exc}") from exc
    try:
        _write(path, json.dumps({"key": key, "digest": digest(data), "value": data}))
    except OSError as exc:
        if path.parent not in _UNWRITABLE:  # once a folder: the next entries would say the same
            _UNWRITABLE.add(path.parent)
            warnings.warn(f"derived results not cached in {path.parent}: {exc.strerror or exc}", RuntimeWarning,
                          stacklevel=2)
    return value


_UNWRITABLE: set[Path] = set()  # folders a write has failed in, this process


def _building(path: Path) -> contextlib.AbstractContextManager[None]:
    """The lock held on ``path``'s ``.lock`` file while its value is built (:func:`nanoptera.paths.exclusive`):
    processes missing the same entry at once build it once. Locks nest along the build's calls,
    whose order is fixed by the code (an entry's build asks only for entries it depends on), so two
    processes never wait on each other."""
    return exclusive(path.with_suffix(".lock"))


def _load(path: Path, key: dict, expected: Any) -> Any:
    """The value of the entry at ``path``; ``FileNotFoundError`` if there is none, ``ValueError`` (or
    any error of reading and parsing) if it is not a whole entry of ``key`` holding an ``expected``."""
    entry = json.loads(path.read_text())
    if not (isinstance(entry, dict) and set(entry) == {"key", "digest", "value"}):
        raise ValueError("not an entry {key, digest, value}")
    if entry["key"] != key:
        raise ValueError(f"it holds the entry {_short(entry['key'])}")
    if entry["digest"] != digest(entry["value"]):
        raise ValueError("its value does not match its digest")
    return decode(entry["value"], expected)


def _line(exc: Exception) -> str:
    """An error as one short line."""
    return " ".join(f"{type(exc).__name__}: {exc}".split())[:200]


def _short(data: Any) -> str:
    text = json.dumps(data)
    return text if len(text) <= 80 else text[:77] + "..."


def _write(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file next to ``path``, then move it onto ``path`` atomically."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


# ---------------------------------------------------------------- values as JSON


def encode(value: Any) -> Any:
    """JSON form of a value made of generated functions and numbers.

    Parameters
    ----------
    value
        A generated function, an mpmath or Python number, a string, ``None``, or a list, tuple,
        str-keyed dict or dataclass instance of those.

    Returns
    -------
    object
        Plain JSON data; :func:`decode` turns it back into ``value``.

    Raises
    ------
    TypeError
        For anything else, e.g. a function that is not one expression of :mod:`.exprdata`'s nodes.
    """
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, complex):
        return {"complex": [value.real, value.imag]}
    if isinstance(value, mpmath.mpf):
        return {"mpf": _mpf_json(value._mpf_)}
    if isinstance(value, mpmath.mpc):
        return {"mpc": [_mpf_json(part) for part in value._mpc_]}
    if isinstance(value, list):
        return [encode(v) for v in value]
    if isinstance(value, tuple):
        return {"tuple": [encode(v) for v in value]}
    if isinstance(value, dict) and all(isinstance(k, str) for k in value):
        return {"dict": {k: encode(v) for k, v in value.items()}}
    if callable(value) and not isinstance(value, type):
        return {"function": exprdata.tree(value)}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"dataclass": {"type": _type_name(type(value)),
                              "fields": {f.name: encode(getattr(value, f.name)) for f in dataclasses.fields(value)}}}
    raise TypeError(f"cannot store a {type(value).__name__} in the derived cache")


def decode(data: Any, expected: Any) -> Any:
    """Inverse of :func:`encode`, for a value of the type ``expected``; generated functions are rebuilt
    by :func:`.exprdata.rebuild`.

    Parameters
    ----------
    data
        JSON data as :func:`encode` writes it.
    expected
        A type hint made of ``None``, ``bool``, ``int``, ``float``, ``complex``, ``str``,
        ``mpmath.mpf``, ``mpmath.mpc``, ``Callable`` (a generated function), ``list[T]``,
        ``tuple[T, ...]``, ``tuple[T1, T2]``, ``dict[str, T]``, a union of those, and dataclasses whose
        fields are annotated with those.

    Raises
    ------
    ValueError
        If ``data`` is not the JSON form of an ``expected``: another dataclass, a missing or extra
        field, a field of another type, a list where a tuple is due, a malformed tree, ...
    """
    origin, args = typing.get_origin(expected), typing.get_args(expected)
    if origin in (typing.Union, types.UnionType):
        return _decode_union(data, args)
    if origin is collections.abc.Callable:
        return exprdata.rebuild(_tagged(data, "function"))
    if origin is list and len(args) == 1:
        return [decode(v, args[0]) for v in _of_type(data, list)]
    if origin is tuple:
        items = _of_type(_tagged(data, "tuple"), list)
        kinds = args[:1] * len(items) if args[1:] == (...,) else args
        if len(kinds) != len(items):
            raise ValueError(f"{len(items)} items where {expected} has {len(kinds)}")
        return tuple(decode(v, t) for v, t in zip(items, kinds))
    if origin is dict and args[:1] == (str,):
        return {k: decode(v, args[1]) for k, v in _of_type(_tagged(data, "dict"), dict).items()}
    if expected in _SCALARS:
        return _SCALARS[expected](data)
    if dataclasses.is_dataclass(expected) and isinstance(expected, type):
        return _decode_dataclass(data, expected)
    raise TypeError(f"the derived cache has no rule for a {expected}")


def _decode_union(data: Any, members: tuple) -> Any:
    errors = []
    for member in members:
        try:
            return decode(data, member)
        except ValueError as exc:
            errors.append(str(exc))
    raise ValueError(" / ".join(errors))


def _decode_dataclass(data: Any, cls: type) -> Any:
    body = _of_type(_tagged(data, "dataclass"), dict)
    if set(body) != {"type", "fields"} or body["type"] != _type_name(cls):
        raise ValueError(f"{_short(body.get('type'))} where a {_type_name(cls)} is due")
    fields, types_ = _of_type(body["fields"], dict), _field_types(cls)
    if set(fields) != set(types_):
        raise ValueError(f"{_type_name(cls)} with fields {sorted(fields)}, not {sorted(types_)}")
    return cls(**{k: decode(v, types_[k]) for k, v in fields.items()})


@lru_cache(maxsize=None)
def _field_types(cls: type) -> dict[str, Any]:
    """A dataclass's field annotations, resolved (``mpmath`` named as it is in :mod:`.generate`)."""
    hints = typing.get_type_hints(cls, localns={"mpmath": mpmath})
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)}


def _type_name(cls: type) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


def _tagged(data: Any, tag: str) -> Any:
    """The body of ``{tag: body}``."""
    if not (isinstance(data, dict) and list(data) == [tag]):
        raise ValueError(f"{_short(data)} is not a {tag}")
    return data[tag]


def _of_type(data: Any, kind: type) -> Any:
    if type(data) is not kind:
        raise ValueError(f"{_short(data)} is not a {kind.__name__}")
    return data


def _mpf_json(mpf: tuple) -> list:
    sign, man, exp, bc = mpf
    return [sign, int(man), exp, bc]


def _mpf_tuple(body: Any) -> tuple:
    """An ``_mpf_`` tuple from its JSON ``[sign, man, exp, bc]``."""
    if not (type(body) is list and len(body) == 4 and all(type(v) is int for v in body) and body[0] in (0, 1)
            and body[1] >= 0 and body[1].bit_length() <= exprdata.INT_BITS):
        raise ValueError(f"{_short(body)} is not an mpmath number")
    sign, man, exp, bc = body
    return sign, mpmath.libmp.MPZ(man), exp, bc


def _mpc(data: Any) -> mpmath.mpc:
    parts = _of_type(_tagged(data, "mpc"), list)
    if len(parts) != 2:
        raise ValueError(f"{_short(parts)} is not an mpmath complex number")
    return mpmath.mp.make_mpc(tuple(map(_mpf_tuple, parts)))


def _complex(data: Any) -> complex:
    parts = _of_type(_tagged(data, "complex"), list)
    if not (len(parts) == 2 and all(type(p) is float for p in parts)):
        raise ValueError(f"{_short(parts)} is not a complex number")
    return complex(*parts)


_SCALARS: dict[Any, Callable[[Any], Any]] = {
    **{t: partial(_of_type, kind=type(None)) for t in (None, type(None))},  # ``None`` as a hint means its type
    **{t: partial(_of_type, kind=t) for t in (bool, int, float, str)},
    complex: _complex,
    mpmath.mpf: lambda d: mpmath.mp.make_mpf(_mpf_tuple(_tagged(d, "mpf"))),
    mpmath.mpc: _mpc,
}
