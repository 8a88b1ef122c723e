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
from matplotlib.ticker import MaxNLocator

from .. import latex, layout
from ... import paper
from ..adapter import CHECK_KEYS, EXACT_VARIANTS
from ..sweep import Failure, Job, Pool, Search, SweepStats, combined, measure, search, sweep

BUILD = Path(os.environ.get("NANOPTERA_BUILD", "reports/build"))  # relative to the working directory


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
    """Write ``fig`` as PDF and PNG under ``BUILD``, once it passes the layout checks
    (:func:`reports.layout.check`: tick labels apart, legends off the data, every row's y axis named)."""
    layout.check(fig, stem)
    BUILD.mkdir(parents=True, exist_ok=True)
    for ext in ("pdf", "png"):
        fig.savefig(BUILD / f"{stem}.{ext}", dpi=150, bbox_inches="tight")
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
    """Name every row's y axis and the bottom row's x axes; one legend for the figure (:func:`figure_legend`)."""
    for row in axes:
        row[0].set_ylabel(ylabel)
    for ax in axes[-1]:
        ax.set_xlabel(xlabel)
    for ax in axes.flat:  # a panel 3 inches wide holds 5 tick labels of 5 characters
        ax.xaxis.set_major_locator(MaxNLocator(5))
    figure_legend(fig, axes.flat)


def figure_legend(fig, axes) -> None:
    """One legend for the figure, outside its panels (right, top), each label once though its series
    repeats across panels."""
    handles: dict[str, object] = {}
    for ax in axes:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="outside right upper", fontsize=7)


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
    figure_legend(fig, axes)
    axes[0].axhspan(1 - SOLVER_AGREEMENT, 1 + SOLVER_AGREEMENT, color="0.9")
    axes[0].set(ylabel="solver / simulation", title="exact tail: solver against converged runs")
    axes[1].axhline(1, color="k", lw=0.5)
    axes[1].set(ylabel=f"{formula_name} / solver", title="the formula against the exact tail")
    return save(fig, stem)


PREDICTION_TARGET = 0.10  # the exact-core prediction's target against the solver's tail (10%)
EXACT_ETA_MAX = 0.25  # the target holds for eta up to 0.25 (the asymptotics' small parameter)
# the predictions set beside the solver's tail, as the runs are joined with them (reports.adapter.EXACT_VARIANTS):
# label -> the run's key, the published formula at the measured speed first
EXACT_COLUMNS = {v.label: v.key for v in EXACT_VARIANTS}
EXACT_MEASURES = ("solver_raw_amplitude_v", "solver_resolved", "exact_errors", *EXACT_COLUMNS.values())


def exact_rows(results: list[dict], eta_max: float | None = EXACT_ETA_MAX) -> list[dict]:
    """The runs whose tail the solver resolved, at ``eta <= eta_max``."""
    return [r for r in results if r["solver_resolved"] and (eta_max is None or r["config"]["eta"] <= eta_max)]


def over_solver(rows: list[dict], key: str) -> list[float]:
    """``key``'s prediction over the solver's tail, where that prediction exists."""
    return [r[key] / r["solver_raw_amplitude_v"] for r in rows if r[key] is not None]


def prediction_row(label: str, ratios: list[float]) -> list[str]:
    """A table row: prediction / solver's range, median |ratio - 1|, and how many within the target."""
    dev = [abs(q - 1) for q in ratios]
    return [label, spread(ratios) if ratios else "-- (none given)", latex.number(float(np.median(dev)), 2) if dev else "--",
            f"{sum(d <= PREDICTION_TARGET for d in dev)} of {len(dev)}"]


def exact_core_table(groups: list[tuple[str, list[dict]]], formula: Callable[[dict], float], formula_name: str,
                     eta_max: float | None = EXACT_ETA_MAX) -> str:
    """What each correction buys: per group of runs (resolved by the solver, ``eta <= eta_max``)
    the published formula, the exact-core prediction with each combination of corrections, and the
    converged simulations, each over the solver's tail."""
    rows = []
    for label, runs in groups:
        chosen = exact_rows(runs, eta_max)
        rows.append([f"\\textit{{{label}}}", "", "", ""])
        rows.append(prediction_row(formula_name, [formula(r) / r["solver_raw_amplitude_v"] for r in chosen]))
        rows += [prediction_row(name, over_solver(chosen, key)) for name, key in EXACT_COLUMNS.items()]
        rows.append(prediction_row("converged simulation", [r["raw_amplitude_v"] / r["solver_raw_amplitude_v"]
                                                            for r in chosen if r["converged"]]))
    where = "" if eta_max is None else f" with $\\eta \\le {eta_max:g}$"
    cap = (f"Predictions over the solver's exact tail at every point it resolves{where}: "
           "range, median deviation, and how many are within "
           f"{100 * PREDICTION_TARGET:g}\\%. Each row adds one correction to the one above: the exact $\\eta = 0$ "
           "solitary wave solved directly, at the wave's own speed; at the mass-loaded speed (the $\\eta = 0$ wave "
           "as wide as the finite-$\\eta$ one); the residue's transform at the crossing of $\\omega = c q$ with the "
           "optical branch; the core from the outer expansion of the light response in $\\eta^2$, truncated where "
           "its orders stop converging (where the chain has one; else as the row above); the heavy particles' "
           "recoil in the light particles' local wavenumber; their response's solutions integrated (Numerov's "
           "method) instead of Liouville-Green's; the recoil in the response's amplitude as well (the adjoint "
           "equation's solutions, the amplitude across the recoil's shifts, the residue by the light mode's symbol: "
           "$c / (c - v_g)$); the response driven by the light equation's residual on the outer core instead of the "
           "heavy motion alone, so that the outer offset's own recoil is not counted twice (these four where the "
           "light particles are kept; else as the row above). A prediction "
           "that does not exist at a point (the $\\eta = 0$ core at a speed below its sound speed, or an outer "
           "expansion whose orders still change the tail by 3\\%) is left out of its row.")
    return latex.table(["prediction", "/ solver", "median $|\\cdot - 1|$", f"within {100 * PREDICTION_TARGET:g}\\%"],
                       rows, cap, "lrrr")


def misses_text(groups: list[tuple[str, list[dict]]], eta_max: float | None = EXACT_ETA_MAX) -> str:
    """Where the corrected prediction misses the target, in numbers: how many points, how far, and
    the solver's tails there against those where it holds (the misses' tails are the large ones)."""
    text = []
    for label, runs in groups:
        chosen = [r for r in exact_rows(runs, eta_max) if r["exact_amplitude_v"] is not None]
        miss = [r for r in chosen if abs(r["exact_amplitude_v"] / r["solver_raw_amplitude_v"] - 1) > PREDICTION_TARGET]
        hit = [r for r in chosen if r not in miss]
        if not chosen:
            text.append(f"{label}: no point resolved by the solver.")
            continue
        if not miss:
            text.append(f"{label}: the corrected prediction is within {100 * PREDICTION_TARGET:g}\\% at all {len(chosen)} points.")
            continue
        text.append(f"{label}: {len(miss)} of {len(chosen)} points miss {100 * PREDICTION_TARGET:g}\\%, by a factor "
                    f"{spread([r['exact_amplitude_v'] / r['solver_raw_amplitude_v'] for r in miss])}; their solver tails are "
                    f"{spread([r['solver_raw_amplitude_v'] for r in miss])}, against "
                    f"{spread([r['solver_raw_amplitude_v'] for r in hit])} where it holds, and their $\\eta$ "
                    f"{spread([r['config']['eta'] for r in miss])}.")
    return " ".join(text)


def exact_core_figure(groups: list[tuple[str, list[dict]]], stem: str) -> Path:
    """The corrected prediction over the solver's tail against eta (every point the solver resolves,
    shaded: the target), and the same with the corrections taken off one by one."""
    fig, axes = layout.subplots(1, 3, figsize=(12, 3.4), layout="constrained")  # own scales: per cent vs decades
    panels_ = (("exact_amplitude_v", "every correction"), ("exact_matched_wavenumber", "without the outer expansion"),
               ("exact_loaded_speed", "nor the matched wavenumber"))
    for ax, (key, title) in zip(axes, panels_):
        for n, (label, runs) in enumerate(groups):
            rows = [r for r in exact_rows(runs, None) if r[key] is not None]
            ax.semilogy([r["config"]["eta"] for r in rows], over_solver(rows, key),
                        marker="os^v"[n % 4], ls="none", mfc="none", color=f"C{n}", label=label)
        ax.axhspan(1 - PREDICTION_TARGET, 1 + PREDICTION_TARGET, color="0.85")
        ax.axvline(EXACT_ETA_MAX, color="k", ls=":", lw=0.8)
        ax.set(title=title, xlabel=r"$\eta$")
        ax.xaxis.set_major_locator(MaxNLocator(5))
    axes[0].set_ylabel("prediction / solver")
    figure_legend(fig, axes)
    return save(fig, stem)


STRUCTURE_CAPTION = (
    "The $\\eta = 0$ core's nearest complex singularities (upper half plane), at the mass-loaded speed of "
    "the wave at the $\\eta$ given, by two methods: the nearest pole of the AAA rational "
    "approximant of the strain sampled on the real line (scipy.interpolate.AAA), with its relative spread under "
    "resampling (every 2nd and 3rd sample) and halving the domain, stable below $10^{-3}$; and the decay of the "
    "displacement's spectrum, $|\\hat U(\\kappa)| \\sim C \\kappa^{p} e^{-d \\kappa}$ (a simple pole: $p = 0$), "
    "fitted between a $10^{-3}$ fall from its low-wavenumber value and $10^{3}$ above the long-double round-off "
    "plateau.")


def structure_jobs(configs: list) -> list[Job]:
    """The analytic structure of the eta = 0 core (``Chain.core_structure``) at each configuration: a job each."""
    return [Job("structure", cfg) for cfg in configs]


def structure_table(chain, configs: list, structures: list[dict], caption: str) -> str:
    """The analytic structure of the eta = 0 core at each configuration (``structures``: the results of
    :func:`structure_jobs`): a paragraph of what both cores show, then their table: the KdV and the
    exact core's nearest AAA pole (and its spread under resampling), and the distance and power of
    their spectra's decay."""
    rows, found = [], {"kdv": [], "exact": []}
    for cfg, s in zip(configs, structures):
        for name in found:
            found[name].append(s[name])
        where = f"${cfg.alpha:g}, {cfg.delta:g}, {cfg.eps:g}, {cfg.eta:g}" + (f", {cfg.k:g}$" if chain.alpha is None else "$")
        for name in ("kdv", "exact"):
            c = s[name]
            pole = complex(*c["aaa_pole"])
            rows.append([where if name == "kdv" else "", "KdV" if name == "kdv" else "exact",
                         f"${pole.real:.4f} + {pole.imag:.4f}\\,i$", latex.number(c["aaa_spread"], 2),
                         "yes" if c["aaa_stable"] else "no", f"{c['distance']:.4f}", f"{c['power']:.2f}",
                         latex.number(c["fit_residual"], 2)])
    summary = " ".join(
        f"{label}: AAA stable at {sum(c['aaa_stable'] for c in found[name])} of {len(configs)} (spread "
        f"{spread([c['aaa_spread'] for c in found[name]])}), decay power {spread([c['power'] for c in found[name]])}, "
        f"fit rms {spread([c['fit_residual'] for c in found[name]])}."
        for name, label in (("kdv", "KdV core (simple poles: power 0)"), ("exact", "Exact core")))
    wave = "$\\alpha, \\delta, \\epsilon, \\eta" + (", k$" if chain.alpha is None else "$")
    return summary + "\n\n" + latex.table([wave, "core", "AAA pole", "spread", "stable", "decay distance",
                                             "power", "fit rms"], rows, caption, "llrrrrrr")


def late_order_figure(terms: dict, stem: str) -> Path:
    """The outer expansion's late-order terms over the simple-pole factorial-over-power form at the
    KdV pole (``Chain.late_order_terms``), against the order, for the KdV and the exact core."""
    fig, ax = layout.subplots(figsize=(6.5, 3.2), layout="constrained")
    for n, (name, label) in enumerate((("kdv", "KdV core"), ("exact", "exact core"))):
        ax.semilogy(terms["orders"], np.abs(terms[name]), marker="os"[n], mfc="none", color=f"C{n}", label=label)
    ax.set(xlabel="order $j$", ylabel="term / simple-pole form")
    ax.xaxis.set_major_locator(MaxNLocator(6, integer=True))
    figure_legend(fig, [ax])
    return save(fig, stem)
