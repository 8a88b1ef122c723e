"""The compiled kernel (numerics.compiled) against the numpy kernels it repeats: bit for bit.

The compiled loops do each numpy operation in the same order, without fused multiply-adds, so the
two kernels must agree exactly, not to a tolerance: any difference is a bug in the loops.
"""
from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from conftest import SHORT as CHAINS
from conftest import assert_same_run, needs_numba, wave

from nanoptera.errors import ParameterError
from nanoptera.numerics import compiled
from nanoptera.numerics.batch import Batch
from nanoptera.numerics.chains import Diatomic, Woodpile
from nanoptera.numerics.simulate import Simulation, SimulationConfig, compile_kernels


def run(cfg: SimulationConfig, kernel: str) -> Simulation:
    sim = Simulation.start(replace(cfg, kernel=kernel), *wave(cfg))
    sim.advance(cfg.t_final, progress=False)
    return sim


@needs_numba
@pytest.mark.parametrize("window", [True, False])
@pytest.mark.parametrize("scheme", ["verlet", "yoshida4", "blanes_moan4"])
@pytest.mark.parametrize("name", list(CHAINS))
def test_compiled_run_is_the_numpy_run_bit_for_bit(name, scheme, window):
    cfg = replace(CHAINS[name], integrator=scheme, dt_per_period=12.0, window=window)
    fast, slow = run(cfg, "compiled"), run(cfg, "numpy")
    assert isinstance(fast.scheme, compiled.CompiledScheme)
    assert not isinstance(slow.scheme, compiled.CompiledScheme)
    assert_same_run(fast, slow)


@needs_numba
def test_a_kernel_is_compiled_for_the_types_it_is_then_called_with():
    """``_kernels.ready`` compiles each entry point for its arguments' types under the cache's lock;
    the call that follows must dispatch to that signature, or every process would compile a second
    one beside the lock (each entry point is called with one set of types by every chain). The
    warm-up a report's pool runs first (``compile_kernels``) compiles that one signature too."""
    assert compile_kernels()
    for cfg in CHAINS.values():
        run(replace(cfg, dt_per_period=12.0), "compiled")
    k = compiled.kernels()
    assert [len(getattr(k, name).signatures) for name in ("force", "samples")] == [1, 1]
    assert len(k.span.signatures) <= 1


@needs_numba
@pytest.mark.parametrize("chain", [Woodpile(1.5, np.array([[2.0], [0.05]]), np.array([[1.0], [3.0]]), 0.4),
                                   Diatomic(1.5, np.array([[2.0], [0.05]]), np.array([[0.5], [0.3]]))])
def test_compiled_force_is_the_numpy_kernel_with_open_bonds_and_columns(chain):
    """Random states with strains past the precompression (bonds open, ``[.]_+`` at zero) and the
    parameters as per-member columns, as a batch holds them."""
    from nanoptera.numerics import _kernels
    x = np.random.default_rng(3).normal(scale=0.5, size=(2, 2, 16))
    assert np.any(x[0] > 0.05)  # some bonds of the second member are open
    code = chain.kernel_code
    a = np.empty_like(x)
    no_law = np.empty((0, 2), dtype=np.int64), np.empty(0), np.empty((1, x.shape[-1]))
    _kernels.force(code, x, a, compiled._parameters(chain, 2), 1, 1, np.empty((3, x.shape[-1])), *no_law)
    assert np.array_equal(a, chain.relative(x))


MODELS = ("fput-diatomic", "toda-diatomic", "toda-woodpile")  # the generated laws of both families


def model_run(name: str, kernel: str, scheme: str) -> Simulation:
    from nanoptera.reports.registry import chain

    cfg = replace(chain(name).config(eps=0.4, eta=0.3, sites=128, t_final=20.0, integrator=scheme), kernel=kernel)
    f = chain(name).profiles(cfg)
    sim = Simulation.start(cfg, f.u0, f.du0, f.v0, f.dv0, f.c)
    sim.advance(cfg.t_final, progress=False)
    return sim


@needs_numba
@pytest.mark.parametrize("scheme", ["verlet", "blanes_moan4"])
@pytest.mark.parametrize("name", MODELS)
def test_a_generated_laws_compiled_run_is_its_numpy_run(name, scheme):
    """A generated law's program (numerics.lawprogram) in the compiled spans against the rebuilt numpy
    function: the same run bit for bit where the compiled exp (libm's) is numpy's on the run's strains;
    where numpy's SIMD exp differs from libm's in the last bit (CPUs with AVX-512), the runs differ by
    that round-off carried on: within 1e-12 of the state's size, far below any difference of method."""
    from nanoptera.reports.registry import chain

    fast, slow = model_run(name, "compiled", scheme), model_run(name, "numpy", scheme)
    assert isinstance(fast.scheme, compiled.CompiledScheme) and not isinstance(slow.scheme, compiled.CompiledScheme)
    if "exp" not in str(chain(name).generated.force.tree) or compiled_exp_is_numpys():
        assert_same_run(fast, slow)
        return
    for field in ("x", "p", "a"):
        a, b = getattr(fast, field), getattr(slow, field)
        assert np.allclose(a, b, rtol=0, atol=1e-12 * np.max(np.abs(b))), field
    assert (fast.steps, fast.counter.calls) == (slow.steps, slow.counter.calls)


def compiled_exp_is_numpys() -> bool:
    """Whether numba's exp (libm's) and numpy's agree bit for bit on strains of a run's size."""
    import numba

    x = np.linspace(-0.05, 0.05, 20001)
    return bool(np.array_equal(numba.njit(lambda y: np.exp(y))(x), np.exp(x)))


@needs_numba
def test_a_laws_program_is_its_numpy_function_past_a_contacts_opening():
    """Every instruction on strains of both signs, NaN and infinities: a law with a contact bracket
    (select, maximum, a constant power), exp, log1p, tanh and division, mirrored, against the
    rebuilt numpy function it is compiled from."""
    import sympy as sp

    from nanoptera.derive import exprdata, generate
    from nanoptera.numerics import _kernels
    from nanoptera.numerics.lawprogram import law_program

    r, d = sp.symbols("r d", positive=True)
    law = (-sp.Max(d - r, 0) ** sp.Rational(3, 2) + sp.Piecewise((sp.exp(-r), r < 1), (sp.log(1 + r**2), True))
           + sp.tanh(r) / (2 + r**2) - sp.Min(r, 3 * d) ** 2)
    fn = exprdata.rebuild(exprdata.tree(generate.function((r, d), law)))
    strain = np.concatenate([np.linspace(-4, 6, 201), [np.nan, np.inf, -np.inf, 0.0, -0.0]])
    for mirror in (1.0, -1.0):
        program = law_program(fn.tree, {"d": 1.25}, mirror)
        out = np.empty_like(strain)
        _kernels.law_row(program.code, program.constants, strain, out, np.empty((program.depth, strain.size)))
        with np.errstate(all="ignore"):
            expected = mirror * fn(mirror * strain, 1.25)
        # libm's exp, log and tanh against numpy's (its SIMD loops where the CPU has them): within an ulp
        # of each term, so two ulps of a result (rtol 2^-51); where terms of up to ~40 cancel to a small
        # result an ulp of 40 (1e-14) bounds the difference
        assert np.allclose(out, expected, rtol=2.0**-51, atol=1e-14, equal_nan=True)
        assert np.array_equal(np.isnan(out), np.isnan(expected))


@needs_numba
def test_compiled_window_centres_on_a_nan_as_numpy_does():
    """A blown-up entry: np.argmin takes the first NaN as the strain minimum, so the window centres
    there; the compiled window must too, so that both kernels leave the same state when they raise,
    with the same samples recorded before it, steps and force evaluations counted."""
    cfg = replace(CHAINS["woodpile"], dt_per_period=12.0)
    runs = []
    for kernel in ("compiled", "numpy"):
        sim = Simulation.start(replace(cfg, kernel=kernel), *wave(cfg))
        sim.advance(3 * cfg.sample_dt, progress=False)
        sim.x[0, 40] = np.nan  # far from the pulse, so the window moves to it
        with np.errstate(all="ignore"), pytest.raises(FloatingPointError, match="non-finite .* by t = 2"):
            sim.advance(10 * cfg.sample_dt, progress=False)
        runs.append(sim)
    assert len(runs[0].times) == 4
    assert_same_run(*runs)


@needs_numba
def test_compiled_batch_is_the_numpy_batch_bit_for_bit():
    """Members differing in delta and k (columns), as ``reports.bench`` batches them over eps too."""
    base = replace(CHAINS["woodpile"], dt_per_period=12.0)
    cfgs = [base, replace(base, delta=4.0, k=2.0), replace(base, eps=0.25)]
    batches = []
    for kernel in ("compiled", "numpy"):
        members = [replace(c, kernel=kernel) for c in cfgs]
        batch = Batch.start(members, [wave(c) for c in members])
        batch.advance(base.t_final)
        batches.append(batch)
    fast, slow = batches
    assert isinstance(fast.scheme, compiled.CompiledScheme)
    assert_same_run(fast, slow)


@needs_numba
@pytest.mark.parametrize("change, reason", [({"integrator": "resonator"}, "has no compiled kernel"),
                                            ({"integrator": "dop853"}, "has no compiled kernel"),
                                            ({"precision": "longdouble"}, "numba has no long double"),
                                            ({"alpha": 1.7}, "not a half integer")])
def test_compiled_refused_where_it_has_no_kernel_and_auto_takes_numpy(change, reason):
    cfg = replace(CHAINS["woodpile"], **change)
    with pytest.raises(ParameterError, match=reason):
        Simulation.start(replace(cfg, kernel="compiled"), *wave(cfg))
    assert not isinstance(Simulation.start(cfg, *wave(cfg)).scheme, compiled.CompiledScheme)


def test_without_numba_compiled_is_refused_and_auto_is_numpy(monkeypatch):
    monkeypatch.setattr(compiled, "available", lambda: False)
    cfg = CHAINS["woodpile"]
    with pytest.raises(ParameterError, match="numba is not installed"):
        Simulation.start(replace(cfg, kernel="compiled"), *wave(cfg))
    assert not isinstance(Simulation.start(cfg, *wave(cfg)).scheme, compiled.CompiledScheme)


def test_a_numba_that_will_not_import_leaves_every_run_on_numpy(tmp_path):
    """A numba too old for the installed numpy raises ImportError on import: ``auto`` must then take
    numpy, not fail (a stand-in numba that raises, first on the path of a fresh interpreter)."""
    (tmp_path / "numba").mkdir()
    (tmp_path / "numba" / "__init__.py").write_text('raise ImportError("Numba needs NumPy 2.2 or less")\n')
    code = ("from nanoptera.numerics import compiled; from nanoptera.numerics.chains import Woodpile; "
            "print(compiled.available(), compiled.scheme_for('auto', Woodpile(1.5, 5.0, 1.0, 0.3), 'verlet', "
            "'double', None), compiled.describe())")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), os.getcwd()]))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split(None, 2)[:2] == ["False", "None"] and "numpy (numba" in out.stdout


def test_unknown_kernel_is_refused_and_the_kernel_is_not_in_the_cache_key():
    cfg = CHAINS["woodpile"]
    with pytest.raises(ParameterError, match="unknown kernel 'gpu'"):
        Simulation.start(replace(cfg, kernel="gpu"), *wave(cfg))
    assert replace(cfg, kernel="numpy").key() == replace(cfg, kernel="compiled").key()  # same numbers


@needs_numba
def test_every_instruction_is_its_numpy_function():
    """Each unary and binary instruction of numerics.lawprogram, alone on strains of both signs and at
    the pieces' edges, against the numpy function it stands for (libm's elementary functions: within
    an ulp of numpy's, 4e-16 relative; comparisons and extrema exactly)."""
    from nanoptera.derive import exprdata
    from nanoptera.numerics import _kernels
    from nanoptera.numerics.lawprogram import BINARY, UNARY, law_program

    strain = np.concatenate([np.linspace(-3, 3, 61), [0.5, -0.0, np.nan]])
    half = ["float", (0.5).hex()]
    trees = [(name, ["fn", name, ["sym", "r"]]) for name in UNARY]
    trees += [(name, ["fn", name, ["sym", "r"], half]) for name in BINARY]
    for name, body in trees:
        program = law_program({"params": ["r"], "body": body}, {})
        out = np.empty_like(strain)
        _kernels.law_row(program.code, program.constants, strain, out, np.empty((program.depth, strain.size)))
        with np.errstate(all="ignore"):
            expected = np.asarray(exprdata.NAMES[name][0](strain, *([0.5] if name in BINARY else [])), float)
        assert np.allclose(out, expected, rtol=4e-16, atol=0, equal_nan=True), name


def test_a_law_program_refuses_a_parameter_without_a_value_and_folds_literals_as_python():
    """A law's parameter missing from the values is no strain (NoProgram, not a silent r); literal
    arithmetic is folded as the rebuilt function folds it, 1/0 left to the instructions."""
    from nanoptera.numerics.lawprogram import NoProgram, law_program

    tree = {"params": ["r", "b"], "body": ["mul", ["sym", "b"], ["sym", "r"]]}
    with pytest.raises(NoProgram, match="b"):
        law_program(tree, {})
    folded = law_program({"params": ["r"], "body": ["add", ["sym", "r"], ["div", ["int", 3], ["int", 2]]]}, {})
    assert list(folded.constants) == [1.5]
    unfolded = law_program({"params": ["r"], "body": ["add", ["sym", "r"], ["div", ["int", 1], ["int", 0]]]}, {})
    assert list(unfolded.constants) == [1.0, 0.0]  # 1/0 is the instructions' to evaluate
