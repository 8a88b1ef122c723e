"""Each chain's numeric functions and constants, generated from its derivation and kept on disk;
nothing here retypes a formula.

They are what ``numerics``, the contour integrals and the command line receive, and they never see
SymPy. Each is kept in the disk cache of :mod:`.cache` and once per process in memory; SymPy and the
derivation modules are imported only inside the builders, which run on a cache miss, so a process
with a warm cache imports neither.
"""
from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

from nanoptera.errors import ModelError

from . import cache, exprdata
from .steps import PrintedStep, printed
from .generate import (AdvanceDelayFunctions, AmplitudeFunctions, DiatomicProfiles, FarFieldFunctions, Fn,
                       LambdaEstimate,
                       LightResponseFunctions, LocalInnerConstants, ModelFunctions, TurningPointConstants,
                       OuterSeriesFunctions, SingulantFunctions, TravellingWaveFunctions, WoodpileFunctions, function)

if TYPE_CHECKING:
    from .lattice import Model
    from .woodpile import WoodpileDerivation


def woodpile_functions(d: WoodpileDerivation) -> WoodpileFunctions:
    """Generate every number the formula of a resonator chain (e:woodpile_sn) prints from the derivation
    ``d`` (no cache); its force law's parameters (the woodpile's alpha, delta) lead every signature."""
    import sympy as sp

    from .symbols import c, eps, eta, k, xi

    lo = d.leading
    law = tuple(p for p in d.model.parameters if p not in (eta, k))
    x = sp.Symbol("x", real=True)
    re_chi = sp.re(sp.expand(d.singulant.subs(xi, x)))
    return WoodpileFunctions(
        u0=function((xi, *law, eps), lo.u0),
        du0=function((xi, *law, eps), sp.diff(lo.u0, xi)),
        c_eps=function((*law, eps), lo.c_eps),
        amplitude=function((*law, eps, eta, k, c), d.amplitude),
        amplitude_two_sided=function((*law, eps, eta, k, c), d.amplitude_two_sided),
        wavenumber=function((eta, k, c), d.wavenumber),
        exponent=function((eps, eta, k, c), sp.simplify(re_chi / eta)),
        Lambda=function((*law, k, c), d.inner.Lambda),
    )


@lru_cache(maxsize=None)
def woodpile(spec: str = "woodpile") -> WoodpileFunctions:
    """:func:`woodpile_functions` of :func:`.woodpile.derive` of a resonator model (default the
    woodpile), from the disk cache."""

    def build() -> WoodpileFunctions:
        from .woodpile import derive

        return woodpile_functions(derive(spec))

    return cache.cached(f"{_entry_name(spec)}-formula", build)


@lru_cache(maxsize=1)
def woodpile_dispersion() -> tuple[Fn, Fn]:
    """Acoustic and optical ``omega^2(q, alpha, delta, k, eta)`` of the linear woodpile chain (1:gov1-1:gov2)."""

    def build() -> tuple[Fn, Fn]:
        from .dispersion import dispersion_branches, q
        from .models import alpha, delta, eta, k, woodpile as model

        acoustic, optical = (function((q, alpha, delta, k, eta), b) for b in dispersion_branches(model()))
        return acoustic, optical

    return cache.cached("woodpile-dispersion", build)


@lru_cache(maxsize=1)
def woodpile_band_edge() -> Fn:
    """``band_edge(alpha, delta, k)``: top of the woodpile's acoustic branch with the resonators frozen
    (:func:`.woodpile.frozen_band_edge`)."""

    def build() -> Fn:
        from .models import alpha, delta, k
        from .woodpile import frozen_band_edge

        return function((alpha, delta, k), frozen_band_edge())

    return cache.cached("woodpile-band-edge", build)


@lru_cache(maxsize=1)
def diatomic_profiles() -> DiatomicProfiles:
    """:class:`DiatomicProfiles` of :func:`.diatomic.derive`, from the disk cache."""

    def build() -> DiatomicProfiles:
        import sympy as sp

        from .diatomic import derive
        from .models import delta, eps, xi

        lo = derive().leading
        args = (xi, delta, eps)
        return DiatomicProfiles(function(args, lo.u0), function(args, sp.diff(lo.u0, xi)),
                                function(args, lo.v0), function(args, sp.diff(lo.v0, xi)),
                                function((delta, eps), lo.c_eps))

    return cache.cached("diatomic-profiles", build)


@lru_cache(maxsize=1)
def diatomic_amplitude() -> AmplitudeFunctions:
    """:class:`AmplitudeFunctions` of :func:`.diatomic.far_field`, from the disk cache."""

    def build() -> AmplitudeFunctions:
        import sympy as sp

        from .diatomic import Lam, R, Theta, far_field, far_field_amplitude, interference_offset
        from .models import c, delta, eta

        ff = far_field()
        paper_offset = interference_offset(sp.I)  # the ratio printed in app:local1
        _, paper_amp = far_field_amplitude(ff.jump, paper_offset)
        args = (delta, eta, c, Lam, R, Theta)
        return AmplitudeFunctions(function(args, ff.envelope), function(args, ff.amplitude),
                                  function(args, paper_amp), float(ff.offset), float(paper_offset))

    return cache.cached("diatomic-amplitude", build)


@lru_cache(maxsize=1)
def diatomic_wavenumber() -> Fn:
    """The tail's wavenumber in e:diatomicamp, ``(delta, eta, c) -> Im chi'(xi -> -oo) / eta``
    (:func:`.diatomic.far_slope`): the singulant's alone, without the inner problem's Lambda."""

    def build() -> Fn:
        import sympy as sp

        from .diatomic import far_slope
        from .models import c, delta, eta

        return function((delta, eta, c), sp.im(far_slope()) / eta)

    return cache.cached("diatomic-wavenumber", build)


@lru_cache(maxsize=1)
def diatomic_singulant() -> SingulantFunctions:
    """:class:`SingulantFunctions` of :func:`.singulant.derive_singulant`, from the disk cache."""

    def build() -> SingulantFunctions:
        import sympy as sp

        from .models import c, delta, eps, xi
        from .singulant import at_singularity, derive_singulant, offset

        d = derive_singulant()
        args = (offset, delta, eps, c)
        local = {lab: at_singularity(d.quartic, s.location) for lab, s in d.singularities.items()}
        return SingulantFunctions(
            {lab: function((delta, eps), s.location, "mpmath") for lab, s in d.singularities.items()},
            {lab: function(args, q, "mpmath") for lab, q in local.items()},
            {lab: function(args, q.rewrite(sp.tanh)) for lab, q in local.items()},
            tuple(function((xi, delta, eps, c), r, "mpmath") for r in d.roots),
            function((delta, eps), d.c_eps, "mpmath"),
        )

    return cache.cached("diatomic-singulant", build)


@lru_cache(maxsize=1)
def diatomic_dispersion() -> tuple[Fn, Fn]:
    """Acoustic and optical ``omega^2(q, delta, eta)`` of the linearised diatomic chain
    (e:diatomic1-e:diatomic2)."""

    def build() -> tuple[Fn, Fn]:
        from .dispersion import dispersion_branches, q
        from .models import delta, diatomic as model, eta

        acoustic, optical = (function((q, delta, eta), b) for b in dispersion_branches(model()))
        return acoustic, optical

    return cache.cached("diatomic-dispersion", build)


@lru_cache(maxsize=None)
def diatomic_lambda(terms: int = 200, dps: int = 50, order: int = 16, label: str = "xi_1-") -> LambdaEstimate:
    """``Lambda c^2 / delta^(3/2)`` at ``label`` (e:Lambda), from the disk cache with every digit.

    Parameters
    ----------
    terms, dps, order
        Terms of (e:Lambda), mpmath working precision and Richardson order of
        :func:`.inner.extrapolate_diatomic_lambda`, which computes it on a miss.
    label
        ``"xi_1-"`` (real value) or ``"xi_1+"``.

    Returns
    -------
    LambdaEstimate
    """

    def build() -> LambdaEstimate:
        from .inner import extrapolate_diatomic_lambda

        return extrapolate_diatomic_lambda(terms, dps, order, label)

    return cache.cached(f"diatomic-lambda-{label}-{terms}-{dps}-{order}", build)


@lru_cache(maxsize=None)
def turning_point_constants(chain: str) -> TurningPointConstants | None:
    """:class:`TurningPointConstants` of the model ``chain`` (derive.inner.turning_point_inner and
    forcing_branch_inner), from the disk cache; None where its light equations are eliminated exactly."""

    def build() -> TurningPointConstants | None:
        from .inner import forcing_branch_inner, turning_point_inner
        from .models import alpha, chain_model, delta

        model = chain_model(chain)
        tp = turning_point_inner(model)
        if tp is None:
            return None
        branch, laws = forcing_branch_inner(model)
        return TurningPointConstants(function((alpha, delta), tp.level), _local(tp), _local(branch),
                                     tuple((float(h), float(phi)) for h, phi in laws))

    return cache.cached(f"{chain}-turning-point", build)


def _local(problem) -> LocalInnerConstants:
    import sympy as sp

    from .inner import extrapolate_turning_point_lambda

    est = extrapolate_turning_point_lambda(problem)
    power = sp.simplify(problem.offset - problem.forcing_exponent)
    if not power.is_integer:
        raise ArithmeticError(f"zeta^{power} in Lambda is not single-valued")
    return LocalInnerConstants(int(sp.fraction(problem.stiffness_exponent)[1]),
                               int(sp.fraction(problem.forcing_exponent)[1]), float(problem.singulant_exponent),
                               float(problem.beta), int(power), float(sp.N(problem.universal, 20)),
                               float(est.value), float(est.error_estimate))


def _advance_delay(system, args: tuple, law_args: tuple) -> AdvanceDelayFunctions:
    from .travelling_wave import force_law, y

    table = lambda M: [[function(args, M[i, j]) for j in range(M.shape[1])] for i in range(M.shape[0])]
    force, dforce = force_law(system.law)
    return AdvanceDelayFunctions(table(system.linear), table(system.nonlinear),
                                 [(f.strain, float(f.scale)) for f in system.forces],
                                 function((y, *law_args), force), function((y, *law_args), dforce),
                                 tuple(system.mirror))


def _opening(law, law_args: tuple) -> Fn | None:
    """The strain at which the law's contact bracket ``Max(z, 0)`` opens (a bond strained past it
    carries no force), as a function of the law's parameters; None for a law without one."""
    import sympy as sp

    from .symbols import r

    brackets = [m for m in law.atoms(sp.Max) if sp.S.Zero in m.args]
    if not brackets:
        return None
    roots = [sp.solve(sp.Add(*[a for a in b.args if a != 0]), r) for b in brackets]
    if any(len(root) != 1 for root in roots) or len({root[0] for root in roots}) != 1:
        raise ArithmeticError(f"the law {law} does not open at one strain")
    return function(law_args, roots[0][0])


@lru_cache(maxsize=None)
def travelling_wave_functions(spec: str | Model) -> TravellingWaveFunctions:
    """:class:`TravellingWaveFunctions` of a model (by name, ``derive.models.MODELS``, a model file, or
    object), from the disk cache; every function takes the model's parameters by name. A shipped
    model's entry is named by the model (its definition is among the derive sources the entry is
    keyed on), so a warm process reads it, and checks values against it, without SymPy; any other's
    by its fingerprint."""

    def build() -> TravellingWaveFunctions:
        from .leading_order import derive_leading_order
        from .models import model as find
        from .symbols import c, eps
        from .travelling_wave import (effective_travelling_wave, kappa, light_response, outer_series, tail_symbol,
                                      travelling_wave as system, x)

        found = find(spec)
        chain = found.chain_model()
        law_args = tuple(p.symbol for p in found.parameters)
        eff, outer = effective_travelling_wave(chain), outer_series(chain)
        args = (kappa, c, *chain.parameters)
        ad = lambda s_: _advance_delay(s_, args, law_args)
        return TravellingWaveFunctions(ad(system(chain)), ad(eff.system),
                                       [function(args, e) for e in eff.lift],
                                       [function(args, e) for e in tail_symbol(chain)],
                                       function((x, *law_args, eps), eff.kdv),
                                       function((*law_args, eps), derive_leading_order(chain).c_eps),
                                       None if outer is None else OuterSeriesFunctions(
                                           ad(outer.system), function(args, outer.coupling),
                                           function(args, outer.ratio), outer.kept),
                                       chain.spacing, _light_response(light_response(chain), law_args),
                                       tuple(str(p) for p in chain.parameters), tuple(str(p) for p in law_args),
                                       _opening(found.tension, law_args),
                                       tuple(function(law_args, d) for d in found.rest_slopes()),
                                       found.family.interfering)

    return cache.cached(f"{_entry_name(spec)}-travelling-wave", build)


def _entry_name(spec: str | Model) -> str:
    """A shipped model's name, else the model's name with its fingerprint (a file's model, read here)."""
    from .models import SHIPPED

    if isinstance(spec, str) and spec in SHIPPED:
        return spec
    from .models import model as find

    found = find(spec)
    return f"{found.name}-{found.fingerprint()}"


def _light_response(response, law_args: tuple) -> LightResponseFunctions | None:
    if response is None:
        return None
    from .symbols import eta
    from .travelling_wave import R0, R1, W0, W1

    import sympy as sp

    return LightResponseFunctions(function((R0, W0, *law_args), response.light),
                                  function((R0, W0, *law_args), sp.diff(response.light, W0)),
                                  function((R0, W0, R1, W1, *law_args), response.heavy),
                                  function((eta,), response.mass),
                                  tuple((float(w), float(s)) for w, s in response.mean))


@lru_cache(maxsize=None)
def model_functions(spec: str | Model) -> ModelFunctions:
    """:class:`ModelFunctions` of a model (by name, file or object), from the disk cache: what its
    simulations are built from."""

    def build() -> ModelFunctions:
        import sympy as sp

        from .dispersion import dispersion_branches, q
        from .lattice import contact_derivative, contact_potential
        from .leading_order import derive_leading_order
        from .models import model as find
        from .symbols import eps, r, xi

        found = find(spec)
        chain = found.chain_model()
        law_args = tuple(p.symbol for p in found.parameters)
        tension = found.tension  # with its contact brackets: the simulated bonds open, the analysed do not
        potential = contact_potential(tension, chain.law(0))
        lo = derive_leading_order(chain)
        profile = lambda e: function((xi, *law_args, eps), e)
        branches = sorted(dispersion_branches(chain), key=lambda b: float(b.subs(q, 0.1).subs(
            {p: 1.0 for p in chain.parameters})))
        acoustic, optical = (function((q, *chain.parameters), b) for b in branches)
        law = lambda what, expr: _law_function(found.name, what, (r, *law_args), expr)
        return ModelFunctions(law("force", -tension), law("stiffness", contact_derivative(tension)),
                              law("potential", potential),
                              function(law_args, sp.diff(tension, r, 2).subs(r, 0)),
                              profile(lo.u0), profile(sp.diff(lo.u0, xi)), profile(lo.v0), profile(sp.diff(lo.v0, xi)),
                              function((*law_args, eps), lo.c_eps), acoustic, optical)

    return cache.cached(f"{_entry_name(spec)}-model", build)


def _law_function(model: str, what: str, args: tuple, expr) -> Fn:
    """A force law's generated ``what`` (force, stiffness, potential); ModelError, one line, where
    its expression needs an operation the derived cache does not store (:mod:`.exprdata`: e.g. a
    potential in ``erf``), so the simulator cannot evaluate it."""
    fn = function(args, expr)
    try:
        exprdata.tree(fn)
    except TypeError as exc:
        raise ModelError(f"model {model}: the force law's {what} {str(expr)[:60]} cannot be evaluated by the "
                         f"simulator ({str(exc)[:100]})") from None
    return fn


@lru_cache(maxsize=None)
def far_field_functions(spec: str | Model) -> FarFieldFunctions | None:
    """:class:`FarFieldFunctions` of a period-two model (derive.far_field), from the disk cache; None
    where the derivation gives no far field (:func:`far_field_absence` says why)."""

    def build() -> FarFieldFunctions | None:
        from .derivation import derive
        from .far_field import InnerConstants, generated
        from .models import model as find

        if find(spec).family.linear_light:
            return None
        d = derive(spec)
        inner = d.far_field_inner()
        if inner is None:
            return None
        law = tuple(sorted(d.model.law.free_symbols, key=str))  # the force law's parameters
        try:
            return generated(d.slope_squared, d.shared.singularities, law, d.shared.leading.c_eps,
                             {lab: InnerConstants(i.singulant_squared, i.Lambda, i.p, i.beta) for lab, i in inner.items()})
        except ArithmeticError:  # no power of chi' up to the eighth is single-valued
            return None

    return cache.cached(f"{_entry_name(spec)}-far-field", build)


@lru_cache(maxsize=None)
def far_field_absence(spec: str | Model) -> str | None:
    """Why a period-two model has no far field on its KdV leading order (derive.derivation,
    ``far_field_absence``), from the disk cache; None where it has one, and for a resonator model."""

    def build() -> str | None:
        from .derivation import derive
        from .models import model as find

        return None if find(spec).family.linear_light else derive(spec).far_field_absence()

    return cache.cached(f"{_entry_name(spec)}-far-field-absence", build)


@lru_cache(maxsize=None)
def printed_derivation(spec: str | Model) -> tuple[PrintedStep, ...]:
    """The fullest derivation of a model (derive.derivation.steps_of), printed, from the disk cache."""

    def build() -> tuple[PrintedStep, ...]:
        from .derivation import steps_of

        return printed(steps_of(spec))

    return cache.cached(f"{_entry_name(spec)}-steps", build)
