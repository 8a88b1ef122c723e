"""The diatomic singulant (s:chi, f:contour, e:chiloc-e:chiloc2) and the orthogonality condition (e:ortho)."""

import mpmath
import numpy as np
import pytest
import sympy as sp
from conftest import same

from nanoptera import paper
from nanoptera.derive import contour as C
from nanoptera.derive import numeric
from nanoptera.derive import singulant as S
from nanoptera.derive.models import c, delta, eps, xi

PARAMS = [(5.0, 0.5), (3.0, 0.4), (15.0, 0.6)]
P = paper.printed


@pytest.fixture(scope="module")
def d():
    return S.derive_singulant()


@pytest.fixture(scope="module")
def printed_integrand():
    """(sqrt(3) i / c) (delta + (u_0(s-1) - u_0(s+1)) / 2)^{1/4} with the printed u_0: e:chiint, + sign."""
    return P("e:chiint")


def test_quartic_is_fourth_power_of_printed_integrand(d, printed_integrand):
    assert same(d.quartic, printed_integrand**4)
    for r in d.roots:
        assert same(r**2, d.square)


def test_stokes_root_is_printed_integrand_on_real_axis(printed_integrand):
    """The branch: on the real axis chi' is the printed integrand with the + sign, i times a positive."""
    f = numeric.diatomic_singulant()
    printed = sp.lambdify((xi, delta, eps, c), printed_integrand, "mpmath")
    for dl, ep in PARAMS:
        cc = f.c_eps(dl, ep)
        root = f.roots[C.stokes_root("xi_1-", dl, ep, float(cc))]
        assert C.stokes_root("xi_1+", dl, ep, float(cc)) == C.stokes_root("xi_1-", dl, ep, float(cc))
        for x in (-20.0, -1.0, 0.3, 7.0):
            val = root(mpmath.mpf(x), dl, ep, cc)
            # mpmath at its default 15 digits, |chi'| ~ 3: a real part below 1e-18 is no real part
            # (the principal root of a negative radicand), and the two evaluations agree to 1e-15
            assert abs(val.real) < 1e-18 and val.imag > 0
            assert abs(val - printed(mpmath.mpf(x), dl, ep, cc)) < 1e-15


def test_local_forms_match_printed(d):
    # (the location of xi_1-, e:xi, is checked in test_diatomic.py)
    assert same(d.local_square, P("e:chiloc"))
    assert same(d.local_slope, P("e:chiloc1"))
    assert same(d.local_singulant, P("e:chiloc2"))


@pytest.mark.parametrize("y", [1e-3, 1e-4])
def test_numeric_chi_near_singularity_matches_chiloc2(d, y):
    """On C_1, xi - xi_1- = -i y: the continued chi, chi' approach e:chiloc2, e:chiloc1 (principal powers)."""
    dl, ep = 5.0, 0.5
    f = numeric.diatomic_singulant()
    cc = f.c_eps(dl, ep)
    start = f.location["xi_1-"](dl, ep)
    path = [start, start - 1j * y, mpmath.mpc(start.real, 0)]
    chi_near = C.singulant_on_contour("xi_1-", path, dl, ep)[1]
    subs = {delta: dl, c: cc, S.tau: -sp.I * y}
    local = complex(sp.N(P("e:chiloc2").subs(subs)))
    # the local forms are the first term of an expansion in tau = xi - xi_1-: w = 4 delta / tau (1 + O(tau)),
    # so the next term is O(|tau|) = O(y) relative; a coefficient up to 10 allowed
    assert abs(complex(chi_near) / local - 1) < 10 * y
    root = C.stokes_root("xi_1-", dl, ep, float(cc))
    slope = C.tracked_slope("xi_1-", path, dl, ep, cc, root)[0](mpmath.mpf(1))
    assert abs(complex(slope) / complex(sp.N(P("e:chiloc1").subs(subs))) - 1) < 10 * y


def test_radicand_stays_off_the_negative_axis_on_C1():
    """On C_1 arg(chi'^4) = arg(w) rises monotonically from 0 to pi/2: the principal 1/4 power would do."""
    f = numeric.diatomic_singulant()
    for dl in (3.0, 15.0):
        for ep in (0.4, 0.5, 0.6):
            start = f.location["xi_1-"](dl, ep)
            s = -1j * np.linspace(1e-6, float(start.imag), 4001)  # xi - xi_1- on C_1, top to bottom
            phase = np.unwrap(np.angle(f.quartic_np["xi_1-"](s, dl, ep, float(f.c_eps(dl, ep)))))
            # near xi_1- w = 4 delta / tau (1 + O(tau)), arg -> pi/2 on tau = -i y: at |tau| = 1e-6 off by
            # O(1e-6), 1e-3 a loose bound; on the real axis w is real and positive, arg 0 to round-off
            assert abs(phase[0] - np.pi / 2) < 1e-3 and abs(phase[-1]) < 1e-12
            assert np.all(np.diff(phase) < 0)


def test_slope_is_continuous_along_contours():
    f = numeric.diatomic_singulant()
    dl, ep = 5.0, 0.5
    cc = f.c_eps(dl, ep)
    start = f.location["xi_1-"](dl, ep)
    for path in (C.vertical_contour(start, -20.0), C.stepped_contour(start, -20.0, 0.97 * float(start.imag))):
        segs = C.tracked_slope("xi_1-", path, dl, ep, cc, C.stokes_root("xi_1-", dl, ep, float(cc)))
        ts = [mpmath.mpf(t) for t in np.linspace(0.02, 1, 300)]
        for g, nxt in zip(segs, segs[1:] + [None]):
            vals = np.array([complex(g(t)) for t in ts])
            # 300 samples of a smooth slope change by ~1/300 of its range a step; a branch jump (a
            # quarter turn of the fourth root) would change it by |chi'| sqrt(2) ~ 140%: 5% tells them apart
            assert np.max(np.abs(np.diff(vals))) < 0.05 * np.max(np.abs(vals))
            if nxt is not None:
                # one point 1e-15 along the next segment: continuity to well above that offset and round-off
                assert abs(g(mpmath.mpf(1)) - nxt(mpmath.mpf(0) + mpmath.mpf("1e-15"))) < 1e-10


def test_branch_points_lie_on_the_singular_lines(d):
    """Zeros and poles of chi'^4 nearest the real axis: all on Im xi = pi / eps (step 3)."""
    for ep in (0.4, 0.6):
        zeros, poles = S.quartic_zeros_and_poles(d.quartic, ep)
        # numpy's allclose (rtol 1e-5, atol 1e-8): roots of a polynomial by nroots, to far better than that
        assert np.allclose([p.imag for p in zeros + poles], np.pi / ep)
        assert np.allclose([p.real for p in poles], [float(sp.re(P("e:xi", n))) for n in ("xi_1-", "xi_1+")])
        assert len(zeros) == 2 and all(abs(z.real) > 1 for z in zeros)


@pytest.mark.parametrize("dl,ep", PARAMS)
def test_re_chi_constant_and_theta_independent_of_xi(dl, ep):
    xs = [-20.0, -4.0, 0.0, 2.5, 20.0]
    minus = [C.singulant("xi_1-", x, dl, ep) for x in xs]
    plus = [C.singulant("xi_1+", x, dl, ep) for x in xs]
    assert minus[0].real > 0  # Stokes condition
    # contour integrals to mpmath's quadrature accuracy (~1e-15 of values ~1-10): 1e-12 is that with a margin
    assert np.allclose([float(m.real) for m in minus + plus], float(minus[0].real), rtol=0, atol=1e-12)
    thetas = [float((m - p).imag) for m, p in zip(minus, plus)]
    assert np.allclose(thetas, thetas[0], rtol=0, atol=1e-12)
    ex = C.stokes_exponents(dl, ep)
    assert ex.re_chi == pytest.approx(float(minus[0].real), abs=1e-12)
    assert ex.theta == pytest.approx(thetas[0], abs=1e-12)


@pytest.mark.parametrize("label", [pytest.param(lb, marks=pytest.mark.slow) if lb == "xi_1+" else lb
                                   for lb in S.LABELS])  # xi_1+ ~6 s (eight mpmath contour integrals); xi_1- the same checks
def test_contour_independence(label):
    """Straight, stepped (near the branch points at the top, where w crosses the negative axis) and a
    contour dipping below the real axis all give f:contour's chi."""
    dl, ep = 5.0, 0.5
    top = np.pi / ep
    contours = [
        C.straight_contour,
        lambda a, x: C.stepped_contour(a, x, 0.5 * top),
        lambda a, x: C.stepped_contour(a, x, 0.97 * top),
        lambda a, x: [a, mpmath.mpc(a.real, -0.5 * top), mpmath.mpc(x, 0)],
    ]
    for x in (-20.0, 6.0):
        ref = C.singulant(label, x, dl, ep)
        for contour in contours:
            # the same integral on another path: quadrature error ~1e-15 of |chi| ~ 10, 1e-12 with a margin
            assert abs(C.singulant(label, x, dl, ep, contour=contour) - ref) < 1e-12


def test_ortho_printed_right_hand_side_is_imaginary():
    """(sqrt(3) i / c) int_{xi_1-}^{xi_1+} = chi_1-(x) - chi_1+(x) = i Theta.

    The right side of e:ortho, as printed, is imaginary: it needs a factor -i (or Im) to equal Theta.
    """
    dl, ep = 5.0, 0.5
    gap = C.singulant("xi_1-", 0.0, dl, ep) - C.singulant("xi_1+", 0.0, dl, ep)
    # quadrature accuracy, as in test_contour_independence
    assert abs(gap.real) < 1e-12 and gap.imag == pytest.approx(C.stokes_exponents(dl, ep).theta, abs=1e-12)


def test_singulant_is_independent_of_delta_at_c_eps():
    """chi' is delta^{1/4} / c times a function of eps only, and c_eps ~ delta^{1/4}."""
    a, b = C.stokes_exponents(3.0, 0.5), C.stokes_exponents(15.0, 0.5)
    # an exact scaling, so equal to the quadrature accuracy (as in test_contour_independence)
    assert a.re_chi == pytest.approx(b.re_chi, rel=1e-12) and a.theta == pytest.approx(b.theta, rel=1e-12)


@pytest.mark.parametrize("offset", [P("e:ortho0", "offset"), -sp.pi / 4])
def test_anti_resonant_eta(offset):
    """eta_K = Theta / (2 pi (K + 1/2 - offset/pi)): the zeros of e:ortho0 (offset pi/4, the paper's
    Lambda_1+ = i Lambda_1-) and of the derived bracket (offset -pi/4, Lambda_1+ = -i Lambda_1-)."""
    fams = S.anti_resonance_families(offset)
    K = S.K
    shift = sp.Rational(1, 2) - offset / sp.pi
    merged = {sp.simplify(f.subs(K, k)) for f in fams for k in range(-3, 3)}
    assert merged == {sp.simplify(S.Theta / (2 * sp.pi * (k + shift))) for k in range(-6, 6)}
    dl, ep = 5.0, 0.5
    theta = C.stokes_exponents(dl, ep).theta
    etas = C.anti_resonant_eta(dl, ep, 0.05, 0.4, offset)
    assert len(etas) >= 5 and all(0.05 <= e <= 0.4 for e in etas)
    for e in etas:
        # a zero of cos at an argument ~10-60: its double round-off, 1e-12 with a margin
        assert abs(np.cos(theta / (2 * e) + float(offset))) < 1e-12
    inverse = np.diff(1 / np.array(etas[::-1]))
    assert np.allclose(inverse, 2 * np.pi / theta)  # evenly spaced in 1/eta, none missed (allclose: rtol 1e-5)


def test_singularities_are_listed_alike_in_every_process():
    """v_0's poles come from a set of tanh atoms: their order (and so the printed derivation's and the
    far field's) must not follow the process's hash seed (seeds 1 and 8 order a set of them differently)."""
    import os
    import subprocess
    import sys

    code = ("from nanoptera.derive.models import diatomic; from nanoptera.derive.leading_order import derive_leading_order;"
            "from nanoptera.derive.singularities import nearest_singularities;"
            "print([s.label for s in nearest_singularities(derive_leading_order(diatomic()).v0, {0: '1', -1: '0'})])")
    orders = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                             env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("1", "8")}
    assert len(orders) == 1
