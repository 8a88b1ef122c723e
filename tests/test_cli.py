"""Command line: JSON output and bad-input handling (status 2, one line on stderr)."""
import json

import pytest

from nanoptera.reports.cli import main

GOOD = ["--alpha", "1.5", "--delta", "5", "--eps", "0.3", "--eta", "0.2"]


def test_predict_json(capsys):
    assert main(["predict", "woodpile", *GOOD, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"c", "wavenumber", "exponent", "Lambda", "amplitude"} <= out.keys()
    assert isinstance(out["Lambda"], list) and len(out["Lambda"]) == 2  # complex as [re, im]


def test_two_sided_is_half(capsys):
    main(["predict", "woodpile", *GOOD, "--json"])
    one = json.loads(capsys.readouterr().out)["amplitude"]
    main(["predict", "woodpile", *GOOD, "--two-sided", "--json"])
    two = json.loads(capsys.readouterr().out)["amplitude"]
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
    assert "no compiled kernel" in err[-1]


DIA = ["--delta", "5", "--eps", "0.5", "--eta", "0.3"]


def test_predict_diatomic_json(capsys):
    assert main(["predict", "diatomic", *DIA, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"c", "Lambda_1m", "Lambda_scaled", "re_chi", "theta", "envelope", "amplitude"} <= out.keys()
    assert len(out["Lambda_1m"]) == 2
    assert abs(out["amplitude"]) <= out["envelope"]


def test_lambda_and_antiresonance_json(capsys):
    assert main(["lambda", "diatomic", "--terms", "100", "--json"]) == 0
    lam = json.loads(capsys.readouterr().out)
    assert {"value", "error_estimate", "terms"} <= lam.keys() and lam["terms"] == 100
    assert main(["antiresonance", "diatomic", "--delta", "5", "--eps", "0.5", "--eta-min", "0.15",
                 "--eta-max", "0.4", "--json"]) == 0
    pred = json.loads(capsys.readouterr().out)["predicted"]
    assert pred["derived"] and pred["paper_e_ortho0"]


@pytest.mark.parametrize("argv", [
    ["predict", "diatomic", "--delta", "5", "--eps", "0.5", "--eta", "0"],
    ["predict", "diatomic", "--alpha", "2", *DIA],
    ["antiresonance", "diatomic", "--delta", "5", "--eps", "0.5", "--eta-min", "0.4", "--eta-max", "0.2"],
    ["lambda", "diatomic", "--terms", "x"],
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
