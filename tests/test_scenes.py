"""Every scene's declared ``measures`` are keys of what its runs return: a short real run of each
kind of job a scene asks for (a measured run of either chain, a time series) and a search driven on
such runs."""
from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import pytest

from nanoptera.derive.models import SHIPPED

from nanoptera.reports import scenes, sweep
from nanoptera.reports.registry import chain
from nanoptera.reports.sweep import Job, drive


@lru_cache(maxsize=None)
def short_result(job: Job, checks: tuple[str, ...] = ()) -> dict:
    """What ``job``'s task returns, on a short run of its configuration (the keys do not depend on
    the length: 200 time units, not extended, on the smallest domain the measurements take), a
    measured run joined as a scene reads it: with the formula and each of ``checks`` at its speed."""
    short = replace(job.cfg, t_final=200.0, t_max=200.0, target=None, sites=512, integrator="verlet")
    result = sweep.compute(replace(job, cfg=short))
    if job.task != "measure":
        return result
    c = chain(short.chain)
    return c.join(short, result, {name: c.check(name, short, result["speed"]) for name in checks})


def first_job(sc: scenes.Scene) -> Job:
    return sc.jobs(True)[0]


RUN_SCENES = [sc for sc in scenes.SCENES.values() if sc.jobs(True)]


SLOW_SCENES = {"diatomic-exact-core": "~11 s: the diatomic exact-core checks of its runs",
               "fput-diatomic-tails": "~40 s: a generated law's run on the numpy kernel, and its model's derivation",
               "toda-diatomic-tails": "~20 s: the same", "toda-woodpile-tails": "~10 s: the same",
               "fput-diatomic-antiresonances": "~20 s: the same", "toda-diatomic-antiresonances": "~20 s: the same",
               **{f"{name}-settled": "3-5 s: a run's settled check solves the wave at several speeds"
                  for name in ("diatomic", "fput-diatomic", "toda-diatomic", "toda-woodpile")}}


@pytest.mark.parametrize("sc", [pytest.param(sc, marks=pytest.mark.slow) if sc.name in SLOW_SCENES else sc
                                for sc in RUN_SCENES if sc.search is None], ids=lambda sc: sc.name)
def test_a_scene_reads_only_keys_its_runs_return(sc):
    assert set(sc.measures) <= set(short_result(first_job(sc), sc.checks))


@pytest.mark.parametrize("sc", [pytest.param(sc, marks=pytest.mark.slow) if sc.name in SLOW_SCENES else sc
                                for sc in RUN_SCENES if sc.search is not None], ids=lambda sc: sc.name)
def test_a_search_scene_reads_only_keys_its_search_returns(sc):
    result = short_result(first_job(sc), sweep.SEARCH_CHECKS)  # every request answered with one real run of its chain
    found = drive(sc.search(True), lambda cfgs: [result | {"config": cfg.key()} for cfg in cfgs])
    assert found and all(set(sc.measures) <= set(f) for f in found)


def test_every_run_scene_declares_what_it_reads():
    assert all(sc.measures for sc in RUN_SCENES)
    # the report computes ahead exactly the scenes that declare runs, a search or tables (Scene.computes)
    assert {sc.name for sc in scenes.SCENES.values() if sc.computes} == {
        sc.name for sc in scenes.SCENES.values() if sc.jobs(True) or sc.jobs(False) or sc.search or sc.tables}
    assert {chain(first_job(sc).cfg.chain).name for sc in RUN_SCENES} == set(SHIPPED)  # every model has its part


def test_plan_note_counts_the_runs_that_follow_a_slowing_pulse():
    """The caption says how many converged runs were not steady but followed their slowing pulse, and
    within what: the numbers of the runs it is handed."""
    from nanoptera.reports.scenes.base import plan_note
    base = {"config": {"target": 1e-2, "integrator": "blanes_moan4"}, "resolved": True, "converged": True,
            "sites": 640, "dt_per_period": 3.0, "t_run": 400.0, "measurements_difference": 1e-4,
            "measurements_agree": True, "error": 2e-3, "amplitude_v": 0.05}
    runs = [base | {"steady": True, "follows_speed": False, "follow_error": None},
            base | {"steady": False, "follows_speed": True, "follow_error": 4e-4},
            base | {"steady": False, "follows_speed": True, "follow_error": 9e-4, "amplitude_v": 0.01}]
    note = plan_note(runs)
    assert "3 of 3 converged" in note and "2 converged runs are not steady" in note
    assert "tails $0.01$ to $0.05$" in note and "within $0.0004$ to $0.0009$" in note


def test_misses_within_the_predictions_truncation_error_are_said_so():
    """A point that misses the 10% target only by less than its prediction's own truncation error
    (the outer expansion's last orders) is counted as such, with that error in per cent of the
    prediction; a clear miss and a hit are not."""
    from nanoptera.reports.scenes.exact import misses_text

    def row(eta: float, predicted: float, error: float | None) -> dict:
        return {"config": {"eta": eta}, "solver_resolved": True, "solver_raw_amplitude_v": 1.0,
                "exact_amplitude_v": predicted, "exact_truncation_error": error}

    marginal, clear, hit = row(0.2, 1.102, 0.017), row(0.21, 1.3, 0.01), row(0.22, 1.05, 0.001)
    text = misses_text([("$k = 1$", [marginal, clear, hit])])
    assert "2 of 3 points miss 10\\%" in text
    assert "At 1 of them" in text and "by $1.54$\\% of itself" in text and "own error" in text
    assert "At " not in misses_text([("$k = 1$", [clear, hit])])


def test_predictions_whose_orders_end_still_falling_are_counted():
    """The corrected predictions whose outer orders ended still falling are counted, with the last
    ratio's spread and the geometric remainder ``r / (1 - r)`` it gives (0.75: 3 times the error);
    none, no sentence."""
    from nanoptera.reports.scenes.exact import still_falling_text

    rows = [{"exact_still_falling": r} for r in (0.5, 0.75, None)]
    text = still_falling_text(rows)
    assert "At 2 of these 3 predictions" in text and "$0.5$ to $0.75$ times the one before" in text
    assert "add $1$ to $3$ times it" in text
    assert still_falling_text(rows[2:]) == ""


def test_the_predictions_round_off_floors_are_said_against_their_tails():
    """The floors over the tails, and how many exceed their truncation errors; none, no sentence."""
    from nanoptera.reports.scenes.exact import floor_text

    row = lambda floor, error: {"exact_amplitude_v": 1e-10, "exact_round_off_floor": floor,
                                "exact_truncation_error": error}
    text = floor_text([row(1e-13, 1e-14), row(1e-12, 1e-11), row(None, 1e-12)])
    assert "$0.001$ to $0.01$ of the tails" in text and "at 1 of 2 the floor is larger" in text
    assert "below their truncation errors" in floor_text([row(1e-13, 1e-12)])
    assert floor_text([row(None, 1e-12)]) == ""
