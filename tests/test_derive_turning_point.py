"""The inner problem at a turning point of the light response on the exact core (derive.inner):
the stiffness's zero against e:chisquare, the outer terms against direct differentiation, the
matching exponent and the closed Lambda against the recurrence extrapolated on its own."""
import mpmath
import numpy as np
import pytest
import sympy as sp

from nanoptera.derive import inner, numeric
from nanoptera.derive.inner import F0, jj, kappa1
from nanoptera.derive.models import c, delta, diatomic, woodpile
from nanoptera.derive.travelling_wave import R0, W0, light_response


@pytest.fixture(scope="module")
def tp():
    return inner.turning_point_inner(diatomic())


@pytest.mark.slow  # the module's tp fixture derives the turning-point inner problem: ~26 s for its users
def test_level_is_where_the_chisquare_stiffness_vanishes(tp):
    """e:chisquare: chi'^2 c^2 = -3 (delta - r/2)^(1/2): the stiffness vanishes at r = 2 delta, as a square root."""
    level, k1, gamma = inner.light_stiffness_zero(light_response(diatomic()).light, R0, W0)
    assert level == tp.level == 2 * delta
    assert gamma == tp.stiffness_exponent == sp.Rational(1, 2)
    s = sp.Symbol("s", positive=True)
    assert sp.simplify(3 * sp.sqrt(delta - (2 * delta - s) / 2) - k1 * s**gamma) == 0


@pytest.mark.slow  # the module's tp fixture derives the turning-point inner problem: ~26 s for its users
def test_outer_terms_against_direct_differentiation(tp):
    """v_1 = -F0/K, v_(j+1) = -c^2 v_j''/K with K = kappa1 zeta^(1/2), differentiated directly, against
    a_j zeta^(-s_j) from the recurrence (j = 1..4)."""
    z = sp.Symbol("z", positive=True)
    K = kappa1 * sp.sqrt(z)
    v, a = -F0 / K, tp.first
    for j in range(1, 5):
        assert sp.simplify(v - a * z ** -tp.inner_exponent.subs(jj, j)) == 0
        v, a = sp.simplify(-c**2 * v.diff(z, 2) / K), a * tp.step.subs(jj, j)


@pytest.mark.slow  # the module's tp fixture derives the turning-point inner problem: ~26 s for its users
def test_matching_combination_is_independent_of_zeta(tp):
    """zeta^e chi^beta sqrt(chi') with chi = K_s zeta^p (principal powers, zeta > 0) does not depend on
    zeta: beta = -17/10 is what the inner and outer powers of (xi - xi_*) allow."""
    p, beta, e = (float(v) for v in (tp.singulant_exponent, tp.beta, tp.offset))
    Ks = 0.7 + 0.3j
    combo = [z**e * (Ks * z**p) ** beta * np.sqrt(p * Ks * z ** (p - 1)) for z in (1e-3, 0.1, 2.0)]
    assert combo == pytest.approx([combo[0]] * 3, rel=1e-12)
    assert tp.beta == sp.Rational(-17, 10)


@pytest.mark.slow  # the module's tp fixture derives the turning-point inner problem: ~26 s for its users
def test_closed_lambda_against_the_extrapolated_recurrence(tp):
    """U from SymPy's limit of the closed product against Richardson extrapolation of the recurrence
    iterated alone (120 terms, order 12): within its error estimate, itself below 1e-20."""
    est = inner.extrapolate_turning_point_lambda(tp)
    assert est.error_estimate < 1e-20
    with mpmath.workdps(50):
        assert abs(est.value - mpmath.mpf(sp.N(tp.universal, 50))) < 10 * est.error_estimate
    assert float(tp.universal) == pytest.approx(16 * 2**0.7 * np.sqrt(np.pi) / (25 * float(sp.gamma(sp.Rational(1, 5)) * sp.gamma(sp.Rational(3, 5)))), rel=1e-14)


@pytest.mark.slow  # ~8 s: the turning-point constants derived
def test_generated_constants_and_the_woodpile():
    """The cached numbers are the derivation's; the woodpile's light equation is eliminated exactly (none)."""
    t = numeric.turning_point_constants("diatomic")
    turning, branch = t.turning, t.branch
    assert (turning.branches, turning.forcing_branches, turning.p, turning.beta, turning.power) == (2, 1, 1.25, -1.7, 2)
    assert (branch.branches, branch.forcing_branches, branch.p, branch.beta, branch.power) == (1, 2, 1.0, -3.5, 2)
    assert t.level(1.5, 5.0) == pytest.approx(10.0)
    assert inner.turning_point_inner(woodpile()) is None
    assert numeric.turning_point_constants("woodpile") is None


def test_gamma_ratio_limit():
    """Legendre's duplication Gamma(2j + 1) = 4^j Gamma(j + 1/2) Gamma(j + 1) / sqrt(pi), read as a limit;
    and a ratio with no finite limit is refused."""
    j = sp.Symbol("j", positive=True, integer=True)
    assert inner.gamma_ratio_limit(sp.gamma(2 * j + 1) / (4**j * sp.gamma(j + sp.S.Half) * sp.gamma(j + 1)), j) \
        == 1 / sp.sqrt(sp.pi)
    with pytest.raises(ArithmeticError):
        inner.gamma_ratio_limit(sp.gamma(j + 1) / sp.gamma(j), j)


@pytest.mark.slow  # ~20 s: the diatomic derivation and the branch point's inner problem
def test_forcing_branch_point_inner_problem():
    """Where a heavy contact opens (r = 2 delta in one of the heavy accelerations' strains, e:diatomic1
    with the light particle at its eta = 0 place: (delta - r0/2)^(3/2) - (delta - r1/2)^(3/2)) the
    forcing is F0 zeta^(3/2) and K is regular: v_j = (-F0/kappa1) (-c^2/kappa1)^(j-1) (phi)_(2j-2)
    falling, so beta = -phi - 2 = -7/2 and U = Gamma(phi + 1) sin(pi (phi + 3)) / pi = 3 / (4 sqrt(pi))
    (reflection); the recurrence's Richardson extrapolation agrees."""
    branch, laws = inner.forcing_branch_inner(diatomic())
    h = 2 ** sp.Rational(-3, 2)
    assert laws == ((h, sp.Rational(3, 2)), (-h, sp.Rational(3, 2)))
    phi = branch.forcing_exponent
    assert (branch.stiffness_exponent, phi, branch.beta) == (0, sp.Rational(3, 2), sp.Rational(-7, 2))
    assert sp.simplify(branch.universal - sp.gamma(phi + 1) * sp.sin(sp.pi * (phi + 3)) / sp.pi) == 0
    est = inner.extrapolate_turning_point_lambda(branch)
    with mpmath.workdps(50):
        assert abs(est.value - mpmath.mpf(sp.N(branch.universal, 50))) < 10 * est.error_estimate + 1e-30
