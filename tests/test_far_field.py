"""The far field of a period-two model (derive.far_field): against the diatomic Hertzian chain's own
far field (derive.diatomic, derive.contour: mpmath quadrature on its own generated functions), and its
structure for the FPUT law."""

import json

import numpy as np
import pytest
import sympy as sp

from nanoptera.derive import far_field, numeric
from nanoptera.derive.derivation import derive
from nanoptera.derive.inner.diatomic_lambda import diatomic_inner_problem
from nanoptera.derive.models import c, delta
from nanoptera.reports.registry import chain

DELTA, EPS = 5.0, 0.5


@pytest.fixture(scope="module")
def hertz():
    """The generic far field of the diatomic Hertzian chain, each singularity's Lambda the paper
    chain's extrapolated value (its inner problem is nonlinear, so derive.inner.linear has none)."""
    d = derive("diatomic")
    inner = {}
    for s in far_field.upper_singularities(d.shared.singularities):
        problem = diatomic_inner_problem(d.model, d.shared.leading, s)
        scaled = complex(numeric.diatomic_lambda(label=s.label).value)  # Lambda c^2 / delta^(3/2) (e:Lambda)
        p = d.slope_at[s.label].power / 2 + 1
        inner[s.label] = far_field.InnerConstants(problem.singulant_squared, sp.nsimplify(scaled) * delta**1.5 / c**2,
                                                  p, d.beta(s.label))
    law = tuple(sorted(d.model.law.free_symbols, key=str))
    return far_field.generated(d.slope_squared, d.shared.singularities, law, d.shared.leading.c_eps, inner)


@pytest.fixture(scope="module")
def fput():
    return numeric.far_field_functions("fput-diatomic")


@pytest.mark.slow  # the diatomic chain's derivation and inner problems, and its mpmath contours: ~20 s cold
@pytest.mark.parametrize("eta", [0.2, 0.25, 0.3, 0.35])
def test_hertz_far_field_is_the_diatomic_chains(hertz, eta):
    """The same amplitude as e:diatomicamp by the diatomic chain's own route, whose interference phase
    comes from Lambda_1+/Lambda_1- and the principal chi'(-oo): the branches of chi, chi' and V here
    are continued along the contour instead. Tolerance: double-precision Gauss-Legendre against
    20-digit tanh-sinh; an error in Re(chi) is multiplied by 1/eta in the exponent."""
    speed = float(numeric.diatomic_profiles().c_eps(DELTA, EPS))
    ours = far_field.far_field(hertz, {"delta": DELTA}, EPS, eta, speed)
    theirs = chain("diatomic").predict(chain("diatomic").config(delta=DELTA, eps=EPS, eta=eta))
    assert ours.amplitude == pytest.approx(theirs["amplitude_v"], rel=1e-8)
    assert ours.exponent == pytest.approx(theirs["exponent"], rel=1e-10)
    assert ours.phase_difference == pytest.approx(theirs["theta"], rel=1e-10)


@pytest.mark.slow  # the FPUT far field's derivation, ~6 s cold
def test_fput_wavenumber_is_the_light_mass_frequency_over_the_speed(fput):
    """Far behind the wave e:chisquare's chi'^2 tends to -2 T'(0) / c^2 (the light mass between two
    unstrained bonds, T'(0) = 1 for T(r) = r + r^2): the tail's wavenumber is sqrt(2) / (c eta)."""
    for eps, eta in [(0.5, 0.3), (0.3, 0.2)]:
        speed = float(fput.c_eps(epsilon=eps))
        assert far_field.far_field(fput, {}, eps, eta, speed).wavenumber == pytest.approx(np.sqrt(2) / (speed * eta),
                                                                                          rel=1e-12)


@pytest.mark.slow  # the FPUT far field's derivation, ~6 s cold
def test_fput_singularities_contribute_alike(fput):
    """The two upper singularities are mirror images (xi -> -xi, u_0 odd), reached by different
    contours with different Lambdas (-16 i sqrt(pi)/c^3 and 16 sqrt(pi)/c^3): the same Re(chi) and the
    same |V| far behind the wave, as the condition's cancellation needs. Tolerance: the quadrature's."""
    speed = float(fput.c_eps(epsilon=EPS))
    x = far_field.behind(fput, {}, EPS)
    parts = [far_field.contribution(fput, lab, {}, EPS, speed, x) for lab in fput.location]
    assert len(parts) == 2
    assert parts[0].singulant.real == pytest.approx(parts[1].singulant.real, rel=1e-12)
    assert abs(parts[0].prefactor) == pytest.approx(abs(parts[1].prefactor), rel=1e-12)


@pytest.mark.slow  # the FPUT far field's derivation, ~6 s cold
def test_quadrature_converged(fput, monkeypatch):
    """Doubling the panels changes the amplitude by less than 1e-10 (the PANELS comment)."""
    speed = float(fput.c_eps(epsilon=EPS))
    coarse = far_field.far_field(fput, {}, EPS, 0.3, speed).amplitude
    monkeypatch.setattr(far_field, "PANELS", 2 * far_field.PANELS)
    assert far_field.far_field(fput, {}, EPS, 0.3, speed).amplitude == pytest.approx(coarse, rel=1e-10)


def test_toda_law_has_no_far_field():
    """The Toda law's chi'^2 has an essential singularity: no power law, no Lambda, no formula."""
    assert numeric.far_field_functions("toda-diatomic") is None


@pytest.mark.slow  # the FPUT far field's derivation, ~6 s cold
def test_each_zero_of_the_condition_is_a_zero_of_the_far_field(fput, capsys):
    """``antiresonance --method condition`` (the closed form eta_K of e:ortho) against the summed
    amplitude: it vanishes there, to round-off of the two contributions' cancellation (1e-9 of the
    amplitude a hundredth of the zero's eta away), and the amplitude has no other minimum in the range."""
    from nanoptera.reports.cli import main

    assert main(["antiresonance", "fput-diatomic", "--eps", str(EPS), "--eta-min", "0.15", "--eta-max", "0.45",
                 "--method", "condition", "--json"]) == 0
    zeros = json.loads(capsys.readouterr().out)["condition"]["derived"]
    speed = float(fput.c_eps(epsilon=EPS))
    amplitude = lambda eta: far_field.far_field(fput, {}, EPS, eta, speed).amplitude
    assert len(zeros) >= 3
    for z in zeros:
        assert amplitude(z) < 1e-9 * min(amplitude(0.99 * z), amplitude(1.01 * z))
    curve = [amplitude(e) for e in np.linspace(0.15, 0.45, 301)]
    assert sum(b < min(a, c) for a, b, c in zip(curve, curve[1:], curve[2:])) == len(zeros)


@pytest.mark.parametrize("argv", [["predict", "toda-diatomic", "--eps", "0.5", "--eta", "0.3", "--no-settled"],
                                  ["antiresonance", "toda-woodpile", "--eps", "0.4", "--eta-min", "0.2", "--eta-max",
                                   "0.3", "--method", "condition"]])
def test_no_formula_or_no_zeros_is_one_line(argv, capsys):
    """The Toda law's period-two chain has no formula (an essential singularity), the resonator family's
    tail no zeros: exit 2, one line."""
    from nanoptera.reports.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and ("no published-style formula" in err or "never vanishes" in err)
    if argv[0] == "predict":  # the derivation's reason, named: chi'^2's local behaviour at each upper singularity
        assert "chi'^2 has an essential singularity at xi_1- and xi_1+ (e:chiloc2)" in err


@pytest.mark.slow  # the Toda and Hertz period-two derivations in SymPy, ~8 s
def test_the_reason_a_model_has_no_far_field_is_what_stops_it_at_its_singularities():
    """far_field_absence names what stops the far field at each singularity above the axis, from the
    derivation's local behaviour there: the Toda law's chi'^2 is an exponential of v_0's pole at both
    (e:chiloc2); the Hertz law's inner equation is nonlinear; the FPUT and resonator models have one."""
    from nanoptera.derive.derivation import derive
    from nanoptera.derive.far_field import upper_singularities
    from nanoptera.derive.numeric import far_field_absence

    import mpmath
    from nanoptera.derive.symbols import c, eps, xi

    toda = derive("toda-diatomic")
    upper = list(upper_singularities(toda.shared.singularities))
    assert [s.label for s in upper] == ["xi_1-", "xi_1+"]
    # independently of the derivation's local analysis, numerically at eps = 0.5: an exponential of a
    # pole, exp(a / h), gives h log|chi'^2(xi_s + h)| -> Re(a) != 0; a pole of any order gives h log h -> 0
    slope = sp.lambdify(xi, toda.slope_squared.subs({eps: 0.5, c: 1.3}), "mpmath")
    with mpmath.workdps(40):
        for s in upper:
            at = [h * float(mpmath.log(abs(slope(mpmath.mpc(complex(s.location.subs(eps, 0.5))) + h))))
                  for h in (1e-4, 1e-5)]
            assert abs(at[0]) > 1 and at[1] == pytest.approx(at[0], rel=1e-3), (s.label, at)
    assert far_field_absence("toda-diatomic") == "chi'^2 has an essential singularity at xi_1- and xi_1+ (e:chiloc2)"
    assert far_field_absence("diatomic").startswith("at xi_1- and xi_1+, the inner equation is nonlinear")
    assert far_field_absence("fput-diatomic") is None and far_field_absence("toda-woodpile") is None


@pytest.mark.slow  # the FPUT far field's derivation, ~6 s cold
@pytest.mark.parametrize("argv, said", [(["--eps", "0.01", "--eta", "0.3"], "below the smallest double"),
                                        (["--eps", "1.5", "--eta", "0.3"], "assumption fails: eps small")])
def test_a_formula_out_of_its_range_says_so(argv, said, capsys):
    """A tail under double's range (about 10^-455 at eps 0.01) is refused in one line
    with its power of ten, never printed as 0; eps past the long-wave range is warned of."""
    from nanoptera.reports.cli import main

    code = main(["predict", "fput-diatomic", *argv, "--no-settled"])
    err = capsys.readouterr().err
    assert said in err and code == (2 if "double" in said else 0)
