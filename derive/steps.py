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
    """A derivation step printed: its paper label, what it is, the expression as text (``plain``,
    :func:`plain`) and as LaTeX."""

    label: str
    text: str
    plain: str
    latex: str


def printed(steps: list[Step]) -> tuple[PrintedStep, ...]:
    """Each step's expression printed both ways: as text (:func:`plain`) and as LaTeX."""
    import sympy as sp

    return tuple(PrintedStep(label, text, plain(expr), sp.latex(expr)) for label, text, expr in steps)


def plain(expr: sp.Basic) -> str:
    """``expr`` as a formula is written in text: ``lhs = rhs`` for an equation, ``^`` for a power, a
    function's derivative in one variable by primes (``W''(z)``, ``W^(4)(z)``) and in several by
    subscripts (``u_tt(n, t)``), any other derivative as ``d^2/dx^2 (...)``."""
    return _plain_printer().doprint(expr).replace("**", "^")


def _plain_printer():
    """SymPy's string printer with :func:`plain`'s equations and derivatives."""
    from sympy.core.function import AppliedUndef
    from sympy.printing.str import StrPrinter

    class Plain(StrPrinter):
        def _print_Equality(self, eq) -> str:
            return f"{self._print(eq.lhs)} = {self._print(eq.rhs)}"

        def _print_Derivative(self, d) -> str:
            counts = [(str(x), int(n)) for x, n in d.variable_count]
            f = d.expr
            if isinstance(f, AppliedUndef) and len(f.args) == 1:
                order = counts[0][1]
                return f"{f.func.__name__}{chr(39) * order if order <= 3 else f'^({order})'}({self._print(f.args[0])})"
            if isinstance(f, AppliedUndef):
                names = [x for x, n in counts for _ in range(n)]
                sub = "".join(names) if all(len(x) == 1 for x in names) else "(" + ",".join(names) + ")"
                return f"{f.func.__name__}_{sub}({', '.join(self._print(a) for a in f.args)})"
            order = sum(n for _, n in counts)
            over = " ".join(f"d{x}^{n}" if n > 1 else f"d{x}" for x, n in counts)
            return f"d{f'^{order}' if order > 1 else ''}/{over} ({self._print(f)})"

    return Plain()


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
