"""Diatomic inner problem (app:local1): inner equation, series, matching and Lambda (labels cited)."""
import mpmath
import numpy as np
import pytest
import sympy as sp

from nanoptera import paper
from nanoptera.derive import inner, numeric
from nanoptera.derive.inner import jj, vhat, xb
from nanoptera.derive.models import c, delta, eps, xi
from nanoptera.derive.singulant import tau

PARAMS = [{delta: sp.Rational(13, 10), c: sp.Rational(19, 10)}, {delta: sp.Integer(7), c: sp.Rational(3, 5)}]
P = paper.printed


@pytest.fixture(scope="module")
def minus():
    return inner.diatomic_inner("xi_1-")


@pytest.fixture(scope="module")
def plus():
    return inner.diatomic_inner("xi_1+")


@pytest.fixture(scope="module")
def lam():
    return numeric.diatomic_lambda()


def test_inner_scaling_and_equation(minus):
    assert minus.scale_exponent == P("e:UVinner")  # xi - xi_1- = eta^(4/3) xi_bar
    # the derived equation is (e:innerequation) times c^2
    assert sp.simplify(minus.equation - c**2 * P("e:innerequation")) == 0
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
    # closed forms, by hand from the balance at s, s^2, s^3: -3 b1 = -2 kappa, -3 b2 = kappa p1 b1,
    # -3 b3 = kappa p2 b2 - b1^3 / 8 (the x^2 terms cancel between the two powers)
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
                # 40-digit arithmetic both ways; 1e-30 leaves 10 digits for the recurrence's round-off
                assert abs(bj - exact) < mpmath.mpf(10) ** -30 * abs(exact)


def test_local_singulant_and_matching_factor(minus):
    # chi ~ K (xi - xi_1-)^(3/4) (e:chiloc2), derived here from the inner equation, not from e:chiloc
    K = sp.simplify(P("e:chiloc2") / tau ** sp.Rational(3, 4))
    assert sp.simplify(minus.singulant_squared - K**2) == 0
    p, _ = inner.inner_singulant_squared(minus.equation)
    assert p * minus.scale_exponent == 1  # eta^2/chi^2 = O(1) <=> xi - xi_s = O(eta^(4/3))
    beta, _ = inner.lambda_matching_factor(minus.singulant_squared, p)
    assert beta == P("e:v_outer", "beta2")  # 3 beta_2/4 - 1/8 = 1
    assert sp.simplify(minus.matching_factor / P("e:Lambda", "factor")) == 1


@pytest.mark.parametrize("label", ["xi_1-", "xi_1+"])
def test_matching_identity_holds_on_the_approach_ray(label):
    """chi^(2j+3/2) sqrt(chi') = (sqrt(3)/2) K^(2j+2) zeta^(3j/2+1) with principal powers, arg zeta = -pi/2."""
    k2 = complex(sp.N(inner.diatomic_inner(label).singulant_squared.subs(PARAMS[0])))
    K = np.sqrt(k2)  # principal root: the sign for which Re(chi) > 0 on the real axis
    zeta = -0.37j
    chi, dchi = K * zeta**0.75, 0.75 * K * zeta**-0.25
    for j in (1, 2, 3):
        # complex powers in double, values ~1-100: round-off, 1e-12 bounds it
        assert chi ** (2 * j + 1.5) * np.sqrt(dchi) == pytest.approx(np.sqrt(3) / 2 * K ** (2 * j + 2) * zeta ** (1.5 * j + 1), rel=1e-12)


def test_scaled_lambda_is_parameter_free(minus):
    assert minus.scaled_factor.free_symbols == {jj}
    parts = inner.diatomic_partial_lambdas(minus, 4, 30)
    for vals in PARAMS:
        scale = (c**2 / delta ** sp.Rational(3, 2)).subs(vals)
        for j, aj in enumerate(minus.coefficients, 1):
            from_series = sp.N(aj.subs(vals) * minus.matching_factor.subs(vals).subs(jj, j) * scale, 30)
            # 30 digits both ways, so float() rounds both to the same double (1e-20: nearer than an ulp)
            assert float(from_series) == pytest.approx(float(parts[j - 1]), rel=1e-20)


def test_first_partial_values(lam):
    # closed forms in double against the 50-digit partials rounded to double: a few ulp, 1e-14 bounds them
    # j = 1: a_1 = 4 sqrt(delta) c^2/3 in (e:Lambda): 16384 / (135 sqrt(3 pi))
    assert float(lam.partials[0]) == pytest.approx(16384 / (135 * np.sqrt(3 * np.pi)), rel=1e-14)
    # j = 2: a_2 = -35 c^4/18, factor i^6 2^14 delta^(3/2) / (3^(5/2) c^6 Gamma(11/2))
    assert float(lam.partials[1]) == pytest.approx(35 / 18 * 2**14 / (3**2.5 * float(mpmath.gamma(5.5))), rel=1e-14)
    assert float(lam.partials[0]) > float(lam.partials[1]) > float(lam.partials[9]) > float(lam.value)  # f:Lambda: decreasing


def independent_partials(terms: int, dps: int, d_=mpmath.mpf(13) / 10, c_=mpmath.mpf(19) / 10) -> list:
    """Lambda_approx c^2/delta^(3/2) of (e:Lambda) for j = 1 .. terms, computed apart from the code:

    the coefficients of (e:v_inner) from the binomial series of (1 -+ x)^(3/2) with the powers x^n of
    x = sum b_j s^j tabulated (the code uses J. C. P. Miller's recurrence), a_j = 4 delta kappa^j b_j,
    kappa = c^2/(2 sqrt(delta)) (see test_first_coefficients_by_hand), times the printed factor of
    (e:Lambda), at a delta and c of their own (the scaled value is parameter-free)."""
    with mpmath.workdps(dps):
        binom = [mpmath.binomial(mpmath.mpf(3) / 2, n) for n in range(terms + 1)]
        b = [mpmath.mpf(0)] * (terms + 1)
        powers = [[mpmath.mpf(0)] * (terms + 1) for _ in range(terms + 1)]  # powers[n][m] = [s^m] x^n
        for m in range(1, terms + 1):
            for n in range(2, m + 1):
                powers[n][m] = mpmath.fdot(b[1:m - n + 2], powers[n - 1][m - 1:n - 2:-1])
            pj = (mpmath.mpf(3 * (m - 1)) / 2 + 1) * (mpmath.mpf(3 * (m - 1)) / 2 + 2)  # p_(m-1)
            lhs = -2 if m == 1 else pj * b[m - 1]  # kappa s (-2 + sum p_j b_j s^j) at s^m, kappa = 1
            odd = mpmath.fsum(binom[n] * powers[n][m] for n in range(3, m + 1, 2))
            b[m] = -(lhs + 2 * odd) / 3  # (1-x)^(3/2) - (1+x)^(3/2) = -2 sum_(n odd) C(3/2, n) x^n
            powers[1][m] = b[m]
        # i^(2j+2) = (-1)^(j+1), exactly (lambdify would take i^(2j+2) as a double complex power)
        printed = P("e:Lambda", "factor").subs(sp.I ** (2 * jj + 2), (-1) ** (jj + 1))
        assert not printed.has(sp.I)
        factor = sp.lambdify((jj, delta, c), printed, "mpmath")
        kappa = c_**2 / (2 * mpmath.sqrt(d_))
        return [4 * d_ * kappa**j * b[j] * factor(j, d_, c_) * c_**2 / d_ ** mpmath.mpf(1.5) for j in range(1, terms + 1)]


def test_converged_lambda_against_an_independent_computation(lam):
    """The code's limit against :func:`independent_partials` extrapolated by mpmath.richardson."""
    with mpmath.workdps(80):
        parts = independent_partials(100, 80)
        # richardson(first n) is the order-(n/2 - 1) extrapolate from its second half; its weights
        # reach ~1e30 at n = 100, so 80 digits leave ~50
        ref, fewer = mpmath.richardson(parts)[0], mpmath.richardson(parts[:80])[0]
        ref_error = abs(ref - fewer)
        assert ref_error < 1e-18  # the reference itself converged well past the code's claimed error
        assert abs(lam.value - ref) < lam.error_estimate + ref_error
        # and the partial values themselves: 50-digit code against 80-digit reference, 1e-45 leaves
        # 5 digits for round-off growth over 100 terms
        assert max(abs(p - q) / abs(p) for p, q in zip(parts, lam.partials)) < mpmath.mpf(10) ** -45


def test_printed_lambda_is_a_partial_value(lam):
    """The printed 38.41 (e:Lambda) agrees with the limit to 3 significant digits only: it is where the
    partial values (falling like Lambda + 1.86/j) stand near j ~ 90, below which they first drop at
    the j the report quotes (diatomic-discrepancies)."""
    printed = float(P("e:Lambda", "value"))
    assert lam.error_estimate < 1e-15
    assert abs(float(lam.value) - printed) < 0.05  # the printed value's 4th digit is off
    assert round(float(lam.value), 2) != printed  # ... and no rounding of the limit gives it
    with mpmath.workdps(80):
        parts = independent_partials(100, 80)
    crossing = next(j for j, p in enumerate(lam.partials, 1) if p < printed)
    assert crossing == next(j for j, p in enumerate(parts, 1) if p < printed)


def test_error_estimate_is_honest(lam):
    fewer = numeric.diatomic_lambda(terms=100)
    reference = numeric.diatomic_lambda(terms=300, dps=100, order=24)
    with mpmath.workdps(100):  # the error estimates are bounds, compared exactly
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
        # exactly 6 in the limit; the next order changes the ratio by O(s) = O(|xi_bar|^(-3/2)) = 1e-3,
        # log10 of it by ~4e-4: 0.01 bounds it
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
    value = numeric.diatomic_lambda(label="xi_1+")
    with mpmath.workdps(50):
        assert abs(value.value + 1j * lam.value) < lam.error_estimate
        # 50-digit partials both ways: 1e-40 leaves 10 digits for round-off
        assert all(abs(p + 1j * m) < 1e-40 * abs(m) for p, m in zip(value.partials, lam.partials))
