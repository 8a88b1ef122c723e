"""``nanoptera derive``: as text, formulas written as in a paper's text (no SymPy constructors); with
``--latex``, a fragment that compiles, each step labelled, its text escaped."""
from __future__ import annotations

import shutil
import subprocess

import pytest

from nanoptera.derive.steps import PrintedStep, latex_fragment, latex_text, plain
from nanoptera.reports.cli import main


def test_the_plain_form_writes_equations_powers_and_derivatives_as_text():
    import sympy as sp

    n, t, z, x, a = sp.symbols("n t z x alpha")
    u, W = sp.Function("u"), sp.Function("W")
    assert plain(sp.Eq(u(n, t).diff(t, 2), (1 - u(n, t)) ** a)) == "u_tt(n, t) = (1 - u(n, t))^alpha"
    assert plain(sp.Eq(W(z).diff(z) * W(z).diff(z, 2) - W(z).diff(z, 4), 0)) == "W'(z)*W''(z) - W^(4)(z) = 0"
    assert plain(sp.Derivative(x * sp.sin(x), x, 2)) == "d^2/dx^2 (x*sin(x))"


def test_the_printed_derivation_has_no_sympy_constructor(capsys):
    assert main(["derive", "woodpile"]) == 0  # the README's (the diatomic's is the slow tier's report)
    out = capsys.readouterr().out
    assert "Eq(" not in out and "Derivative(" not in out and "**" not in out


def test_text_is_escaped_for_latex():
    assert latex_text("chi'^2 of T_1 -> 0 & 50% {x}") == r"chi'\textasciicircum{}2 of T\_1 -\textgreater{} 0 \& 50\% \{x\}"


def test_each_step_is_one_labelled_align():
    steps = (PrintedStep("e:a", "first", "x", "x"), PrintedStep("e:b", "second", "y = 1", "y = 1"))
    fragment = latex_fragment(steps, "cubic")
    assert fragment.count(r"\begin{align}") == 2 == fragment.count(r"\end{align}")
    assert r"\label{cubic:1}" in fragment and r"\label{cubic:2}" in fragment and "(e:b) second:" in fragment


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="no pdflatex (Debian: texlive-latex-base)")
def test_the_printed_fragment_compiles(capsys, tmp_path):
    assert main(["derive", "woodpile", "--latex"]) == 0
    (tmp_path / "steps.tex").write_text(capsys.readouterr().out)
    (tmp_path / "doc.tex").write_text("\\documentclass{article}\n\\usepackage{amsmath}\n\\begin{document}\n"
                                      "\\input{steps}\n\\end{document}\n")
    done = subprocess.run(["pdflatex", "-halt-on-error", "-interaction=nonstopmode", "doc.tex"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-2000:]
    assert (tmp_path / "doc.pdf").exists()
