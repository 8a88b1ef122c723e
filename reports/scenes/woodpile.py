"""The woodpile chain's scenes (s:woodpile): its derivation, coefficients, a single particle, F:Woodpile."""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import latex
from ..layout import subplots
from ..registry import FIGURE_RUN, WOODPILE
from ..sweep import Job
from .base import (QUICK_RUN, SOLVER_AGREEMENT, agreement_sentence, agreement_text, coefficient_table, finish_panels,
                   Output, panels, plan_note, save, scene, solver_agreement, spread, validation_figure)
from .exact import (EXACT_MEASURES, STRUCTURE_CAPTION, exact_core_figure, exact_core_table, late_order_figure,
                    misses_text, structure_jobs, structure_table)


@scene("woodpile-derivation", "s:woodpile", "woodpile", "every step of the woodpile derivation, printed by SymPy")
def woodpile_derivation(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive.numeric import printed_derivation
    return Output("\\section{Derivation}\n" + latex.equations(printed_derivation("woodpile"), "wd"))


@scene("woodpile-coefficients", "1:u0--e:woodpile_sn", "woodpile", "table: derived vs published woodpile coefficients")
def woodpile_coefficients(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive.woodpile import derive
    d = derive()
    up = next(s for s in d.singularities if s.label == "xi_0+")

    rows = [
        ("1:u0", "u0", "$u_0 = v_0$", d.leading.u0),
        ("1:u00", "c_eps", r"$c_\epsilon$", d.leading.c_eps),
        ("1:u0loc", "xi_0+", r"$\xi_{0+}$", up.location),
        ("1:u0loc", "residue", "residue of $v_0$", up.residue),
        ("2:singulant", "chi", r"$\chi$", d.singulant),
        ("1:Lambda", "Lambda_+", r"$\Lambda$", d.inner.Lambda),
        ("e:woodpile_sn", "amplitude", "amplitude", d.amplitude),
    ]
    out = coefficient_table(rows, "Woodpile: derived and published coefficients.")
    return replace(out, latex="\\section{Coefficients}\n" + out.latex)


def _timeseries_job(quick: bool) -> list[Job]:
    cfg = WOODPILE.config(alpha=1.5, delta=5.0, eps=0.3, eta=0.4, t_final=300.0 if quick else 400.0, sample_dt=0.05)
    return [Job("timeseries", cfg, probe=60)]


@scene("woodpile-timeseries", "f:numerics", "woodpile",
       "relative displacement of one light particle (alpha=1.5, eta=0.4, delta=5, eps=0.3)",
       _timeseries_job, ("times", "signal"))
def woodpile_timeseries(quick: bool, results: list[dict]) -> Output:
    r = results[0]
    t, r2, e = np.array(r["times"]), np.array(r["signal"]), r["config"]["eps"]
    fig, (ax, zoom) = subplots(1, 2, figsize=(10, 3.4))
    ax.plot(t, r2, lw=0.8)
    ax.set(xlabel="$t$", ylabel=f"$r_2({r['probe']}, t)$", title=r"$\alpha=1.5,\ \eta=0.4,\ \delta=5,\ \epsilon=0.3$")
    after = t > t[np.argmin(r2)] + 20 / e / r["config"]["delta"] ** 0.25  # a few pulse widths later
    zoom.plot(t[after], r2[after], lw=0.6)
    zoom.set(xlabel="$t$", title="after the pulse (ringing and tail)")
    path = save(fig, "woodpile_timeseries")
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
# quick: the window where tails are resolved and steady (Re(chi)/eta 12-20: tails 1e-8..1e-4)
QUICK_EXPONENT_WINDOW = (12.0, 20.0)
EDGE_MARGIN = 1.1  # above the band: sqrt(k)/eta >= 1.1 x band edge
FULL_POINTS = 8
WOODPILE_GRIDS = (WoodpileGrid("k1", 1.0, False, (0.2, 0.3), 3),
                  # k = 4: the above-band eta window then lies in the range of the k = 1 one
                  WoodpileGrid("above", 4.0, True, (0.3,), 2))


def band_edge(alpha: float, delta: float, k: float) -> float:
    """Acoustic band edge of the woodpile with frozen resonators (eta -> 0), derived and generated."""
    from nanoptera.derive.numeric import woodpile_band_edge
    return float(woodpile_band_edge()(alpha, delta, k))


def eta_window(alpha: float, delta: float, eps: float, grid: WoodpileGrid, quick: bool = False) -> tuple[float, float]:
    """eta with ``Re(chi)/eta`` in ``EXPONENT_WINDOW`` (``QUICK_EXPONENT_WINDOW``; the generated
    exponent is proportional to 1/eta), cut at ``sqrt(k)/eta = EDGE_MARGIN x band edge`` for the
    above-band grid."""
    from nanoptera.derive.numeric import woodpile
    f = woodpile()
    c = float(f.c_eps(alpha, delta, eps))
    per_eta = float(f.exponent(eps, 1.0, grid.k, c))
    window = QUICK_EXPONENT_WINDOW if quick else EXPONENT_WINDOW
    lo, hi = per_eta / window[1], per_eta / window[0]
    if grid.above:
        hi = min(hi, np.sqrt(grid.k) / (EDGE_MARGIN * band_edge(alpha, delta, grid.k)))
    return lo, hi


def _woodpile_params(grid: WoodpileGrid, quick: bool) -> dict:
    return {"alpha": (1.5,), "delta": (10.0,), "eps": grid.quick_eps} if quick else WOODPILE_FULL


# the full grid's runs may go on to t = 25600: where the tail is small (1e-8 to 1e-7, eta 0.27-0.47)
# what the start-up leaves in the periodic domain takes that long to be absorbed (alpha 2, delta 7.5,
# eps 0.2, eta 0.30 at 640 sites: floor at 0.2 of the tail until t ~ 16000, then 1e-4 of it by 25000,
# the tail within 1e-4 of the nanopteron solver's); a run stops once converged, so only the others pay
WOODPILE_RUN = {"t_max": 25600.0}


def woodpile_jobs(grid: WoodpileGrid, quick: bool) -> list[Job]:
    p = _woodpile_params(grid, quick)
    extra = FIGURE_RUN | (QUICK_RUN if quick else WOODPILE_RUN)
    jobs = []
    for a in p["alpha"]:
        for d in p["delta"]:
            for e in p["eps"]:
                lo, hi = eta_window(a, d, e, grid, quick)
                for h in np.linspace(lo, hi, grid.quick_points if quick else FULL_POINTS) if lo < hi else []:
                    jobs.append(Job("measure", WOODPILE.config(alpha=a, delta=d, eps=e, eta=float(h), k=grid.k, **extra)))
    return jobs


WOODPILE_MEASURES = ("amplitude_v", "resolved", "converged", "steady", "follows_speed", "follow_error", "error", "sites", "noise_floor", "ratio_nominal",
                     "ratio_measured", "amplitude_v_sites", "measurements_difference", "measurements_agree",
                     "wavenumber", "wavenumber_formula", "wavenumber_optical", "predicted_measured",
                     "solver_raw_amplitude_v", "solver_resolved", "solver_ratio", "solver_floor", "solver_error", "speed")


def _by_panel(results: list[dict]) -> dict[tuple[float, float], list[dict]]:
    out: dict[tuple[float, float], list[dict]] = {}
    for r in results:
        out.setdefault((r["config"]["alpha"], r["config"]["delta"]), []).append(r)
    return out


def _grid_caption(grid: WoodpileGrid) -> str:
    where = "above the acoustic band edge" if grid.above else "mostly inside the acoustic band"
    return f"$k = {grid.k:g}$, resonance $\\sqrt{{k}}/\\eta$ {where}"


def _draw_woodpile(grid: WoodpileGrid, ratios: bool, quick: bool, results: list[dict]) -> Output:
    p = _woodpile_params(grid, quick)
    fig, axes = panels(len(p["alpha"]), len(p["delta"]))
    by_panel = _by_panel(results)
    for i, a in enumerate(p["alpha"]):
        for j, d in enumerate(p["delta"]):
            ax = axes[i, j]
            for n, e in enumerate(p["eps"]):
                col, rows = f"C{n}", [r for r in by_panel.get((a, d), []) if r["config"]["eps"] == e]
                ok = [r for r in rows if r["resolved"]]
                x = lambda rs: [r["config"]["eta"] for r in rs]
                solved = [r for r in rows if r["solver_resolved"]]
                if ratios:
                    ax.semilogy(x(ok), [r["ratio_nominal"] for r in ok], "o-", color=col, label=fr"$\epsilon={e}$")
                    ax.semilogy(x(ok), [r["ratio_measured"] for r in ok], "s--", mfc="none", color=col)
                    ax.semilogy(x(solved), [r["predicted_measured"] / r["solver_raw_amplitude_v"] for r in solved],
                                "x:", color=col, lw=0.8)
                    continue
                lo, hi = eta_window(a, d, e, grid, quick)
                if lo < hi:
                    fine = np.linspace(lo, hi, 100)
                    ax.semilogy(fine, [WOODPILE.predict(WOODPILE.config(alpha=a, delta=d, eps=e, eta=h, k=grid.k))["amplitude_v"] for h in fine], color=col,
                                label=fr"$\epsilon={e}$")
                bad = [r for r in rows if not r["resolved"]]
                ax.semilogy(x(ok), [r["amplitude_v"] for r in ok], "o", color=col)
                ax.semilogy(x(bad), [r["noise_floor"] for r in bad], "v", mfc="none", color=col)
                ax.semilogy(x(solved), [r["solver_raw_amplitude_v"] for r in solved], "x:", color=col, lw=0.8)
            ax.axvline(np.sqrt(grid.k) / band_edge(a, d, grid.k), color="k", ls=":", lw=0.8)
            if ratios:
                ax.axhline(1, color="k", lw=0.5)
            ax.set_title(fr"$\alpha={a},\ \delta={d}$", fontsize=8)
            ax.tick_params(labelsize=7)
    key = axes[0, 0]  # what the markers mean, once for the figure (the colours are eps)
    if ratios:
        key.plot([], [], "ko-", label=r"at nominal $c_\epsilon$")
        key.plot([], [], "ks--", mfc="none", label=r"at the measured speed and $\epsilon$")
        key.plot([], [], "kx:", label="formula / solver")
    else:
        key.plot([], [], "ko", label="measured, resolved")
        key.plot([], [], "kv", mfc="none", label="unresolved (its floor)")
        key.plot([], [], "kx:", label="solver at the measured speed")
    finish_panels(fig, axes, r"$\eta$", "formula / simulation" if ratios else "tail amplitude of $v$")
    path = save(fig, f"woodpile_{'ratios' if ratios else 'amplitude'}_{grid.name}")
    if ratios:
        cap = (f"(F:Woodpile, ratios) Formula (e:woodpile\\_sn) over measured tail, {_grid_caption(grid)}; "
               "filled: at nominal $c_\\epsilon$, open: at the measured speed and $\\epsilon$; crosses: the formula "
               "at the measured speed over the nanopteron solver's exact tail at that speed. Dotted vertical: "
               "$\\sqrt{k}/\\eta$ at the band edge.")
    else:
        cap = (f"(F:Woodpile) Tail amplitude of $v$, {_grid_caption(grid)}: lines, the asymptotic "
               "prediction (e:woodpile\\_sn); filled, resolved measurements; open triangles, unresolved runs "
               "(at the noise floor); crosses, the nanopteron solver (numerics.nanopteron) at each run's "
               "measured speed. Dotted vertical: $\\sqrt{k}/\\eta$ at the band edge.")
    return Output(plan_note(results) + "\n\n" + latex.figure(path, cap), [path])


for _g in WOODPILE_GRIDS:
    for _ratios in (False, True):
        scene(f"woodpile-{'ratios' if _ratios else 'amplitude'}-{_g.name}", "F:Woodpile", "woodpile",
              f"{'formula/simulation ratios' if _ratios else 'tail amplitude'} over the F:Woodpile grid, "
              f"k={_g.k:g}{' (resonance above the band edge)' if _g.above else ''}",
              lambda quick, g=_g: woodpile_jobs(g, quick), WOODPILE_MEASURES,
              )(lambda quick, results, g=_g, r=_ratios: _draw_woodpile(g, r, quick, results))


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
        f"from {spread(ratios)}. The paper's F:Woodpile shows agreement; it does not state $k$, and at "
        "$k = 1$ the resonance $\\sqrt{k}/\\eta$ lies inside the acoustic band for most of its grid, so its "
        "claims can only refer to a $k$ that puts the resonance above the band edge (second version of the "
        "figure).\n\n"
        "\\paragraph{The tail sits at the optical-branch crossing, not at $\\sqrt{k}/(c\\eta)$.} Relative distance "
        f"of the measured tail wavenumber from the formula's $\\sqrt{{k}}/(c\\eta)$: {spread(q_formula)}; from "
        f"the crossing of $\\omega = c q$ with the optical branch: {spread(q_optical)}. The formula is exactly "
        "the tail of one light oscillator driven by the prescribed leading order; the difference is the "
        "lattice's back-reaction.\n")
    return Output(text, facts={"ratio_range": [min(ratios), max(ratios)] if ratios else None},
                  finding=f"The formula e:woodpile\\_sn over the {len(ok)} converged runs at $k = 1$: {spread(ratios)}.")




def _formula_failure(rows: list[dict]) -> str:
    """Where the formula fails against the solver: formula (at the measured speed) / solver over the
    points the solver resolved, and how many are within 10% and within a factor 2."""
    q = [r["predicted_measured"] / r["solver_raw_amplitude_v"] for r in rows if r["solver_resolved"]]
    if not q:
        return "no point resolved by the solver"
    near = sum(abs(v - 1) <= 0.1 for v in q)
    within2 = sum(0.5 <= v <= 2 for v in q)
    return f"{spread(q)} over {len(q)} points; {near} within 10\\%, {within2} within a factor 2"


@scene("woodpile-nanopteron", "F:Woodpile", "woodpile",
       "nanopteron solver vs converged runs and vs the formula over both F:Woodpile grids",
       lambda quick: [j for g in WOODPILE_GRIDS for j in woodpile_jobs(g, quick)], WOODPILE_MEASURES)
def woodpile_nanopteron(quick: bool, results: list[dict]) -> Output:
    sizes = [len(woodpile_jobs(g, quick)) for g in WOODPILE_GRIDS]
    parts = np.split(np.arange(len(results)), np.cumsum(sizes)[:-1])
    text, facts, groups, found = [], {}, [], []
    for g, idx in zip(WOODPILE_GRIDS, parts):
        rows = [results[i] for i in idx]
        a = solver_agreement(rows)
        groups.append((f"k = {g.k:g}", rows))
        text.append(agreement_text(_grid_caption(g), a))
        found.append(agreement_sentence(_grid_caption(g), a))
        text.append(f"Formula (e:woodpile\\_sn, at the measured speed) / solver at $k = {g.k:g}$: {_formula_failure(rows)}.")
        facts[g.name] = {"points": a["points"], "within": a["within"],
                         "ratio_range": [min(a["ratios"]), max(a["ratios"])] if a["ratios"] else None}
    path = validation_figure(groups, lambda r: r["predicted_measured"], "formula", "woodpile_nanopteron")
    cap = ("(F:Woodpile) Left: the nanopteron solver's one-sided tail at each converged run's measured speed over "
           f"the run's tail (shaded: $\\pm {100 * SOLVER_AGREEMENT:g}\\%$); right: the formula at the same speed over "
           "the solver's tail, at every point the solver resolves.")
    body = "\\section{The exact tail: nanopteron solver}\n" + "\n\n".join(text) + "\n\n" + latex.figure(path, cap)
    return Output(body, [path], facts, " ".join(found))


def _structure_configs(quick: bool) -> list:
    """The waves whose core's analytic structure the exact-core scene tabulates: one per alpha."""
    return [WOODPILE.config(alpha=a, delta=10.0, eps=0.3, eta=0.15, k=1.0) for a in ((1.5,) if quick else WOODPILE_FULL["alpha"])]


LATE_ORDER_WAVE = {"alpha": 1.5, "delta": 10.0, "eps": 0.3, "eta": 0.15, "k": 1.0}  # the late-order figure's wave


def _exact_core_tables(quick: bool, found: None) -> list[Job]:
    """The core's structure at each of :func:`_structure_configs`, then the late-order terms."""
    return structure_jobs(_structure_configs(quick)) + [Job("late-order", WOODPILE.config(**LATE_ORDER_WAVE))]


@scene("woodpile-exact-core", "F:Woodpile", "woodpile",
       "exponential asymptotics on the exact core vs the solver, and what each finite-eta correction buys",
       lambda quick: [j for g in WOODPILE_GRIDS for j in woodpile_jobs(g, quick)], WOODPILE_MEASURES + EXACT_MEASURES,
       tables=_exact_core_tables)
def woodpile_exact_core(quick: bool, results: list[dict], tables: list[dict]) -> Output:
    sizes = [len(woodpile_jobs(g, quick)) for g in WOODPILE_GRIDS]
    parts = np.split(np.arange(len(results)), np.cumsum(sizes)[:-1])
    groups = [(f"$k = {g.k:g}$", [results[i] for i in idx]) for g, idx in zip(WOODPILE_GRIDS, parts)]
    path = exact_core_figure(groups, "woodpile_exact_core")
    intro = ("The Stokes jump of 3:Seq is the residue, at the resonance, of the response the core drives "
             "(numerics.asymptotics): for one light oscillator driven by a core with a simple pole (the formula's model) "
             "it is e:woodpile\\_sn; here it is built on the exact $\\eta = 0$ solitary wave, at every run's measured speed.")
    cap = ("(F:Woodpile) The exact-core prediction over the solver's tail at every point the solver resolves "
           "(shaded: $\\pm 10\\%$; dotted: $\\eta = 0.25$), with every correction and with the corrections taken off one by one.")
    *structures, late_order = tables
    structure = structure_table(WOODPILE, _structure_configs(quick), structures, STRUCTURE_CAPTION)
    terms = late_order["terms"]
    late = late_order_figure(terms, "woodpile_late_order")
    pole, kdv = complex(*terms["pole"]), terms["kdv"]
    cut = next((j for j, v in zip(terms["orders"], kdv) if j > 4 and abs(v / kdv[3] - 1) > 0.01), terms["orders"][-1])
    late_cap = ("The late-order terms of the outer expansion (2:govser2: the light strain's $j$-th term at the core's "
                "centre, from the core's spectrum in long double) over the factorial-over-power form of 2:ansatz with "
                f"$\\beta = 1$ for simple poles at the KdV core's AAA pole ${pole.real:.4f} + {pole.imag:.4f}\\,i$ "
                "and its images ($\\alpha = 1.5$, $\\delta = 10$, $\\epsilon = 0.3$, $k = 1$). Constant where the "
                f"ansatz holds: for the KdV core {terms['kdv'][3]:.4f} at $j = 4$ (its poles' residue, 1:u0loc), "
                f"to 1\\% up to $j = {cut - 1}$, where the spectrum's round-off cut reaches the terms; the exact core's "
                f"terms fall below that form, {abs(terms['exact'][0]):.3g} at $j = 1$ to "
                f"{abs(terms['exact'][cut - 2]):.3g} at $j = {cut - 1}$: "
                "its nearest singularities are not simple poles at the KdV core's.")
    body = ("\\section{Exponential asymptotics on the exact core}\n" + intro + "\n\n"
            + exact_core_table(groups, lambda r: r["predicted_measured"], "formula (e:woodpile\\_sn)") + "\n\n"
            + misses_text(groups) + "\n\n" + latex.figure(path, cap) + "\n\n" + structure + "\n\n"
            + latex.figure(late, late_cap, r"0.6\textwidth"))
    return Output(body, [path, late], {}, misses_text(groups))
