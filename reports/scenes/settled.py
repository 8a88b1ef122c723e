"""Which wave a launch settles into, in every model's part: the speed and tail predicted from the
launch's energy (numerics.settled) against the converged runs of the part's tail figure.
"""
from __future__ import annotations

from typing import Callable

from nanoptera.derive.models import SHIPPED

from .. import latex
from ..registry import chain
from ..sweep import Job
from .base import Output, scene
from .diatomic import diatomic_jobs
from .models import MODELS, tail_jobs
from .woodpile import WOODPILE_GRIDS, woodpile_jobs

# each part's tail-figure runs, whose launches are predicted (the same jobs: their runs are shared)
FIGURE_JOBS: dict[str, Callable[[bool], list[Job]]] = {
    "woodpile": lambda quick: [j for g in WOODPILE_GRIDS for j in woodpile_jobs(g, quick)],
    "diatomic": diatomic_jobs,
    **{name: (lambda quick, name=name: tail_jobs(name, quick)) for name in MODELS}}
assert set(FIGURE_JOBS) == set(SHIPPED), "every model's part has its settled scene"
GREEK = frozenset({"alpha", "beta", "gamma", "delta", "eps", "kappa", "lambda", "mu", "sigma"})
MEASURES = ("speed", "speed_stderr", "converged", "raw_amplitude_v", "settled_speed", "settled_launch_speed",
            "settled_raw_amplitude_v", "settled_resolved", "settled_error")


def settled_jobs(name: str, quick: bool) -> list[Job]:
    """The part's figure runs at its first contact exponent and precompression (every eps, eta and
    spring): the launches whose settling is predicted, a few dozen at most."""
    jobs = FIGURE_JOBS[name](quick)
    first = (jobs[0].cfg.alpha, jobs[0].cfg.delta)
    return [j for j in jobs if (j.cfg.alpha, j.cfg.delta) == first]


def launch_label(config: dict) -> str:
    """A launch family in LaTeX: eps and the wave's parameters but eta (a generated law's by name)."""
    cfg = chain(config["chain"]).reconfigured(config)
    given = {"eps": cfg.eps} | {n: v for n, v in chain(cfg.chain).wave_values(cfg).items() if n != "eta"}
    symbol = lambda n: ("\\epsilon" if n == "eps" else "\\" + n) if n in GREEK else latex.escape(n)
    return ", ".join(f"${symbol(n)} = {v:g}$" for n, v in given.items())


def settled_rows(results: list[dict]) -> list[list[str]]:
    """A row per launch family (:func:`launch_label`): its converged runs with a settled prediction, the
    largest predicted-minus-measured speed over the speed's drop from the launch, and the range of
    the predicted tail over the run's (where both are resolved)."""
    groups: dict[str, list[dict]] = {}
    for r in results:
        if r["converged"] and r["settled_error"] is None:
            groups.setdefault(launch_label(r["config"]), []).append(r)
    rows = []
    for label, runs in groups.items():
        over = [(r["settled_speed"] - r["speed"]) / (r["settled_launch_speed"] - r["speed"]) for r in runs]
        tails = [r["settled_raw_amplitude_v"] / r["raw_amplitude_v"] for r in runs
                 if r["settled_resolved"] and r["raw_amplitude_v"]]
        etas = [r["config"]["eta"] for r in runs]
        rows.append([label,
                     f"{len(runs)}", f"{min(etas):.3g} to {max(etas):.3g}",
                     latex.number(min(over), 2), latex.number(max(over), 2),
                     f"{min(tails):.3f} to {max(tails):.3f}" if tails else "--"])
    return rows


def settled_text(results: list[dict]) -> str:
    """How far the prediction is from the runs, over every launch (:func:`settled_finding`); the
    launches it gave no wave for."""
    runs = [r for r in results if r["converged"] and r["settled_error"] is None]
    failed = [r["settled_error"] for r in results if r["settled_error"] is not None]
    if not runs:
        return settled_finding(results) + (f" {latex.escape(failed[0])}." if failed else "")
    text = ("A pulse launched from the long-wave profile at $\\epsilon$ sheds radiation and settles into a slower "
            "travelling wave. The lattice conserves its energy, and the radiation's share is quadratic in its "
            "amplitude, so the settled wave is predicted, without simulating, as the solver's wave that holds the "
            "launch's energy; the radiated energy it neglects makes it an upper bound on the speed. "
            + settled_finding(results))
    if failed:
        text += f" The prediction gave no wave at {len(failed)} launches: {latex.escape(failed[0])}."
    return text


def settled_finding(results: list[dict]) -> str:
    """How many converged runs settle at or below the predicted speed, and the largest difference."""
    runs = [r for r in results if r["converged"] and r["settled_error"] is None]
    if not runs:
        return "No converged run has a settled prediction."
    below = sum(r["speed"] <= r["settled_speed"] + 3 * r["speed_stderr"] for r in runs)
    worst = max(abs(r["settled_speed"] - r["speed"]) for r in runs)
    return (f"Of {len(runs)} converged runs, {below} settle at or below the speed predicted from the launch's "
            f"energy (within three standard errors of the measured speed); the largest difference is "
            f"{latex.number(worst, 2)} in the speed.")


def _register(name: str) -> None:
    @scene(f"{name}-settled", "model", name, f"the wave a {name} launch settles into: predicted from its energy vs runs",
           jobs=lambda quick: settled_jobs(name, quick), measures=MEASURES)
    def settled(quick: bool, results: list[dict]) -> Output:
        header = ["launch", "runs", "$\\eta$", "min $\\Delta c/D$", "max $\\Delta c/D$", "tail pred./run"]
        table = latex.table(header, settled_rows(results),
                            "The settled wave predicted from the launch's energy against converged runs, a row per "
                            "launch family: $\\Delta c$ is the predicted speed less the measured, $D$ the launch's "
                            "speed $c_\\epsilon$ less the measured; the last column is the solver's tail at the "
                            "predicted speed over the run's.", "lrrrrr")
        facts = {"runs": sum(r["converged"] and r["settled_error"] is None for r in results)}
        return Output("\\section{Which wave a launch settles into}\n" + settled_text(results) + "\n\n" + table,
                      [], facts, settled_finding(results))


for _name in SHIPPED:
    _register(_name)
