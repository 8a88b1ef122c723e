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

from nanoptera.derive import cache, generate, numeric

LOADERS = {f.__name__: f for f in (
    numeric.woodpile, numeric.woodpile_dispersion, numeric.woodpile_band_edge, numeric.diatomic_profiles,
    numeric.diatomic_amplitude, numeric.diatomic_singulant, numeric.diatomic_dispersion, numeric.diatomic_lambda,
)}


def _per_chain(chain: str):
    """The travelling-wave collection of one chain as a loader of no arguments."""
    load = lambda: numeric.travelling_wave(chain)
    load.cache_clear = numeric.travelling_wave.cache_clear
    return load


LOADERS |= {f"travelling_wave_{chain}": _per_chain(chain) for chain in ("woodpile", "diatomic")}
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


def _assert_same_function(fresh, rebuilt, where: str, draws: int = 5) -> None:
    rng = np.random.default_rng(1)
    n = fresh.__code__.co_argcount
    assert rebuilt.__code__.co_argcount == n, where
    for _ in range(draws):
        args = [float(a) for a in rng.uniform(0.2, 3.0, n)]
        with np.errstate(all="ignore"):
            assert _bits(rebuilt(*args)) == _bits(fresh(*args)), (where, args)


def _round_trip(value):
    return cache.decode(json.loads(json.dumps(cache.encode(value))))


@pytest.fixture
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    return tmp_path / "derived"


# ---------------------------------------------------------------- storing functions and numbers


@pytest.mark.parametrize("modules", ["numpy", "mpmath"])
def test_a_rebuilt_function_is_the_lambdified_one_bit_for_bit(modules):
    fresh = generate.function((x, y, z), SAMPLE, modules)
    rebuilt = _round_trip(fresh)
    assert rebuilt is not fresh and rebuilt.__code__.co_filename.startswith("<nanoptera-generated-")
    _assert_same_function(fresh, rebuilt, modules, draws=20)
    assert _round_trip(rebuilt).__code__.co_code == fresh.__code__.co_code  # a rebuilt one stores again


def test_mpmath_numbers_keep_every_digit():
    with mpmath.workdps(60):
        values = [mpmath.mpf(1) / 3, mpmath.mpc(2, -1) / 7, [mpmath.mpf("1e-40")]]
    back = _round_trip({"v": values, "t": (1, 2.5, 1 - 2j, None, "s")})
    assert [_bits(v) for v in back["v"][:2]] == [_bits(v) for v in values[:2]]
    assert back["v"][2][0] == values[2][0] and back["t"] == (1, 2.5, 1 - 2j, None, "s")


def test_only_generated_functions_are_stored():
    offset = 3.0
    with pytest.raises(TypeError):
        cache.encode(lambda t: t + offset)  # a closure: its state is not in its source
    with pytest.raises(TypeError):
        cache.encode(object())


# ---------------------------------------------------------------- the key


def test_a_changed_source_byte_invalidates(tmp_cache, tmp_path, monkeypatch):
    sources = tmp_path / "src"
    shutil.copytree(cache.SOURCE_DIR, sources, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "SOURCE_DIR", sources)
    builds = []
    build = lambda: builds.append(1) or {"n": len(builds)}
    first = cache.code_version()
    assert cache.cached("entry", build) == {"n": 1} and cache.cached("entry", build) == {"n": 1}
    text = (sources / "models.py").read_bytes()
    (sources / "models.py").write_bytes(text[:-1] + bytes([text[-1] ^ 1]))
    assert cache.code_version() != first
    assert cache.cached("entry", build) == {"n": 2}
    (sources / "models.py").write_bytes(text)
    assert cache.code_version() == first and cache.cached("entry", build) == {"n": 1}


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
    assert cache.cached("entry", build) == 1 and cache.cached("entry", build) == 1
    first = cache.code_version()
    monkeypatch.setattr(cache, "sympy_version", lambda: "0.0.1")
    assert cache.code_version() != first
    assert cache.cached("entry", build) == 2 and cache.cached("entry", build) == 2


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
    lambda text: text.replace("return", "retrun"),  # source that does not compile
    lambda text: text.replace('"numpy"', '"no_such_module"'),  # a binding that does not resolve
])
def test_a_damaged_entry_is_recomputed_and_rewritten(tmp_cache, damage):
    builds = []

    def build():
        builds.append(1)
        return {"f": generate.function((x, y), sp.tanh(x) + y), "n": len(builds)}

    cache.cached("entry", build)
    path = cache.entry_path("entry")
    path.write_text(damage(path.read_text()))
    again = cache.cached("entry", build)
    assert again["n"] == 2 and again["f"](1.0, 2.0) == np.tanh(1.0) + 2.0
    assert cache.cached("entry", build)["n"] == 2  # the rewritten entry reads back


def test_a_damaged_collection_is_recomputed(tmp_cache):
    builds = []

    def build():
        builds.append(1)
        return generate.LambdaEstimate(mpmath.mpf(2), mpmath.mpf(0), len(builds), [])

    cache.cached("entry", build)
    path = cache.entry_path("entry")
    path.write_text(path.read_text().replace('"terms": 1, ', ""))  # a field lost
    assert cache.cached("entry", build).terms == 2
    path.write_text(path.read_text().replace("generate:LambdaEstimate", "generate:Fn"))  # not a dataclass
    assert cache.cached("entry", build).terms == 3 and cache.cached("entry", build).terms == 3


def test_an_unwritable_folder_warns_and_still_returns(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("NANOPTERA_CACHE", str(blocker))  # derived/ cannot be made under a file
    with pytest.warns(RuntimeWarning, match="not cached"):
        assert cache.cached("entry", lambda: 7) == 7


def _race(rounds: int) -> list:
    """One of several processes: every round all of them miss the same entry and write it."""
    out = []
    for r in range(rounds):
        build = lambda: (time.sleep(0.02), {"f": generate.function(x, x**r), "r": r, "pad": [r] * 2000})[1]
        out.append(cache.cached(f"race-{r}", build)["r"])
    return out


def test_concurrent_writers_leave_a_readable_entry(tmp_cache):
    rounds, workers = 8, 4
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
        results = list(pool.map(_race, [rounds] * workers))
    assert results == [list(range(rounds))] * workers
    folder = cache.entry_path("race-0").parent
    assert sorted(p.name for p in folder.iterdir()) == sorted(f"race-{r}.json" for r in range(rounds))  # no temp files
    for r in range(rounds):
        entry = cache.cached(f"race-{r}", lambda: pytest.fail("a written entry did not read back"))
        assert entry["r"] == r and entry["f"](2.0) == 2.0**r


# ---------------------------------------------------------------- the collections of both chains


@pytest.fixture(scope="module")
def warm(tmp_path_factory):
    """Every collection generated into a fresh cache (lambdified), then the in-process copies dropped."""
    folder = tmp_path_factory.mktemp("warm")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("NANOPTERA_CACHE", str(folder))
        _clear_loaders()
        fresh = {name: loader() for name, loader in LOADERS.items()}
        _clear_loaders()
        yield folder, fresh
    _clear_loaders()


@pytest.mark.parametrize("name", sorted(LOADERS))
def test_every_collection_rebuilds_bit_for_bit(warm, name, monkeypatch):
    folder, fresh = warm
    loader = LOADERS[name]
    loader.cache_clear()
    monkeypatch.setattr(numeric, "function", lambda *a: pytest.fail("regenerated"))
    monkeypatch.setattr("nanoptera.derive.inner.extrapolate_diatomic_lambda", lambda *a: pytest.fail("recomputed"))
    rebuilt = loader()
    pairs = list(zip(_functions(fresh[name]), _functions(rebuilt)))
    assert len(pairs) == len(_functions(fresh[name]))
    for (where, f), (where_r, g) in pairs:
        assert where == where_r and g is not f and g.__code__.co_filename.startswith("<nanoptera-generated-")
        _assert_same_function(f, g, f"{name}{where}")
    if name == "diatomic_lambda":
        assert _bits(rebuilt.value) == _bits(fresh[name].value)
        assert [_bits(p) for p in rebuilt.partials] == [_bits(p) for p in fresh[name].partials]
    if name == "diatomic_amplitude":
        assert (rebuilt.offset, rebuilt.paper_offset) == (fresh[name].offset, fresh[name].paper_offset)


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
loaded = sorted(m for m in sys.modules if m == "sympy" or m.startswith(("sympy.", "nanoptera.derive.")))
print(loaded, repr(amp), repr(env), repr(ex), repr(top), repr(edge))
"""


def test_a_warm_cache_predicts_without_sympy(warm):
    folder, fresh = warm
    done = subprocess.run([sys.executable, "-c", PREDICT_WITHOUT_SYMPY], capture_output=True, text=True,
                          env=os.environ | {"NANOPTERA_CACHE": str(folder)})
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("['nanoptera.derive.cache', 'nanoptera.derive.contour', 'nanoptera.derive.generate', "
                                  "'nanoptera.derive.numeric']")
    w = fresh["woodpile"]
    assert repr(w.amplitude(1.5, 5.0, 0.3, 0.4, 1.0, float(w.c_eps(1.5, 5.0, 0.3)))) in done.stdout
