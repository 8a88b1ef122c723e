"""The command line's help: every subcommand states what it does and shows an example that parses,
every option says what it is, and a model's parameters are options only where it has them."""
from __future__ import annotations

import argparse
import shlex

import pytest

from nanoptera.reports import cli

SUBCOMMANDS = sorted(cli.EXAMPLES)


def subcommand(argv: list[str]) -> argparse.ArgumentParser:
    """The subparser ``argv`` runs, built for the model it names."""
    parser = cli.build_parser(argv)
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[argv[0]]


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_every_subcommand_has_a_summary_an_example_and_helped_options(name):
    argv = shlex.split(cli.EXAMPLES[name])[1:]
    sub = subcommand(argv)
    assert sub.description and sub.epilog.startswith("example: nanoptera " + name)
    unhelped = [a.dest for a in sub._actions if not a.help]
    assert not unhelped
    args = cli.build_parser(argv).parse_args(argv)  # the example is a valid command line
    assert args.command == name


def options(argv: list[str]) -> set[str]:
    return {o for a in subcommand(argv)._actions for o in a.option_strings}


@pytest.mark.parametrize("model,has,lacks", [
    ("woodpile", {"--alpha", "--delta", "--k"}, set()),
    ("diatomic", {"--delta"}, {"--alpha", "--k"}),
    ("fput-diatomic", set(), {"--alpha", "--delta", "--k"}),
    ("toda-woodpile", {"--k"}, {"--alpha", "--delta"})])
def test_a_models_parameters_are_options_only_where_it_has_them(model, has, lacks):
    offered = options(["predict", model])
    assert has <= offered and not lacks & offered


def test_a_users_parameters_are_options_with_their_meaning(tmp_path):
    path = tmp_path / "cubic.toml"
    path.write_text('name = "cubic"\nfamily = "period-two"\nforce = "r + r**2 + b*r**3"\n'
                    '[parameters.b]\ndefault = 0.1\nrange = [0, 1]\nmeaning = "cubic stiffness"\n')
    sub = subcommand(["nanopteron", "--model", str(path)])
    (b,) = [a for a in sub._actions if "--b" in a.option_strings]
    assert "cubic stiffness" in b.help and "default 0.1" in b.help


def test_without_a_model_the_help_says_where_its_parameters_are():
    sub = subcommand(["predict"])
    assert "--alpha" not in {o for a in sub._actions for o in a.option_strings}
    assert "MODEL --help" in sub.epilog
