"""Results cached apart: a simulation keyed only on the code that runs it, the solver's tail and the
exact-core predictions in entries of their own joined when a scene or a command reads a run, every
entry checked by type and range before use, and scenes whose drawing computes nothing. Cheap: no
simulation runs here (a subprocess imports the run path; the scenes draw from made-up results)."""
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nanoptera.numerics.simulate import SimulationConfig
from nanoptera.reports import adapter, cache, scenes, sweep
from nanoptera.reports.registry import chain

CFG = SimulationConfig(1.5, 10.0, 0.3, 0.3)


@pytest.fixture(autouse=True)
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_bad", set())  # each test sees its own first warning


# ---------------------------------------------------------------- results of each kind


CANDIDATES = (CFG.key(), {}, 1.0, 1, True, "text", [])  # the first a key's type takes is its sample value


def sample(kind: str) -> dict:
    """A result of ``kind`` every key of which holds a value of its type: for each key the first of
    ``CANDIDATES`` its type takes (the kinds whose keys are objects are written out)."""
    written = {
        "structure": {"loaded_speed": 2.0, "kdv": CORE, "exact": CORE},
        "late-order": {"terms": {"orders": list(range(1, 13)), "pole": [0.0, 1.5], "kdv": [1.0] * 12,
                                 "exact": [0.5] * 12}},
        "turning-points": {"turning_points": {"location": [1.0, 2.0], "chi0": [0.1, 3.0], "Lambda": [1.0, -1.0],
                                              "continuation_error": 1e-6, "zero_spacing": 1.0, "ratio": 1.01,
                                              "universal_error": 1e-3}}}
    if cache.kind_word(kind) in written:
        return written[cache.kind_word(kind)]
    return {key: next(v for v in CANDIDATES if t.test(v)) for key, t in cache.schema(kind).items()}


CORE = {"distance": 1.0, "power": 0.0, "band": [1.0, 2.0], "fit_residual": 0.01, "aaa_pole": [0.0, 1.5],
        "aaa_spread": 1e-4, "aaa_stable": True}
# a value of the wrong type or range for one key of each kind
DAMAGE = {"woodpile-simulation": ("raw_amplitude_v", -1.0), "woodpile-timeseries": ("signal", ["x"]),
          "woodpile-solver": ("solver_amplitude_v", "1e-3"), "diatomic-exact": ("exact_errors", {"exact_outer": 3}),
          "diatomic-structure": ("kdv", {"distance": 1.0}), "woodpile-late-order": ("terms", {"orders": "all"}),
          "diatomic-turning-points": ("turning_points", {"location": 1.0}),
          "diatomic-exact-zero": ("eta", "near 0.3"), "diatomic-solver-zero": ("uncertainty", -0.1)}


@pytest.mark.parametrize("kind", DAMAGE)
def test_a_bad_entry_of_each_kind_is_recomputed_with_one_warning(kind, capsys):
    good = sample(kind)
    assert cache.valid(kind, good)
    cache.store(kind, {"eta": 0.3}, good)
    assert cache.lookup(kind, {"eta": 0.3}) == good
    key, bad = DAMAGE[kind]
    path = cache.path_of(kind, {"eta": 0.3})
    path.write_text(json.dumps({"key": cache.key_of(kind, {"eta": 0.3}), "result": good | {key: bad}}))
    assert cache.lookup(kind, {"eta": 0.3}) is None and cache.lookup(kind, {"eta": 0.3}) is None
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and key in err  # once an entry, naming it
    again = cache.cached(kind, {"eta": 0.3}, lambda: good)
    assert again["cached"] is False and cache.lookup(kind, {"eta": 0.3}) == good


def test_a_simulation_entry_of_garbage_values_is_not_served(capsys):
    """Every key present, three of them garbage: the entry is recomputed, not read."""
    kind, params = "woodpile-simulation", CFG.key()
    garbage = sample(kind) | {"amplitude_v": "GARBAGE", "resolved": "maybe", "config": {}}
    assert garbage.keys() == cache.required_keys(kind)
    path = cache.path_of(kind, params)
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"key": cache.key_of(kind, params), "result": garbage}))
    calls = []
    out = cache.cached(kind, params, lambda: calls.append(1) or sample(kind))
    assert calls == [1] and out["resolved"] is True and out["config"] == CFG.key()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err
    assert all(key in err for key in ("amplitude_v", "resolved", "config"))


def test_a_computed_result_not_of_its_kind_is_a_bug_and_not_stored():
    """What every later read would refuse (a negative amplitude) is never written: the computation
    that returned it is wrong, so storing it raises TypeError (a bug, not a user's error)."""
    kind, params = "woodpile-simulation", CFG.key()
    with pytest.raises(TypeError, match="amplitude_v"):
        cache.store(kind, params, sample(kind) | {"amplitude_v": -1.0})
    assert not cache.path_of(kind, params).exists()


def test_a_solver_entry_with_a_string_amplitude_is_recomputed(capsys):
    kind, params = "woodpile-solver", adapter.check_key("solver", CFG, 2.2)
    path = cache.path_of(kind, params)
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"key": cache.key_of(kind, params),
                                "result": sample(kind) | {"solver_raw_amplitude_v": "3.2e-5"}}))
    assert cache.lookup(kind, params) is None
    assert "solver_raw_amplitude_v" in capsys.readouterr().err


def test_every_key_a_measured_run_writes_is_typed():
    assert set(cache.measured_keys()) - {"config"} <= set(cache.MEASURED)


# ---------------------------------------------------------------- each kind keyed on its own code


@pytest.fixture
def tree(tmp_path, monkeypatch):
    """A copy of the package's sources that the cache reads (``cache.ROOT``): an edit there is an edit
    of the code as the cache keys it."""
    root = tmp_path / "tree"
    for folder in ("numerics", "reports"):
        shutil.copytree(cache.ROOT / folder, root / folder, ignore=shutil.ignore_patterns("__pycache__", "build"))
    monkeypatch.setattr(cache, "ROOT", root)
    cache.code_version.cache_clear()
    yield root
    cache.code_version.cache_clear()


def edit(root: Path, name: str) -> None:
    """Append a comment to ``name`` in the copied tree (its bytes change, its meaning does not)."""
    path = root / name
    path.write_text(path.read_text() + "\n# an edit\n")
    cache.code_version.cache_clear()


ENTRIES = ("woodpile-simulation", "diatomic-simulation", "woodpile-timeseries", "woodpile-solver", "diatomic-exact",
           "diatomic-structure", "diatomic-turning-points", "diatomic-exact-zero")


def served(kinds=ENTRIES) -> dict[str, bool]:
    """Whether each kind's stored sample entry (:func:`stored`) is still served."""
    return {kind: cache.lookup(kind, {"eta": 0.3}) is not None for kind in kinds}


def stored() -> None:
    for kind in ENTRIES:
        cache.store(kind, {"eta": 0.3}, sample(kind))


def asymptotics_source(root: Path) -> str:
    """A source of the asymptotics: a file of the package, or the module where it is one."""
    found = sorted(root.glob("numerics/asymptotics/*.py")) or [root / "numerics" / "asymptotics.py"]
    return found[0].relative_to(root).as_posix()


@pytest.mark.parametrize("name,stale", [
    ("asymptotics", {"diatomic-exact", "diatomic-structure", "diatomic-turning-points", "diatomic-exact-zero"}),
    ("numerics/nanopteron.py", {"woodpile-solver", "diatomic-exact", "diatomic-structure", "diatomic-turning-points",
                                "diatomic-exact-zero"}),
    ("numerics/turning_points.py", {"diatomic-turning-points"}),
    ("reports/zeros.py", {"diatomic-exact-zero"}),
    ("reports/scenes/base.py", set()),
])
def test_an_edit_to_the_predictions_leaves_every_simulation_valid(tree, name, stale):
    stored()
    edit(tree, asymptotics_source(tree) if name == "asymptotics" else name)
    assert served() == {kind: kind not in stale for kind in ENTRIES}


@pytest.mark.parametrize("name", ["numerics/integrators.py", "numerics/simulate.py", "numerics/measure.py",
                                  "numerics/control.py", "numerics/spectral.py"])
def test_an_edit_to_the_stepping_or_the_measurement_invalidates_every_simulation(tree, name):
    stored()
    edit(tree, name)
    runs = served(("woodpile-simulation", "diatomic-simulation", "woodpile-timeseries"))
    assert not any(runs.values())
    assert served(("woodpile-solver",))["woodpile-solver"] is (name != "numerics/spectral.py")  # its own code


def test_a_new_file_of_the_asymptotics_package_is_in_the_predictions_sources(tree):
    (tree / "numerics" / "asymptotics").mkdir(exist_ok=True)
    before = {kind: cache.code_version(kind) for kind in ("diatomic-exact", "diatomic-simulation")}
    (tree / "numerics" / "asymptotics" / "new_part.py").write_text("X = 1\n")
    cache.code_version.cache_clear()
    assert cache.code_version("diatomic-exact") != before["diatomic-exact"]
    assert cache.code_version("diatomic-simulation") == before["diatomic-simulation"]


@pytest.mark.slow  # ~19 s: a run in a fresh process
def test_every_module_a_run_imports_is_in_the_simulations_sources():
    """A short run through numerics alone (the conftest's controller, as the adapter composes it), in a
    fresh process: every numerics module it has imported is hashed into a simulation's key."""
    code = (f"import sys\nsys.path.insert(0, {str(Path(__file__).resolve().parent)!r})\n"
            "from conftest import woodpile_controller\n"
            "from nanoptera.numerics.simulate import SimulationConfig\n"
            "cfg = SimulationConfig(1.5, 10.0, 0.3, 0.3, sites=512, t_final=100.0, t_max=100.0)\n"
            "try:\n    woodpile_controller(cfg).run(cfg)\nexcept Exception:\n    pass\n"
            "print(' '.join(m for m in sys.modules if m.startswith('nanoptera.numerics.')))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    hashed = {p.relative_to(cache.ROOT).as_posix() for pattern in cache.sources("woodpile-simulation")
              for p in cache.ROOT.glob(pattern)}
    imported = {m.removeprefix("nanoptera.").replace(".", "/") for m in done.stdout.split()}
    assert imported and all(f"{m}.py" in hashed or f"{m}/__init__.py" in hashed for m in imported), imported


def test_a_run_is_keyed_on_the_generated_functions_it_reads_not_on_the_derivation(monkeypatch):
    """A run's key holds the digest of what it reads (Chain.run_key): another derive code version
    (an edit of any derive/ source) leaves every stored run served and makes every check stale; a
    change to a function the run reads makes its run stale."""
    from nanoptera.derive import cache as derived

    wood = chain("woodpile")
    monkeypatch.setattr(type(wood), "run_inputs", lambda self: (1.0, "u0"))
    monkeypatch.delattr(wood, "inputs_digest", raising=False)
    run, check = ("woodpile-simulation", wood.run_key(CFG)), ("woodpile-solver", {"eta": 0.3})
    for kind, params in (run, check):
        cache.store(kind, params, sample(kind))
    monkeypatch.setattr(derived, "code_version", lambda: "an edited derivation")
    cache.code_version.cache_clear()
    try:
        assert cache.lookup(*run) is not None and cache.lookup(*check) is None
        monkeypatch.setattr(type(wood), "run_inputs", lambda self: (2.0, "u0"))
        monkeypatch.delattr(wood, "inputs_digest")
        assert wood.run_key(CFG) != run[1] and cache.lookup(run[0], wood.run_key(CFG)) is None
    finally:
        cache.code_version.cache_clear()
        monkeypatch.undo()
        wood.__dict__.pop("inputs_digest", None)


RECORDED = """
import json, sys
from dataclasses import fields, is_dataclass, replace
from nanoptera.derive import cache as derived
from nanoptera.derive.exprdata import GeneratedFunction

CALLED = set()


class Recorded(GeneratedFunction):
    \"\"\"A generated function that notes each call.\"\"\"

    __slots__ = ()

    def __call__(self, *args, **named):
        CALLED.add(id(self))
        return super().__call__(*args, **named)


def recorded(value):
    if isinstance(value, GeneratedFunction):
        return Recorded(value.params, value.tree, value._body)
    if isinstance(value, tuple):
        return tuple(recorded(v) for v in value)
    if isinstance(value, list):
        return [recorded(v) for v in value]
    if is_dataclass(value) and not isinstance(value, type):
        return replace(value, **{f.name: recorded(getattr(value, f.name)) for f in fields(value)})
    return value


served = derived.cached
derived.cached = lambda name, build, expected=None: recorded(served(name, build, expected))


def flat(value):
    if isinstance(value, GeneratedFunction):
        yield id(value)
    elif isinstance(value, (tuple, list)):
        for v in value:
            yield from flat(v)
    elif is_dataclass(value) and not isinstance(value, type):
        for f in fields(value):
            yield from flat(getattr(value, f.name))


from nanoptera.reports.registry import FIGURE_RUN, chain

out = {}
for name, extra in json.loads(sys.argv[1]):
    ch = chain(name)
    cfg = ch.config(**extra, **FIGURE_RUN, t_max=300.0)  # what it reads is in cfg.key()
    CALLED.clear()
    ch.simulation(cfg)
    read = set(flat(ch.run_inputs()))
    out[name] = [len(CALLED), len(CALLED - read)]
print(json.dumps(out))
"""


@pytest.mark.slow  # ~60 s: a short run of each shipped chain in a fresh process, its derived functions built
def test_every_generated_function_a_run_calls_is_among_its_inputs():
    """In a fresh process whose derived functions note their calls, a short run of each shipped chain
    calls none that its key does not name (Chain.run_inputs; its configuration, checked against the
    derivation before it runs, is in its key itself): so a change to any function a run reads
    changes its key."""
    runs = [("woodpile", {"alpha": 1.5, "delta": 1.0, "eps": 0.3, "eta": 0.5, "k": 1.0}),
            ("diatomic", {"delta": 5.0, "eps": 0.5, "eta": 0.4}), ("fput-diatomic", {"eps": 0.5, "eta": 0.3}),
            ("toda-diatomic", {"eps": 0.5, "eta": 0.3}), ("toda-woodpile", {"eps": 0.4, "eta": 0.3})]
    done = subprocess.run([sys.executable, "-c", RECORDED, json.dumps(runs)], capture_output=True, text=True,
                          timeout=900)
    assert done.returncode == 0, done.stderr[-2000:]
    counts = json.loads(done.stdout.strip().splitlines()[-1])
    assert all(called > 0 for called, _ in counts.values()), counts  # the recording saw the run's calls
    assert all(outside == 0 for _, outside in counts.values()), counts


# ---------------------------------------------------------------- joined when read


def test_a_joined_run_is_the_simulation_with_each_check_at_its_speed():
    c = chain("woodpile")
    cfg = c.config(alpha=1.5, delta=10.0, eps=0.3, eta=0.3)
    run = sample("woodpile-simulation") | {"config": cfg.key(), "speed": c.speed(alpha=1.5, delta=10.0, eps=0.3), "compute_s": 1.0,
                                           "raw_amplitude_v": 2e-6, "amplitude_v": 2e-6, "resolved": True}
    solver = sample("woodpile-solver") | {"solver_raw_amplitude_v": 3e-6, "solver_resolved": True, "compute_s": 9.0}
    joined = c.join(cfg, run, {"solver": solver, "exact": sample("woodpile-exact")})
    assert joined["solver_ratio"] == pytest.approx(1.5) and joined["compute_s"] == run["compute_s"]
    assert c.compare_keys <= joined.keys() and adapter.CHECK_KEYS["exact"] <= joined.keys()
    assert set(c.compare(cfg, run)) == c.compare_keys


def test_a_check_returns_exactly_its_schema():
    """What a check computes is what its kind's schema declares, key for key: a key the schema
    lacks is not joined (sweep.JOINED) and would be asked of the run's own entry instead."""
    c = chain("woodpile")
    cfg = c.config(alpha=1.5, delta=10.0, eps=0.3, eta=0.3)
    speed = c.speed(alpha=1.5, delta=10.0, eps=0.3)
    for name in ("solver", "exact"):
        assert set(c.check(name, cfg, speed)) == cache.required_keys(c.kind(name)), name


def test_only_scenes_that_read_a_check_trigger_it():
    by_name = {name: sc.checks for name, sc in scenes.SCENES.items()}
    assert by_name["woodpile-exact-core"] == ("solver", "exact") and by_name["diatomic-amplitude"] == ("solver",)
    assert by_name["woodpile-timeseries"] == () and by_name["diatomic-antiresonances"] == ()


def test_the_exact_core_variants_are_declared_once():
    assert list(scenes.exact.EXACT_COLUMNS.values()) == [v.key for v in adapter.EXACT_VARIANTS]
    assert set(scenes.exact.EXACT_COLUMNS) == {v.label for v in adapter.EXACT_VARIANTS}


# ---------------------------------------------------------------- drawing computes nothing


def fake_run(cfg: SimulationConfig, phase: float = 0.0) -> dict:
    """A converged, resolved run of ``cfg`` at its nominal speed joined with made-up checks."""
    c = chain(cfg.chain)
    run = sample(c.cache_kind) | {
        "config": cfg.key(), "speed": c.speed(alpha=cfg.alpha, delta=cfg.delta, eps=cfg.eps), "eps_measured": cfg.eps,
        "raw_amplitude_v": 2e-6, "amplitude_v": 2e-6, "noise_floor": 1e-10, "amplitude_v_sites": 2e-6,
        "resolved": True, "converged": True, "steady": True, "follows_speed": False, "follow_error": None,
        "error": 3e-3, "dt_error": 1e-3, "measurements_difference": 1e-4, "measurements_agree": True,
        "phase": phase, "wavenumber": 2.4, "sites": 640, "dt_per_period": 3.0, "t_run": 400.0}
    solver = sample(f"{c.name}-solver") | {"solver_error": None, "solver_raw_amplitude_v": 2.02e-6,
                                           "solver_resolved": True, "solver_phase": phase, "solver_wall_s": 0.5,
                                           "solver_floor": 1e-12, "solver_precision": "double"}
    exact = {v.key: 2.1e-6 for v in adapter.EXACT_VARIANTS} | {"exact_errors": {}, "exact_truncation_error": 1e-8}
    settled = sample(f"{c.name}-settled") | {"settled_error": None, "settled_speed": run["speed"] * 1.001,
                                            "settled_launch_speed": run["speed"] * 1.02, "settled_resolved": True,
                                            "settled_raw_amplitude_v": 2.05e-6, "settled_precision": "double"}
    return c.join(cfg, run, {"solver": solver, "exact": exact, "settled": settled})


def fake(job) -> dict:
    """A made-up result of ``job`` (a configuration: a measured run whose tail changes sign at 0.32)."""
    if isinstance(job, SimulationConfig):
        return fake_run(job, 0.0 if job.eta < 0.32 else np.pi)
    if job.task == "measure":
        return fake_run(job.cfg)
    if job.task == "timeseries":
        t = np.linspace(0.0, 300.0, 3001)
        return {"config": job.cfg.key(), "probe": job.probe, "times": t.tolist(),
                "signal": (np.exp(-((t - 100) / 5) ** 2) * -1e-2 + 1e-4 * np.sin(t)).tolist(), "wall_s": 1.0}
    if job.task.endswith("zero"):
        return {"eta": 0.32, "uncertainty": 1e-3, "error": None}
    return sample(job.kind)


COMPUTE = [(adapter.Chain, name) for name in ("nanopteron", "stokes_predictor", "turning_points", "core_structure",
                                              "late_order_terms", "simulation", "check")]


def computes(sc) -> bool:
    """Whether a scene has anything to draw from (its jobs, a search or tables)."""
    return bool(sc.search or sc.tables or sc.jobs(True))


# the diatomic scenes pay for the diatomic chain's generated functions and cores (~15 s the first), the
# other models' for their derivations, so their jobs are listed only when the slow tier runs them; the
# woodpile's hold the same contract in the default tier
@pytest.mark.parametrize("sc", [pytest.param(sc, marks=pytest.mark.slow) for sc in scenes.SCENES.values()
                                if sc.chain != "woodpile"]
                         + [sc for sc in scenes.SCENES.values() if sc.chain == "woodpile" and computes(sc)],
                         ids=lambda sc: sc.name)
def test_a_scene_draws_from_its_jobs_results_computing_nothing(sc, monkeypatch, tmp_path):
    if not computes(sc):
        pytest.skip(f"{sc.name} draws from nothing")
    monkeypatch.setattr(scenes.base, "BUILD", tmp_path / "build")
    out = drawn_from_fakes(sc)
    assert out.latex
    for caption in captions(out.latex):  # what is plotted and what each marker is; the method in the body
        assert sentences(caption) <= 3, caption


def drawn_from_fakes(sc):
    """``sc`` drawn from made-up results of its jobs, search and tables, with every computation
    refused while it draws."""
    from nanoptera.numerics.control import RunController
    if sc.search is None:
        results = [fake(job) for job in sc.jobs(True)]
    else:
        results = sweep.drive(sc.search(True), lambda request: [fake(cfg) for cfg in request])
    tables = [fake(job) for job in sc.tables(True, results if sc.search else None)] if sc.tables else None

    def refuse(*args, **kwargs):
        raise AssertionError("a scene's draw computed")
    with pytest.MonkeyPatch.context() as mp:
        for owner, name in COMPUTE + [(RunController, "run")]:
            mp.setattr(owner, name, refuse)
        return sc.draw(True, results) if tables is None else sc.draw(True, results, tables)


CAPTION = re.compile(r"\\caption\{((?:[^{}]|\{(?:[^{}]|\{[^{}]*\})*\})*)\}")


def captions(text: str) -> list[str]:
    """Every ``\\caption{...}`` of a LaTeX fragment (braces nested three deep)."""
    return CAPTION.findall(text)


def sentences(text: str) -> int:
    """Sentences of a caption: its full stops (or ? !) that end it or precede a new sentence."""
    return len(re.findall(r"[.!?](?:\s+(?=[A-Z(\\$])|\s*$)", text.strip()))


def test_sentences_of_a_caption_are_counted():
    assert sentences("(F:Woodpile) Tail of $v$. Dotted: the edge. Each run planned to 0.01 (verlet).") == 3
    assert sentences("One sentence with $x = 0.5$ and e:ortho.") == 1
    assert captions("a \\caption{A $\\sqrt{k}$ b.} c \\caption{D.}") == ["A $\\sqrt{k}$ b.", "D."]


@pytest.mark.slow  # every scene drawn (the models' derivations from an empty cache) and a LaTeX run
@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="needs pdflatex")
def test_every_table_of_the_report_fits_the_page(monkeypatch, tmp_path):
    """The document of every scene (drawn from made-up results where it computes), with the summary of
    findings and the parameters appendix, compiles with no box more than 10 pt wider than the page's text (LaTeX's log:
    ``Overfull \\hbox (X too wide)``)."""
    from nanoptera.reports import latex, report

    build = tmp_path / "build"
    parts, found = [], []
    monkeypatch.setattr(scenes.base, "BUILD", build)
    for sc in scenes.SCENES.values():  # those that compute from made-up results, the others as they are
        out = drawn_from_fakes(sc) if computes(sc) else sc.draw(True, [])
        parts.append(out.latex)
        found += [(sc, out.finding)] if out.finding else []
    tex = build / "fits.tex"
    tex.write_text(latex.render({"scenes": "\n".join(parts)}, report.parameter_tables(
        list(report._unique_jobs(True).values())), "fits", report.findings_table(found)))
    pdf, message = latex.compile_pdf(tex)
    assert pdf is not None, message
    widths = [float(w) for w in re.findall(r"Overfull \\hbox \(([0-9.]+)pt too wide\)", tex.with_suffix(".log").read_text())]
    assert max(widths, default=0.0) <= 10.0, widths
