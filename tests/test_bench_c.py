"""The bench's C loop (reports.bench_c) steps the woodpile as the workbench's Verlet does: from the
same state and step, the same states to round-off; built only where a C compiler is found."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from nanoptera.numerics.simulate import Simulation
from nanoptera.reports import bench_c
from nanoptera.reports.bench_runs import cases, wave


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    try:
        return bench_c.build(Path(tmp_path_factory.mktemp("c-loop")))
    except bench_c.NoCompiler as exc:
        pytest.skip(str(exc))


def test_the_c_loop_steps_the_woodpile_as_the_numpy_verlet_does(loop):
    cfg = replace(cases(True)[0].cfg, sites=256, integrator="verlet", kernel="numpy", window=False)
    sim = Simulation.start(cfg, *wave(cfg)[1])
    chain, x, p = sim.chain, sim.x.copy(), sim.p.copy()
    sim.advance(2 * cfg.sample_dt, progress=False)
    cx, cp, _ = bench_c.advance(loop, x, p, sim.steps, sim.dt, chain.alpha, chain.delta, chain.k, chain.eta)
    # the same arithmetic up to the order of a few sums and z*sqrt(z) against numpy's: round-off, grown
    # over a few hundred steps, far below the state's change over them
    assert np.max(np.abs(cx - sim.x)) < 1e-12 * np.max(np.abs(sim.x))
    assert np.max(np.abs(cp - sim.p)) < 1e-12 * np.max(np.abs(sim.p))
    assert np.max(np.abs(sim.x - x)) > 1e-3 * np.max(np.abs(sim.x))


def test_without_a_compiler_the_loop_is_one_line_not_an_error(monkeypatch, tmp_path):
    monkeypatch.setattr(bench_c.shutil, "which", lambda name: None)
    with pytest.raises(bench_c.NoCompiler, match="no C compiler"):
        bench_c.build(tmp_path)


@pytest.mark.parametrize("model", ["fput-diatomic", "toda-woodpile"])
def test_a_chain_other_than_the_hertzian_woodpile_is_not_read_against_the_c_loop(model):
    """The loop repeats the Hertzian woodpile's step: a model's bench case (another family, or a
    generated law) is skipped with the reason, not timed against arithmetic that is not its own."""
    from nanoptera.reports.bench_costs import against_c_loop

    assert "not the" in against_c_loop(cases(True, model)[0].cfg)["skipped"]
