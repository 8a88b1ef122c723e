"""The paper's printed formulas and values, as printed, keyed by the paper's labels.

Each entry is what Deng, Lustri & Porter (``shared/paper/nanoptera-woodpile-diatomic.tex``) print at
one ``\\label`` (or next to it, which ``where`` says), transcribed into SymPy in the derivation's
notation with no derivation step applied: the reference the tests and the report's coefficient
tables hold the derivation to (``paper.printed("1:Lambda")``, ``paper.entry("e:leading", "c_eps")``).
No computation in ``nanoptera.derive``, ``numerics`` or ``reports`` may import it (a result that used
it would be compared with itself), and it lives outside ``derive/`` so that no cache key
(``derive.cache.code_version``, ``reports.cache.SOURCES``) hashes it: correcting a transcription
leaves every generated function and cached simulation valid. An equation printed ``lhs = rhs`` is
stored as ``lhs - rhs``; the symbols' meanings are in their comments below.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import sympy as sp

from .derive.models import alpha, c, delta, eps, eta, k, xi  # c: the paper's c_epsilon; xi: co-moving

# The rest of the notation, declared as the derivation declares it (SymPy symbols are equal when
# their names and assumptions are; tests/test_paper.py checks each against the derivation's), so
# that this module imports nothing of the derivation but its model symbols.
xb, jj = sp.Symbol("xibar"), sp.Symbol("j", integer=True, positive=True)  # inner variable, series order
vhat, a, chi = sp.Function("vhat"), sp.Function("a"), sp.Function("chi")  # inner v, woodpile v_j, singulant
tau = sp.Symbol("tau", positive=True)  # xi - xi_{1-} (diatomic local forms); positive: principal powers
rho = sp.Symbol("rho", positive=True)  # |chi| (e:optimal_result)
Re_chi, Theta = sp.symbols("R Theta", real=True)  # Re(chi_{1-}), Im(chi_{1-} - chi_{1+}) on the real axis
Lambda_scaled = sp.Symbol("Lambda_scaled", positive=True)  # c^2 Lambda_{1-} / delta^(3/2)
Lambda_1m = sp.Symbol("Lambda_1-")  # the diatomic prefactor at xi_1- (e:V)

R_bead = sp.Symbol("R", positive=True)  # bead radius, kept in the woodpile's long-wave step; spacing 2R = 1
omega = sp.Symbol("omega", nonnegative=True)  # (e:optimal_result): omega in [0, 1) makes N_opt an integer
K = sp.Symbol("K", integer=True)  # (e:ortho)


@dataclass(frozen=True)
class Printed:
    """One printed quantity: ``label`` the paper's ``\\label`` it sits at, ``name`` which quantity of
    that equation, ``expr`` the transcription (SymPy, or a number or tuple for printed values),
    ``where`` ``"equation"`` or where next to the label it is printed, ``note`` how it was
    transcribed where that is more than typing it."""

    label: str
    name: str
    expr: Any
    where: str = "equation"
    note: str = ""

    def cite(self) -> str:
        return f"({self.label})" if self.where == "equation" else f"{self.where} ({self.label})"


def _woodpile() -> list[Printed]:
    u0 = -delta * eps / (alpha - 1) * sp.tanh(eps * xi)
    c0 = 2 * R_bead * sp.sqrt(alpha * delta ** (alpha - 1))
    Lam = -sp.I * delta * sp.sqrt(k) / ((alpha - 1) * c)
    amplitude = (2 * delta * sp.pi * sp.sqrt(k) / ((alpha - 1) * eta * c)
                 * sp.exp(-sp.pi * sp.sqrt(k) / (2 * c * eps * eta)))
    one_side = delta * sp.pi * sp.sqrt(k) / ((alpha - 1) * c * eta) * sp.exp(
        -sp.I * sp.sqrt(k) * (xi - sp.I * sp.pi / (2 * eps)) / (c * eta))
    return [
        Printed("1:u0", "u0", u0, note="the O(eps^(3/2)) remainder dropped"),
        Printed("1:v0", "v0", u0, note="v_0 = u_0 (1:leading)"),
        Printed("1:u00", "c_eps", delta ** ((alpha - 1) / 2) * sp.sqrt(alpha)
                + sp.sqrt(alpha) / 6 * eps**2 * delta ** ((alpha - 1) / 2), "display below"),
        Printed("1:kdv", "c0", c0, "display above", "c_0 = 2R sqrt(alpha delta^(alpha-1))"),
        Printed("1:kdv", "gamma", c0 * R_bead**2 / 6, "display above"),
        Printed("1:kdv", "sigma", 2 * (alpha - 1) * c0**2 * R_bead / delta, "display above"),
        Printed("1:u0loc", "xi_0+", sp.I * sp.pi / (2 * eps), "text above", "xi_{N+-} = +-i(2N+1)pi/(2 eps), N = 0"),
        Printed("1:u0loc", "residue", -delta / (alpha - 1), note="v_0 ~ residue / (xi - xi_{0+})"),
        Printed("2:ansatz", "beta_gap", 2, "text below", "beta_2 = beta_1 + 2"),
        Printed("2:singulant", "slope", sp.I * sp.sqrt(k) / c, "text above",
                "c^2 chi'^2 = -k, chi' = +-i sqrt(k)/c; the + sign, kept for xi_{0+}"),
        Printed("2:singulant", "chi", sp.I * sp.sqrt(k) * (xi - sp.I * sp.pi / (2 * eps)) / c,
                note="the + sign, kept for xi_{0+} (Re chi > 0)"),
        Printed("2:singulant", "beta2", 1, "text below"),
        Printed("1:Lambda", "Lambda_+", Lam),
        Printed("recur", "v_1", 2 * delta * c**2 / (k * (alpha - 1))),
        Printed("recur", "recurrence", (2 * jj + 2) * (2 * jj + 1) * c**2 * a(jj) + k * a(jj + 1),
                note="(2j+2)(2j+1) c^2 v_j = -k v_{j+1} as lhs - rhs, v_j written a(j)"),
        Printed("series_app", "v_j", delta / (alpha - 1) * (-1) ** (jj + 1) * (c**2 / k) ** jj * sp.gamma(2 * jj + 1)),
        Printed("A:Lambda", "factor", (sp.I * sp.sqrt(k) / c) ** (2 * jj + 1) / sp.gamma(2 * jj + 1),
                note="Lambda_+ = lim_j v_j * factor"),
        Printed("A:Lambda", "Lambda_+", Lam),
        Printed("e:optimal_result", "N_opt", rho / (2 * eta) + omega, note="|chi| written rho"),
        Printed("this3", "jump", sp.I * sp.pi * Lam / eta, "display below",
                "[A]_-^+ = i pi Lambda / eta, Lambda = Lambda_+ of (1:Lambda)"),
        Printed("this4", "far_field", one_side + sp.conjugate(one_side),
                note="'+ c.c.' written as sp.conjugate; xi real"),
        Printed("e:woodpile_sn", "amplitude", amplitude),
        Printed("e:woodpile_sn", "exponent", sp.pi * sp.sqrt(k) / (2 * c * eps * eta), note="Re(chi)/eta"),
        Printed("e:woodpile_sn", "wavenumber", sp.sqrt(k) / (c * eta), note="of cos(xi sqrt(k) / (c eta))"),
        Printed("e:woodpile_sn", "R_N", amplitude * sp.cos(xi * sp.sqrt(k) / (c * eta))),
        Printed("e:woodpile_sn", "two_sided", amplitude / 2, "text below",
                "a symmetric two-sided nanopteron: half the one-sided amplitude"),
        Printed("f:numerics", "parameters", {"alpha": 1.5, "delta": 5.0, "eps": 0.3, "eta": 0.4}, "caption",
                "k is not stated"),
        Printed("F:Woodpile", "grid", {"alpha": (1.5, 2.0, 2.5), "delta": (5.0, 7.5, 10.0, 15.0),
                                       "eps": (0.2, 0.25, 0.3)}, "caption and text"),
        Printed("e:window", "sites", 2**10, "text above", "the domain's M = 2^10 particles"),
    ]


def _diatomic() -> list[Printed]:
    u0 = -4 * delta * eps * sp.tanh(eps * xi / 2)
    w = delta + (u0.subs(xi, xi - 1) - u0.subs(xi, xi + 1)) / 2  # the bracket of (e:chisquare), (e:chiint)
    envelope = (4 * sp.pi * sp.sqrt(c) * Lambda_1m / (3 ** sp.Rational(1, 4) * delta ** sp.Rational(1, 8)
                                                      * eta ** sp.Rational(3, 2)) * sp.exp(-Re_chi / eta))
    wb = 4 * delta / xb
    return [
        Printed("e:leading", "u0", u0, note="the O(eps^(3/2)) remainder dropped"),
        Printed("e:leading", "v0", (u0.subs(xi, xi + 1) + u0.subs(xi, xi - 1)) / 2),
        Printed("e:leading", "c_eps", delta ** sp.Rational(1, 4) * sp.sqrt(3)
                + delta ** sp.Rational(1, 4) * eps**2 / (2 * sp.sqrt(3)), "display below"),
        Printed("e:xi", "xi_1-", sp.I * sp.pi / eps - 1, note="xi_{N+-} = (2N-1) pi i / eps +- 1, N = 1"),
        Printed("e:xi", "xi_1+", sp.I * sp.pi / eps + 1, note="N = 1"),
        Printed("e:v0sing", "residue", -4 * delta, note="v_0 ~ -4 delta / (xi - xi_{N+-})"),
        Printed("e:lateorder1", "beta_gap", 2, "text below", "beta_1 = beta_2 - 2"),
        Printed("e:chisquare", "equation", c**2 * chi(xi).diff(xi) ** 2 + 3 * sp.sqrt(w),
                note="c^2 chi'^2 = -3 (...)^(1/2) as lhs - rhs, u_0 of (e:leading)"),
        Printed("e:chiint", "integrand", sp.sqrt(3) * sp.I / c * w ** sp.Rational(1, 4),
                note="the + sign (Re chi > 0 for xi_{1-}); integration variable s written xi"),
        Printed("e:chiloc", "local_square", -6 * sp.sqrt(delta) * tau ** sp.Rational(-1, 2),
                note="c^2 chi'^2 near xi_{1-}, tau = xi - xi_{1-}"),
        Printed("e:chiloc1", "local_slope", sp.sqrt(6) * delta ** sp.Rational(1, 4) * sp.I / c * tau ** sp.Rational(-1, 4),
                note="the + sign the paper keeps"),
        Printed("e:chiloc2", "local_singulant",
                4 * sp.sqrt(6) * delta ** sp.Rational(1, 4) * sp.I / (3 * c) * tau ** sp.Rational(3, 4)),
        Printed("e:V", "V", Lambda_1m / sp.sqrt(chi(xi).diff(xi))),
        Printed("e:v_outer", "beta2", sp.Rational(3, 2), "text below", "from 3 beta_2 / 4 - 1/8 = 1"),
        Printed("e:UVinner", "scale_exponent", sp.Rational(4, 3), note="xi - xi_{1-} = eta^(4/3) xi_bar"),
        Printed("e:innerequation", "equation",
                -8 * delta / xb**3 + vhat(xb).diff(xb, 2) - ((wb - vhat(xb)) ** sp.Rational(3, 2)
                                                             - (wb + vhat(xb)) ** sp.Rational(3, 2)) / c**2,
                note="lhs - rhs; the paper's v_hat(xi) on the right read as v_hat(xi_bar)"),
        Printed("e:Lambda", "factor", sp.I ** (2 * jj + 2) * 2 ** (5 * jj + 4) * delta ** (jj / 2 + sp.Rational(1, 2))
                / (3 ** (jj + sp.Rational(1, 2)) * c ** (2 * jj + 2) * sp.gamma(2 * jj + sp.Rational(3, 2))),
                note="Lambda_{1-} = lim_j a_j * factor"),
        Printed("e:Lambda", "value", sp.Float("38.41", 4), "display below",
                "c^2 Lambda_{1-} / delta^(3/2) ~ 38.41 (also in the text below e:v_outer)"),
        Printed("app:local1", "ratio", sp.I, "display at the end", "Lambda_{1+} = i Lambda_{1-}"),
        Printed("e:diatomic_oscillation", "far_slope", sp.I * sp.sqrt(3) * delta ** sp.Rational(1, 4) / c, "text above",
                "chi'_{1+-} ~ i sqrt(3) delta^(1/4) / c as xi -> -oo"),
        Printed("e:diatomic_oscillation", "offset", sp.pi / 4, note="cos(Im(chi_1- - chi_1+)/(2 eta) + pi/4)"),
        Printed("e:diatomicamp", "envelope", envelope, note="without the cosine; Re(chi_{1-}) written R"),
        Printed("e:diatomicamp", "amplitude", envelope * sp.cos(Theta / (2 * eta) + sp.pi / 4),
                note="Im(chi_1- - chi_1+) written Theta"),
        Printed("e:ortho0", "offset", sp.pi / 4),
        Printed("e:ortho", "K_shift", sp.Rational(1, 4), note="2 pi eta (K + 1/4) = (sqrt(3) i / c) int ..."),
        Printed("F:Diatomic", "antiresonances", (0.32, 0.25, 0.22, 0.19), "text below",
                "eta where the simulated tails vanish, every panel"),
        Printed("F:Diatomic", "predicted", (0.32, 0.22), "text below", "those (e:ortho) predicts"),
    ]


PRINTED: dict[tuple[str, str], Printed] = {(p.label, p.name): p for p in _woodpile() + _diatomic()}


def entry(label: str, name: str | None = None) -> Printed:
    """The entry at ``label``; ``name`` may be left out where the label holds one quantity."""
    if name is not None:
        try:
            return PRINTED[label, name]
        except KeyError:
            raise KeyError(f"nothing named {name!r} printed at {label!r}") from None
    at_label = [p for (lab, _), p in PRINTED.items() if lab == label]
    if not at_label:
        raise KeyError(f"nothing printed at {label!r}")
    if len(at_label) > 1:
        raise KeyError(f"{label!r} holds {[p.name for p in at_label]}: name one")
    return at_label[0]


def printed(label: str, name: str | None = None) -> Any:
    """The printed expression (or value) at ``label``: :attr:`Printed.expr` of :func:`entry`."""
    return entry(label, name).expr


def at(label: str) -> dict[str, Any]:
    """Every quantity printed at ``label``, by name."""
    return {p.name: p.expr for (lab, _), p in PRINTED.items() if lab == label}
