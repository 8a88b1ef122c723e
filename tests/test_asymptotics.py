"""Exponential asymptotics on the exact core (numerics/asymptotics.py): the resonant residue against
an oscillator integrated directly, the generated outer expansion against the system it comes from,
the prediction against the nanopteron solver's exact tail, the corrections' switches, and the
command line."""
from __future__ import annotations

import json
import math
from dataclasses import replace
from itertools import islice

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from nanoptera.derive.numeric import travelling_wave_functions
from nanoptera.errors import PredictionError
from nanoptera.numerics import asymptotics, bind, nanopteron as tw
from nanoptera.numerics.asymptotics import predictor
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


@pytest.mark.slow  # ~15 s: the outer series to high order
def test_outer_series_sums_to_the_elimination():
    """The generated outer expansion (derive.travelling_wave.outer_series) against the finite-eta
    system's own symbol: summed to all orders it is the Schur complement of the force-free strain;
    at order 0 it is the eta = 0 effective chain's symbol (1:woodpile12)."""
    f = travelling_wave_functions("woodpile")
    kap = np.linspace(0.1, 6.0, 7)
    args = dict(c=2.2, alpha=1.5, delta=10.0, eta=0.2, k=4.0)
    A = [[np.broadcast_to(g(kappa=kap, **args), kap.shape).astype(complex) for g in row] for row in f.system.linear]
    (keep,), (drop,) = f.outer.kept, [j for j in range(2) if j not in f.outer.kept]
    schur = A[keep][keep] - A[keep][drop] * A[drop][keep] / A[drop][drop]
    base = np.broadcast_to(f.outer.system.linear[0][0](kappa=kap, **args), kap.shape)
    coupling, ratio = f.outer.coupling(kappa=kap, **args), f.outer.ratio(kappa=kap, **args)
    assert np.allclose(base + coupling / (1 - ratio), schur, rtol=1e-12)  # a geometric series, summed
    effective = np.broadcast_to(f.effective.linear[0][0](kappa=kap, **args), kap.shape)
    assert np.allclose(base + coupling, effective, rtol=1e-12)
    assert travelling_wave_functions("diatomic").outer is None  # its light particles sit between two contacts


@pytest.mark.parametrize("delta, eps, k", [
    pytest.param(10.0, 0.5, 4.0, marks=pytest.mark.slow),  # ~19 s: four solves of small (1e-10) tails
    (1.0, 0.5, 1.0)])  # ~3 s, the same checks
def test_exact_core_against_the_solver(delta, eps, k):
    """At eta 0.125 to 0.25 (tails 1e-10 to 1e-3, each resolved by the solver) the prediction with
    every correction is within 3% of the solver's exact tail, and within 4x its truncation estimate
    (the orders converge algebraically, so the last order's change underestimates what is left); both
    are regression margins, ~1.4x this code's largest error at these points. Without the outer
    expansion it is off by more than twice the error with it, at eta 0.15 and 0.2."""
    for eta in (0.125, 0.15, 0.2, 0.25):
        solved = WOOD.nanopteron(alpha=1.5, delta=delta, eta=eta, k=k, speed=WOOD.speed(alpha=1.5, delta=delta, eps=eps))
        assert solved["resolved"]
        cfg = WOOD.config(alpha=1.5, delta=delta, eps=eps, eta=eta, k=k)
        p = WOOD.predict_exact(cfg)
        error = abs(p["amplitude_v"] - solved["raw_amplitude_v"])
        assert error < 0.03 * solved["raw_amplitude_v"]
        assert error < 4 * p["truncation_error"]
        if eta in (0.15, 0.2):
            loaded = WOOD.predict_exact(cfg, corrections=asymptotics.Corrections(outer=False))["amplitude_v"]
            assert abs(loaded - solved["raw_amplitude_v"]) > 2 * error


def test_optimal_truncation_says_where_the_orders_end_still_falling():
    """Changes halving up to the last order: that order, its change and the ratio 0.5; changes that
    turn (the series past its smallest term) or fall below ``enough``: no ratio (exact arithmetic on
    powers of two, but for the sums of 1: 1e-15)."""
    geometric = [(m, [1 + 0.5**m]) for m in range(1, 7)]
    cut = asymptotics.optimal_truncation(iter(geometric))
    assert cut.order == 6 and cut.errors[0] == pytest.approx(0.5**6, rel=1e-15)
    assert cut.still_falling == pytest.approx(0.5, rel=1e-15)
    turning = asymptotics.optimal_truncation((m, [v]) for m, v in enumerate([1.0, 0.5, 0.4, 0.38, 0.5, 0.9], 1))
    assert turning.order == 4 and turning.still_falling is None
    enough = asymptotics.optimal_truncation(iter(geometric), enough=0.05)
    assert enough.order == 5 and enough.still_falling is None


def test_a_prediction_whose_orders_end_still_falling_says_so(capsys):
    """The woodpile's outer expansion at eta 0.2 (its orders' changes falling algebraically) ends where
    Newton's method cannot solve the next order: the prediction is the last order's, its changes'
    last ratio is that of the residues order by order, and the command line warns of it."""
    cfg = WOOD.config(alpha=1.5, delta=10.0, eps=0.3, eta=0.2)
    predictor = WOOD.stokes_predictor(cfg, WOOD.speed(alpha=1.5, delta=10.0, eps=0.3))
    tail = predictor.tails()[0]
    pairs = list(predictor.pairs(asymptotics.Corrections()))
    start = predictor.core(predictor.loaded_speed)
    values = [asymptotics.core_residues(predictor.problem, core, pairs)[0]
              for _, core in asymptotics.outer_cores(predictor.problem, predictor.outer, start)]
    assert tail.order == len(values) < asymptotics.MAX_ORDER
    changes = np.abs(np.diff(values))
    assert np.all(np.diff(changes) < 0)
    # the same deterministic solves again: equal to the round-off of the ratio's division
    assert tail.still_falling == pytest.approx(changes[-1] / changes[-2], rel=1e-12)
    assert main(["predict", "woodpile", "--alpha", "1.5", "--delta", "10", "--eps", "0.3", "--eta", "0.2", "--core",
                 "exact", "--no-settled", "--json"]) == 0
    assert any("still fall" in w for w in json.loads(capsys.readouterr().out)["warnings"])


def test_round_off_floor_is_the_change_noise_at_the_tolerance_makes():
    """A linear functional ``g . y`` of a core perturbed by noise within ``tol`` times its largest
    value moves by at most ``tol max|y| sum|g|`` (the bound), and by more than nothing."""
    y = np.array([np.cos(np.linspace(0.0, 3.0, 64))])
    g = np.linspace(-1.0, 2.0, 64)
    floor = asymptotics.round_off_floor(lambda z: [complex(g @ z[0])], y, 1e-15)[0]
    assert 0 < floor <= 1e-15 * np.max(np.abs(y)) * np.sum(np.abs(g))


def test_a_prediction_near_its_round_off_floor_says_it(monkeypatch):
    """fput-diatomic at eta 0.17 (a tail of ~7e-15): the core's round-off at Newton's tolerance moves
    the prediction by far more than its truncation error (the orders' last change), and a prediction
    within the margin of its floor is refused, in one line naming the floor."""
    fput = chain("fput-diatomic")
    cfg = fput.config(eps=0.5, eta=0.17)
    p = fput.predict_exact(cfg)
    assert p["round_off_floor"] > 10 * p["truncation_error"]
    assert p["amplitude_v"] > asymptotics.ROUND_OFF_MARGIN * p["round_off_floor"]
    monkeypatch.setattr(predictor, "ROUND_OFF_MARGIN", 1e3 * p["amplitude_v"] / p["round_off_floor"])
    with pytest.raises(PredictionError, match="round-off floor"):
        fput.predict_exact(cfg)


def test_corrections_switch_and_matter():
    """Each correction switched off changes the prediction; without the loaded speed the eta = 0
    core sits at the wave's own speed, nearer its own (higher) sound speed: wider, a smaller tail."""
    cfg = WOOD.config(alpha=1.5, delta=10.0, eps=0.5, eta=0.15, k=4.0)
    off = lambda **kw: WOOD.predict_exact(cfg, corrections=asymptotics.Corrections(outer=False, **kw))
    on, unloaded, unmatched = off(), off(loaded_speed=False), off(matched_wavenumber=False)
    assert on["core_speed"] != on["speed"] and unloaded["core_speed"] == unloaded["speed"]
    assert unmatched["transform_wavenumber"] == unmatched["wavenumber_formula"] != unmatched["wavenumber"]
    assert unloaded["amplitude_v"] < 0.5 * on["amplitude_v"]  # measured: 0.12 of it
    assert unmatched["amplitude_v"] != pytest.approx(on["amplitude_v"], rel=0.01)
    full = WOOD.predict_exact(cfg)
    assert full["corrections"]["outer"] and full["outer_order"] >= 2 and on["outer_order"] is None


def test_predict_exact_core_json(capsys):
    args = ["predict", "woodpile", "--alpha", "1.5", "--delta", "10", "--eps", "0.5", "--eta", "0.15", "--k", "4",
            "--no-settled"]  # the c_eps wave's prediction alone (the settled wave: test_settled)
    assert main([*args, "--core", "exact", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"speed", "wavenumber", "frequency", "amplitude_v", "core_speed", "corrections", "tails"} <= out.keys()
    assert out["corrections"] == {"outer": True, "loaded_speed": None, "matched_wavenumber": True, "recoil": None,
                                  "exact_solutions": None, "recoil_amplitude": None, "light_residual": None}
    assert main([*args, "--core", "exact", "--without", "outer", "--without", "loaded-speed", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["corrections"] == {"outer": False, "loaded_speed": False,
                                                                  "matched_wavenumber": True, "recoil": None,
                                                                  "exact_solutions": None, "recoil_amplitude": None,
                                                                  "light_residual": None}


@pytest.mark.slow  # ~60 s: five diatomic exact-core predictions, each its light response's outer orders
def test_predict_exact_diatomic_recoil_amplitude_switch(capsys):
    """``--without recoil-amplitude`` keeps the recoil in the phase alone (a different tail); without the
    recoil it does not apply (null). ``--without light-residual`` drives the response by the heavy
    motion alone: another tail at eta 0.2, and at 0.3, where its orders drift by 7% to 9% an order,
    none (one line, exit 2)."""
    args = ["predict", "diatomic", "--delta", "5", "--eps", "0.5", "--eta", "0.3", "--core", "exact", "--json",
            "--no-settled"]
    read = lambda extra: (main([*args, *extra]), json.loads(capsys.readouterr().out))[1]
    full, phase = read([]), read(["--without", "recoil-amplitude"])
    assert full["corrections"]["recoil_amplitude"] is True and phase["corrections"]["recoil_amplitude"] is False
    assert phase["amplitude_v"] != pytest.approx(full["amplitude_v"], rel=1e-3)  # measured 9% apart at eta 0.3
    assert read(["--without", "recoil"])["corrections"]["recoil_amplitude"] is None
    assert main([*args, "--without", "light-residual"]) == 2
    assert "does not converge" in capsys.readouterr().err
    at02 = [{"0.3": "0.2"}.get(a, a) for a in args]
    at = lambda extra: (main([*at02, *extra]), json.loads(capsys.readouterr().out))[1]
    full, heavy = at([]), at(["--without", "light-residual"])
    assert full["corrections"]["light_residual"] is True and heavy["corrections"]["light_residual"] is False
    assert heavy["amplitude_v"] != pytest.approx(full["amplitude_v"], rel=1e-3)  # measured 1.8% apart at eta 0.2


@pytest.mark.parametrize("extra", [["--without", "loaded-speed"], ["--core", "exact", "--two-sided"],
                                   ["--core", "exact", "--without", "speed"]])
def test_predict_exact_core_bad_input(capsys, extra):
    args = ["predict", "woodpile", "--alpha", "1.5", "--delta", "10", "--eps", "0.5", "--eta", "0.15"]
    assert main([*args, *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nanoptera: error: ")


def test_singularity_methods_find_the_kdv_poles():
    """On the KdV core both methods find its poles: the strain u_0(x + 1/2) - u_0(x - 1/2) of 1:u0
    has simple poles at +-1/2 + i pi / (2 eps) (1:u0loc), eps the one whose c_eps is the core's
    speed. AAA to 1e-6 and stable under resampling; the spectrum's decay distance to 1e-3 and its
    power 0 (a simple pole) to 0.01 (the fit's band ends 1e3 above the long-double plateau)."""
    cfg = WOOD.config(alpha=1.5, delta=10.0, eps=0.3, eta=0.15, k=1.0)
    s = WOOD.core_structure(cfg)
    eps = bind.eps_of(travelling_wave_functions("woodpile").c_eps, {"alpha": 1.5, "delta": 10.0}, speed=s["loaded_speed"])
    pole = 0.5 + 1j * np.pi / (2 * eps)
    kdv = s["kdv"]
    assert abs(kdv["aaa_pole"] - pole) < 1e-6 and kdv["aaa_stable"]
    assert kdv["distance"] == pytest.approx(pole.imag, rel=1e-3)
    assert abs(kdv["power"]) < 0.01


def test_late_order_terms_grow_as_the_ansatz_on_the_kdv_core():
    """2:ansatz with beta = 1 on the KdV core: its outer expansion's j-th term over the
    factorial-over-power form of simple poles at its (AAA) pole is the poles' residue, the paper's
    1:u0loc residue with its sign turned (the strain u_0(x + 1/2) - u_0(x - 1/2) has +delta/(alpha - 1)
    at the pole with Re = +1/2), for j = 2..7 to 2e-3 (a regression margin over this code; below j = 2
    the next poles, 3x farther, still add; past j ~ 8 the spectrum's round-off cut does). The exact
    core's terms do not: they fall below a quarter of that form by j = 7."""
    from nanoptera import paper
    from nanoptera.derive.models import alpha, delta

    terms = WOOD.late_order_terms(WOOD.config(alpha=1.5, delta=10.0, eps=0.3, eta=0.15, k=1.0))
    residue = -float(paper.printed("1:u0loc", "residue").subs({delta: 10.0, alpha: 1.5}))
    assert np.allclose(terms["kdv"][1:7], residue, rtol=2e-3)
    assert abs(terms["exact"][6]) < residue / 4


@pytest.mark.slow  # ~18 s: the diatomic exact core
def test_without_the_outer_expansion_the_diatomic_residue_is_said(capsys):
    """The diatomic prediction without its outer expansion is the residue linearised about the rest
    state, and says what that misses: a warning in the JSON and on stderr, the corrections reporting
    the outer expansion off."""
    assert main(["predict", "diatomic", "--delta", "5", "--eps", "0.5", "--eta", "0.3", "--core", "exact",
                 "--without", "outer", "--json", "--no-settled"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["corrections"]["outer"] is False and out["outer_order"] is None
    assert any("compression-dependent frequency" in w for w in out["warnings"])
    assert "nanoptera: warning: " in captured.err


DIA = chain("diatomic")


def diatomic_problem(eta: float, speed: float) -> tw.Problem:
    """The solver's problem of the diatomic wave at delta = 5 (Hertzian, alpha = 3/2), bound directly."""
    return bind.problem(travelling_wave_functions("diatomic"), {"delta": 5.0, "eta": eta}, speed=speed)


def diatomic_light(eta: float) -> asymptotics.LightSystem:
    """The diatomic chain's light equations at delta = 5, bound directly."""
    return bind.light_system(travelling_wave_functions("diatomic"), {"delta": 5.0, "eta": eta})


@pytest.mark.slow  # ~7 s: the light equations simplified in SymPy, a diatomic core (e:chisquare's level and
# square root stay in the default tier: test_derive_turning_point.py::test_level_is_where_the_chisquare_stiffness_vanishes)
def test_light_response_holds_the_effective_chain_and_the_singulant():
    """The generated light equations (derive.travelling_wave.light_response) at zero offset: the light
    forces balance (e:diatomic22), the local stiffness is the singulant's 3 (delta - r/2)^(1/2)
    (e:chisquare, ``r = u0(xi + 1) - u0(xi - 1)``), and the heavy accelerations give the effective
    chain's residual (e:diatomic12, derived separately by derive.travelling_wave.effective_travelling_wave)."""
    import sympy as sp

    from nanoptera.derive.models import delta, diatomic
    from nanoptera.derive.travelling_wave import R0, W0, light_response

    resp = light_response(diatomic())
    assert sp.simplify(resp.light.subs(W0, 0)) == 0
    assert sp.simplify(-sp.diff(resp.light, W0).subs(W0, 0) - 3 * sp.sqrt(delta - R0 / 2)) == 0
    speed, eta = DIA.speed(delta=5.0, eps=0.5), 0.3
    problem = diatomic_problem(eta, speed)
    grid, start, tol = asymptotics.solver_grid(problem, "double")
    r = tw.effective_core(problem, speed, grid, start, tol).y[0] * 1.1  # off the wave: a residual to compare
    ls, op = diatomic_light(eta), asymptotics.Spectral(grid)
    mine = speed**2 * op.d2(r) - asymptotics.heavy_accelerations(ls, op, r, 0 * r)[0]
    theirs = tw.Collocation(problem.effective(speed), grid).residual(r[None, :])[0]
    assert np.max(np.abs(mine - theirs)) < 1e-12 * np.max(np.abs(theirs))  # two derivations, round-off apart


@pytest.mark.slow  # ~5 s: outer expansions and light residuals at a ladder of masses
def test_light_offset_order_is_the_power_of_the_mass():
    """The outer expansion's light offset at order M leaves the light equation a residual of order
    mass^(M + 1) (each order one power of eta^2, 2:govern2): the slope of its log against the mass'."""
    speed = DIA.speed(delta=5.0, eps=0.5)
    problem = diatomic_problem(0.3, speed)
    grid, start, tol = asymptotics.solver_grid(problem, "double")
    r = tw.effective_core(problem, speed, grid, start, tol).y[0]
    op = asymptotics.Spectral(grid)
    for order in (1, 2):
        sizes, masses = [], np.array([0.004, 0.008, 0.016])
        for m in masses:
            ls = replace(diatomic_light(0.3), mass=float(m))
            w = asymptotics.light_offset(ls, op, r, speed, order)
            left = ls.light(r, w) - m * (asymptotics.heavy_accelerations(ls, op, r, w)[1] + speed**2 * op.d2(w))
            sizes.append(np.max(np.abs(left)))
        slope = np.polyfit(np.log(masses), np.log(sizes), 1)[0]
        assert abs(slope - (order + 1)) < 0.1  # the next order's share at these masses: ~5% of the slope


@pytest.mark.slow  # ~5 s: six outer orders and a diatomic solve
def test_light_outer_cores_converge_to_the_solvers_core():
    """The outer expansion's heavy strain, order by order (light_outer_cores), against the nanopteron
    solver's travelling wave, which solves the lattice equations with no expansion: the difference in
    the core falls by one power of eta^2 an order (2:govern1-2:govern2), each ratio within 20% of
    eta^2 (the next order's share at eta 0.3), at eta 0.3, delta 5, eps 0.5, orders 1 to 6, where the
    differences stay well above the solver's own two-sided tail (~3e-7 in the heavy strain)."""
    eta = 0.3
    speed = DIA.speed(delta=5.0, eps=0.5)
    problem = diatomic_problem(eta, speed)
    grid, start, tol = asymptotics.solver_grid(problem, "double")
    first = tw.effective_core(problem, problem.loaded_speed(), grid, start, tol).y[0]
    orders = asymptotics.light_outer_cores(problem, diatomic_light(eta), first)
    cores = [r for _, r, _, _ in islice(orders, 6)]
    member = DIA.nanopteron(delta=5.0, eta=eta, speed=speed, solution=True)["solution"].members[0]
    assert member.grid.N == grid.N and member.grid.L == pytest.approx(grid.L, rel=1e-15)
    # the model's bonds v(n+1) - u(n) and u(n+2) - v(n+1), midpoints a quarter of the heavy spacing
    # either side of the light site x = n + 1: the heavy strain r(x) = u(n+2) - u(n) is their sum
    op, h = asymptotics.Spectral(grid), diatomic_light(eta).spacing
    s1, s2 = member.y.astype(float)
    solved = op.shift(s1, -h / 4) + op.shift(s2, h / 4)
    core = np.abs(tw.centred(grid)) < 8
    gaps = np.array([np.max(np.abs(solved - r)[core]) for r in cores])
    assert np.all((gaps[1:] / gaps[:-1] > 0.8 * eta**2) & (gaps[1:] / gaps[:-1] < 1.2 * eta**2))


@pytest.mark.slow  # ~12 s each: DOP853 at max_step 0.02 over 80 units on an interpolated forcing
@pytest.mark.parametrize("exact", [False, True])
def test_light_tail_is_the_driven_oscillators_tail(exact):
    """The light response's integral against the light offset integrated by DOP853 from rest ahead of
    the core to far behind it, where the stiffness does not vary (linear light force): there
    Liouville-Green solutions are exact, as are Numerov's to (k h)^4 / 240 ~ 4e-7, so both agree
    with it to the integrator's accuracy."""
    kappa_s, mass, speed = 4.0, 0.05, 1.5
    q = np.sqrt(kappa_s / mass) / speed
    ls = asymptotics.LightSystem(lambda r, w: -kappa_s * w + 0 * r, lambda r, w: -kappa_s + 0 * r * w,
                                 lambda r0, w0, r1, w1: np.tanh(r0) - np.tanh(r1), mass, ((0.5, -1.0), (0.5, 1.0)), 2.0)
    grid = tw.Grid(2048, 0.1)
    x = tw.centred(grid)
    r = -2.0 / np.cosh(0.8 * x) ** 2
    op = asymptotics.Spectral(grid)
    mean = asymptotics.heavy_accelerations(ls, op, r, 0 * r)[1] / speed**2
    predicted = asymptotics.light_tail(ls, grid, r, 0 * r, speed, q, exact_solutions=exact)
    fine = asymptotics.Spectral(grid).refined((mean,), 8)
    g = lambda s: -np.interp(s, fine[0], fine[1][0])
    X = 40.0
    sol = solve_ivp(lambda s, y: [y[1], -q**2 * y[0] + g(s)], (X, -X), [0.0, 0.0], method="DOP853",
                    rtol=1e-11, atol=1e-14, max_step=0.02)
    w, dw = sol.y[:, -1]
    # the interpolated forcing (linear between 8x refined samples, h = 0.0125): ~1e-4 of the tail
    assert abs(predicted) == pytest.approx(np.hypot(w, dw / q), rel=1e-3)
    # the light equation's residual about any decaying offset: its own response, <u, (d^2 + q^2) w>,
    # vanishes (to the response integral's discretisation: measured 7e-8 of this tail on Liouville-Green's
    # solutions, 2e-8 on Numerov's)
    offset = 0.3 / np.cosh(0.8 * x) ** 2
    about = asymptotics.light_tail(ls, grid, r, offset, speed, q, exact_solutions=exact, light_residual=True)
    assert about == pytest.approx(predicted, rel=1e-6)
    assert abs(about) == pytest.approx(np.hypot(w, dw / q), rel=1e-3)  # and so DOP853's, as above


@pytest.mark.parametrize("exact", [False, True])
def test_light_tail_refuses_a_core_that_opens_a_contact(exact):
    """A heavy strain past the level at which the light particle's contacts open (2 delta: there the
    light stiffness, 3 (delta - r/2)^(1/2) at zero offset, e:chisquare, is not real) is refused with
    that reason, not a NaN."""
    speed, eta = DIA.speed(delta=5.0, eps=0.5), 0.3
    problem = diatomic_problem(eta, speed)
    grid, start, tol = asymptotics.solver_grid(problem, "double")
    r = tw.effective_core(problem, speed, grid, start, tol).y[0]
    opened = -2.0 * r  # the core's strain is negative, its largest |r| 5.4: here up to 10.7 > 2 delta
    assert np.max(opened) > 2 * 5.0
    q = DIA.stokes_predictor(DIA.config(delta=5.0, eps=0.5, eta=eta), speed).resonances[0]
    with pytest.raises(tw.SolverError, match="a contact opens"):
        asymptotics.light_tail(diatomic_light(eta), grid, opened, 0 * opened, speed, q, exact_solutions=exact)


def test_homogeneous_solution_converges_at_fourth_order():
    """Numerov's method on u'' + k^2 u = 0 with a complex, varying k^2 = q^2 (1 + a sech^2 x), started
    on two exact samples of DOP853's solution (rtol 1e-13): its error at the far end falls as h^4
    (slope fit over h = 0.04 ... 0.005 within 0.1 of 4: the h^6 term's share over these steps is far
    smaller), and at the finest step it is below 1e-6 of the solution (a regression margin, ~10x this
    code's error there; DOP853's own error is ~1e-12)."""
    q, a, L = 5.0, 0.3 + 0.1j, 10.0
    k2 = lambda x: q**2 * (1 + a / np.cosh(x) ** 2)
    ref = solve_ivp(lambda x, y: [y[1], -k2(x) * y[0]], (L, -L), [1.0 + 0j, 1j * q], method="DOP853",
                    rtol=1e-13, atol=1e-15, dense_output=True)
    steps, errors = [0.04, 0.02, 0.01, 0.005], []
    for h in steps:
        x = np.linspace(-L, L, int(round(2 * L / h)) + 1)
        u = asymptotics.homogeneous_solution(k2(x), float(x[1] - x[0]), ref.sol(x[-2:])[0])
        errors.append(abs(u[0] - ref.sol(-L)[0]) / abs(ref.sol(-L)[0]))
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert slope == pytest.approx(4.0, abs=0.1)
    assert errors[-1] < 1e-6


@pytest.mark.slow  # ~80 s: nine diatomic predictions (each the light response's outer orders) and a solve
def test_diatomic_prediction_and_its_zero_against_the_solver():
    """The diatomic tail on the outer expansion's core, against the nanopteron solver at the nominal
    speed (delta 5, eps 0.5): at eta 0.2 within the 10% the prediction is held to, and its sign
    changes within 0.002 either side of each of the solver's zeros (0.18815, 0.21277, 0.24972 and
    0.31505: the solver's tail root-found in long double, a regression value of this code, not
    printed; the paper's eta ~ 0.25 and ~ 0.32, text below F:Diatomic, place two of them to 2 digits).
    0.002 is tight enough to fail the prediction without its corrections: driven by the heavy motion
    alone the third zero moves out of it, and without the recoil the first and last do."""
    speed = DIA.speed(delta=5.0, eps=0.5)
    solved = DIA.nanopteron(delta=5.0, eta=0.2, speed=speed)["raw_amplitude_v"]
    predicted = DIA.predict_exact(DIA.config(delta=5.0, eps=0.5, eta=0.2))
    assert predicted["corrections"]["outer"] and predicted["outer_order"] >= 2
    assert all(predicted["corrections"][name] for name in ("recoil", "exact_solutions", "recoil_amplitude",
                                                           "light_residual"))
    assert predicted["amplitude_v"] == pytest.approx(solved, rel=0.10)
    for zero in (0.18815, 0.21277, 0.24972, 0.31505):
        signs = [np.sign(DIA.stokes_predictor(DIA.config(delta=5.0, eps=0.5, eta=e), speed).tails()[0].phasor.real)
                 for e in (zero - 0.002, zero + 0.002)]
        assert signs[0] == -signs[1]


@pytest.mark.slow  # ~10 s: the light response's orders both ways at eta 0.3, and a solve
def test_light_residual_orders_agree_where_the_heavy_forcing_drifts():
    """At eta 0.3 (the recoil 9% of the light stiffness at the resonance) the light response driven by
    the light equation's residual changes by under 1% of the solver's tail an order from the third on
    and is within the 10% target the prediction is held to; driven by the heavy motion alone, whose
    orders count the outer offset's recoil again each time, it drifts by over 5% an order (1% and 5%:
    bounds set between this code's values for the two, so that each behaviour fails the other's)."""
    eta, speed = 0.3, DIA.speed(delta=5.0, eps=0.5)
    solved = DIA.nanopteron(delta=5.0, eta=eta, speed=speed)
    tail = solved["raw_amplitude_v"] * math.copysign(1.0, math.cos(solved["phase"]))
    predictor = DIA.stokes_predictor(DIA.config(delta=5.0, eps=0.5, eta=eta), speed)
    steps = lambda orders: np.abs(np.diff([v for m, v in orders if m >= 3])) / abs(tail)
    residual, heavy = (predictor.light_orders(asymptotics.Corrections(light_residual=on)) for on in (True, False))
    assert len(residual) >= 6 and np.all(steps(residual) < 0.01) and np.all(steps(heavy) > 0.05)
    assert predictor.tails()[0].phasor.real == pytest.approx(tail, rel=0.10)


@pytest.mark.slow  # ~6 s: five outer orders and four light tails
def test_forcing_band_drops_round_off_not_the_tail(monkeypatch):
    """The response's forcing above FORCING_BAND times the largest local wavenumber is round-off the
    outer orders grow: at eta 0.2 the band changes the first order's tail by under 1e-5 (the
    solutions' content there) and the fifth's by over 5e-3 (the round-off grows 5x to 10x an order)."""
    eta, speed = 0.2, DIA.speed(delta=5.0, eps=0.5)
    problem, ls = diatomic_problem(eta, speed), diatomic_light(eta)
    grid, start, tol = asymptotics.solver_grid(problem, "double")
    first = tw.effective_core(problem, problem.loaded_speed(), grid, start, tol).y[0]
    cores = {m: (r, w) for m, r, w, _ in islice(asymptotics.light_outer_cores(problem, ls, first), 5)}
    q = DIA.stokes_predictor(DIA.config(delta=5.0, eps=0.5, eta=eta), speed).resonances[0]

    def change(order: int) -> float:
        r, w = cores[order]
        tail = lambda: asymptotics.light_tail(ls, grid, r, w, speed, q, recoil=True, exact_solutions=True,
                                              recoil_amplitude=True, light_residual=True)
        banded = tail()
        monkeypatch.setattr(asymptotics.response, "FORCING_BAND", math.inf)
        whole = tail()
        monkeypatch.undo()
        return abs(banded / whole - 1)
    assert change(1) < 1e-5 and change(5) > 5e-3


def test_recoil_slope_is_the_optical_branchs_group_velocity():
    """The residue's normalisation with the recoil in the amplitude, kappa_inf / q = 1 + G'(q) / (2 c^2
    q) (numerics.asymptotics.light_tail), against 1 - v_g / c with v_g the group velocity of the
    lattice's optical branch (the generated dispersion relation, reports' TailBranch, by a central
    difference): the recoil is first order in the mass, so they differ at O(mass^2): under mass^2
    (mass = eta^2) at eta 0.2 and 0.3."""
    speed = DIA.speed(delta=5.0, eps=0.5)
    for eta in (0.2, 0.3):
        cfg = DIA.config(delta=5.0, eps=0.5, eta=eta)
        ls, q = diatomic_light(eta), DIA.stokes_predictor(cfg, speed).resonances[0]
        branch = DIA.branch(cfg)
        assert branch.crossing(speed) == pytest.approx(q, rel=1e-12)  # the same resonance, two derivations
        ratio = 1 + asymptotics.rest_recoil(ls, q, derivative=1) / (2 * speed**2 * q)
        assert abs(ratio - (1 - branch.group_velocity(q) / speed)) < ls.mass**2


def test_adjoint_recoil_terms_are_the_transpose():
    """recoil_terms(adjoint=True) is the transpose of the recoil operator G[a](x) = sum g(x) a(x + s) on
    the periodic grid: sum G[a] b = sum a G^T[b] for any a, b (shifts exact: spectral), to round-off."""
    speed, eta = DIA.speed(delta=5.0, eps=0.5), 0.3
    problem = diatomic_problem(eta, speed)
    grid, start, tol = asymptotics.solver_grid(problem, "double")
    r = tw.effective_core(problem, speed, grid, start, tol).y[0]
    ls, op = diatomic_light(eta), asymptotics.Spectral(grid)
    w = asymptotics.light_offset(ls, op, r, speed, 1)
    x = tw.centred(grid)
    a, b = np.exp(-((x - 1.0) ** 2) / 4), np.cos(x) / np.cosh(x / 3)  # smooth, decaying: resolved on the grid
    apply = lambda terms, f: sum(g * op.shift(f, s) for g, s in terms)
    direct, adjoint = asymptotics.recoil_terms(ls, op, r, w), asymptotics.recoil_terms(ls, op, r, w, adjoint=True)
    left, right = np.sum(apply(direct, a) * b), np.sum(a * apply(adjoint, b))
    assert abs(left - right) < 1e-12 * np.sum(np.abs(apply(direct, a) * b))


def test_recoil_on_the_rest_state_is_the_optical_branch():
    """The recoil's local wavenumber on the rest state, sqrt((K_inf - mass G) / mass) / c, against the
    resonance of the travelling-wave system's symbol (det L(q) = 0, numerics.nanopteron): within a tenth
    of the light stiffness alone's miss (the recoil removes the O(mass) part of it; the O(mass^2) is left)."""
    speed = DIA.speed(delta=5.0, eps=0.5)
    for eta in (0.2, 0.3):
        cfg = DIA.config(delta=5.0, eps=0.5, eta=eta)
        ls, q = diatomic_light(eta), DIA.stokes_predictor(cfg, speed).resonances[0]
        K_inf = float(-ls.dlight(np.zeros(1), np.zeros(1))[0])
        alone = math.sqrt(K_inf / ls.mass) / speed
        recoil = math.sqrt((K_inf - ls.mass * asymptotics.rest_recoil(ls, q)) / ls.mass) / speed
        assert abs(recoil - q) < 0.1 * abs(alone - q)


def test_light_newton_matrix_is_the_residuals_derivative():
    """The light collocation's Newton matrix (the heavy chain's, plus the light offsets' part linearised
    order by order, light_offset_tangent) equals central differences of its folded residual, at order 3
    on a coarse grid: step 1e-6, so their round-off is ~1e-16 of the O(100) residual over 1e-6, 1e-8,
    ~1e-10 of the largest entry, and their truncation error smaller. The light offsets' part is checked
    to be far above that tolerance (it is O(mass) of the matrix)."""
    speed, eta = DIA.speed(delta=5.0, eps=0.5), 0.3
    col = asymptotics.LightCollocation(diatomic_problem(eta, speed).effective(speed), tw.Grid(64, 0.5),
                                       diatomic_light(eta), speed, 3)
    x, weight = tw.centred(col.grid), tw.far_window(col.grid, 10.0)
    y = col.unfold(col.fold(-0.5 / np.cosh(x / 2)[None, :] ** 2))
    J = col.matrix(y, weight)[:-1, :-1]
    heavy = tw.Collocation.matrix(col, y, weight)[:-1, :-1]
    z = col.fold(y)
    fd = np.stack([(col.fold(col.residual(col.unfold(z + e))) - col.fold(col.residual(col.unfold(z - e)))) / 2e-6
                   for e in np.eye(z.size) * 1e-6], axis=1)
    assert np.max(np.abs(J - fd)) < 1e-8 * np.max(np.abs(fd))
    assert np.max(np.abs(J - heavy)) > 1e-4 * np.max(np.abs(fd))
