"""The command line's one error channel: a NanopteraError is one line and exit 2; any other
exception is a bug, said to be one (exit 1), never passed off as bad input; output and files that
cannot be written, huge integers and signals each get one line."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from nanoptera.errors import NanopteraError, ParameterError
from nanoptera.reports import cli, entry, registry
from nanoptera.reports.interrupts import Terminated

GOOD = ["--alpha", "1.5", "--delta", "5", "--eps", "0.3", "--eta", "0.2"]
HUGE = "9" * 401  # more digits than any float holds


def one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_a_package_error_is_one_line_status_2(monkeypatch, capsys):
    def refuse(*args, **kwargs):
        raise ParameterError("alpha is out of the model's range")
    monkeypatch.setattr(type(registry.chain("woodpile")), "predict", refuse)
    assert cli.main(["predict", "woodpile", *GOOD]) == 2
    assert one_error_line(capsys.readouterr().err) == "nanoptera: error: alpha is out of the model's range"


@pytest.mark.parametrize("bug", [ValueError("operands could not be broadcast together"), ZeroDivisionError("x"),
                                 KeyError("amplitude")])
def test_any_other_exception_is_a_bug_status_1(monkeypatch, capsys, bug):
    def broken(*args, **kwargs):
        raise bug
    monkeypatch.setattr(type(registry.chain("woodpile")), "predict", broken)
    assert cli.main(["predict", "woodpile", *GOOD]) == 1
    line = one_error_line(capsys.readouterr().err)
    assert line.startswith("nanoptera: internal error (a bug") and type(bug).__name__ in line
    assert "test_cli_errors.py" in line  # where it was raised


def test_hierarchy_is_not_value_error():
    """User errors are not ValueError, so a numpy ValueError (a bug) is never caught as one."""
    assert not issubclass(NanopteraError, ValueError)


@pytest.mark.parametrize("command", [
    ["simulate", "woodpile", *GOOD, "--sites", HUGE], ["lambda", "diatomic", "--terms", HUGE],
    ["antiresonance", "diatomic", "--delta", "5", "--eps", "0.5", "--eta-min", "0.1", "--eta-max", "0.4",
     "--points", HUGE], ["report", "--workers", HUGE]])
def test_huge_integer_names_its_option(capsys, command):
    option = command[-2].lstrip("-")
    assert cli.main(command) == 2
    line = one_error_line(capsys.readouterr().err)
    assert f"--{option}" in line and "401 characters" in line


@pytest.mark.parametrize("option,value", [("--alpha", "2"), ("--k", "3")])
def test_antiresonance_refuses_what_the_chain_does_not_take(capsys, option, value):
    argv = ["antiresonance", "diatomic", "--delta", "5", "--eps", "0.5", "--eta-min", "0.1", "--eta-max", "0.4"]
    assert cli.main(argv + [option, value]) == 2
    assert option.lstrip("-") in one_error_line(capsys.readouterr().err)


@pytest.mark.parametrize("path", ["", "{tmp}", "{tmp}/missing/profile.csv"])
def test_profile_path_refused_before_solving(monkeypatch, capsys, tmp_path, path):
    def solve(*args, **kwargs):
        raise AssertionError("solved before the path was checked")
    monkeypatch.setattr(type(registry.chain("woodpile")), "nanopteron", solve)
    argv = ["nanopteron", "woodpile", "--alpha", "1.5", "--delta", "5", "--eta", "0.2", "--speed", "1.82",
            "--profile", path.format(tmp=tmp_path)]
    assert cli.main(argv) == 2
    assert "--profile" in one_error_line(capsys.readouterr().err)


def test_build_folder_that_is_a_file_refused(monkeypatch, capsys, tmp_path):
    from nanoptera.reports.scenes import base
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setattr(base, "BUILD", blocker / "build")
    assert cli.main(["run", "woodpile-coefficients"]) == 2
    assert "build folder" in one_error_line(capsys.readouterr().err)


def command(*argv: str, **popen) -> subprocess.Popen:
    """The command in a process of its own, on the cache folder ``cache`` (default: this process's)."""
    cache = popen.pop("cache", None)
    env = os.environ | ({"NANOPTERA_CACHE": cache} if cache else {})
    return subprocess.Popen([sys.executable, "-m", "nanoptera", *argv], env=env, stderr=subprocess.PIPE,
                            text=True, **popen)


def test_stdout_full_is_one_line_status_1():
    with open("/dev/full", "w") as full:
        proc = command("predict", "woodpile", *GOOD, "--json", stdout=full)
        _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1
    assert "could not be written to stdout" in one_error_line(err)


def test_stdout_closed_is_one_line_status_1():
    proc = command("predict", "woodpile", *GOOD, "--json", stdout=subprocess.DEVNULL, preexec_fn=lambda: os.close(1))
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1 and "stdout is closed" in one_error_line(err)


@pytest.mark.parametrize("sig,status,word", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "terminated")])
def test_signal_during_a_run_is_one_line(tmp_path, sig, status, word):
    proc = command("simulate", "woodpile", *GOOD, "--t-final", "90000", "--no-cache", "--kernel", "numpy",
                   stdout=subprocess.DEVNULL, cache=str(tmp_path))
    time.sleep(3.0)  # past the imports: deriving or running
    proc.send_signal(sig)
    start = time.perf_counter()
    _, err = proc.communicate(timeout=30)
    assert time.perf_counter() - start < 2.0  # the signal stops it promptly
    assert proc.returncode == status, err
    assert one_error_line(err.replace("\r", "\n").splitlines()[-1]) == f"nanoptera: {word}"


@pytest.mark.parametrize("stop,status,word", [(KeyboardInterrupt, 130, "interrupted"),
                                              (Terminated, 143, "terminated")])
def test_signal_during_the_imports_is_the_same_line(monkeypatch, capsys, stop, status, word):
    """A signal while the command's modules are still being imported (the window before cli.main)."""
    import builtins
    real = builtins.__import__

    def interrupted(name, *args, **kwargs):
        if name == "cli" or name.endswith("reports.cli"):
            raise stop
        return real(name, *args, **kwargs)
    monkeypatch.delitem(sys.modules, "nanoptera.reports.cli")
    monkeypatch.setattr(builtins, "__import__", interrupted)
    handler = signal.getsignal(signal.SIGTERM)
    try:
        assert entry.main(["scenes"]) == status
    finally:
        signal.signal(signal.SIGTERM, handler)  # the command's handler is the command's, not this process's
    assert one_error_line(capsys.readouterr().err) == f"nanoptera: {word}"


@pytest.mark.parametrize("speed,says", [("1e6", "far above the long-wave sound speed"),
                                        ("0.5", "not above the chain's long-wave sound speed")])
def test_nanopteron_speed_out_of_reach_says_which_side(capsys, speed, says):
    argv = ["nanopteron", "woodpile", "--alpha", "2.5", "--delta", "10", "--eta", "0.06", "--speed", speed]
    assert cli.main(argv) == 2
    assert says in one_error_line(capsys.readouterr().err)


@pytest.mark.slow  # ~8 s: two short woodpile runs
def test_a_cache_that_cannot_be_written_still_serves_what_it_holds(monkeypatch, capsys, tmp_path):
    """A read-only cache holding the run asked for is read, not refused; a run it lacks is refused
    before computing (one line, exit 2)."""
    from nanoptera.derive import cache as derived
    from nanoptera.errors import CacheError
    from nanoptera.reports import cache
    derived.cache_dir().mkdir(parents=True, exist_ok=True)
    (tmp_path / "derived").symlink_to(derived.cache_dir(), target_is_directory=True)  # the derivations as they are
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    run = ["simulate", "woodpile", *GOOD, "--t-final", "400", "--sites", "512", "--json"]
    assert cli.main(run) == 0
    capsys.readouterr()

    def read_only(kind: str) -> None:
        raise CacheError(f"cache folder {tmp_path / kind} cannot be written (Read-only file system)")
    monkeypatch.setattr(cache, "check_writable", read_only)
    assert cli.main(run) == 0
    assert '"cached": true' in capsys.readouterr().out
    assert cli.main([*run[:-1], "--t-final", "500", "--json"]) == 2
    assert "cannot be written" in one_error_line(capsys.readouterr().err)


@pytest.mark.parametrize("command", [["nanopteron", "woodpile", "--alpha", "1.5", "--delta", "5", "--eta", "0.2",
                                      "--eps", "0.3"],
                                     pytest.param(["turning-point", "diatomic", "--delta", "5", "--eps", "0.5", "--eta",
                                                   "0.3"], marks=pytest.mark.slow)])  # ~10 s: the exact core continued
def test_commands_that_compute_at_eps_warn_of_the_assumptions(monkeypatch, capsys, command):
    """nanopteron (asked by eps) and turning-point state the asymptotics' failed assumptions as predict does."""
    chain = type(registry.chain(command[1]))
    monkeypatch.setattr(chain, "assumptions", lambda self, cfg: [f"assumption fails: a check at eps = {cfg.eps:g}"])
    assert cli.main(command) == 0
    assert "nanoptera: warning: assumption fails: a check at eps = " in capsys.readouterr().err
