"""Printing a derivation: each step with the paper's equation label, as text or LaTeX; a printed
derivation (:class:`PrintedStep`) is what the disk cache keeps, so that printing it again needs no SymPy."""
from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

if TYPE_CHECKING:
    import sympy as sp

Step = tuple[str, str, "sp.Basic"]


def print_steps(steps: Callable[[], list[Step]], prog: str, argv: list[str] | None = None) -> int:
    """Command-line entry of a derivation script (``python -m nanoptera.derive.CHAIN [--latex]``)."""
    parser = argparse.ArgumentParser(prog=prog)
    parser.add_argument("--latex", action="store_true", help="print LaTeX instead of plain text")
    args = parser.parse_args(argv)
    for step in steps():
        print(format_step(step, args.latex))
    return 0


@dataclass(frozen=True)
class PrintedStep:
    """A derivation step printed: its paper label, what it is, the expression as SymPy prints it
    (``plain``) and as LaTeX."""

    label: str
    text: str
    plain: str
    latex: str


def printed(steps: list[Step]) -> tuple[PrintedStep, ...]:
    """Each step's expression printed both ways."""
    import sympy as sp

    return tuple(PrintedStep(label, text, sp.sstr(expr), sp.latex(expr)) for label, text, expr in steps)


def format_step(step: Step | PrintedStep, latex: bool) -> str:
    """``(label) text:`` and the expression, indented, as text or LaTeX."""
    if not isinstance(step, PrintedStep):
        (step,) = printed([step])
    return f"({step.label}) {step.text}:\n    {step.latex if latex else step.plain}"


LATEX_SPECIALS = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
                  "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
                  "<": r"\textless{}", ">": r"\textgreater{}", "|": r"\textbar{}"}


def latex_text(text: str) -> str:
    """``text`` as LaTeX text mode prints it (its special characters escaped): the derivation's
    fragment and the report (:func:`nanoptera.reports.latex.escape`) alike."""
    return "".join(LATEX_SPECIALS.get(ch, ch) for ch in text)


def latex_fragment(steps: tuple[PrintedStep, ...], name: str) -> str:
    """The derivation as a LaTeX fragment for a document with amsmath: each step's paper label and
    what it is, then its expression in an ``align`` environment labelled ``name:N`` (N from 1)."""
    out = [f"% the {latex_text(name)} derivation, printed by nanoptera; needs \\usepackage{{amsmath}}"]
    for i, step in enumerate(steps, 1):
        out += [f"\\noindent ({latex_text(step.label)}) {latex_text(step.text)}:",
                "\\begin{align}", f"  {step.latex} \\label{{{name}:{i}}}", "\\end{align}"]
    return "\n".join(out)
