"""Models as data (derive.lattice, derive.models): the paper's chains generated from a family and a force
law are the hand-written ones; every shipped model derives; a model without a KdV limit is refused in
one line; a user's model runs through derive, predict and nanopteron without a file of the package."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest
import sympy as sp

import reference_models
from nanoptera.derive import lattice, leading_order
from nanoptera.derive.derivation import derive, local_behaviour
from nanoptera.derive.models import MODELS, SHIPPED, chain_model, model
from nanoptera.derive.numeric import travelling_wave_functions
from nanoptera.derive.symbols import r
from nanoptera.errors import ModelError, NoWaveError
from nanoptera.numerics import advance_delay, bind

NEW = ("fput-diatomic", "toda-diatomic", "toda-woodpile")


@pytest.mark.parametrize("name", ["woodpile", "diatomic"])
def test_the_paper_chains_are_generated_as_written(name):
    """1:gov1-1:gov2 and e:diatomic1-e:diatomic2 as written by hand: the same equations, parameters,
    bonds and tail from the family and the Hertzian law."""
    hand, generated = getattr(reference_models, name)(), chain_model(name)
    assert generated.heavy_equation == hand.heavy_equation
    assert generated.light_equation == hand.light_equation
    assert (generated.parameters, generated.spacing, generated.bonds, generated.tail) == (
        hand.parameters, hand.spacing, hand.bonds, hand.tail)


# the period-two models' travelling-wave derivations (~5 s each from an empty cache) in the slow tier;
# the Toda woodpile holds the same contract in the default one
@pytest.mark.parametrize("name", [pytest.param(m, marks=pytest.mark.slow) if m != "toda-woodpile" else m for m in NEW])
def test_the_long_wave_sound_speed_is_the_exact_systems(name):
    """c_eps at eps = 0 (1:longwave from the KdV reduction's series) against the exact eta = 0
    advance-delay system's Fourier symbol (derive.travelling_wave, a different route from the same
    lattice): just above it the symbol has a decaying core, just below none. 1e-3 brackets it well
    outside the root finder's tolerance (advance_delay, 1e-14). Below it the search goes on to decay
    rates whose cosh overflows: that is no root, and no floating-point warning either."""
    f = travelling_wave_functions(name)
    values = model(name).defaults()
    c0 = float(f.c_eps(**{p: values[p] for p in f.law_parameters}, epsilon=0.0))
    problem = bind.problem(f, values, speed=c0)
    assert advance_delay.core_decay(problem.effective(c0 * 1.001)) > 0
    with warnings.catch_warnings(), pytest.raises(NoWaveError):
        warnings.simplefilter("error")
        advance_delay.core_decay(problem.effective(c0 * 0.999))


def test_the_solitary_waves_polarity_follows_the_laws_curvature():
    """A law with T''(0) < 0 (Hertz, Toda) carries compression pulses, the FPUT law r + r^2 extension
    ones: the sign of the KdV amplitude A (e:kdv_soliton) is that of T''(0)."""
    for name, m in MODELS.items():
        A = leading_order.derive_leading_order(chain_model(name)).amplitude
        assert sp.sign(A.subs({p.symbol: p.default for p in m.parameters})) == m.polarity({})


@pytest.mark.slow  # derives four chains' late-order balances (~18 s)
def test_the_singulants_local_behaviour_is_found():
    """chi'^2 at the nearest singularity: a branch point of power -1/2 for the diatomic Hertzian chain
    (chi ~ (xi - xi_1-)^(3/4), e:chiloc2), constant for the woodpile (2:singulant: chi' = i sqrt(k)/c),
    a simple pole for the FPUT law (chi ~ (xi - xi_s)^(1/2), Lustri 2020) and an essential singularity
    for the Toda law (its stiffness exp(-r) of a pole), with v_0 a simple pole in every case."""
    found = {name: derive(name) for name in ("diatomic", "woodpile", "fput-diatomic", "toda-diatomic")}
    dia = found["diatomic"].slope_at["xi_1-"]
    assert (dia.kind, dia.power) == ("branch point", sp.Rational(-1, 2))
    assert found["woodpile"].slope_at["xi_0+"].kind == "regular"
    assert (found["fput-diatomic"].slope_at["xi_1-"].kind, found["fput-diatomic"].slope_at["xi_1-"].power) == ("pole", -1)
    assert found["toda-diatomic"].slope_at["xi_1-"].kind == "essential"
    # beta_2 from the local behaviour: 3/2 for the diatomic chain (e:v_outer), 1 for the woodpile
    # (1:Lambda), none where the singulant is not algebraic
    assert found["diatomic"].beta("xi_1-") == sp.Rational(3, 2) and found["woodpile"].beta("xi_0+") == 1
    assert found["fput-diatomic"].beta("xi_1-") == sp.Rational(5, 2) and found["toda-diatomic"].beta("xi_1-") is None
    assert all(b.kind == "pole" and b.power == -1 for d in found.values() for b in d.profile_at.values())


def test_local_behaviour_of_known_functions():
    """The classifier on expressions whose behaviour at 0 is known."""
    xi = sp.Symbol("xi")
    assert (local_behaviour(1 / xi**2, 0).kind, local_behaviour(1 / xi**2, 0).power) == ("pole", -2)
    assert local_behaviour(sp.sqrt(xi), 0).kind == "branch point"
    assert local_behaviour(sp.exp(1 / xi), 0).kind == "essential"
    assert local_behaviour(sp.cos(xi), 0).kind == "regular"


@pytest.mark.parametrize("law, condition", [(r**3 + r, "T''(0) != 0"), (-r + r**2, "T'(0) > 0"),
                                            (sp.sin(r) , "T''(0) != 0")])
def test_a_law_without_a_kdv_limit_is_refused(law, condition):
    with pytest.raises(ModelError, match=condition.replace("(", r"\(").replace(")", r"\)")):
        lattice.Model("bad", lattice.PERIOD_TWO, law)


def test_a_law_with_an_unknown_name_or_a_reserved_parameter_is_refused():
    with pytest.raises(ModelError, match="neither the strain r nor a parameter"):
        lattice.Model("bad", "period-two", r + sp.Symbol("b") * r**2)
    with pytest.raises(ModelError, match="taken"):
        lattice.Model("bad", "resonator", r + r**2, (lattice.Parameter("k", 1.0, 0.0, 2.0),))
    with pytest.raises(ModelError, match="unknown family"):
        lattice.Model("bad", "triatomic", r + r**2)
    with pytest.raises(ModelError, match="not an arithmetic expression"):
        lattice.parse_law("__import__('os')", ())


USER_MODEL = textwrap.dedent('''\
    # A lattice that is none of the five: the period-two chain with a cubic FPUT law
    name = "cubic-fput"
    family = "period-two"
    force = "r + r**2 + b*r**3"
    title = "FPUT chain with a cubic term"
    [parameters.b]
    default = 0.1
    range = [0, 1]
    meaning = "cubic stiffness"
    ''')


def run_cli(*argv: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nanoptera", *argv], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.slow  # derives the model in a fresh process (~30 s)
def test_a_users_model_runs_from_a_file_outside_the_package(tmp_path):
    """A TOML model in a folder of its own (no file of the package touched): derived, solved, and its
    exact-core prediction within 10% of the solver (the exact core's stated accuracy on the paper's chains)."""
    path = tmp_path / "cubic.toml"
    path.write_text(USER_MODEL)
    derived = run_cli("derive", "--model", str(path), cwd=tmp_path)
    assert derived.returncode == 0, derived.stderr
    assert "b*r" in derived.stdout.replace(" ", "") or "b*" in derived.stdout
    wave = ["--model", str(path), "--eta", "0.3", "--speed", "1.42", "--b", "0.2", "--json"]
    solved = run_cli("nanopteron", *wave, cwd=tmp_path)
    predicted = run_cli("predict", *wave, "--core", "exact", cwd=tmp_path)
    assert solved.returncode == 0 and predicted.returncode == 0, solved.stderr + predicted.stderr
    tail, exact = json.loads(solved.stdout), json.loads(predicted.stdout)
    assert tail["chain"] == "cubic-fput" and tail["b"] == 0.2 and tail["resolved"]
    assert abs(exact["amplitude_v"] / tail["raw_amplitude_v"] - 1) < 0.1
    refused = run_cli("nanopteron", *wave[:-3], "--b", "3", cwd=tmp_path)
    assert refused.returncode == 2 and refused.stderr.count("\n") == 1 and "b must lie in" in refused.stderr
    short = run_cli("simulate", "--model", str(path), "--eta", "0.4", "--eps", "0.4", "--b", "0.2", "--sites", "512",
                    "--t-final", "200", "--t-max", "200", "--json", cwd=tmp_path)
    assert short.returncode == 0, short.stderr
    run = json.loads(short.stdout)
    assert run["config"]["chain"] == "cubic-fput"
    assert run["config"]["params"] == [["b", 0.2]] and run["speed"] > 0 and run["solver_raw_amplitude_v"] > 0


@pytest.mark.parametrize("name, values, speed", [("fput-diatomic", {"eta": 0.3}, 1.42),
                                                 ("toda-woodpile", {"eta": 0.2, "k": 1.0}, 1.02)])
def test_the_exact_core_predicts_the_solver_on_the_new_models(name, values, speed):
    """The Stokes jump on the exact eta = 0 core (numerics.asymptotics) against the nanopteron solver,
    two independent computations from the same generated system: within 10%, the exact core's
    accuracy on the paper's chains."""
    from nanoptera.reports.model import ModelWave

    wave = ModelWave(model(name))
    solved = wave.nanopteron(values, speed=speed)
    predicted = wave.predict_exact(values, speed=speed)
    assert solved["resolved"]
    assert abs(predicted["amplitude_v"] / solved["raw_amplitude_v"] - 1) < 0.1


@pytest.mark.slow  # ~20 solver and ~20 exact-core waves (~40 s)
def test_the_solvers_anti_resonance_is_the_exact_cores():
    """The FPUT chain's tail vanishes between resonances as the Hertzian chain's does (its two
    singularities interfere, e:ortho): the solver's zero at a fixed speed (a sign change of its
    projected tail, refined) and the exact-core prediction's (its signed amplitude), two independent
    computations, within 0.002 in eta, the tolerance the issue sets zeros to."""
    from nanoptera.reports.model import ModelWave
    from nanoptera.reports.roots import zero_near

    wave = ModelWave("fput-diatomic")
    found = wave.antiresonances(wave.values({}), speed=1.5, eta_min=0.18, eta_max=0.21, points=7)["zeros"]
    (solver,) = [z["eta"] for z in found]

    def predicted(h):
        p = wave.predict_exact(wave.values({"eta": h}), speed=1.5)
        return None if p["signed_amplitude"] is None else (p["signed_amplitude"], p["truncation_error"])

    exact = zero_near(predicted, solver)
    assert exact["error"] is None and abs(exact["eta"] - solver) < 0.002


def test_a_model_without_interference_has_no_anti_resonances(capsys):
    from nanoptera.reports.cli import main

    status = main(["antiresonance", "toda-woodpile", "--speed", "1.02", "--eta-min", "0.1", "--eta-max", "0.4"])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "no anti-resonances" in err


def test_a_generated_law_gives_the_lattices_accelerations():
    """The period-two chain's relative accelerations with the generated Toda law (numerics.chains with
    a Law, reports.modelchain) against the equations below e:diatomicamp written out here with
    T(r) = 1 - exp(-r): r(2n)'' = (1 + eta^-2) F(r(2n)) - F(r(2n-1)) - eta^-2 F(r(2n+1)), F = -T."""
    from nanoptera.reports.registry import chain

    cfg = chain("toda-diatomic").config(eps=0.4, eta=0.3, sites=64, t_final=100.0)
    x = np.random.default_rng(1).normal(scale=0.1, size=(2, 32))
    F = lambda r: np.exp(-r) - 1.0
    w = 1 / 0.3**2
    fe, fo = F(x[0]), F(x[1])
    expected = np.stack([(1 + w) * fe - np.roll(fo, 1) - w * fo, (1 + w) * fo - np.roll(fe, -1) - w * fe])
    assert np.allclose(cfg.lattice().relative(x), expected, rtol=1e-14, atol=1e-15)  # a few ulp of the terms


@pytest.mark.slow  # derives the model (~6 s)
def test_a_users_contact_law_opens_as_the_hertz_kernel_does(tmp_path, monkeypatch):
    """A user's Hertzian law with its contact bracket (a decimal exponent, read as 3/2): the generated
    force past the bond's opening is the hand-written contact of numerics.chains (1:gov1), its
    stiffness finite there, and its potential's derivative T(r) - T(0) on both sides of the opening."""
    from nanoptera.derive.numeric import model_functions
    from nanoptera.numerics.chains import contact

    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    d = lattice.Parameter("d", 2.0, 0.1, 10.0, "precompression")
    user = lattice.Model("hertz-user", "period-two", -sp.Max(d.symbol - r, 0) ** 1.5, (d,))
    assert user.tension == -sp.Max(d.symbol - r, 0) ** sp.Rational(3, 2)
    f = model_functions(user)
    strain = np.linspace(-1.5, 4.0, 56)  # the bond opens at r = d = 2
    with np.errstate(all="raise"):  # no branch past the opening warns or overflows
        force, stiffness, potential = (g(strain, d=2.0) for g in (f.force, f.stiffness, f.potential))
    assert np.allclose(force, contact(2.0 - strain, 1.5), rtol=1e-14, atol=0)  # a few ulp of the power
    assert np.all(np.isfinite(stiffness)) and np.all(stiffness[strain > 2.0] == 0)
    h = 1e-5  # central difference: h^2 max|W^(3)| / 6 < 1e-10 here, away from the opening (W^(3) jumps)
    away = np.abs(strain - 2.0) > 2 * h
    slope = (f.potential(strain + h, d=2.0) - f.potential(strain - h, d=2.0)) / (2 * h)
    assert np.allclose(slope[away], (-force + 2.0**1.5)[away], rtol=0, atol=1e-8)  # and round-off 1e-16/h


@pytest.mark.slow  # planned runs to 1% (~20-40 s each)
@pytest.mark.parametrize("name, eta, eps", [("fput-diatomic", 0.4, 0.4), ("toda-woodpile", 0.3, 0.4)])
def test_a_models_converged_run_is_the_solvers_wave(name, eta, eps):
    """A planned run of a new model (the FPUT one mirrored, its solitary wave an extension) to 1%,
    its two measurements agreeing, against the solver at the run's measured speed: within 2%, the
    issue's tolerance for the new models. (A run's tail is a magnitude; where the family's tail
    changes sign, the sign changes in eta are found from the phases: reports.antiresonance, tests/test_sweep.py.)"""
    from nanoptera.reports.registry import FIGURE_RUN, chain

    ch = chain(name)
    run = ch.measure(ch.config(eps=eps, eta=eta, **FIGURE_RUN), progress=False, use_cache=False)
    assert run["converged"] and run["measurements_agree"] and run["amplitude_v"] > 0
    assert abs(run["solver_ratio"] - 1) < 0.02


def test_a_models_run_is_reconfigured_from_its_key():
    """A result's configuration (its cache key) gives the run again, its generated law bound (what the
    anti-resonance search's time-step checks rerun): the same key and the same force."""
    from nanoptera.reports.registry import chain

    ch = chain("toda-woodpile")
    cfg = ch.config(eps=0.4, eta=0.3, sites=256, t_final=100.0)
    again = ch.reconfigured(json.loads(json.dumps(cfg.key())))
    r = np.linspace(-0.2, 0.2, 5)
    assert again.key() == cfg.key() and np.array_equal(again.law.force(r), cfg.law.force(r))


def test_report_model_names_a_part_of_the_report(capsys):
    """``report --model`` builds one model's part; a name with none is one line, exit 2."""
    from nanoptera.reports import scenes
    from nanoptera.reports.cli import main

    assert {sc.chain for sc in scenes.SCENES.values()} == set(SHIPPED)  # every model has its part
    assert main(["report", "--model", "triatomic", "--no-pdf"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no part of the report" in err


def test_a_mirrored_models_run_is_a_result_the_cache_serves(tmp_path, monkeypatch):
    """The FPUT law runs mirrored (its solitary waves are extensions): its measured result is one of
    its kind (the tail's amplitude a magnitude), so the simulation cache serves it back instead of
    refusing and recomputing it at every read."""
    from nanoptera.reports import cache
    from nanoptera.reports.registry import chain

    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    ch = chain("fput-diatomic")
    cfg = ch.config(eps=0.5, eta=0.4, sites=512, t_final=200.0)
    stored = cache.store("fput-diatomic-simulation", cfg.key(), ch.simulation(cfg))
    assert stored["converged"] and stored["amplitude_v"] > 0
    assert cache.lookup("fput-diatomic-simulation", cfg.key()) == stored


def test_a_law_whose_potential_the_simulator_cannot_evaluate_is_refused(tmp_path, monkeypatch):
    """T(r) = r + r^2 exp(-r^2) has a KdV limit, but its potential needs erf, which the derived
    cache does not store: ModelError naming the potential, not an internal error."""
    from nanoptera.derive.numeric import model_functions

    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    user = lattice.Model("erf-law", "period-two", r + r**2 * sp.exp(-r**2))
    with pytest.raises(ModelError, match="potential .*erf"):
        model_functions(user)


WARM_WAVE = """
import runpy, sys
sys.argv = ['nanoptera', 'nanopteron', 'fput-diatomic', '--eta', '0.3', '--speed', '1.42', '--json']
try:
    runpy.run_module('nanoptera', run_name='__main__')
except SystemExit as stop:
    assert not stop.code, stop.code
print(sorted({'sympy', 'scipy.optimize'} & set(sys.modules)), file=sys.stderr)
"""


def test_a_shipped_models_wave_once_derived_needs_neither_sympy_nor_scipy_optimize(tmp_path):
    """A one-wave command on a shipped model reads the model's parameters, rest state and functions
    from the derived cache (no SymPy) and brackets its roots with numerics.brent (no scipy.optimize):
    the imports that would take most of its second."""
    runs = [subprocess.run([sys.executable, "-c", WARM_WAVE], cwd=tmp_path, capture_output=True, text=True,
                           timeout=300) for _ in range(2)]  # the first may derive
    assert all(run.returncode == 0 for run in runs), runs[-1].stderr
    assert runs[-1].stderr.strip().splitlines()[-1] == "[]"
    assert json.loads(runs[0].stdout) == json.loads(runs[1].stdout) | {"wall_s": json.loads(runs[0].stdout)["wall_s"]}


def test_a_wave_checks_its_rest_state_on_the_generated_functions_as_the_model_does():
    """ModelWave.values takes T'(0) and T''(0) from the generated functions; the model from SymPy:
    both refuse a value of the law's parameter at which the rest state carries no sound."""
    from nanoptera.reports.model import ModelWave

    soft = lattice.Model("soft-fput", "period-two", (1 - sp.Symbol("a", positive=True)) * r + r**2,
                         (lattice.Parameter("a", 0.5, 0.0, 2.0),))
    wave = ModelWave(soft)
    assert wave.values({"a": 0.25}) == soft.values({"a": 0.25}) == {"a": 0.25, "eta": 0.3}
    for check in (wave.values, soft.values):
        with pytest.raises(ModelError, match=r"needs T'\(0\) > 0 .* here T'\(0\) = -0.5"):
            check({"a": 1.5})
