"""The analyses of a chain's exact eta = 0 core (:class:`ExactCore`, a layer of every chain's
adapter, :class:`~reports.adapter.Chain`): its analytic structure, the outer expansion's late-order
terms on it and the light response's turning points on it, each on the KdV and the exact core at
the loaded speed, solved on the nanopteron solver's long-double grid.
"""
from __future__ import annotations

import math

import numpy as np

from nanoptera.derive import numeric
from nanoptera.numerics import asymptotics, bind, nanopteron, turning_points as turning
from nanoptera.numerics.simulate import SimulationConfig

from . import results
from .parameters import Parameters

LATE_ORDERS = 12  # late-order terms shown: in long double the spectrum resolves them to ~1e-3 up to j ~ 9


class ExactCore(Parameters):
    """The exact-core analyses of a chain: :meth:`core_structure`, :meth:`turning_points` and
    :meth:`late_order_terms`, on the cores of :meth:`cores`."""

    def cores(self, cfg: SimulationConfig, speed: float) -> tuple[float, nanopteron.Grid, np.ndarray, dict]:
        """The KdV and the exact eta = 0 core at the loaded speed of the wave at ``cfg`` moving at
        ``speed``, on the solver's long-double grid: ``(loaded speed, grid, centred x, {"kdv": ...,
        "exact": ...})``."""
        problem = bind.problem(self.functions, self.wave_values(cfg), speed=speed, precision="longdouble")
        loaded = problem.loaded_speed()
        grid, start, tol = asymptotics.solver_grid(problem, "longdouble")
        x = nanopteron.centred(grid)
        return loaded, grid, x, {"kdv": np.asarray(problem.guess(x.astype(float), loaded), dtype=grid.dtype),
                                 "exact": nanopteron.effective_core(problem, loaded, grid, start, tol).y[0]}

    def core_structure(self, cfg: SimulationConfig, c: float | None = None) -> dict:
        """The analytic structure of the eta = 0 core at the loaded speed of the wave at ``cfg`` (at
        speed ``c``, default ``c_eps``), exact and KdV (1:u0, e:leading) side by side: the nearest
        singularities' distance and power from the spectrum's decay, and the nearest AAA pole with its
        spread under resampling (numerics.asymptotics)."""
        loaded, grid, x, cores = self.cores(cfg, self.wave_speed(cfg, c))
        out = {"loaded_speed": loaded}
        for name, y in cores.items():
            f = asymptotics.fourier_singularity(x.astype(float), y, self.functions.spacing)
            a = asymptotics.aaa_singularity(x, y, core_width(x, y))
            out[name] = {"distance": f.distance, "power": f.power, "band": list(f.band), "fit_residual": f.residual,
                         "aaa_pole": a.pole, "aaa_spread": a.spread, "aaa_stable": a.stable}
        return out

    def turning_points(self, cfg: SimulationConfig, c: float | None = None, check: bool = False) -> dict | None:
        """The light response's turning points on the exact eta = 0 core at the loaded speed of the wave
        at ``cfg`` (at speed ``c``, default ``c_eps``): where the core continued off the real axis opens
        the light contacts (numerics.turning_points), the one whose Stokes jump is largest with its
        singulant ``chi0`` to the centre, the inner problem's Lambda (derive.inner.TurningPointInner),
        the continuation's error there, every singular point found and the tail they switch on at
        ``cfg.eta`` on that core (:func:`reports.results.turning_point`); with ``check``, the same
        core's linear response integrated exactly (``linear_response``, DOP853). None where the
        chain's light equations are eliminated."""
        consts = numeric.turning_point_constants(self.name)
        ls = bind.light_system(self.functions, self.wave_values(cfg))
        if consts is None or ls is None:
            return None
        loaded, _, x, cores = self.cores(cfg, self.wave_speed(cfg, c))
        stiffness = lambda r: -ls.dlight(r, 0 * r)
        level = float(consts.level(alpha=cfg.alpha, delta=cfg.delta))
        points = turning.core_turning_points(x, cores["exact"], stiffness, ls.heavy, ls.mean, ls.spacing, level,
                                             loaded, consts)
        if not points:
            return None
        eta = math.sqrt(ls.mass)
        amplitude = turning.far_field(points, eta, loaded, float(stiffness(np.zeros(1))[0]))
        out = results.turning_point(points, consts, loaded=loaded, eta=eta, amplitude=amplitude)
        if check:
            cont = turning.Continuation.of(x, cores["exact"])
            forcing = lambda z: turning.light_forcing(ls.heavy, ls.mean, ls.spacing, cont, z)
            resp = turning.linear_response(lambda z: stiffness(cont(z)), forcing, ls.mass, loaded,
                                           float(np.max(np.abs(x))) / 2)
            out |= {"linear_response": resp.cos_part, "linear_response_sin": resp.sin_part,
                    "ratio": out["asymptotic_amplitude"] / resp.cos_part}
        return out

    def late_order_terms(self, cfg: SimulationConfig, orders: int = LATE_ORDERS) -> dict | None:
        """The outer expansion's late-order terms at the core's centre (numerics.asymptotics.outer_terms)
        on the KdV and the exact eta = 0 core at the loaded speed of the wave at ``cfg`` (nominal
        speed, long double), each over the factorial-over-power form of simple poles at the KdV
        core's AAA pole (2:ansatz, beta = 1): constant where that form holds (for the KdV core its
        residue, delta/(alpha - 1) for the woodpile, 1:u0loc). None where the chain has no outer
        expansion."""
        speed = self.wave_speed(cfg)
        outer = bind.outer_system(self.functions, self.wave_values(cfg), speed=speed, precision="longdouble")
        if outer is None:
            return None
        _, grid, x, cores = self.cores(cfg, speed)
        pole = asymptotics.aaa_singularity(x, cores["kdv"], core_width(x, cores["kdv"])).pole
        scale = float(np.real(outer.ratio(np.array([1.0]))[0])) / cfg.eta**2
        form = asymptotics.simple_pole_terms(pole, scale, orders)
        terms = {name: asymptotics.outer_terms(y, grid, outer.ratio, cfg.eta, orders) / form for name, y in cores.items()}
        return {"orders": list(range(1, orders + 1)), "pole": pole, **{k: [float(t) for t in v] for k, v in terms.items()}}


def core_width(x: np.ndarray, y: np.ndarray) -> float:
    """How far from the centre the core stands above 1e-10 of its peak (the samples AAA is given)."""
    return float(np.max(np.abs(x[np.abs(y) > 1e-10 * np.max(np.abs(y))])))
