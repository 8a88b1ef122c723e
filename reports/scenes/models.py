"""The scenes of every shipped model with no adapter of its own (reports.modelchain), one report part
a model: its derivation's steps (derive.derivation), and its tail against eta: converged runs, the
nanopteron solver at each run's measured speed and the exact-core prediction at the same speed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nanoptera.derive.models import SHIPPED

from .. import latex
from ..registry import CHAINS, FIGURE_RUN, chain
from ..sweep import Job
from .base import (QUICK_RUN, SOLVER_AGREEMENT, Output, agreement_sentence, agreement_text, scene, solver_agreement,
                   validation_figure)
from .exact import PREDICTION_TARGET, floor_text, still_falling_text


@dataclass(frozen=True)
class TailSweep:
    """Where a model's tail is run: at ``eps``, over ``[eta_min, eta_max]`` (``points`` etas, two in the
    quick version); the range keeps the tail above the double round-off floor of a run (a tail of
    ~1e-13 still converges to 1% at eps = 1/2) and the mass ratio eta^2 at most 0.16, where the light
    masses are light."""

    eps: float
    eta_min: float
    eta_max: float
    points: int = 8


SWEEPS = {"fput-diatomic": TailSweep(0.5, 0.2, 0.4), "toda-diatomic": TailSweep(0.5, 0.2, 0.4),
          "toda-woodpile": TailSweep(0.4, 0.175, 0.35)}  # at eta = 0.15 the resonator's run's floor, ~1e-11, is the tail's
# where the period-two models' anti-resonances are sought: the tails scene's eps and eta range, swept at
# 12 etas (5 quick), each sign change halved 4 times (none quick), as the diatomic chain's (e:ortho)
ZERO_POINTS, ZERO_REFINE = {True: 5, False: 12}, {True: 0, False: 4}
ZERO_AGREEMENT = 0.002  # a zero by simulation and by the solver within 0.002 in eta: the tolerance
MEASURES = ("amplitude_v", "raw_amplitude_v", "converged", "measurements_agree", "error", "speed", "solver_raw_amplitude_v",
            "solver_resolved", "solver_ratio", "solver_error", "solver_wall_s", "exact_amplitude_v", "exact_errors")
MODELS = tuple(name for name in SHIPPED if name not in CHAINS)
assert set(SWEEPS) == set(MODELS), "every model's part has its sweep"


def tail_jobs(name: str, quick: bool) -> list[Job]:
    """The model's planned runs to 1% (the figures' runs, registry.FIGURE_RUN) across its sweep."""
    sw, ch = SWEEPS[name], chain(name)
    etas = np.linspace(sw.eta_min, sw.eta_max, 2 if quick else sw.points)
    return [Job("measure", ch.config(eps=sw.eps, eta=float(h), **FIGURE_RUN | (QUICK_RUN if quick else {})))
            for h in etas]


def exact_text(rows: list[dict]) -> str:
    """How the exact-core prediction (every correction) compares with the solver's tail."""
    both = [r for r in rows if r["solver_resolved"] and r["exact_amplitude_v"] is not None]
    if not both:
        return "The exact-core prediction gives no number at these runs' speeds."
    ratios = [r["exact_amplitude_v"] / r["solver_raw_amplitude_v"] for r in both]
    within = sum(abs(q - 1) <= PREDICTION_TARGET for q in ratios)
    missing = [r for r in rows if r["exact_amplitude_v"] is None]
    text = (f"Exact-core prediction / solver at the measured speeds: {min(ratios):.4f} to {max(ratios):.4f}, "
            f"{within} of {len(both)} within {100 * PREDICTION_TARGET:g}\\%.")
    if missing:
        reason = next(iter((missing[0]["exact_errors"] or {}).values()), "")
        text += f" No prediction at {len(missing)} runs: {latex.escape(reason)}."
    return text + still_falling_text(both) + floor_text(both)


def over_solver(r: dict, key: str) -> str:
    """``r[key]`` over the solver's tail, or -- where either is missing."""
    if r.get(key) is None or not r["solver_resolved"]:
        return "--"
    return latex.number(r[key] / r["solver_raw_amplitude_v"], 4)


def formula_text(rows: list[dict], label: str) -> str:
    """How the formula on the KdV leading order compares with the solver's tail."""
    both = [r for r in rows if r["solver_resolved"] and r.get("predicted_measured")]
    if not both:
        return ""
    ratios = [r["predicted_measured"] / r["solver_raw_amplitude_v"] for r in both]
    return (f"The formula ({latex.escape(label)}, on the KdV leading order at the measured eps and speed) over the "
            f"solver: {min(ratios):.3g} to {max(ratios):.3g} at {len(both)} runs. It is the far field of the "
            "leading order's singularities, the limit of small eps; where the exact core's nearest singularity "
            "lies elsewhere the ratio changes as $\\exp(-(\\mathrm{Re}\\,\\chi_{\\mathrm{formula}} - "
            "\\mathrm{Re}\\,\\chi_{\\mathrm{exact}})/\\eta)$.")


def no_formula_text(why: str) -> str:
    """Why the section has no published-style formula to hold against the solver: ``why``, what stops
    the far field on the KdV leading order (``ModelChain.formula_absence``)."""
    return f"No published-style formula on the KdV leading order: {latex.escape(why)}."


def tail_table(rows: list[dict], name: str, formula: str | None) -> str:
    """Each run's tail, the solver's over it, the exact core's (and the formula's, ``formula`` its
    equation label) over the solver's."""
    body = [[f"{r['config']['eta']:.4g}", f"{r['speed']:.5f}", latex.number(r["raw_amplitude_v"], 4),
             latex.number(r["solver_ratio"], 5) if r["solver_ratio"] is not None else "--",
             over_solver(r, "exact_amplitude_v"), *([over_solver(r, "predicted_measured")] if formula else []),
             "yes" if r["converged"] and r["measurements_agree"] else "no"] for r in rows]
    header = [r"$\eta$", "speed", "tail (run)", "solver / run", "exact core / solver",
              *(["formula / solver"] if formula else []), "converged"]
    what = "the exact core's" + (f" and the formula's ({latex.escape(formula)}, at the measured eps and speed)"
                                 if formula else "")
    return latex.table(header, body, f"{latex.escape(name)}: each run's tail, the solver's, {what} at its measured speed.")


def zero_jobs(name: str, quick: bool) -> list[Job]:
    """The zero search's first sweep (reports.antiresonance.eta_grid), declared as the scene's runs so
    that the report computes them ahead on the pool and the search reads them back."""
    from ..antiresonance import eta_grid

    sw, ch = SWEEPS[name], chain(name)
    return [Job("measure", ch.config(eps=sw.eps, eta=float(h), **FIGURE_RUN | (QUICK_RUN if quick else {})))
            for h in eta_grid(sw.eta_min, sw.eta_max, ZERO_POINTS[quick])]


def zero_search(name: str, quick: bool):
    """The simulations' sign changes of the model's tail across its sweep, refined by bisection, with the
    solver's zero between each bracket's ends (reports.antiresonance)."""
    from ..antiresonance import numerical_antiresonances
    from ..sweep import gather

    sw = SWEEPS[name]  # one search, at the sweep's eps (a list of one, as a search scene's results are)
    return gather([numerical_antiresonances(chain(name), {"eps": sw.eps}, sw.eta_min, sw.eta_max, ZERO_POINTS[quick],
                                            ZERO_REFINE[quick], FIGURE_RUN | (QUICK_RUN if quick else {}))])


def condition_zeros(name: str) -> list[float] | None:
    """The formula's zeros across the sweep at its eps (e:ortho at c_eps); None where the model has no
    formula, or its tail no zeros."""
    ch, sw = chain(name), SWEEPS[name]
    if ch.formula is None:
        return None
    law = {p.name: p.default for p in ch.wave.model.parameters}
    return ch.predicted_antiresonances(law, sw.eps, sw.eta_min, sw.eta_max)


def zero_table(name: str, found: dict) -> tuple[str, dict]:
    """The zeros by simulation (bracket midpoint +- half width), by the solver in each bracket and,
    where the model has a formula, its orthogonality condition's nearest zero."""
    roots, condition = found["roots"], condition_zeros(name)
    rows, within = [], 0
    for z in roots:
        solver = z["solver_eta"]
        close = solver is not None and abs(solver - z["eta"]) <= max(ZERO_AGREEMENT, z["uncertainty"])
        within += close
        nearest = min(condition, key=lambda e: abs(e - z["eta"])) if condition else None
        rows.append([f"{z['eta']:.4f}", f"{z['uncertainty']:.4f}", "--" if solver is None else f"{solver:.4f}",
                     "--" if solver is None else f"{abs(solver - z['eta']):.4f}",
                     *([] if condition is None else ["--" if nearest is None else f"{nearest:.4f}"])])
    caption = (f"{latex.escape(name)}: the tail's zeros in $\\eta$ at $\\epsilon = {SWEEPS[name].eps:g}$, by simulation "
               "(a sign change between converged runs, bisected) and by the solver at the bracket ends' measured speeds"
               + ("; the nearest zero of the formula's orthogonality condition (e:ortho, at $c_\\epsilon$)."
                  if condition is not None else "."))
    text = (f"{len(roots)} zeros found by simulation between $\\eta = {SWEEPS[name].eta_min:g}$ and "
            f"${SWEEPS[name].eta_max:g}$; the solver's within {ZERO_AGREEMENT:g} (or the bracket) at {within}.")
    if condition is not None:
        text += (" The formula's orthogonality condition (on the KdV leading order, at $c_\\epsilon$) has its zeros at "
                 "$\\eta = " + ", ".join(f"{e:.4f}" for e in condition) + "$.")
    elif chain(name).formula is None:
        text += " " + no_formula_text(chain(name).formula_absence)
    header = [r"$\eta$ (runs)", r"$\pm$", r"$\eta$ (solver)", "difference", *([] if condition is None else ["condition"])]
    table = latex.table(header, rows, caption) if rows else ""
    return text + "\n\n" + table, {"zeros": len(roots), "within": within}


def _register(name: str) -> None:
    title = chain(name).title
    if chain(name).wave.model.family.interfering:  # the family's, known before its functions are generated
        @scene(f"{name}-antiresonances", "model", name, f"the {name} tail's zeros in eta, by simulation and by the solver",
               jobs=lambda quick: zero_jobs(name, quick), measures=("roots", "phase_axis", "sweep"),
               search=lambda quick: zero_search(name, quick))
        def zeros(quick: bool, found: list[dict]) -> Output:
            text, facts = zero_table(name, found[0])
            return Output("\\section{Anti-resonances}\n" + text, [], facts, text.split("\n\n")[0])

    @scene(f"{name}-derivation", "model", name, f"every shared step of the {name} derivation, printed by SymPy")
    def derivation(quick: bool, results: list[dict]) -> Output:
        from nanoptera.derive.numeric import printed_derivation

        intro = (f"{latex.escape(title)}: {latex.escape(chain(name).wave.model.reference)}. The steps every chain of "
                 "its family shares, generated from its lattice equations; the singularities' types are found.")
        return Output(f"\\section{{Derivation}}\n{intro}\n" + latex.equations(printed_derivation(name),
                                                                             name.replace("-", "")))

    @scene(f"{name}-tails", "model", name, f"the {name} tail against eta: runs, solver, exact core",
           jobs=lambda quick: tail_jobs(name, quick), measures=MEASURES)
    def tails(quick: bool, results: list[dict]) -> Output:
        sw = SWEEPS[name]
        text = agreement_text(f"Runs at $\\epsilon = {sw.eps:g}$", solver_agreement(results))
        path = validation_figure([(name, results)], lambda r: r["exact_amplitude_v"] or np.nan, "exact core",
                                 f"{name}_tails")
        cap = (f"{latex.escape(name)}: left, the solver's tail at each converged run's measured speed over the run's "
               f"(shaded: $\\pm {100 * SOLVER_AGREEMENT:g}\\%$); right, the exact-core prediction over the solver's.")
        formula = chain(name).formula
        label = None if formula is None else formula.label
        body = ("\\section{The tail against $\\eta$}\n" + text + "\n\n" + exact_text(results) + "\n\n"
                + (formula_text(results, label) if label else no_formula_text(chain(name).formula_absence)) + "\n\n"
                + latex.figure(path, cap) + tail_table(results, name, label))
        finding = agreement_sentence(f"Runs at $\\epsilon = {sw.eps:g}$", solver_agreement(results)) + " " + exact_text(results)
        return Output(body, [path], {"points": len(results)}, finding)


for _name in MODELS:
    _register(_name)
