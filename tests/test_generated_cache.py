"""The disk cache of generated functions and derived constants (derive.cache, derive.generate)."""
import json
import multiprocessing
import os
import shutil
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import mpmath
import numpy as np
import pytest
import sympy as sp

from nanoptera.derive import cache, exprdata, generate, numeric

LOADERS = {f.__name__: f for f in (
    numeric.woodpile, numeric.woodpile_dispersion, numeric.woodpile_band_edge, numeric.diatomic_profiles,
    numeric.diatomic_amplitude, numeric.diatomic_singulant, numeric.diatomic_dispersion, numeric.diatomic_lambda,
)}


def _per_chain(loader, chain: str):
    """A collection of one chain as a loader of no arguments."""
    load = lambda: loader(chain)
    load.cache_clear = loader.cache_clear
    return load


LOADERS |= {f"{loader.__name__}_{chain}": _per_chain(loader, chain) for chain in ("woodpile", "diatomic")
            for loader in (numeric.travelling_wave_functions, numeric.turning_point_constants)}
x, y = sp.symbols("x y", positive=True)
z = sp.Symbol("z")
SAMPLE = (sp.tanh(x) * sp.sqrt(y) + sp.Rational(1, 3) + sp.Float("1.2345678901234567890123", 30) + sp.I * sp.pi
          + sp.Abs(z) + sp.re(z) * sp.im(z) + sp.gamma(x) + sp.exp(-x / y) * sp.cos(z) + sp.atan2(x, y))


def _clear_loaders() -> None:
    for loader in LOADERS.values():
        loader.cache_clear()


def _functions(value, path="") -> list:
    """Every generated function in a collection, with where it sits."""
    if callable(value):
        return [(path, value)]
    if isinstance(value, dict):
        return [f for k, v in value.items() for f in _functions(v, f"{path}[{k}]")]
    if isinstance(value, (tuple, list)):
        return [f for i, v in enumerate(value) for f in _functions(v, f"{path}[{i}]")]
    if hasattr(value, "__dataclass_fields__"):
        return [f for name in value.__dataclass_fields__ for f in _functions(getattr(value, name), f"{path}.{name}")]
    return []


def _bits(value) -> tuple:
    """A value's exact identity: type and bits (mpmath: its binary tuples)."""
    if isinstance(value, mpmath.mpf):
        return "mpf", value._mpf_
    if isinstance(value, mpmath.mpc):
        return "mpc", value._mpc_
    arr = np.asarray(value)
    return type(value).__name__, arr.dtype.str, arr.shape, arr.tobytes()


def _outcome(fn, args) -> tuple:
    """The bits of ``fn(*args)``, or the type of the error it raises."""
    try:
        with np.errstate(all="ignore"):
            out = fn(*args)
    except (ArithmeticError, TypeError, ValueError) as exc:
        return "raises", type(exc)
    return tuple(map(_bits, out)) if isinstance(out, (tuple, list)) else _bits(out)


def _samples(n: int, mp: bool, draws: int) -> list:
    """Arguments for a function of ``n`` parameters: Python floats, float and complex arrays (numpy
    functions), or mpf and mpc numbers at 15, 30 and 50 digits (mpmath functions), in ``(0.2, 3)``."""
    rng = np.random.default_rng(1)
    draw = lambda: rng.uniform(0.2, 3.0, n)
    if mp:
        return [(dps, [mpmath.mpf(a) for a in draw()]) for dps in (15, 30, 50) for _ in range(draws)] + \
               [(dps, [mpmath.mpc(a, b) for a, b in zip(draw(), draw() - 1.6)]) for dps in (15, 50)]
    arrays = [rng.uniform(0.2, 3.0, (n, 7)), rng.uniform(-3, 3, (n, 7)) + 1j * rng.uniform(-1, 1, (n, 7))]
    return [(15, [float(a) for a in draw()]) for _ in range(draws)] + [(15, list(a)) for a in arrays]


def _assert_same_function(fresh, rebuilt, where: str, draws: int = 5) -> None:
    n = fresh.__code__.co_argcount
    assert isinstance(rebuilt, exprdata.GeneratedFunction) and len(rebuilt.params) == n, where
    mp = "mpmath." in json.dumps(rebuilt.tree)
    for dps, args in _samples(n, mp, draws):
        with mpmath.workdps(dps):
            assert _outcome(rebuilt, args) == _outcome(fresh, args), (where, dps, args)


def _round_trip(value, expected):
    return cache.decode(json.loads(json.dumps(cache.encode(value))), expected)


@pytest.fixture
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    return tmp_path / "derived"


# ---------------------------------------------------------------- storing functions and numbers


@pytest.mark.parametrize("modules", ["numpy", "mpmath"])
def test_a_rebuilt_function_is_the_lambdified_one_bit_for_bit(modules):
    fresh = generate.function((x, y, z), SAMPLE, modules)
    rebuilt = _round_trip(fresh, generate.Fn)
    _assert_same_function(fresh, rebuilt, modules, draws=20)
    assert _round_trip(rebuilt, generate.Fn).tree == rebuilt.tree == cache.encode(fresh)["function"]  # stores again


# a law with a contact that opens (derive.lattice.contact_derivative, contact_potential): Max, Min,
# Heaviside and Piecewise, which lambdify prints as reduce(maximum, ...) and select(..., default=nan)
PIECEWISE = (sp.Piecewise((x, x < 1), (2 * x - y, x <= 2), (sp.Max(x, y, 3 * z), True))
             + sp.Heaviside(y - x) * sp.sqrt(sp.Max(0, y - x)) + sp.Min(x, y) ** sp.Rational(5, 2))


def test_a_piecewise_function_is_the_lambdified_one_bit_for_bit():
    fresh = generate.function((x, y, z), PIECEWISE)
    rebuilt = _round_trip(fresh, generate.Fn)
    rng = np.random.default_rng(2)
    for args in [rng.uniform(-3, 4, (3, 50)), rng.uniform(0.5, 2.5, (3, 50)), [1.0, 1.0, 0.0], [2.0, 3.0, 1.0]]:
        assert _outcome(rebuilt, list(args)) == _outcome(fresh, list(args))  # the pieces' edges among them
    assert _round_trip(rebuilt, generate.Fn).tree == rebuilt.tree


def test_several_outputs_keep_their_containers():
    fresh = generate.function((x, y), [sp.tanh(x), (x, 2 * y)])
    assert _round_trip(fresh, generate.Fn)(1.0, 2.0) == fresh(1.0, 2.0) == [np.tanh(1.0), (1.0, 4.0)]


def test_mpmath_numbers_keep_every_digit():
    with mpmath.workdps(60):
        values = [mpmath.mpf(1) / 3, mpmath.mpc(2, -1) / 7, [mpmath.mpf("1e-40")]]
    number = mpmath.mpf | mpmath.mpc
    expected = dict[str, list[number | list[number]] | tuple[int, float, complex, None, str]]
    back = _round_trip({"v": values, "t": (1, 2.5, 1 - 2j, None, "s")}, expected)
    assert [_bits(v) for v in back["v"][:2]] == [_bits(v) for v in values[:2]]
    assert back["v"][2][0] == values[2][0] and back["t"] == (1, 2.5, 1 - 2j, None, "s")


def test_only_generated_functions_are_stored():
    offset = 3.0
    with pytest.raises(TypeError):
        cache.encode(lambda t: t + offset)  # a closure: its state is not in its source
    with pytest.raises(TypeError):
        cache.encode(object())
    with pytest.raises(TypeError, match="table of names"):  # a function outside exprdata.NAMES
        cache.encode(generate.function(x, sp.besselj(0, x)))


# ---------------------------------------------------------------- the key


def test_a_changed_source_byte_invalidates(tmp_cache, tmp_path, monkeypatch):
    sources = tmp_path / "src"
    shutil.copytree(cache.SOURCE_DIR, sources, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "SOURCE_DIR", sources)
    builds = []
    build = lambda: builds.append(1) or {"n": len(builds)}
    get = lambda: cache.cached("entry", build, dict[str, int])
    first = cache.code_version()
    assert get() == {"n": 1} and get() == {"n": 1}
    text = (sources / "models.py").read_bytes()
    (sources / "models.py").write_bytes(text[:-1] + bytes([text[-1] ^ 1]))
    assert cache.code_version() != first
    assert get() == {"n": 2}
    (sources / "models.py").write_bytes(text)
    assert cache.code_version() == first and get() == {"n": 1}


def test_a_new_source_file_invalidates(tmp_path, monkeypatch):
    sources = tmp_path / "src"
    shutil.copytree(cache.SOURCE_DIR, sources, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "SOURCE_DIR", sources)
    first = cache.code_version()
    (sources / "extra.py").write_text("")
    assert cache.code_version() != first


def test_another_sympy_version_invalidates(tmp_cache, monkeypatch):
    builds = []
    build = lambda: builds.append(1) or len(builds)
    get = lambda: cache.cached("entry", build, int)
    assert get() == 1 and get() == 1
    first = cache.code_version()
    monkeypatch.setattr(cache, "sympy_version", lambda: "0.0.1")
    assert cache.code_version() != first
    assert get() == 2 and get() == 2


def test_the_cache_folder(monkeypatch, tmp_path):
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    assert cache.entry_path("a").parent.parent == tmp_path / "derived"
    monkeypatch.delenv("NANOPTERA_CACHE")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache.entry_path("a").parent.parent == tmp_path / "home" / ".cache" / "nanoptera" / "derived"


# ---------------------------------------------------------------- damaged entries and concurrent writers


@pytest.mark.parametrize("damage", [
    lambda text: text[: len(text) // 2],  # truncated
    lambda text: "",
    lambda text: "\x00\xff not json",
    lambda text: json.dumps({"key": json.loads(text)["key"]}),  # no value
    lambda text: text.replace('"name": "entry"', '"name": "other"'),  # another entry's key
    lambda text: text.replace('"numpy.tanh"', '"numpy.sinh"'),  # another function: the digest is stale
    lambda text: text.replace('"numpy.tanh"', '"numpy.load"'),  # a name outside the table
])
def test_a_damaged_entry_is_recomputed_and_rewritten(tmp_cache, damage):
    builds = []

    def build() -> dict[str, generate.Fn | int]:
        builds.append(1)
        return {"f": generate.function((x, y), sp.tanh(x) + y), "n": len(builds)}

    cache.cached("entry", build)
    path = cache.entry_path("entry")
    path.write_text(damage(path.read_text()))
    with pytest.warns(RuntimeWarning, match=f"{path}.*damaged"):
        again = cache.cached("entry", build)
    assert again["n"] == 2 and again["f"](1.0, 2.0) == np.tanh(1.0) + 2.0
    assert cache.cached("entry", build)["n"] == 2  # the rewritten entry reads back


def test_a_damaged_collection_is_recomputed(tmp_cache):
    builds = []

    def build() -> generate.LambdaEstimate:
        builds.append(1)
        return generate.LambdaEstimate(mpmath.mpf(2), mpmath.mpf(0), len(builds), [])

    cache.cached("entry", build)
    path = cache.entry_path("entry")
    path.write_text(path.read_text().replace('"terms": 1, ', ""))  # a field lost
    with pytest.warns(RuntimeWarning, match="damaged"):
        assert cache.cached("entry", build).terms == 2
    path.write_text(path.read_text().replace("generate:LambdaEstimate", "generate:AmplitudeFunctions"))
    with pytest.warns(RuntimeWarning, match="damaged"):
        assert cache.cached("entry", build).terms == 3
    assert cache.cached("entry", build).terms == 3


def test_an_unwritable_folder_warns_and_still_returns(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("NANOPTERA_CACHE", str(blocker))  # derived/ cannot be made under a file
    with pytest.warns(RuntimeWarning, match="not cached"):
        assert cache.cached("entry", lambda: 7, int) == 7


RACE = dict[str, generate.Fn | int | list[int]]


def _race(rounds: int) -> list:
    """One of several processes: every round all of them miss the same entry; each build that runs
    appends its round to ``builds.log`` beside the cache."""
    out = []
    log = cache.cache_dir().parent / "builds.log"
    for r in range(rounds):
        def build(r=r):
            with log.open("a") as fh:
                fh.write(f"{r}\n")
            time.sleep(0.02)
            return {"f": generate.function(x, x**r), "r": r, "pad": [r] * 2000}
        out.append(cache.cached(f"race-{r}", build, RACE)["r"])
    return out


def test_concurrent_misses_build_once_and_leave_a_readable_entry(tmp_cache):
    rounds, workers = 8, 4
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
        results = list(pool.map(_race, [rounds] * workers))
    assert results == [list(range(rounds))] * workers
    built = (tmp_cache.parent / "builds.log").read_text().split()
    assert sorted(built) == [str(r) for r in range(rounds)]  # each entry built by one process, the others waited
    folder = cache.entry_path("race-0").parent
    assert sorted(p.name for p in folder.iterdir() if p.suffix != ".lock") == sorted(
        f"race-{r}.json" for r in range(rounds))  # no temp files
    for r in range(rounds):
        entry = cache.cached(f"race-{r}", lambda: pytest.fail("a written entry did not read back"), RACE)
        assert entry["r"] == r and entry["f"](2.0) == 2.0**r


# ---------------------------------------------------------------- the collections of both chains


@pytest.fixture(scope="module")
def warm(tmp_path_factory):
    """Every collection generated into a fresh cache; ``fresh`` holds them as lambdify made them (each
    build's value, before the cache stored it), and the in-process copies are dropped."""
    folder = tmp_path_factory.mktemp("warm")
    stored, built = cache.cached, {}

    def recording(name, build, expected=None):
        built[name] = build()
        return stored(name, lambda: built[name], cache.declared_type(build))

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("NANOPTERA_CACHE", str(folder))
        with pytest.MonkeyPatch.context() as record:
            record.setattr(cache, "cached", recording)
            _clear_loaders()
            fresh = {}
            for name, loader in LOADERS.items():
                loader()
                fresh[name] = list(built.values())[-1]
        _clear_loaders()
        yield folder, fresh
    _clear_loaders()


def _leaves(value) -> list:
    """The numbers and other plain values of a collection (everything but its functions), in order."""
    if callable(value):
        return []
    if isinstance(value, dict):
        return [leaf for v in value.values() for leaf in _leaves(v)]
    if isinstance(value, (tuple, list)):
        return [type(value)] + [leaf for v in value for leaf in _leaves(v)]
    if hasattr(value, "__dataclass_fields__"):
        return [type(value)] + [leaf for name in value.__dataclass_fields__ for leaf in _leaves(getattr(value, name))]
    return [_bits(value)]


@pytest.mark.slow  # ~25 s: the module's warm fixture derives every collection of both chains into a new cache
@pytest.mark.parametrize("name", sorted(LOADERS))
def test_every_collection_rebuilds_bit_for_bit(warm, name, monkeypatch):
    """Each generated function of both chains, rebuilt from its entry's tree, returns the lambdified
    function's bits on Python floats, float and complex arrays (numpy functions) or mpf and mpc
    numbers at 15, 30 and 50 digits (mpmath functions), and raises where it raises; every constant
    keeps its bits."""
    folder, fresh = warm
    loader = LOADERS[name]
    loader.cache_clear()
    monkeypatch.setattr(numeric, "function", lambda *a: pytest.fail("regenerated"))
    monkeypatch.setattr("nanoptera.derive.inner.extrapolate_diatomic_lambda", lambda *a: pytest.fail("recomputed"))
    rebuilt = loader()
    assert _leaves(rebuilt) == _leaves(fresh[name])
    pairs = list(zip(_functions(fresh[name]), _functions(rebuilt)))
    assert len(pairs) == len(_functions(rebuilt))
    for (where, f), (where_r, g) in pairs:
        assert where == where_r and g is not f
        _assert_same_function(f, g, f"{name}{where}")


PREDICT_WITHOUT_SYMPY = """
import sys
from nanoptera.derive import contour, numeric
w = numeric.woodpile()
amp = w.amplitude(1.5, 5.0, 0.3, 0.4, 1.0, float(w.c_eps(1.5, 5.0, 0.3)))
c = float(numeric.diatomic_profiles().c_eps(5.0, 0.5))
ex = contour.stokes_exponents(5.0, 0.5, c)
lam = float(numeric.diatomic_lambda().value)
env = numeric.diatomic_amplitude().envelope(5.0, 0.3, c, lam, ex.re_chi, ex.theta)
top = numeric.diatomic_dispersion()[1](3.14159 / 2, 5.0, 0.3) + numeric.woodpile_dispersion()[1](1.0, 1.5, 5.0, 1.0, 0.4)
edge = numeric.woodpile_band_edge()(1.5, 5.0, 1.0)
solver = numeric.travelling_wave_functions("diatomic").parameters
loaded = sorted(m for m in sys.modules if m == "sympy" or m.startswith(("sympy.", "nanoptera.derive.")))
print(loaded, repr(amp), repr(env), repr(ex), repr(top), repr(edge))
"""


@pytest.mark.slow  # ~40 s: derives into a new cache, then a fresh process
def test_a_warm_cache_predicts_without_sympy(warm):
    folder, fresh = warm
    done = subprocess.run([sys.executable, "-c", PREDICT_WITHOUT_SYMPY], capture_output=True, text=True,
                          env=os.environ | {"NANOPTERA_CACHE": str(folder)})
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("['nanoptera.derive.cache', 'nanoptera.derive.contour', 'nanoptera.derive.exprdata', "
                                  "'nanoptera.derive.generate', 'nanoptera.derive.models', 'nanoptera.derive.numeric', "
                                  "'nanoptera.derive.parameters', 'nanoptera.derive.steps']")
    w = fresh["woodpile"]
    assert repr(w.amplitude(1.5, 5.0, 0.3, 0.4, 1.0, float(w.c_eps(1.5, 5.0, 0.3)))) in done.stdout
