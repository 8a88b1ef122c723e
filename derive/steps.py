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
    for label, text, expr in steps():
        body = sp.latex(expr) if args.latex else sp.sstr(expr)
        print(f"({label}) {text}:\n    {body}")
    return 0
