"""Simulator checks: contact law, Verlet order and energy, coordinates, integrators, driven oscillator."""
import numpy as np
import pytest

from nanoptera.derive.woodpile import numeric
from nanoptera.numerics.chains import Woodpile, contact
from nanoptera.numerics.driven import driven_tail_amplitude
from nanoptera.numerics.integrators import SCHEMES

A, D, E, H, K = 1.5, 5.0, 0.3, 0.4, 1.0


def wave(M=128, eps=E):
    f = numeric()
    c = f.c_eps(A, D, eps)
    u0, du0 = (lambda x: f.u0(x, A, D, eps)), (lambda x: f.du0(x, A, D, eps))
    return Woodpile(A, D, K, H).initial_state(u0, du0, u0, du0, c, M, M / 2)


def test_contact_law_at_and_past_loss_of_contact():
    comp = np.array([-1.0, -1e-300, 0.0, 1e-12, 2.0])
    f = contact(comp, 1.5)
    assert np.all(np.isfinite(f))
    assert np.all(f[:3] == 0.0)
    assert f[-1] == pytest.approx(2.0**1.5)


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


def absolute_from_relative(x):
    """u(n) = sum of r up to n: the absolute chain with the same relative state."""
    u = np.concatenate([[0.0], np.cumsum(x[0])[:-1]])
    v = np.concatenate([[0.0], np.cumsum(x[1])[:-1]])
    return np.stack([u, v]), float(np.sum(x[0]))


def run(scheme, chain_fn, x, p, t, dt):
    x, p = x.copy(), p.copy()
    x, p, _, _ = SCHEMES[scheme](chain_fn, x, p, t, dt, None)
    return x, p


def test_verlet_second_order_by_slope_fit():
    chain = Woodpile(A, D, K, H)
    x0, p0 = wave(64)
    ref, _ = run("dop853", chain.relative, x0, p0, 4.0, None)
    dts = np.array([0.04, 0.02, 0.01, 0.005])
    errs = [np.max(np.abs(run("verlet", chain.relative, x0, p0, 4.0, dt)[0] - ref)) for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.1)  # velocity Verlet is second order


def test_verlet_conserves_energy_without_window():
    chain = Woodpile(A, D, K, H)
    xr, pr = wave(128)
    x, twist = absolute_from_relative(xr)
    p, _ = absolute_from_relative(pr)
    p -= p.mean(axis=1, keepdims=True)  # energy of the absolute chain is frame dependent; use zero mean drift
    acc = lambda y: chain.absolute(y, twist)
    e0 = chain.energy_absolute(x, p, twist)
    drifts = []
    for dt in (0.02, 0.01):
        xs, ps = run("verlet", acc, x, p, 50.0, dt)
        drifts.append(abs(chain.energy_absolute(xs, ps, twist) - e0) / e0)
    assert drifts[0] < 1e-5  # shadow Hamiltonian: error O(dt^2), no secular growth over 2500 steps
    assert drifts[0] / drifts[1] == pytest.approx(4.0, rel=0.5)


def test_relative_coordinates_match_absolute():
    chain = Woodpile(A, D, K, H)
    xr, pr = wave(128)
    x, twist = absolute_from_relative(xr)
    p, _ = absolute_from_relative(pr)
    xa, _ = run("verlet", lambda y: chain.absolute(y, twist), x, p, 20.0, 0.01)
    xrel, _ = run("verlet", chain.relative, xr, pr, 20.0, 0.01)
    diff = np.roll(xa, -1, axis=1) - xa
    diff[:, -1] += twist
    assert np.max(np.abs(diff - xrel)) < 1e-10  # same dynamics; only summation round-off differs


def test_verlet_against_dop853_short_run():
    chain = Woodpile(A, D, K, H)
    x0, p0 = wave(128)
    ref, _ = run("dop853", chain.relative, x0, p0, 20.0, None)
    xv, _ = run("verlet", chain.relative, x0, p0, 20.0, 0.005)
    scale = np.max(np.abs(x0))
    assert np.max(np.abs(xv - ref)) < 1e-4 * scale  # Verlet global error ~ (omega dt)^2 t / 24 at dt = 0.005


@pytest.mark.parametrize("eta", [0.3, 0.4, 0.5])
def test_driven_oscillator_reproduces_the_formula(eta):
    """One light oscillator driven by u_0 gives e:woodpile_sn up to 1/(1 - e^{-2x}), x = Re(chi)/eta.

    The exact response of a driven oscillator to a tanh step is B pi kappa / sinh(pi kappa/2); the
    formula keeps only e^{-x} of the sinh, so the ratio is 1/(1 - e^{-2x}), here 1 + 1e-6 or less.
    """
    f = numeric()
    c = f.c_eps(A, D, E)
    got = driven_tail_amplitude(lambda x: f.u0(x, A, D, E), lambda x: f.du0(x, A, D, E), c, eta, K, 1 / E)
    x = f.exponent(E, eta, K, c)
    expected = f.amplitude(A, D, E, eta, K, c) / (1 - np.exp(-2 * x))
    assert got == pytest.approx(expected, rel=1e-9)  # solve_ivp at rtol 1e-12 over ~1e3 periods
