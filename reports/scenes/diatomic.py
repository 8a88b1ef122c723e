"""The diatomic chain's scenes (s:diatomic): derivation, coefficients, singularities, contour, Lambda,
F:Diatomic and the anti-resonances."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import sympy as sp

from nanoptera import paper

from .. import antiresonance, latex
from ..layout import figure_legend, subplots
from ..registry import DIATOMIC, FIGURE_RUN
from ..sweep import Job, Search, gather
from .base import (Output, QUICK_RUN, SOLVER_AGREEMENT, agreement_sentence, agreement_text, coefficient_table,
                   finish_panels, panels, plan_note, save, scene, solver_agreement, spread,
                   validation_figure)
from .exact import (EXACT_MEASURES, STRUCTURE_CAPTION, exact_core_figure, exact_core_table, misses_text,
                    structure_jobs, structure_table)


@scene("diatomic-derivation", "s:diatomic", "diatomic", "every step of the diatomic derivation and its far field")
def diatomic_derivation(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive.numeric import printed_derivation
    return Output("\\section{Derivation}\n" + latex.equations(printed_derivation("diatomic"), "dd"))


PAPER_LAMBDA = paper.printed("e:Lambda", "value")  # c^2 Lambda_1- / delta^(3/2) ~ 38.41, as printed
PAPER_LAMBDA_RATIO = paper.printed("app:local1", "ratio")  # Lambda_1+ / Lambda_1- = i, as printed


@scene("diatomic-coefficients", "e:leading--e:diatomicamp", "diatomic",
       "table: derived vs published diatomic coefficients, Lambda, Lambda_1+/Lambda_1-, phase")
def diatomic_coefficients(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive import numeric
    from nanoptera.derive.diatomic import Lam, derive, far_field
    from nanoptera.derive.models import c, delta
    d, ff = derive(), far_field()
    s = d.singularity("xi_1-")
    lam = sp.Float(str(numeric.diatomic_lambda().value), 15)
    scaled = {paper.Lambda_1m: Lam * delta ** sp.Rational(3, 2) / c**2}  # the printed envelope in Lambda_scaled

    rows = [
        ("e:leading", "u0", "$u_0$", d.leading.u0),
        ("e:leading", "c_eps", r"$c_\epsilon$", d.leading.c_eps),
        ("e:xi", "xi_1-", r"$\xi_{1-}$", s.location),
        ("e:v0sing", "residue", "residue of $v_0$", s.residue),
        ("e:v_outer", "beta2", r"$\beta_2$", d.beta2),
        ("e:Lambda", "value", r"$\Lambda_{1-} c^2/\delta^{3/2}$", lam),
        ("app:local1", "ratio", r"$\Lambda_{1+}/\Lambda_{1-}$", ff.lambda_ratio),
        ("e:diatomic_oscillation", "offset", "interference phase", ff.offset),
        ("e:diatomicamp", "envelope", "envelope", ff.envelope),
    ]
    out = coefficient_table(rows, "Diatomic chain: derived and published coefficients.", scaled)
    return replace(out, latex="\\section{Coefficients}\n" + out.latex)


@scene("diatomic-singularities", "f:singularity", "diatomic",
       "singularities of v_0 nearest the real axis, zeros of chi'^4 (delta=5, eps=0.5)")
def diatomic_singularities(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive import singulant
    from nanoptera.derive.diatomic import derive as derive_diatomic
    from nanoptera.derive.models import eps as eps_sym
    e = 0.5
    zeros, _ = singulant.quartic_zeros_and_poles(singulant.derive_singulant().quartic, e)
    fig, ax = subplots(figsize=(6.5, 4), layout="constrained")
    for s in derive_diatomic().singularities:
        z = complex(s.location.subs(eps_sym, e))
        ax.plot(z.real, z.imag, "kx", ms=9)
        ax.annotate(s.label.replace("xi_", r"$\xi_{") + "}$", (z.real, z.imag), xytext=(6, 6), textcoords="offset points")
    for z in zeros:
        ax.plot([z.real, -z.real], [z.imag, z.imag], "o", mfc="none", color="C1")
    ax.plot([], [], "o", mfc="none", color="C1", label=r"zeros of $\chi'^4$ (branch points)")
    ax.axhline(0, color="k", lw=0.6)
    ax.set(xlabel=r"Re $\xi$", ylabel=r"Im $\xi$", title=r"poles of $v_0$ (e:xi), $\epsilon = 0.5$")
    figure_legend(fig, [ax])
    path = save(fig, "diatomic_singularities")
    cap = "(f:singularity) Poles of $v_0$ (e:xi) nearest the real axis and zeros of $\\chi'^4$, $\\epsilon = 0.5$."
    return Output("\\section{Singularities and singulant}\n" + latex.figure(path, cap, r"0.55\textwidth"), [path])


@scene("diatomic-contour", "f:contour", "diatomic",
       "the contour for chi_{1-} and Re/Im chi on the real axis (delta=5, eps=0.5)")
def diatomic_contour(quick: bool, results: list[dict]) -> Output:
    import mpmath
    from nanoptera.derive import contour, numeric
    d_, e = 5.0, 0.5
    c = float(numeric.diatomic_profiles().c_eps(d_, e))
    start, x_end = mpmath.mpc(-1, np.pi / e), -6.0
    verts = contour.vertical_contour(start, x_end)
    xs = np.linspace(-15, 15, 13 if quick else 61)
    chis = [complex(contour.singulant("xi_1-", x, d_, e, c)) for x in xs]
    fig, (ax, bx) = subplots(1, 2, figsize=(10, 3.6))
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
    path = save(fig, "diatomic_contour")
    cap = ("(f:contour) Left: the integration contour of e:chiint from $\\xi_{1-}$; right: $\\chi_{1-}$ on the "
           "real axis, $\\delta = 5$, $\\epsilon = 0.5$.")
    return Output(latex.figure(path, cap), [path])


@scene("diatomic-lambda", "f:Lambda", "diatomic",
       "partial values of Lambda_1- c^2/delta^(3/2) against j, Richardson limit, paper's 38.41")
def diatomic_lambda(quick: bool, results: list[dict]) -> Output:
    from nanoptera.derive import inner, numeric
    est = numeric.diatomic_lambda()
    parts = inner.diatomic_partial_lambdas(inner.diatomic_inner(), 150 if quick else 400, dps=40)
    j = np.arange(1, len(parts) + 1)
    fig, ax = subplots(figsize=(5.5, 3.6))
    ax.plot(j, [float(p) for p in parts], ".", ms=3, label=r"$\Lambda_{\rm approx} c^2/\delta^{3/2}$ (e:Lambda)")
    ax.axhline(float(est.value), color="k", ls="--", label=f"Richardson limit {float(est.value):.10f}")
    ax.axhline(float(PAPER_LAMBDA), color="C3", ls=":", label=f"paper: {float(PAPER_LAMBDA)}")
    ax.set(xlabel="$j$", ylabel=r"$\Lambda_{1-} c^2/\delta^{3/2}$", ylim=(float(est.value) - 0.1, float(est.value) + 0.3),
           title="convergence of the inner-problem constant")
    ax.legend(fontsize=7)
    path = save(fig, "diatomic_lambda")
    cap = "(f:Lambda) Partial values of e:Lambda against $j$, their Richardson limit and the printed value."
    return Output("\\section{The inner problem}\n" + latex.figure(path, cap, r"0.6\textwidth"), [path])


DIATOMIC_FULL = {"delta": (3.0, 5.0, 10.0, 15.0), "eps": (0.4, 0.5, 0.6), "eta": (0.17, 0.45, 15)}
DIATOMIC_QUICK = {"delta": (5.0,), "eps": (0.5,), "eta": (0.28, 0.36, 4)}  # brackets the paper's eta ~ 0.32
ANTI_DELTA = 5.0


def _diatomic_params(quick: bool) -> tuple[dict, dict]:
    """Grid and run settings (planned, as the woodpile's); numerical_antiresonances gets the same
    settings, so its sweep hits the cache."""
    return (DIATOMIC_QUICK, FIGURE_RUN | QUICK_RUN) if quick else (DIATOMIC_FULL, FIGURE_RUN)


def diatomic_etas(quick: bool) -> np.ndarray:
    """The sweep's eta, evenly spaced in 1/eta as the anti-resonance search spaces them (one cache)."""
    return antiresonance.eta_grid(*_diatomic_params(quick)[0]["eta"])


def diatomic_jobs(quick: bool, deltas: tuple[float, ...] | None = None) -> list[Job]:
    grid, base = _diatomic_params(quick)
    return [Job("measure", DIATOMIC.config(delta=d, eps=e, eta=float(h), **base))
            for d in deltas or grid["delta"] for e in grid["eps"] for h in diatomic_etas(quick)]


DIATOMIC_MEASURES = ("amplitude_v", "raw_amplitude_v", "noise_floor", "resolved", "steady", "follows_speed", "follow_error",
                     "converged", "error", "sites", "eps_measured", "predicted_amplitude", "amplitude_v_sites",
                     "measurements_difference", "measurements_agree", "speed", "solver_raw_amplitude_v",
                     "solver_resolved", "solver_phase", "solver_ratio", "solver_floor", "solver_error")


def _draw_diatomic(ratios: bool, quick: bool, results: list[dict]) -> Output:
    grid = _diatomic_params(quick)[0]
    etas = diatomic_etas(quick)
    fig, axes = panels(len(grid["eps"]), len(grid["delta"]))
    for i, e in enumerate(grid["eps"]):
        for j, d in enumerate(grid["delta"]):
            ax = axes[i, j]
            rows = [r for r in results if r["config"]["eps"] == e and r["config"]["delta"] == d]
            ok = [r for r in rows if r["amplitude_v"] is not None]
            x = [r["config"]["eta"] for r in ok]
            solved = [r for r in rows if r["solver_resolved"]]
            xs = [r["config"]["eta"] for r in solved]
            if ratios:
                ax.semilogy(x, [abs(r["predicted_amplitude"]) / r["amplitude_v"] for r in ok], "o-", label="nominal")
                ax.semilogy(x, [abs(DIATOMIC.predict(DIATOMIC.config(delta=d, eps=r["eps_measured"], eta=r["config"]["eta"]))["amplitude_v"])
                                / r["amplitude_v"] for r in ok], "s--", mfc="none", label=r"measured $\epsilon$")
                ax.semilogy(xs, [abs(r["predicted_amplitude"]) / r["solver_raw_amplitude_v"] for r in solved], "kx:",
                            lw=0.8, label="nominal / solver")
                ax.axhline(1, color="k", lw=0.5)
            else:
                fine = np.linspace(etas.min(), etas.max(), 400)
                preds = [DIATOMIC.predict(DIATOMIC.config(delta=d, eps=e, eta=h)) for h in fine]
                ax.semilogy(fine, [p["amplitude_v"] for p in preds], "C0", label="derived phase")
                ax.semilogy(fine, [abs(p["amplitude_paper_phase"]) for p in preds], "C1:", lw=0.8, label="paper's phase")
                bad = [r for r in rows if r["amplitude_v"] is None]
                ax.semilogy(x, [r["amplitude_v"] for r in ok], "ko", ms=4, label="measured")
                ax.semilogy(xs, [r["solver_raw_amplitude_v"] for r in solved], "C3x:", lw=0.8, label="solver")
                ax.semilogy([r["config"]["eta"] for r in bad], [max(r["noise_floor"], r["raw_amplitude_v"]) for r in bad],
                            "kv", mfc="none", ms=4, label="unresolved")
            for h in DIATOMIC.predicted_antiresonances(d, e, etas.min(), etas.max())["derived"]:
                ax.axvline(h, color="C0", lw=0.5, ls="--")
            ax.set_title(fr"$\delta={d},\ \epsilon={e}$", fontsize=8)
            ax.tick_params(labelsize=7)
    finish_panels(fig, axes, r"$\eta$", "|formula| / simulation" if ratios else "tail amplitude of $v$")
    path = save(fig, f"diatomic_{'ratios' if ratios else 'amplitude'}")
    if ratios:
        cap = ("(F:Diatomic, ratios) $|$e:diatomicamp$|$ over the measured tail: at nominal $\\epsilon$ (filled) and "
               "at the $\\epsilon$ measured from the pulse (open); crosses, at nominal $\\epsilon$ over the "
               "nanopteron solver's exact tail at the run's measured speed; the ratio diverges at the predicted "
               "anti-resonances (dashed).")
    else:
        cap = ("(F:Diatomic) Tail amplitude of $v$: solid, e:diatomicamp with the derived phase $-\\pi/4$; dotted, "
               "with the paper's $+\\pi/4$; dots, runs converged to their target; open triangles, unresolved "
               "or unconverged runs (at their floor or raw amplitude); red crosses, the nanopteron solver at each "
               "run's measured speed; dashed, derived anti-resonances.")
    return Output(plan_note(results) + "\n\n" + latex.figure(path, cap), [path])


for _ratios in (False, True):
    scene(f"diatomic-{'ratios' if _ratios else 'amplitude'}", "F:Diatomic", "diatomic",
          f"{'formula/simulation ratios' if _ratios else 'tail amplitude with interference'} over the F:Diatomic grid",
          diatomic_jobs, DIATOMIC_MEASURES)(lambda quick, results, r=_ratios: _draw_diatomic(r, quick, results))

PAPER_ANTIRESONANCES = paper.printed("F:Diatomic", "antiresonances")  # observed in each panel (text below it)


def _etas(values: list[float]) -> str:
    return ", ".join(f"{v:.3f}" for v in values) or "--"


ANTI_MEASURES = ("roots", "phase_axis", "sweep")  # what numerical_antiresonances returns for each eps


def _antiresonance_search(quick: bool) -> Search[list[dict]]:
    """Every eps's root search at delta = ANTI_DELTA in lockstep on the sweep's grid (the first
    request is the scene's jobs, so the sweep hits F:Diatomic's cache), bisected 4 times (none when quick)."""
    grid, base = _diatomic_params(quick)
    lo, hi, n = grid["eta"]
    return gather([antiresonance.numerical_antiresonances(DIATOMIC, {"delta": ANTI_DELTA, "eps": e}, lo, hi, n,
                                                         0 if quick else 4, base)
                   for e in grid["eps"]])


def _zero_jobs(quick: bool, found: list[dict]) -> list[Job]:
    """Near every measured zero (eps by eps, root by root): the exact-core prediction's zero, then the
    solver's (``reports.zeros``)."""
    return [Job(task, DIATOMIC.config(delta=ANTI_DELTA, eps=e, eta=r["eta"]))
            for e, roots in zip(_diatomic_params(quick)[0]["eps"], found) for r in roots["roots"]
            for task in ("exact-zero", "solver-zero")]


@scene("diatomic-antiresonances", "e:ortho", "diatomic",
       "predicted (derived and paper's phase) vs measured anti-resonant eta at delta=5",
       lambda quick: diatomic_jobs(quick, (ANTI_DELTA,)), ANTI_MEASURES, _antiresonance_search, _zero_jobs)
def diatomic_antiresonances(quick: bool, results: list[dict], zeros: list[dict]) -> Output:
    grid = _diatomic_params(quick)[0]
    lo, hi, _ = grid["eta"]
    rows, found_by_eps, exact_offsets, beyond = [], {}, [], 0
    pairs = iter(zip(zeros[0::2], zeros[1::2]))  # in the order of _zero_jobs
    for e, found in zip(grid["eps"], results):
        pred = DIATOMIC.predicted_antiresonances(ANTI_DELTA, e, lo, hi)
        found_by_eps[e] = [r["eta"] for r in found["roots"]]
        exact = [next(pairs) for _ in found["roots"]]
        both = [(z, sol) for z, sol in exact if z["eta"] is not None and sol["eta"] is not None]
        exact_offsets += [abs(z["eta"] - sol["eta"]) for z, sol in both]
        beyond += sum(abs(z["eta"] - sol["eta"]) > z["uncertainty"] + sol["uncertainty"] for z, sol in both)
        rows.append([f"${e}$", _etas(pred["derived"]), _etas(pred["paper_e_ortho0"]),
                     "; ".join(_root(r) for r in found["roots"]) or "none found",
                     "; ".join(_solver_root(r) for r in found["roots"]) or "--",
                     "; ".join(_exact_root(*pair) for pair in exact) or "--"])
    cap = (f"Anti-resonant $\\eta$ in $[{lo}, {hi}]$ at $\\delta = {ANTI_DELTA:g}$: zeros of the derived bracket "
           "(phase $-\\pi/4$), of e:ortho0 (the paper's $+\\pi/4$), of the measured tail, the solver and the "
           "exact core. Measured: bracket midpoint $\\pm$ half width (in brackets the ends' larger noise floor and "
           "time-step error; L, DD: an end in long double, in double-double; S: both ends keep their sign at twice the steps a period).")
    body = (f"The paper observes $\\eta \\approx {_etas(list(PAPER_ANTIRESONANCES))}$ in every panel of F:Diatomic "
            "and says e:ortho captures every second one. " + _root_pattern(found_by_eps))
    located = [r for found in results for r in found["roots"] if r["solver_eta"] is not None]
    offsets = [abs(r["solver_eta"] - r["eta"]) for r in located]
    missing = sum(r["solver_eta"] is None for found in results for r in found["roots"])
    if offsets:
        body += (f" Solver: the nanopteron solver's zero in each bracket, its tail at the ends' measured speeds "
                f"interpolated; it lies within {max(offsets):.4f} of the measured midpoint, whose half widths are "
                f"{min(r['uncertainty'] for r in located):.4f} to {max(r['uncertainty'] for r in located):.4f} "
                f"({sum(o <= 0.002 for o in offsets)} of {len(offsets)} within 0.002)"
                + (f", and changes sign in {len(offsets)} of {len(offsets) + missing} brackets." if missing else "."))
    if exact_offsets:
        body += (" Exact core: the zero of the light particles' response on the outer expansion's core "
                "(the exact-core prediction at nominal speed) nearest each measured zero, "
                "Brent-refined at the outer order chosen where the response is not small and held through the zero, "
                "$\\pm$ what the later orders would still move it (the last step between the orders' zeros, or "
                "their geometric rest where the steps shrink), and in brackets the solver's zero at "
                "nominal speed found the same way (its floor over the slope within $10^{-4}$); "
                f"{sum(o <= 0.002 for o in exact_offsets)} of {len(exact_offsets)} within 0.002 of the solver's "
                f"(offsets {spread(exact_offsets)})" + (
                    f"; {beyond} of {len(exact_offsets)} miss by more than the two zeros' uncertainties together: "
                    "there what the prediction leaves out, not the outer expansion's truncation as its orders show "
                    "it, sets the miss." if beyond else "."))
    finding = (f"{sum(len(v) for v in found_by_eps.values())} zeros of the measured tail in $\\eta \\in [{lo}, {hi}]$ "
               f"at $\\epsilon = {', '.join(f'{e:g}' for e in found_by_eps)}$"
               + (f"; the solver's within {max(offsets):.4f} of each" if offsets else "")
               + (f", the exact core's within {max(exact_offsets):.4f} of the solver's" if exact_offsets else "") + ".")
    return Output("\\section{Anti-resonances}\n" + body + "\n\n" + latex.table(
        [r"$\epsilon$", "derived", "paper's e:ortho0", "measured", "solver", "exact core"], rows, cap),
        facts={"roots": {str(e): v for e, v in found_by_eps.items()}, "solver_offsets": offsets,
               "exact_core_offsets": exact_offsets}, finding=finding)


def _exact_root(zero: dict, solver: dict) -> str:
    """The exact-core prediction's zero (``zeros.exact_core_zero``) or why there is none, and the
    solver's found the same way (``zeros.solver_zero_near``)."""
    mine = zero["error"] if zero["eta"] is None else f"${zero['eta']:.4f} \\pm {zero['uncertainty']:.4f}$"
    return mine + (f" ({solver['eta']:.4f})" if solver["eta"] is not None else f" (solver: {solver['error']})")


def _solver_root(root: dict) -> str:
    """The solver's zero in a measured bracket (``antiresonance.solver_zero``), or why there is none."""
    return "no sign change" if root["solver_eta"] is None else f"${root['solver_eta']:.4f}$"


def _root(root: dict) -> str:
    """A measured zero: its eta and uncertainty, the floor and time-step error at its bracket's ends."""
    ends = root["ends"]
    floor = max(e["noise_floor"] for e in ends)
    dt_error = max((e["dt_error"] for e in ends if e["dt_error"] is not None), default=None)
    long = "".join(sorted({f", {EXTENDED[e['precision']]}" for e in ends if e["precision"] in EXTENDED}))
    dt = "" if dt_error is None else f", {latex.number(dt_error, 1)}"
    held = {True: ", S", False: ", sign lost at 2x steps", None: ""}[root["held_at_finer_step"]]
    return f"${root['eta']:.4f} \\pm {root['uncertainty']:.4f}$ ({latex.number(floor, 1)}{dt}{long}{held})"


EXTENDED = {"longdouble": "L", "double-double": "DD"}  # the marks of a bracket end run in extended precision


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
    from nanoptera.derive import contour, inner, numeric
    from nanoptera.derive.diatomic import far_field
    from nanoptera.derive.models import c, delta
    lam = numeric.diatomic_lambda()
    crossing = next(j for j, p in enumerate(lam.partials, 1) if float(p) < float(PAPER_LAMBDA))
    ff = far_field()
    d_, e_ = 5.0, 0.5
    gap = complex(contour.singulant("xi_1-", 0.0, d_, e_) - contour.singulant("xi_1+", 0.0, d_, e_))
    coeffs = inner.diatomic_inner().coefficients
    vals = {delta: d_, c: float(numeric.diatomic_profiles().c_eps(d_, e_))}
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
    return Output(text, facts={"lambda": float(lam.value), "crossing": crossing},
                  finding=f"$\\Lambda_{{1-}} c^2/\\delta^{{3/2}} = {mpmath.nstr(lam.value, 12)}$ (error estimate "
                          f"{latex.number(float(lam.error_estimate), 2)}), not the printed {float(PAPER_LAMBDA):g}, a partial "
                          f"value near $j = {crossing}$.")


VALIDATION = {"delta": 5.0, "eps": 0.5, "eta": (0.22, 0.45)}  # the solver's validation set on F:Diatomic


@scene("diatomic-nanopteron", "F:Diatomic", "diatomic",
       "nanopteron solver vs converged runs and vs the formula over the F:Diatomic grid",
       diatomic_jobs, DIATOMIC_MEASURES)
def diatomic_nanopteron(quick: bool, results: list[dict]) -> Output:
    grid = _diatomic_params(quick)[0]
    lo, hi = VALIDATION["eta"]
    chosen = [r for r in results if r["config"]["delta"] == VALIDATION["delta"] and r["config"]["eps"] == VALIDATION["eps"]
              and lo <= r["config"]["eta"] <= hi]
    groups = [(fr"$\delta = {d:g}$", [r for r in results if r["config"]["delta"] == d]) for d in grid["delta"]]
    path = validation_figure(groups, lambda r: abs(r["predicted_amplitude"]), "|formula|", "diatomic_nanopteron")
    solved = [r for r in results if r["solver_resolved"]]
    q = [abs(r["predicted_amplitude"]) / r["solver_raw_amplitude_v"] for r in solved]
    validation = (f"The validation set ($\\delta = {VALIDATION['delta']:g}$, $\\epsilon = {VALIDATION['eps']:g}$, "
                  f"$\\eta \\in [{lo:g}, {hi:g}]$)")
    text = [agreement_text(validation, solver_agreement(chosen)), agreement_text("Every F:Diatomic run", solver_agreement(results))]
    if q:
        text.append(f"The formula (e:diatomicamp, nominal $\\epsilon$) over the solver's exact tail: {spread(q)} over "
                    f"{len(q)} points, {sum(abs(v - 1) <= 0.1 for v in q)} within 10\\%, "
                    f"{sum(0.5 <= v <= 2 for v in q)} within a factor 2 (the formula vanishes at the zeros of its "
                    "interference factor; the anti-resonance table sets them beside the measured and the solver's).")
    cap = ("(F:Diatomic) Left: the nanopteron solver's one-sided tail at each converged run's measured speed over the "
           f"run's tail (shaded: $\\pm {100 * SOLVER_AGREEMENT:g}\\%$); right: $|$e:diatomicamp$|$ at nominal "
           "$\\epsilon$ over the solver's tail.")
    a = solver_agreement(chosen)
    return Output("\\section{The exact tail: nanopteron solver}\n" + "\n\n".join(text) + "\n\n" + latex.figure(path, cap),
                  [path], {"validation_points": a["points"], "validation_within": a["within"]},
                  agreement_sentence(validation, a))


CORE_DELTA = 5.0  # the precompression of the waves whose exact core is tabulated


def _core_configs(quick: bool) -> list:
    """The waves whose core the exact-core scene tabulates (structure, turning point): one per eps."""
    return [DIATOMIC.config(delta=CORE_DELTA, eps=e, eta=0.3) for e in ((0.5,) if quick else (0.4, 0.5, 0.6))]


def _exact_core_tables(quick: bool, found: None) -> list[Job]:
    """The core's structure at each of :func:`_core_configs`, then its turning points at each."""
    configs = _core_configs(quick)
    return structure_jobs(configs) + [Job("turning-points", cfg) for cfg in configs]


@scene("diatomic-exact-core", "F:Diatomic", "diatomic",
       "the exact-core prediction vs the solver on the F:Diatomic grid: the light particles' response",
       diatomic_jobs, DIATOMIC_MEASURES + EXACT_MEASURES, tables=_exact_core_tables)
def diatomic_exact_core(quick: bool, results: list[dict], tables: list[dict]) -> Output:
    grid = _diatomic_params(quick)[0]
    groups = [(f"$\\delta = {d:g}$", [r for r in results if r["config"]["delta"] == d]) for d in grid["delta"]]
    path = exact_core_figure(groups, "diatomic_exact_core")
    intro = ("In the diatomic chain the light particles' own equation is nonlinear (e:diatomic1): each sits between "
             "two contacts, so its frequency follows the core's compression and the singulant is not linear in $\\xi$ "
             "(e:chisquare). With every correction the prediction is the light particles' linear response, by "
             "variation of parameters on its solutions with the heavy particles' recoil, integrated from their "
             "Liouville-Green form (the local stiffness's square root over $c$ is the singulant's derivative, "
             "e:chiint), driven by the light equation's residual on the outer expansion's core: the light offset "
             "solved from the light equation with its inertia from the previous order (2:govern2), the heavy strain "
             "by Newton's method at each order, truncated where the orders stop converging; the far field matched "
             "to the resonance. Without the outer expansion it is the woodpile's residue linearised about the rest "
             "state on the $\\eta = 0$ core, which holds none of the compression-dependent frequency.")
    cap = ("(F:Diatomic) The exact-core prediction over the solver's tail at every point the solver resolves "
           "(shaded: $\\pm 10\\%$; dotted: $\\eta = 0.25$), with every correction and with the corrections taken off one by one.")
    configs = _core_configs(quick)
    structure = structure_table(DIATOMIC, configs, tables[:len(configs)], STRUCTURE_CAPTION)
    turning = turning_point_table(configs, [t["turning_points"] for t in tables[len(configs):]])
    body = ("\\section{The exact core and the diatomic tail}\n" + intro + "\n\n"
            + exact_core_table(groups, lambda r: abs(r["predicted_amplitude"]), "$|$formula$|$ (e:diatomicamp)", None)
            + "\n\n" + misses_text(groups, None) + "\n\n" + latex.figure(path, cap) + "\n\n" + structure
            + "\n\n" + turning)
    return Output(body, [path], {}, misses_text(groups, None))


TURNING_CAPTION = (
    "(Late-order singularities of the exact core.) The light response's turning point $\\xi_*$ on the exact "
    "$\\eta = 0$ core at $\\delta = " + f"{CORE_DELTA:g}" + "$, its singulant $\\chi_0$ and $\\Lambda$, the zero spacing $\\pi/|\\mathrm{Im}\\,\\chi_0|$ "
    "in $1/\\eta$, and the tail the singular points switch on over the same core's linear response (DOP853).")
TURNING_METHOD = (
    "The light response's turning point is where the exact $\\eta = 0$ core (at the loaded speed), continued off "
    "the real axis by its resolved Fourier series, reaches $r = 2\\delta$ and the light contacts' stiffness "
    "$3(\\delta - r/2)^{1/2}$ (e:chisquare) vanishes. The outer terms of 2:govern2 are singular there while the "
    "core is analytic (its own singularities, $r - 2\\delta \\sim (\\xi - \\xi_*)^{7/2}$ and their images two "
    "sites apart, are weaker): the late-order terms are born there with $\\beta = -17/10$ and $\\Lambda = U F "
    "\\zeta^2 \\chi^\\beta \\sqrt{\\chi'}/c^2$ (the inner problem, derive.inner; $U$ closed and, from the "
    "recurrence alone, Richardson-extrapolated: their difference is the table's last column), not at the KdV "
    "core's poles. $\\chi_0$ is the singulant from $\\xi_*$ to the centre. The asymptotic column is the tail the "
    "turning points and the forcing's branch points at $\\xi_* \\pm 2$ (where a heavy neighbour's contact opens; "
    "their own inner problem, derive.inner) switch on at $\\eta$ on this core, over the same core's linear "
    "response integrated by DOP853. On an entire model core that ratio tends to 1 as $1 - C\\eta$ and on a model "
    "branch point of the forcing as $1 + a(\\phi + 1)\\eta/\\chi'$ (tests); here its distance from 1 is of that "
    "size (the next order is not computed).")


def turning_point_table(configs: list, found: list[dict | None]) -> str:
    """How the light response's turning point is found (``TURNING_METHOD``), then its table on each
    configuration's exact core (``found``: each one's ``Chain.turning_points``, None where there is none)."""
    rows = []
    for cfg, t in zip(configs, found):
        if t is None:
            rows.append([f"${cfg.eps:g}$"] + ["--"] * 7)
            continue
        z, chi, lam = (complex(*t[key]) for key in ("location", "chi0", "Lambda"))
        rows.append([f"${cfg.eps:g}, {cfg.eta:g}$", f"${z.real:.4f} + {z.imag:.4f}\\,i$",
                     latex.number(t["continuation_error"], 2), f"${chi.real:.4f} {chi.imag:+.4f}\\,i$",
                     f"{t['zero_spacing']:.4f}", f"{abs(lam):.4f}", f"{t['ratio']:.3f}",
                     latex.number(t["universal_error"], 2)])
    return TURNING_METHOD + "\n\n" + latex.table(
        ["$\\epsilon, \\eta$", "$\\xi_*$", "$r$ error", "$\\chi_0$", "spacing", "$|\\Lambda|$", "asym./exact",
         "$U$ error"], rows, TURNING_CAPTION, "lrrrrrrr")
