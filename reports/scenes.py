"""Scenes: each one figure of the report, declaring what it needs and building only that.

A scene is a function registered under a name; it receives ``quick`` (a coarser, representative
version) and writes its files under ``reports/build/``. Simulations go through the on-disk cache.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

from . import woodpile  # noqa: E402

BUILD = Path(os.environ.get("NANOPTERA_BUILD", "reports/build"))  # relative to the working directory
SCENES: dict[str, tuple[str, Callable[[bool], list[Path]]]] = {}


def scene(name: str, summary: str):
    def deco(fn):
        SCENES[name] = (summary, fn)
        return fn
    return deco


def _save(fig, stem: str) -> list[Path]:
    BUILD.mkdir(parents=True, exist_ok=True)
    paths = [BUILD / f"{stem}.pdf", BUILD / f"{stem}.png"]
    for p in paths:
        fig.savefig(p, dpi=150, bbox_inches="tight")
    plt.close(fig)
    return paths


@scene("woodpile-timeseries", "f:numerics: relative displacement of one light particle (alpha=1.5, eta=0.4, delta=5, eps=0.3)")
def timeseries(quick: bool) -> list[Path]:
    from numerics.simulate import SimulationConfig, simulate
    a, d, e, h = 1.5, 5.0, 0.3, 0.4
    cfg = SimulationConfig(a, d, e, h, t_final=300.0 if quick else 400.0, sample_dt=0.05)
    p = woodpile.profiles(a, d, e)
    rec = simulate(cfg, p.u0, p.du0, p.v0, p.dv0, p.c)
    cell = int(cfg.sites / 4 + 60)  # 60 cells ahead of the initial pulse
    r2 = rec.signal[:, cell]
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(10, 3.4))
    ax.plot(rec.times, r2, lw=0.8)
    ax.set(xlabel="$t$", ylabel=f"$r_2({cell - cfg.sites // 4}, t)$", title=r"$\alpha=1.5,\ \eta=0.4,\ \delta=5,\ \epsilon=0.3$")
    after = rec.times > rec.times[np.argmin(r2)] + 20 / e / 1.8
    zoom.plot(rec.times[after], r2[after], lw=0.6)
    zoom.set(xlabel="$t$", title="after the pulse (ringing and tail)")
    return _save(fig, "woodpile_timeseries")


def _panel_grid(quick: bool) -> tuple[list[float], np.ndarray]:
    return [0.2, 0.25, 0.3], (np.array([0.17, 0.22, 0.3]) if quick else np.linspace(0.15, 0.4, 8))


@scene("woodpile-panel", "F:Woodpile, one panel: alpha=1.5, delta=10, eps in {0.2, 0.25, 0.3}, k=1")
def woodpile_panel(quick: bool) -> list[Path]:
    from numerics.simulate import SimulationConfig
    a, d, k = 1.5, 10.0, 1.0
    eps_list, etas = _panel_grid(quick)
    cfgs = [SimulationConfig(a, d, e, float(h), k) for e in eps_list for h in etas]
    results = []
    for cfg in tqdm(cfgs, desc="woodpile panel", unit="run"):
        results.append(woodpile.simulate_and_measure(cfg, progress=False))
    fig, (ax, rat) = plt.subplots(1, 2, figsize=(10, 3.8))
    fine = np.linspace(etas.min(), etas.max(), 200)
    for i, e in enumerate(eps_list):
        col = f"C{i}"
        pred = [woodpile.predict(a, d, e, h, k)["amplitude"] for h in fine]
        ax.semilogy(fine, pred, color=col, label=fr"asymptotic, $\epsilon={e}$")
        rows = [r for r in results if r["config"]["eps"] == e]
        ok = [r for r in rows if r["resolved"]]
        bad = [r for r in rows if not r["resolved"]]
        ax.semilogy([r["config"]["eta"] for r in ok], [r["amplitude_v"] for r in ok], "o", color=col)
        ax.semilogy([r["config"]["eta"] for r in bad], [r["noise_floor"] for r in bad], "v", mfc="none", color=col)
        rat.semilogy([r["config"]["eta"] for r in ok], [r["ratio_nominal"] for r in ok], "o-", color=col, label=fr"nominal, $\epsilon={e}$")
        rat.semilogy([r["config"]["eta"] for r in ok], [r["ratio_measured"] for r in ok], "s--", color=col, mfc="none", label="measured $c$, $\\epsilon$")
    edge = 2 * np.sqrt(a * d ** (a - 1))  # heavy-chain acoustic band edge 2 sqrt(K) (linear chain)
    for axis in (ax, rat):
        axis.axvline(np.sqrt(k) / edge, color="k", ls=":", lw=0.8)
    ax.set(xlabel=r"$\eta$", ylabel="tail amplitude of $v$", title=r"$\alpha=1.5,\ \delta=10,\ k=1$ (open: unresolved, at floor)")
    rat.set(xlabel=r"$\eta$", ylabel="formula / simulation", title=r"dotted: $\sqrt{k}/\eta$ = band edge")
    ax.legend(fontsize=7)
    rat.legend(fontsize=6)
    BUILD.mkdir(parents=True, exist_ok=True)
    data = BUILD / "woodpile_panel.json"
    data.write_text(json.dumps(results, indent=1))
    return _save(fig, "woodpile_panel") + [data]


@scene("diatomic-singularities", "f:singularity: singularities of v_0 nearest the real axis (delta=5, eps=0.5)")
def diatomic_singularities(quick: bool) -> list[Path]:
    from derive import singulant
    from derive.diatomic import derive as derive_diatomic
    from derive.models import eps as eps_sym
    e = 0.5
    d = derive_diatomic()
    zeros, _ = singulant.quartic_zeros_and_poles(singulant.derive_singulant().quartic, e)
    fig, ax = plt.subplots(figsize=(5, 4))
    for s in d.singularities:
        z = complex(s.location.subs(eps_sym, e))
        ax.plot(z.real, z.imag, "kx", ms=9)
        ax.annotate(s.label.replace("xi_", r"$\xi_{") + "}$", (z.real, z.imag), xytext=(6, 6), textcoords="offset points")
    for z in zeros:
        ax.plot([z.real, -z.real], [z.imag, z.imag], "o", mfc="none", color="C1")
    ax.plot([], [], "o", mfc="none", color="C1", label=r"zeros of $\chi'^4$ (branch points)")
    ax.axhline(0, color="k", lw=0.6)
    ax.set(xlabel=r"Re $\xi$", ylabel=r"Im $\xi$", title=r"poles of $v_0$ (e:xi), $\epsilon = 0.5$")
    ax.legend(fontsize=7, loc="center right")
    return _save(fig, "diatomic_singularities")


@scene("diatomic-contour", "f:contour: the contour for chi_{1-} and Re/Im chi on the real axis (delta=5, eps=0.5)")
def diatomic_contour(quick: bool) -> list[Path]:
    import mpmath
    from derive import singulant
    from derive.diatomic import profiles as derived_profiles
    d_, e = 5.0, 0.5
    c = float(derived_profiles().c_eps(d_, e))
    start = mpmath.mpc(-1, np.pi / e)
    x_end = -6.0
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
    return _save(fig, "diatomic_contour")


@scene("diatomic-lambda", "f:Lambda: partial values of Lambda_1- c^2/delta^(3/2) against j, Richardson limit, paper's 38.41")
def diatomic_lambda(quick: bool) -> list[Path]:
    from derive import inner
    est = inner.diatomic_lambda()
    parts = inner.diatomic_partial_lambdas(inner.diatomic_inner(), 150 if quick else 400, dps=40)
    j = np.arange(1, len(parts) + 1)
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.plot(j, [float(p) for p in parts], ".", ms=3, label=r"$\Lambda_{\rm approx} c^2/\delta^{3/2}$ (e:Lambda)")
    ax.axhline(float(est.value), color="k", ls="--", label=f"Richardson limit {float(est.value):.10f}")
    ax.axhline(38.41, color="C3", ls=":", label="paper: 38.41")
    ax.set(xlabel="$j$", ylim=(38.3, 38.7), title="convergence of the inner-problem constant")
    ax.legend(fontsize=7)
    return _save(fig, "diatomic_lambda")


def _diatomic_grid(quick: bool) -> tuple[list[float], np.ndarray]:
    return ([0.5], np.array([0.34, 0.38, 0.42])) if quick else ([0.4, 0.5, 0.6], np.linspace(0.17, 0.45, 15))


@scene("diatomic-panel", "F:Diatomic, one panel: delta=5, eps in {0.4, 0.5, 0.6}: amplitude with interference, anti-resonances")
def diatomic_panel(quick: bool) -> list[Path]:
    from numerics.simulate import SimulationConfig
    from . import diatomic
    d_ = 5.0
    eps_list, etas = _diatomic_grid(quick)
    cfgs = [SimulationConfig(diatomic.ALPHA, d_, e, float(h), chain="diatomic") for e in eps_list for h in etas]
    results = [diatomic.simulate_and_measure(cfg, progress=False) for cfg in tqdm(cfgs, desc="diatomic panel", unit="run")]
    fine = np.linspace(0.15, 0.45, 600)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for i, e in enumerate(eps_list if not quick else [0.4, 0.5, 0.6]):
        col = f"C{i}"
        preds = [diatomic.predict(d_, e, h) for h in fine]
        ax.semilogy(fine, [abs(p["amplitude"]) for p in preds], color=col, label=fr"derived phase, $\epsilon={e}$")
        ax.semilogy(fine, [abs(p["amplitude_paper_phase"]) for p in preds], color=col, ls=":", lw=0.8)
        anti = diatomic.predicted_antiresonances(d_, e, 0.15, 0.45)
        for h in anti["derived"]:
            ax.axvline(h, color=col, lw=0.5, ls="--")
        rows = [r for r in results if r["config"]["eps"] == e]
        ok = [r for r in rows if r["amplitude_v"] is not None]
        bad = [r for r in rows if r["amplitude_v"] is None]
        ax.semilogy([r["config"]["eta"] for r in ok], [r["amplitude_v"] for r in ok], "o", color=col)
        ax.semilogy([r["config"]["eta"] for r in bad], [max(r["noise_floor"], r["raw_amplitude_v"]) for r in bad],
                    "v", mfc="none", color=col)
    ax.set(xlabel=r"$\eta$", ylabel="tail amplitude of $v$", ylim=(1e-14, 1e-2),
           title=r"$\delta=5$; dotted: paper's phase $+\pi/4$; dashed: derived anti-resonances; open: unresolved")
    ax.legend(fontsize=7, loc="lower right")
    BUILD.mkdir(parents=True, exist_ok=True)
    data = BUILD / "diatomic_panel.json"
    data.write_text(json.dumps(results, indent=1))
    return _save(fig, "diatomic_panel") + [data]
