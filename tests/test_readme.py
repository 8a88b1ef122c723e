"""The README's examples run: each ``console`` block's commands, their shown lines found in their
output in order (a shown line is a real one; the output has more), and each ``python`` block."""
from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from nanoptera.reports.cli import main

README = Path(__file__).resolve().parent.parent / "README.md"
TEXT = README.read_text()


def blocks(kind: str) -> list[str]:
    return re.findall(rf"```{kind}\n(.*?)```", TEXT, flags=re.S)


def examples() -> list[tuple[str, list[str]]]:
    """``(command, shown lines)`` for every ``$ nanoptera ...`` line of the console blocks."""
    out = []
    for block in blocks("console"):
        for chunk in block.split("$ ")[1:]:
            command, *shown = chunk.rstrip("\n").split("\n")
            out.append((command, shown))
    return out


def subsequence(shown: list[str], printed: list[str]) -> bool:
    lines = iter(printed)
    return all(any(line == want for line in lines) for want in shown)


# a planned simulation takes seconds of stepping: the slow tier's
@pytest.mark.parametrize("command, shown", [pytest.param(c, s, marks=pytest.mark.slow) if " simulate " in c
                                            else (c, s) for c, s in examples()], ids=lambda v: str(v)[:60])
def test_a_console_example_prints_what_the_readme_shows(command, shown, capsys):
    argv = shlex.split(command)
    assert argv[0] == "nanoptera"
    assert main(argv[1:]) == 0
    printed = [line.rstrip() for line in capsys.readouterr().out.splitlines()]
    assert shown and subsequence([line.rstrip() for line in shown], printed), "\n".join(printed)


@pytest.mark.parametrize("source", blocks("python"))
def test_a_python_example_runs(source, capsys):
    exec(compile(source, str(README), "exec"), {})


def test_the_readme_is_a_short_guide():
    """Under 200 lines, install, the Python API and the quickstart in the first 60 (issue: a newcomer's
    guide), and no commit hash."""
    lines = TEXT.splitlines()
    head = "\n".join(lines[:60])
    assert len(lines) < 200
    assert "pip install" in head and "nanoptera.model(" in head and "## Quickstart" in head
    assert not re.search(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b", TEXT)  # hex with a letter and a digit
