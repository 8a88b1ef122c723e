"""Travelling waves of the lattice equations, exactly: the advance-delay systems that the nanopteron
solver (numerics.nanopteron) solves, generated from the chain models.

With ``x`` a bond's midpoint minus ``c t``, each strain of ``ChainModel.bonds`` is a function
``r_j(x)`` and the relative lattice equations (below e:window and e:diatomicamp) become
``c^2 r_i''(x) = sum a T(beta r_j(x + s)) + sum b r_j(x + s)``, ``T`` the model's force law (the
Hertzian ``-(delta - r)^alpha`` of e:potential for the paper's chains). In Fourier space the shifts are
exact phase factors: ``A(kappa) r^ + B(kappa) G^ = 0``, ``G = T(0) - T(beta r_j)`` (the rest state's
force cancels in every equation, checked here; for the Hertzian law ``G = F(delta - beta r_j) - F(delta)``,
``F(z) = z^alpha``, the bond's compressive force over its rest value). :func:`travelling_wave` is the system at finite eta; :func:`effective_travelling_wave` its
eta = 0 limit, the effective heavy chain (1:woodpile12, e:diatomic12), whose solitary wave is the
exact eta = 0 core (not the KdV sech^2 of 1:u0/e:leading).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp
from sympy.codegen.cfunctions import expm1, log1p
from sympy.core.function import AppliedUndef

from .leading_order import derive_leading_order, effective_chain, travelling_wave_equation
from .lattice import MODELS_KEPT, ChainModel
from .symbols import T, c, eta, n, t, u, v, xi

x = sp.Symbol("x", real=True)
kappa = sp.Symbol("kappa", real=True)
y = sp.Symbol("y", real=True)
U, V = sp.Function("U"), sp.Function("V")  # heavy and light displacement in the moving frame
FIELDS = {u: U, v: V}
SHIFT_REACH = 6  # strains are sought at shifts within 6 sites of an expression's displacements


@dataclass(frozen=True)
class Force:
    """``G(scale r_j(x)) = T(0) - T(scale r_j(x))``: the force of a bond strained by ``scale`` times
    strain ``j``, over its rest value."""

    strain: int
    scale: sp.Rational


@dataclass(frozen=True)
class TravellingWaveSystem:
    """An advance-delay system ``c^2 r_i'' = ...`` and its Fourier symbols.

    Attributes
    ----------
    strains : tuple of sympy.Function
        The unknowns ``r_j(x)``.
    equations : tuple of sympy.Eq
        ``c^2 r_i''(x) = ...``, shifted strains and contact forces, printable.
    forces : tuple of Force
        The distinct force terms, in the order of the columns of ``nonlinear``.
    linear : sympy.Matrix
        ``A(kappa)``: the multiplier of ``r_j^`` in the Fourier transform of ``c^2 r_i'' - rhs``.
    nonlinear : sympy.Matrix
        ``B(kappa)``: the multiplier of the force ``G_f^`` there.
    law : sympy.Lambda
        The force law ``r -> T(r)`` of every force.
    mirror : tuple of int
        Reflection ``x -> -x`` maps strain ``j`` onto strain ``mirror[j]`` (a bond's two ends swap).
    """

    strains: tuple[sp.Function, ...]
    equations: tuple[sp.Eq, ...]
    forces: tuple[Force, ...]
    linear: sp.Matrix
    nonlinear: sp.Matrix
    law: sp.Lambda
    mirror: tuple[int, ...]


def _offset(arg: sp.Expr) -> sp.Expr:
    return sp.nsimplify(sp.simplify(arg - n))


def _moving(expr: sp.Expr, origin: sp.Expr) -> sp.Expr:
    """Displacements ``u(n + a, t) -> U(x + a - origin)``: the site ``n + origin`` sits at ``x``."""
    return expr.replace(lambda e: e.func in FIELDS, lambda e: FIELDS[e.func](x + _offset(e.args[0]) - origin))


@dataclass(frozen=True)
class Bond:
    """A strain ``right - left`` of two displacements (``ChainModel.bonds``), at its midpoint."""

    right: AppliedUndef
    left: AppliedUndef

    @property
    def midpoint(self) -> sp.Expr:
        return (_offset(self.right.args[0]) + _offset(self.left.args[0])) / 2

    def at(self, position: sp.Expr) -> sp.Expr:
        """The strain as moving-frame displacements, its midpoint at ``position``."""
        return _moving(self.right - self.left, self.midpoint).subs(x, position)

    def reversed_fields(self) -> tuple:
        return self.left.func, self.right.func


def _accelerations(model: ChainModel) -> dict:
    """``{field: (offset, acceleration of field(n + offset, t))}`` from the lattice equations, the force law unapplied."""
    out = {}
    for eq in (model.heavy_form, model.light_form):
        (own,) = eq.lhs.atoms(AppliedUndef)
        mass = sp.simplify(eq.lhs / own.diff(t, 2))
        out[own.func] = (_offset(own.args[0]), eq.rhs / mass)
    return out


def _acceleration(acc: dict, particle: AppliedUndef) -> sp.Expr:
    offset, expr = acc[particle.func]
    return expr.subs(n, n + _offset(particle.args[0]) - offset)


def in_strains(expr: sp.Expr, strains: tuple[sp.Function, ...], bonds: tuple[Bond, ...]) -> sp.Expr:
    """A linear combination of moving-frame displacements written in shifted strains (unique: each
    shifted strain has its own leading displacement). Raises ArithmeticError where none exists."""
    atoms = sorted(expr.atoms(AppliedUndef), key=sp.default_sort_key)
    if not atoms:
        return expr
    reach = [_offset(a.args[0] - x + n) for a in atoms]
    lo, hi = min(reach) - SHIFT_REACH, max(reach) + SHIFT_REACH
    shifts = [sp.Rational(m, 2) for m in range(int(2 * lo), int(2 * hi) + 1)]
    cands = [(j, s) for j in range(len(bonds)) for s in shifts]
    single = _one_strain(sp.expand(expr), atoms[0], strains, bonds, cands)
    if single is not None:
        return single
    coeffs = sp.symbols(f"a0:{len(cands)}")
    combo = sum(a * bonds[j].at(x + s) for a, (j, s) in zip(coeffs, cands))
    rest = sp.expand(expr - combo)
    dummies = {a: sp.Dummy() for a in rest.atoms(AppliedUndef)}
    rest = rest.xreplace(dummies)  # structural substitution: the atoms are rest's own
    constant = rest.xreplace({d: 0 for d in dummies.values()})
    eqs = [sp.expand(rest).coeff(d) for d in dummies.values()] + [constant]
    solutions = sp.linsolve(eqs, coeffs)
    if not solutions:
        raise ArithmeticError(f"{expr} is not a combination of the strains")
    (sol,) = solutions
    free = {s_: 0 for s_ in sp.Tuple(*sol).free_symbols if s_ in coeffs}
    fixed = [a.xreplace(free) for a in sol]
    return sum(sp.nsimplify(a) * strains[j](x + s) for a, (j, s) in zip(fixed, cands) if a != 0)


def _one_strain(expr: sp.Expr, atom: AppliedUndef, strains, bonds, cands) -> sp.Expr | None:
    """``expr`` as a multiple of one shifted strain where it is one (a force law's argument, a
    spring's stretch): the multiple fixed by ``atom``'s coefficient, then checked on every term."""
    lead = expr.coeff(atom)
    if lead.atoms(AppliedUndef):  # not linear in the displacements
        return None
    for j, s in cands:
        bond = sp.expand(bonds[j].at(x + s))
        own = bond.coeff(atom)
        if own != 0 and sp.expand(expr - lead / own * bond) == 0:
            return sp.nsimplify(lead / own) * strains[j](x + s)
    return None


def _force_term(term: sp.Expr, strains, bonds) -> tuple[sp.Expr, Force, sp.Expr] | None:
    """``(coefficient, Force, shift)`` of a term ``-a T(scale r_j(x + shift))``: ``a G`` up to the
    rest state's constant."""
    applied = [e for e in term.atoms(AppliedUndef) if e.func == T]
    if not applied:
        return None
    (law,) = applied
    coefficient = -sp.simplify(term / law)
    arg = in_strains(sp.expand(law.args[0]), strains, bonds)
    if not isinstance(arg, sp.Mul) and not isinstance(arg, AppliedUndef) or len(sp.Add.make_args(arg)) != 1:
        raise ArithmeticError(f"force {law} is not one bond's")
    scale, strain = arg.as_independent(x)
    j = strains.index(strain.func)
    return coefficient, Force(j, sp.nsimplify(scale)), strain.args[0] - x


def _system(strains, bonds, rhs: list[sp.Expr], mirror, law: sp.Lambda) -> TravellingWaveSystem:
    """Sort each right-hand side into forces and linear strain terms; their Fourier symbols."""
    forces: list[Force] = []
    eqs, lin_rows, force_terms = [], [], []
    for i, r in enumerate(rhs):
        printed, linear, row_forces, rest = 0, sp.zeros(1, len(strains)), [], 0
        for term in sp.Add.make_args(sp.expand(r, power_base=False, power_exp=False, multinomial=False)):
            found = _force_term(term, strains, bonds)
            if found is None:
                rest += term
                continue
            a, f, s = found
            if f not in forces:
                forces.append(f)
            row_forces.append((a, forces.index(f), s))
            printed -= a * law(f.scale * strains[f.strain](x + s))
        rest = in_strains(sp.expand(rest), strains, bonds)
        for term in sp.Add.make_args(rest):
            if term == 0:
                continue
            b, fn = term.as_independent(x)
            j = strains.index(fn.func)
            linear[j] += b * sp.exp(sp.I * kappa * (fn.args[0] - x))
            printed += term
        if sp.simplify(sum(a for a, _, _ in row_forces)) != 0:
            raise ArithmeticError(f"equation {i}: the rest state's forces do not cancel")
        eqs.append(sp.Eq(c**2 * strains[i](x).diff(x, 2), printed))
        lin_rows.append(linear)
        force_terms.append(row_forces)
    m = len(strains)
    A = sp.Matrix([[(-c**2 * kappa**2 if i == j else 0) - lin_rows[i][j] for j in range(m)] for i in range(m)])
    B = sp.zeros(m, len(forces))
    for i, row in enumerate(force_terms):
        for a, col, s in row:
            B[i, col] -= a * sp.exp(sp.I * kappa * s)
    return TravellingWaveSystem(tuple(strains), tuple(eqs), tuple(forces), A.applyfunc(_trigonometric),
                                B.applyfunc(_trigonometric), law, mirror)


@lru_cache(maxsize=None)
def _trigonometric(entry: sp.Expr) -> sp.Expr:
    """A symbol's entry, a sum of ``exp(i kappa s)``, as a simplified trigonometric polynomial (the
    models of a family share most entries: each is simplified once a process)."""
    return sp.simplify(sp.expand_complex(sp.expand(entry)))


def bonds_of(model: ChainModel) -> tuple[Bond, ...]:
    return tuple(Bond(r, l_) for r, l_ in model.bonds)


def strain_functions(count: int) -> tuple[sp.Function, ...]:
    return tuple(sp.Function(f"r{j + 1}") for j in range(count))


@lru_cache(maxsize=MODELS_KEPT)
def travelling_wave(model: ChainModel) -> TravellingWaveSystem:
    """The chain's travelling waves at finite eta: each strain's equation is the difference of its two
    particles' accelerations (the relative-coordinate equations below e:window and e:diatomicamp),
    in the moving frame."""
    bonds = bonds_of(model)
    strains = strain_functions(len(bonds))
    acc = _accelerations(model)
    rhs = [_moving(_acceleration(acc, b.right) - _acceleration(acc, b.left), b.midpoint) for b in bonds]
    fields = [(b.right.func, b.left.func) for b in bonds]
    mirror = tuple(fields.index(b.reversed_fields()) for b in bonds)
    return _system(strains, bonds, rhs, mirror, model.law)


@dataclass(frozen=True)
class EffectiveWave:
    """The eta = 0 travelling wave: the effective heavy chain's strain ``r(x)`` over one heavy
    spacing, its system, the finite-eta strains it stands for (``lift``: ``r_j^ = lift_j(kappa) r^``)
    and the KdV leading order's strain (``kdv``, of ``x`` and eps) for comparison."""

    system: TravellingWaveSystem
    lift: tuple[sp.Expr, ...]
    kdv: sp.Expr


@lru_cache(maxsize=MODELS_KEPT)
def effective_travelling_wave(model: ChainModel) -> EffectiveWave:
    """eta = 0: the light equation solved for the light displacement (1:leading, e:diatomic22), the
    heavy equation (1:woodpile12, e:diatomic12) in the moving frame, as an equation for the strain
    ``r(x) = U(x + h/2) - U(x - h/2)`` between heavy neighbours (``h`` the heavy spacing)."""
    lo = derive_leading_order(model)
    h = sp.Integer(model.spacing)
    heavy = Bond(u(n + h, t), u(n, t))
    (strain,) = strain_functions(1)
    unapplied = travelling_wave_equation(effective_chain(model.heavy_form, lo.light_relation))
    wave = unapplied.rhs.subs(xi, x)  # c^2 U''(x) = wave, U(x + s) the heavy neighbours
    rhs = wave.subs(x, x + h / 2) - wave.subs(x, x - h / 2)
    system = _system((strain,), (heavy,), [rhs], (0,), model.law)
    kdv = sp.simplify(lo.u0.subs(xi, x + h / 2) - lo.u0.subs(xi, x - h / 2))
    return EffectiveWave(system, _lift(model, lo.light_relation, h), kdv)


def _lift(model: ChainModel, light: sp.Eq, h: sp.Integer) -> tuple[sp.Expr, ...]:
    """``r_j^ / r^`` at eta = 0: each finite-eta strain from the heavy strain, the light particles at
    their eta = 0 positions (``light``)."""
    s0 = _offset(light.lhs.args[0])
    light_symbol = sum(coef * sp.exp(sp.I * kappa * (_offset(a.args[0]) - s0))
                       for coef, a in _linear_atoms(light.rhs))
    symbols = {u: sp.Integer(1), v: light_symbol}  # U^ = 1, V^ = light symbol (per unit U^)
    heavy = 2 * sp.I * sp.sin(kappa * h / 2)
    out = []
    for b in bonds_of(model):
        m = b.midpoint
        top = sum(sign * symbols[p.func] * sp.exp(sp.I * kappa * (_offset(p.args[0]) - m))
                  for sign, p in ((1, b.right), (-1, b.left)))
        out.append(cancel_phases(top / heavy))
    return tuple(out)


def cancel_phases(expr: sp.Expr) -> sp.Expr:
    """A ratio of sums of ``exp(i kappa s)`` (``s`` half-integers) as a rational function of
    ``z = exp(i kappa/2)``, cancelled, then back in trigonometric form: removable 0/0s removed."""
    z = sp.Symbol("z")
    e = sp.expand(expr.rewrite(sp.exp))
    e = e.replace(lambda a: isinstance(a, sp.exp) and a.args[0].has(kappa),
                  lambda a: z ** sp.nsimplify(2 * a.args[0] / (sp.I * kappa)))
    e = sp.cancel(sp.together(e))
    back = e.subs(z, sp.exp(sp.I * kappa / 2))
    return sp.simplify(sp.expand_complex(sp.expand(back)))


def _linear_atoms(expr: sp.Expr) -> list[tuple[sp.Expr, AppliedUndef]]:
    out = []
    for term in sp.Add.make_args(sp.expand(expr)):
        coef, atom = term.as_independent(t, n)
        if not isinstance(atom, AppliedUndef):
            raise ArithmeticError(f"{expr} is not linear in the displacements")
        out.append((coef, atom))
    return out


def tail_symbol(model: ChainModel) -> tuple[sp.Expr, ...]:
    """The tail the simulator measures (``ChainModel.tail``, at its light particle) from the strains:
    ``tail^ = sum_j T_j(kappa) r_j^`` (the displacements solved from the strains' symbols)."""
    bonds = bonds_of(model)
    amps = {u: sp.Symbol("Uh"), v: sp.Symbol("Vh")}
    (light,) = [a for a in model.tail.atoms(AppliedUndef) if a.func == v]
    here = _offset(light.args[0])
    obs = sum(coef * amps[a.func] * sp.exp(sp.I * kappa * (_offset(a.args[0]) - here)) for coef, a in _linear_atoms(model.tail))
    rs = sp.symbols(f"rh0:{len(bonds)}")
    eqs = [sum(sign * amps[p.func] * sp.exp(sp.I * kappa * (_offset(p.args[0]) - b.midpoint))
               for sign, p in ((1, b.right), (-1, b.left))) - r for b, r in zip(bonds, rs)]
    sol = sp.solve(eqs, list(amps.values()), dict=True)[0]
    tail = sp.expand(obs.subs(sol))
    return tuple(cancel_phases(tail.coeff(r)) for r in rs)


@dataclass(frozen=True)
class OuterSeries:
    """The finite-eta system with its force-free strains eliminated: their rows are linear (the light
    particles' equations, 1:gov2), so their strains follow the kept ones through a symbol, and its
    expansion in eta^2 is the outer expansion of 2:govser1-2:govser2. For the kept strains,

        A(kappa) = base + coupling * sum_{m >= 0} ratio^m,   ratio = O(eta^2),

    summed to all orders it is the exact Schur complement, resonant where ``ratio = 1`` (the tail's
    wavenumber); truncated after ``M`` terms of the sum it is the outer expansion to ``eta^(2M)``,
    with no resonance. ``system`` holds the kept strains with ``linear = base`` and the kept rows'
    forces (which involve kept strains only); ``kept`` their indices in the finite-eta system."""

    system: TravellingWaveSystem
    coupling: sp.Expr
    ratio: sp.Expr
    kept: tuple[int, ...]


@lru_cache(maxsize=MODELS_KEPT)
def outer_series(model: ChainModel) -> OuterSeries | None:
    """The outer expansion of the finite-eta system (:class:`OuterSeries`), or None where every
    strain's equation carries a contact force (the diatomic chain's light particles sit between two
    contacts, e:diatomic1: their equations are nonlinear and cannot be eliminated)."""
    tw = travelling_wave(model)
    free = [i for i in range(len(tw.strains)) if all(e == 0 for e in tw.nonlinear.row(i))]
    if not free:
        return None
    if len(free) != 1 or any(f.strain in free for f in tw.forces):
        raise ArithmeticError("only one force-free strain that no force involves can be eliminated")
    (e,) = free
    kept = tuple(i for i in range(len(tw.strains)) if i != e)
    eta2 = sp.Symbol("eta2", positive=True)
    row = (tw.linear.row(e) * eta**2).applyfunc(lambda a: sp.expand(sp.simplify(a)).subs(eta, sp.sqrt(eta2)))
    if any(sp.degree(a, eta2) > 1 for a in row if a.has(eta2)):
        raise ArithmeticError("the force-free equation is not linear in eta^2")
    diag = row[e]
    e0, e1 = diag.subs(eta2, 0), diag.diff(eta2)
    back = lambda a: sp.simplify(a.subs(eta2, eta**2))
    ratio = back(-eta2 * e1 / e0)
    coupling = sp.Matrix([[back(-tw.linear[i, e] * row[j] / e0) for j in kept] for i in kept])
    if coupling.shape != (1, 1):
        raise ArithmeticError("the outer series is written for one kept strain")
    forces = tuple(Force(kept.index(f.strain), f.scale) for f in tw.forces)
    used = [col for col in range(len(tw.forces)) if any(tw.nonlinear[i, col] != 0 for i in kept)]
    system = TravellingWaveSystem(tuple(tw.strains[i] for i in kept), tuple(tw.equations[i] for i in kept),
                                  tuple(forces[col] for col in used), tw.linear.extract(list(kept), list(kept)),
                                  tw.nonlinear.extract(list(kept), used), tw.law,
                                  tuple(kept.index(tw.mirror[i]) for i in kept))
    return OuterSeries(system, coupling[0, 0], ratio, kept)


R0, W0, R1, W1 = sp.symbols("r0 w0 r1 w1", real=True)


@dataclass(frozen=True)
class LightResponse:
    """The light particles' equations where they cannot be eliminated (each sits between two contacts,
    e:diatomic2), in the heavy strain ``r(x) = U(x + h/2) - U(x - h/2)`` and the light particle's
    offset ``w(x) = V(x) - V_0(x)`` from its eta = 0 position ``V_0`` (e:diatomic22), both at the light
    site ``x`` (``h``: the heavy spacing):

        mass c^2 V''(x) = light(r0, w0),               r0 = r(x), w0 = w(x),
        c^2 U''(x + h/2) = heavy(r0, w0, r1, w1),      r1 = r(x + h), w1 = w(x + h),
        V_0(x) = sum_j mean_j U(x + shift_j)           (``mean``: pairs (mean_j, shift_j)).

    The outer expansion in eta^2 of 2:govern1-2:govern2 is ``w`` solved from the light equation with
    its inertia taken from the previous order, and the light particle's linear response about it has
    the local stiffness ``-d light / d w0``, whose square root over ``c`` is the singulant's
    derivative (e:chisquare)."""

    light: sp.Expr
    heavy: sp.Expr
    mass: sp.Expr
    mean: tuple[tuple[sp.Expr, sp.Expr], ...]


def light_response(model: ChainModel) -> LightResponse | None:
    """:class:`LightResponse` of the model's lattice equations (e:diatomic1-e:diatomic2) and its eta = 0
    light relation (e:diatomic22); None where a light equation is free of contact forces (the
    woodpile: :func:`outer_series` eliminates it exactly). Raises ArithmeticError where the forces do
    not depend on the heavy displacements through ``r`` alone."""
    if outer_series(model) is not None:
        return None
    relation = derive_leading_order(model).light_relation
    h = sp.Integer(model.spacing)
    (light_particle,) = model.light_equation.lhs.atoms(AppliedUndef)
    (heavy_particle,) = model.heavy_equation.lhs.atoms(AppliedUndef)
    s0, ls = _offset(light_particle.args[0]), _offset(relation.lhs.args[0])
    base = sp.Dummy("U")
    heavy_at = {s0 - h / 2: base - R0, s0 + h / 2: base, s0 + 3 * h / 2: base + R1}
    offsets = {s0: W0, s0 + h: W1}

    def heavy_displacement(e: AppliedUndef) -> sp.Expr:
        return heavy_at[_offset(e.args[0])]

    def light_displacement(e: AppliedUndef) -> sp.Expr:
        here = _offset(e.args[0])
        mean = relation.rhs.subs(n, n + here - ls)
        return mean.replace(lambda a: a.func == u, heavy_displacement) + offsets[here]

    def displaced(expr: sp.Expr) -> sp.Expr:
        expr = expr.replace(lambda a: a.func == v, light_displacement)
        return sp.simplify(expr.replace(lambda a: a.func == u, heavy_displacement))

    mass_of = lambda eq, p: sp.simplify(eq.lhs / p.diff(t, 2))
    shift = s0 + h / 2 - _offset(heavy_particle.args[0])
    light = displaced(model.light_equation.rhs)
    heavy = displaced(model.heavy_equation.rhs.subs(n, n + shift) / mass_of(model.heavy_equation, heavy_particle))
    if light.has(base) or heavy.has(base):
        raise ArithmeticError("the contact forces depend on more than the heavy strain and the light offsets")
    mean = tuple((coef, _offset(a.args[0]) - ls) for coef, a in _linear_atoms(relation.rhs))
    return LightResponse(light, heavy, mass_of(model.light_equation, light_particle), mean)


def _precise_difference(term: sp.Expr) -> sp.Expr:
    """``term(0) - term(y)`` for one term of a force law, written so that it keeps its relative
    precision for a small strain ``y``: ``b0^e - b^e = -b0^e expm1(e log1p((b - b0)/b0))`` for a power,
    ``exp(g0) - exp(g) = -exp(g0) expm1(g - g0)`` for an exponential, expanded otherwise."""
    coefficient, factor = term.as_independent(y)
    if isinstance(factor, sp.Pow) and factor.base.has(y) and not factor.exp.has(y):
        b0 = factor.base.subs(y, 0)
        if b0 != 0:
            return -coefficient * b0**factor.exp * expm1(factor.exp * log1p(sp.expand((factor.base - b0) / b0)))
    if isinstance(factor, sp.exp):
        g0 = factor.args[0].subs(y, 0)
        return -coefficient * sp.exp(g0) * expm1(sp.expand(factor.args[0] - g0))
    return sp.expand(term.subs(y, 0) - term)


def force_law(law: sp.Lambda) -> tuple[sp.Expr, sp.Expr]:
    """``G(y) = T(0) - T(y)``, the force of a bond at strain ``y`` over its rest value (for the
    Hertzian law ``F(delta - y) - F(delta)``, ``F(z) = z^alpha``, e:potential), written with
    expm1/log1p (:func:`_precise_difference`) so that it keeps its relative precision for a small
    strain, and its derivative in ``y``, ``-T'(y)``."""
    tension = law(y)
    force = sum(_precise_difference(term) for term in sp.Add.make_args(tension))
    return force, -sp.diff(tension, y)


def derivation_steps(model: ChainModel, lattice_label: str, effective_label: str) -> list[tuple[str, str, sp.Basic]]:
    """The travelling-wave equations as derivation steps: each strain's at finite eta (labelled with
    the lattice equations' ``lattice_label``) and the eta = 0 effective chain's (``effective_label``)."""
    tw, eff, outer = travelling_wave(model), effective_travelling_wave(model), outer_series(model)
    steps = [(lattice_label, f"travelling wave, strain r{i + 1}(x) (x: bond midpoint - c t)", eq)
             for i, eq in enumerate(tw.equations)]
    steps.append((effective_label, "travelling wave at eta = 0: strain r1(x) between heavy neighbours",
                  eff.system.equations[0]))
    if outer is not None:
        m = sp.Symbol("m", integer=True, nonnegative=True)
        symbol = outer.system.linear[0, 0] + outer.coupling * sp.Sum(outer.ratio**m, (m, 0, sp.oo))
        steps.append(("2:govser2", "outer expansion: the force-free strain eliminated, symbol of the kept strain "
                      "(kappa: wavenumber)", symbol))
    return steps
