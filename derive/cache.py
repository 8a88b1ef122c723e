"""Disk cache of what the derivations hand to numerics: generated functions and numeric constants.

An entry is one JSON file, ``cache_dir() / code_version() / (name + ".json")``. :func:`code_version`
hashes the bytes of every ``derive/*.py`` source and the SymPy version, so a change to either leaves
every old entry unused. A generated function is stored as the Python source lambdify printed for it
plus, for each global name that source uses, the module attribute it is bound to (``numpy.tanh``,
``mpmath.mpf``, ...); it is rebuilt by executing that source in a namespace of exactly those objects:
the same code on the same objects, so the same numbers bit for bit, without importing SymPy. mpmath
numbers are stored exactly (their ``_mpf_`` tuples) and keep their precision.

Entries are written to a temporary file in their own folder and moved into place with
``os.replace``: concurrent processes see the old entry or a whole new one, never half of one. An
entry that cannot be read, parsed or rebuilt is recomputed and rewritten. The folder is
``$NANOPTERA_CACHE/derived`` when that variable is set, else ``~/.cache/nanoptera/derived``.
"""
from __future__ import annotations

import builtins
import dataclasses
import hashlib
import importlib
import importlib.metadata
import inspect
import json
import linecache
import os
import tempfile
import types
import warnings
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, TypeVar

import mpmath

SOURCE_DIR = Path(__file__).resolve().parent  # derive/: every *.py here is hashed into the key
MODULES = ("numpy", "mpmath", "math", "cmath", "builtins", "functools")  # where generated code's names live

T = TypeVar("T")


def cache_dir() -> Path:
    """``$NANOPTERA_CACHE/derived``, or ``~/.cache/nanoptera/derived`` when the variable is unset."""
    root = os.environ.get("NANOPTERA_CACHE")
    return Path(root) / "derived" if root else Path.home() / ".cache" / "nanoptera" / "derived"


@lru_cache(maxsize=1)
def sympy_version() -> str:
    """The installed SymPy's version, read from its metadata (SymPy itself is not imported)."""
    return importlib.metadata.version("sympy")


def code_version() -> str:
    """Hash of the name and bytes of every ``derive/*.py`` and of the SymPy version."""
    h = hashlib.sha256(sympy_version().encode())
    for path in sorted(SOURCE_DIR.glob("*.py")):
        h.update(b"\0" + path.name.encode() + b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def entry_path(name: str, version: str | None = None) -> Path:
    """Where the entry ``name`` of ``version`` (default: the current :func:`code_version`) is stored."""
    return cache_dir() / (version or code_version()) / f"{name}.json"


def cached(name: str, build: Callable[[], T]) -> T:
    """The stored value of the entry ``name``, else ``build()``, stored and returned.

    Parameters
    ----------
    name
        The entry's file name (without ``.json``); it must say everything the value depends on
        besides the ``derive`` sources and the SymPy version.
    build
        Computes the value on a miss; it must return what :func:`encode` accepts.

    Returns
    -------
    object
        On a hit the value rebuilt from the entry, on a miss the value as ``build`` returned it
        (the two are equal bit for bit). A folder that cannot be written costs a warning, not the value.
    """
    version = code_version()
    path, key = entry_path(name, version), {"name": name, "version": version}
    try:
        entry = json.loads(path.read_text())
        if entry["key"] == key:
            return decode(entry["value"])
    except Exception:  # missing, truncated, corrupted or not rebuildable: all mean recompute
        pass
    value = build()
    text = json.dumps({"key": key, "value": encode(value)})
    try:
        _write(path, text)
    except OSError as exc:
        if path.parent not in _UNWRITABLE:  # once a folder: the next entries would say the same
            _UNWRITABLE.add(path.parent)
            warnings.warn(f"derived results not cached in {path.parent}: {exc.strerror or exc}", RuntimeWarning,
                          stacklevel=2)
    return value


_UNWRITABLE: set[Path] = set()  # folders a write has failed in, this process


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
        For anything else, e.g. a function that carries state besides its source.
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
    if isinstance(value, types.FunctionType):
        return {"function": _function_record(value)}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        cls = type(value)
        return {"dataclass": {"type": f"{cls.__module__}:{cls.__qualname__}",
                              "fields": {f.name: encode(getattr(value, f.name)) for f in dataclasses.fields(value)}}}
    raise TypeError(f"cannot store a {type(value).__name__} in the derived cache")


def decode(data: Any) -> Any:
    """Inverse of :func:`encode`; generated functions are rebuilt from their source."""
    if isinstance(data, list):
        return [decode(v) for v in data]
    if not isinstance(data, dict):
        return data
    ((tag, body),) = data.items()
    if tag == "complex":
        return complex(*body)
    if tag == "mpf":
        return mpmath.mp.make_mpf(_mpf_tuple(body))
    if tag == "mpc":
        return mpmath.mp.make_mpc(tuple(_mpf_tuple(part) for part in body))
    if tag == "tuple":
        return tuple(decode(v) for v in body)
    if tag == "dict":
        return {k: decode(v) for k, v in body.items()}
    if tag == "function":
        return _rebuild(body)
    if tag == "dataclass":
        module, qualname = body["type"].split(":")
        cls = getattr(importlib.import_module(module), qualname)
        if not dataclasses.is_dataclass(cls):
            raise TypeError(f"{body['type']} is not a dataclass")
        return cls(**{k: decode(v) for k, v in body["fields"].items()})
    raise ValueError(f"unknown tag {tag!r} in a derived cache entry")


def _mpf_json(mpf: tuple) -> list:
    sign, man, exp, bc = mpf
    return [sign, int(man), exp, bc]


def _mpf_tuple(body: list) -> tuple:
    sign, man, exp, bc = body
    return sign, mpmath.libmp.MPZ(man), exp, bc


def _names(code: types.CodeType) -> set[str]:
    """Global names a code object and the code objects nested in it refer to."""
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _names(const)
    return names


def _binding(name: str, obj: object) -> list:
    """``[module, attribute]`` (``attribute`` null for a module) of the object ``name`` is bound to."""
    if inspect.ismodule(obj):
        return [obj.__name__, None]
    for mod in map(importlib.import_module, MODULES):
        if getattr(mod, name, None) is obj:
            return [mod.__name__, name]
        attr = next((a for a, v in vars(mod).items() if v is obj), None)
        if attr is not None:
            return [mod.__name__, attr]
    raise TypeError(f"generated code uses {name} = {obj!r}, which is no attribute of {', '.join(MODULES)}")


def _function_record(fn: types.FunctionType) -> dict:
    """Source, name and global bindings of a generated function."""
    if fn.__closure__ or fn.__defaults__ or fn.__kwdefaults__:
        raise TypeError(f"{fn.__qualname__} is not a generated function: it carries state besides its source")
    bindings = {n: _binding(n, fn.__globals__[n]) for n in sorted(_names(fn.__code__)) if n in fn.__globals__}
    missing = {n for n in _names(fn.__code__) if n not in fn.__globals__ and not hasattr(builtins, n)}
    if missing:
        raise TypeError(f"{fn.__qualname__} refers to undefined names {sorted(missing)}")
    return {"name": fn.__name__, "source": inspect.getsource(fn), "globals": bindings}


def _rebuild(record: dict) -> types.FunctionType:
    """Execute a stored source among its bindings; the source is registered with ``linecache``, as
    lambdify does, so tracebacks and ``inspect.getsource`` show it."""
    namespace: dict[str, Any] = {}
    for name, (module, attr) in record["globals"].items():
        mod = importlib.import_module(module)
        namespace[name] = mod if attr is None else getattr(mod, attr)
    source = record["source"]
    filename = f"<nanoptera-generated-{hashlib.sha256(source.encode()).hexdigest()[:16]}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    exec(compile(source, filename, "exec"), namespace)
    return namespace[record["name"]]
