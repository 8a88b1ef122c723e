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
