"""The result cache damaged in every way a user can damage it: each time the run is recomputed, or
the cache refused in one line before anything is computed; a computed result is never lost to a
cache that cannot be written. Cheap fake tasks, except one short real run that checks the schema
of a measured result against what the code produces."""
import json
import os
import stat
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from nanoptera.derive import cache as derived
from nanoptera.errors import NanopteraError
from nanoptera.numerics.simulate import SimulationConfig
from nanoptera.reports import cache, sweep
from nanoptera.reports.sweep import Job, Pool

KIND = "woodpile-simulation"  # the kind `nanoptera simulate` and the F:Woodpile sweeps share
PARAMS = {"eta": 0.3}


@pytest.fixture(autouse=True)
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_warned", set())  # each test sees its own first warning


@pytest.fixture(scope="module")
def real():
    """A real measured result (a short, unresolved woodpile run, about a second) and its Measured."""
    from conftest import woodpile_controller
    from nanoptera.reports.registry import chain
    cfg = SimulationConfig(1.5, 10.0, 0.3, 0.3, sites=512, t_final=100.0, t_max=100.0)
    return cfg, chain("woodpile").measure(cfg, progress=False, use_cache=False), woodpile_controller(cfg).run(cfg)


def counter():
    calls = []

    def compute():
        calls.append(1)
        return {"n": len(calls)}
    return calls, compute


def one_line(exc: BaseException) -> str:
    text = str(exc)
    assert "\n" not in text and text
    return text


# ---------------------------------------------------------------- the schema


def test_schema_of_a_measured_run_is_what_the_code_writes(real):
    cfg, result, m = real
    # read from Measured.summary itself, with what the adapter adds
    assert cache.required_keys(KIND) == set(m.summary()) | set(cache.SIMULATION_EXTRA)
    assert cache.required_keys(KIND) <= result.keys()  # ... and every real result has it
    assert cache.required_keys("diatomic-simulation") == cache.required_keys(KIND)
    assert cache.valid(KIND, cache.store(KIND, cfg.key(), result))
    assert cache.lookup(KIND, cfg.key()) == json.loads(json.dumps(result, default=cache.plain))


def test_schema_of_a_time_series_is_what_the_code_writes(real):
    cfg = real[0]
    result = sweep.compute(Job("timeseries", cfg))
    assert cache.required_keys("woodpile-timeseries") == result.keys() - {"compute_s"}


@pytest.mark.parametrize("damage", ["a key lost", "not a dict", "config not a dict", "an empty result"])
def test_an_entry_with_the_right_key_and_a_wrong_result_is_recomputed(real, damage):
    cfg, result, _ = real
    stored = cache.store(KIND, cfg.key(), result)
    wrong = {"a key lost": {k: v for k, v in stored.items() if k != "steady"}, "not a dict": [1, 2],
             "config not a dict": stored | {"config": "woodpile"}, "an empty result": {}}[damage]
    path = cache.path_of(KIND, cfg.key())
    path.write_text(json.dumps({"key": cache.key_of(KIND, cfg.key()), "result": wrong}))
    assert cache.lookup(KIND, cfg.key()) is None
    again = cache.cached(KIND, cfg.key(), lambda: result)
    assert again["cached"] is False and again["steady"] == result["steady"]
    assert cache.lookup(KIND, cfg.key())["steady"] == result["steady"]  # rewritten whole


def test_a_cached_entry_lacking_what_a_scene_reads_is_recomputed(monkeypatch):
    """A sweep is told the keys its scene reads (``needs``): an entry without one is recomputed, so
    the scene never meets a KeyError from the cache."""
    monkeypatch.setitem(sweep.TASKS, "echo", lambda job: {"eta": job.cfg.eta, "twice": 2 * job.cfg.eta})
    job = Job("echo", SimulationConfig(1.5, 5.0, 0.3, 0.2))
    cache.store(job.kind, job.params(), {"eta": 0.2})
    with ThreadPoolExecutor(1) as ex:
        (r,), stats = sweep.sweep([job], Pool(executor=ex), progress=False, needs=("eta", "twice"))
    assert stats.computed == 1 and r["twice"] == pytest.approx(0.4)


# ---------------------------------------------------------------- damaged entries


@pytest.mark.parametrize("damage", ["truncated", "binary", "deeply nested", "a list", "key of another run",
                                    "a pipe", "an empty folder", "a full folder"])
def test_a_damaged_entry_is_recomputed(damage, capsys):
    calls, compute = counter()
    cache.cached("t-echo", PARAMS, compute)
    path = cache.path_of("t-echo", PARAMS)
    text = path.read_text()
    if damage in ("a pipe", "an empty folder", "a full folder"):
        path.unlink()
        if damage == "a pipe":
            os.mkfifo(path)  # reading it would block for ever
        else:
            path.mkdir()
            if damage == "a full folder":
                (path / "x").write_text("")
    else:
        path.write_bytes({"truncated": text[:-7].encode(), "binary": b"\xff\xfe\x00\x81" * 8,
                          "deeply nested": b"[" * 100_000, "a list": b"[1, 2]",
                          "key of another run": json.dumps({"key": cache.key_of("t-echo", {"eta": 9}),
                                                            "result": {"n": 99}}).encode()}[damage])
    assert cache.lookup("t-echo", PARAMS) is None
    again = cache.cached("t-echo", PARAMS, compute)
    assert (again, len(calls)) == ({"n": 2, "cached": False}, 2)
    if damage == "a full folder":  # not removed (it is not ours to remove): returned, not cached, one warning
        assert path.is_dir() and cache.lookup("t-echo", PARAMS) is None
        assert cache.cached("t-echo", PARAMS, compute)["n"] == 3
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "not cached" in err and str(path) in err
    else:
        assert cache.lookup("t-echo", PARAMS) == {"n": 2}
        assert capsys.readouterr().err == ""
    assert not list(path.parent.glob("*.tmp"))


def test_a_write_that_fails_after_computing_returns_the_result_and_warns_once(monkeypatch, capsys):
    def full(src, dst):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(cache.os, "replace", full)
    calls, compute = counter()
    assert cache.cached("t-echo", PARAMS, compute) == {"n": 1, "cached": False}
    assert cache.cached("t-echo", {"eta": 2}, compute) == {"n": 2, "cached": False}
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "No space left on device" in err  # once, for both
    assert not list(cache.cache_dir().rglob("*.tmp"))


# ---------------------------------------------------------------- a cache folder that cannot be used


def _read_only(folder: Path, monkeypatch) -> None:
    """``folder`` read-only; as root (who writes anyway), file creation in it fails as it would."""
    folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    if os.geteuid() == 0:
        real_mkstemp = cache.tempfile.mkstemp

        def mkstemp(*args, dir=None, **kw):
            if dir is not None and Path(dir).resolve().is_relative_to(folder.resolve()):
                raise PermissionError(13, "Permission denied")
            return real_mkstemp(*args, dir=dir, **kw)
        monkeypatch.setattr(cache.tempfile, "mkstemp", mkstemp)


@pytest.mark.parametrize("where", ["read-only", "a file", "/dev/null", "under a file"])
def test_an_unusable_cache_folder_is_one_line_before_computing(where, tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    calls, compute = counter()
    if where == "read-only":
        cache.cached("t-echo", PARAMS, compute)  # one entry there already
        (folder / "t-echo").chmod(0o755)
        _read_only(folder / "t-echo", monkeypatch)
        calls.clear()
    elif where == "a file":
        folder.write_text("")
    elif where == "under a file":
        folder.write_text("")
        monkeypatch.setenv("NANOPTERA_CACHE", str(folder / "sub"))
    else:
        monkeypatch.setenv("NANOPTERA_CACHE", os.devnull)
    try:
        with pytest.raises(cache.CacheError) as exc:
            cache.cached("t-echo", {"eta": 2}, compute)
        assert calls == [] and "cannot be written" in one_line(exc.value) and "NANOPTERA_CACHE" in str(exc.value)
        assert isinstance(exc.value, NanopteraError)  # the command line prints it as one line (exit 2)
        if where == "read-only":  # what it holds is still served
            assert cache.cached("t-echo", PARAMS, compute) == {"n": 1, "cached": True} and calls == []
    finally:
        if (folder / "t-echo").is_dir():
            (folder / "t-echo").chmod(0o755)


def test_a_sweep_checks_the_cache_folder_before_submitting(tmp_path, monkeypatch):
    ran = []
    monkeypatch.setitem(sweep.TASKS, "echo", lambda job: ran.append(1) or {"eta": job.cfg.eta})
    (tmp_path / "file").write_text("")
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path / "file"))
    with ThreadPoolExecutor(1) as ex, pytest.raises(cache.CacheError):
        sweep.sweep([Job("echo", SimulationConfig(1.5, 5.0, 0.3, 0.2))], Pool(executor=ex), progress=False)
    assert ran == []


def test_an_empty_setting_means_the_users_cache_directory(tmp_path, monkeypatch):
    """NANOPTERA_CACHE empty or unset: the one root under the user's cache directory, shared by the
    derived functions and the results, and nothing written into the working directory."""
    work, home = tmp_path / "work", tmp_path / "home"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("NANOPTERA_CACHE", "")
    monkeypatch.setenv("XDG_CACHE_HOME", str(home))
    assert cache.cache_dir() == home / "nanoptera" == derived.cache_dir().parent
    cache.cached("t-echo", PARAMS, counter()[1])
    assert list(work.iterdir()) == [] and (home / "nanoptera" / "t-echo").is_dir()
    assert cache.lookup("t-echo", PARAMS) == {"n": 1}
