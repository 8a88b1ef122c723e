"""Every derived woodpile coefficient against the paper's printed expression (``nanoptera.paper``, by label)."""
import numpy as np
import pytest
import sympy as sp
from conftest import same

from nanoptera import paper
from nanoptera.derive import inner, numeric, woodpile
from nanoptera.derive.models import alpha, c, delta, eps, eta, k, xi

P = paper.printed
HALF = {paper.R_bead: sp.Rational(1, 2)}  # the lattice spacing 2R = 1


@pytest.fixture(scope="module")
def d():
    return woodpile.derive()


def test_leading_order_u0_v0(d):
    assert same(d.leading.u0, P("1:u0"))
    assert same(d.leading.v0, P("1:v0"))  # v0 = u0 (1:leading)


def test_wave_speed(d):
    assert same(d.leading.c_eps, P("1:u00", "c_eps"))
    assert same(d.leading.c0_squared, P("1:kdv", "c0").subs(HALF) ** 2)


def test_kdv_balance_matches_printed_coefficients(d):
    """The long-wave equation above (1:kdv), u_tt = c0^2 u_xx + 2 c0 gamma u_xxxx - sigma u_x u_xx, in
    travelling-wave form u = W(x - c t), c^2 = c0^2 + c_2: c_2 W'' - 2 c0 gamma W'''' + sigma W' W''
    vanishes, with the printed c0, gamma and sigma at 2R = 1."""
    from nanoptera.derive.leading_order import W, c2, z
    c0, gamma, sigma = (P("1:kdv", n).subs(HALF) for n in ("c0", "gamma", "sigma"))
    printed = c2 * W(z).diff(z, 2) - 2 * c0 * gamma * W(z).diff(z, 4) + sigma * W(z).diff(z) * W(z).diff(z, 2)
    assert same(d.leading.kdv_balance, printed)


def test_singularity_and_local_behaviour(d):
    up = next(s for s in d.singularities if s.label == "xi_0+")
    assert same(up.location, P("1:u0loc", "xi_0+"))
    assert same(up.residue, P("1:u0loc", "residue"))


def test_late_order_balance(d):
    from nanoptera.derive.late_order import chi
    assert d.balance.beta_gap == P("2:ansatz", "beta_gap")
    chi_p = sp.Symbol("chip")
    eq = d.balance.singulant_equation.subs(chi(xi).diff(xi), chi_p)
    slope = P("2:singulant", "slope")
    assert set(sp.solve(eq, chi_p)) == {slope, -slope}  # c^2 chi'^2 = -k, text above (2:singulant)
    assert same(d.singulant, P("2:singulant", "chi"))
    assert sp.diff(d.prefactor, xi) == 0  # V constant (text below 2:singulant)
    assert d.beta2 == P("2:singulant", "beta2")


def test_inner_recurrence_and_lambda(d):
    assert same(d.inner.first_coefficient, P("recur", "v_1"))
    assert same(d.inner.recurrence * c**2, P("recur", "recurrence"))
    assert same(sp.gammasimp(d.inner.coefficients - P("series_app")), 0)
    assert same(d.inner.Lambda, P("1:Lambda"))
    assert same(d.inner.Lambda, P("A:Lambda", "Lambda_+"))


def test_lambda_from_recurrence_to_high_order(d):
    """The recurrence iterated in mpmath to j = 60 gives the printed Lambda_+ at every order (A:Lambda)."""
    vals = {alpha: 1.5, delta: 5, k: 1.3, c: 1.8}
    kappa = sp.I * sp.sqrt(k) / c
    parts = inner.partial_lambdas(d.inner.recurrence, d.inner.first_coefficient, vals, 60, kappa)
    closed = complex(sp.N(P("A:Lambda", "Lambda_+").subs(vals)))
    # 30-digit start value; the recurrence multiplies by exact rationals, so only round-off grows:
    # 1e-12 is the double rounding of complex(p) (1e-16) with a margin of 1e4 for that growth
    assert max(abs(complex(p) - closed) for p in parts) < 1e-12 * abs(closed)


def test_stokes_jump_and_amplitude(d):
    assert same(d.jump, P("this3", "jump"))
    assert same(d.amplitude, P("e:woodpile_sn", "amplitude"))
    assert same(d.amplitude_two_sided, P("e:woodpile_sn", "two_sided"))
    assert same(d.wavenumber, P("e:woodpile_sn", "wavenumber"))


def test_optimal_truncation(d):
    """(e:optimal_result): N_opt = |chi|/(2 eta) + omega. The derived N_opt has the same 1/eta term
    and an eta-free rest (the paper's omega in [0, 1) rounds to an integer and is not derived)."""
    rest = sp.expand(d.n_opt - P("e:optimal_result").subs(paper.omega, 0))
    assert eta not in rest.free_symbols and not rest.has(sp.oo, sp.zoo, sp.nan)


def test_far_field_is_this4(d):
    x = sp.Symbol("x", real=True)
    got, printed = d.far_field.subs(xi, x), P("this4").subs(xi, x)
    for val in (-3.0, 0.0, 2.5):
        subs = {x: val, alpha: 1.5, delta: 5, eps: 0.3, eta: 0.4, k: 1, c: 1.86}
        # two 15-digit evaluations of the same O(1) terms: 1e-12 is their round-off with a margin
        assert complex(sp.N(got.subs(subs))) == pytest.approx(complex(sp.N(printed.subs(subs))), rel=1e-12)


def test_generated_functions_match_the_symbols(d):
    """lambdify reproduces the symbolic amplitude (guards the generation step, not the physics)."""
    f = numeric.woodpile()
    subs = {alpha: 2.0, delta: 7.5, eps: 0.25, eta: 0.3, k: 1.0, c: 2.0}
    # one double evaluation of a product of powers and an exp against SymPy's: a few ulp; 1e-13 bounds it
    assert f.amplitude(2.0, 7.5, 0.25, 0.3, 1.0, 2.0) == pytest.approx(float(d.amplitude.subs(subs)), rel=1e-13)


def test_dispersion_against_hand_built_dynamical_matrix():
    """Branches from SymPy vs eigenvalues of the 2x2 dynamical matrix written out by hand."""
    acoustic, optical = numeric.woodpile_dispersion()
    a_, d_, k_, h_ = 1.5, 5.0, 1.0, 0.4
    stiff = a_ * d_ ** (a_ - 1)
    for q in (0.3, 1.0, 2.5):
        D = np.array([[4 * stiff * np.sin(q / 2) ** 2 + k_, -k_], [-k_ / h_**2, k_ / h_**2]])
        ev = np.sort(np.linalg.eigvals(D).real)
        # the same eigenvalues by two double computations (closed-form roots, LAPACK): round-off of
        # entries ~10, so 1e-12 relative bounds it
        assert [acoustic(q, a_, d_, k_, h_), optical(q, a_, d_, k_, h_)] == pytest.approx(ev, rel=1e-12)
