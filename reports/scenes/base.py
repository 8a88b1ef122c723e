"""What every scene shares: the declaration (:class:`Scene`: the chain whose derivation it uses, its
runs, ``jobs(quick)`` or a ``search(quick)``, the keys of each run it reads, ``measures``, and a
``draw`` that computes nothing), the registry, building one (a scene whose runs failed is stated
in its place, :class:`SceneFailure`), saving a figure, and the tables and notes scenes share.
"""
from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np
import sympy as sp
from matplotlib.ticker import LogFormatterSciNotation, MaxNLocator

from .. import latex, layout
from ... import paper
from ..adapter import CHECK_KEYS
from ..sweep import Failure, Job, Pool, Search, SweepStats, combined, measure, search, sweep

BUILD_ENV = "NANOPTERA_BUILD"  # where a build writes, if set
BUILD = Path(os.environ.get(BUILD_ENV, "reports/build"))  # relative to the working directory


@dataclass(frozen=True)
class Output:
    """What a scene produced: its LaTeX fragment, its files, the numbers it quotes (``facts``) and
    ``finding``, what it found in a sentence or two with those numbers (LaTeX text; the report's
    summary of findings, :func:`reports.report.findings`)."""

    latex: str
    files: list[Path] = field(default_factory=list)
    facts: dict = field(default_factory=dict)
    finding: str = ""


@dataclass(frozen=True)
class Scene:
    """A declaration: ``label`` is the paper's label of what it re-derives, ``chain`` the part of the
    report and the only derivation it uses; ``search``, where given, chooses the scene's runs from
    the results so far (its first request is ``jobs``) and what it returns is what ``draw`` gets.
    ``tables(quick, found)``, where given, lists what else the scene computes (a table of the wave at
    fixed parameters; for a search scene, predictions at what its search ``found``, which is None
    for a scene without one): jobs on the same pool, cached, whose results ``draw`` gets, in order,
    as a third argument, so that drawing computes nothing."""

    name: str
    label: str
    chain: str
    summary: str
    draw: Callable[..., Output]
    jobs: Callable[[bool], list[Job]] = lambda quick: []
    measures: tuple[str, ...] = ()
    search: Callable[[bool], Search] | None = None
    tables: Callable[[bool, list | None], list[Job]] | None = None

    @property
    def computes(self) -> bool:
        """Whether the scene has jobs to compute ahead of drawing: runs (it declares what it reads of
        them, ``measures``), a search or tables; a scene that declares none lists no jobs."""
        return bool(self.measures or self.search or self.tables)

    @property
    def checks(self) -> tuple[str, ...]:
        """The checks its runs are joined with (``reports.adapter.CHECKS``): those it reads a key of."""
        return tuple(name for name, keys in CHECK_KEYS.items() if keys & set(self.measures))

    def line(self) -> str:
        runs = f"{len(self.jobs(True))}/{len(self.jobs(False))} runs" if self.measures else "no runs"
        return f"{self.name:30s} {self.label:14s} {self.chain:13s} {runs:14s} {self.summary}"


SCENES: dict[str, Scene] = {}


def scene(name: str, label: str, chain: str, summary: str, jobs: Callable[[bool], list[Job]] | None = None,
          measures: tuple[str, ...] = (), search: Callable[[bool], Search] | None = None,
          tables: Callable[[bool, list | None], list[Job]] | None = None):
    """Register ``draw`` as the scene ``name``."""
    def deco(draw):
        SCENES[name] = Scene(name, label, chain, summary, draw, jobs or (lambda quick: []), measures, search, tables)
        return draw
    return deco


@dataclass(frozen=True)
class SceneRun:
    scene: Scene
    output: Output
    stats: SweepStats
    wall_s: float


def _run_items(runs: tuple[Failure, ...]) -> list[tuple[str, str]]:
    return [(f"{f.kind} {json.dumps(f.params, sort_keys=True, default=str)}", f.error) for f in runs]


@dataclass(frozen=True)
class SceneFailure:
    """A scene that was not built (``quick``: in the quick version): why, in one line (``error``),
    and where that is failed runs, each of them (``runs``) and the sweep's ``stats``."""

    scene: Scene
    quick: bool
    error: str
    runs: tuple[Failure, ...] = ()
    stats: SweepStats | None = None
    wall_s: float = 0.0

    def line(self) -> str:
        return f"scene {self.scene.name}: {self.error}"

    def latex(self) -> str:
        """The failure stated in the scene's place in the report."""
        sc = self.scene
        return latex.failure(f"{sc.name} ({sc.label}): not built", f"The scene {sc.name} ({sc.label}, "
                             f"{'quick' if self.quick else 'full'} version) could not be built: {self.error}",
                             _run_items(self.runs))


class SceneFailed(RuntimeError):
    """A scene that could not be built: ``failure`` holds what for the report; the message is its line."""

    def __init__(self, failure: SceneFailure):
        super().__init__(failure.line())
        self.failure = failure


def build(name: str, quick: bool, pool: Pool, progress: bool = True) -> SceneRun:
    """Run a scene's simulations (cached ones are read back), the checks they are joined with and
    its tables, then draw it; writes ``reports/build/scenes/NAME.tex`` with its fragment. Raises
    :class:`SceneFailed` when runs of a sweep scene, or its tables, failed (every other job is
    cached)."""
    if name not in SCENES:
        raise KeyError(name)
    sc = SCENES[name]
    start = time.perf_counter()
    if sc.search is None:
        results, stats = measure(sc.jobs(quick), pool, desc=name, progress=progress, needs=sc.measures,
                                 checks=sc.checks)
        _raise_failed(sc, quick, stats, start, "runs")
    else:
        results, stats = search(sc.search(quick), pool, desc=name, progress=progress)
    if sc.tables is None:
        out = sc.draw(quick, results)
    else:
        tables, more = sweep(sc.tables(quick, results if sc.search else None), pool, desc=f"{name}: tables",
                             progress=progress)
        _raise_failed(sc, quick, more, start, "table jobs")
        stats = combined(name, [stats, more], start)
        out = sc.draw(quick, results, tables)
    if stats.failed:  # a search that went on without them
        note = f"{stats.failed} of the {stats.total} runs of this scene failed; its search went on without them:"
        out = replace(out, latex=out.latex + latex.failed_runs(note, _run_items(stats.failures)))
    frag = BUILD / "scenes" / f"{name}.tex"
    frag.parent.mkdir(parents=True, exist_ok=True)
    frag.write_text(out.latex)
    return SceneRun(sc, replace(out, files=out.files + [frag]), stats, time.perf_counter() - start)


def _raise_failed(sc: Scene, quick: bool, stats: SweepStats, start: float, what: str) -> None:
    """:class:`SceneFailed` where jobs of ``stats`` failed: the scene is not drawn without them."""
    if stats.failed:
        first = stats.failures[0]
        raise SceneFailed(SceneFailure(
            sc, quick, f"{stats.failed} of {stats.total} {what} failed (the others are cached); the first: "
            f"{first.error}", stats.failures, stats, time.perf_counter() - start))


def save(fig, stem: str) -> Path:
    """Write ``fig`` as the PDF the report includes under ``BUILD`` (:func:`reports.layout.save`: once
    it passes the layout checks, tick labels apart, legends off the data, every row's y axis named)."""
    layout.save(fig, stem, [BUILD / f"{stem}.pdf"])
    return BUILD / f"{stem}.pdf"


def _same(a: sp.Expr, b: sp.Expr) -> bool:
    return sp.simplify(sp.powsimp(sp.expand(a - b), force=True)) == 0


def _agreement(derived: sp.Expr, published: sp.Expr) -> str:
    """``identical`` when SymPy proves it, else the relative difference of the numbers."""
    if _same(derived, published):
        return "identical"
    d, p = complex(sp.N(derived)), complex(sp.N(published))
    return f"differs: rel. diff. {latex.number(abs(d - p) / abs(p), 3)}"


def coefficient_table(rows: list[tuple[str, str, str, sp.Expr]], caption: str, notation: dict | None = None) -> Output:
    """Derived expressions against the paper's: each row ``(label, name, what, derived)``, the published
    side :func:`nanoptera.paper.printed` at ``(label, name)``, written in the derivation's symbols by
    ``notation`` (a substitution) where the paper prints it in others ("as derived" where it prints
    the same, so that the table fits the page)."""
    published = lambda lab, name: sp.sympify(paper.printed(lab, name)).subs(notation or {})
    shown = lambda d, p: "as derived" if latex.math(d) == latex.math(p) else f"${latex.math(p)}$"
    body = [[latex.escape(lab), what, f"${latex.math(d)}$", shown(d, p), _agreement(d, p)]
            for lab, what, d, p in ((lab, what, d, published(lab, name)) for lab, name, what, d in rows)]
    differ = [row[0] for row in body if row[-1] != "identical"]
    finding = (f"{len(body) - len(differ)} of {len(body)} derived coefficients are identical to the paper's printed ones"
               + (f"; differing: {', '.join(differ)}." if differ else "."))
    return Output(latex.table(["label", "quantity", "derived", "published", "agreement"], body, caption),
                  finding=finding)


def panels(rows: int, cols: int, sharey: bool = False):
    """A grid of panels in constrained layout, with room on the right for the figure's one legend."""
    fig, axes = layout.subplots(rows, cols, figsize=(3.2 * cols + 1.8, 2.6 * rows), squeeze=False, sharey=sharey,
                                layout="constrained")
    return fig, axes


def finish_panels(fig, axes, xlabel: str, ylabel: str) -> None:
    """Name every row's y axis and the bottom row's x axes; one legend for the figure
    (:func:`reports.layout.figure_legend`)."""
    for row in axes:
        row[0].set_ylabel(ylabel)
    for ax in axes[-1]:
        ax.set_xlabel(xlabel)
    for ax in axes.flat:  # a panel 3 inches wide holds 5 tick labels of 5 characters
        ax.xaxis.set_major_locator(MaxNLocator(5))
    layout.figure_legend(fig, axes.flat)


QUICK_RUN = {"t_max": 3200.0}  # quick runs are extended once at most; their steady flag says whether that sufficed


def plan_note(results: list[dict]) -> str:
    """How the runs of a figure were planned and how many reached their target (caption text); for
    unplanned runs, how many had not reached a steady tail."""
    if not results:
        return ""
    if results[0]["config"].get("target") is None:
        unsteady = sum(not r["steady"] for r in results)
        return f"{unsteady} of {len(results)} runs had not reached a steady tail." if unsteady else ""

    def span(key: str) -> str:
        lo, hi = min(r[key] for r in results), max(r[key] for r in results)
        return f"{lo:g}" if lo == hi else f"{lo:g}--{hi:g}"

    short = [r for r in results if r["resolved"] and not r["converged"]]
    n_conv = sum(r["converged"] for r in results)
    text = (f"Each run planned to a tail-amplitude error of {results[0]['config']['target']:g} "
            f"({results[0]['config']['integrator'].replace('_', ' ')}; domain {span('sites')} sites, {span('dt_per_period')} steps a period, run length "
            f"{span('t_run')}): {n_conv} of {len(results)} converged to it (the spectral fit within the target, "
            "and the site-by-site measurement agreeing with it to the target), "
            f"{sum(not r['resolved'] for r in results)} unresolved.")
    if short:
        text += (f" {len(short)} resolved {'run' if len(short) == 1 else 'runs'} did not reach the target "
                 f"(error {'estimate' if len(short) == 1 else 'estimates'} {spread([r['error'] for r in short])}")
        unconfirmed = [r for r in short if not r.get("measurements_agree")]
        if unconfirmed:
            text += (f"; in {len(unconfirmed)} the two measurements differ by "
                     f"{spread([r['measurements_difference'] for r in unconfirmed if r['measurements_difference'] is not None])}")
        text += ")."
    following = [r for r in results if r["converged"] and r["follows_speed"] and not r["steady"]]
    if following:
        text += (f" {len(following)} converged runs are not steady: their pulses slow as they radiate (tails "
                 f"{spread([r['amplitude_v'] for r in following])}) and each quarter of the run's tail follows "
                 f"the speed of the three before it ($\\ln A$ on a parabola in the speed) within "
                 f"{spread([r['follow_error'] for r in following])}; the tail is the one at the speed of its samples.")
    agreeing = [r["measurements_difference"] for r in results if r["converged"]]
    if agreeing:
        text += f" Converged runs: the two measurements differ by at most {latex.number(max(agreeing), 2)} (median {latex.number(float(np.median(agreeing)), 2)})."
    return text


def spread(values: list[float]) -> str:
    """``lo to hi`` of ``values``, one number where they are one."""
    if not values:
        return "-- (none resolved)"
    lo, hi = latex.number(min(values), 3), latex.number(max(values), 3)
    return lo if lo == hi else f"{lo} to {hi}"


SOLVER_AGREEMENT = 0.02  # the nanopteron solver against converged runs: within 2% (the runs' targets are 1%)


def solver_agreement(results: list[dict]) -> dict:
    """The nanopteron solver at each run's measured speed against the run (both resolved and the run
    converged): how many, their solver/simulation ratios, how many within ``SOLVER_AGREEMENT``, the
    runs the solver could not give (their error lines), and the solver's time per point."""
    both = [r for r in results if r["converged"] and r["solver_resolved"]]
    ratios = [r["solver_raw_amplitude_v"] / r["raw_amplitude_v"] for r in both]
    worst = max(both, key=lambda r: abs(r["solver_raw_amplitude_v"] / r["raw_amplitude_v"] - 1), default=None)
    walls = [r["solver_wall_s"] for r in results if r.get("solver_wall_s") is not None]
    return {"points": len(both), "ratios": ratios, "within": sum(abs(q - 1) <= SOLVER_AGREEMENT for q in ratios),
            "worst": worst, "failed": [r["solver_error"] for r in results if r["solver_error"]],
            "unresolved": sum(r["solver_error"] is None and not r["solver_resolved"] for r in results),
            "wall_s": float(np.median(walls)) if walls else None}


def agreement_sentence(what: str, a: dict) -> str:
    """The sentence of :func:`agreement_text` that says how far the solver and the runs agree."""
    if not a["points"]:
        return f"{what}: no run is both converged and resolved by the solver."
    dev = [abs(q - 1) for q in a["ratios"]]
    w = a["worst"]
    return (f"{what}: {a['points']} converged runs with the solver's tail resolved; solver / simulation "
            f"{min(a['ratios']):.4f} to {max(a['ratios']):.4f}, {a['within']} of {a['points']} within {100 * SOLVER_AGREEMENT:g}\\% (median deviation "
            f"{latex.number(float(np.median(dev)), 2)}; largest at $\\eta = {w['config']['eta']:.4g}$, "
            f"$\\epsilon = {w['config']['eps']:g}$"
            + (f", $\\delta = {w['config']['delta']:g}$" if w['config']['delta'] else "") + ", run error estimate "
            f"{latex.number(w['error'], 2)}).")


def agreement_text(what: str, a: dict) -> str:
    """One paragraph on :func:`solver_agreement` ``a`` over the runs ``what``."""
    text = agreement_sentence(what, a)
    if not a["points"]:
        return text
    if a["unresolved"]:
        text += f" {a['unresolved']} tails below the solver's floor (double, then long double)."
    if a["failed"]:
        text += f" The solver gave no wave at {len(a['failed'])} runs: {latex.escape(a['failed'][0])}."
    if a["wall_s"] is not None:
        text += f" Median solver time {a['wall_s']:.2f} s a point."
    return text


class PlainLogLabels(LogFormatterSciNotation):
    """A log axis's tick labels as plain decimals (``0.98``, ``1``, ``1.02``) between 1e-3 and 1e3, on
    the ticks matplotlib's own formatter labels (minor ones too where the axis spans less than a
    decade), instead of ``1.02x10^0``; outside that range its powers of ten."""

    def __call__(self, x: float, pos: int | None = None) -> str:
        label = super().__call__(x, pos)
        plain = np.format_float_positional(x, precision=3, unique=True, fractional=False, trim="-")
        return plain if label and 1e-3 <= abs(x) <= 1e3 else label


def validation_figure(groups: list[tuple[str, list[dict]]], formula: Callable[[dict], float], formula_name: str,
                      stem: str) -> Path:
    """Left: the solver over the run at every converged run the solver resolves (shaded:
    ``SOLVER_AGREEMENT``); right: ``formula(run)`` over the solver at every point it resolves; a
    series per ``(label, runs)`` group, one legend for the figure."""
    fig, axes = layout.subplots(1, 2, figsize=(11, 3.4), layout="constrained")
    for n, (label, rows) in enumerate(groups):
        style = dict(marker="os^v"[n % 4], ls="none", mfc="none", color=f"C{n}", label=label)
        both = [r for r in rows if r["converged"] and r["solver_resolved"]]
        axes[0].plot([r["config"]["eta"] for r in both],
                     [r["solver_raw_amplitude_v"] / r["raw_amplitude_v"] for r in both], **style)
        solved = [r for r in rows if r["solver_resolved"]]
        axes[1].semilogy([r["config"]["eta"] for r in solved],
                         [formula(r) / r["solver_raw_amplitude_v"] for r in solved], **style)
    for ax in axes:
        ax.set_xlabel(r"$\eta$")
        ax.xaxis.set_major_locator(MaxNLocator(5))  # a panel 5 inches wide holds 5 tick labels
    layout.figure_legend(fig, axes)
    axes[0].axhspan(1 - SOLVER_AGREEMENT, 1 + SOLVER_AGREEMENT, color="0.9")
    axes[0].set(ylabel="solver / simulation", title="exact tail: solver against converged runs")
    axes[1].axhline(1, color="k", lw=0.5)
    axes[1].yaxis.set_major_formatter(PlainLogLabels())
    axes[1].yaxis.set_minor_formatter(PlainLogLabels())
    axes[1].set(ylabel=f"{formula_name} / solver", title=f"{formula_name} against the exact tail")
    return save(fig, stem)
