"""A lattice as data: a family of chains and a force law, from which every equation is generated.

A :class:`Model` is what a user writes (in Python, or as a small TOML file, :func:`load`): a
:class:`Family` (the arrangement of masses and springs) and the interaction's force law ``T(r)``, the
tension of a bond as a SymPy expression of its strain ``r`` (extension), with named parameters. The
families are those of the paper's two chains:

* ``period-two`` (e:diatomic1-e:diatomic2): heavy masses 1 on the even sites, light masses ``eta^2``
  on the odd ones, neighbours joined by the force law;
* ``resonator`` (1:gov1-1:gov2, the woodpile's): heavy masses joined by the force law, each carrying
  a light mass ``eta^2`` on a linear spring ``k``.

:meth:`Model.chain_model` writes the lattice equations; the derivation (``derive.leading_order``,
``derive.travelling_wave`` ...) starts from them. The force law may carry the contact bracket
``Max(z, 0)`` of a Hertzian law (1:gov1): the analysis assumes the chain stays in contact and drops
it (:meth:`Model.analysed_law`), the simulator keeps it.
"""
from __future__ import annotations

import hashlib
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import sympy as sp

from nanoptera.errors import ModelError

from .parameters import FAMILY_PARAMETERS, Parameter, check_rest_state
from .parameters import values as parameter_values
from .symbols import T, eta, k, n, r, t, u, v

MODELS_KEPT = 16  # models whose derivation steps a process keeps in memory (functools.lru_cache)
RESERVED = {"n", "t", "xi", "r", "c", "epsilon", "eps", "eta", "k", "x", "y", "kappa", "z", "T", "N"}
# the names a force law may call, as SymPy functions (a model file is parsed against these alone)
FUNCTIONS = {name: getattr(sp, name) for name in ("exp", "log", "sqrt", "Max", "Min", "tanh", "sinh", "cosh",
                                                  "atan", "Abs", "pi", "E")}


@dataclass(frozen=True)
class ChainModel:
    """A singularly perturbed two-species chain in the paper's scaled variables, as the derivation reads it.

    Attributes
    ----------
    name : str
        The model's name.
    heavy_form, light_form : sympy.Eq
        The lattice equations for the heavy displacement ``u(n, t)`` and the light one ``v(n, t)``
        with the force law unapplied (``T(strain)``); the light one carries the factor ``eta**2``.
    law : sympy.Lambda
        The force law ``r -> T(r)`` as the analysis takes it (no contact bracket).
    parameters : tuple of sympy.Symbol
        The free parameters: the law's, then the family's.
    spacing : int
        Index distance between neighbouring heavy particles.
    bonds : tuple of (sympy.Expr, sympy.Expr)
        The relative coordinates of the simulator, one period of the chain: each ``(right, left)``
        pair of displacements whose difference ``right - left`` is one strain.
    tail : sympy.Expr
        The light particles' tail as the simulator measures it.
    """

    name: str
    heavy_form: sp.Eq
    light_form: sp.Eq
    law: sp.Lambda
    parameters: tuple[sp.Symbol, ...]
    spacing: int
    bonds: tuple[tuple[sp.Expr, sp.Expr], ...]
    tail: sp.Expr

    def applied(self, eq: sp.Eq) -> sp.Eq:
        """``eq`` with the force law applied to every ``T(strain)``."""
        return eq.replace(lambda e: e.func == T, lambda e: self.law(*e.args))

    @property
    def heavy_equation(self) -> sp.Eq:
        return self.applied(self.heavy_form)

    @property
    def light_equation(self) -> sp.Eq:
        return self.applied(self.light_form)


@dataclass(frozen=True)
class Family:
    """An arrangement of heavy and light masses whose bonds carry one force law.

    ``parameters``: the family's own (the mass ratio's root ``eta``; the resonator spring ``k``);
    ``spacing``: index distance between heavy neighbours; ``title``: in words; ``singularity_names``:
    the label stem of the nearest singularities by pole family ``N`` (e:xi, 1:u0loc);
    ``interfering``: whether two singularities' contributions interfere in the tail, so that it
    changes sign with eta (the diatomic chain's anti-resonances, e:ortho); ``linear_light``: whether
    the light equation is linear, so that its inner problem near a pole is the woodpile's (Appendix
    A.1) for any force law and the far-field formula (e:woodpile_sn) follows (derive.woodpile).
    """

    name: str
    title: str
    parameters: tuple[Parameter, ...]
    spacing: int
    singularity_names: tuple[tuple[int, str], ...]
    interfering: bool
    linear_light: bool

    def equations(self) -> tuple[sp.Eq, sp.Eq]:
        """``(heavy, light)`` lattice equations, the force law unapplied."""
        raise NotImplementedError

    def bonds(self) -> tuple[tuple[sp.Expr, sp.Expr], ...]:
        """One period's strains, each ``(right, left)``: the simulator's relative coordinates."""
        raise NotImplementedError

    def tail(self) -> sp.Expr:
        """What the simulator measures as the light particles' oscillation."""
        raise NotImplementedError


class PeriodTwo(Family):
    """Heavy masses 1 on the even sites, light masses ``eta^2`` on the odd ones (e:diatomic1-e:diatomic2)."""

    def equations(self) -> tuple[sp.Eq, sp.Eq]:
        un, vp, vm = u(n, t), v(n + 1, t), v(n - 1, t)
        heavy = sp.Eq(un.diff(t, 2), T(vp - un) - T(un - vm))
        return heavy, sp.Eq(eta**2 * vp.diff(t, 2), T(u(n + 2, t) - vp) - T(vp - un))

    def bonds(self) -> tuple[tuple[sp.Expr, sp.Expr], ...]:
        return ((v(n + 1, t), u(n, t)), (u(n + 2, t), v(n + 1, t)))  # r(2n) and r(2n+1)

    def tail(self) -> sp.Expr:
        return v(n + 1, t) - (u(n, t) + u(n + 2, t)) / 2  # the light displacement against its neighbours' mean


class Resonator(Family):
    """Heavy masses joined by the force law, each with a light mass ``eta^2`` on a spring ``k`` (1:gov1-1:gov2)."""

    def equations(self) -> tuple[sp.Eq, sp.Eq]:
        un = u(n, t)
        heavy = sp.Eq(un.diff(t, 2), T(u(n + 1, t) - un) - T(un - u(n - 1, t)) - k * (un - v(n, t)))
        return heavy, sp.Eq(eta**2 * v(n, t).diff(t, 2), k * (un - v(n, t)))

    def bonds(self) -> tuple[tuple[sp.Expr, sp.Expr], ...]:
        return ((u(n + 1, t), u(n, t)), (v(n + 1, t), v(n, t)))  # r1 and r2

    def tail(self) -> sp.Expr:
        return v(n, t)


PERIOD_TWO = PeriodTwo("period-two", "alternating heavy and light masses (mass ratio eta^2)",
                       FAMILY_PARAMETERS["period-two"], 2, ((0, "1"), (-1, "0")), True, False)
RESONATOR = Resonator("resonator", "heavy masses, each carrying a light resonator of mass eta^2 on a linear "
                      "spring k", FAMILY_PARAMETERS["resonator"], 1, ((0, "0"), (-1, "0")), False, True)
FAMILIES = {f.name: f for f in (PERIOD_TWO, RESONATOR)}


def without_contact(expr: sp.Expr) -> sp.Expr:
    """``Max(z, 0) -> z``: the contact bracket dropped, as the analysis assumes the chain stays in contact."""
    return expr.replace(lambda e: isinstance(e, sp.Max) and sp.S.Zero in e.args,
                        lambda e: sp.Max(*[a for a in e.args if a != 0]))


def contact_derivative(expr: sp.Expr) -> sp.Expr:
    """``d/dr`` of a law with contact brackets ``Max(z, 0)``, each bracket's part written
    ``dF/db z'(r) Heaviside(z)`` with ``b = Max(z, 0)``: finite where the contact is open (``b = 0``),
    where the chain rule through ``Max(z, 0)**alpha`` prints ``0/0``."""
    brackets = sorted((e for e in expr.atoms(sp.Max) if sp.S.Zero in e.args), key=sp.default_sort_key)
    held = {b: sp.Dummy(f"b{i}") for i, b in enumerate(brackets)}
    body = expr.subs(held)
    total = sp.diff(body, r) + sum(sp.diff(body, d) * sp.diff(without_contact(b), r) * sp.Heaviside(without_contact(b))
                                   for b, d in held.items())
    return total.subs({d: b for b, d in held.items()})


def contact_potential(expr: sp.Expr, rest: sp.Expr) -> sp.Expr:
    """``int_0^r (T(s) - rest) ds`` of a law with contact brackets (``rest``: ``T(0)`` in contact),
    piecewise past each opening."""
    s = sp.Dummy("s")
    return sp.integrate((expr.subs(r, s) - rest).rewrite(sp.Piecewise), (s, 0, r))


@dataclass(frozen=True)
class Model:
    """A lattice: a family and the force law of its bonds.

    Parameters
    ----------
    name : str
        What commands call it.
    family : Family
        :data:`PERIOD_TWO` or :data:`RESONATOR` (or their names).
    tension : sympy.Expr
        ``T(r)``: a bond's tension at strain (extension) ``r`` (symbol :data:`derive.symbols.r`), in
        the parameters' symbols; ``Max(z, 0)`` marks a contact that opens. Its decimals are read as
        the rationals they write.
    parameters : tuple of Parameter
        The force law's parameters.
    title, reference : str
        In words, and where the lattice is studied.

    Raises
    ------
    ModelError
        Where the law is not a function of ``r`` and the parameters alone, or the rest state has no
        KdV long-wave limit (:meth:`check_rest_state` at the defaults).
    """

    name: str
    family: Family
    tension: sp.Expr
    parameters: tuple[Parameter, ...] = ()
    title: str = ""
    reference: str = ""
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.family, str):
            if self.family not in FAMILIES:
                raise ModelError(f"unknown family {self.family!r}: choose from {', '.join(FAMILIES)}")
            object.__setattr__(self, "family", FAMILIES[self.family])
        # a decimal is the exact rational it writes (1.5 is 3/2), so that the derivation is exact
        object.__setattr__(self, "tension", sp.nsimplify(sp.sympify(self.tension), rational=True))
        names = [p.name for p in self.parameters]
        clash = sorted(set(names) & (RESERVED | {p.name for p in self.family.parameters}))
        if clash or len(set(names)) != len(names):
            raise ModelError(f"model {self.name}: parameter names {', '.join(clash) or 'repeated'} are taken "
                             f"(reserved: {', '.join(sorted(RESERVED))})")
        unknown = self.tension.free_symbols - {r} - {p.symbol for p in self.parameters}
        if unknown:
            raise ModelError(f"model {self.name}: the force law uses {', '.join(sorted(map(str, unknown)))}, "
                             "which is neither the strain r nor a parameter")
        self.check_rest_state({})

    @property
    def all_parameters(self) -> tuple[Parameter, ...]:
        """The law's parameters, then the family's."""
        return self.parameters + self.family.parameters

    def defaults(self) -> dict[str, float]:
        return {p.name: p.default for p in self.all_parameters}

    def values(self, given: dict[str, float | None]) -> dict[str, float]:
        """Every parameter's value: ``given`` where not None, else its default; each checked
        against its range, and the rest state at them (:meth:`check_rest_state`)."""
        out = parameter_values(self.name, self.all_parameters, given)
        self.check_rest_state(out)
        return out

    def analysed_law(self) -> sp.Lambda:
        """``r -> T(r)`` with the contact bracket dropped: the law the derivation takes."""
        return sp.Lambda(r, without_contact(self.tension))

    def rest_slopes(self) -> tuple[sp.Expr, sp.Expr]:
        """``T'(0)`` and ``T''(0)`` of the analysed law, functions of the law's parameters."""
        law = self.analysed_law().expr
        return tuple(sp.diff(law, r, m).subs(r, 0) for m in (1, 2))

    def rest_derivatives(self, values: dict[str, float]) -> tuple[sp.Expr, sp.Expr]:
        """``T'(0)`` and ``T''(0)`` at the law's parameters ``values`` (defaults where missing)."""
        at = {p.symbol: values.get(p.name, p.default) for p in self.parameters}
        return tuple(d.subs(at) for d in self.rest_slopes())

    def check_rest_state(self, values: dict[str, float]) -> None:
        """ModelError unless the rest state ``r = 0`` has a KdV long-wave limit: ``T'(0) > 0`` (it
        carries sound) and ``T''(0) != 0`` (a quadratic nonlinearity balances the dispersion)."""
        check_rest_state(self.name, *map(complex, self.rest_derivatives(values)))

    def polarity(self, values: dict[str, float]) -> int:
        """The sign of the solitary wave's strain: -1 for compression (``T''(0) < 0``, the Hertz and
        Toda laws), +1 for extension (``T''(0) > 0``, the FPUT law ``r + r^2``)."""
        return 1 if self.rest_derivatives(values)[1] > 0 else -1

    def chain_model(self) -> ChainModel:
        """The lattice equations of this model (e:diatomic1-e:diatomic2 or 1:gov1-1:gov2 with its law)."""
        heavy, light = self.family.equations()
        params = tuple(p.symbol for p in self.all_parameters)
        return ChainModel(self.name, heavy, light, self.analysed_law(), params, self.family.spacing,
                          self.family.bonds(), self.family.tail())

    def fingerprint(self) -> str:
        """A short digest of what the derivation depends on: the family, the law and its parameters."""
        text = sp.srepr((sp.Symbol(self.family.name), self.tension, *(p.symbol for p in self.all_parameters)))
        return hashlib.sha256(text.encode()).hexdigest()[:12]


def parse_law(text: str, parameters: tuple[Parameter, ...]) -> sp.Expr:
    """A force law written as text, parsed against the strain ``r``, the parameters and
    :data:`FUNCTIONS` alone (no other name, and no Python beyond an arithmetic expression)."""
    from sympy.parsing.sympy_parser import parse_expr, standard_transformations

    if "__" in text or any(ch in text for ch in ";\n[]{}=:'\"\\"):
        raise ModelError(f"force law {text!r} is not an arithmetic expression in r and the parameters")
    names = {"r": r} | {p.name: p.symbol for p in parameters}
    basics = {"Integer": sp.Integer, "Float": sp.Float, "Rational": sp.Rational, "Symbol": sp.Symbol,
              "__builtins__": {}}
    try:
        return parse_expr(text, local_dict=names, global_dict=basics | FUNCTIONS,
                          transformations=standard_transformations)
    except Exception as exc:  # a parse error of the user's text is bad input, said in one line
        raise ModelError(f"force law {text!r} does not parse: {type(exc).__name__}: {exc}") from None


def load(path: str | Path) -> Model:
    """A model from a TOML file::

        name = "cubic-fput"
        family = "period-two"            # or "resonator"
        force = "r + r**2 + b*r**3"      # T(r): a bond's tension at strain (extension) r
        title = "FPUT chain with a cubic term"
        [parameters.b]
        default = 0.2
        range = [0, 1]
        meaning = "cubic stiffness"
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise ModelError(f"cannot read model file {path}: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"model file {path} is not TOML: {exc}") from None
    missing = [key for key in ("name", "family", "force") if key not in data]
    if missing:
        raise ModelError(f"model file {path} lacks {', '.join(missing)} (name, family and force are needed)")
    params = []
    for name, spec in data.get("parameters", {}).items():
        try:
            low, high = spec.get("range", [0.0, 1e12])
            params.append(Parameter(name, float(spec["default"]), float(low), float(high),
                                    str(spec.get("meaning", "")), bool(spec.get("open_low", False))))
        except (KeyError, TypeError, ValueError, AttributeError):
            raise ModelError(f"model file {path}: parameter {name} needs a number 'default' and a 'range' "
                             "of two numbers") from None
    params_t = tuple(params)
    return Model(str(data["name"]), data["family"], parse_law(str(data["force"]), params_t), params_t,
                 str(data.get("title", "")), str(data.get("reference", "")), source=str(path))
