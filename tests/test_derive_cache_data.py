"""Derived cache entries are data (derive.cache, derive.exprdata): an entry that is not a whole, well-typed
value of its caller's type, its functions trees of the whitelisted nodes, is recomputed with one warning
naming its file, and never served or run; the package executes no text it reads."""
import ast
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from nanoptera.derive import cache, exprdata, generate, numeric

x, y = sp.symbols("x y")
PACKAGE = Path(cache.__file__).resolve().parents[1]  # the repository root: the package nanoptera


@pytest.fixture
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    return tmp_path / "derived"


def _counted():
    """A build of ``{"f": tanh(x) + y, "n": builds so far}`` and its list of builds."""
    builds = []

    def build() -> dict[str, generate.Fn | int]:
        builds.append(1)
        return {"f": generate.function((x, y), sp.tanh(x) + y), "n": len(builds)}

    return build, builds


def _rewrite(path: Path, edit, redigest: bool = True) -> None:
    """Replace an entry's value by ``edit(value)``; with ``redigest`` its digest follows, as a writer
    who knows the format would leave it, so that only the value's own checks can refuse it."""
    entry = json.loads(path.read_text())
    entry["value"] = edit(entry["value"])
    if redigest:
        entry["digest"] = cache.digest(entry["value"])
    path.write_text(json.dumps(entry))


def _with_one_warning(path: Path, call):
    """``call()``, which must warn exactly once, in one line naming ``path``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        value = call()
    assert len(caught) == 1 and caught[0].category is RuntimeWarning, [str(w.message) for w in caught]
    message = str(caught[0].message)
    assert str(path) in message and "damaged" in message and "\n" not in message
    return value


def _tree(value: dict) -> dict:
    return value["dict"]["f"]["function"]


def test_an_entry_holds_a_tree_and_the_digest_of_its_value(tmp_cache):
    build, _ = _counted()
    cache.cached("entry", build)
    path = cache.entry_path("entry")
    entry = json.loads(path.read_text())
    assert set(entry) == {"key", "digest", "value"} and entry["digest"] == cache.digest(entry["value"])
    assert _tree(entry["value"]) == {"params": ["x", "y"],
                                     "body": ["add", ["sym", "y"], ["fn", "numpy.tanh", ["sym", "x"]]]}
    assert "return" not in path.read_text()  # no source


PWNED = "PWNED"  # the file a hostile tree would write, in the test's folder


@pytest.mark.parametrize("body", [
    ["call", "open", ["sym", PWNED], ["sym", "w"]],  # a node kind outside the interpreter's
    ["fn", "builtins.open", ["sym", "x"]],  # a name outside the table
    ["fn", "os.system", ["sym", "x"]],
    ["const", "numpy.load"],
    ["fn", "numpy.pi"],  # a constant called
    ["const", "numpy.tanh"],  # a function as a constant
    ["fn", "numpy.tanh", ["sym", "x"], ["sym", "y"]],  # wrong arity
    ["pow", ["sym", "x"]],
    ["add", ["sym", "x"]],
    ["neg", ["sym", "x"], ["sym", "y"]],
    ["sym", "z"],  # not a parameter
    ["sym", "__builtins__"],
    ["int", True], ["int", 1.5], ["int", 2 ** 5000],
    ["float", 42.0],  # a number where its hex digits are due
    ["float", "0x1p+99999"], ["float", "pi"],
    ["float", "0x1.8p+0", "0x1p+0"],
    ["complex", "0x1p+0"],
    [], "numpy.tanh", {"fn": "numpy.tanh"}, [["sym", "x"]], None,
])
def test_a_tree_outside_the_whitelist_is_refused_and_recomputed(tmp_cache, tmp_path, monkeypatch, body):
    monkeypatch.chdir(tmp_path)
    build, builds = _counted()
    cache.cached("entry", build)
    path = cache.entry_path("entry")
    _rewrite(path, lambda v: {"dict": v["dict"] | {"f": {"function": _tree(v) | {"body": body}}}})
    again = _with_one_warning(path, lambda: cache.cached("entry", build))
    assert again["n"] == 2 and again["f"](1.0, 2.0) == np.tanh(1.0) + 2.0 and builds == [1, 1]
    assert not (tmp_path / PWNED).exists()
    assert cache.cached("entry", build)["n"] == 2  # the rewritten entry reads back


@pytest.mark.parametrize("params", [["x", "x"], ["x", "__import__('os')"], ["x", 1], "xy", None])
def test_parameters_that_are_not_distinct_names_are_refused(tmp_cache, params):
    build, _ = _counted()
    cache.cached("entry", build)
    path = cache.entry_path("entry")
    _rewrite(path, lambda v: {"dict": v["dict"] | {"f": {"function": _tree(v) | {"params": params}}}})
    assert _with_one_warning(path, lambda: cache.cached("entry", build))["n"] == 2


def test_a_changed_tree_with_a_stale_digest_is_refused(tmp_cache):
    """``f`` changed to the constant 42.0 (well formed, so the tree's checks pass it) under the digest
    of the true tree is refused.

    The key and the entry's digest (the SHA-256 of its value's canonical JSON) guard against accidental
    damage, not against a writer with access to the folder: a validly shaped tree that computes another
    function, stored with its own digest, cannot be told apart from a true one, and is served (the last
    assertion pins that limit). What no entry can do is run code.
    """
    build, _ = _counted()
    cache.cached("entry", build)
    path = cache.entry_path("entry")
    forty_two = lambda v: {"dict": v["dict"] | {"f": {"function": _tree(v) | {"body": ["float", (42.0).hex()]}}}}
    _rewrite(path, forty_two, redigest=False)
    again = _with_one_warning(path, lambda: cache.cached("entry", build))
    assert again["n"] == 2 and again["f"](1.0, 2.0) == np.tanh(1.0) + 2.0
    _rewrite(path, forty_two)
    assert cache.cached("entry", build)["f"](1.0, 2.0) == 42.0


def _stand_in() -> generate.WoodpileFunctions:
    """A WoodpileFunctions of small generated functions, for the loader's own entry without a derivation."""
    a = sp.symbols("alpha delta epsilon eta k c")
    return generate.WoodpileFunctions(*(generate.function(a, a[0] + i) for i in range(8)))


@pytest.mark.parametrize("value", [
    [1, 2, 3],
    {"dataclass": {"type": "nanoptera.derive.generate:DiatomicProfiles", "fields": {}}},  # another dataclass
    "damaged",
    None,
])
def test_a_value_of_another_type_is_refused_by_the_loader(tmp_cache, monkeypatch, value):
    """The woodpile loader's entry, with its key and a valid digest, holding what is not a
    WoodpileFunctions: one warning, recomputed, never served (was: AttributeError on ``c_eps``)."""
    monkeypatch.setattr("nanoptera.derive.woodpile.derive", lambda spec="woodpile": None)
    monkeypatch.setattr(numeric, "woodpile_functions", lambda d: _stand_in())
    numeric.woodpile.cache_clear()
    try:
        numeric.woodpile()
        path = cache.entry_path("woodpile-formula")
        _rewrite(path, lambda v: value)
        numeric.woodpile.cache_clear()
        again = _with_one_warning(path, numeric.woodpile)
        assert isinstance(again, generate.WoodpileFunctions) and again.c_eps(1.5, 0, 0, 0, 0, 0) == 1.5 + 2
    finally:
        numeric.woodpile.cache_clear()


@pytest.mark.parametrize("edit", [
    lambda v: v | {"dict": v["dict"] | {"f": {"float": 42.0}}},  # a number where a function is due
    lambda v: v | {"dict": v["dict"] | {"f": 42.0}},
    lambda v: v | {"dict": v["dict"] | {"n": 2.0}},  # a float where an int is due
    lambda v: v | {"dict": v["dict"] | {"n": True}},
    lambda v: {"tuple": list(v["dict"].values())},  # a tuple where a dict is due
    lambda v: {"dict": v["dict"], "tuple": []},
])
def test_a_field_of_another_type_is_refused(tmp_cache, edit):
    build, _ = _counted()
    cache.cached("entry", build)
    path = cache.entry_path("entry")
    _rewrite(path, edit)
    assert _with_one_warning(path, lambda: cache.cached("entry", build))["n"] == 2


@pytest.mark.parametrize("damage", [
    lambda text: "{",  # bad JSON
    lambda text: text.replace('"name": "entry"', '"name": "other"'),  # another entry's key
    lambda text: json.dumps(json.loads(text) | {"extra": 1}),
    lambda text: json.dumps({k: v for k, v in json.loads(text).items() if k != "digest"}),
])
def test_a_broken_entry_warns_once_naming_its_file(tmp_cache, damage):
    build, _ = _counted()
    cache.cached("entry", build)
    path = cache.entry_path("entry")
    path.write_text(damage(path.read_text()))
    assert _with_one_warning(path, lambda: cache.cached("entry", build))["n"] == 2


def test_a_build_must_return_its_declared_type(tmp_cache):
    def build() -> tuple[generate.Fn, generate.Fn]:
        return [generate.function(x, x), generate.function(x, x)]  # a list, not the tuple declared

    with pytest.raises(TypeError, match="is not a"):
        cache.cached("entry", build)
    with pytest.raises(TypeError, match="does not declare"):
        cache.cached("entry", lambda: 1)


def test_only_lambdified_expressions_become_trees():
    def statements(x):
        y = x + 1
        return y

    with pytest.raises(TypeError, match="one expression"):
        exprdata.tree(statements)
    with pytest.raises(TypeError, match="node kinds"):
        exprdata.tree(generate.function((x, y), sp.Piecewise((x, sp.And(x < y, y < 2)), (y, True))))  # a method call


# ---------------------------------------------------------------- no code from data


def _package_sources() -> list[Path]:
    """Every Python source of the package, tests and build outputs aside."""
    skip = lambda rel: rel.parts[0] == "tests" or any(p in ("build", "__pycache__") or p.startswith(".")
                                                       or p.endswith(".egg-info") for p in rel.parts)
    return sorted(p for p in PACKAGE.rglob("*.py") if not skip(p.relative_to(PACKAGE)))


def _calls(tree: ast.AST, names: set[str], modules: set[str] | None = None) -> list[str]:
    """``name(...)`` calls of the given names, and ``module.name(...)`` of those ``modules`` (None: any)."""
    def called(f: ast.expr) -> str | None:
        if isinstance(f, ast.Name):
            return f.id
        of = f.value.id if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) else None
        return f.attr if of is not None and (modules is None or of in modules) else None

    return [ast.unparse(n) for n in ast.walk(tree) if isinstance(n, ast.Call) and called(n.func) in names]


def test_the_package_executes_no_text():
    """No ``exec``, ``eval``, ``compile`` or ``__import__`` anywhere in the package; the derived cache
    imports no module an entry names; the one code string is ``reports/bench.py``'s ``python -c``, written
    by the package itself (not read from disk) to time a fresh process and ask it whether SymPy was
    imported."""
    sources = _package_sources()
    assert PACKAGE / "derive" / "cache.py" in sources and PACKAGE / "reports" / "bench.py" in sources
    found = {str(p.relative_to(PACKAGE)): _calls(ast.parse(p.read_text()), {"exec", "eval", "compile", "__import__"},
                                                        {"builtins"})
             for p in sources}
    assert {p: c for p, c in found.items() if c} == {}
    for name in ("cache.py", "exprdata.py"):
        assert _calls(ast.parse((PACKAGE / "derive" / name).read_text()), {"import_module", "__import__"}) == []
    code_strings = [str(p.relative_to(PACKAGE)) for p in sources
                    for n in ast.walk(ast.parse(p.read_text())) if isinstance(n, ast.Constant) and n.value == "-c"]
    assert code_strings == ["reports/bench.py"]


def test_a_rebuilt_function_takes_its_parameters_by_name_as_the_lambdified_one():
    a, d, e = sp.symbols("alpha delta epsilon")
    expr = d ** (a / 2) * (1 + e**2 / 6)
    lambdified = generate.function((a, d, e), expr)
    rebuilt = exprdata.rebuild(exprdata.tree(lambdified))
    expected = lambdified(alpha=1.5, delta=5.0, epsilon=0.3)
    assert rebuilt(alpha=1.5, delta=5.0, epsilon=0.3) == expected  # the same operations: the same double
    assert rebuilt(1.5, epsilon=0.3, delta=5.0) == expected
    with pytest.raises(TypeError):
        rebuilt(1.5, eps=0.3, delta=5.0)
