"""Every derived woodpile coefficient against the paper's printed expression (labels cited)."""
import numpy as np
import pytest
import sympy as sp

from nanoptera.derive import inner, woodpile
from nanoptera.derive.models import alpha, c, delta, eps, eta, k, xi


@pytest.fixture(scope="module")
def d():
    return woodpile.derive()


def same(a, b):
    return sp.simplify(sp.powsimp(sp.expand(a - b), force=True)) == 0


def test_leading_order_u0_v0(d):
    printed = -delta * eps / (alpha - 1) * sp.tanh(eps * xi)  # (1:u0)
    assert same(d.leading.u0, printed)
    assert same(d.leading.v0, printed)  # (1:v0): v0 = u0 (1:leading)


def test_wave_speed(d):
    printed = delta ** ((alpha - 1) / 2) * sp.sqrt(alpha) + sp.sqrt(alpha) / 6 * eps**2 * delta ** ((alpha - 1) / 2)
    assert same(d.leading.c_eps, printed)  # c_eps below (1:u00)
    assert same(d.leading.c0_squared, alpha * delta ** (alpha - 1))  # c_0^2 = (2R)^2 alpha delta^(alpha-1), 2R = 1


def test_kdv_balance_matches_printed_coefficients(d):
    """(1:kdv) in travelling-wave form: c_2 W'' = c0^2/12 W'''' - sigma W' W'' with 2R = 1."""
    from nanoptera.derive.leading_order import W, c2, z
    c0sq = alpha * delta ** (alpha - 1)
    R = sp.Rational(1, 2)
    gamma_c0 = c0sq * R**2 / 6  # c_0 gamma = c_0^2 R^2 / 6
    sigma = 2 * (alpha - 1) * c0sq * R / delta
    printed = c2 * W(z).diff(z, 2) - 2 * gamma_c0 * W(z).diff(z, 4) + sigma * W(z).diff(z) * W(z).diff(z, 2)
    assert same(d.leading.kdv_balance, printed)


def test_singularity_and_local_behaviour(d):
    up = next(s for s in d.singularities if s.label == "xi_0+")
    assert same(up.location, sp.I * sp.pi / (2 * eps))  # xi_0+ = i pi / 2 eps
    assert same(up.residue, -delta / (alpha - 1))  # (1:u0loc)


def test_late_order_balance(d):
    assert d.balance.beta_gap == 2  # beta_2 = beta_1 + 2, below (2:ansatz)
    chi_p = sp.Symbol("chip")
    from nanoptera.derive.late_order import chi
    eq = d.balance.singulant_equation.subs(chi(xi).diff(xi), chi_p)
    assert set(sp.solve(eq, chi_p)) == {sp.I * sp.sqrt(k) / c, -sp.I * sp.sqrt(k) / c}  # c^2 chi'^2 = -k
    assert same(d.singulant, sp.I * sp.sqrt(k) * (xi - sp.I * sp.pi / (2 * eps)) / c)  # (2:singulant)
    assert sp.diff(d.prefactor, xi) == 0  # V constant
    assert d.beta2 == 1


def test_inner_recurrence_and_lambda(d):
    a1 = 2 * delta * c**2 / (k * (alpha - 1))  # (recur)
    assert same(d.inner.first_coefficient, a1)
    j = inner.jj
    printed_rec = (2 * j + 2) * (2 * j + 1) * c**2 * inner.a(j) + k * inner.a(j + 1)  # (recur)
    assert same(d.inner.recurrence * c**2, printed_rec)
    printed_aj = delta / (alpha - 1) * (-1) ** (j + 1) * (c**2 / k) ** j * sp.gamma(2 * j + 1)  # (series_app)
    assert same(sp.gammasimp(d.inner.coefficients - printed_aj), 0)
    assert same(d.inner.Lambda, -sp.I * delta * sp.sqrt(k) / ((alpha - 1) * c))  # (1:Lambda), (A:Lambda)


def test_lambda_from_recurrence_to_high_order(d):
    """The recurrence iterated in mpmath to j = 60 gives Lambda_+ at every order (A:Lambda)."""
    vals = {alpha: 1.5, delta: 5, k: 1.3, c: 1.8}
    kappa = sp.I * sp.sqrt(k) / c
    parts = inner.partial_lambdas(d.inner.recurrence, d.inner.first_coefficient, vals, 60, kappa)
    closed = complex(sp.N(d.inner.Lambda.subs(vals)))
    # 30-digit start value; the recurrence multiplies by exact rationals, so only round-off grows
    assert max(abs(complex(p) - closed) for p in parts) < 1e-12 * abs(closed)


def test_stokes_jump_and_amplitude(d):
    Lam = -sp.I * delta * sp.sqrt(k) / ((alpha - 1) * c)
    assert same(d.jump, sp.I * sp.pi * Lam / eta)  # [A] = i pi Lambda / eta
    printed = 2 * delta * sp.pi * sp.sqrt(k) / ((alpha - 1) * eta * c) * sp.exp(-sp.pi * sp.sqrt(k) / (2 * c * eps * eta))
    assert same(d.amplitude, printed)  # (e:woodpile_sn)
    assert same(d.amplitude_two_sided, printed / 2)  # two-sided: half, end of s:woodstokes
    assert same(d.wavenumber, sp.sqrt(k) / (c * eta))  # cos(xi sqrt(k) / (c eta))


def test_optimal_truncation(d):
    from nanoptera.derive.stokes import rho
    # (e:optimal_result): N_opt = |chi|/(2 eta) + O(1)
    assert sp.limit(d.n_opt * eta / rho, eta, 0) == sp.Rational(1, 2)


def test_far_field_is_this4(d):
    x = sp.Symbol("x", real=True)
    printed = delta * sp.pi * sp.sqrt(k) / ((alpha - 1) * c * eta) * sp.exp(
        -sp.I * sp.sqrt(k) * (x - sp.I * sp.pi / (2 * eps)) / (c * eta))
    printed = printed + sp.conjugate(printed)  # (this4)
    got = d.far_field.subs(xi, x)
    for val in (-3.0, 0.0, 2.5):
        subs = {x: val, alpha: 1.5, delta: 5, eps: 0.3, eta: 0.4, k: 1, c: 1.86}
        assert complex(sp.N(got.subs(subs))) == pytest.approx(complex(sp.N(printed.subs(subs))), rel=1e-12)


def test_generated_functions_match_the_symbols(d):
    """lambdify reproduces the symbolic amplitude (guards the generation step, not the physics)."""
    f = woodpile.numeric()
    subs = {alpha: 2.0, delta: 7.5, eps: 0.25, eta: 0.3, k: 1.0, c: 2.0}
    assert f.amplitude(2.0, 7.5, 0.25, 0.3, 1.0, 2.0) == pytest.approx(float(d.amplitude.subs(subs)), rel=1e-13)


def test_dispersion_against_hand_built_dynamical_matrix():
    """Branches from SymPy vs eigenvalues of the 2x2 dynamical matrix written out by hand."""
    acoustic, optical = woodpile.dispersion()
    a_, d_, k_, h_ = 1.5, 5.0, 1.0, 0.4
    K = a_ * d_ ** (a_ - 1)
    for q in (0.3, 1.0, 2.5):
        D = np.array([[4 * K * np.sin(q / 2) ** 2 + k_, -k_], [-k_ / h_**2, k_ / h_**2]])
        ev = np.sort(np.linalg.eigvals(D).real)
        assert [acoustic(q, a_, d_, k_, h_), optical(q, a_, d_, k_, h_)] == pytest.approx(ev, rel=1e-12)
