"""``nanoptera keys``: the glossary of the answers' keys (reports.keys). That it covers every key a
command prints is checked on every answer any test computes, every command's on every model the
suite asks (conftest's ``answers_hold_only_explained_keys``)."""
from __future__ import annotations

import json

import pytest

from nanoptera.reports import keys
from nanoptera.reports.cli import main

PREDICT = ["predict", "woodpile", "--alpha", "1.5", "--delta", "5", "--k", "1", "--eps", "0.3", "--eta", "0.2"]


def test_the_plain_output_gives_each_key_its_meaning(capsys):
    assert main(PREDICT) == 0
    lines = capsys.readouterr().out.splitlines()
    speed = next(line for line in lines if line.strip().startswith("speed:"))
    assert speed.endswith(keys.glossary()["speed"])


def test_keys_lists_every_key_or_those_asked_and_refuses_an_unknown_one(capsys):
    assert main(["keys", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == keys.glossary()
    assert main(["keys", "settled_speed", "speed"]) == 0
    assert [line.split()[0] for line in capsys.readouterr().out.splitlines()] == ["settled_speed", "speed"]
    assert main(["keys", "no_such_key"]) == 2
    assert "no_such_key" in capsys.readouterr().err


def test_a_checks_keys_come_from_its_fields():
    """The solver's and the settled wave's keys are their fields' meanings with the check's prefix;
    the exact-core variants and the corrections are each declared once, where they are computed."""
    from nanoptera.numerics.asymptotics import Corrections
    from nanoptera.reports.adapter import EXACT_VARIANTS, SETTLED_FIELDS, SOLVER_FIELDS

    found = keys.glossary()
    for prefix, declared in (("solver", SOLVER_FIELDS), ("settled", SETTLED_FIELDS)):
        for key in declared:
            assert found[f"{prefix}_{key}"].endswith(keys.MEANINGS[key])
    assert {v.key for v in EXACT_VARIANTS} | set(Corrections.__dataclass_fields__) <= found.keys()
    assert all(meaning and meaning == meaning.strip() for meaning in found.values())


@pytest.mark.slow  # a bench cut to two settings a scheme, the easy cases, the smallest grids, one report section (~3 min)
def test_the_bench_prints_only_explained_keys(monkeypatch, capsys, tmp_path):
    """``nanoptera bench --json``: every key of what it prints is in the glossary (its fields and the
    names it keys results by: cases, schemes, kernels, domain sizes, grids, chains)."""
    from nanoptera.reports import bench, bench_costs, bench_solver, scenes

    full, every = bench.settings, bench.cases
    monkeypatch.setattr(bench, "settings", lambda quick: {s: v[:2] for s, v in full(quick).items()})
    for module in (bench, bench_solver):  # each chain's easy case (the woodpile's is batched)
        monkeypatch.setattr(module, "cases", lambda quick, model=None: every(quick, model)[::2])
    monkeypatch.setattr(bench_costs, "BATCH_SITES", (128, 256))
    monkeypatch.setattr(bench_solver, "QUICK_GRID", 2)
    monkeypatch.setattr(bench, "PREDICT_REPEATS", 1)
    scaling = bench.cluster_scaling
    monkeypatch.setattr(bench, "cluster_scaling", lambda: scaling("woodpile-timeseries"))  # one short run
    timing = bench.report_timing
    monkeypatch.setattr(bench, "report_timing", lambda quick: timing(quick, ("--model", "toda-woodpile")))  # one section
    monkeypatch.setattr(scenes.base, "BUILD", tmp_path)
    assert main(["bench", "--quick", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert not keys.keys_of(printed) - keys.glossary().keys()


def test_the_plain_output_reads_the_answers_keys_alone():
    """A command's plain output takes its meanings from :func:`keys.answer_keys`: no scene, bench or
    figure module is imported to print an answer (the bench's names are :func:`keys.glossary`'s)."""
    import subprocess
    import sys

    probe = ("import sys; from nanoptera.reports.cli import main; "
             "main(['predict', 'woodpile', '--eps', '0.3', '--eta', '0.2', '--no-settled']); "
             "print(sorted(m for m in sys.modules if m.startswith(('matplotlib', 'nanoptera.reports.scenes', "
             "'nanoptera.reports.bench'))))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "[]"
    assert keys.answer_keys().items() <= keys.glossary().items()
