"""Printing a derivation: each step with the paper's equation label, as text or LaTeX."""
from __future__ import annotations

import argparse
from typing import Callable

import sympy as sp

Step = tuple[str, str, sp.Basic]


def print_steps(steps: Callable[[], list[Step]], prog: str, argv: list[str] | None = None) -> int:
    """Command-line entry of a derivation script (``python -m nanoptera.derive.CHAIN [--latex]``)."""
    parser = argparse.ArgumentParser(prog=prog)
    parser.add_argument("--latex", action="store_true", help="print LaTeX instead of plain text")
    args = parser.parse_args(argv)
    for step in steps():
        print(format_step(step, args.latex))
    return 0


def format_step(step: Step, latex: bool) -> str:
    """``(label) text:`` and the expression, indented, as text or LaTeX."""
    label, text, expr = step
    return f"({label}) {text}:\n    {sp.latex(expr) if latex else sp.sstr(expr)}"
