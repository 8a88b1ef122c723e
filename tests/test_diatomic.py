"""Diatomic chain: derived expressions against the paper's printed ones, and the simulator's coordinates."""
import numpy as np
import pytest
import sympy as sp

from nanoptera.derive import diatomic as D
from nanoptera.derive.late_order import chi
from nanoptera.derive.models import c, delta, eps, eta, xi
from nanoptera.numerics.chains import Diatomic
from nanoptera.numerics.integrators import SCHEMES


@pytest.fixture(scope="module")
def d():
    return D.derive()


def same(a, b):
    return sp.simplify(sp.powsimp(sp.expand(a - b), force=True)) == 0


def test_leading_order(d):
    u0 = -4 * delta * eps * sp.tanh(eps * xi / 2)  # (e:leading)
    assert same(d.leading.u0, u0)
    assert same(d.leading.v0, (u0.subs(xi, xi + 1) + u0.subs(xi, xi - 1)) / 2)
    c_printed = delta ** sp.Rational(1, 4) * sp.sqrt(3) + delta ** sp.Rational(1, 4) * eps**2 / (2 * sp.sqrt(3))
    assert same(d.leading.c_eps, c_printed)


def test_singularities(d):
    s = d.singularity("xi_1-")
    assert same(s.location, sp.I * sp.pi / eps - 1)  # (e:xi) with N = 1
    assert same(s.residue, -4 * delta)  # (e:v0sing)


def test_singulant_and_prefactor_equations(d):
    u0 = d.leading.u0
    printed = c**2 * chi(xi).diff(xi) ** 2 + 3 * sp.sqrt(delta + (u0.subs(xi, xi - 1) - u0.subs(xi, xi + 1)) / 2)
    for x in (-2.0, 0.3, 1.7):  # (e:chisquare), compared numerically: the radicands are arranged differently
        vals = {delta: 5.0, eps: 0.5, c: 2.7, xi: x, chi(xi).diff(xi): 0.8j}
        assert complex(d.balance.singulant_equation.subs(vals)) == pytest.approx(complex(printed.subs(vals)), rel=1e-12)
    assert d.balance.beta_gap == 2  # beta_1 = beta_2 - 2 (below e:lateorder1)
    assert d.beta2 == sp.Rational(3, 2)  # 3 beta_2/4 - 1/8 = 1 (below e:v_outer)
    assert d.prefactor == sp.Symbol("Lambda_1-") / sp.sqrt(chi(xi).diff(xi))  # (e:V)


def test_far_field_envelope_is_printed_amplitude():
    ff = D.far_field()
    Lam1m = D.Lam * delta ** sp.Rational(3, 2) / c**2
    printed = 4 * sp.pi * sp.sqrt(c) * Lam1m / (3 ** sp.Rational(1, 4) * delta ** sp.Rational(1, 8) * eta ** sp.Rational(3, 2))
    assert same(ff.envelope, printed * sp.exp(-D.R / eta))  # (e:diatomicamp) without the cosine
    assert same(ff.far_slope, sp.I * sp.sqrt(3) * delta ** sp.Rational(1, 4) / c)  # chi' below e:4singularities


def test_interference_phase():
    # With the paper's Lambda_1+ = i Lambda_1- the machinery gives its +pi/4 (e:diatomic_oscillation) ...
    assert D.interference_offset(sp.I) == sp.pi / 4
    # ... but the inner problem at xi_1+, on the branch continued from the real axis, gives -i
    # (independent symmetry check in test_derive_diatomic_inner.py), hence -pi/4.
    assert D.far_field().lambda_ratio == -sp.I
    assert D.far_field().offset == -sp.pi / 4


def absolute_from_relative(x):
    """u(2n), v(2n+1) from r(2n) = v(2n+1) - u(2n), r(2n+1) = u(2n+2) - v(2n+1)."""
    steps = x.T.reshape(-1)  # bond strains in site order
    disp = np.concatenate([[0.0], np.cumsum(steps)[:-1]])
    return np.stack([disp[0::2], disp[1::2]]), float(steps.sum())


def test_relative_coordinates_match_absolute():
    """The relative equations below e:diatomicamp against (e:diatomic1)-(e:diatomic2) themselves."""
    p = D.profiles()
    d_, e_, h = 5.0, 0.5, 0.4
    chain = Diatomic(1.5, d_, h)
    fns = [lambda z, f=f: f(z, d_, e_) for f in (p.u0, p.du0, p.v0, p.dv0)]
    xr, pr = chain.initial_state(*fns, float(p.c_eps(d_, e_)), 256, 128.0)
    xa, twist = absolute_from_relative(xr)
    pa, _ = absolute_from_relative(pr)
    run = lambda f, x, v: SCHEMES["verlet"](f, x.copy(), v.copy(), 10.0, 0.002, None)[0]
    end_a = run(lambda y: chain.absolute(y, twist), xa, pa)
    end_r = run(chain.relative, xr, pr)
    back = np.stack([end_a[1] - end_a[0], np.roll(end_a[0], -1) - end_a[1]])
    back[1, -1] += twist
    assert np.max(np.abs(back - end_r)) < 1e-10  # same dynamics: only summation round-off differs
    assert np.max(np.abs(end_r - xr)) > 1e-2  # and the wave did move
