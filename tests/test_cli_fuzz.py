"""Fuzz of the command line (hypothesis): every numeric option of every command that takes one
(``predict`` with ``--core kdv`` and ``--core exact``, ``simulate``, ``nanopteron``, ``lambda``,
``turning-point``, ``antiresonance``) on each chain that has it, drawn from valid values, edges (0,
negatives, 1e308, NaN, inf, the limits) and strings.
Whatever is drawn, the command ends with exit status 0 and strict JSON (RFC 8259: no NaN, no
Infinity) or with exit status 2 and exactly one line on stderr; never a traceback, never a hang.

Kept fast: ``main`` is called in-process; a simulation whose options are all valid is a tiny one
(320-384 sites, t = 50-100, not extended past it: ``--t-max``), and the bound on work is lowered
to a few of those (``MAX_CELL_STEPS``), so that any drawn value that asks for more is refused by
the same check that refuses a run too long for the real bound, before it starts.
"""
from __future__ import annotations

import json
import signal

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, example, given, settings, strategies as st  # noqa: E402

from nanoptera.reports import cli, commands  # noqa: E402

EDGES = ["0", "-0", "-1", "-2.5", "1e308", "-1e308", "1e-308", "5e-324", "nan", "NaN", "inf", "-inf", "Infinity",
         "1e12", "1e-12", "1.0000000001", "10", "3", "1", "abc", "", " ", "1,5", "0x10", "1e", "--json"]
ANY = st.one_of(st.sampled_from(EDGES), st.floats(allow_nan=True, allow_infinity=True).map(repr),
                st.integers(-10**30, 10**30).map(str), st.text(max_size=6))

# per option, what a valid, tiny run takes (None: the option left out)
PREDICT = {"woodpile": {"alpha": ["1.5", "2.5"], "delta": ["5", "3"], "eps": ["0.3", "0.5"], "eta": ["0.2", "0.4"],
                        "k": [None, "1", "2"]},
           "diatomic": {"delta": ["5", "10"], "eps": ["0.4", "0.5"], "eta": ["0.3", "0.45"]}}
SIMULATE = {"woodpile": PREDICT["woodpile"] | {"eps": ["0.4", "0.5"], "k": [None, "1"], "sites": ["320", "384"],
                                               "t-final": ["50", "60"], "t-max": ["50", "60"],
                                               "dt-per-period": [None, "20"], "target": [None]},
            "diatomic": PREDICT["diatomic"] | {"eps": ["0.5"], "eta": ["0.4"], "sites": ["384"], "t-final": ["100"],
                                               "t-max": ["100"], "dt-per-period": [None, "20"], "target": [None]}}
NANOPTERON = {"woodpile": {"alpha": ["2.5"], "delta": ["10"], "eta": ["0.06", "0.1"], "k": [None, "1"],
                           "eps": ["0.25"], "speed": [None]},
              "diatomic": {"delta": ["5"], "eta": ["0.3", "0.35"], "eps": [None], "speed": ["2.58"]}}
# the diatomic chain's own commands (the woodpile has none of them): cheap valid values
LAMBDA = {"diatomic": {"terms": ["20", "40"]}}
TURNING_POINT = {"diatomic": {"delta": ["5"], "eps": ["0.5"], "eta": ["0.3"]}}
ANTIRESONANCE = {"diatomic": {"delta": ["5"], "eps": ["0.5"], "eta-min": ["0.18", "0.2"],
                              "eta-max": ["0.45", "0.4"], "points": [None], "refine": [None],
                              "method": ["condition"]}}  # the condition's zeros: the solver's scan is tested apart
OPTIONS = {"predict": PREDICT, "exact": PREDICT, "simulate": SIMULATE, "nanopteron": NANOPTERON, "lambda": LAMBDA,
           "turning-point": TURNING_POINT, "antiresonance": ANTIRESONANCE}
TINY_WORK = 3e6  # cell-steps: a few of the tiny runs above (each ~1e6); anything more is refused up front
HANG_S = 60  # an example still running after this long has hung


class Hang(BaseException):
    """Raised by the alarm: not an Exception, so nothing in the command line catches it."""


def _alarm(signum, frame):
    raise Hang(f"no answer within {HANG_S} s")


@st.composite
def argv(draw, command: str) -> list[str]:
    """One command line: each option valid, except a few drawn from anything (or left out)."""
    chain = draw(st.sampled_from(sorted(OPTIONS[command])))
    options = OPTIONS[command][chain]
    wild = draw(st.sets(st.sampled_from(sorted(options)), max_size=3))
    args = ["predict", chain, "--core", "exact"] if command == "exact" else [command, chain]
    for name in draw(st.permutations(sorted(options))):
        value = draw(st.one_of(st.none(), ANY) if name in wild else st.sampled_from(options[name]))
        if value is not None:
            args += [f"--{name}", value]
    if command == "simulate":
        args += ["--kernel", "numpy", "--no-cache"]  # no numba compile in an example; nothing written to the cache
    if command == "exact":  # each correction switched off or not; --two-sided refused
        args += draw(st.sampled_from([[], ["--without", "loaded-speed"], ["--without", "matched-wavenumber"],
                                      ["--two-sided"]]))
        if chain == "diatomic":  # its light response costs seconds a point; the input checks are the same
            args += ["--without", "outer"]
    if command in ("predict", "exact", "nanopteron"):  # the c_eps wave alone: the settled wave's solves are test_settled's
        args += ["--no-settled"]
    return args + draw(st.sampled_from([["--json"], ["--json", "--two-sided"]] if command == "predict" else [["--json"]]))


def strict_json(text: str) -> dict:
    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")
    return json.loads(text, parse_constant=refuse)


def check(args: list[str], capsys) -> None:
    capsys.readouterr()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_S)
    try:
        status = cli.main(args)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    out, err = capsys.readouterr()
    hypothesis.event(f"exit {status}" + ("" if status == 0 else ": " + err.split(":")[2].strip()[:40]))
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    if status == 0:
        result = strict_json(out)
        assert isinstance(result["warnings"], list)
        assert all(line.startswith("nanoptera: warning: ") for line in lines), lines
        assert len(lines) == len(result["warnings"])
    else:
        assert status == 2, (status, err)
        assert len(lines) == 1 and lines[0].startswith("nanoptera: error: "), lines
        assert out == ""


# no deadlines: an example's time includes building the derived functions it reads on a cold cache
# (seconds of SymPy, more on a loaded machine), and speed is the bench's to measure; what the fuzz holds
# is the one-line, status-2 contract
FUZZ = dict(database=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@pytest.mark.slow  # ~11 s: 300 examples
@settings(max_examples=300, deadline=None, **FUZZ)
@given(args=argv("predict"))
def test_predict_fuzz(args, capsys):
    check(args, capsys)


# the default tier's share of the same strategy and checks: 30 examples (~1 s)
@settings(max_examples=30, deadline=None, **FUZZ)
@given(args=argv("predict"))
def test_predict_fuzz_few(args, capsys):
    check(args, capsys)


@pytest.mark.slow  # ~13 s: 40 examples, some of them exact-core predictions
@settings(max_examples=40, deadline=None, **FUZZ)
@given(args=argv("exact"))
# a precompression at its limit: the optical branch is not real between its samples (round-off)
@example(args=["predict", "woodpile", "--core", "exact", "--alpha", "2.5", "--eps", "0.3", "--eta", "0.2",
               "--delta", "1e12", "--json"])
def test_predict_exact_core_fuzz(args, capsys, small_solver):
    check(args, capsys)


# the default tier's share of the same strategy and checks: 8 examples
@settings(max_examples=8, deadline=None, **FUZZ)
@given(args=argv("exact"))
def test_predict_exact_core_fuzz_few(args, capsys, small_solver):
    check(args, capsys)


@pytest.fixture
def tiny_work(monkeypatch):
    monkeypatch.setattr(commands, "MAX_CELL_STEPS", TINY_WORK)


SOLVER_POINTS = 3000  # the solver's unknowns: 3x the valid examples' (~940 for the woodpile at eta 0.06)


@pytest.fixture
def small_solver(monkeypatch):
    """The solver's work bound (numerics.nanopteron.MAX_POINTS) lowered as the runs' is: a drawn value
    that asks for a larger wave (a large precompression gives a tail of small wavenumber, thousands of
    unknowns and a dense LU of minutes) is refused by the check that refuses one too large for the
    real bound."""
    from nanoptera.numerics import nanopteron

    monkeypatch.setattr(nanopteron, "MAX_POINTS", SOLVER_POINTS)


# no deadline: a valid run computes its solver and exact-core checks on a cache of the test's own
# (without_light_response), up to ~45 s the first time. No fast share: one valid example is a run and
# its checks; test_cli.py's refusals (test_huge_values_refused_naming_the_limit, ...) hold the
# same one-line, status-2 contract for ``simulate`` on fixed bad input in the default tier.
@pytest.mark.slow  # ~85 s: 100 examples, some of them runs
@settings(max_examples=100, deadline=None, **FUZZ)
@given(args=argv("simulate"))
def test_simulate_fuzz(args, capsys, tiny_work, without_light_response):
    check(args, capsys)


@pytest.mark.slow  # ~12 s: 60 examples, many of them solves
@settings(max_examples=60, deadline=None, **FUZZ)
@given(args=argv("nanopteron"))
def test_nanopteron_fuzz(args, capsys, small_solver):
    check(args, capsys)


# the default tier's share of the same strategy and checks: 8 examples (~2 s)
@settings(max_examples=8, deadline=None, **FUZZ)
@given(args=argv("nanopteron"))
def test_nanopteron_fuzz_few(args, capsys, small_solver):
    check(args, capsys)


@pytest.mark.slow  # ~60 s: a few examples of each of the diatomic chain's own commands, some computed (a turning point ~10 s)
@pytest.mark.parametrize("command,examples", [("lambda", 20), ("turning-point", 4), ("antiresonance", 8)])
def test_the_chains_own_commands_fuzz(command, examples, capsys):
    @settings(max_examples=examples, deadline=None, **FUZZ)
    @given(args=argv(command))
    def fuzz(args):
        check(args, capsys)
    fuzz()

