"""The period-two FPUT chain's inner problem (derive.inner.linear, app:local1): the dominant balance
of its light equation near a pole of the leading order is linear (the squares of its brackets differ
by a term linear in v_hat), so Lambda has a closed form; it is checked against the recurrence's own
coefficients, iterated numerically and extrapolated (e:Lambda), which share nothing with the closed
form and its limit but the inner equation."""
import mpmath
import pytest
import sympy as sp

from nanoptera.derive.inner.diatomic import diatomic_inner_equation
from nanoptera.derive.inner.linear import a, linear_inner_problem
from nanoptera.derive.inner.local import jj, richardson_limit
from nanoptera.derive.leading_order import derive_leading_order
from nanoptera.derive.models import chain_model
from nanoptera.derive.singularities import nearest_singularities
from nanoptera.derive.symbols import c

C = mpmath.mpf("1.42")  # a speed above the chain's sound speed 1: Lambda is a function of c alone


@pytest.fixture(scope="module")
def fput():
    model = chain_model("fput-diatomic")
    leading = derive_leading_order(model)
    sings = {s.label: s for s in nearest_singularities(leading.v0, {0: "1", -1: "0"})}
    return {label: diatomic_inner_equation(model, leading, sings[label]) for label in ("xi_1-", "xi_1+")}


@pytest.mark.parametrize("label, k2", [("xi_1-", -16 / c**2), ("xi_1+", 16 / c**2)])
def test_the_fput_inner_balance_is_linear_with_the_outer_exponent(fput, label, k2):
    """q = 2: the law ~ r^2 at large strain, so eta^2 c^2 v''/ell^3 ~ ell^-2; chi'^2 ~ -4/(c^2 zeta)
    at xi_1- (the printed derivation's e:chiloc2), so chi ~ K zeta^(1/2), and the series matches the
    outer terms' beta_2 = 5/2 (1:Lambda, e:v_outer, printed by derive.derivation)."""
    q, equation = fput[label]
    problem = linear_inner_problem(equation)
    assert q == 2
    assert problem.p == sp.Rational(1, 2) and sp.simplify(problem.singulant_squared - k2) == 0
    assert problem.beta == sp.Rational(5, 2)


@pytest.mark.parametrize("label", ["xi_1-", "xi_1+"])
def test_fput_lambda_is_the_limit_of_the_recurrences_partial_values(fput, label):
    problem = linear_inner_problem(fput[label][1])
    step = sp.lambdify((jj, c), sp.solve(problem.recurrence, a(jj + 1))[0].subs(a(jj), 1), "mpmath")
    factor = sp.lambdify((jj, c), problem.matching_factor, "mpmath")
    with mpmath.workdps(40):
        aj, partials = mpmath.mpf(sp.N(problem.first_coefficient.subs(c, 1.42), 40)), []
        for j in range(1, 121):
            partials.append(aj * factor(j, C))
            aj *= step(j, C)
        value, _ = richardson_limit(partials, 12)
        exact = mpmath.mpmathify(complex(sp.N(problem.Lambda.subs(c, sp.Rational(142, 100)), 30)))
    # 120 terms extrapolated at order 12: the 1/j corrections leave ~1e-15 of the limit (40 digits kept)
    assert abs(value - exact) < 1e-12 * abs(exact)
    # by hand: a_j = -(c^2/2) prod_(m<j) (-c^2 (m+1)(m+2)/4), F_j = K^(2j+3)/(sqrt(2) Gamma(2j+5/2)),
    # K^2 = -+16/c^2; the duplication formula leaves |Lambda| = 16 sqrt(pi)/c^3
    assert abs(exact) == pytest.approx(float(16 * mpmath.sqrt(mpmath.pi) / C**3), rel=1e-14)
