"""Simulator checks: contact law, relative against absolute coordinates (both chains), Verlet against
DOP853, the driven oscillator against the printed formula.

Verlet's order and energy conservation are checked with every splitting in test_integrators.py."""
import numpy as np
import pytest
from conftest import A, D, E, H, K, absolute_state, integrate, relative_from_absolute, relative_state, woodpile

from nanoptera import paper
from nanoptera.derive import numeric
from nanoptera.numerics.chains import Woodpile, contact
from nanoptera.numerics.driven import driven_tail_amplitude
from nanoptera.numerics.simulate import SimulationConfig


def test_contact_law_at_and_past_loss_of_contact():
    comp = np.array([-1.0, -1e-300, 0.0, 1e-12, 2.0])
    f = contact(comp, 1.5)
    assert np.all(np.isfinite(f))
    assert np.all(f[:3] == 0.0)
    assert f[-1] == pytest.approx(2.0**1.5)  # pytest's default rel 1e-6: a sqrt and a product, exact to ulp


@pytest.mark.parametrize("alpha", [1.0, 1.5, 2.0, 2.5, 3.5, 1.1, 9.5])
def test_contact_products_equal_the_power(alpha):
    """The sqrt-and-products path for half-integer alpha against np.power; 1.1 and 9.5 take np.power
    itself. 4 ulp: up to four correctly rounded products and one correctly rounded sqrt."""
    comp = np.linspace(-1.0, 8.0, 1001)
    ref = np.maximum(comp, 0.0) ** alpha
    assert np.all(np.abs(contact(comp, alpha) - ref) <= 4 * np.finfo(float).eps * ref)


def test_open_contact_gives_no_nan_in_the_kernel():
    chain = Woodpile(A, 0.1, K, H)
    x = np.zeros((2, 16))
    x[0, 3] = 5.0  # a bond stretched far past the precompression: contact lost
    acc = chain.relative(x)
    assert np.all(np.isfinite(acc))


@pytest.mark.parametrize("cfg, sites, t, dt", [
    (woodpile(), 128, 20.0, 0.01),
    (SimulationConfig(1.5, 5.0, 0.5, 0.4, chain="diatomic"), 256, 10.0, 0.002),
], ids=["woodpile", "diatomic"])
def test_relative_coordinates_match_absolute(cfg, sites, t, dt):
    """The relative kernel (s:woodnum; below e:diatomicamp) against the absolute equations themselves
    (1:gov1-1:gov2, e:diatomic1-e:diatomic2) on the same wave, by Verlet."""
    chain = cfg.lattice()
    xr, pr = relative_state(cfg, sites)
    x, p, twist = absolute_state(chain, xr, pr, at_rest=False)
    end_a, _ = integrate("verlet", lambda y: chain.absolute(y, twist), x, p, t, dt)
    end_r, _ = integrate("verlet", chain.relative, xr, pr, t, dt)
    # same dynamics: only the summation round-off of the absolute coordinates (O(10) values) differs
    assert np.max(np.abs(relative_from_absolute(chain, end_a, twist) - end_r)) < 1e-10
    assert np.max(np.abs(end_r - xr)) > 1e-2  # and the wave did move


def test_verlet_against_dop853_short_run():
    chain = Woodpile(A, D, K, H)
    x0, p0 = relative_state(woodpile(), 128)
    ref, _ = integrate("dop853", chain.relative, x0, p0, 20.0, None)
    xv, _ = integrate("verlet", chain.relative, x0, p0, 20.0, 0.005)
    scale = np.max(np.abs(x0))
    assert np.max(np.abs(xv - ref)) < 1e-4 * scale  # Verlet global error ~ (omega dt)^2 t / 24 at dt = 0.005


@pytest.mark.parametrize("eta", [0.3, 0.4, 0.5])
def test_driven_oscillator_reproduces_the_formula(eta):
    """One light oscillator driven by u_0 gives the printed e:woodpile_sn up to 1/(1 - e^{-2x}),
    x = Re(chi)/eta (its exponent).

    The exact response of a driven oscillator to a tanh step is B pi kappa / sinh(pi kappa/2); the
    formula keeps only e^{-x} of the sinh, so the ratio is 1/(1 - e^{-2x}), here 1 + 1e-6 or less.
    """
    from nanoptera.derive.models import alpha, c, delta, eps, eta as eta_, k
    f = numeric.woodpile()
    speed = f.c_eps(A, D, E)
    got = driven_tail_amplitude(lambda x: f.u0(x, A, D, E), lambda x: f.du0(x, A, D, E), speed, eta, K, 1 / E)
    vals = {alpha: A, delta: D, eps: E, eta_: eta, k: K, c: speed}
    x = float(paper.printed("e:woodpile_sn", "exponent").subs(vals))
    expected = float(paper.printed("e:woodpile_sn", "amplitude").subs(vals)) / (1 - np.exp(-2 * x))
    assert got == pytest.approx(expected, rel=1e-9)  # solve_ivp at rtol 1e-12 over ~1e3 periods
