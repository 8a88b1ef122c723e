"""Exponential asymptotics on the exact core (numerics/asymptotics.py): the resonant residue against
an oscillator integrated directly, the prediction against the nanopteron solver's exact tail, the
corrections' switches, and the command line."""
from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from nanoptera.numerics import asymptotics, nanopteron as tw
from nanoptera.reports.cli import main
from nanoptera.reports.registry import chain

WOOD = chain("woodpile")


def oscillator(c: float, omega: float) -> tw.AdvanceDelay:
    """``c^2 r'' + omega^2 r = -N``: one strain, one force, no linear part in the force."""
    one = lambda k: np.ones((1, 1, np.size(k)))
    return tw.AdvanceDelay(lambda k: (omega**2 - c**2 * np.atleast_1d(k) ** 2)[None, None, :], one, ((0, 1.0),),
                           lambda y: 0 * y, lambda y: 0 * y, 1.0, (0,))


def test_residue_is_the_tail_of_the_driven_oscillator():
    """The residue formula against the oscillator integrated by DOP853 from rest ahead of a
    Gaussian forcing to far behind it: the free oscillation's amplitude."""
    c, omega, width = 1.3, 2.0, 0.7
    q = omega / c
    N = lambda x: np.exp(-(x / width) ** 2)
    forcing = np.array([np.sqrt(np.pi) * width * np.exp(-(q * width / 2) ** 2)])  # N^(q), exactly
    predicted = abs(asymptotics.resonant_residue(oscillator(c, omega), lambda k: np.ones((1, np.size(k))), forcing, q))
    X = 12 * width
    sol = solve_ivp(lambda x, y: [y[1], -(omega**2 * y[0] + N(x)) / c**2], (X, -X), [0.0, 0.0],
                    method="DOP853", rtol=1e-12, atol=1e-14)
    r, dr = sol.y[:, -1]
    # DOP853 at rtol 1e-12 over ~10 periods: the amplitude to ~1e-10; 1e-8 leaves room
    assert predicted == pytest.approx(float(np.hypot(r, dr / q)), rel=1e-8)


@pytest.mark.parametrize("delta, eps, k", [(10.0, 0.5, 4.0), (1.0, 0.5, 1.0)])
def test_exact_core_within_ten_percent_of_the_solver(delta, eps, k):
    """At eta 0.125 to 0.2 (tails 1e-11 to 1e-4, each resolved by the solver) the corrected
    prediction is within the issue's 10% target of the solver's exact tail, and its error grows
    with eta (it leaves out the core's O(eta^2) correction)."""
    etas = (0.125, 0.15, 0.175, 0.2)
    devs = []
    for eta in etas:
        solved = WOOD.nanopteron(delta, eta, WOOD.speed(delta, eps, 1.5), 1.5, k)
        assert solved["resolved"]
        predicted = WOOD.predict_exact(WOOD.config(delta, eps, eta, 1.5, k))["amplitude"]
        devs.append(abs(predicted / solved["raw_amplitude_v"] - 1))
    assert max(devs) < 0.10
    assert devs[-1] > devs[1]  # measured: 5% at 0.15, 9% at 0.2


def test_corrections_switch_and_matter():
    """Each correction switched off changes the prediction; without the loaded speed the eta = 0
    core sits at the wave's own speed, nearer its own (higher) sound speed: wider, a smaller tail."""
    cfg = WOOD.config(10.0, 0.5, 0.15, 1.5, 4.0)
    on = WOOD.predict_exact(cfg)
    unloaded = WOOD.predict_exact(cfg, corrections=asymptotics.Corrections(loaded_speed=False))
    unmatched = WOOD.predict_exact(cfg, corrections=asymptotics.Corrections(matched_wavenumber=False))
    assert on["core_speed"] != on["c"] and unloaded["core_speed"] == unloaded["c"]
    assert unmatched["transform_wavenumber"] == unmatched["wavenumber_formula"] != unmatched["wavenumber"]
    assert unloaded["amplitude"] < 0.5 * on["amplitude"]  # measured: 0.12 of it
    assert unmatched["amplitude"] != pytest.approx(on["amplitude"], rel=0.01)


def test_predict_exact_core_json(capsys):
    args = ["predict", "woodpile", "--alpha", "1.5", "--delta", "10", "--eps", "0.5", "--eta", "0.15", "--k", "4"]
    assert main([*args, "--core", "exact", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"c", "wavenumber", "frequency", "amplitude", "core_speed", "corrections", "tails"} <= out.keys()
    assert out["corrections"] == {"loaded_speed": True, "matched_wavenumber": True}
    assert main([*args, "--core", "exact", "--without", "loaded-speed", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["corrections"]["loaded_speed"] is False


@pytest.mark.parametrize("extra", [["--without", "loaded-speed"], ["--core", "exact", "--two-sided"],
                                   ["--core", "exact", "--without", "speed"]])
def test_predict_exact_core_bad_input(capsys, extra):
    args = ["predict", "woodpile", "--alpha", "1.5", "--delta", "10", "--eps", "0.5", "--eta", "0.15"]
    assert main([*args, *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nanoptera: error: ")
