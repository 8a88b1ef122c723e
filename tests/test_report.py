"""Scenes and the LaTeX report: declarations, derivation isolation, SymPy-printed equations, the PDF."""
import json
import os
import shutil
import subprocess
import sys
from concurrent.futures import Future, ThreadPoolExecutor

import pytest
import sympy as sp

from nanoptera.derive.models import SHIPPED
from nanoptera import paper
from nanoptera.numerics import compiled
from nanoptera.numerics.simulate import SimulationConfig
from nanoptera.reports import cache, latex, scenes
from nanoptera.reports.sweep import Pool

NO_RUNS = ["woodpile-derivation", "woodpile-coefficients", "diatomic-coefficients", "diatomic-singularities"]


@pytest.fixture(autouse=True)
def tmp_build(tmp_path, monkeypatch):
    monkeypatch.setattr(scenes.base, "BUILD", tmp_path / "build")  # where figures, fragments and the .tex go
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path / "cache"))


@pytest.mark.slow  # ~10 s: every scene's jobs listed, quick and full
def test_every_scene_declares_chain_label_and_quick_is_smaller():
    for sc in scenes.SCENES.values():
        assert sc.chain in SHIPPED and sc.label and sc.summary
        quick, full = sc.jobs(True), sc.jobs(False)
        assert len(quick) <= len(full) and bool(full) == bool(sc.measures)
        assert all(j.cfg.chain == sc.chain for j in full)  # a scene simulates only its own chain


def test_paper_figures_have_scenes():
    labels = {sc.label for sc in scenes.SCENES.values()}
    assert {"f:numerics", "F:Woodpile", "F:Diatomic", "f:singularity", "f:contour", "f:Lambda", "e:ortho"} <= labels


def test_full_woodpile_grid_is_the_papers():
    cfgs = [j.cfg for j in scenes.woodpile.woodpile_jobs(scenes.woodpile.WOODPILE_GRIDS[0], quick=False)]
    grid = paper.printed("F:Woodpile", "grid")
    assert {c.alpha for c in cfgs} == set(grid["alpha"]) and {c.delta for c in cfgs} == set(grid["delta"])
    assert {c.eps for c in cfgs} == set(grid["eps"])


def test_above_band_grid_puts_the_resonance_above_the_edge():
    from nanoptera.derive.models import alpha, delta
    from nanoptera.derive.numeric import woodpile_dispersion
    g = next(g for g in scenes.woodpile.WOODPILE_GRIDS if g.above)
    for j in scenes.woodpile.woodpile_jobs(g, quick=False):
        c = j.cfg
        # independent check: the linear heavy chain's edge 2 c_0, c_0 printed above (1:kdv) at 2R = 1,
        # and the generated acoustic branch at a small eta stays below it
        c0 = paper.printed("1:kdv", "c0").subs({paper.R_bead: 0.5, alpha: c.alpha, delta: c.delta})
        edge = 2 * float(c0)
        assert c.k ** 0.5 / c.eta > edge
        # 1.01: a margin for q = 3.14159 < pi and round-off; the branch lies >= 0.1% below the edge
        assert woodpile_dispersion()[0](3.14159, c.alpha, c.delta, c.k, 0.05) ** 0.5 < edge * 1.01


@pytest.mark.slow  # ~18 s: the woodpile's derivation printed
def test_equations_are_printed_by_sympy_with_the_papers_label():
    """The report's equations are the cached printed derivation (derive.numeric.printed_derivation),
    each SymPy's LaTeX of the derivation's own expression, tagged with the paper's label."""
    from nanoptera.derive.numeric import printed_derivation
    from nanoptera.derive.woodpile import derive
    steps = derive().steps()
    text = latex.equations(printed_derivation("woodpile"), "t")
    label, _, expr = next(s for s in steps if s[0] == "e:woodpile_sn")
    assert "\\tag{e:woodpile\\_sn}" in text and sp.latex(expr) in text
    assert text.count("\\tag{") == len(steps)


@pytest.mark.slow  # ~26 s: the woodpile scenes built
def test_woodpile_scenes_never_trigger_the_diatomic_derivation(tmp_path):
    code = ("from concurrent.futures import ThreadPoolExecutor\n"
            "from nanoptera.reports import scenes\nfrom nanoptera.reports.sweep import Pool\n"
            "from nanoptera.derive import diatomic, inner\n"
            "for n in ('woodpile-derivation', 'woodpile-coefficients'):\n"
            "    scenes.build(n, True, Pool(executor=ThreadPoolExecutor(1)), progress=False)\n"
            "assert diatomic.derive.cache_info().currsize == 0\n"
            "assert inner.diatomic_inner.cache_info().currsize == 0\n")
    env = os.environ | {"NANOPTERA_BUILD": str(tmp_path / "b")}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_a_scene_whose_runs_are_cached_runs_none(monkeypatch):
    from nanoptera.reports import sweep
    calls = []
    monkeypatch.setitem(sweep.TASKS, "echo", lambda job: calls.append(1) or {"eta": job.cfg.eta})
    job = sweep.Job("echo", SimulationConfig(1.5, 5.0, 0.3, 0.2))
    monkeypatch.setitem(scenes.SCENES, "t", scenes.Scene("t", "x", "woodpile", "test", lambda q, rs: scenes.Output(
        f"{rs[0]['eta']}"), lambda quick: [job], ("eta",)))
    with ThreadPoolExecutor(1) as ex:
        first = scenes.build("t", True, Pool(executor=ex), progress=False)
        again = scenes.build("t", True, Pool(executor=ex), progress=False)
    assert (first.stats.computed, again.stats.computed, again.stats.cached, len(calls)) == (1, 0, 1, 1)
    assert again.output.latex == "0.2"


@pytest.mark.slow  # ~20 s: LaTeX compiles the document
@pytest.mark.skipif(not (shutil.which("latexmk") or shutil.which("pdflatex")), reason="no LaTeX installed")
def test_report_compiles_without_errors():
    from nanoptera.reports.report import write_report
    with ThreadPoolExecutor(1) as ex:
        rep = write_report(True, Pool(executor=ex), progress=False, names=NO_RUNS)
    assert rep.pdf is not None and rep.pdf.exists(), rep.message
    log = rep.tex.with_suffix(".log").read_text(errors="replace")
    assert not latex.ERROR.search(log)
    tex = rep.tex.read_text()
    assert "\\part{The woodpile chain}" in tex and "\\part{The diatomic Hertzian chain}" in tex
    assert str(paper.printed("e:Lambda", "value")) in tex and "identical" in tex and "differs" in tex
    assert "simulation kernel: " + latex.escape(compiled.describe()) in tex  # which code ran the runs
    found = (rep.tex.parent / "findings.md").read_text()  # each scene's finding, computed, in both forms
    assert "What this build found" in tex and "| `woodpile-coefficients` | 1:u0--e:woodpile_sn | " in found
    assert "derived coefficients are identical to the paper's printed ones" in found and "$" not in found


@pytest.mark.slow
def test_quick_report_end_to_end():
    from nanoptera.reports.report import write_report
    with Pool() as pool:
        rep = write_report(True, pool, progress=False)
    assert rep.ok, rep.summary  # every scene built, no run failed
    record = json.loads((rep.tex.parent / "build.json").read_text())  # the build's times, as the bench reads them
    assert [s["scene"] for s in record["scenes"]] == [r.scene.name for r in rep.runs]
    assert record["wall_s"] >= sum(record["ahead_s"].values()) and all(s["built"] for s in record["scenes"])
    if shutil.which("latexmk") or shutil.which("pdflatex"):
        assert rep.pdf is not None and rep.pdf.exists(), rep.message
    assert rep.pdf is None or not latex.ERROR.search(rep.tex.with_suffix(".log").read_text(errors="replace"))


def test_the_report_builds_with_failing_scenes_and_states_each_failure(tmp_path, monkeypatch):
    """Four scenes: one good, one with a run that fails (its good run is cached), one whose drawing
    raises, one search that goes on without a failed run. The document is written with the good
    ones, each failure stated in its scene's place (scene, parameters, error line), and the report
    says what failed."""
    from nanoptera.reports import sweep
    from nanoptera.reports.report import write_report
    from nanoptera.reports.scenes import base
    monkeypatch.setattr(base, "BUILD", tmp_path / "build")  # where build() writes the fragments

    def echo(job):
        if job.cfg.eta > 0.5:
            raise ValueError(f"eta = {job.cfg.eta} is out of range")
        return {"eta": job.cfg.eta}
    monkeypatch.setitem(sweep.TASKS, "echo", echo)
    monkeypatch.setitem(sweep.TASKS, "measure", echo)
    from nanoptera.reports.adapter import Chain
    monkeypatch.setattr(sweep, "SEARCH_CHECKS", ())  # the echo's runs have no speed to check at
    monkeypatch.setattr(sweep.cache, "invalid", lambda kind, result, needs=(): None)  # ... nor a run's keys
    monkeypatch.setattr(Chain, "join", lambda self, cfg, run, checks: run)  # ... nor the formula
    cfg = lambda h: SimulationConfig(1.5, 5.0, 0.3, h)

    def survivors():
        results = yield [cfg(0.2), cfg(0.7)]
        return [r for r in results if not sweep.failed(r)]

    def broken_draw(quick, rs):
        raise ZeroDivisionError("the figure divides by zero")

    add = lambda name, draw, jobs=lambda quick: [], search=None: monkeypatch.setitem(
        scenes.SCENES, name, scenes.Scene(name, "x:" + name, "woodpile", "test", draw, jobs, ("eta",), search))
    add("t-good", lambda q, rs: scenes.Output(f"GOOD {rs[0]['eta']}\n"), lambda quick: [sweep.Job("echo", cfg(0.1))])
    add("t-runs", lambda q, rs: scenes.Output("NEVER\n"),
        lambda quick: [sweep.Job("echo", cfg(0.3)), sweep.Job("echo", cfg(0.9))])
    add("t-draw", broken_draw)
    add("t-search", lambda q, rs: scenes.Output(f"FOUND {len(rs)}\n"), search=lambda quick: survivors())
    with ThreadPoolExecutor(1) as ex:
        rep = write_report(True, Pool(executor=ex), compile_pdf=False, progress=False,
                           names=["t-good", "t-runs", "t-draw", "t-search"])
    tex = rep.tex.read_text()
    assert "GOOD 0.1" in tex and "FOUND 1" in tex and "NEVER" not in tex
    assert [r.scene.name for r in rep.runs] == ["t-good", "t-search"]
    assert [f.scene.name for f in rep.failures] == ["t-runs", "t-draw"]
    # in place, in the woodpile part, in the scenes' order
    part = tex[tex.index("\\part{The woodpile chain}"):tex.index("\\part{The diatomic")]
    assert part.index("GOOD") < part.index("t-runs") < part.index("t-draw") < part.index("FOUND")
    failed_run = latex.plain_text(json.dumps(sweep.Job("echo", cfg(0.9)).params(), sort_keys=True))
    assert failed_run in part and "ValueError: eta = 0.9 is out of range" in part  # its parameters, its line
    assert "ZeroDivisionError: the figure divides by zero" in part
    failed = sweep.Job("measure", cfg(0.7)).params()
    assert "Failed runs." in part and latex.plain_text(json.dumps(failed, sort_keys=True)) in part
    # the good run of the failed scene is cached; the build record counts the failures
    good = sweep.Job("echo", cfg(0.3))
    assert cache.lookup(good.kind, good.params()) == {"eta": 0.3, "compute_s": pytest.approx(0, abs=1)}
    assert "not built: \\texttt{t-runs}, \\texttt{t-draw}" in tex
    assert not rep.ok and rep.failed_runs == 1
    assert "2 of 4 scenes not built" in rep.summary and "1 runs failed" in rep.summary and "\n" not in rep.summary
    assert "scene t-runs: 1 of 2 runs failed" in rep.summary and "scene t-draw: ZeroDivisionError" in rep.summary


def test_a_failure_stated_in_latex_is_plain_ascii():
    text = latex.failure("s (x:1)", "error: 100% of {η} ~ _", [("{\"a\": 1}", "KeyError: 'é'")])
    assert text.isascii() and "100\\% of \\{?\\}" in text and "\\textasciitilde{}" in text


class Recording(ThreadPoolExecutor):
    """An executor that records what it is handed: a listing's scene names, else the function's name."""

    def __init__(self, calls: list) -> None:
        super().__init__(1)
        self.calls = calls

    def submit(self, fn, *args, **kwargs):
        from nanoptera.reports import report
        self.calls.append(args[0] if fn is report.listing else fn.__name__)
        return super().submit(fn, *args, **kwargs)


def test_the_scenes_of_a_model_are_listed_in_one_call(monkeypatch):
    """The report lists a model's scenes in one call on the pool (its generated functions built by
    one worker while another lists the next model): each scene's runs, and the tables apart."""
    from nanoptera.reports import report, sweep
    cfg = lambda h: SimulationConfig(1.5, 5.0, 0.3, h)
    add = lambda name, chain, jobs, tables=None: monkeypatch.setitem(scenes.SCENES, name, scenes.Scene(
        name, "x:" + name, chain, "test", lambda q, rs: scenes.Output(""), jobs, ("eta",), tables=tables))
    add("t-a", "woodpile", lambda quick: [sweep.Job("echo", cfg(0.1))])
    add("t-b", "woodpile", lambda quick: [sweep.Job("echo", cfg(0.2))],
        tables=lambda quick, found: [sweep.Job("table", cfg(0.4))])
    add("t-c", "diatomic", lambda quick: [sweep.Job("echo", cfg(0.3))])
    calls = []
    with Recording(calls) as ex:
        plan, tables, jobs_of = report._plan([scenes.SCENES[n] for n in ("t-a", "t-b", "t-c")], True,
                                             Pool(executor=ex))
    assert calls == [["t-a", "t-b"], ["t-c"]]
    assert [j.cfg.eta for j in plan] == [0.1, 0.2, 0.3] and [j.cfg.eta for j in tables] == [0.4]
    assert {name: [j.cfg.eta for j in jobs] for name, jobs in jobs_of.items()} == {"t-a": [0.1], "t-b": [0.2],
                                                                                  "t-c": [0.3]}


def test_a_local_pool_compiles_the_loops_ahead_of_the_runs(monkeypatch):
    """The prefetch hands the compiled loops' warm-up to a local pool (its workers share the machine's
    compiled loops) where a scene has runs, before the listings; not to a given executor, nor
    without runs. What the warm-up raised is raised, but a worker that died under it is not."""
    from concurrent.futures import BrokenExecutor
    from nanoptera.reports import report
    with_runs = [scenes.SCENES["woodpile-amplitude-k1"]]
    calls = []
    with Recording(calls) as ex:
        assert report._warm(with_runs, Pool(executor=ex)) is None
        monkeypatch.setattr(Pool, "local", property(lambda self: True))
        assert report._warm([scenes.SCENES["woodpile-derivation"]], Pool(executor=ex)) is None
        monkeypatch.setattr(report, "compile_kernels", lambda: "ready")
        assert report._warm(with_runs, Pool(executor=ex)).result() == "ready" and calls == ["<lambda>"]
    died, failed = Future(), Future()
    died.set_exception(BrokenExecutor("a worker died"))
    failed.set_exception(ZeroDivisionError())
    report._warmed(died)
    with pytest.raises(ZeroDivisionError):
        report._warmed(failed)


def test_the_switch_interval_is_restored_after_the_build():
    from nanoptera.reports import report
    before = sys.getswitchinterval()
    with report._switching(report.SWITCH_INTERVAL_S):
        assert sys.getswitchinterval() == pytest.approx(report.SWITCH_INTERVAL_S)
    assert sys.getswitchinterval() == before


def test_checks_come_in_the_order_the_scenes_reading_them_are_built():
    """Each run's checks are computed in the order of the first scene that reads each (the order the
    report's process builds them): a scene reading the solver's tail of two runs is drawn once those
    checks are in, while the pool computes the exact-core checks a later scene reads of the same runs.
    Within a scene the runs keep their order; a check two scenes read is placed by the first."""
    from nanoptera.reports import report, sweep
    run = lambda h: sweep.Job("measure", SimulationConfig(1.5, 5.0, 0.3, h))
    a, b = run(0.1), run(0.2)
    scene = lambda name, measures: scenes.Scene(name, "x", "woodpile", "test", lambda q, rs: scenes.Output(""),
                                                measures=measures)
    ahead = [scene("t-solver", ("solver_raw_amplitude_v",)), scene("t-exact", ("exact_amplitude_v",)),
             scene("t-both", ("solver_raw_amplitude_v", "exact_amplitude_v"))]
    jobs_of = {"t-solver": [a, b], "t-exact": [a, b], "t-both": [b]}
    plan = {a: {"exact", "solver"}, b: {"exact", "solver"}}
    checks = report._in_build_order(ahead, jobs_of, {a: 2.1, b: 2.2}, plan)
    assert [(j.task, j.cfg.eta, j.speed) for j in checks] == [("solver", 0.1, 2.1), ("solver", 0.2, 2.2),
                                                              ("exact", 0.1, 2.1), ("exact", 0.2, 2.2)]
