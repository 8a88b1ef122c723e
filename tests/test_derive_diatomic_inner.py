"""Diatomic inner problem (app:local1): inner equation, series, matching and Lambda (labels cited)."""
import mpmath
import numpy as np
import pytest
import sympy as sp

from nanoptera.derive import inner
from nanoptera.derive.inner import jj, vhat, xb
from nanoptera.derive.models import c, delta, eps, xi

PARAMS = [{delta: sp.Rational(13, 10), c: sp.Rational(19, 10)}, {delta: sp.Integer(7), c: sp.Rational(3, 5)}]


@pytest.fixture(scope="module")
def minus():
    return inner.diatomic_inner("xi_1-")


@pytest.fixture(scope="module")
def plus():
    return inner.diatomic_inner("xi_1+")


@pytest.fixture(scope="module")
def lam():
    return inner.diatomic_lambda()


def test_inner_scaling_and_equation(minus):
    assert minus.scale_exponent == sp.Rational(4, 3)  # xi - xi_1- = eta^(4/3) xi_bar (e:UVinner)
    # (e:innerequation) with c^2 moved to the left: c^2 (-8 delta/xi_bar^3 + v'') = (4d/x - v)^3/2 - (4d/x + v)^3/2
    w = 4 * delta / xb
    printed = c**2 * (-8 * delta / xb**3 + vhat(xb).diff(xb, 2)) - (w - vhat(xb)) ** sp.Rational(3, 2) + (w + vhat(xb)) ** sp.Rational(3, 2)
    assert sp.simplify(minus.equation - printed) == 0
    assert minus.rho == 1


def test_brackets_stay_in_right_half_plane_on_the_approach():
    """Re(delta + (u0(xi-1) - u0(xi+1))/2) > delta on Re(xi) = -+1, 0 <= Im(xi) < pi/eps: principal branch."""
    lo = inner._diatomic_leading_order()
    u0 = sp.lambdify((xi, delta, eps), lo.u0, "numpy")
    for e in (0.1, 0.5, 2.0):
        y = np.linspace(0, np.pi / e * (1 - 1e-6), 2001)
        for side in (-1, 1):
            z = side + 1j * y
            bracket = 1 + (u0(z - 1, 1, e) - u0(z + 1, 1, e)) / 2  # delta = 1
            assert bracket.real.min() > 1
            assert np.sign(bracket[-1].imag) == -side  # arrives with arg -> +pi/2 (xi_1-), -pi/2 (xi_1+)


def test_first_coefficients_by_hand(minus):
    """(e:v_inner) by the binomial series, typed here: x = v_hat xi_bar/(4 delta) = sum b_j s^j, s = xi_bar^(-3/2).

    (e:innerequation) / (4 delta/xi_bar)^(3/2): kappa s (-2 + sum p_j b_j s^j) = (1-x)^(3/2) - (1+x)^(3/2)
    with (1 +- x)^(3/2) = 1 +- 3x/2 + 3x^2/8 -+ x^3/16 + 3x^4/128 + ..., kappa = c^2/(2 sqrt(delta)).
    """
    s_, b1, b2, b3, kap = sp.symbols("s b1 b2 b3 kappa")
    x = b1 * s_ + b2 * s_**2 + b3 * s_**3
    binom = [1, sp.Rational(3, 2), sp.Rational(3, 8), -sp.Rational(1, 16)]
    one_minus, one_plus = (sum(cf * (sign * x) ** m for m, cf in enumerate(binom)) for sign in (-1, 1))
    p1, p2 = sp.Rational(5, 2) * sp.Rational(7, 2), 4 * 5  # p_j = (3j/2 + 1)(3j/2 + 2)
    balance = sp.expand(kap * s_ * (-2 + p1 * b1 * s_ + p2 * b2 * s_**2) - one_minus + one_plus)
    sol = sp.solve([balance.coeff(s_, m) for m in (1, 2, 3)], [b1, b2, b3], dict=True)[0]
    assert sol[b1] == 2 * kap / 3 and sol[b2] == -35 * kap**2 / 18 and sol[b3] == 1051 * kap**3 / 81
    kappa = c**2 / (2 * sp.sqrt(delta))
    assert sp.simplify(minus.kappa - kappa) == 0
    for j, bj in enumerate((sol[b1], sol[b2], sol[b3]), 1):
        assert sp.simplify(minus.coefficients[j - 1] - 4 * delta * bj.subs(kap, kappa)) == 0
    assert sp.simplify(minus.coefficients[0] - 4 * sp.sqrt(delta) * c**2 / 3) == 0  # a_1


@pytest.mark.parametrize("label", ["xi_1-", "xi_1+"])
def test_numeric_recurrence_matches_symbolic_series(label):
    prob = inner.diatomic_inner(label)
    kappa = sp.lambdify((delta, c), prob.kappa, "mpmath")
    coeffs = sp.lambdify((delta, c), [aj / (4 * delta) for aj in prob.coefficients], "mpmath")
    with mpmath.workdps(40):
        for vals in PARAMS:
            d_, c_ = (mpmath.mpf(vals[delta].p) / vals[delta].q, mpmath.mpf(vals[c].p) / vals[c].q)
            b = inner.inner_series_recurrence(len(prob.coefficients), kappa(d_, c_), 40)
            for bj, exact in zip(b, coeffs(d_, c_)):
                assert abs(bj - exact) < mpmath.mpf(10) ** -30 * abs(exact)


def test_local_singulant_and_matching_factor(minus):
    # chi ~ 4 sqrt(6) delta^(1/4) i (xi - xi_1-)^(3/4) / (3c) (e:chiloc2), with chi'^2 of (e:chiloc)
    K = 4 * sp.sqrt(6) * delta ** sp.Rational(1, 4) * sp.I / (3 * c)
    assert sp.simplify(minus.singulant_squared - K**2) == 0
    p, _ = inner.inner_singulant_squared(minus.equation)
    assert p * minus.scale_exponent == 1  # eta^2/chi^2 = O(1) <=> xi - xi_s = O(eta^(4/3))
    beta, _ = inner.lambda_matching_factor(minus.singulant_squared, p)
    assert beta == sp.Rational(3, 2)  # (e:v_outer): 3 beta_2/4 - 1/8 = 1
    printed = sp.I ** (2 * jj + 2) * 2 ** (5 * jj + 4) * delta ** (jj / 2 + sp.Rational(1, 2)) / (
        3 ** (jj + sp.Rational(1, 2)) * c ** (2 * jj + 2) * sp.gamma(2 * jj + sp.Rational(3, 2)))  # (e:Lambda)
    assert sp.simplify(minus.matching_factor / printed) == 1


@pytest.mark.parametrize("label", ["xi_1-", "xi_1+"])
def test_matching_identity_holds_on_the_approach_ray(label):
    """chi^(2j+3/2) sqrt(chi') = (sqrt(3)/2) K^(2j+2) zeta^(3j/2+1) with principal powers, arg zeta = -pi/2."""
    k2 = complex(sp.N(inner.diatomic_inner(label).singulant_squared.subs(PARAMS[0])))
    K = np.sqrt(k2)  # principal root: the sign for which Re(chi) > 0 on the real axis
    zeta = -0.37j
    chi, dchi = K * zeta**0.75, 0.75 * K * zeta**-0.25
    for j in (1, 2, 3):
        assert chi ** (2 * j + 1.5) * np.sqrt(dchi) == pytest.approx(np.sqrt(3) / 2 * K ** (2 * j + 2) * zeta ** (1.5 * j + 1), rel=1e-12)


def test_scaled_lambda_is_parameter_free(minus):
    assert minus.scaled_factor.free_symbols == {jj}
    parts = inner.diatomic_partial_lambdas(minus, 4, 30)
    for vals in PARAMS:
        scale = (c**2 / delta ** sp.Rational(3, 2)).subs(vals)
        for j, aj in enumerate(minus.coefficients, 1):
            from_series = sp.N(aj.subs(vals) * minus.matching_factor.subs(vals).subs(jj, j) * scale, 30)
            assert float(from_series) == pytest.approx(float(parts[j - 1]), rel=1e-20)


def test_first_partial_values(lam):
    # j = 1: a_1 = 4 sqrt(delta) c^2/3 in (e:Lambda): 16384 / (135 sqrt(3 pi))
    assert float(lam.partials[0]) == pytest.approx(16384 / (135 * np.sqrt(3 * np.pi)), rel=1e-14)
    # j = 2: a_2 = -35 c^4/18, factor i^6 2^14 delta^(3/2) / (3^(5/2) c^6 Gamma(11/2))
    assert float(lam.partials[1]) == pytest.approx(35 / 18 * 2**14 / (3**2.5 * float(mpmath.gamma(5.5))), rel=1e-14)
    assert float(lam.partials[0]) > float(lam.partials[1]) > float(lam.partials[9]) > float(lam.value)  # f:Lambda: decreasing


def test_converged_lambda_against_printed(lam):
    # The partial values fall like Lambda + 1.86/j: they round to the printed 38.41 for 73 <= j <= 119, the
    # limit rounds to 38.39. So the printed value agrees with the limit to 3 significant digits only.
    assert lam.error_estimate < 1e-15
    assert abs(float(lam.value) - 38.41) < 0.05
    assert round(float(lam.value), 2) == 38.39
    crossing = next(j for j, p in enumerate(lam.partials, 1) if p < 38.41)
    assert crossing == 91


def test_error_estimate_is_honest(lam):
    fewer = inner.diatomic_lambda(terms=100)
    reference = inner.diatomic_lambda(terms=300, dps=100, order=24)
    with mpmath.workdps(100):
        assert abs(fewer.value - lam.value) < fewer.error_estimate
        assert abs(lam.value - reference.value) < lam.error_estimate
    assert reference.error_estimate < lam.error_estimate < fewer.error_estimate


def test_series_is_asymptotic_as_xibar_to_infinity(minus):
    """Four terms of (e:v_inner) solve (e:innerequation) up to a relative residual O(s^4), s = xi_bar^(-3/2).

    That is small only as |xi_bar| -> infinity (slope 6 per decade), not as xi_bar -> 0.
    """
    vals = PARAMS[0]
    series = sum(a_j * xb ** (-(sp.Rational(3, 2) * j + 1)) for j, a_j in enumerate(minus.coefficients, 1))
    residual = sp.lambdify(xb, (minus.equation.subs(vhat(xb), series).doit() * xb**3).subs(vals), "mpmath")
    terms = [sp.lambdify(xb, (a_j * xb ** (-(sp.Rational(3, 2) * j + 1))).subs(vals), "mpmath")
             for j, a_j in enumerate(minus.coefficients, 1)]
    with mpmath.workdps(50):
        r1, r2 = abs(residual(-100j)), abs(residual(-1000j))
        assert float(mpmath.log10(r1 / r2)) == pytest.approx(6, abs=0.01)
        assert abs(terms[3](-100j)) < abs(terms[0](-100j)) * 1e-5
        assert abs(terms[3](-0.01j)) > abs(terms[0](-0.01j)) * 1e5  # xi_bar -> 0: the terms grow


def test_lambda_plus_is_minus_i_lambda_minus(minus, plus, lam):
    """Near xi_1+ the brackets are -(4 delta/xi_bar +- v_hat), continued with (-1)^(3/2) = e^(-3 i pi/2) = i.

    Mirror symmetry xi -> -conj(xi) (u_0 odd, real on the real axis) maps v_hat_- to
    -conj(v_hat_-(-conj(xi_bar))): a_j^+ = i^j a_j^-, and Lambda_1+ = -i Lambda_1- with sqrt(chi') principal
    on the real axis for both singulants.
    """
    assert plus.rho == -sp.I
    for j, (ap, am) in enumerate(zip(plus.coefficients, minus.coefficients), 1):
        assert sp.simplify(ap - sp.I**j * am) == 0
    value = inner.diatomic_lambda(label="xi_1+")
    with mpmath.workdps(50):
        assert abs(value.value + 1j * lam.value) < lam.error_estimate
        assert all(abs(p + 1j * m) < 1e-40 * abs(m) for p, m in zip(value.partials, lam.partials))
