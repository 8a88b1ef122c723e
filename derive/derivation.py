"""Any model's derivation, generated from its lattice equations: the steps every chain of a family
shares, in the paper's order (s:woodLO/s:leading to e:chisquare/e:V), with the type of each nearest
singularity found from the expressions, not assumed.

1. The lattice equations of the model's family and force law (1:gov1-1:gov2, e:diatomic1-e:diatomic2).
2. ``eta -> 0``: the light displacement (1:leading, e:diatomic22) and the effective heavy chain
   (1:woodpile12, e:diatomic12); its long-wave (KdV) balance, ``c_0^2``, the ``sech^2`` solitary wave,
   ``u_0``, ``v_0`` and ``c_eps`` (1:longwave-1:u00, e:leading).
3. The nearest complex singularities of ``v_0`` and their Laurent order (1:u0loc, e:xi, e:v0sing).
4. The order-``eta^{2j}`` recursion, the late-order ansatz's dominant balance ``beta_2 - beta_1``, the
   singulant equation and its ``chi'^2`` with its local behaviour at each singularity (a pole, a
   branch point or an essential singularity: what the inner problem there must resolve), the
   prefactor equation and ``V = Lambda / sqrt(chi')`` (2:ansatz, 2:singulant, e:chisquare, e:V).
   At each singularity where the singulant is a power, for a period-two model: the inner equation
   from the dominant balance (app:local1, e:innerequation) and, where it is linear (a law growing as
   ``r^2``, the FPUT law), its series and Lambda in closed form (e:v_inner, e:Lambda).
5. The exact travelling-wave equations the nanopteron solver solves (``derive.travelling_wave``).

The paper's chains go further (``derive.woodpile``, ``derive.diatomic``: the Hertz law's nonlinear
inner problem, the Stokes jump and the far field); these steps are the common trunk, for any model.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import late_order, leading_order, travelling_wave
from .lattice import ChainModel, Model
from .method import SharedSteps, shared_steps
from .models import model as find
from .singularities import Singularity
from .symbols import xi

s = sp.Symbol("s")
# the leading order's steps labelled with both chains' equations (1:... the woodpile's, e:... the diatomic's)
LABELS = {"heavy": "1:gov1, e:diatomic1", "light": "1:gov2, e:diatomic2", "leading": "1:leading, e:diatomic22",
          "effective": "1:woodpile12, e:diatomic12", "longwave": "1:longwave", "kdv": "1:kdv",
          "soliton": "e:kdv_soliton", "u0": "1:u0, e:leading", "v0": "1:v0, e:leading", "c_eps": "1:u00, e:leading"}


@dataclass(frozen=True)
class LocalBehaviour:
    """How an expression behaves at a point ``xi_s``: ``kind`` is ``"regular"``, ``"pole"`` (``power``
    a negative integer), ``"branch point"`` (``power`` not an integer) or ``"essential"`` (an
    exponential of a pole; ``power`` None); ``expr ~ coefficient (xi - xi_s)^power``."""

    kind: str
    power: sp.Expr | None
    coefficient: sp.Expr | None

    def describe(self) -> sp.Basic:
        """A printable summary: ``coefficient * (xi - xi_s)^power``, or the kind alone."""
        if self.power is None:
            return sp.Symbol(f"\\text{{{self.kind} singularity}}")
        return self.coefficient * sp.Pow(xi - sp.Symbol("xi_s"), self.power, evaluate=False)


def _local(expr: sp.Expr, location: sp.Expr) -> sp.Expr:
    """``expr`` at ``xi = location + s``, each ``tanh`` argument expanded so SymPy sees its pole."""
    return expr.subs(xi, location + s).replace(sp.tanh, lambda a: sp.tanh(sp.expand(a)))


def local_behaviour(expr: sp.Expr, location: sp.Expr) -> LocalBehaviour:
    """The leading behaviour of ``expr`` as ``xi -> location`` (:class:`LocalBehaviour`)."""
    local = _local(expr, location)
    for e in local.atoms(sp.exp):
        _, power = sp.simplify(e.args[0]).as_leading_term(s).as_coeff_exponent(s)
        if power < 0:
            return LocalBehaviour("essential", None, None)
    coefficient, power = _leading_power(local)
    if coefficient.has(s) or coefficient == 0:  # the series left a term it could not split: simplified first
        coefficient, power = _leading_power(sp.simplify(local))
    kind = "regular" if power >= 0 and power.is_integer else "pole" if power.is_integer else "branch point"
    return LocalBehaviour(kind, power, sp.simplify(coefficient))


def _leading_power(local: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """``(coefficient, power)`` of the leading term of ``local`` in ``s`` (SymPy's leading-term
    analysis, which expands what cancels by series), ``s`` taken along one ray so that powers of it
    split off."""
    radial = sp.Symbol("rho", positive=True)
    leading = local.as_leading_term(s).subs(s, radial)
    coefficient, power = sp.expand_power_base(sp.powdenest(leading, force=True), force=True).as_coeff_exponent(radial)
    return coefficient.subs(radial, s), power


@dataclass(frozen=True, eq=False)  # hashed by identity: one per model and process (derive), its steps memoised
class ModelDerivation:
    """The shared steps of a model (:class:`~.method.SharedSteps`) and what they say at its
    singularities: ``slope_squared`` is ``chi'^2`` from the singulant equation (e:chisquare, its
    first root), ``profile_at`` and ``slope_at`` the local behaviour of ``v_0`` and of ``chi'^2`` at
    each singularity (by label), ``prefactor`` ``V`` from the prefactor equation (e:V);
    ``linear_light``: the family's light equation is linear (the resonator family's)."""

    model: ChainModel
    shared: SharedSteps
    slope_squared: sp.Expr
    profile_at: dict[str, LocalBehaviour]
    slope_at: dict[str, LocalBehaviour]
    prefactor: sp.Expr
    linear_light: bool = False

    def beta(self, label: str) -> sp.Expr | None:
        """The late-order exponent ``beta_2`` at the singularity ``label`` (below 1:Lambda, e:v_outer):
        with ``chi'^2 ~ (xi - xi_s)^a`` the singulant goes as ``(xi - xi_s)^p``, ``p = a/2 + 1``, and
        ``V = Lambda / sqrt(chi')`` as ``(xi - xi_s)^(-a/4)``; consistency with ``v_0``'s pole of order
        ``m`` gives ``p beta_2 + a/4 = m``. None where the singulant is not a power there: ``chi'^2``
        not algebraic (an essential singularity), or ``a <= -2`` (``chi`` logarithmic or worse)."""
        slope, profile = self.slope_at[label], self.profile_at[label]
        if slope.power is None or profile.kind != "pole" or not slope.power > -2:
            return None
        a = slope.power
        return late_order.beta_from_local_behaviour(a / 2 + 1, -a / 4, -profile.power)

    @lru_cache(maxsize=None)
    def inner_equation(self, label: str) -> tuple[sp.Expr, sp.Expr]:
        """The inner equation at the singularity ``label`` of a period-two model from the dominant balance
        (app:local1, e:innerequation): ``(q, equation)``, ``xi - xi_s = eta^q xi_bar``; ArithmeticError
        where no balance exists."""
        from .inner.diatomic import diatomic_inner_equation

        sing = next(x for x in self.shared.singularities if x.label == label)
        return diatomic_inner_equation(self.model, self.shared.leading, sing)

    @lru_cache(maxsize=None)
    def linear_inner(self, label: str):
        """The inner problem at ``label`` where its equation is linear in ``v_hat`` (e:v_inner, e:Lambda;
        :class:`.inner.linear.LinearInnerProblem`); ArithmeticError, saying why, where there is none. Its
        late-order exponent must be the outer terms' (a RuntimeError, a derivation's bug, where not)."""
        from .inner.linear import is_linear, linear_inner_problem

        _, equation = self.inner_equation(label)
        if not is_linear(sp.expand(equation.doit())):
            raise ArithmeticError("the inner equation is nonlinear (of such laws, the Hertz law's is solved)")
        inner = linear_inner_problem(equation)
        if inner.beta != self.beta(label):
            raise RuntimeError(f"the inner series at {label} matches beta = {inner.beta}, "
                               f"the outer terms {self.beta(label)}")
        return inner

    def inner_steps(self, label: str) -> list[tuple[str, str, sp.Basic]]:
        """The inner problem at the singularity ``label`` of a period-two model (app:local1): its inner
        equation from the dominant balance (e:innerequation) and, where that is linear in ``v_hat``,
        Lambda in closed form (e:v_inner, e:Lambda; :meth:`linear_inner`). Nothing for a family whose
        inner problem is not this one."""
        if self.linear_light:  # the resonator family's inner problem is its light equation's (derive.woodpile)
            return []
        not_derived = lambda why: [("e:Lambda", f"Lambda at {label}", sp.Symbol(f"\\text{{not derived: {why}}}"))]
        try:
            q, equation = self.inner_equation(label)
        except ArithmeticError as exc:
            return not_derived(str(exc))
        out = [("app:local1, e:innerequation", f"inner equation at {label} (xi - xi_s = eta^{sp.latex(q)} xi_bar)",
                sp.Eq(equation, 0))]
        try:
            inner = self.linear_inner(label)
        except ArithmeticError as exc:
            return out + not_derived(str(exc))
        return out + [("e:chiloc1", f"chi ~ K (xi - xi_s)^({inner.p}) at {label}, from the inner equation linearised",
                       sp.Eq(sp.Symbol("K^2"), inner.singulant_squared)),
                      ("e:v_inner", f"inner series coefficients a_j at {label}",
                       sp.Eq(sp.Symbol("a_j"), inner.coefficients)),
                      ("e:Lambda", f"Lambda at {label} (K the principal root of K^2)",
                       sp.Eq(sp.Symbol(f"Lambda_{label}"), inner.Lambda))]

    def steps(self) -> list[tuple[str, str, sp.Basic]]:
        """(label, description, expression) for each step, in the paper's order."""
        lo, rec, bal = self.shared.leading, self.shared.recursion, self.shared.balance
        m = self.model
        out = leading_order.leading_order_steps(m, lo, LABELS)
        for sing in self.shared.singularities:
            out += [("1:u0loc, e:xi", f"singularity {sing.label}", sp.Eq(sp.Symbol(sing.label), sing.location)),
                    ("1:u0loc, e:v0sing", f"v_0 at {sing.label}", self.profile_at[sing.label].describe())]
        out += [
            ("2:govser2, 2:govern2", "order eta^{2j}, light equation (linearised)", sp.Eq(rec.light, 0)),
            ("2:ansatz, e:lateorder1", "beta_2 - beta_1 from the dominant balance", bal.beta_gap),
            ("2:singulant, e:chisquare", "singulant equation", sp.Eq(bal.singulant_equation, 0)),
            ("2:singulant, e:chisquare", "chi'^2", sp.Eq(late_order.chi(xi).diff(xi) ** 2, self.slope_squared)),
        ]
        for label, b in self.slope_at.items():
            out.append(("e:chiloc2", f"chi'^2 at {label}", b.describe()))
            if self.beta(label) is not None:
                out.append(("1:Lambda, e:v_outer", f"beta_2 at {label} from the local behaviour", self.beta(label)))
                out += self.inner_steps(label)
        out += [("2:singulant, e:V", "prefactor equation", sp.Eq(bal.prefactor_equation, 0)),
                ("2:singulant, e:V", "prefactor V", sp.Eq(sp.Symbol("V"), self.prefactor))]
        out += self.far_field_steps()
        return out + travelling_wave.derivation_steps(m, "1:gov1, e:diatomic1", "1:woodpile12, e:diatomic12")

    def far_field_inner(self) -> dict:
        """The linear inner problem of every singularity above the axis, by label, left to right
        (derive.far_field); None where one has none (a power-law singulant and a linear inner equation)
        or the family's inner problem is not this one."""
        from .far_field import upper_singularities

        labels = [s.label for s in upper_singularities(self.shared.singularities)]
        if self.linear_light or any(self.beta(lab) is None for lab in labels):
            return None
        try:
            return {lab: self.linear_inner(lab) for lab in labels}
        except ArithmeticError:
            return None

    def far_field_absence(self) -> str | None:
        """Why the far field on the KdV leading order is not derived: where :meth:`far_field_inner` is
        None, what stops it at the singularities above the axis, a clause for those it stops alike,
        naming them (``chi'^2``'s behaviour where the singulant is not a power of ``xi - xi_s``,
        e:chiloc2; ``v_0``'s where it has no pole; the inner problem's reason otherwise); else where no
        power of ``chi'`` is single-valued, so that its root cannot be continued along the contour.
        None where it is derived, and for the resonator family (whose formula is e:woodpile_sn's)."""
        from .far_field import upper_singularities
        from .singulant import single_valued_power

        if self.linear_light:
            return None
        if self.far_field_inner() is not None:
            try:
                single_valued_power(self.slope_squared, xi)
            except ArithmeticError as exc:
                return str(exc)
            return None
        stops: dict[str, list[str]] = {}
        for label in (s.label for s in upper_singularities(self.shared.singularities)):
            clause = self._stops_far_field(label)
            if clause is not None:
                stops.setdefault(clause, []).append(label)
        return "; ".join(clause.format(at=" and ".join(labels)) for clause, labels in stops.items())

    def _stops_far_field(self, label: str) -> str | None:
        """What at the singularity ``label`` stops the far field (:meth:`far_field_absence`), a clause
        with ``{at}`` for where, or None."""
        slope, profile = self.slope_at[label], self.profile_at[label]
        if slope.power is None:
            return f"chi'^2 has an {slope.kind} singularity at {{at}} (e:chiloc2)"
        if not slope.power > -2:
            return f"chi'^2 ~ (xi - xi_s)^({slope.power}) at {{at}}: chi is logarithmic or worse (e:chiloc2)"
        if profile.kind != "pole":
            return f"v_0 has a {profile.kind} at {{at}}, not a pole"
        try:
            self.linear_inner(label)
        except ArithmeticError as exc:
            return "at {at}, " + str(exc).replace("{", "{{").replace("}", "}}")
        return None

    def far_field_steps(self) -> list[tuple[str, str, sp.Basic]]:
        """The far field on the KdV leading order (derive.far_field) where :meth:`far_field_inner` gives
        every inner problem; nothing elsewhere (its Lambda is not derived)."""
        from .far_field import far_field_steps

        inner = self.far_field_inner()
        return [] if inner is None else far_field_steps(self.slope_squared, {lab: i.beta for lab, i in inner.items()})


def slope_squared(singulant_equation: sp.Expr) -> sp.Expr:
    """``chi'^2`` solved from the singulant equation (e:chisquare: quadratic in ``chi'`` for a light
    particle's equation of second order)."""
    sq = sp.Symbol("chi_slope_squared")
    eq = singulant_equation.subs(late_order.chi(xi).diff(xi), sp.sqrt(sq))
    roots = sp.solve(eq, sq)
    if not roots:
        raise ArithmeticError("the singulant equation does not give chi'^2")
    return sp.simplify(roots[0])


@lru_cache(maxsize=None)
def derive(spec: str | Model) -> ModelDerivation:
    """The shared derivation of a model (by name or object), once per process."""
    model = find(spec)
    chain = model.chain_model()
    shared = shared_steps(chain, model.family.singularity_names)
    sq = slope_squared(shared.balance.singulant_equation)
    sings: list[Singularity] = shared.singularities
    V = late_order.solve_prefactor(shared.balance.prefactor_equation, sp.Symbol("Lambda"))
    return ModelDerivation(chain, shared, sq, {x.label: local_behaviour(shared.leading.v0, x.location) for x in sings},
                           {x.label: local_behaviour(sq, x.location) for x in sings}, V, model.family.linear_light)


def diatomic_steps() -> list[tuple[str, str, sp.Basic]]:
    """The diatomic Hertzian chain's derivation with its far field (derive.diatomic)."""
    from . import diatomic

    return diatomic.derive().steps() + diatomic.derive().far_field_steps()


# the paper's chains' own derivations, by model name, beyond the shared steps (derive.diatomic; the
# resonator family's is derive.woodpile for every law, as its inner problem is the light equation's)
PAPER_DERIVATIONS = {"diatomic": diatomic_steps}


def steps_of(spec: str | Model) -> list[tuple[str, str, sp.Basic]]:
    """The fullest derivation of a model: the paper's where it is one of its chains, the woodpile's for
    a resonator model (through the formula, e:woodpile_sn), else the shared steps (:func:`derive`)."""
    model = find(spec)
    if model.name in PAPER_DERIVATIONS and not isinstance(spec, Model):
        return PAPER_DERIVATIONS[model.name]()
    if model.family.linear_light:
        from . import woodpile

        return woodpile.derive(spec).steps()
    return derive(spec).steps()
