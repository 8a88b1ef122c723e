"""The nanopteron solver (numerics/nanopteron.py) and the travelling-wave systems it solves
(derive/travelling_wave.py): the systems against the simulator's own lattice kernels, the Newton
matrix against finite differences, the eta = 0 core against the KdV wave (its order by a slope fit),
the one-sided tail against converged simulations, and the hard cases."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from nanoptera.derive.numeric import travelling_wave_functions
from nanoptera.numerics import bind, nanopteron as tw
from nanoptera.numerics.collocation import hankel_block, toeplitz_block
from nanoptera.numerics.chains import Diatomic, Woodpile
from nanoptera.reports.registry import chain

WOOD = chain("woodpile")
DIA = chain("diatomic")


def problem(name: str, *, alpha: float, delta: float, eta: float, speed: float, k: float = 1.0) -> tw.Problem:
    """The solver's problem of the wave of chain ``name``, its generated systems bound directly (numerics.bind)."""
    functions = travelling_wave_functions(name)
    given = {"alpha": alpha, "delta": delta, "eta": eta, "k": k}
    return bind.problem(functions, {p: given[p] for p in functions.parameters}, speed=speed)


def bump(x: np.ndarray, centre: float, width: float) -> np.ndarray:
    return -0.3 * np.exp(-((x - centre) / width) ** 2)


def rhs_on_grid(system: tw.AdvanceDelay, grid: tw.Grid, y: np.ndarray) -> np.ndarray:
    """The right-hand sides ``c^2 r'' - E`` of the generated system at ``c = 0`` (``-E``)."""
    return -tw.Collocation(system, grid).residual(y)


@pytest.mark.parametrize("name", ["woodpile", "diatomic"])
def test_generated_system_is_the_simulators_lattice(name):
    """At c = 0 the travelling-wave system's right-hand side, sampled at the bonds, is the acceleration
    the simulator's own relative-coordinate kernel (numerics.chains, written by hand) gives for the
    same strains: the derived equations are the lattice's, shifts and forces included."""
    M = 128  # sites; the solver's grid has h = 1/2, so that every bond midpoint lies on it
    a, d, eta, k = (2.5, 10.0, 0.3, 1.7) if name == "woodpile" else (1.5, 5.0, 0.3, 1.0)
    system = problem(name, alpha=a, delta=d, eta=eta, k=k, speed=1.0).family(eta, 0.0)
    grid = tw.Grid(2 * M, 0.5)
    x = grid.x
    y = np.stack([bump(x, M / 2, 4.0), bump(x, M / 2 + 0.7, 3.0)])
    rhs = rhs_on_grid(system, grid, y)
    if name == "woodpile":  # r1, r2 of cell n sit at the bond midpoint n + 1/2
        bonds = np.arange(M) * 2 + 1
        state = y[:, bonds]
        accel = Woodpile(a, d, k, eta).relative(state)
        expected = rhs[:, bonds]
    else:  # r(2m) at 2m + 1/2, r(2m+1) at 2m + 3/2
        m = np.arange(M // 2)
        state = np.stack([y[0, 4 * m + 1], y[1, 4 * m + 3]])
        accel = Diatomic(a, d, eta).relative(state)
        expected = np.stack([rhs[0, 4 * m + 1], rhs[1, 4 * m + 3]])
    # the bumps are smooth on the half-site grid (their spectrum below 1e-30 at its Nyquist
    # wavenumber), so the Fourier shifts are exact to round-off of the O(10^2) forces
    assert np.max(np.abs(accel - expected)) < 1e-10 * np.max(np.abs(accel))


@pytest.mark.parametrize("name", ["woodpile", "diatomic"])
def test_newton_matrix_is_the_residuals_derivative(name):
    """The bordered Newton matrix's collocation block equals central differences of the folded residual
    (step 1e-6: error ~1e-12 relative to the O(1e3) entries, the stiff light equations')."""
    a, d, eta = (2.5, 10.0, 0.2) if name == "woodpile" else (1.5, 5.0, 0.3)
    system = problem(name, alpha=a, delta=d, eta=eta, speed=2.0 if name == "diatomic" else 9.0).system
    col = tw.Collocation(system, tw.Grid(64, 0.5))
    y = col.unfold(col.fold(np.stack([bump(tw.centred(col.grid), 0.0, 3.0)] * 2)))
    J = col.matrix(y, tw.far_window(col.grid, 10.0))[:-1, :-1]
    z = col.fold(y)
    fd = np.stack([(col.fold(col.residual(col.unfold(z + e))) - col.fold(col.residual(col.unfold(z - e)))) / 2e-6
                   for e in np.eye(z.size) * 1e-6], axis=1)
    assert np.max(np.abs(J - fd)) < 1e-6 * np.max(np.abs(fd))


def test_toeplitz_and_hankel_blocks_index_the_kernel():
    """The Newton matrix's blocks read the circulant kernel at ``(l - l') mod N`` and ``(l + l') mod N``
    (exact: views into the kernel, no arithmetic)."""
    kernel = np.random.default_rng(1).normal(size=12)
    l, lp = np.meshgrid(np.arange(7), np.arange(12), indexing="ij")
    assert np.array_equal(toeplitz_block(kernel, 7, 12), kernel[(l - lp) % 12])
    assert np.array_equal(hankel_block(kernel, 7, 12), kernel[(l + lp) % 12])


def test_residual_is_mirror_symmetric():
    """A mirror-symmetric wave's residual is mirror-symmetric (the diatomic mirror swaps the bonds),
    so that Newton's method on the orbit representatives solves every equation."""
    col = tw.Collocation(problem("diatomic", alpha=1.5, delta=5.0, eta=0.3, speed=2.6).system, tw.Grid(128, 0.5))
    y = col.unfold(col.fold(np.stack([bump(tw.centred(col.grid), 0.0, 3.0), bump(tw.centred(col.grid), 0.5, 2.0)])))
    r = col.residual(y)
    assert np.max(np.abs(col.unfold(col.fold(r)) - r)) < 1e-13 * np.max(np.abs(r))


@pytest.mark.parametrize("name,alpha", [
    ("woodpile", 2.5),  # ~4 s, the same checks
    pytest.param("diatomic", 1.5, marks=pytest.mark.slow)])  # ~23 s: three diatomic cores on long grids
def test_eta0_core_converges_to_kdv_at_second_order(name, alpha):
    """The exact eta = 0 solitary wave at c_eps(eps) against the KdV strain (1:u0, e:leading): their
    relative difference falls as eps^2 (the long-wave expansion's first correction is O(eps^2));
    slope fitted over eps = 0.05 .. 0.2, within 0.25 of 2 (the O(eps^4) terms bend it at the top)."""
    f = travelling_wave_functions(name)
    d = 10.0 if name == "woodpile" else 5.0
    law = {p: {"alpha": alpha, "delta": d}[p] for p in f.law_parameters}  # the force law's parameters, by name
    eps = np.array([0.05, 0.1, 0.2])
    errors = []
    for e in eps:
        c = float(f.c_eps(**law, epsilon=e))
        wave = problem(name, alpha=alpha, delta=d, eta=0.1, speed=c)
        lam = tw.core_decay(wave.effective(c))
        start = 1.15 * np.log(1e16) / lam
        grid = tw.grid_for(0.25, 3 * start, np.float64)  # a far field as long as the core
        core = tw.effective_core(wave, c, grid, start, 1e-15)
        kdv = f.kdv(x=tw.centred(grid), **law, epsilon=e)
        errors.append(np.max(np.abs(core.y[0] - kdv)) / np.max(np.abs(kdv)))
    slope = np.polyfit(np.log(eps), np.log(errors), 1)[0]
    assert abs(slope - 2) < 0.25, (errors, slope)


@pytest.mark.parametrize("name", ["woodpile", "diatomic", "toda-diatomic"])
def test_same_decay_speed_has_that_decay(name):
    """The eta = 0 wave at the loaded speed, and at the speed a path in eta keeps, decays at the
    finite-eta wave's rate: core_decay (the smallest root, found by a scan) at the speed same_decay
    returns, to its tolerances (1e-13 in the speed, 1e-14 in the rate: 1e-11 of the rate allowed)."""
    speed = {"woodpile": 2.1316, "diatomic": 2.5917, "toda-diatomic": 1.4487}[name]
    wave = problem(name, alpha=1.5, delta=10.0 if name == "woodpile" else 5.0, eta=0.25, speed=speed)
    decay = tw.core_decay(wave.system)
    loaded = wave.loaded_speed()
    assert loaded > speed  # the light masses' loading slows the finite-eta wave of the same width
    assert tw.core_decay(wave.effective(loaded)) == pytest.approx(decay, rel=1e-11)
    other = wave.at(0.3)
    assert tw.core_decay(other.system) == pytest.approx(decay, rel=1e-11)


def test_same_decay_falls_back_to_the_decay_rate_where_the_determinant_keeps_its_sign(monkeypatch):
    """Where ``det(A + B D)(i decay)`` does not change sign across the bracket (a second root of the
    symbol would cross the rate there), same_decay finds the root of the decay rate itself (a scan
    and a Brent search a trial): the speed the determinant gives, to the rate's tolerances (1e-11,
    as above)."""
    from nanoptera.numerics import advance_delay
    wave = problem("diatomic", alpha=1.5, delta=5.0, eta=0.25, speed=2.5917)
    by_determinant, real = wave.loaded_speed(), advance_delay.dispersion_determinant
    det = next(c for c in advance_delay.same_decay.__code__.co_consts if getattr(c, "co_name", None) == "det")
    trials = []

    def keeps_its_sign(system, kappa):  # in same_decay's determinant only: core_decay's as it is
        if sys._getframe(1).f_code is det:
            trials.append(kappa)
            return np.ones(1)
        return real(system, kappa)

    monkeypatch.setattr(advance_delay, "dispersion_determinant", keeps_its_sign)
    by_rate = wave.loaded_speed()
    assert len(trials) == 2  # the bracket's ends only: the search took the rate
    assert by_rate == pytest.approx(by_determinant, rel=1e-11)
    assert tw.core_decay(wave.effective(by_rate)) == pytest.approx(tw.core_decay(wave.system), rel=1e-11)


def test_tail_wavenumber_is_the_optical_crossing():
    """The solver's tail wavenumber is where omega = c q meets the optical branch of the linear chain,
    computed from the separately generated dispersion relation (derive/dispersion.py)."""
    for ad, args, speed in ((WOOD, (10.0, 0.06, 2.5, 1.0), 8.9666), (DIA, (5.0, 0.3, 1.5, 1.0), 2.5789)):
        d, eta, a, k = args
        q = tw.tail_wavenumbers(problem(ad.name, alpha=a, delta=d, eta=eta, k=k, speed=speed).system, 40.0)
        cfg = ad.config(alpha=a, delta=d, eps=0.25, eta=eta, k=k)
        assert len(q) == 1
        assert q[0] == pytest.approx(ad.branch(cfg).crossing(speed), rel=1e-8)


@pytest.mark.parametrize("precision", [
    "double",  # ~4 s, the same checks
    pytest.param("longdouble", marks=pytest.mark.slow)])  # ~6 s: two long-double solves
def test_grid_and_domain_convergence(precision, monkeypatch):
    """The tail does not change when the grid step is halved and the far field doubled (relative
    change within 1e-6: far below the 2% the validation asks, above the floor's ~1e-9 of this tail)."""
    args = dict(delta=5.0, eta=0.3, speed=2.5789)
    base = DIA.nanopteron(**args, precision=precision)
    monkeypatch.setattr(tw, "SPECTRAL_MARGIN", 2 * tw.SPECTRAL_MARGIN)
    monkeypatch.setattr(tw, "TAIL_WAVELENGTHS", 2 * tw.TAIL_WAVELENGTHS)
    fine = DIA.nanopteron(**args, precision=precision)
    assert fine["points"] > 1.9 * base["points"]
    assert fine["amplitude_v"] == pytest.approx(base["amplitude_v"], rel=1e-6)


def test_long_double_lowers_the_floor():
    """Near the anti-resonance at eta ~ 0.2494 the tail (~4e-12) lies a few times above the double
    floor; in long double the floor falls by more than 100x and the two agree within the double floor."""
    args = dict(delta=5.0, eta=0.25, speed=2.6094747)
    double, long = DIA.nanopteron(**args), DIA.nanopteron(**args, precision="longdouble")
    assert long["floor"] < double["floor"] / 100
    assert long["resolved"]
    assert abs(double["raw_amplitude_v"] - long["raw_amplitude_v"]) < 2 * double["floor"]


def test_sign_changes_through_a_zero():
    """Across the anti-resonance near eta = 0.2494 the signed tail goes through zero continuously: it
    changes sign between 0.244 and 0.254, and 0.0004 from the zero it is below a fifth of either end
    (a tail jumping by pi in phase without vanishing would keep its size there)."""
    speed = lambda eta: 2.6094747 - 0.61 * (eta - 0.25)  # the measured speeds near 0.25 (slope from 0.25-0.3 runs)
    etas = [0.244, 0.249, 0.254]
    amps = [DIA.nanopteron(delta=5.0, eta=h, speed=speed(h), precision="longdouble")["amplitude_v"] for h in etas]
    assert amps[0] * amps[2] < 0
    assert abs(amps[1]) < 0.2 * min(abs(amps[0]), abs(amps[2]))


@pytest.mark.parametrize("name,args", [
    ("woodpile", (10.0, 0.25, 0.06, 2.5, 1.0)),  # resonance inside the acoustic band
    ("woodpile", (10.0, 0.3, 0.0775, 2.5, 4.0)),  # above it
    pytest.param("diatomic", (5.0, 0.5, 0.3, None, 1.0), marks=pytest.mark.slow),  # ~30 s: a planned diatomic run
    pytest.param("diatomic", (5.0, 0.5, 0.35, None, 1.0), marks=pytest.mark.slow),  # ~35 s: a planned diatomic run
])
def test_solver_gives_the_tail_a_simulation_leaves_behind(name, args, tmp_path, monkeypatch):
    """The one-sided tail (twice the smallest symmetric member's, numerics.nanopteron) against a run
    planned to 1% (numerics.control), at the run's measured speed: within 2%, the issue's bound
    (the run's own error estimate is ~0.1-0.5% at these points)."""
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path))
    ad = chain(name)
    d, e, eta, a, k = args
    cfg = ad.config(alpha=a, delta=d, eps=e, eta=eta, k=k, integrator="blanes_moan4", dt_per_period=3.0,
                    t_final=400.0, sites=0, target=1e-2)
    run = ad.measure(cfg, progress=False, use_cache=False)
    assert run["converged"], run["stopped"]
    solved = ad.nanopteron(alpha=a, delta=d, eta=eta, k=k, speed=run["speed"])
    assert solved["resolved"]
    assert abs(solved["raw_amplitude_v"] / run["raw_amplitude_v"] - 1) < 0.02
    assert run["solver_ratio"] == pytest.approx(solved["raw_amplitude_v"] / run["raw_amplitude_v"], rel=1e-6)


@pytest.mark.parametrize("argv,message", [
    (["diatomic", "--delta", "5", "--eta", "0.3", "--speed", "1"], "sound speed"),
    (["woodpile", "--alpha", "2.5", "--delta", "10", "--eta", "0.001", "--eps", "0.25"], "no tail"),
    (["woodpile", "--alpha", "2.5", "--delta", "10", "--eta", "0.06", "--speed", "40"], "solitary wave"),
    (["diatomic", "--delta", "5", "--eta", "0.3", "--eps", "0.5", "--k", "2"], "unrecognized arguments: --k"),
    (["woodpile", "--alpha", "0.5", "--delta", "10", "--eta", "0.1", "--eps", "0.25"], "alpha must be > 1"),
    (["diatomic", "--delta", "5", "--eta", "0.3"], "one of the arguments --speed --eps is required"),
    (["diatomic", "--delta", "5", "--eta", "0.3", "--eps", "0.5", "--profile", "/nonexistent/x.csv"], "cannot write"),
])
def test_hard_cases_are_one_line(argv, message):
    """Bad input and waves the solver cannot give: one line on stderr, exit status 2, no traceback."""
    p = subprocess.run([sys.executable, "-m", "nanoptera", "nanopteron", *argv], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], p.stderr


def test_contacts_opening_is_refused():
    """A wave whose strain reaches delta somewhere (a contact opens: [delta - r]_+ has a kink there,
    numerics.chains.contact) is refused in one line, not solved with a force law it does not have."""
    col = tw.Collocation(problem("diatomic", alpha=1.5, delta=5.0, eta=0.3, speed=2.6).system, tw.Grid(128, 0.5))
    y = np.stack([bump(tw.centred(col.grid), 0.0, 3.0)] * 2)
    y[:, 10] = 5.5  # tension past the precompression at one point
    with pytest.raises(tw.SolverError, match="contacts open"), np.errstate(invalid="ignore"):  # the open bond's force
        tw.newton(col, col.unfold(col.fold(y)), tw.far_window(col.grid, 20.0), 1e-15)


def test_cli_json_and_profile(tmp_path):
    """``nanoptera nanopteron ... --json --profile``: strict JSON with the issue's keys, the profile a
    CSV whose far field holds the tail the JSON reports (its half, the symmetric member's, or more)."""
    out = tmp_path / "p.csv"
    p = subprocess.run([sys.executable, "-m", "nanoptera", "nanopteron", "diatomic", "--delta", "5", "--eta", "0.35",
                        "--speed", "2.5495", "--json", "--profile", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    for key in ("speed", "amplitude_v", "wavenumber", "phase", "residual", "floor", "resolved", "iterations", "wall_s"):
        assert key in r
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    assert table.shape[1] == 4  # x, r1, r2, r_eta0
    far = np.abs(table[:, 0]) > 0.8 * table[:, 0].max()
    assert np.max(np.abs(table[far, 1])) > 0.2 * abs(r["amplitude_v"])


def test_solver_zero_in_a_bracket():
    """The solver's zero between two bracket ends (reports.antiresonance.solver_zero): where its tail's
    phasors point opposite ways, the zero of the line through their projections; none where they do not."""
    from nanoptera.reports.antiresonance import solver_zero
    end = lambda eta, amp, phase: {"eta": eta, "solver_raw_amplitude_v": amp, "solver_phase": phase, "solver_resolved": True}
    assert solver_zero(end(0.30, 1.0, 0.2), end(0.31, 3.0, 0.2 + np.pi)) == pytest.approx(0.3025)
    assert solver_zero(end(0.30, 1.0, 0.2), end(0.31, 3.0, 0.5)) is None
    assert solver_zero(end(0.30, 1.0, 0.2), end(0.31, 3.0, 0.2 + np.pi) | {"solver_resolved": False}) is None


def test_a_wave_that_falls_onto_the_rest_state_is_refused():
    """The rest state solves the travelling-wave equations too: a Newton iterate that has lost its core
    is refused (numerics.nanopteron.off_rest), not read as a wave without a tail."""
    with pytest.raises(tw.SolverError, match="rest state"):
        tw.off_rest(np.zeros((2, 8)), 1.0)
    tw.off_rest(np.full((2, 8), 0.5), 1.0)


def toda_soliton(x: np.ndarray, speed: float, sites: int) -> np.ndarray:
    """The Toda lattice's solitary wave (Toda 1967), the eta = 0 core of a Toda law's chains: a bond
    spanning ``sites`` sites (the period-two chain's heavy bond two, the woodpile's one) carries
    ``exp(-r / n) = 1 + sinh(kappa)^2 sech(kappa x / n)^2`` at ``c = sqrt(n) sinh(kappa) / kappa``
    (``n = sites``: at eta = 0 the period-two chain's light particle halves its heavy bond, a Toda
    chain of force ``1 - exp(-r / 2)``, standard Toda on the time scale sqrt(2))."""
    from scipy.optimize import brentq

    kappa = brentq(lambda k: np.sqrt(sites) * np.sinh(k) / k - speed, 1e-6, 20.0)
    return -sites * np.log1p(np.sinh(kappa) ** 2 / np.cosh(kappa * x / sites) ** 2)


@pytest.mark.parametrize("name, parameters, speed, sites, aliased", [
    ("toda-diatomic", {"eta": 0.2}, 2.5, 2, True), ("toda-diatomic", {"eta": 0.3}, 1.45, 2, False),
    ("toda-woodpile", {"eta": 0.3, "k": 1.0}, 1.1, 1, True)])
def test_the_eta0_core_is_the_exact_toda_soliton(name, parameters, speed, sites, aliased):
    """The solver's eta = 0 core of a Toda law is the Toda soliton at its loaded speed, to round-off.
    On the tails' grid alone a strongly nonlinear core (``aliased``: narrow, its log singularities
    near the axis) is far from it, its error the coefficients that grid drops (exp(-pi^2 / (kappa h))
    of the largest); the solver refines the grid until they reach round-off (core_step)."""
    p = bind.problem(travelling_wave_functions(name), parameters, speed=speed)
    sol = tw.solve(p)
    size, ulp = float(np.max(np.abs(sol.core.y))), float(np.finfo(float).eps)
    error = lambda core: float(np.max(np.abs(core.y[0] - toda_soliton(tw.centred(core.grid), p.loaded_speed(), sites))))
    # 1e3 ulp of the core's size: the refinement's spectral criterion (CORE_RESOLVED); the Newton
    # tolerance is 4 ulp of the largest force term
    assert error(sol.core) < 1e3 * ulp * size
    if aliased:
        q, start, h, length = tw.layout(p, "double")
        coarse = tw.effective_core(p, p.loaded_speed(), tw.grid_for(h, length, np.float64), start,
                                   tw.NEWTON_TOL * ulp)
        assert error(coarse) > 1e6 * ulp * size  # six orders above round-off: the aliasing refined away


def test_a_strongly_nonlinear_wave_has_the_tail_of_a_finer_grid():
    """At twice the sound speed of the Toda diatomic chain (eta 0.2) the one-sided tail on the
    solver's grid (the core's, core_step) equals the tail on a grid a third finer within their
    floors; on the tails' grid alone the core was aliased and the tail off by many floors, called
    resolved."""
    p = bind.problem(travelling_wave_functions("toda-diatomic"), {"eta": 0.2}, speed=2.0)
    mine = tw.solve(p)
    try:
        tw.MAX_STEP, saved = mine.members[0].grid.h / 1.5, tw.MAX_STEP
        fine = tw.solve(p)
    finally:
        tw.MAX_STEP = saved
    assert fine.members[0].grid.h < mine.members[0].grid.h
    a, b = mine.tails[0], fine.tails[0]
    assert a.resolved and b.resolved
    assert abs(a.amplitude - b.amplitude) < a.floor + b.floor
