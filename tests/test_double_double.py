"""The double-double state (numerics._double_double, compiled.DoubleDoubleScheme).

Its error-free transformations are checked exactly (rational arithmetic), its operations against
mpmath at 60 digits within their published error bounds, its force against the same equations
evaluated in mpmath, and its runs against numpy's long double: an independent kernel with a
coarser round-off floor, which the double-double must sit inside.
"""
from __future__ import annotations

import math
from dataclasses import replace
from fractions import Fraction

import mpmath
import numpy as np
import pytest

from conftest import SHORT, needs_numba, wave

from nanoptera.errors import ParameterError
from nanoptera.numerics import compiled
from nanoptera.numerics.batch import Batch
from nanoptera.numerics.chains import Diatomic, Woodpile
from nanoptera.numerics.lawprogram import POW_CONST, PUSH_R, SIN, LawProgram, double_double_unsupported
from nanoptera.numerics.simulate import Simulation, SimulationConfig

pytestmark = needs_numba
U = 2.0**-53  # the double's unit round-off
# a test that compiles a double-double loop (the force, a span, exp's row, a law's program) on first
# use: several seconds on a cold numba cache, so in the slow tier
compiles = pytest.mark.slow


@pytest.fixture(scope="module")
def dd():
    return compiled.double_double_kernels()


def doubles(n: int, seed: int, spread: float = 30.0) -> np.ndarray:
    """``n`` doubles of both signs over ``2^+-spread``."""
    rng = np.random.default_rng(seed)
    return rng.choice([-1.0, 1.0], n) * rng.random(n) * 2.0 ** rng.uniform(-spread, spread, n)


def pairs(n: int, seed: int) -> list[tuple[float, float]]:
    """``n`` normalised double-doubles ``(hi, lo)``."""
    out = []
    for a, b in zip(doubles(n, seed), doubles(n, seed + 1, 5.0)):
        lo = float(Fraction(a) * Fraction(b) * Fraction(U))  # well under ulp(a)/2
        out.append((a + lo, lo - ((a + lo) - a)))
    return out


def value(h: float, l: float) -> mpmath.mpf:
    return mpmath.mpf(h) + mpmath.mpf(l)


def test_two_sum_and_two_prod_are_exact(dd):
    for a, b in zip(doubles(500, 1), doubles(500, 2)):
        s, e = dd.two_sum(a, b)
        assert Fraction(s) + Fraction(e) == Fraction(a) + Fraction(b) and s == a + b
        p, e = dd.two_prod(a, b)
        assert Fraction(p) + Fraction(e) == Fraction(a) * Fraction(b) and p == a * b


@pytest.mark.parametrize("op", ["add", "mul", "sqrt", "scale"])
def test_operations_within_their_error_bounds(dd, op):
    """Bounds with a factor 2 of margin over Joldes, Muller & Popescu 2017 (ACM TOMS 44, art. 15):
    the sloppy sum's absolute error 2 u^2 (|a| + |b|) (any signs), the product's relative 5 u^2,
    the double-double by double's 3 u^2; the square root's Newton step, relative 4 u^2."""
    mpmath.mp.dps = 60
    xs, ys = pairs(300, 3), pairs(300, 5)
    for (ah, al), (bh, bl) in zip(xs, ys):
        a, b = value(ah, al), value(bh, bl)
        if op == "add":
            got, exact, scale = value(*dd.add(ah, al, bh, bl)), a + b, 4 * U**2 * (abs(a) + abs(b))
        elif op == "mul":
            got, exact = value(*dd.mul(ah, al, bh, bl)), a * b
            scale = 10 * U**2 * abs(exact)
        elif op == "scale":
            got, exact = value(*dd.scale(ah, al, bh)), a * mpmath.mpf(bh)
            scale = 6 * U**2 * abs(exact)
        else:
            got, exact = value(*dd.sqrt(abs(ah), al if ah > 0 else -al)), mpmath.sqrt(abs(a))
            scale = 8 * U**2 * exact
        assert abs(got - exact) <= scale, (op, ah, al, bh, bl)
    assert dd.sqrt(0.0, 0.0) == (0.0, 0.0) and np.isnan(dd.sqrt(np.nan, 0.0)[0])


def reference_force(chain, x: np.ndarray) -> np.ndarray:
    """The relative-coordinate equations (below e:window and e:diatomicamp) of one state ``(2, C)``,
    in mpmath at 60 digits from the chain's doubles."""
    mpmath.mp.dps = 60
    C = x.shape[1]
    alpha, delta, eta = (mpmath.mpf(float(v)) for v in (chain.alpha, chain.delta, chain.eta))
    F = lambda r: max(delta - mpmath.mpf(float(r)), 0) ** alpha
    out = np.empty((2, C), dtype=object)
    for n in range(C):
        if isinstance(chain, Woodpile):
            spring = mpmath.mpf(float(chain.k)) * (mpmath.mpf(float(x[0, n])) - mpmath.mpf(float(x[1, n])))
            out[0, n] = 2 * F(x[0, n]) - F(x[0, n - 1]) - F(x[0, (n + 1) % C]) - spring
            out[1, n] = spring / eta**2
        else:
            w = 1 / eta**2
            out[0, n] = (1 + w) * F(x[0, n]) - F(x[1, n - 1]) - w * F(x[1, n])
            out[1, n] = (1 + w) * F(x[1, n]) - w * F(x[0, n]) - F(x[0, (n + 1) % C])
    return out


@compiles
@pytest.mark.parametrize("chain", [Woodpile(1.5, 2.0, 0.3, 0.7), Woodpile(2.5, 2.0, 0.3, 0.7),
                                   Diatomic(1.5, 2.0, 0.3)], ids=["woodpile", "alpha-2.5", "diatomic"])
def test_force_is_the_equations_to_double_double_round_off(dd, chain):
    """A state with open bonds (strain past delta): the force within 1e-30 of its largest term,
    a few hundred u^2 (each entry is a handful of sums of terms of that size)."""
    x = np.random.default_rng(7).normal(scale=1.5, size=(2, 1, 17))
    assert np.any(x[0] > chain.delta)
    ah, al = np.empty_like(x), np.empty_like(x)
    whole, half = compiled.half_integer(chain.alpha)
    dd.force(chain.kernel_code, x, np.zeros_like(x), ah, al, *compiled._double_double_parameters(chain, 1), whole,
             half, np.empty((dd.WORK_ROWS, x.shape[-1])), np.empty((0, 2), dtype=np.int64), np.empty(0),
             np.empty((1, x.shape[-1])), np.empty((1, x.shape[-1])))
    exact = reference_force(chain, x[:, 0])
    got = np.vectorize(value)(ah[:, 0], al[:, 0])
    size = max(abs(v) for v in exact.ravel())
    assert max(abs(g - e) for g, e in zip(got.ravel(), exact.ravel())) < 1e-30 * size


EXACT = {"woodpile": replace(SHORT["woodpile"], eta=0.5), "diatomic": SHORT["diatomic"]}  # eta^2, 1/eta^2 exact


def started(cfg: SimulationConfig) -> Simulation:
    return Simulation.start(cfg, *wave(cfg))


def full_state(sim: Simulation) -> np.ndarray:
    """A double-double run's state ``x`` as long doubles (leading plus trailing parts)."""
    return sim.x.astype(np.longdouble) + sim.scheme.low[0].reshape(sim.x.shape)


def reversal_error(cfg: SimulationConfig) -> float:
    """Verlet 2000 steps forward and back: a symmetric scheme returns but for round-off."""
    sim = started(cfg)
    x0 = sim.x.copy()
    for dt in (0.01, -0.01):
        sim.scheme(sim.counter, sim.x, sim.p, 2000 * dt, dt)
    return float(np.max(np.abs(full_state(sim) - x0)) / np.max(np.abs(x0)))


@compiles
def test_double_double_reverses_far_below_long_double():
    cfg = replace(SHORT["woodpile"], sites=256, precision="double-double")
    extended = reversal_error(cfg)
    # the long double's reversal error is ~1e-18 (tests/test_planned_runs.py); the double-double's
    # is bounded by its round-off times the steps, ~1e-28: far below, and below 1e-24 with margin
    assert extended < 1e-24


@compiles
@pytest.mark.parametrize("name", list(EXACT))
def test_run_is_the_long_double_run_within_its_round_off(name):
    """The same Verlet run with each state: the double-double state within the long double's
    round-off of it (eps_ld ~ 1e-19 grown over the run: 1e-17 of the largest entry, where the
    double's is 1e-14), the double state no closer than the double's round-off."""
    if np.finfo(np.longdouble).eps == np.finfo(float).eps:
        pytest.skip("numpy's longdouble is double on this platform")
    runs = {}
    for precision in ("double", "longdouble", "double-double"):
        sim = started(replace(EXACT[name], precision=precision, t_final=20.0))
        sim.advance(20.0, progress=False)
        runs[precision] = sim
    long = runs["longdouble"].x
    size = float(np.max(np.abs(long)))
    apart = lambda x: float(np.max(np.abs(x - long))) / size
    assert apart(full_state(runs["double-double"])) < 1e-17
    assert apart(runs["double"].x.astype(np.longdouble)) > 1e-16


@compiles
def test_batch_members_are_their_runs_alone():
    """A batch's parameters per member (delta and k as columns) give each member the run it has
    alone, bit for bit (the loops treat members apart)."""
    cfgs = [replace(EXACT["woodpile"], precision="double-double", delta=d, k=k) for d, k in ((2.0, 1.0), (3.0, 0.7))]
    batch = Batch.start(cfgs, [wave(c) for c in cfgs])
    batch.advance(5.0)
    for b, cfg in enumerate(cfgs):
        alone = started(replace(cfg, dt=batch.dt))
        alone.advance(5.0, progress=False)
        assert np.array_equal(batch.x[:, b], alone.x)
        assert np.array_equal(batch.scheme.low[0][:, b], alone.scheme.low[0].reshape(alone.x.shape))


@pytest.mark.parametrize("change, match", [({"kernel": "numpy"}, "only in the compiled kernel"),
                                           ({"integrator": "dop853"}, "fixed-step"),
                                           ({"integrator": "resonator"}, "only in the compiled kernel"),
                                           ({"alpha": 1.7}, "not a half integer")])
def test_double_double_is_refused_where_it_has_no_kernel(change, match):
    cfg = replace(SHORT["woodpile"], precision="double-double", **change)
    with pytest.raises(ParameterError, match=match):
        started(cfg)
    assert compiled.extended_precision(cfg.lattice(), cfg.integrator, cfg.kernel) == "longdouble"


MODELS = ("fput-diatomic", "toda-diatomic", "toda-woodpile")  # the shipped generated laws, both families


def model_config(name: str, precision: str) -> tuple:
    from nanoptera.reports.registry import chain
    model = chain(name)
    cfg = replace(model.config(eps=0.4, eta=0.5, sites=128, t_final=20.0), precision=precision)
    f = model.profiles(cfg)
    return cfg, (f.u0, f.du0, f.v0, f.dv0, f.c)


@compiles
@pytest.mark.parametrize("name", MODELS)
def test_a_generated_law_is_its_long_double_function(dd, name):
    """The law's program in double-double against its rebuilt numpy function on long doubles (the
    tree's own operations, numpy's exp): within the long double's round-off, 1e-18 of the force's
    size at strains of both signs."""
    cfg, _ = model_config(name, "double-double")
    law = cfg.law
    r = np.linspace(-0.8, 0.8, 33)
    depth = law.program.depth
    oh, ol, stack = np.empty_like(r), np.empty_like(r), np.empty((depth, r.size))
    dd.law_row(law.program.code, law.program.constants, r, np.zeros_like(r), oh, ol, stack, stack.copy())
    long = law.force(r.astype(np.longdouble))
    got = oh.astype(np.longdouble) + ol
    assert np.max(np.abs(got - long)) < 1e-18 * np.max(np.abs(long))
    assert np.max(np.abs(oh - law.force(r))) <= 4 * U * np.max(np.abs(oh))  # the double law to its round-off


@compiles
@pytest.mark.parametrize("name", MODELS)
def test_a_generated_laws_run_is_the_long_double_run_within_its_round_off(name):
    """As for the paper's chains above (mass ratio 1/4: eta^2 and 1/eta^2 exact in both)."""
    if np.finfo(np.longdouble).eps == np.finfo(float).eps:
        pytest.skip("numpy's longdouble is double on this platform")
    runs = {}
    for precision in ("longdouble", "double-double"):
        cfg, wave_ = model_config(name, precision)
        sim = Simulation.start(cfg, *wave_)
        sim.advance(cfg.t_final, progress=False)
        runs[precision] = sim
    long = runs["longdouble"].x
    assert isinstance(runs["double-double"].scheme, compiled.DoubleDoubleScheme)
    assert np.max(np.abs(full_state(runs["double-double"]) - long)) < 1e-17 * np.max(np.abs(long))


@pytest.mark.parametrize("code, constants, match", [([[PUSH_R, 0], [SIN, 0]], [], "sin has no double-double"),
                                                    ([[PUSH_R, 0], [POW_CONST, 0]], [1.5], "power 1.5"),
                                                    ([[PUSH_R, 0], [POW_CONST, 0]], [65.0], "power 65")])
def test_a_law_outside_the_instructions_is_refused(code, constants, match):
    program = LawProgram(np.array(code, dtype=np.int64), np.array(constants, dtype=float), 1)
    assert match in double_double_unsupported(program)
    assert double_double_unsupported(LawProgram(np.array(code[:1]), np.empty(0), 1)) is None


def exp_of(dd, h: np.ndarray, l: np.ndarray, minus_one: bool) -> list[mpmath.mpf]:
    h, l = h.copy(), l.copy()
    dd.exp_row(h, l, minus_one)
    return [value(a, b) for a, b in zip(h, l)]


@compiles
@pytest.mark.parametrize("op", ["exp", "expm1", "divide"])
def test_elementary_functions_within_their_error_bounds(dd, op):
    """exp and expm1 within 32 u^2 max(1, |a|) of themselves (nine doublings, each adding a few u^2
    of rounding, and the reduction's; exp's condition number is |a|: the argument's own u^2 comes
    out |a| u^2), the quotient within 8 u^2 (the sloppy division's bound, 2x margin)."""
    mpmath.mp.dps = 60
    xs, ys = pairs(300, 11), pairs(300, 13)
    if op == "divide":
        for (ah, al), (bh, bl) in zip(xs, ys):
            exact = value(ah, al) / value(bh, bl)
            assert abs(value(*dd.divide(ah, al, bh, bl)) - exact) <= 8 * U**2 * abs(exact)
        return
    shrink = np.array([2.0 ** min(0, 9 - math.frexp(h)[1]) for h, _ in xs])  # |a| < 512: exact scaling
    h, l = np.array(xs).T * shrink
    f = mpmath.exp if op == "exp" else mpmath.expm1
    for a, b, got in zip(h, l, exp_of(dd, h, l, op == "expm1")):
        exact = f(value(a, b))
        assert abs(got - exact) <= 32 * U**2 * max(1.0, abs(a)) * abs(exact), (op, a, b)
    tiny = exp_of(dd, np.array([1e-20, -3e-9]), np.zeros(2), True)
    for got, a in zip(tiny, (1e-20, -3e-9)):  # relative to itself where exp(a) - 1 would cancel
        assert abs(got - mpmath.expm1(mpmath.mpf(a))) < 32 * U**2 * abs(a)
    edges = np.array([800.0, -800.0, np.nan])
    assert [float(v) for v in exp_of(dd, edges, np.zeros(3), False)[:2]] == [np.inf, 0.0]
    assert [float(v) for v in exp_of(dd, edges, np.zeros(3), True)[:2]] == [np.inf, -1.0]
    assert np.isnan(float(exp_of(dd, edges, np.zeros(3), False)[2]))
