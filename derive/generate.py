"""What a symbolic result becomes: :func:`function`, the one place a SymPy expression turns into a
Python function (``sympy.lambdify``), and the types of each chain's generated collections.

The collections themselves, disk-cached, are :mod:`.numeric`'s; their fields' annotations are the
types :mod:`.cache` holds an entry to. This module imports no derivation (the derivations import it),
and SymPy only inside :func:`function`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

if TYPE_CHECKING:
    import mpmath
    import sympy as sp

Fn = Callable[..., Any]


def function(args: sp.Basic | tuple[sp.Basic, ...], expr: sp.Basic, modules: str = "numpy") -> Fn:
    """The package's only call of ``sympy.lambdify``.

    Parameters
    ----------
    args
        The symbol, or tuple of symbols (applied functions allowed), that become the parameters.
    expr
        The expression to evaluate.
    modules
        ``"numpy"`` (broadcasting, float64) or ``"mpmath"`` (at the caller's working precision).

    Returns
    -------
    callable
        The generated function; :mod:`.cache` stores it as the tree of :mod:`.exprdata`, whose
        interpreter rebuilds it.
    """
    import sympy as sp

    return sp.lambdify(args, expr, modules)


@dataclass(frozen=True)
class WoodpileFunctions:
    """Generated numeric functions of the derivation of a resonator chain (the woodpile's; any other's
    signatures lead with its force law's parameters instead of ``alpha, delta``).

    Signatures (numpy broadcasting):

    * ``u0(xi, alpha, delta, eps)``, ``du0(xi, alpha, delta, eps)`` -- (1:u0) and its derivative;
    * ``c_eps(alpha, delta, eps)`` -- (1:u00);
    * ``amplitude(alpha, delta, eps, eta, k, c)`` -- one-sided tail of v (e:woodpile_sn);
      ``amplitude_two_sided`` the same halved;
    * ``wavenumber(eta, k, c)``, ``exponent(eps, eta, k, c)`` -- ``Re(chi)/eta`` on the real axis;
    * ``Lambda(alpha, delta, k, c)`` -- (A:Lambda), complex.
    """

    u0: Fn
    du0: Fn
    c_eps: Fn
    amplitude: Fn
    amplitude_two_sided: Fn
    wavenumber: Fn
    exponent: Fn
    Lambda: Fn


@dataclass(frozen=True)
class DiatomicProfiles:
    """Generated leading order (e:leading): ``u0, du0, v0, dv0 (xi, delta, eps)``, the heavy and light
    profiles and their derivatives, and the wave speed ``c_eps(delta, eps)``."""

    u0: Fn
    du0: Fn
    v0: Fn
    dv0: Fn
    c_eps: Fn


@dataclass(frozen=True)
class AmplitudeFunctions:
    """Generated ``envelope`` and ``amplitude(delta, eta, c, Lambda_scaled, R, Theta)`` (e:diatomicamp),
    with the derived interference phase and with the phase of the paper's Lambda_1+ = i Lambda_1-."""

    envelope: Fn
    amplitude: Fn
    amplitude_paper_phase: Fn
    offset: float
    paper_offset: float


@dataclass(frozen=True)
class SingulantFunctions:
    """Generated pieces of :class:`.singulant.DiatomicSingulant`.

    * ``location[label](delta, eps)`` -- ``xi_1-``, ``xi_1+`` (e:xi), mpmath;
    * ``quartic[label](s, delta, eps, c)`` -- ``chi'^4`` at ``xi = xi_s + s`` (mpmath), and
      ``quartic_np`` the same with numpy;
    * ``roots[i](xi, delta, eps, c)`` -- the roots of e:chisquare (mpmath; use at real ``xi``);
    * ``c_eps(delta, eps)`` -- (e:leading), mpmath.
    """

    location: dict[str, Fn]
    quartic: dict[str, Fn]
    quartic_np: dict[str, Fn]
    roots: tuple[Fn, ...]
    c_eps: Fn


@dataclass(frozen=True)
class FarFieldFunctions:
    """Generated pieces of a period-two model's far field on its KdV leading order (:mod:`.far_field`),
    each singularity's by its label, every function taking the law's parameters by name:

    * ``power``: ``n`` with ``chi'^n`` single-valued (e:chisquare);
    * ``location[label](epsilon)``: ``xi_s`` (e:xi), in the upper half plane;
    * ``slope_power[label](s, epsilon, c)``: ``chi'^n`` at ``xi = xi_s + s``, accurate as ``s -> 0``;
      ``slope_squared[label]`` the same for ``chi'^2`` (principal branches: read on the real axis);
    * ``singulant_squared[label](c)``: ``K^2`` of ``chi ~ K (xi - xi_s)^p`` (e:chiloc1);
      ``Lambda[label](c)``: the inner problem's Lambda for the principal root ``K`` (e:Lambda);
    * ``p[label]``, ``beta[label]``: the local power and the late-order exponent (e:v_outer);
    * ``c_eps(epsilon)``: the leading order's speed (e:leading).
    """

    power: int
    location: dict[str, Fn]
    slope_power: dict[str, Fn]
    slope_squared: dict[str, Fn]
    singulant_squared: dict[str, Fn]
    Lambda: dict[str, Fn]
    p: dict[str, float]
    beta: dict[str, float]
    c_eps: Fn


@dataclass(frozen=True)
class LambdaEstimate:
    """Extrapolated ``Lambda c^2 / delta^(3/2)`` (e:Lambda, f:Lambda).

    ``error_estimate`` is the change of the extrapolate when the number of terms is halved (plus
    the round-off of the extrapolation weights); ``partials`` are the values ``beta_j G_j`` of
    (e:Lambda) at ``j = 1 .. terms``.
    """

    value: mpmath.mpf | mpmath.mpc
    error_estimate: mpmath.mpf
    terms: int
    partials: list[mpmath.mpf | mpmath.mpc]


@dataclass(frozen=True)
class AdvanceDelayFunctions:
    """Generated Fourier symbols of a travelling-wave system ``A(kappa) r^ + B(kappa) G^ = 0``
    (:class:`.travelling_wave.TravellingWaveSystem`).

    * ``linear[i][j]``, ``nonlinear[i][f]`` ``(kappa, c, model parameters)`` -- ``A_ij``, ``B_if``
      (constants are returned as scalars: broadcast them);
    * ``forces[f] = (j, scale)``: force ``f`` is ``G_f = force(scale r_j, law parameters)``;
    * ``force(y, law parameters)`` -- ``T(0) - T(y)``; ``dforce`` its derivative in ``y``;
    * ``mirror[j]``: the strain that reflection ``x -> -x`` maps strain ``j`` onto.
    """

    linear: list[list[Fn]]
    nonlinear: list[list[Fn]]
    forces: list[tuple[int, float]]
    force: Fn
    dforce: Fn
    mirror: tuple[int, ...]


@dataclass(frozen=True)
class TravellingWaveFunctions:
    """A chain's travelling waves, generated (:mod:`.travelling_wave`).

    * ``system``: the finite-eta system; ``effective``: the eta = 0 effective heavy chain;
    * ``lift[j](kappa, ...)``: ``r_j^ / r^`` at eta = 0 (the finite-eta strains of the eta = 0 wave);
    * ``tail[j](kappa, ...)``: the measured tail signal's symbol per strain (``tail^ = sum_j T_j r_j^``);
    * ``kdv(x, law parameters, eps)``: the KdV leading order's heavy strain (1:u0, e:leading);
    * ``c_eps(law parameters, eps)``: the speed eps stands for (1:u00, e:leading);
    * ``outer``: the outer expansion in eta^2 (:class:`.travelling_wave.OuterSeries`), None where
      no strain's equation is free of contact forces;
    * ``spacing``: the heavy spacing in sites, over which the eta = 0 strain is taken;
    * ``light``: the light particles' equations (:class:`.travelling_wave.LightResponse`) where they
      cannot be eliminated, else None;
    * ``parameters``: the model's parameters' names (the force law's, then the family's), which the
      symbols take besides ``kappa`` and ``c``; ``law_parameters``: the force law's, which the force,
      ``kdv``, ``c_eps`` and the light equations take;
    * ``opening(law parameters)``: the strain at which a bond's contact opens, None where it never does;
    * ``rest(law parameters)``: ``T'(0)`` and ``T''(0)``, whose signs say whether the rest state has a
      KdV long-wave limit (derive.parameters.check_rest_state);
    * ``interfering``: whether two singularities' contributions interfere in the tail (the family's).
    """

    system: AdvanceDelayFunctions
    effective: AdvanceDelayFunctions
    lift: list[Fn]
    tail: list[Fn]
    kdv: Fn
    c_eps: Fn
    outer: OuterSeriesFunctions | None
    spacing: int
    light: LightResponseFunctions | None
    parameters: tuple[str, ...]
    law_parameters: tuple[str, ...]
    opening: Fn | None
    rest: tuple[Fn, Fn]
    interfering: bool


@dataclass(frozen=True)
class LightResponseFunctions:
    """Generated :class:`.travelling_wave.LightResponse`: ``light(r0, w0, law parameters)``, its
    derivative ``dlight`` in ``w0``, ``heavy(r0, w0, r1, w1, law parameters)``, ``mass(eta)``, and
    ``mean``: the eta = 0 light position's (weight, shift) pairs over the heavy displacements."""

    light: Fn
    dlight: Fn
    heavy: Fn
    mass: Fn
    mean: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class LocalInnerConstants:
    """Generated :class:`.inner.TurningPointInner` of one kind of singular point of the light response:
    ``K ~ zeta^gamma`` and the forcing ``~ zeta^phi`` (``branches``: the denominators of ``gamma`` and
    ``phi``, the branches the numerics continue), ``chi ~ zeta^p``, the late-order ``beta``, and
    ``power`` ``e - phi`` and ``universal`` ``U`` of ``Lambda = U (S / c^2) zeta^power chi^beta
    sqrt(chi')`` (``S`` the forcing's singular part at ``zeta``); ``U``'s Richardson extrapolation
    from the recurrence alone and its error estimate check the closed form."""

    branches: int
    forcing_branches: int
    p: float
    beta: float
    power: int
    universal: float
    extrapolated: float
    error_estimate: float


@dataclass(frozen=True)
class TurningPointConstants:
    """The light response's singular points on an exact core: the heavy strain ``level(alpha, delta)``
    at which the light stiffness vanishes, the inner problems at its zero (``turning``) and at the
    forcing's branch points (``branch``, where a heavy neighbour's contact opens), and the heavy
    acceleration's singular part ``h (level - r)^phi`` in its strains ``r0``, ``r1`` (``laws``)."""

    level: Fn
    turning: LocalInnerConstants
    branch: LocalInnerConstants
    laws: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class OuterSeriesFunctions:
    """Generated :class:`.travelling_wave.OuterSeries`: ``system`` (the kept strains, ``linear`` the
    base symbol), ``coupling`` and ``ratio`` ``(kappa, c, model parameters)``: the kept strains'
    symbol is ``base + coupling * sum_m ratio^m``; ``kept``: their indices among the finite-eta strains."""

    system: AdvanceDelayFunctions
    coupling: Fn
    ratio: Fn
    kept: tuple[int, ...]


@dataclass(frozen=True)
class ModelFunctions:
    """Generated functions a simulation of any model takes (derive.lattice, derive.leading_order,
    derive.dispersion), the force law's parameters by name:

    * ``force(r, law)``: the bond's compressive force ``-T(r)``; ``stiffness(r, law)``: ``T'(r)``;
      ``potential(r, law)``: ``int_0^r (T(s) - T(0)) ds`` (the chain's energy), all three with the
      law's contact brackets, so finite past a contact's opening; ``curvature(law)``:
      ``T''(0)``, whose sign is the solitary wave's polarity (the law as the analysis takes it);
    * ``u0``, ``du0``, ``v0``, ``dv0`` ``(xi, law, epsilon)``: the leading order and its derivatives
      (1:u0, 1:v0, e:leading); ``c_eps(law, epsilon)``: its speed;
    * ``acoustic``, ``optical`` ``(q, model parameters)``: ``omega^2`` of the linear chain's branches.
    """

    force: Fn
    stiffness: Fn
    potential: Fn
    curvature: Fn
    u0: Fn
    du0: Fn
    v0: Fn
    dv0: Fn
    c_eps: Fn
    acoustic: Fn
    optical: Fn
