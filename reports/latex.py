"""The LaTeX report: fragments for scenes (equations, figures, tables) and the document around them.

Equations are printed by SymPy (``sympy.latex``) from the derived objects and carry the paper's
equation label as their tag. The document (``templates/nanoptera.tex``) has one part per chain; it
uses only packages of Debian's texlive-latex-base and texlive-latex-recommended.
"""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import sympy as sp

from nanoptera.derive.steps import latex_text

TEMPLATE = Path(__file__).resolve().parent / "templates" / "nanoptera.tex"
escape = latex_text  # plain text for LaTeX (underscores in labels, percent signs, ...)


def plain_text(text: str) -> str:
    """:func:`escape` of ``text`` in ASCII (anything else as ``?``): an error message may hold
    characters the document's fonts do not have, and it must not break the build it is stated in."""
    return escape(text.encode("ascii", "replace").decode("ascii"))


def _items(items: list[tuple[str, str]]) -> str:
    body = "".join(f"\\item \\texttt{{{plain_text(subject)}}}: {plain_text(error)}\n" for subject, error in items)
    return f"{{\\scriptsize\\begin{{itemize}}\n{body}\\end{{itemize}}}}\n" if items else ""


def failure(title: str, what: str, items: list[tuple[str, str]]) -> str:
    """What could not be built, stated in its place: a section ``title`` and a sentence ``what``
    (plain text) and, for each ``(subject, error)``, the subject in typewriter (a run's parameters)
    and its error line."""
    return f"\\section{{{plain_text(title)}}}\n\\noindent\\textbf{{Not built.}} {plain_text(what)}\n" + _items(items)


def failed_runs(what: str, items: list[tuple[str, str]]) -> str:
    """Runs that failed in something built without them: a paragraph ``what`` and the runs, as in
    :func:`failure`."""
    return f"\\paragraph{{Failed runs.}} {plain_text(what)}\n" + _items(items)


def math(expr: sp.Basic) -> str:
    return sp.latex(expr)


def equation(label: str, text: str, body: str, key: str) -> str:
    """One derived step: its description, then the expression (LaTeX ``body``) tagged with the paper's
    label; wide expressions are scaled to the line width."""
    return (f"\\noindent {escape(text)}:\n\\begin{{equation}}\\tag{{{escape(label)}}}\\label{{{key}}}\n"
            f"\\fitline{{{body}}}\n\\end{{equation}}\n")


def equations(steps, prefix: str) -> str:
    """Printed derivation steps (derive.steps.PrintedStep), each an equation labelled ``prefix:i``."""
    return "".join(equation(s.label, s.text, s.latex, f"{prefix}:{i}") for i, s in enumerate(steps))


def figure(path: Path, caption: str, width: str = r"\textwidth") -> str:
    """A figure of the build folder (included by its name relative to the document)."""
    return (f"\\begin{{figure}}[htbp]\n\\centering\n\\includegraphics[width={width}]{{{path.name}}}\n"
            f"\\caption{{{caption}}}\n\\end{{figure}}\n")


def table(header: list[str], rows: list[list[str]], caption: str, spec: str | None = None) -> str:
    """A booktabs table; cells are LaTeX already (use :func:`escape` for plain text)."""
    spec = spec or "l" * len(header)
    lines = [" & ".join(header) + r" \\ \midrule"] + [" & ".join(r) + r" \\" for r in rows]
    return (f"\\begin{{table}}[htbp]\n\\centering\n\\caption{{{caption}}}\n\\small\n"
            f"\\begin{{tabular}}{{{spec}}}\n\\toprule\n" + "\n".join(lines) +
            "\n\\bottomrule\n\\end{tabular}\n\\end{table}\n")


def long_table(header: list[str], rows: list[list[str]], caption: str, spec: str | None = None) -> str:
    """A booktabs table that breaks across pages (longtable), its header repeated on each; cells are
    LaTeX already."""
    spec = spec or "l" * len(header)
    head = " & ".join(header) + r" \\ \midrule"
    return (f"{{\\scriptsize\\begin{{longtable}}{{{spec}}}\n\\caption{{{caption}}}\\\\\n\\toprule\n{head}\n"
            f"\\endfirsthead\n\\toprule\n{head}\n\\endhead\n"
            + "\n".join(" & ".join(r) + r" \\" for r in rows) + "\n\\bottomrule\n\\end{longtable}}\n")


def number(x: float | None, digits: int = 4) -> str:
    """A float in LaTeX math (mantissa and power of ten), or an en dash when there is none."""
    if x is None:
        return "--"
    text = f"{x:.{digits}g}"
    if "e" in text:
        mant, exp = text.split("e")
        return f"${mant}\\times 10^{{{int(exp)}}}$"
    return f"${text}$"


def render(parts: dict[str, str], provenance: str, title: str, findings: str = "") -> str:
    """The whole document: the template with its summary of findings, its parts and the record of
    how it was made."""
    body = "".join(f"\\part{{{escape(name)}}}\n{text}\n" for name, text in parts.items())
    return (TEMPLATE.read_text().replace("<<TITLE>>", escape(title)).replace("<<FINDINGS>>", findings)
            .replace("<<PARTS>>", body).replace("<<PROVENANCE>>", provenance))


def plain(text: str) -> str:
    """LaTeX text as plain text: math delimiters, braces and commands' backslashes dropped
    (``$\\eta \\le 0.2$, 5\\%`` -> ``eta le 0.2, 5%``), for the findings' Markdown."""
    text = text.replace("\\%", "%").replace("\\_", "_").replace("\\,", " ").replace("\\pm", "+-")
    text = re.sub(r"\\times 10\^\{(-?\d+)\}", r"e\1", text)  # number()'s power of ten
    text = re.sub(r"\\(textit|texttt|emph|mathrm)\{([^}]*)\}", r"\2", text)
    return " ".join(re.sub(r"\\([A-Za-z]+)", r"\1", text).replace("$", "").replace("{", "").replace("}", "").split())


ERROR = re.compile(r"^! |^LaTeX Error|Undefined control sequence", re.M)


def compile_pdf(tex: Path) -> tuple[Path | None, str]:
    """Compile with latexmk, else pdflatex (twice, for references); ``(pdf or None, message)``."""
    folder, name = tex.parent, tex.name
    if shutil.which("latexmk"):
        cmd = [["latexmk", "-pdf", "-interaction=nonstopmode", "-halt-on-error", name]]
    elif shutil.which("pdflatex"):
        cmd = [["pdflatex", "-interaction=nonstopmode", "-halt-on-error", name]] * 2
    else:
        return None, "no latexmk or pdflatex on PATH: wrote the .tex only (apt-get install latexmk texlive-latex-recommended)"
    for c in cmd:
        done = subprocess.run(c, cwd=folder, capture_output=True, text=True)
        if done.returncode != 0:
            return None, f"{c[0]} failed (status {done.returncode}); see {tex.with_suffix('.log')}"
    pdf = tex.with_suffix(".pdf")
    log = tex.with_suffix(".log").read_text(errors="replace")
    if ERROR.search(log):
        return pdf, f"compiled with {cmd[0][0]}, but {tex.with_suffix('.log')} reports errors"
    return pdf, f"compiled with {cmd[0][0]}: {pdf}"
