"""The command line's help: every subcommand states what it does and shows an example that parses,
and every option says what it is."""
from __future__ import annotations

import argparse
import shlex

import pytest

from nanoptera.reports import cli

PARSER = cli.build_parser()
SUBCOMMANDS = next(a for a in PARSER._actions if isinstance(a, argparse._SubParsersAction)).choices


@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_every_subcommand_has_a_summary_an_example_and_helped_options(name):
    sub = SUBCOMMANDS[name]
    assert sub.description and sub.epilog.startswith("example: nanoptera " + name)
    unhelped = [a.dest for a in sub._actions if not a.help]
    assert not unhelped
    args = PARSER.parse_args(shlex.split(cli.EXAMPLES[name])[1:])  # the example is a valid command line
    assert args.command == name
