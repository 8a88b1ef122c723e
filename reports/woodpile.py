"""The woodpile chain's adapter: predictions and measured runs, composed from the generated functions
(``derive.woodpile``) and the simulator."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from nanoptera.derive.numeric import woodpile as numeric, woodpile_dispersion as dispersion
from nanoptera.numerics.control import Measured, Profiles
from nanoptera.numerics.driven import driven_tail_amplitude
from nanoptera.numerics.measure import TailBranch, resonant_wavenumber
from nanoptera.numerics.simulate import SimulationConfig

from .adapter import Chain


class Woodpile(Chain):
    """Woodpile chain with local resonators (s:woodpile): alpha, delta, eps, eta and the spring k."""

    name = "woodpile"
    title = "The woodpile chain"
    commands = frozenset({"two-sided"})
    compare_keys = frozenset({"wavenumber_formula", "frequency_formula", "wavenumber_optical", "predicted_nominal",
                              "predicted_measured", "ratio_nominal", "ratio_measured"})

    def predict(self, cfg: SimulationConfig, c: float | None = None, two_sided: bool = False) -> dict:
        """Every predicted quantity of the woodpile asymptotics (e:woodpile_sn) at ``cfg``, at speed
        ``c`` (default ``c_eps``, 1:u00); ``two_sided``: the symmetric nanopteron's half amplitude."""
        f = numeric()
        a, d, e, h, k = cfg.alpha, cfg.delta, cfg.eps, cfg.eta, cfg.k
        speed = float(f.c_eps(a, d, e)) if c is None else c
        amp = f.amplitude_two_sided if two_sided else f.amplitude
        q = float(f.wavenumber(h, k, speed))
        return {"speed": speed, "wavenumber": q, "frequency": speed * q, "exponent": float(f.exponent(e, h, k, speed)),
                "Lambda": complex(f.Lambda(a, d, k, speed)), "amplitude_v": float(amp(a, d, e, h, k, speed)),
                "two_sided": two_sided}

    def run_inputs(self) -> tuple:
        """The leading order and its speed (1:u0, 1:u00), the formula's wavenumber and the branches."""
        f = numeric()
        return f.u0, f.du0, f.c_eps, f.wavenumber, dispersion()

    def branch(self, cfg: SimulationConfig) -> TailBranch:
        """The tail: sought near the formula's wavenumber (e:woodpile_sn) and the optical crossing, on
        the optical branch of the linear chain."""
        f, optical_branch = numeric(), dispersion()[1]
        a, d, h, k = cfg.alpha, cfg.delta, cfg.eta, cfg.k
        optical = lambda q: optical_branch(q, a, d, k, h)
        return TailBranch(self.named(cfg, lambda s: [float(f.wavenumber(h, k, s)),
                                                     resonant_wavenumber(optical, s, 4 * np.pi)]), optical)

    def tail_exponent(self, cfg: SimulationConfig) -> float:
        """``Re chi / eta`` of e:woodpile_sn at ``c_eps`` (the prediction's ``exponent``)."""
        f = numeric()
        return float(f.exponent(cfg.eps, cfg.eta, cfg.k, float(f.c_eps(cfg.alpha, cfg.delta, cfg.eps))))

    def profiles(self, cfg: SimulationConfig) -> Profiles:
        """Generated leading order (1:u0, 1:v0: u_0 = v_0) and its bond strain."""
        f = numeric()
        a, d, e = cfg.alpha, cfg.delta, cfg.eps
        u0 = lambda x: f.u0(x, a, d, e)
        du0 = lambda x: f.du0(x, a, d, e)
        strain = lambda z, e_: f.u0(z + 0.5, a, d, e_) - f.u0(z - 0.5, a, d, e_)
        return Profiles(u0, du0, u0, du0, float(f.c_eps(a, d, e)), strain, 1 / e)

    def reported(self, m: Measured) -> dict:
        """The tail as resolved: of ``v`` and of the signal ``r_2``."""
        tail = m.tail
        return {"amplitude_v": tail.amplitude_v if tail.resolved else None,
                "amplitude_r2": tail.amplitude_signal if tail.resolved else None}

    def compare(self, cfg: SimulationConfig, run: dict) -> dict:
        """The formula at nominal and at the measured eps and speed, and over the resolved tail."""
        speed, resolved, tail = run["speed"], run["resolved"], run["raw_amplitude_v"]
        q_formula, q_optical = self.branch(cfg)(speed)
        nominal = self.predict(cfg)["amplitude_v"]
        measured = self.predict(replace(cfg, eps=run["eps_measured"]), c=speed)["amplitude_v"]
        return {"wavenumber_formula": q_formula, "frequency_formula": speed * q_formula,
                "wavenumber_optical": q_optical, "predicted_nominal": nominal, "predicted_measured": measured,
                "ratio_nominal": nominal / tail if resolved else None,
                "ratio_measured": measured / tail if resolved else None}

    def extras(self, cfg: SimulationConfig) -> dict:
        """The formula's own model: one light oscillator driven by u_0 (``driven_oscillator``)."""
        return {"driven_oscillator": self.driven_oscillator(cfg)}

    def driven_oscillator(self, cfg: SimulationConfig) -> float:
        """Tail of one light oscillator driven by the generated u_0 at c_eps (numerics.driven)."""
        f = numeric()
        a, d, e = cfg.alpha, cfg.delta, cfg.eps
        return driven_tail_amplitude(lambda x: f.u0(x, a, d, e), lambda x: f.du0(x, a, d, e),
                                     float(f.c_eps(a, d, e)), cfg.eta, cfg.k, 1 / e)

    def optical_crossing(self, cfg: SimulationConfig, speed: float) -> float:
        """Wavenumber where ``omega = speed q`` meets the optical branch of the linear chain."""
        return self.branch(cfg).crossing(speed)


WOODPILE = Woodpile()
