"""nanoptera.paper, the paper's printed formulas: every label is the paper's, its notation is the
derivation's, and nothing that computes imports it (only the report's coefficient tables do)."""
import ast
import re
from pathlib import Path

import pytest
import sympy as sp

from nanoptera import paper

ROOT = Path(__file__).resolve().parent.parent
TEX = next((p for p in (ROOT / "shared" / "paper" / "nanoptera-woodpile-diatomic.tex",
                        ROOT.parent / "shared" / "paper" / "nanoptera-woodpile-diatomic.tex") if p.exists()), None)


@pytest.mark.skipif(TEX is None, reason="the paper's .tex is not in this checkout")
def test_every_label_is_a_label_of_the_paper():
    labels = set(re.findall(r"\\label\{([^}]*)\}", TEX.read_text()))
    assert {p.label for p in paper.PRINTED.values()} <= labels


def test_notation_is_the_derivations():
    from nanoptera.derive import diatomic, inner, late_order, singulant, stokes
    assert (paper.xb, paper.jj, paper.vhat, paper.a) == (inner.xb, inner.jj, inner.vhat, inner.a)
    assert (paper.chi, paper.rho, paper.tau) == (late_order.chi, stokes.rho, singulant.tau)
    assert (paper.Re_chi, paper.Theta, paper.Lambda_scaled) == (diatomic.R, diatomic.Theta, diatomic.Lam)
    assert paper.Theta == singulant.Theta
    assert paper.Lambda_1m in diatomic.derive().prefactor.free_symbols


def test_lookup():
    assert paper.printed("1:Lambda") == paper.printed("1:Lambda", "Lambda_+")
    assert paper.entry("e:leading", "c_eps").cite() == "display below (e:leading)"
    assert paper.entry("e:chiloc2").cite() == "(e:chiloc2)"
    assert set(paper.at("e:woodpile_sn")) == {"amplitude", "exponent", "wavenumber", "R_N", "two_sided"}
    with pytest.raises(KeyError, match="name one"):
        paper.printed("e:leading")
    with pytest.raises(KeyError, match="nothing printed"):
        paper.printed("e:nowhere")
    assert all(isinstance(p.expr, (sp.Basic, int, tuple, dict)) for p in paper.PRINTED.values())


def imports_paper(node: ast.AST) -> bool:
    """``import nanoptera.paper``, ``from nanoptera import paper``, ``from ...paper import x`` and the like
    (no other module of the package is called paper)."""
    if isinstance(node, ast.Import):
        return any(a.name.split(".")[:2] == ["nanoptera", "paper"] for a in node.names)
    if isinstance(node, ast.ImportFrom):
        return (node.module or "").split(".")[-1] == "paper" or any(a.name == "paper" for a in node.names)
    return False


def test_only_the_coefficient_tables_import_it():
    """A derived or simulated result that used the printed formulas would be compared with itself."""
    allowed = {ROOT / "reports" / "scenes" / p for p in ("base.py", "diatomic.py")}  # tables; printed values
    users = {path for pkg in ("derive", "numerics", "reports") for path in (ROOT / pkg).rglob("*.py")
             if any(imports_paper(node) for node in ast.walk(ast.parse(path.read_text())))}
    assert users <= allowed
