"""Command line: JSON output and bad-input handling (status 2, one line on stderr)."""
import json

import pytest

from nanoptera.numerics import compiled
from nanoptera.reports.cli import main

GOOD = ["--alpha", "1.5", "--delta", "5", "--eps", "0.3", "--eta", "0.2"]


def test_predict_json(capsys):
    assert main(["predict", "woodpile", *GOOD, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"speed", "wavenumber", "exponent", "Lambda", "amplitude_v"} <= out.keys()
    assert isinstance(out["Lambda"], list) and len(out["Lambda"]) == 2  # complex as [re, im]


def test_two_sided_is_half(capsys):
    main(["predict", "woodpile", *GOOD, "--json"])
    one = json.loads(capsys.readouterr().out)["amplitude_v"]
    main(["predict", "woodpile", *GOOD, "--two-sided", "--json"])
    two = json.loads(capsys.readouterr().out)["amplitude_v"]
    # half the one-sided amplitude (text below e:woodpile_sn); the same double halved: 1e-14 is round-off
    assert two == pytest.approx(one / 2, rel=1e-14)


@pytest.mark.parametrize("flag,value", [
    ("--alpha", "1"), ("--alpha", "0.5"), ("--delta", "0"), ("--delta", "-1"), ("--eps", "0"),
    ("--eta", "-0.1"), ("--k", "0"), ("--eta", "abc"), ("--eps", "nan"), ("--delta", "inf"),
])
def test_bad_input_one_line_status_2(capsys, flag, value):
    args = dict(zip(GOOD[::2], GOOD[1::2]))
    args[flag] = value
    argv = ["predict", "woodpile"] + [x for kv in args.items() for x in kv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert flag.lstrip("-") in err


def test_simulate_bad_input(capsys):
    assert main(["simulate", "woodpile", *GOOD, "--sites", "12"]) == 2
    assert main(["simulate", "woodpile", *GOOD, "--t-final", "10"]) == 2
    assert main(["simulate", "woodpile", *GOOD, "--integrator", "resonator", "--kernel", "compiled"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(line.startswith("nanoptera: error:") for line in err)
    # refused either way, for the first reason numerics.compiled.unsupported finds: with numba, the
    # scheme; without it (the 'fast' extra not installed), numba itself
    assert ("no compiled kernel" if compiled.available() else "numba is not installed") in err[-1]


DIA = ["--delta", "5", "--eps", "0.5", "--eta", "0.3"]


def test_predict_diatomic_json(capsys):
    assert main(["predict", "diatomic", *DIA, "--json", "--no-settled"]) == 0  # its settled wave: the slow tier's scenes
    out = json.loads(capsys.readouterr().out)
    assert {"speed", "Lambda_1m", "Lambda_scaled", "re_chi", "theta", "envelope", "amplitude_v", "signed_amplitude"} <= out.keys()
    assert len(out["Lambda_1m"]) == 2
    assert out["amplitude_v"] == abs(out["signed_amplitude"]) <= out["envelope"]


@pytest.mark.slow  # ~10 s of CPU (~30 s under load): the diatomic exact core in double and long double
def test_turning_point_json(capsys):
    """The diatomic core's turning point in strict JSON (the numbers: tests/test_turning_points.py)."""
    assert main(["turning-point", "diatomic", *DIA, "--json"]) == 0
    out = strict_json(capsys.readouterr().out)
    assert {"location", "chi0", "Lambda", "beta", "zero_spacing", "asymptotic_amplitude"} <= out.keys()
    assert out["beta"] == -1.7 and out["location"][1] > 0


def test_lambda_and_antiresonance_json(capsys):
    assert main(["lambda", "diatomic", "--terms", "100", "--json"]) == 0
    lam = json.loads(capsys.readouterr().out)
    assert {"value", "error_estimate", "terms"} <= lam.keys() and lam["terms"] == 100
    assert main(["antiresonance", "diatomic", "--delta", "5", "--eps", "0.5", "--eta-min", "0.15",
                 "--eta-max", "0.4", "--method", "condition", "--json"]) == 0
    pred = json.loads(capsys.readouterr().out)["condition"]
    assert pred["derived"] and pred["paper_e_ortho0"]


def test_lambda_warns_where_more_terms_are_less_accurate(capsys, monkeypatch):
    """Past the terms the extrapolation's working precision holds, more terms give a larger error
    estimate than the default's: said as a warning naming both estimates, not where fewer terms
    are asked or the estimate falls (the estimates stand in for derive's, cached or not)."""
    from nanoptera.derive import numeric
    from nanoptera.derive.generate import LambdaEstimate

    errors = {100: 9e-15, 200: 2e-21, 800: 8e-12}
    monkeypatch.setattr(numeric, "diatomic_lambda", lambda terms=200: LambdaEstimate(38.4, errors[terms], terms, []))
    said = {}
    for terms in (100, 200, 800):
        assert main(["lambda", "diatomic", "--terms", str(terms), "--json"]) == 0
        said[terms] = json.loads(capsys.readouterr().out)["warnings"]
    assert said[100] == said[200] == []
    (warning,) = said[800]
    assert "8e-12" in warning and "2e-21" in warning and "--terms 200" in warning


@pytest.mark.parametrize("argv", [
    ["predict", "diatomic", "--delta", "5", "--eps", "0.5", "--eta", "0"],
    ["predict", "diatomic", "--alpha", "2", *DIA],
    ["antiresonance", "diatomic", "--delta", "5", "--eps", "0.5", "--eta-min", "0.4", "--eta-max", "0.2"],
    ["lambda", "diatomic", "--terms", "x"],
    ["turning-point", "diatomic", *DIA, "--k", "2"],
    ["turning-point", "woodpile", *GOOD],
    ["simulate", "diatomic", *DIA, "--sites", "1025"],
])
def test_diatomic_bad_input(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("extra", [
    ["--target", "0"], ["--target", "-1e-2"], ["--target", "x"], ["--target", "1.5"],
    ["--target", "1e-2", "--integrator", "dop853"],
    ["--precision", "longdouble", "--integrator", "rk45"],
    ["--precision", "quad"],
    ["--dt-per-period", "1"],  # below any scheme's stability limit
])
def test_planned_and_precision_bad_input(capsys, extra):
    assert main(["simulate", "woodpile", *GOOD, *extra]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


# ---- hardening against adversarial input (each refused before anything is computed) ----------------

from types import SimpleNamespace  # noqa: E402

import numpy as np  # noqa: E402

from nanoptera.reports import cli, commands, output  # noqa: E402
from nanoptera.reports.adapter import Chain  # noqa: E402
from nanoptera.reports.results import contact_warnings  # noqa: E402
from nanoptera.reports.diatomic import Diatomic  # noqa: E402
from nanoptera.reports.woodpile import Woodpile  # noqa: E402


def strict_json(text: str) -> dict:
    """RFC 8259: NaN and Infinity are not JSON."""
    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")
    return json.loads(text, parse_constant=refuse)


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("nanoptera: error: ") and "Traceback" not in err, err
    return lines[0]


@pytest.fixture
def no_computing(monkeypatch):
    """Fail if a prediction or a run starts: a refusal must come before."""
    def boom(*args, **kwargs):
        raise AssertionError("computed before refusing")
    for cls in (Woodpile, Diatomic):
        monkeypatch.setattr(cls, "predict", boom)
    monkeypatch.setattr(Chain, "measure", boom)
    monkeypatch.setattr(Chain, "turning_points", boom)


def _with(argv: list[str], flag: str, value: str) -> list[str]:
    out = list(argv)
    if flag in out:
        out[out.index(flag) + 1] = value
    else:
        out += [flag, value]
    return out


@pytest.mark.parametrize("command,chain,base,flag", [
    *[(cmd, "woodpile", GOOD, f) for cmd in ("predict", "simulate")
      for f in ("--alpha", "--delta", "--eps", "--eta", "--k")],
    *[(cmd, "diatomic", DIA, f) for cmd in ("predict", "simulate", "turning-point") for f in ("--delta", "--eps", "--eta")],
    ("simulate", "woodpile", GOOD, "--t-final"), ("simulate", "woodpile", GOOD, "--t-max"),
    ("simulate", "diatomic", DIA, "--t-final"),
])
def test_huge_values_refused_naming_the_limit(capsys, no_computing, command, chain, base, flag):
    assert main(_with([command, chain, *base], flag, "1e308")) == 2
    line = one_error_line(capsys)
    assert flag.lstrip("-") in line and ("<=" in line or "at most" in line)


def test_tiny_and_edge_parameters_refused(capsys, no_computing):
    for flag, value in [("--delta", "1e-300"), ("--eps", "5e-324"), ("--alpha", "10.5"), ("--k", "1e13")]:
        assert main(_with(["predict", "woodpile", *GOOD], flag, value)) == 2
        assert flag.lstrip("-") in one_error_line(capsys)


@pytest.mark.parametrize("argv,names", [
    (["simulate", "woodpile", *GOOD, "--t-final", "1e12"], "t-final"),
    (["simulate", "woodpile", *GOOD, "--sites", "1000000000"], "sites"),
    (["lambda", "diatomic", "--terms", "100000000"], "terms"),
    # within each option's own limit, but together too much work (steps x cells over MAX_CELL_STEPS)
    (["simulate", "woodpile", *GOOD, "--sites", "16384", "--t-final", "1e5"], "cell-steps"),
    (["simulate", "woodpile", *GOOD, "--dt-per-period", "1e9"], "--dt-per-period"),
])
def test_work_bounded_before_starting(capsys, no_computing, argv, names):
    assert main(argv) == 2
    line = one_error_line(capsys)
    assert names in line


def test_memory_bounded_before_starting(capsys, no_computing, monkeypatch):
    monkeypatch.setattr(commands, "memory_limit", lambda: 2.0**20)  # a machine of 1 MiB
    assert main(["simulate", "woodpile", *GOOD]) == 2
    assert "GiB" in one_error_line(capsys)


@pytest.mark.parametrize("argv", [
    ["simulate", "woodpile", *GOOD],  # the paper's run, extended up to t_max
    ["simulate", "diatomic", "--delta", "15", "--eps", "0.4", "--eta", "0.17", "--target", "1e-2"],  # the report's
    ["simulate", "woodpile", *GOOD, "--sites", "2048", "--target", "1e-3"],  # largest planned runs
])
def test_bounds_leave_the_reports_runs(argv, monkeypatch):
    """The report's runs pass the work and memory bounds (no refusal), and the bound is what decides:
    the same run under a work limit just below its own estimate is refused by it."""
    monkeypatch.setattr(commands, "memory_limit", lambda: 16.0 * 2**30)  # they fit a 16 GiB machine
    args = cli.build_parser(argv).parse_args(argv)
    from nanoptera.errors import ParameterError
    from nanoptera.reports import registry
    ch = registry.chain(args.chain)
    cfg = commands.simulation(ch, args)  # no refusal
    assert (cfg.chain, cfg.eta, cfg.target) == (args.chain, args.eta, args.target)  # the run asked for
    monkeypatch.setattr(commands, "MAX_CELL_STEPS", 0.99 * ch.footprint(cfg)[0].cell_steps)
    with pytest.raises(ParameterError, match="cell-steps"):
        commands.simulation(ch, args)


def test_strict_json_non_finite_null_with_reason(capsys):
    output.emit(output.Answer("simulate", {"change": float("nan"), "amplitude_v": np.float64(np.inf),
                                     "Lambda": complex(0.0, -np.inf), "settled": {"plan": [1.0, -np.inf]}, "speed": 2.5,
                                     "warnings": ["from the run"]}), True)
    cap = capsys.readouterr()
    out = strict_json(cap.out)
    assert out["change"] is None and out["amplitude_v"] is None and out["Lambda"] == [0.0, None]
    assert out["settled"]["plan"] == [1.0, None] and out["speed"] == 2.5
    assert "change: not finite (run too short for the 3/4 comparison)" in out["warnings"]
    assert out["warnings"][0] == "from the run" and len(out["warnings"]) == 5
    assert len(cap.err.strip().splitlines()) == 5  # one stderr line per warning


@pytest.mark.slow  # ~55 s: two diatomic runs, the second extended, and their measured checks (the first
# alone, even without the light response, still ~45 s under load: no fast variant)
def test_short_run_change_null_and_not_steady(capsys):
    # t = 100 on the diatomic chain: the 3/4 cut (t = 75) has no samples after the settle fraction and
    # the band-pass's last 40 time units, so its amplitude, and the change against it, are NaN
    argv = ["simulate", "diatomic", *DIA[:4], "--eta", "0.4", "--sites", "384", "--t-final", "100", "--no-cache", "--json"]
    assert main([*argv, "--t-max", "100"]) == 0
    out = strict_json(capsys.readouterr().out)
    assert out["change"] is None and not out["steady"] and not out["converged"]
    assert any(w.startswith("change: not finite (run too short") for w in out["warnings"])
    # with room to extend, a NaN change is not steady: the run is extended until it is measured
    assert main(argv) == 0
    out = strict_json(capsys.readouterr().out)
    assert out["t_run"] > 100 and out["change"] is not None


@pytest.mark.parametrize("chain,base,flag,value,assumption", [
    ("woodpile", GOOD, "--eps", "3", "eps small"),
    ("woodpile", GOOD, "--eta", "1.5", "eta small"),
    ("woodpile", GOOD, "--alpha", "1.0000001", "alpha > 1"),
    ("woodpile", GOOD, "--delta", "1e-12", "double precision"),
    ("diatomic", DIA, "--eps", "1.5", "eps small"),
    ("diatomic", DIA, "--eta", "1.2", "eta small"),
])
def test_failed_assumptions_warned(capsys, chain, base, flag, value, assumption):
    assert main(_with(["predict", chain, *base, "--json"], flag, value)) == 0
    cap = capsys.readouterr()
    out = strict_json(cap.out)
    assert any(assumption in w for w in out["warnings"]), out["warnings"]
    lines = cap.err.strip().splitlines()
    assert len(lines) == len(out["warnings"]) and all(line.startswith("nanoptera: warning: ") for line in lines)


# the woodpile's with its settled wave (the README's launch); the diatomic's settled wave (seconds of
# solves) is the slow tier's (its settled scene)
@pytest.mark.parametrize("chain,base", [("woodpile", GOOD), ("diatomic", DIA + ["--no-settled"])])
def test_paper_parameters_warn_nothing(capsys, chain, base):
    assert main(["predict", chain, *base, "--json"]) == 0
    cap = capsys.readouterr()
    assert strict_json(cap.out)["warnings"] == [] and cap.err == ""


def test_ctrl_c_one_line_status_130(capsys, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(Woodpile, "predict", interrupted)
    assert main(["predict", "woodpile", *GOOD]) == 130
    err = capsys.readouterr().err
    assert err.strip() == "nanoptera: interrupted"


def test_small_domain_refused_before_simulating(capsys, no_computing):
    assert main(["simulate", "woodpile", *GOOD, "--sites", "256"]) == 2
    line = one_error_line(capsys)
    assert "sites = 256" in line and "at least 288" in line and "eps = 0.3" in line


def test_no_crossing_names_the_parameters(capsys, no_computing):
    assert main(["simulate", "woodpile", *GOOD, "--k", "1e12"]) == 2
    line = one_error_line(capsys)
    assert "does not cross" in line and "k = 1e+12" in line and "eta = 0.2" in line


def test_contacts_opened_warned():
    cfg = SimpleNamespace(lattice=lambda: SimpleNamespace(opening=5.0))  # a contact that opens at delta = 5
    closed = SimpleNamespace(cfg=cfg, record=SimpleNamespace(strain=np.array([-3.0, 1.0]), max_strain=4.0))
    assert contact_warnings(closed) == []
    opened = SimpleNamespace(cfg=cfg, record=SimpleNamespace(strain=np.array([-3.0, 6.0, 1.0]), max_strain=65.0))
    (warning,) = contact_warnings(opened)
    assert "contacts opened" in warning and "13 delta" in warning and "1 still open" in warning


def test_contacts_opened_in_a_run(capsys):
    # eps = 3: the leading order's peak strain is ~11 delta; the pulse breaks up and bonds stretch past delta
    assert main(["simulate", "woodpile", *_with(GOOD, "--eps", "3"), "--sites", "320", "--t-final", "100",
                 "--t-max", "100", "--no-cache", "--json"]) == 0
    out = strict_json(capsys.readouterr().out)
    assert any(w.startswith("contacts opened") for w in out["warnings"])
    assert any("eps small" in w for w in out["warnings"])


def test_plain_output_is_the_headline_and_says_what_json_adds(capsys):
    """Without --json a command prints its headline keys (reports.output.HEADLINE), in the answer's
    order, and how many more keys --json has; --json has them all."""
    argv = ["nanopteron", "woodpile", "--alpha", "1.5", "--delta", "5", "--eta", "0.2", "--speed", "1.82106"]
    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    keys = [line.split(":")[0].strip() for line in lines[:-1]]
    assert set(keys) <= set(output.HEADLINE["nanopteron"]) | {"warnings"} and "amplitude_v" in keys
    assert main(argv + ["--json"]) == 0
    everything = json.loads(capsys.readouterr().out)
    assert lines[-1].strip() == f"({len(everything) - len(keys)} more with --json)"
    assert [k for k in everything if k in keys] == keys
