"""``nanoptera bench``: speed against error for every integrator (work-precision), and timings of the
predict path and the nanopteron solver.

For each of :func:`cases` every scheme runs at several steps a period (``solve_ivp`` at several
tolerances) from the same leading-order wave; each point records the relative error of the tail
amplitude of ``v`` against a Blanes-Moan reference (:func:`reference`), an energy error
(:func:`energy_error`), wall time and force evaluations, with the numpy kernel and, where numba is
installed, the compiled one (same errors bit for bit: ``summary.compiled_speedup.identical_errors``).
Also timed: ``nanoptera predict`` on a warm cache (:func:`predict_timings`) and the solver
(:func:`solver_against_runs`, :func:`solver_grid`). Timings are printed, never asserted.
"""
from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass, replace

import numpy as np

from nanoptera.numerics import compiled
from nanoptera.numerics.batch import Batch
from nanoptera.numerics.chains import Diatomic, Woodpile
from nanoptera.numerics.integrators import EXACT_LINEAR, SCHEMES, SPLITTINGS, Counter, force_for
from nanoptera.numerics.control import Profiles, RunController
from nanoptera.numerics.measure import SiteTailMeasurement, TailBranch, TailMeasurement, measure_tail_sites
from nanoptera.numerics.simulate import Record, Simulation, SimulationConfig

from .cache import plain
from .output import strict
from .registry import DIATOMIC, WOODPILE, chain
from .scenes.base import BUILD, EXACT_ETA_MAX

REF_STEPS = 48.0  # Blanes-Moan steps a period for the reference (its error estimate: reference())
TARGET = 1e-4  # tail-amplitude error at which force evaluations are compared


@dataclass(frozen=True)
class Case:
    name: str
    cfg: SimulationConfig


def cases(quick: bool) -> list[Case]:
    """Easy: a tail far above its noise floor at moderate stiffness (woodpile delta = 10, eta = 0.25,
    even at the quick M = 512); hard: stiffer light particles and a smaller tail (woodpile delta = 5,
    eta = 0.2, sqrt(k)/eta just above the acoustic band; diatomic eta = 0.36, midway in 1/eta between
    two anti-resonances, so that its tail is small but far enough from a zero to converge with the
    step to below TARGET). The diatomic runs are sampled as the report samples them
    (``reports.diatomic.Diatomic.config``)."""
    size = dict(sites=512, t_final=400.0) if quick else dict(sites=1024, t_final=1600.0)
    # quick diatomic: long enough at M = 512 for a steady tail (the report's test: its first 3/4 within 1%)
    size_d = dict(size, t_final=500.0) if quick else size
    return [Case("woodpile-easy", WOODPILE.config(10.0, 0.3, 0.25, 1.5, **size)),
            Case("woodpile-hard", WOODPILE.config(5.0, 0.3, 0.2, 1.5, **size)),
            Case("diatomic-easy", DIATOMIC.config(5.0, 0.5, 0.5, **size_d)),
            Case("diatomic-hard", DIATOMIC.config(5.0, 0.5, 0.36, **size_d))]


def settings(quick: bool) -> dict[str, list[float]]:
    """Steps a period (fixed-step schemes, above each one's stability limit) or rtol (solve_ivp)."""
    if quick:
        return {"verlet": [10, 20, 40, 80, 160], "yoshida4": [6, 12, 24], "blanes_moan4": [3, 6, 12, 24],
                "resonator": [10, 20, 40, 80], "resonator4": [6, 12, 24], "dop853": [1e-6, 1e-8, 1e-10],
                "rk45": [1e-6, 1e-8]}
    return {"verlet": [10, 20, 40, 80, 160, 320], "yoshida4": [6, 12, 24, 48],
            "blanes_moan4": [3, 6, 12, 24, 48], "resonator": [10, 20, 40, 80, 160],
            "resonator4": [6, 12, 24, 48], "dop853": [1e-6, 1e-8, 1e-10, 1e-12], "rk45": [1e-6, 1e-8, 1e-10]}


def configure(cfg: SimulationConfig, scheme: str, setting: float) -> SimulationConfig:
    if scheme in SPLITTINGS:
        return replace(cfg, integrator=scheme, dt_per_period=float(setting))
    return replace(cfg, integrator=scheme, rtol=float(setting))


def wave(cfg: SimulationConfig) -> tuple[Profiles, tuple]:
    prof = chain(cfg.chain).profiles(cfg)
    return prof, (prof.u0, prof.du0, prof.v0, prof.dv0, prof.c)


def integrate(cfg: SimulationConfig) -> Simulation:
    sim = Simulation.start(cfg, *wave(cfg)[1])
    sim.advance(cfg.t_final, progress=False)
    return sim


def candidates(cfg: SimulationConfig) -> TailBranch:
    """The chain's tail branch (its candidate wavenumbers at a pulse speed), as its adapter gives it."""
    return chain(cfg.chain).branch(cfg)


def tail(cfg: SimulationConfig, rec: Record) -> TailMeasurement:
    """The tail of ``v`` on a whole run, measured as ``numerics.control.RunController.run_until_steady`` does."""
    return RunController(wave(cfg)[0], candidates(cfg), False).measure_record(rec, cfg.eps, cfg.lattice().tail_to_v)[1]


def tail_sites(cfg: SimulationConfig, rec: Record) -> SiteTailMeasurement:
    """The same tail by the second, independent measurement (site by site in time, no pulse locator)."""
    prof = wave(cfg)[0]
    return measure_tail_sites(rec, candidates(cfg), prof.width, cfg.lattice().tail_to_v, prof.settle, prof.bandwidth)


def absolute_state(chain: Woodpile | Diatomic, r: np.ndarray,
                   pr: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Absolute ``u``, ``v``, their velocities and the twist (``u(n + M) = u(n) + twist``) of a relative
    state, with the first particle at 0 and the centre of mass at rest. The woodpile's rows are the
    differences of ``u`` and of ``v``; the diatomic's interleave, and their site-ordered strains
    (:meth:`Diatomic.strain`) are the differences of the particles ``u(0), v(1), u(2), ...``."""
    cum = lambda y: np.concatenate([np.zeros((*y.shape[:-1], 1)), np.cumsum(y, axis=-1)[..., :-1]], axis=-1)
    if isinstance(chain, Diatomic):
        rows = lambda y: cum(chain.strain(y)[1]).reshape(-1, 2).T  # particle 2n + j in row j
        x, p, twist = rows(r), rows(pr), float(np.sum(r))
    else:
        x, p, twist = cum(r), cum(pr), float(np.sum(r[0]))
    mass = np.array([[1.0], [chain.eta**2]])
    p -= np.sum(mass * p) / (np.sum(mass) * p.shape[-1])
    return x, p, twist


def energy_error(cfg: SimulationConfig, sites: int = 128, t: float = 50.0) -> float | None:
    """Largest relative energy error over ``t`` of the chain in absolute coordinates, no window, at
    the scheme's step (the springs' accelerations are removed for the exact-linear splittings); None
    for an adaptive scheme, whose energy error follows its tolerance and is not measured."""
    if cfg.rtol is not None:
        return None
    chain = cfg.lattice()
    x, p, twist = absolute_state(chain, *chain.initial_state(*wave(cfg)[1], sites, sites / 2))
    full = lambda y: chain.absolute(y, twist)
    accel = force_for(chain, cfg.integrator)
    if accel.flow is not None:
        accel = Counter(lambda y: full(y) + np.stack([chain.k * (y[0] - y[1]), -chain.k * (y[0] - y[1]) / chain.eta**2]),
                        flow=accel.flow)
    else:
        accel = full
    dt = Simulation.start(replace(cfg, sites=sites), *wave(cfg)[1]).dt
    scheme = SCHEMES[cfg.integrator]
    e0, worst = chain.energy_absolute(x, p, twist), 0.0
    for _ in range(int(t)):
        x, p, _, _ = scheme(accel, x, p, 1.0, dt, None)
        worst = max(worst, abs(chain.energy_absolute(x, p, twist) - e0) / e0)
    return worst


def error(value: float, ref: float) -> float:
    return float(abs(value - ref) / abs(ref))


def reference(case: Case) -> tuple[TailMeasurement, SiteTailMeasurement, float]:
    """Blanes-Moan at REF_STEPS: its tail by both measurements, and the error estimate of the first
    from REF_STEPS/2 (difference / (2^4 - 1))."""
    fine, half = (integrate(configure(case.cfg, "blanes_moan4", s)) for s in (REF_STEPS, REF_STEPS / 2))
    ref = tail(case.cfg, fine.record())
    return ref, tail_sites(case.cfg, fine.record()), error(tail(case.cfg, half.record()).amplitude_v, ref.amplitude_v) / 15.0


def timed_kernels() -> tuple[str, ...]:
    """The kernels the bench times: numpy, and the compiled one where numba is installed (asked
    here, not at import: importing numba is slow, and only a bench run needs it)."""
    return ("numpy", "compiled") if compiled.available() else ("numpy",)


def kernels(cfg: SimulationConfig) -> tuple[str, ...]:
    """The kernels a run of ``cfg`` is timed with: numpy, and the compiled one where it applies."""
    return tuple(k for k in timed_kernels() if k == "numpy" or
                 compiled.unsupported(cfg.lattice(), cfg.integrator, cfg.precision) is None)


def series(p: dict) -> str:
    """A point's curve: its scheme, and the kernel when it is not numpy."""
    return p["scheme"] if p.get("kernel", "numpy") == "numpy" else f"{p['scheme']}-{p['kernel']}"


def point(case: Case, scheme: str, setting: float, ref: float, kernel: str = "numpy",
          ref_sites: float | None = None) -> dict:
    """One run of ``scheme`` at ``setting`` with ``kernel``: its tail-amplitude error against ``ref``
    (``amplitude_v``: for the diatomic chain its magnitude, as the report's amplitude, not its sign;
    and, given ``ref_sites``, the second measurement's against the reference's second measurement),
    energy error (fixed-step schemes), cost."""
    cfg = replace(configure(case.cfg, scheme, setting), kernel=kernel)
    sim = integrate(cfg)
    rec = sim.record()
    sites = {} if ref_sites is None else {"error_sites": error(tail_sites(cfg, rec).amplitude_v, ref_sites)}
    return {"case": case.name, "scheme": scheme, "kernel": kernel, "setting": setting, "dt": rec.dt,
            "steps": rec.steps, "force_evals": rec.force_evals, "wall_s": rec.wall_s, **sites,
            "error": error(tail(cfg, rec).amplitude_v, ref), "energy_error": energy_error(cfg),
            "ns_per_site_step": 1e9 * rec.wall_s / max(rec.steps, 1) / (2 * sim.x.shape[-1])}


def run_batched(cfg: SimulationConfig, size: int, kernel: str = "numpy") -> tuple[Record, Batch, float]:
    """``size`` members over eps from ``cfg``'s (Verlet at its steps a period) as one batch, and the
    same members one at a time at the batch's step, all with ``kernel``: the first member's record,
    the batch, and the wall time per run one at a time."""
    cfgs = [replace(cfg, eps=cfg.eps * (1 - 0.02 * j), kernel=kernel) for j in range(size)]
    batch = Batch.start(cfgs, [wave(c)[1] for c in cfgs])
    batch.advance(cfg.t_final)
    singles = [integrate(replace(c, dt=batch.dt)) for c in cfgs]
    return batch.records()[0], batch, sum(s.wall_s for s in singles) / size


def batched_points(case: Case, ref: float, size: int, kernel: str = "numpy") -> tuple[dict, dict]:
    """Verlet at 40 steps a period, ``size`` members over eps (the case's first), with ``kernel``:
    the first member's error and wall-time share, and the speedup (wall per run one at a time over
    batched) with, for numpy, its limit: one run's cost over a member's numpy passes at the batch's
    array size (no call overhead left at all; ``PASSES_PER_SITE``), what batching could reach
    without fusing passes (the compiled kernel fuses them, so the bound is numpy's only)."""
    rec, batch, one_at_a_time = run_batched(case.cfg, size, kernel)
    per_site_step = lambda wall: 1e9 * wall / rec.steps / (2 * batch.x.shape[-1])
    pt = {"case": case.name, "scheme": f"verlet-batched-{size}", "kernel": kernel, "setting": 40.0,
          "dt": rec.dt, "steps": rec.steps, "force_evals": rec.force_evals, "wall_s": rec.wall_s,
          "error": error(tail(case.cfg, rec).amplitude_v, ref), "one_at_a_time_wall_s": one_at_a_time,
          "ns_per_site_step": per_site_step(rec.wall_s)}
    single = per_site_step(one_at_a_time)
    out = {"speedup": one_at_a_time / rec.wall_s, "members": size, "sites": case.cfg.sites,
           "one_at_a_time_ns_per_site_step": single, "batched_ns_per_site_step": pt["ns_per_site_step"]}
    if kernel == "numpy":
        rates = machine_rates(batch.x.size)
        passes = PASSES_PER_SITE * rates["simple"] + SQRT_PER_SITE * rates["sqrt"]
        out |= {"numpy_pass_bound_ns": passes, "speedup_limit": single / passes}
    return pt, out


BATCH_SITES = (128, 256, 512, 1024, 2048)  # domains at which the batch speedup is measured


def batched_speedup_by_sites(case: Case, size: int, kernel: str = "numpy",
                             t: float = 50.0) -> dict[int, float]:
    """Wall time per run one at a time over batched, by domain size (short runs): what a batch saves
    is the per-call overhead of one run, so the speedup falls as the arithmetic of a run grows."""
    out = {}
    for M in BATCH_SITES:
        rec, _, one_at_a_time = run_batched(replace(case.cfg, sites=M, t_final=t), size, kernel)
        out[M] = one_at_a_time / rec.wall_s
    return out


def cost_at(points: list[dict], key: str, order: int, target: float = TARGET) -> tuple[float | None, bool]:
    """``key`` (force_evals or wall_s) where the log-log work-precision curve crosses ``target``, and
    whether it was extrapolated: a curve that stays above ``target`` is continued from its last two
    points when their slope is within 15% of ``-order`` (the scheme is in its asymptotic regime)."""
    pts = sorted((p for p in points if p["error"] > 0), key=lambda p: p[key])
    line = lambda a, b: (np.log(target) - np.log(a["error"])) / (np.log(b["error"]) - np.log(a["error"]))
    at = lambda a, b, s: float(np.exp(np.log(a[key]) + s * (np.log(b[key]) - np.log(a[key]))))
    for a, b in zip(pts, pts[1:]):
        if a["error"] >= target > b["error"]:
            return at(a, b, line(a, b)), False
    if len(pts) >= 2 and pts[-1]["error"] > target:
        a, b = pts[-2:]
        slope = np.log(b["error"] / a["error"]) / np.log(b["force_evals"] / a["force_evals"])
        if abs(slope + order) < 0.15 * order:
            return at(a, b, line(a, b)), True
    return None, False


def machine_rates(n: int = 2048, repeat: int = 2000) -> dict:
    """ns per element of one simple numpy operation and of a square root on arrays of ``n`` (in cache)."""
    a, b, c = np.random.default_rng(0).random((3, n)) + 1.0
    rate = {}
    for name, op in (("simple", lambda: np.add(a, b, out=c)), ("sqrt", lambda: np.sqrt(a, out=c))):
        start = time.perf_counter()
        for _ in range(repeat):
            op()
        rate[name] = 1e9 * (time.perf_counter() - start) / repeat / n
    return rate


# numpy passes over the state per site (entry) in one woodpile Verlet step, counted in
# Woodpile.relative (10 per cell, 5 an entry: the contact's shift, clip and product, the neighbour
# differences (a product and two passes of slices), the spring's four), the one kick and the drift
# (a product and a sum each: 4), the window (argmin and two products: 2.5; its recomputation when
# the pulse moves to another bond is left out), plus one sqrt per cell (alpha = 3/2)
PASSES_PER_SITE = 11.5
SQRT_PER_SITE = 0.5


def ns_per_site_step(cfg: SimulationConfig, t: float = 20.0) -> float:
    """Wall time per site per step of a short run of ``cfg`` (after a first unit of warm-up)."""
    sim = Simulation.start(cfg, *wave(cfg)[1])
    sim.advance(1.0, progress=False)
    steps, wall = sim.steps, sim.wall_s
    sim.advance(t, progress=False)
    return 1e9 * (sim.wall_s - wall) / (sim.steps - steps) / sim.x.size


def cost_summary(points: list[dict], case: Case) -> dict:
    """Verlet's measured cost per site and step against the numpy passes it needs, and the cost of
    the extended-precision (longdouble) state on the same run."""
    rates = machine_rates(2 * case.cfg.sites)
    verlet = [p for p in points if p["case"] == case.name and series(p) == "verlet"]
    measured = float(np.median([p["ns_per_site_step"] for p in verlet]))
    bound = PASSES_PER_SITE * rates["simple"] + SQRT_PER_SITE * rates["sqrt"]
    double, extended = (ns_per_site_step(replace(case.cfg, precision=p, kernel="numpy"))
                        for p in ("double", "longdouble"))
    fused = ns_per_site_step(replace(case.cfg, kernel="compiled")) if "compiled" in timed_kernels() else None
    return {"case": case.name, "measured_ns_per_site_step": measured, "numpy_pass_bound_ns": bound,
            "compiled_ns_per_site_step": fused,
            "rates_ns_per_element": rates, "passes_per_site": PASSES_PER_SITE,
            "sqrt_per_site": SQRT_PER_SITE, "distance": measured / bound,
            "longdouble": {"double_ns_per_site_step": double, "longdouble_ns_per_site_step": extended,
                           "cost_ratio": extended / double,
                           "unit_roundoff": {"double": float(np.finfo(float).eps),
                                             "longdouble": float(np.finfo(np.longdouble).eps)}}}


def benchmark(quick: bool, progress=print) -> dict:
    points, refs, tails, speedups, by_sites = [], {}, {}, {}, {}
    for case in cases(quick):
        ref, ref_sites, refs[case.name] = reference(case)
        difference = error(ref_sites.amplitude_v, ref.amplitude_v)
        tails[case.name] = {"amplitude_v": ref.amplitude_v, "noise_floor": ref.noise_floor,
                            "resolved": ref.resolved, "wavenumber": ref.wavenumber,
                            "amplitude_v_sites": ref_sites.amplitude_v, "sites_resolved": ref_sites.resolved,
                            "measurements_difference": difference}
        progress(f"{case.name}: reference tail {ref.amplitude_v:.3e} (floor {ref.noise_floor:.1e}, "
                 f"resolved {ref.resolved}), error estimate {refs[case.name]:.2e}; site by site "
                 f"{ref_sites.amplitude_v:.3e}, {difference:.1e} apart")
        for scheme, values in settings(quick).items():
            if scheme in EXACT_LINEAR and not hasattr(case.cfg.lattice(), "resonator_flow"):
                continue  # a chain without a linear part to solve exactly
            for v, kernel in ((v, k) for v in values for k in kernels(configure(case.cfg, scheme, v))):
                points.append(point(case, scheme, v, ref.amplitude_v, kernel, ref_sites.amplitude_v))
                progress(f"  {series(points[-1]):23s} {v:8.2g}  error {points[-1]['error']:.2e}  "
                         f"evals {points[-1]['force_evals']:8d}  wall {points[-1]['wall_s']:7.2f}s")
        if case.name == "woodpile-easy":
            for kernel in timed_kernels():
                pt, speedups[kernel] = batched_points(case, ref.amplitude_v, 8 if quick else 16, kernel)
                points.append(pt)
                by_sites[kernel] = batched_speedup_by_sites(case, 8 if quick else 16, kernel)
    return {"quick": quick, "points": points, "reference_error": refs, "reference_tail": tails,
            "summary": summarise(points, refs, speedups, cases(quick)[0]) | {"batched_speedup_by_sites": by_sites}}


def summarise(points: list[dict], refs: dict, speedups: dict, costed: Case) -> dict:
    """Force evaluations of each fixed-step scheme at tail-amplitude error ``TARGET``, per case, and
    Verlet's over the cheapest other scheme's (the headline ratio: its smallest over the cases); the
    batch's speedup with each kernel (``batched_speedup`` is numpy's: batching against the numpy
    kernel one run at a time), and the compiled kernel's over numpy's on the same runs."""
    ratios, best, evals = {}, {}, {}
    for case in sorted({p["case"] for p in points}):
        curve = lambda s: [p for p in points if p["case"] == case and series(p) == s]
        costs = {s: cost_at(curve(s), "force_evals", SPLITTINGS[s].order) for s in SPLITTINGS if curve(s)}
        others = {s: c for s, (c, _) in costs.items() if s != "verlet" and c is not None}
        evals[case] = {s: {"force_evals": c, "extrapolated": x} for s, (c, x) in costs.items()}
        if costs["verlet"][0] is not None and others:
            best[case] = min(others, key=others.get)
            ratios[case] = costs["verlet"][0] / others[best[case]]
    return {"force_eval_ratio_at_1e-4": min(ratios.values()) if ratios else None,
            "force_eval_ratio_at_1e-4_by_case": ratios, "best_scheme_at_1e-4": best,
            "force_evals_at_1e-4": evals,
            "batched_speedup": speedups["numpy"]["speedup"] if "numpy" in speedups else None,
            "batched_speedup_limit": speedups.get("numpy"), "batched_by_kernel": speedups,
            "compiled_speedup": compiled_speedup(points),
            "reference_error": refs, "cost_per_site_step": cost_summary(points, costed)}


def compiled_speedup(points: list[dict]) -> dict:
    """Numpy's wall time over the compiled kernel's on the same run (case, scheme, setting), per case
    (the median over its runs) and for the batch (numpy's one at a time over the compiled batch's
    share: what a sweep gains against running the numpy kernel one run at a time)."""
    fused = {(p["case"], p["scheme"], p["setting"]): p for p in points if p.get("kernel") == "compiled"}
    pairs = [(p, fused[p["case"], p["scheme"], p["setting"]]) for p in points
             if p.get("kernel") == "numpy" and (p["case"], p["scheme"], p["setting"]) in fused]
    by_case = {c: float(np.median([a["wall_s"] / b["wall_s"] for a, b in pairs if a["case"] == c and
                                   "batched" not in a["scheme"]])) for c in sorted({a["case"] for a, _ in pairs})}
    batch = [a["one_at_a_time_wall_s"] / b["wall_s"] for a, b in pairs if "batched" in a["scheme"]]
    return {"by_case": by_case, "numpy_one_at_a_time_over_compiled_batch": batch[0] if batch else None,
            "identical_errors": all(a["error"] == b["error"] for a, b in pairs) if pairs else None}


def table(result: dict) -> str:
    head = (f"{'case':15s} {'scheme':27s} {'setting':>8s} {'error':>9s} {'sites':>9s} {'energy':>9s} {'evals':>9s} "
            f"{'wall s':>8s}")
    rows = [head]
    for p in result["points"]:
        cell = lambda key: f"{p[key]:9.2e}" if p.get(key) is not None else f"{'-':>9s}"
        rows.append(f"{p['case']:15s} {series(p):27s} {p['setting']:8.2g} {p['error']:9.2e} {cell('error_sites')} "
                    f"{cell('energy_error')} {p['force_evals']:9d} {p['wall_s']:8.2f}")
    return "\n".join(rows)


def figure(result: dict) -> list:
    """Relative error of the tail amplitude against force evaluations (top row) and wall time (bottom
    row), one column per case, the rows sharing their error axis. A scheme has one colour in every
    panel; its compiled kernel (same errors at the same evaluations, bit for bit) is drawn only
    against wall time, dashed; the batched runs are their own labelled series. One legend for the
    figure, outside the panels; the layout checked (reports.layout)."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogLocator, NullFormatter

    from . import layout
    names = sorted({p["case"] for p in result["points"]})
    colour = {s: f"C{i % 10}" for i, s in enumerate(sorted({p["scheme"] for p in result["points"]}))}
    every = {series(p): p["scheme"] for p in result["points"]}  # a curve's scheme: its colour
    fig, axes = plt.subplots(2, len(names), figsize=(3.6 * len(names) + 2.2, 6.4), squeeze=False, sharey="row",
                             layout="constrained")
    for j, case in enumerate(names):
        for curve in sorted({series(p) for p in result["points"] if p["case"] == case}):
            pts = [p for p in result["points"] if p["case"] == case and series(p) == curve and p["error"] > 0]
            batched = "batched" in curve
            compiled = curve.endswith("-compiled")
            style = "D" if batched else ("s--" if compiled else "o-")
            label = f"{curve} (per run)" if batched else curve
            for row, key in enumerate(("force_evals", "wall_s")):
                if row == 0 and compiled:
                    continue  # the numpy curve's points exactly
                axes[row, j].loglog([p[key] for p in pts], [p["error"] for p in pts], style, label=label,
                                    ms=5 if batched else 3, color=colour[every[curve]],
                                    mfc="none" if batched and compiled else None)
        axes[0, j].set(title=case, xlabel="force evaluations")
        axes[1, j].set(xlabel="wall time (s)")
        for ax in axes[:, j]:
            ax.axhline(TARGET, color="0.7", lw=0.8)
            ax.xaxis.set_major_locator(LogLocator(base=10, numticks=4))
            ax.xaxis.set_minor_formatter(NullFormatter())
    for ax in axes[:, 0]:
        ax.set_ylabel("relative error of the tail amplitude")
    handles: dict[str, object] = {}
    for ax in axes.flat:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    fig.legend(list(handles.values()), list(handles), loc="outside right upper", fontsize=7)
    layout.check(fig, "bench_work_precision")
    BUILD.mkdir(parents=True, exist_ok=True)
    paths = [BUILD / f"bench_work_precision.{ext}" for ext in ("pdf", "png")]
    for path in paths:
        fig.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(fig)
    return paths


PREDICT_ARGS = {"woodpile": ["--alpha", "1.5", "--delta", "5", "--eps", "0.3", "--eta", "0.4"],
                "diatomic": ["--delta", "5", "--eps", "0.5", "--eta", "0.3"]}
PREDICT_REPEATS = 3  # fresh processes timed after one that warms the cache; the fastest and the median reported
# what the predict path runs in a fresh process: the command, then whether SymPy was imported
_PREDICT = "import sys, runpy; sys.argv = ['nanoptera'] + sys.argv[1:]; " \
           "code = 0\ntry: runpy.run_module('nanoptera', run_name='__main__')\n" \
           "except SystemExit as e: code = e.code\nprint('sympy' in sys.modules, file=sys.stderr); sys.exit(code)"


def predict_timings() -> dict:
    """Wall time of ``nanoptera predict CHAIN`` in fresh processes with a warm derivation cache
    (``summary.predict_warm_s``), and whether SymPy was imported on that path."""
    import subprocess
    import sys
    out = {}
    for name, argv in PREDICT_ARGS.items():
        cmd = [sys.executable, "-c", _PREDICT, "predict", name, *argv, "--json"]
        subprocess.run(cmd, capture_output=True, check=True)  # warms the cache
        times, sympy = [], []
        for _ in range(PREDICT_REPEATS):
            start = time.perf_counter()
            done = subprocess.run(cmd, capture_output=True, text=True, check=True)
            times.append(time.perf_counter() - start)
            sympy.append(done.stderr.strip().splitlines()[-1] == "True")
        out[name] = {"fastest_s": min(times), "median_s": float(np.median(times)), "imports_sympy": any(sympy)}
    return out


SOLVER_WORKERS = 2  # the machine the timing target is for has 2 cores
QUICK_GRID = 24  # grid points per figure timed by the quick bench


def _solve_point(point: tuple) -> dict:
    """The solver at one grid point (a pool task): its wall time, resolved or not, or its error line;
    and the exact-core prediction there (``predict_exact``, every correction): its wall time and
    its ratio to the solver's tail (None where either gives none)."""
    name, d, e, h, a, k = point
    ad = chain(name)
    start = time.perf_counter()
    try:
        r = ad.nanopteron(d, h, ad.speed(d, e, a), a, k)
        out = {"wall_s": time.perf_counter() - start, "resolved": r["resolved"], "error": None}
    except ValueError as exc:
        return {"wall_s": time.perf_counter() - start, "resolved": False, "error": str(exc), "exact_wall_s": None,
                "exact_ratio": None, "eta": h}
    start = time.perf_counter()
    try:
        p = ad.predict_exact(ad.config(d, e, h, a, k))["amplitude"]
    except ValueError:
        p = None
    ratio = p / r["raw_amplitude_v"] if p is not None and r["resolved"] else None
    return out | {"exact_wall_s": time.perf_counter() - start, "exact_ratio": ratio, "eta": h}


def exact_summary(done: list[dict]) -> dict:
    """The exact-core prediction over a figure's points the solver resolves at eta <= 0.25: how many
    it predicts, how many within 10% and 2% of the solver, the largest and median deviation, and its
    median time a point."""
    resolved = [r for r in done if r["resolved"] and r["eta"] <= EXACT_ETA_MAX]
    dev = [abs(r["exact_ratio"] - 1) for r in resolved if r["exact_ratio"] is not None]
    walls = [r["exact_wall_s"] for r in done if r["exact_wall_s"] is not None]
    return {"points": len(resolved), "predicted": len(dev), "within_10pct": sum(d <= 0.1 for d in dev),
            "within_2pct": sum(d <= 0.02 for d in dev), "max_deviation": max(dev) if dev else None,
            "median_deviation": float(np.median(dev)) if dev else None,
            "per_point_s": float(np.median(walls)) if walls else None}


def solver_grid(quick: bool) -> dict:
    """The solver over every point of the F:Woodpile grids and F:Diatomic (nominal speeds; quick: the
    first ``QUICK_GRID`` points of each), timed on ``SOLVER_WORKERS`` processes: total wall time, per
    point, resolved and failed counts; and the exact-core prediction against it (:func:`exact_summary`)."""
    from concurrent.futures import ProcessPoolExecutor

    from .scenes.diatomic import diatomic_jobs
    from .scenes.woodpile import WOODPILE_GRIDS, woodpile_jobs
    figures = {f"F:Woodpile k={g.k:g}": woodpile_jobs(g, False) for g in WOODPILE_GRIDS}
    figures["F:Diatomic"] = diatomic_jobs(False)
    out = {}
    with ProcessPoolExecutor(SOLVER_WORKERS) as pool:
        list(pool.map(_solve_point, [("diatomic", 5.0, 0.5, 0.3, None, 1.0)] * SOLVER_WORKERS))  # warm the workers
        for label, jobs in figures.items():
            jobs = jobs[:QUICK_GRID] if quick else jobs
            pts = [(j.cfg.chain, j.cfg.delta, j.cfg.eps, j.cfg.eta, j.cfg.alpha, j.cfg.k) for j in jobs]
            start = time.perf_counter()
            done = list(pool.map(_solve_point, pts))
            total = time.perf_counter() - start
            out[label] = {"points": len(pts), "wall_s": total, "per_point_s": float(np.median([r["wall_s"] for r in done])),
                          "resolved": sum(r["resolved"] for r in done), "failed": sum(r["error"] is not None for r in done),
                          "errors": sorted({r["error"] for r in done if r["error"]})[:3], "exact_core": exact_summary(done)}
    return out


def solver_against_runs(quick: bool) -> dict:
    """Per case: the run the report plans to 1% (FIGURE_RUN) and the solver at the run's measured
    speed -- wall time per tail, their relative difference, and each one's accuracy (the run's error
    estimate; the solver's floor and precision), against which the timings are compared."""
    from .registry import FIGURE_RUN
    out = {}
    for case in cases(quick):
        ad = chain(case.cfg.chain)
        cfg = replace(case.cfg, **FIGURE_RUN)
        start = time.perf_counter()  # the whole planned run, every trial of its plan
        run = ad.measure(cfg, progress=False, use_cache=False)
        run_wall = time.perf_counter() - start
        solved = ad.nanopteron(cfg.delta, cfg.eta, run["speed"], cfg.alpha, cfg.k)
        if not solved["resolved"]:
            solved = ad.nanopteron(cfg.delta, cfg.eta, run["speed"], cfg.alpha, cfg.k, "long")
        out[case.name] = {"simulation_wall_s": run_wall, "simulation_error": run["error"],
                          "simulation_converged": run["converged"], "solver_wall_s": solved["wall_s"],
                          "solver_floor": solved["floor"], "solver_precision": solved["precision"],
                          "relative_difference": abs(solved["raw_amplitude_v"] / run["raw_amplitude_v"] - 1),
                          "speedup": run_wall / solved["wall_s"]}
    return out


def run(args: argparse.Namespace) -> int:
    """Run the benchmark; print the table and summary (or one JSON object); write JSON and figure."""
    quiet = lambda *_: None
    result = benchmark(args.quick, progress=quiet if args.json else print)
    result["summary"]["predict_warm_s"] = predict_timings()
    result["summary"]["solver"] = {"against_runs": solver_against_runs(args.quick), "grids": solver_grid(args.quick)}
    notes: list[str] = []
    clean = strict(result, "", notes) | {"warnings": notes}  # RFC 8259: what is not finite is null
    BUILD.mkdir(parents=True, exist_ok=True)
    (BUILD / "bench.json").write_text(json.dumps(clean, default=plain, allow_nan=False))
    paths = figure(result)
    if args.json:
        print(json.dumps(clean, default=plain, allow_nan=False))
    else:
        print(table(result))
        print(json.dumps(clean["summary"], indent=1, default=plain, allow_nan=False))
        for path in [BUILD / "bench.json", *paths]:
            print(path)
    return 0

