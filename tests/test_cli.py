"""Command line: JSON output and bad-input handling (status 2, one line on stderr)."""
import json

import pytest

from reports.cli import main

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
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("nanoptera: error:") for line in err)
