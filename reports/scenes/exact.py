"""What the exact-core scenes share: the prediction's rows and tables against the solver, the misses
explained, the figure of its variants, and the core's structure (its nearest singularity by AAA and
by the spectrum's decay) with the late-order terms' figure."""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
from matplotlib.ticker import MaxNLocator

from .. import latex, layout
from ..adapter import EXACT_VARIANTS
from ..sweep import Job
from .base import save, spread

PREDICTION_TARGET = 0.10  # the exact-core prediction's target against the solver's tail (10%)
EXACT_ETA_MAX = 0.25  # the target holds for eta up to 0.25 (the asymptotics' small parameter)
# the predictions set beside the solver's tail, as the runs are joined with them (reports.adapter.EXACT_VARIANTS):
# label -> the run's key, the published formula at the measured speed first
EXACT_COLUMNS = {v.label: v.key for v in EXACT_VARIANTS}
EXACT_MEASURES = ("solver_raw_amplitude_v", "solver_resolved", "exact_errors", "exact_truncation_error",
                  "exact_still_falling", "exact_round_off_floor", *EXACT_COLUMNS.values())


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
    """Where the corrected prediction misses the target, in numbers: how many points, how far, the
    solver's tails there against those where it holds (the misses' tails are the large ones), and
    at how many the prediction's own truncation error reaches back within the target (there the
    miss is not resolved by the outer expansion's orders), where the orders ended still falling
    (:func:`still_falling_text`), and the predictions' round-off floors (:func:`floor_text`)."""
    text = []
    for label, runs in groups:
        chosen = [r for r in exact_rows(runs, eta_max) if r["exact_amplitude_v"] is not None]
        miss = [r for r in chosen if abs(r["exact_amplitude_v"] / r["solver_raw_amplitude_v"] - 1) > PREDICTION_TARGET]
        hit = [r for r in chosen if r not in miss]
        if not chosen:
            text.append(f"{label}: no point resolved by the solver.")
            continue
        if not miss:
            text.append(f"{label}: the corrected prediction is within {100 * PREDICTION_TARGET:g}\\% at all "
                        f"{len(chosen)} points." + still_falling_text(chosen) + floor_text(chosen))
            continue
        text.append(f"{label}: {len(miss)} of {len(chosen)} points miss {100 * PREDICTION_TARGET:g}\\%, by a factor "
                    f"{spread([r['exact_amplitude_v'] / r['solver_raw_amplitude_v'] for r in miss])}; their solver tails are "
                    f"{spread([r['solver_raw_amplitude_v'] for r in miss])}, against "
                    f"{spread([r['solver_raw_amplitude_v'] for r in hit])} where it holds, and their $\\eta$ "
                    f"{spread([r['config']['eta'] for r in miss])}." + _within_truncation(miss)
                    + still_falling_text(chosen) + floor_text(chosen))
    return " ".join(text)


def floor_text(rows: list[dict]) -> str:
    """The corrected predictions' round-off floors (``exact_round_off_floor``) over their tails, and
    over their truncation errors: where the floor is the larger, it is the prediction's error."""
    floored = [r for r in rows if r.get("exact_round_off_floor") is not None and r["exact_amplitude_v"]]
    if not floored:
        return ""
    over = [r for r in floored if r["exact_truncation_error"] is not None
            and r["exact_round_off_floor"] > r["exact_truncation_error"]]
    text = (f" Their round-off floors (the core's round-off at Newton's tolerance) are "
            f"{spread([r['exact_round_off_floor'] / r['exact_amplitude_v'] for r in floored])} of the tails")
    return text + (f"; at {len(over)} of {len(floored)} the floor is larger than the truncation error." if over
                   else ", below their truncation errors.")


def still_falling_text(rows: list[dict]) -> str:
    """How many of the corrected predictions ``rows`` end where the outer expansion's orders still
    fall (``exact_still_falling``, the last change over the one before): there the truncation error
    is the last change, a lower bound on what the orders left out, their geometric remainder
    ``r / (1 - r)`` times it."""
    ratios = [r["exact_still_falling"] for r in rows if r.get("exact_still_falling") is not None]
    if not ratios:
        return ""
    rest = [q / (1 - q) for q in ratios if q < 1]
    which = ("this prediction" if len(rows) == 1 else f"all {len(rows)} predictions" if len(ratios) == len(rows)
             else f"{len(ratios)} of these {len(rows)} predictions")
    return (f" At {which} the outer expansion's orders end (where Newton's method cannot solve the next on the "
            f"solver's grid, or at the last order tried) while their changes still fall, the last {spread(ratios)} "
            f"times the one before: their truncation error is the last change, and the orders left out may add "
            + (f"{spread(rest)} times it." if rest else "more than it."))


def _within_truncation(miss: list[dict]) -> str:
    """How many misses lie within their prediction's truncation error of the target, and that error."""
    near = [(r, r["exact_truncation_error"]) for r in miss if r["exact_truncation_error"] is not None
            and abs(r["exact_amplitude_v"] / r["solver_raw_amplitude_v"] - 1)
            - r["exact_truncation_error"] / r["solver_raw_amplitude_v"] <= PREDICTION_TARGET]
    if not near:
        return ""
    return (f" At {len(near)} of them the outer expansion's last orders move the prediction by "
            f"{spread([100 * e / r['exact_amplitude_v'] for r, e in near])}\\% of itself, enough to reach "
            f"back within {100 * PREDICTION_TARGET:g}\\%: the miss is within the prediction's own error.")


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
    layout.figure_legend(fig, axes)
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
    layout.figure_legend(fig, [ax])
    return save(fig, stem)
