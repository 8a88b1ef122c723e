"""Diatomic chain: derived expressions against the paper's printed ones (``nanoptera.paper``, by label).

The simulator's relative coordinates are checked against the absolute equations in
test_numerics_woodpile.py, for both chains."""
import pytest
import sympy as sp
from conftest import same

from nanoptera import paper
from nanoptera.derive import diatomic as D
from nanoptera.derive.late_order import chi
from nanoptera.derive.models import c, delta, eps, xi

P = paper.printed


@pytest.fixture(scope="module")
def d():
    return D.derive()


def test_leading_order(d):
    assert same(d.leading.u0, P("e:leading", "u0"))
    assert same(d.leading.v0, P("e:leading", "v0"))
    assert same(d.leading.c_eps, P("e:leading", "c_eps"))


def test_singularities(d):
    s = d.singularity("xi_1-")
    assert same(s.location, P("e:xi", "xi_1-"))
    assert same(s.residue, P("e:v0sing"))
    assert same(d.singularity("xi_1+").location, P("e:xi", "xi_1+"))


def test_singulant_and_prefactor_equations(d):
    printed = P("e:chisquare")
    for x in (-2.0, 0.3, 1.7):  # compared numerically: the radicands are arranged differently
        vals = {delta: 5.0, eps: 0.5, c: 2.7, xi: x, chi(xi).diff(xi): 0.8j}
        # two double evaluations of O(10) terms: round-off, 1e-12 bounds it
        assert complex(d.balance.singulant_equation.subs(vals)) == pytest.approx(complex(printed.subs(vals)), rel=1e-12)
    assert d.balance.beta_gap == P("e:lateorder1", "beta_gap")
    assert d.beta2 == P("e:v_outer", "beta2")
    assert d.prefactor == P("e:V")


def test_far_field_envelope_is_printed_amplitude():
    ff = D.far_field()
    scaled = {paper.Lambda_1m: D.Lam * delta ** sp.Rational(3, 2) / c**2}  # Lambda_scaled = c^2 Lambda_1-/delta^(3/2)
    assert same(ff.envelope, P("e:diatomicamp", "envelope").subs(scaled))
    assert same(ff.far_slope, P("e:diatomic_oscillation", "far_slope"))


def test_interference_phase():
    # With the paper's Lambda_1+ = i Lambda_1- (app:local1) the machinery gives its +pi/4 (e:diatomic_oscillation) ...
    assert D.interference_offset(P("app:local1")) == P("e:diatomic_oscillation", "offset")
    # ... but the inner problem at xi_1+, on the branch continued from the real axis, gives -i
    # (independent symmetry check in test_derive_diatomic_inner.py), hence -pi/4.
    assert D.far_field().lambda_ratio == -sp.I
    assert D.far_field().offset == -sp.pi / 4
