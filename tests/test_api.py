"""The Python API (nanoptera.reports.api): the same answers as the command line, as objects."""
from __future__ import annotations

import json

import pytest

import nanoptera
from nanoptera.errors import NanopteraError, ParameterError
from nanoptera.reports.cli import main


def cli_json(argv: list[str], capsys) -> dict:
    assert main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def timeless(out: dict) -> dict:
    """An answer without its wall-clock time, the one value two computations of it do not share."""
    return {k: v for k, v in out.items() if k != "wall_s"}


def test_a_question_answers_what_the_command_prints(capsys):
    """``model(...).predict(...)``'s to_dict() is ``nanoptera predict ... --json``, key for key and
    value for value; its attributes read the same values."""
    wood = nanoptera.model("woodpile", alpha=1.5, delta=5.0, k=1.0)
    answer = wood.predict(0.2, eps=0.3, core="exact")
    printed = cli_json(["predict", "woodpile", "--alpha", "1.5", "--delta", "5", "--k", "1", "--eta", "0.2",
                        "--eps", "0.3", "--core", "exact"], capsys)
    assert answer.to_dict() == printed
    assert answer.amplitude_v == printed["amplitude_v"] and answer.speed_from.startswith("c_eps(eps = 0.3)")
    assert "amplitude_v=" in repr(answer) and repr(answer).startswith("<predict:")


def test_a_model_object_and_a_law_parameter(capsys):
    """A :class:`~nanoptera.derive.lattice.Model` object answers as its shipped name does; a law's own
    parameter goes in as the command line's option of its name."""
    from nanoptera.derive.models import model

    by_name = nanoptera.model("toda-woodpile", k=1.0).nanopteron(0.2, speed=1.02)
    by_object = nanoptera.model(model("toda-woodpile"), k=1.0).nanopteron(0.2, speed=1.02)
    assert by_object.amplitude_v == by_name.amplitude_v and by_name.speed_from == "given"
    cubic = nanoptera.model("fput-diatomic", eta=0.3)
    assert timeless(cubic.nanopteron(speed=1.42).to_dict()) == timeless(cli_json(
        ["nanopteron", "fput-diatomic", "--eta", "0.3", "--speed", "1.42"], capsys))


def test_bad_input_is_the_packages_error_with_the_commands_line():
    """The API raises what the command line turns into its one line and exit 2."""
    wood = nanoptera.model("woodpile", alpha=1.5, delta=5.0)
    with pytest.raises(ParameterError, match="eps must be > 0"):
        wood.predict(0.2, eps=-1.0)
    with pytest.raises(NanopteraError, match="unknown model"):
        nanoptera.model("no-such-chain").nanopteron(0.2, speed=1.0)
    with pytest.raises(ParameterError, match="--gamma"):  # an option only where the model has the parameter
        nanoptera.model("woodpile", alpha=1.5, delta=5.0, gamma=2.0).nanopteron(0.2, speed=1.9)


def test_the_derivation_is_its_printed_steps():
    steps = nanoptera.model("woodpile").derivation()
    assert steps and all(s.label and s.plain and s.latex for s in steps)


@pytest.mark.slow  # a converged simulation: ~10 s from an empty cache
def test_one_wave_three_answers():
    """A run launched at eps, the solver and the exact-core prediction at the run's measured speed
    answer for one wave: each names it, and their tails agree within what each states."""
    wood = nanoptera.model("woodpile", alpha=1.5, delta=5.0, k=1.0)
    run = wood.simulate(0.2, eps=0.3, target=1e-2)
    wave = wood.nanopteron(0.2, speed=run.speed)
    exact = wood.predict(0.2, speed=run.speed, core="exact")
    assert run.converged and run.speed < wood.predict(0.2, eps=0.3, core="exact").speed  # the pulse settles lower
    assert wave.speed_from == exact.speed_from == "given" and wave.speed == exact.speed == run.speed
    # the run's stated error (its relative error budget) and the solver's spread across its domains
    assert abs(wave.raw_amplitude_v / run.raw_amplitude_v - 1) < run.error + wave.spread
    # the exact core is leading order in the mass ratio: the report measures it within 10% of the solver
    assert abs(exact.amplitude_v / wave.amplitude_v - 1) < 0.1 + exact.truncation_error / exact.amplitude_v
    settled = wood.nanopteron(0.2, eps=0.3, settled=True).settled
    drop = settled.launch_speed - run.speed
    # the radiation takes energy the balance keeps, so the run settles at or below the prediction (to
    # its speed's standard error); that energy is second order in the radiation: 1% of the speed's drop
    assert -3 * run.speed_stderr <= settled.speed - run.speed < 0.01 * drop
    assert abs(settled.raw_amplitude_v / run.raw_amplitude_v - 1) < 0.1  # the tail's exp. sensitivity x 1% of the drop
