"""The benchmark's costs: force evaluations where a work-precision curve reaches ``TARGET``, the
batch's speedup over runs one at a time (and numpy's bound on it), the compiled kernel's over
numpy's, and a Verlet step's cost per site against the numpy passes it needs.

A batch saves the per-call overhead of one run, so its speedup is bounded by one run's cost over
the arithmetic of its numpy passes at the batch's array size (``PASSES_PER_SITE``, counted in the
woodpile kernel); the same count, timed on this machine (:func:`machine_rates`), is how far a
run's measured cost is from what numpy could reach without fusing passes.
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from nanoptera.numerics.batch import Batch
from nanoptera.numerics.chains import Woodpile
from nanoptera.numerics.integrators import SPLITTINGS
from nanoptera.numerics.simulate import Record, Simulation, SimulationConfig

from .bench_c import NoCompiler, c_loop_ns_per_site_step
from .bench_runs import Case, error, integrate, series, tail, timed_kernels, wave

TARGET = 1e-4  # tail-amplitude error at which force evaluations are compared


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


C_LOOP_SITES = (512, 2048)  # domains at which a run's advance is read against the C loop: in cache, and past it


def against_c_loop(cfg: SimulationConfig) -> dict:
    """The whole advance (compiled where numba is installed, else numpy; window and samples
    included) against the plain C loop of its Verlet steps (:mod:`.bench_c`), on the same state and
    step, at each of ``C_LOOP_SITES``; ``{"skipped": why}`` where the loop cannot be built, or is not
    this chain's step (it is the Hertzian woodpile's alone)."""
    kernel = "compiled" if "compiled" in timed_kernels() else "numpy"
    out = {}
    for sites in C_LOOP_SITES:
        run = replace(cfg, sites=sites, kernel=kernel, integrator="verlet")
        sim = Simulation.start(run, *wave(run)[1])
        chain = sim.chain
        if not isinstance(chain, Woodpile) or chain.law is not None:
            return {"skipped": f"the C loop is the Hertzian woodpile's Verlet step, not the {cfg.chain} chain's"}
        try:
            c_loop = c_loop_ns_per_site_step(sim.x, sim.p, sim.dt, chain.alpha, chain.delta, chain.k, chain.eta)
        except NoCompiler as exc:
            return {"skipped": str(exc)}
        advance = ns_per_site_step(run)
        out[sites] = {"kernel": kernel, "advance_ns_per_site_step": advance, "c_loop_ns_per_site_step": c_loop,
                      "over_c_loop": advance / c_loop}
    return out


def cost_summary(points: list[dict], case: Case) -> dict:
    """Verlet's measured cost per site and step against the numpy passes it needs, against the C
    loop, and the cost of the extended-precision states (:func:`extended_precision`)."""
    rates = machine_rates(2 * case.cfg.sites)
    verlet = [p for p in points if p["case"] == case.name and series(p) == "verlet"]
    measured = float(np.median([p["ns_per_site_step"] for p in verlet]))
    bound = PASSES_PER_SITE * rates["simple"] + SQRT_PER_SITE * rates["sqrt"]
    fused = ns_per_site_step(replace(case.cfg, kernel="compiled")) if "compiled" in timed_kernels() else None
    return {"case": case.name, "measured_ns_per_site_step": measured, "numpy_pass_bound_ns": bound,
            "compiled_ns_per_site_step": fused, "against_c_loop": against_c_loop(case.cfg),
            "rates_ns_per_element": rates, "passes_per_site": PASSES_PER_SITE,
            "sqrt_per_site": SQRT_PER_SITE, "distance": measured / bound,
            "extended_precision": extended_precision(case.cfg)}


UNIT_ROUNDOFF = {"double": float(np.finfo(float).eps) / 2, "longdouble": float(np.finfo(np.longdouble).eps) / 2,
                 "double-double": 2.0**-106}  # u^2: its operations are within small multiples of it (numerics._double_double)


def extended_precision(cfg: SimulationConfig) -> dict:
    """Each extended-precision state's cost per site and step against the double state's, Verlet at
    each of ``C_LOOP_SITES``: numpy's long double against numpy's double, and where numba is
    installed the compiled double-double against the compiled double."""
    out = {"unit_roundoff": UNIT_ROUNDOFF}
    for sites in C_LOOP_SITES:
        run = replace(cfg, sites=sites, integrator="verlet")
        cost = lambda precision, kernel: ns_per_site_step(replace(run, precision=precision, kernel=kernel))
        double, extended = cost("double", "numpy"), cost("longdouble", "numpy")
        row = {"double_ns_per_site_step": double, "longdouble_ns_per_site_step": extended,
               "longdouble_over_double": extended / double}
        if "compiled" in timed_kernels():
            fused, dd = cost("double", "compiled"), cost("double-double", "compiled")
            row |= {"compiled_ns_per_site_step": fused, "double_double_ns_per_site_step": dd,
                    "double_double_over_compiled": dd / fused}
        out[sites] = row
    return out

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
