"""Scenes: each one figure, table, set of equations or check of the report.

A :class:`Scene` declares what it needs -- the chain whose derivation it uses (a woodpile scene
never triggers the diatomic derivation), the simulations (``jobs(quick)``, run by
:func:`reports.sweep.sweep`, so a scene whose runs are cached runs none), the keys of each run's
result it reads (``measures``) -- and a ``draw(quick, results)`` that writes its files under
``reports/build/`` and returns its LaTeX fragment. ``quick`` gives a small representative version.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402

from nanoptera.numerics.simulate import SimulationConfig  # noqa: E402

from . import latex  # noqa: E402
from .measurement import FIGURE_TARGET, PLANNED_START  # noqa: E402
from .sweep import Job, Pool, SweepStats, sweep  # noqa: E402

BUILD = Path(os.environ.get("NANOPTERA_BUILD", "reports/build"))  # relative to the working directory


@dataclass(frozen=True)
class Output:
    """What a scene produced: its LaTeX fragment, its files and the numbers it quotes (``facts``)."""

    latex: str
    files: list[Path] = field(default_factory=list)
    facts: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Scene:
    """A declaration: ``label`` is the paper's label of what it re-derives, ``chain`` the part of the
    report and the only derivation it uses."""

    name: str
    label: str
    chain: str
    summary: str
    draw: Callable[[bool, list[dict]], Output]
    jobs: Callable[[bool], list[Job]] = lambda quick: []
    measures: tuple[str, ...] = ()

    def line(self) -> str:
        runs = f"{len(self.jobs(True))}/{len(self.jobs(False))} runs" if self.measures else "no runs"
        return f"{self.name:28s} {self.label:14s} {self.chain:9s} {runs:14s} {self.summary}"


SCENES: dict[str, Scene] = {}


def scene(name: str, label: str, chain: str, summary: str, jobs: Callable[[bool], list[Job]] | None = None,
          measures: tuple[str, ...] = ()):
    """Register ``draw`` as the scene ``name``."""
    def deco(draw):
        SCENES[name] = Scene(name, label, chain, summary, draw, jobs or (lambda quick: []), measures)
        return draw
    return deco


@dataclass(frozen=True)
class SceneRun:
    scene: Scene
    output: Output
    stats: SweepStats
    wall_s: float


def build(name: str, quick: bool, pool: Pool, progress: bool = True) -> SceneRun:
    """Run a scene's simulations (cached ones are read back) and draw it; writes
    ``reports/build/scenes/NAME.tex`` with its fragment."""
    if name not in SCENES:
        raise KeyError(name)
    sc = SCENES[name]
    start = time.perf_counter()
    results, stats = sweep(sc.jobs(quick), pool, desc=name, progress=progress)
    out = sc.draw(quick, results)
    frag = BUILD / "scenes" / f"{name}.tex"
    frag.parent.mkdir(parents=True, exist_ok=True)
    frag.write_text(out.latex)
    return SceneRun(sc, Output(out.latex, out.files + [frag], out.facts), stats, time.perf_counter() - start)


def _save(fig, stem: str) -> Path:
    BUILD.mkdir(parents=True, exist_ok=True)
    for ext in ("pdf", "png"):
        fig.savefig(BUILD / f"{stem}.{ext}", dpi=150, bbox_inches="tight")
    plt.close(fig)
    return BUILD / f"{stem}.pdf"


def _same(a: sp.Expr, b: sp.Expr) -> bool:
    return sp.simplify(sp.powsimp(sp.expand(a - b), force=True)) == 0


def _agreement(derived: sp.Expr, published: sp.Expr) -> str:
    """``identical`` when SymPy proves it, else the relative difference of the numbers."""
    if _same(derived, published):
        return "identical"
    d, p = complex(sp.N(derived)), complex(sp.N(published))
    return f"differs: rel. diff. {latex.number(abs(d - p) / abs(p), 3)}"


def _coefficient_table(rows: list[tuple[str, str, sp.Expr, sp.Expr]], caption: str) -> Output:
    body = [[latex.escape(lab), what, f"${latex.math(d)}$", f"${latex.math(p)}$", _agreement(d, p)]
            for lab, what, d, p in rows]
    return Output(latex.table(["label", "quantity", "derived", "published", "agreement"], body, caption))


def _panels(rows: int, cols: int, sharey: bool = False):
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False, sharey=sharey)
    return fig, axes


# --------------------------------------------------------------------------------------- woodpile

@scene("woodpile-derivation", "s:woodpile", "woodpile", "every step of the woodpile derivation, printed by SymPy")
def woodpile_derivation(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive.woodpile import derive
    return Output("\\section{Derivation}\n" + latex.equations(derive().steps(), "wd"))


@scene("woodpile-coefficients", "1:u0--e:woodpile_sn", "woodpile", "table: derived vs published woodpile coefficients")
def woodpile_coefficients(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive.models import alpha, c, delta, eps, eta, k, xi
    from nanoptera.derive.woodpile import derive
    d = derive()
    up = next(s for s in d.singularities if s.label == "xi_0+")
    rows = [  # published: typed from the paper, with its label
        ("1:u0", "$u_0 = v_0$", d.leading.u0, -delta * eps / (alpha - 1) * sp.tanh(eps * xi)),
        ("1:u00", r"$c_\epsilon$", d.leading.c_eps,
         sp.sqrt(alpha) * delta ** ((alpha - 1) / 2) * (1 + eps**2 / 6)),
        ("1:u0loc", r"$\xi_{0+}$", up.location, sp.I * sp.pi / (2 * eps)),
        ("1:u0loc", "residue of $v_0$", up.residue, -delta / (alpha - 1)),
        ("2:singulant", r"$\chi$", d.singulant, sp.I * sp.sqrt(k) * (xi - sp.I * sp.pi / (2 * eps)) / c),
        ("1:Lambda", r"$\Lambda$", d.inner.Lambda, -sp.I * delta * sp.sqrt(k) / ((alpha - 1) * c)),
        ("e:woodpile_sn", "amplitude", d.amplitude, 2 * delta * sp.pi * sp.sqrt(k) / ((alpha - 1) * eta * c)
         * sp.exp(-sp.pi * sp.sqrt(k) / (2 * c * eps * eta))),
    ]
    out = _coefficient_table(rows, "Woodpile: derived and published coefficients.")
    return Output("\\section{Coefficients}\n" + out.latex)


def _timeseries_job(quick: bool) -> list[Job]:
    cfg = SimulationConfig(1.5, 5.0, 0.3, 0.4, t_final=300.0 if quick else 400.0, sample_dt=0.05)
    return [Job("timeseries", cfg, probe=60)]


@scene("woodpile-timeseries", "f:numerics", "woodpile",
       "relative displacement of one light particle (alpha=1.5, eta=0.4, delta=5, eps=0.3)",
       _timeseries_job, ("times", "signal"))
def woodpile_timeseries(quick: bool, results: list[dict]) -> Output:
    r = results[0]
    t, r2, e = np.array(r["times"]), np.array(r["signal"]), r["config"]["eps"]
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(10, 3.4))
    ax.plot(t, r2, lw=0.8)
    ax.set(xlabel="$t$", ylabel=f"$r_2({r['probe']}, t)$", title=r"$\alpha=1.5,\ \eta=0.4,\ \delta=5,\ \epsilon=0.3$")
    after = t > t[np.argmin(r2)] + 20 / e / r["config"]["delta"] ** 0.25  # a few pulse widths later
    zoom.plot(t[after], r2[after], lw=0.6)
    zoom.set(xlabel="$t$", title="after the pulse (ringing and tail)")
    path = _save(fig, "woodpile_timeseries")
    cap = (f"(f:numerics) Relative displacement $r_2$ of the light particle {r['probe']} cells ahead of the "
           "initial pulse; right: after the pulse has passed.")
    return Output("\\section{A single particle}\n" + latex.figure(path, cap), [path])


@dataclass(frozen=True)
class WoodpileGrid:
    """A version of F:Woodpile: resonator spring ``k``; ``above`` keeps only the eta for which the
    resonance sqrt(k)/eta lies above the acoustic band edge."""

    name: str
    k: float
    above: bool
    quick_eps: tuple[float, ...]
    quick_points: int


WOODPILE_FULL = {"alpha": (1.5, 2.0, 2.5), "delta": (5.0, 7.5, 10.0, 15.0), "eps": (0.2, 0.25, 0.3)}
EXPONENT_WINDOW = (6.0, 22.0)  # Re(chi)/eta of the runs: tail above the noise floor, eta still small
# quick: where the earlier panels were resolved and steady (Re(chi)/eta 12-20: tails 1e-8..1e-4)
QUICK_EXPONENT_WINDOW = (12.0, 20.0)
EDGE_MARGIN = 1.1  # above the band: sqrt(k)/eta >= 1.1 x band edge
FULL_POINTS = 8
QUICK_RUN = {"t_max": 3200.0}  # quick runs are extended once at most; their steady flag says whether that sufficed
PLANNED = PLANNED_START | {"target": FIGURE_TARGET}  # every figure's run is planned (reports.measurement)
WOODPILE_GRIDS = (WoodpileGrid("k1", 1.0, False, (0.2, 0.3), 3),
                  # k = 4: the above-band eta window then lies in the range of the k = 1 one
                  WoodpileGrid("above", 4.0, True, (0.3,), 2))


@lru_cache(maxsize=1)
def _frozen_band_edge() -> Callable:
    """Top of the acoustic branch with the resonators frozen: its eta -> 0 limit at q = pi (SymPy)."""
    from nanoptera.derive.dispersion import dispersion_branches, q
    from nanoptera.derive.models import alpha, delta, eta, k, woodpile
    top = sp.limit(dispersion_branches(woodpile())[0].subs(q, sp.pi), eta, 0)
    return sp.lambdify((alpha, delta, k), sp.sqrt(top), "numpy")


def band_edge(alpha: float, delta: float, k: float) -> float:
    """Acoustic band edge of the woodpile with frozen resonators (eta -> 0)."""
    return float(_frozen_band_edge()(alpha, delta, k))


def eta_window(alpha: float, delta: float, eps: float, grid: WoodpileGrid, quick: bool = False) -> tuple[float, float]:
    """eta with ``Re(chi)/eta`` in ``EXPONENT_WINDOW`` (``QUICK_EXPONENT_WINDOW``; the generated
    exponent is proportional to 1/eta), cut at ``sqrt(k)/eta = EDGE_MARGIN x band edge`` for the
    above-band grid."""
    from nanoptera.derive.woodpile import numeric
    f = numeric()
    c = float(f.c_eps(alpha, delta, eps))
    per_eta = float(f.exponent(eps, 1.0, grid.k, c))
    window = QUICK_EXPONENT_WINDOW if quick else EXPONENT_WINDOW
    lo, hi = per_eta / window[1], per_eta / window[0]
    if grid.above:
        hi = min(hi, np.sqrt(grid.k) / (EDGE_MARGIN * band_edge(alpha, delta, grid.k)))
    return lo, hi


def _woodpile_params(grid: WoodpileGrid, quick: bool) -> dict:
    return {"alpha": (1.5,), "delta": (10.0,), "eps": grid.quick_eps} if quick else WOODPILE_FULL


def woodpile_jobs(grid: WoodpileGrid, quick: bool) -> list[Job]:
    p = _woodpile_params(grid, quick)
    extra = PLANNED | (QUICK_RUN if quick else {})
    jobs = []
    for a in p["alpha"]:
        for d in p["delta"]:
            for e in p["eps"]:
                lo, hi = eta_window(a, d, e, grid, quick)
                for h in np.linspace(lo, hi, grid.quick_points if quick else FULL_POINTS) if lo < hi else []:
                    jobs.append(Job("measure", SimulationConfig(a, d, e, float(h), grid.k, **extra)))
    return jobs


WOODPILE_MEASURES = ("amplitude_v", "resolved", "converged", "error", "sites", "noise_floor", "ratio_nominal",
                     "ratio_measured", "amplitude_v_sites", "measurements_difference", "measurements_agree",
                     "wavenumber", "wavenumber_formula", "wavenumber_optical")


def _by_panel(results: list[dict]) -> dict[tuple[float, float], list[dict]]:
    out: dict[tuple[float, float], list[dict]] = {}
    for r in results:
        out.setdefault((r["config"]["alpha"], r["config"]["delta"]), []).append(r)
    return out


def _grid_caption(grid: WoodpileGrid) -> str:
    where = "above the acoustic band edge" if grid.above else "mostly inside the acoustic band"
    return f"$k = {grid.k:g}$, resonance $\\sqrt{{k}}/\\eta$ {where}"


def _draw_woodpile(grid: WoodpileGrid, ratios: bool, quick: bool, results: list[dict]) -> Output:
    from . import woodpile
    p = _woodpile_params(grid, quick)
    fig, axes = _panels(len(p["alpha"]), len(p["delta"]))
    panels = _by_panel(results)
    for i, a in enumerate(p["alpha"]):
        for j, d in enumerate(p["delta"]):
            ax = axes[i, j]
            for n, e in enumerate(p["eps"]):
                col, rows = f"C{n}", [r for r in panels.get((a, d), []) if r["config"]["eps"] == e]
                ok = [r for r in rows if r["resolved"]]
                x = lambda rs: [r["config"]["eta"] for r in rs]
                if ratios:
                    ax.semilogy(x(ok), [r["ratio_nominal"] for r in ok], "o-", color=col, label=fr"$\epsilon={e}$")
                    ax.semilogy(x(ok), [r["ratio_measured"] for r in ok], "s--", mfc="none", color=col)
                    continue
                lo, hi = eta_window(a, d, e, grid, quick)
                if lo < hi:
                    fine = np.linspace(lo, hi, 100)
                    ax.semilogy(fine, [woodpile.predict(a, d, e, h, grid.k)["amplitude"] for h in fine], color=col,
                                label=fr"$\epsilon={e}$")
                bad = [r for r in rows if not r["resolved"]]
                ax.semilogy(x(ok), [r["amplitude_v"] for r in ok], "o", color=col)
                ax.semilogy(x(bad), [r["noise_floor"] for r in bad], "v", mfc="none", color=col)
            ax.axvline(np.sqrt(grid.k) / band_edge(a, d, grid.k), color="k", ls=":", lw=0.8)
            if ratios:
                ax.axhline(1, color="k", lw=0.5)
            ax.set_title(fr"$\alpha={a},\ \delta={d}$", fontsize=8)
            ax.tick_params(labelsize=7)
    axes[0, 0].legend(fontsize=6)
    for ax in axes[-1]:
        ax.set_xlabel(r"$\eta$")
    axes[0, 0].set_ylabel("formula / simulation" if ratios else "tail amplitude of $v$")
    path = _save(fig, f"woodpile_{'ratios' if ratios else 'amplitude'}_{grid.name}")
    if ratios:
        cap = (f"(F:Woodpile, ratios) Formula (e:woodpile\\_sn) over measured tail, {_grid_caption(grid)}; "
               "filled: at nominal $c_\\epsilon$, open: at the measured speed and $\\epsilon$. Dotted: "
               "$\\sqrt{k}/\\eta$ at the band edge.")
    else:
        cap = (f"(F:Woodpile) Tail amplitude of $v$, {_grid_caption(grid)}: lines, the asymptotic "
               "prediction (e:woodpile\\_sn); filled, resolved measurements; open triangles, unresolved runs "
               "(at the noise floor). Dotted: $\\sqrt{k}/\\eta$ at the band edge.")
    return Output(latex.figure(path, cap + " " + _plan_note(results)), [path])


def _plan_note(results: list[dict]) -> str:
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
        text += f" {len(short)} resolved runs did not reach the target (error estimates {_spread([r['error'] for r in short])}"
        unconfirmed = [r for r in short if not r.get("measurements_agree")]
        if unconfirmed:
            text += (f"; in {len(unconfirmed)} the two measurements differ by "
                     f"{_spread([r['measurements_difference'] for r in unconfirmed if r['measurements_difference'] is not None])}")
        text += ")."
    agreeing = [r["measurements_difference"] for r in results if r["converged"]]
    if agreeing:
        text += f" Converged runs: the two measurements differ by at most {latex.number(max(agreeing), 2)} (median {latex.number(float(np.median(agreeing)), 2)})."
    return text


for _g in WOODPILE_GRIDS:
    for _ratios in (False, True):
        scene(f"woodpile-{'ratios' if _ratios else 'amplitude'}-{_g.name}", "F:Woodpile", "woodpile",
              f"{'formula/simulation ratios' if _ratios else 'tail amplitude'} over the F:Woodpile grid, "
              f"k={_g.k:g}{' (resonance above the band edge)' if _g.above else ''}",
              lambda quick, g=_g: woodpile_jobs(g, quick), WOODPILE_MEASURES,
              )(lambda quick, results, g=_g, r=_ratios: _draw_woodpile(g, r, quick, results))


def _spread(values: list[float]) -> str:
    return f"{latex.number(min(values), 3)} to {latex.number(max(values), 3)}" if values else "-- (none resolved)"


@scene("woodpile-discrepancies", "e:woodpile_sn", "woodpile",
       "measured vs formula at k=1: ratio range, tail wavenumber vs sqrt(k)/(c eta) and the optical crossing",
       lambda quick: woodpile_jobs(WOODPILE_GRIDS[0], quick), WOODPILE_MEASURES)
def woodpile_discrepancies(quick: bool, results: list[dict]) -> Output:
    ok = [r for r in results if r["converged"]]
    ratios = [r["ratio_nominal"] for r in ok]
    rel = lambda r, key: abs(r["wavenumber"] - r[key]) / r[key]
    q_formula = [rel(r, "wavenumber_formula") for r in ok]
    q_optical = [rel(r, "wavenumber_optical") for r in ok]
    text = (
        "\\section{Discrepancies with the paper}\n"
        "\\paragraph{The woodpile amplitude (e:woodpile\\_sn) overpredicts the converged tail.} "
        f"Over the {len(ok)} runs at $k = 1$ of this build converged to their target, formula / simulation ranges "
        f"from {_spread(ratios)}. The paper's F:Woodpile shows agreement; it does not state $k$, and at "
        "$k = 1$ the resonance $\\sqrt{k}/\\eta$ lies inside the acoustic band for most of its grid, so its "
        "claims can only refer to a $k$ that puts the resonance above the band edge (second version of the "
        "figure).\n\n"
        "\\paragraph{The tail sits at the optical-branch crossing, not at $\\sqrt{k}/(c\\eta)$.} Relative distance "
        f"of the measured tail wavenumber from the formula's $\\sqrt{{k}}/(c\\eta)$: {_spread(q_formula)}; from "
        f"the crossing of $\\omega = c q$ with the optical branch: {_spread(q_optical)}. The formula is exactly "
        "the tail of one light oscillator driven by the prescribed leading order; the difference is the "
        "lattice's back-reaction.\n")
    return Output(text, facts={"ratio_range": [min(ratios), max(ratios)] if ratios else None})


# --------------------------------------------------------------------------------------- diatomic

@scene("diatomic-derivation", "s:diatomic", "diatomic", "every step of the diatomic derivation and its far field")
def diatomic_derivation(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive.diatomic import derive
    d = derive()
    return Output("\\section{Derivation}\n" + latex.equations(d.steps() + d.far_field_steps(), "dd"))


PAPER_LAMBDA = sp.Float("38.41")  # (e:Lambda), as printed
PAPER_LAMBDA_RATIO = sp.I  # Lambda_1+ / Lambda_1- (app:local1), as printed


@scene("diatomic-coefficients", "e:leading--e:diatomicamp", "diatomic",
       "table: derived vs published diatomic coefficients, Lambda, Lambda_1+/Lambda_1-, phase")
def diatomic_coefficients(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive import inner
    from nanoptera.derive.diatomic import Lam, R, derive, far_field, interference_offset
    from nanoptera.derive.models import c, delta, eps, eta, xi
    d, ff = derive(), far_field()
    s = d.singularity("xi_1-")
    lam = sp.Float(str(inner.diatomic_lambda().value), 15)
    Lam1m = Lam * delta ** sp.Rational(3, 2) / c**2
    rows = [
        ("e:leading", "$u_0$", d.leading.u0, -4 * delta * eps * sp.tanh(eps * xi / 2)),
        ("e:leading", r"$c_\epsilon$", d.leading.c_eps,
         delta ** sp.Rational(1, 4) * sp.sqrt(3) + delta ** sp.Rational(1, 4) * eps**2 / (2 * sp.sqrt(3))),
        ("e:xi", r"$\xi_{1-}$", s.location, sp.I * sp.pi / eps - 1),
        ("e:v0sing", "residue of $v_0$", s.residue, -4 * delta),
        ("e:v_outer", r"$\beta_2$", d.beta2, sp.Rational(3, 2)),
        ("e:Lambda", r"$\Lambda_{1-} c^2/\delta^{3/2}$", lam, PAPER_LAMBDA),
        ("app:local1", r"$\Lambda_{1+}/\Lambda_{1-}$", ff.lambda_ratio, PAPER_LAMBDA_RATIO),
        ("e:diatomic_oscillation", "interference phase", ff.offset, interference_offset(PAPER_LAMBDA_RATIO)),
        ("e:diatomicamp", "envelope", ff.envelope, 4 * sp.pi * sp.sqrt(c) * Lam1m
         / (3 ** sp.Rational(1, 4) * delta ** sp.Rational(1, 8) * eta ** sp.Rational(3, 2)) * sp.exp(-R / eta)),
    ]
    return Output("\\section{Coefficients}\n" + _coefficient_table(rows, "Diatomic chain: derived and published "
                                                                   "coefficients.").latex)


@scene("diatomic-singularities", "f:singularity", "diatomic",
       "singularities of v_0 nearest the real axis, zeros of chi'^4 (delta=5, eps=0.5)")
def diatomic_singularities(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive import singulant
    from nanoptera.derive.diatomic import derive as derive_diatomic
    from nanoptera.derive.models import eps as eps_sym
    e = 0.5
    zeros, _ = singulant.quartic_zeros_and_poles(singulant.derive_singulant().quartic, e)
    fig, ax = plt.subplots(figsize=(5, 4))
    for s in derive_diatomic().singularities:
        z = complex(s.location.subs(eps_sym, e))
        ax.plot(z.real, z.imag, "kx", ms=9)
        ax.annotate(s.label.replace("xi_", r"$\xi_{") + "}$", (z.real, z.imag), xytext=(6, 6), textcoords="offset points")
    for z in zeros:
        ax.plot([z.real, -z.real], [z.imag, z.imag], "o", mfc="none", color="C1")
    ax.plot([], [], "o", mfc="none", color="C1", label=r"zeros of $\chi'^4$ (branch points)")
    ax.axhline(0, color="k", lw=0.6)
    ax.set(xlabel=r"Re $\xi$", ylabel=r"Im $\xi$", title=r"poles of $v_0$ (e:xi), $\epsilon = 0.5$")
    ax.legend(fontsize=7, loc="center right")
    path = _save(fig, "diatomic_singularities")
    cap = "(f:singularity) Poles of $v_0$ (e:xi) nearest the real axis and zeros of $\\chi'^4$, $\\epsilon = 0.5$."
    return Output("\\section{Singularities and singulant}\n" + latex.figure(path, cap, r"0.55\textwidth"), [path])


@scene("diatomic-contour", "f:contour", "diatomic",
       "the contour for chi_{1-} and Re/Im chi on the real axis (delta=5, eps=0.5)")
def diatomic_contour(quick: bool, results: list[dict]) -> Output:
    import mpmath
    from nanoptera.derive import singulant
    from nanoptera.derive.diatomic import profiles as derived_profiles
    d_, e = 5.0, 0.5
    c = float(derived_profiles().c_eps(d_, e))
    start, x_end = mpmath.mpc(-1, np.pi / e), -6.0
    verts = singulant.vertical_contour(start, x_end)
    xs = np.linspace(-15, 15, 13 if quick else 61)
    chis = [complex(singulant.singulant("xi_1-", x, d_, e, c)) for x in xs]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 3.6))
    ax.plot([float(v.real) for v in verts], [float(v.imag) for v in verts], "k-", lw=2.5)
    ax.plot(-1, np.pi / e, "kx", ms=10)
    ax.annotate(r"$\xi_{1-}$", (-1, np.pi / e), xytext=(6, -12), textcoords="offset points")
    ax.text(-0.9, np.pi / (2 * e), r"$\mathcal{C}_1$")
    ax.text(x_end / 2, 0.15, r"$\mathcal{C}_2$")
    ax.axhline(0, color="k", lw=0.5)
    ax.set(xlabel=r"Re $s$", ylabel=r"Im $s$", title="contour of e:chiint")
    bx.plot(xs, [z.real for z in chis], "o-", label=r"Re $\chi_{1-}$")
    bx.plot(xs, [z.imag for z in chis], "s-", label=r"Im $\chi_{1-}$")
    bx.set(xlabel=r"real $\xi$", title=r"Re $\chi$ constant on the real axis")
    bx.legend(fontsize=8)
    path = _save(fig, "diatomic_contour")
    cap = ("(f:contour) Left: the integration contour of e:chiint from $\\xi_{1-}$; right: $\\chi_{1-}$ on the "
           "real axis, $\\delta = 5$, $\\epsilon = 0.5$.")
    return Output(latex.figure(path, cap), [path])


@scene("diatomic-lambda", "f:Lambda", "diatomic",
       "partial values of Lambda_1- c^2/delta^(3/2) against j, Richardson limit, paper's 38.41")
def diatomic_lambda(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive import inner
    est = inner.diatomic_lambda()
    parts = inner.diatomic_partial_lambdas(inner.diatomic_inner(), 150 if quick else 400, dps=40)
    j = np.arange(1, len(parts) + 1)
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.plot(j, [float(p) for p in parts], ".", ms=3, label=r"$\Lambda_{\rm approx} c^2/\delta^{3/2}$ (e:Lambda)")
    ax.axhline(float(est.value), color="k", ls="--", label=f"Richardson limit {float(est.value):.10f}")
    ax.axhline(float(PAPER_LAMBDA), color="C3", ls=":", label=f"paper: {float(PAPER_LAMBDA)}")
    ax.set(xlabel="$j$", ylim=(float(est.value) - 0.1, float(est.value) + 0.3),
           title="convergence of the inner-problem constant")
    ax.legend(fontsize=7)
    path = _save(fig, "diatomic_lambda")
    cap = "(f:Lambda) Partial values of e:Lambda against $j$, their Richardson limit and the printed value."
    return Output("\\section{The inner problem}\n" + latex.figure(path, cap, r"0.6\textwidth"), [path])


DIATOMIC_FULL = {"delta": (3.0, 5.0, 10.0, 15.0), "eps": (0.4, 0.5, 0.6), "eta": (0.17, 0.45, 15)}
DIATOMIC_QUICK = {"delta": (5.0,), "eps": (0.5,), "eta": (0.28, 0.36, 4)}  # brackets the paper's eta ~ 0.32
ANTI_DELTA = 5.0


def _diatomic_params(quick: bool) -> tuple[dict, dict]:
    """Grid and run settings (planned, as the woodpile's); numerical_antiresonances gets the same
    settings, so its sweep hits the cache."""
    return (DIATOMIC_QUICK, PLANNED | QUICK_RUN) if quick else (DIATOMIC_FULL, PLANNED)


def diatomic_etas(quick: bool) -> np.ndarray:
    """The sweep's eta, evenly spaced in 1/eta as the anti-resonance search spaces them (one cache)."""
    from .antiresonance import eta_grid
    return eta_grid(*_diatomic_params(quick)[0]["eta"])


def diatomic_jobs(quick: bool, deltas: tuple[float, ...] | None = None) -> list[Job]:
    from .diatomic import config
    grid, base = _diatomic_params(quick)
    return [Job("measure", config(d, e, float(h), **base))
            for d in deltas or grid["delta"] for e in grid["eps"] for h in diatomic_etas(quick)]


DIATOMIC_MEASURES = ("amplitude_v", "signed_amplitude", "raw_amplitude_v", "noise_floor", "resolved", "steady",
                     "converged", "error", "sites", "eps_measured", "predicted_amplitude", "amplitude_v_sites",
                     "measurements_difference", "measurements_agree")


def _draw_diatomic(ratios: bool, quick: bool, results: list[dict]) -> Output:
    from . import diatomic
    grid = _diatomic_params(quick)[0]
    etas = diatomic_etas(quick)
    fig, axes = _panels(len(grid["eps"]), len(grid["delta"]))
    for i, e in enumerate(grid["eps"]):
        for j, d in enumerate(grid["delta"]):
            ax = axes[i, j]
            rows = [r for r in results if r["config"]["eps"] == e and r["config"]["delta"] == d]
            ok = [r for r in rows if r["amplitude_v"] is not None]
            x = [r["config"]["eta"] for r in ok]
            if ratios:
                ax.semilogy(x, [abs(r["predicted_amplitude"]) / r["amplitude_v"] for r in ok], "o-", label="nominal")
                ax.semilogy(x, [abs(diatomic.predict(d, r["eps_measured"], r["config"]["eta"])["amplitude"])
                                / r["amplitude_v"] for r in ok], "s--", mfc="none", label=r"measured $\epsilon$")
                ax.axhline(1, color="k", lw=0.5)
            else:
                fine = np.linspace(etas.min(), etas.max(), 400)
                preds = [diatomic.predict(d, e, h) for h in fine]
                ax.semilogy(fine, [abs(p["amplitude"]) for p in preds], "C0", label="derived phase")
                ax.semilogy(fine, [abs(p["amplitude_paper_phase"]) for p in preds], "C1:", lw=0.8, label="paper's phase")
                bad = [r for r in rows if r["amplitude_v"] is None]
                ax.semilogy(x, [r["amplitude_v"] for r in ok], "ko", ms=4, label="measured")
                ax.semilogy([r["config"]["eta"] for r in bad], [max(r["noise_floor"], r["raw_amplitude_v"]) for r in bad],
                            "kv", mfc="none", ms=4, label="unresolved")
            for h in diatomic.predicted_antiresonances(d, e, etas.min(), etas.max())["derived"]:
                ax.axvline(h, color="C0", lw=0.5, ls="--")
            ax.set_title(fr"$\delta={d},\ \epsilon={e}$", fontsize=8)
            ax.tick_params(labelsize=7)
    axes[0, 0].legend(fontsize=6)
    for ax in axes[-1]:
        ax.set_xlabel(r"$\eta$")
    path = _save(fig, f"diatomic_{'ratios' if ratios else 'amplitude'}")
    if ratios:
        cap = ("(F:Diatomic, ratios) $|$e:diatomicamp$|$ over the measured tail: at nominal $\\epsilon$ (filled) and "
               "at the $\\epsilon$ measured from the pulse (open); the ratio diverges at the predicted "
               "anti-resonances (dashed).")
    else:
        cap = ("(F:Diatomic) Tail amplitude of $v$: solid, e:diatomicamp with the derived phase $-\\pi/4$; dotted, "
               "with the paper's $+\\pi/4$; dots, runs converged to their target; open triangles, unresolved "
               "or unconverged runs (at their floor or raw amplitude); dashed, derived anti-resonances.")
    return Output(latex.figure(path, cap + " " + _plan_note(results)), [path])


for _ratios in (False, True):
    scene(f"diatomic-{'ratios' if _ratios else 'amplitude'}", "F:Diatomic", "diatomic",
          f"{'formula/simulation ratios' if _ratios else 'tail amplitude with interference'} over the F:Diatomic grid",
          diatomic_jobs, DIATOMIC_MEASURES)(lambda quick, results, r=_ratios: _draw_diatomic(r, quick, results))

PAPER_ANTIRESONANCES = (0.32, 0.25, 0.22, 0.19)  # observed in each panel of F:Diatomic (text below it)


def _etas(values: list[float]) -> str:
    return ", ".join(f"{v:.3f}" for v in values) or "--"


@scene("diatomic-antiresonances", "e:ortho", "diatomic",
       "predicted (derived and paper's phase) vs measured anti-resonant eta at delta=5",
       lambda quick: diatomic_jobs(quick, (ANTI_DELTA,)), ("signed_amplitude",))
def diatomic_antiresonances(quick: bool, results: list[dict]) -> Output:
    from . import antiresonance, diatomic
    grid, base = _diatomic_params(quick)
    lo, hi, n = grid["eta"]
    rows, found_by_eps = [], {}
    for e in grid["eps"]:
        pred = diatomic.predicted_antiresonances(ANTI_DELTA, e, lo, hi)
        found = antiresonance.numerical_antiresonances(ANTI_DELTA, e, lo, hi, n, 0 if quick else 4, base,
                                                       progress=False)
        found_by_eps[e] = [r["eta"] for r in found["roots"]]
        rows.append([f"${e}$", _etas(pred["derived"]), _etas(pred["paper_e_ortho0"]),
                     "; ".join(_root(r) for r in found["roots"]) or "none found"])
    cap = (f"Anti-resonant $\\eta$ in $[{lo}, {hi}]$ at $\\delta = {ANTI_DELTA:g}$: zeros of the derived bracket "
           "(phase $-\\pi/4$), of e:ortho0 (the paper's $+\\pi/4$), and sign changes of the measured tail "
           "(bracket midpoint $\\pm$ half width; in brackets the larger noise floor of the bracket's two ends and "
           "their larger time-step error estimate; L: an end run with the state in long double). The paper "
           f"observes $\\eta \\approx {_etas(list(PAPER_ANTIRESONANCES))}$ in every panel of F:Diatomic and says "
           "e:ortho captures every second one. " + _root_pattern(found_by_eps))
    return Output("\\section{Anti-resonances}\n" + latex.table(
        [r"$\epsilon$", "derived", "paper's e:ortho0", "measured"], rows, cap),
        facts={"roots": {str(e): v for e, v in found_by_eps.items()}})


def _root(root: dict) -> str:
    """A measured zero: its eta and uncertainty, the floor and time-step error at its bracket's ends."""
    ends = root["ends"]
    floor = max(e["noise_floor"] for e in ends)
    dt_error = max((e["dt_error"] for e in ends if e["dt_error"] is not None), default=None)
    long = "L" if any(e["precision"] == "longdouble" for e in ends) else ""
    dt = "" if dt_error is None else f", {latex.number(dt_error, 1)}"
    return f"${root['eta']:.4f} \\pm {root['uncertainty']:.4f}$ ({latex.number(floor, 1)}{dt}{long})"


def _root_pattern(found: dict[float, list[float]]) -> str:
    """What the measured zeros show, computed: their spacing in 1/eta, and how far each moves with eps."""
    gaps = [g for roots in found.values() for g in -np.diff(1.0 / np.array(sorted(roots)))]
    if not gaps:
        return ""
    text = (f"Consecutive measured zeros are {min(gaps):.2f} to {max(gaps):.2f} apart in $1/\\eta$ "
            f"(mean {np.mean(gaps):.2f}; e:ortho's zeros, of either phase, are $2\\pi/\\Theta$ apart).")
    reference = max(found.values(), key=len)
    shifts = [min(abs(h - r) for r in reference) for roots in found.values() for h in roots if roots is not reference]
    if shifts:
        text += (f" Matched to the nearest zero of the $\\epsilon$ with the most, a zero moves by at most "
                 f"{max(shifts):.4f} in $\\eta$ across $\\epsilon$.")
    return text


@scene("diatomic-discrepancies", "e:Lambda, e:ortho", "diatomic",
       "Lambda 38.389 vs 38.41, Lambda_1+ = -i Lambda_1-, e:ortho imaginary, inner series as |xibar| -> oo")
def diatomic_discrepancies(quick: bool, results: list[dict]) -> Output:
    import mpmath
    from nanoptera.derive import inner, singulant
    from nanoptera.derive.diatomic import far_field, profiles
    from nanoptera.derive.models import c, delta
    lam = inner.diatomic_lambda()
    crossing = next(j for j, p in enumerate(lam.partials, 1) if float(p) < float(PAPER_LAMBDA))
    ff = far_field()
    d_, e_ = 5.0, 0.5
    gap = complex(singulant.singulant("xi_1-", 0.0, d_, e_) - singulant.singulant("xi_1+", 0.0, d_, e_))
    coeffs = inner.diatomic_inner().coefficients
    vals = {delta: d_, c: float(profiles().c_eps(d_, e_))}
    term = lambda j, xb: abs(complex(sp.N(coeffs[j].subs(vals)))) * abs(xb) ** -(1.5 * (j + 1) + 1)
    last = len(coeffs) - 1
    text = (
        "\\section{Discrepancies with the paper}\n"
        f"\\paragraph{{$\\Lambda_{{1-}} c^2/\\delta^{{3/2}} = {mpmath.nstr(lam.value, 12)}$, not {float(PAPER_LAMBDA):g}.}} "
        f"Richardson extrapolation of {lam.terms} partial values of e:Lambda (error estimate "
        f"{latex.number(float(lam.error_estimate), 2)}). The partial values decrease to the limit and first fall "
        f"below the printed {float(PAPER_LAMBDA):g} at $j = {crossing}$: the printed value is a partial value near "
        f"$j = {crossing}$, not the limit.\n\n"
        f"\\paragraph{{$\\Lambda_{{1+}} = {latex.math(ff.lambda_ratio)}\\,\\Lambda_{{1-}}$ (paper: "
        f"${latex.math(PAPER_LAMBDA_RATIO)}\\,\\Lambda_{{1-}}$).}} The inner problem at $\\xi_{{1+}}$, on the "
        "branch continued from the real axis, gives the coefficients $a_j^+ = i^j a_j^-$ and the ratio above, so the "
        f"interference phase is ${latex.math(ff.offset)}$: e:ortho0's $+\\pi/4$ picks the other half of the "
        "anti-resonances (table above). With either phase the condition's zeros are evenly spaced in $1/\\eta$ by "
        f"$2\\pi/\\Theta = {2 * np.pi / gap.imag:.3f}$; the measured sign changes in the table above test both "
        "the phase and that spacing.\n\n"
        "\\paragraph{The right side of e:ortho as printed is imaginary.} $\\chi_{1-} - \\chi_{1+}$ on the real "
        f"axis ($\\delta = {d_:g}$, $\\epsilon = {e_}$) is ${gap.real:.1e} {gap.imag:+.6f}\\,i$: the printed "
        "$(\\sqrt3 i/c)\\int_{\\xi_{1-}}^{\\xi_{1+}}$ equals $i\\Theta$ and needs a factor $-i$ to equal "
        "$\\Theta$.\n\n"
        "\\paragraph{The inner series (e:v\\_inner) holds as $|\\bar\\xi| \\to \\infty$, not $\\bar\\xi \\to 0$.} "
        f"Term {last + 1} over term 1 at $|\\bar\\xi| = 100$: {latex.number(term(last, 100) / term(0, 100), 2)}; "
        f"at $|\\bar\\xi| = 0.01$: {latex.number(term(last, 0.01) / term(0, 0.01), 2)}.\n")
    return Output(text, facts={"lambda": float(lam.value), "crossing": crossing})
