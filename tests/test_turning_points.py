"""The turning points of the light response (numerics.turning_points): the continuation against a
closed form, the level crossings against their roots in closed form, the Stokes jump they switch on
against the linear response integrated by DOP853 (on an entire model core and on the diatomic's
exact core), and the turning point of the exact core under a change of precision."""
import math

import numpy as np
import pytest

from nanoptera.derive import numeric
from nanoptera.numerics import turning_points as T
from nanoptera.reports.registry import chain

DELTA, A, S2 = 5.0, 8.0, 4.0  # the model core: r = -A exp(-x^2 / S2), entire; K = 3 sqrt(delta - r/2) (e:chisquare)


@pytest.fixture(scope="module")
def inner():
    return numeric.turning_point_constants("diatomic")


def model_strain(z):
    return -A * np.exp(-np.asarray(z, complex) ** 2 / S2)


def model_stiffness(z):
    return 3 * np.sqrt(DELTA - model_strain(z) / 2)


def model_forcing(z):
    z = np.asarray(z, complex)
    return 30 * z * np.exp(-z**2 / S2)


def test_continuation_against_a_closed_form():
    """sech^2(x/2) sampled on a periodic grid, continued to Im z = 2 and 1.2 (its poles at +-i pi): within
    the continuation's own error estimate, which is not more than 50x pessimistic (a regression
    margin, ~3x over this code's worst) and stops short of the poles; the long-double transform gives
    the same."""
    x = np.linspace(-60, 60, 600, endpoint=False)
    exact = lambda z: 1 / np.cosh(np.asarray(z, complex) / 2) ** 2
    z = np.array([0.5 + 2j, -1.3 + 1.2j])
    for f in (exact(x).real, exact(x).real.astype(np.longdouble)):
        cont = T.Continuation.of(x, f)
        actual = np.abs(cont(z) - exact(z))
        assert np.all(actual < cont.error(z)) and np.all(cont.error(z) < 50 * actual)
        assert cont.reach(1e-3) < math.pi


@pytest.mark.parametrize("derivative", [0, 1, 2])
def test_continuation_on_a_path_is_its_sum_term_by_term(derivative):
    """On many points (a path, summed by Horner's rule) the continuation of sech^2(x/2) is the series
    summed term by term at each point, on either side of the axis and out to Im z = 2: within 1e-13
    of its largest term, the round-off of summing its ~430 terms (2 ulp each) either way."""
    x = np.linspace(-60, 60, 600, endpoint=False)
    cont = T.Continuation.of(x, 1 / np.cosh(x / 2) ** 2)
    path = np.linspace(-20 - 2j, 15 + 2j, 4 * T.HORNER_POINTS)
    pointwise = np.array([cont(z, derivative) for z in path])
    scale = np.max(np.abs(cont.coef * cont.kappa**derivative)[None, :] * np.exp(np.abs(cont.kappa) * 2)[None, :])
    assert np.max(np.abs(cont(path, derivative) - pointwise)) < 1e-13 * scale


def test_level_crossings_of_the_model_core():
    """r(z) = 2 delta where z^2 = -S2 (log(2 delta / A) - i pi (2n + 1)): the nearest three roots."""
    with np.errstate(all="ignore"):
        roots = T.level_crossings(model_strain, lambda z: -2 * np.asarray(z) / S2 * model_strain(z), 2 * DELTA,
                                  (0.0, 6.0, 0.01, 6.0))
    expected = sorted((complex(np.sqrt(-S2 * (math.log(2 * DELTA / A) - 1j * math.pi * (2 * n + 1))))
                       for n in range(3)), key=lambda w: w.imag)
    assert roots == pytest.approx(expected, abs=1e-10)


def _asymptotic_zeros(points, inv_eta):
    vals = np.array([T.far_field(points, 1 / v, 1.0, 3 * math.sqrt(DELTA)) for v in inv_eta])
    return [v for v, a, b in zip(inv_eta, vals, vals[1:]) if a * b < 0]


@pytest.mark.slow  # ~16 s: the exact response (DOP853) at seven values of eta
def test_model_stokes_jump_converges_to_the_exact_linear_response(inner):
    """On the entire model core the turning points are the only singularities of the outer terms. At the
    midpoints (in 1/eta) between the asymptotic's zeros the exact response (DOP853) has the same sign and
    their ratio is 1 - C eta: a straight-line fit in eta over five midpoints (eta 0.38 to 0.23) goes
    through 1 at eta = 0 within 0.02 (Lambda and the jump right at leading order, the next order O(eta)),
    with residuals under 0.005; the exact response changes sign within 0.03 in 1/eta of each asymptotic
    zero (an O(eta) shift of a zero spaced 0.42 from the next: a regression margin, ~2x this code's)."""
    with np.errstate(all="ignore"):
        roots = T.level_crossings(model_strain, lambda z: -2 * np.asarray(z) / S2 * model_strain(z), 2 * DELTA,
                                  (0.0, 6.0, 0.01, 6.0))
    points = [T.turning_point(w, model_stiffness, model_forcing, 1.0, inner.turning)
              for z in roots for w in (z, -z.conjugate())]
    zeros = _asymptotic_zeros(points, np.arange(2.0, 4.6, 0.005))
    assert len(zeros) == 6  # spacing pi / |Im chi0| = 0.42 in 1/eta
    response = lambda inv: T.linear_response(model_stiffness, model_forcing, inv**-2, 1.0, 30.0).cos_part
    mids = [(a + b) / 2 for a, b in zip(zeros, zeros[1:])]
    ratio = [T.far_field(points, 1 / m, 1.0, 3 * math.sqrt(DELTA)) / response(m) for m in mids]
    fit = np.polyfit(1 / np.array(mids), ratio, 1)
    assert fit[1] == pytest.approx(1.0, abs=0.02)
    assert np.max(np.abs(np.polyval(fit, 1 / np.array(mids)) - ratio)) < 0.005
    for z in zeros[:2]:
        assert response(z - 0.03) * response(z + 0.03) < 0


B = 1.0  # the model forcing's branch points at +-i B


def branch_forcing(z):
    """Odd, like c^2 V_0'', with branch points (z^2 + B^2)^(3/2) at +-i B: phi = 3/2, as where a heavy
    contact opens (the diatomic's laws)."""
    z = np.asarray(z, complex)
    return z * np.power(z**2 + B**2, 1.5) * np.exp(-z**2 / S2)


@pytest.mark.parametrize("eta", [
    0.3,  # the default tier's point, the same check
    pytest.param(0.2, marks=pytest.mark.slow),  # ~13 s the four together: an exact response (DOP853) each
    pytest.param(0.15, marks=pytest.mark.slow),
    pytest.param(0.12, marks=pytest.mark.slow)])
def test_model_forcing_branch_point_against_the_exact_linear_response(inner, eta):
    """A constant stiffness K and the forcing's branch point at i B: the jump it switches on over the
    exact response (DOP853) is 1 + a (phi + 1) eta / chi' + O(eta^2) (the Laplace integral of zeta^phi
    (1 + a zeta) e^(-chi' zeta / eta), a the log-derivative of the forcing's regular factor at i B):
    within 3 eta^2 (the O(eta^2) term's coefficient bounded by 3: a regression margin, ~1.4x this
    code's largest over eta 0.3 to 0.12, where the first correction is a third to a half of the jump),
    so U = 3 / (4 sqrt(pi)) and beta = -7/2 are right at leading order."""
    K0 = 3 * math.sqrt(DELTA)
    stiffness = lambda z: np.full(np.shape(z), K0, complex)
    point = T.turning_point(1j * B, stiffness, branch_forcing, 1.0, inner.branch)
    assert point.chi0 == pytest.approx(math.sqrt(K0) * B)  # int_(iB)^0 i sqrt(K) dxi
    z0, phi = 1j * B, 1.5
    a = 1 / z0 - 2 * z0 / S2 + phi / (2 * z0)  # d/dz log(z (z + iB)^phi e^(-z^2/S2)) at iB
    first = a * (phi + 1) / (1j * math.sqrt(K0))
    ratio = T.far_field([point], eta, 1.0, K0) / T.linear_response(stiffness, branch_forcing, eta**2, 1.0,
                                                                     30.0).cos_part
    assert abs(ratio - (1 + first.real * eta)) < 3 * eta**2


@pytest.fixture(scope="module")
def diatomic_tp():
    ch = chain("diatomic")
    return ch, ch.config(delta=5.0, eps=0.5, eta=0.2)


@pytest.mark.slow  # ~20 s: the diatomic exact cores in double and long double, and their exact response
def test_exact_core_turning_point(diatomic_tp):
    """The diatomic's exact eta = 0 core (delta 5, eps 0.5, at the loaded speed of eta 0.2): one turning
    point within the continuation's reach (its error there under 1e-3 of the level 2 delta), at the same
    place from the long-double and the double core (within 1e-3: that error over |r'(xi_*)| ~ 10); and the asymptotic tail it
    switches on has the sign of the same core's exact linear response (DOP853) and its size within a
    factor 1.5 (room for an O(eta) next order at eta = 0.2, of the size the model branch point above
    shows). The forcing's own branch points, at xi_* +- 2 where a heavy neighbour's contact
    opens, are in the sum with beta = -7/2."""
    ch, cfg = diatomic_tp
    out = ch.turning_points(cfg, check=True)
    assert out["continuation_error"] < 1e-3 * 10.0
    assert out["location"].imag > 0 and out["location"].real > 0
    loaded, _, x, cores = ch.cores(cfg, ch.speed(delta=5.0, eps=0.5))
    double = T.Continuation.of(x, cores["exact"].astype(float))
    roots = T.level_crossings(double, lambda z: double(z, 1), 10.0, (0.0, 8.0, 0.5, double.reach(1e-2)), grid=10)
    assert roots[0] == pytest.approx(out["location"], abs=1e-3)
    assert out["asymptotic_amplitude"] * out["linear_response"] > 0
    assert 1 / 1.5 < out["ratio"] < 1.5
    assert abs(out["linear_response_sin"]) < 1e-3 * abs(out["linear_response"])  # the wave's symmetry
    branch = sorted((z for z, _, _, beta in out["singular_points"] if beta == -3.5 and z.real > 0), key=abs)
    assert branch == pytest.approx([out["location"] - 2, out["location"] + 2])
