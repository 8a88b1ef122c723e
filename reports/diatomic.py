"""The diatomic chain's adapter: predictions, measured runs and the anti-resonances of e:ortho,
composed from the derivation (``derive.diatomic``, ``derive.singulant``, ``derive.inner``) and the
simulator."""
from __future__ import annotations

from functools import lru_cache

import mpmath
import numpy as np

from nanoptera.derive import contour, numeric
from nanoptera.errors import ParameterError
from nanoptera.numerics.control import Measured, Profiles
from nanoptera.numerics.measure import TailBranch, resonant_wavenumber
from nanoptera.numerics.simulate import SimulationConfig

from .adapter import Chain
from .parameters import LIMITS

BANDWIDTH = 1.5  # band-pass half width around the tail frequency: the acoustic band ends near 2.6, the tail near 9
SETTLE = 0.5  # average over the second half: the optical start-up transient leaves the window by t ~ 200


@lru_cache(maxsize=1)
def lambda_scaled() -> float:
    return float(numeric.diatomic_lambda().value)


def sample_interval(delta_: float, eta_: float) -> float:
    """Largest ``1/m`` sample interval whose Nyquist frequency clears the top of the optical branch
    (at ``q = pi/2``) plus the band-pass width, so the tail's frequency is not aliased."""
    top = float(np.sqrt(numeric.diatomic_dispersion()[1](np.pi / 2, delta_, eta_)))
    return 1.0 / np.ceil((top + 2 * BANDWIDTH) / np.pi)


class Diatomic(Chain):
    """Diatomic Hertzian chain (s:diatomic): delta, eps and eta; alpha = 3/2, the asymptotics being for
    Hertzian contact (footnote to e:diatomic02)."""

    name = "diatomic"
    title = "The diatomic Hertzian chain"
    alpha = 1.5
    commands = frozenset({"lambda", "antiresonance", "turning-point"})
    signed_tail = True  # the tail changes sign at each anti-resonance
    compare_keys = frozenset({"wavenumber_formula", "wavenumber_optical", "predicted_envelope", "predicted_amplitude"})
    limits = {name: r for name, r in LIMITS.items() if name not in ("alpha", "k")}  # config() refuses both

    def config(self, *, alpha: float | None = None, delta: float, eps: float, eta: float, k: float = 1.0,
               **run) -> SimulationConfig:
        """A run sampled finely enough for the band-passed tail (:func:`sample_interval`)."""
        return super().config(alpha=alpha, delta=delta, eps=eps, eta=eta, k=k,
                              sample_dt=sample_interval(delta, eta), **run)

    def exponent(self, alpha: float | None, k: float = 1.0) -> float:
        """Hertzian 3/2; ParameterError for a resonator spring ``k``, which the chain does not have."""
        if k != 1.0:
            raise ParameterError("the diatomic chain has no resonator spring k")
        return super().exponent(alpha, k)

    def predict(self, cfg: SimulationConfig, c: float | None = None) -> dict:
        """Every predicted quantity of e:diatomicamp at ``cfg``, at speed ``c`` (default c_eps)."""
        d, e, h = cfg.delta, cfg.eps, cfg.eta
        speed = float(numeric.diatomic_profiles().c_eps(d, e)) if c is None else c
        ex = contour.stokes_exponents(d, e, speed)
        f = numeric.diatomic_amplitude()
        lam = lambda_scaled()
        args = (d, h, speed, lam, ex.re_chi, ex.theta)
        signed = float(f.amplitude(*args))
        return {"speed": speed, "Lambda_scaled": lam, "Lambda_1m": complex(lam * d**1.5 / speed**2),
                "exponent": ex.re_chi / h, "re_chi": ex.re_chi, "theta": ex.theta, "phase_offset": f.offset,
                "envelope": float(f.envelope(*args)), "amplitude_v": abs(signed), "signed_amplitude": signed,
                "amplitude_paper_phase": float(f.amplitude_paper_phase(*args))}

    def run_inputs(self) -> tuple:
        """The leading order and its speed (e:leading), the formula's wavenumber and the branches."""
        return numeric.diatomic_profiles(), numeric.diatomic_wavenumber(), numeric.diatomic_dispersion()

    def branch(self, cfg: SimulationConfig) -> TailBranch:
        """Wavenumbers near which the tail's line is searched, at pulse speed ``s``: the formula's
        (e:diatomicamp) and where ``omega = s q`` crosses the optical branch, the tail's branch."""
        d, h = cfg.delta, cfg.eta
        formula = lambda s: float(numeric.diatomic_wavenumber()(d, h, s))
        optical = lambda x: numeric.diatomic_dispersion()[1](x, d, h)
        return TailBranch(self.named(cfg, lambda s: [formula(s), resonant_wavenumber(optical, s, 4 * np.pi)]), optical)

    def tail_exponent(self, cfg: SimulationConfig) -> float:
        """``Re chi_1- / eta`` of e:diatomicamp at ``c_eps``."""
        speed = float(numeric.diatomic_profiles().c_eps(cfg.delta, cfg.eps))
        return contour.stokes_exponents(cfg.delta, cfg.eps, speed).re_chi / cfg.eta

    def profiles(self, cfg: SimulationConfig) -> Profiles:
        """Generated leading order (e:leading). The strain fit uses the heavy profile's differences,
        the continuum strain of the effective chain (e:diatomic12)."""
        p, d, e = numeric.diatomic_profiles(), cfg.delta, cfg.eps
        strain = lambda z, e_: p.u0(z + 0.5, d, e_) - p.u0(z - 0.5, d, e_)
        return Profiles(lambda x: p.u0(x, d, e), lambda x: p.du0(x, d, e), lambda x: p.v0(x, d, e),
                        lambda x: p.dv0(x, d, e), float(p.c_eps(d, e)), strain, 2 / e, SETTLE, BANDWIDTH)

    def reported(self, m: Measured) -> dict:
        """The tail where the run converged."""
        return {"amplitude_v": m.tail.amplitude_v if m.converged else None}

    def compare(self, cfg: SimulationConfig, run: dict) -> dict:
        """The formula's wavenumbers at the measured speed and its prediction at nominal eps."""
        q_formula, q_optical = self.branch(cfg)(run["speed"])
        pred = self.predict(cfg)
        return {"wavenumber_formula": q_formula, "wavenumber_optical": q_optical,
                "predicted_envelope": pred["envelope"], "predicted_amplitude": pred["signed_amplitude"]}

    def lambda_estimate(self, terms: int) -> dict:
        """Lambda_1- c^2/delta^(3/2) from the inner problem (e:Lambda) with ``terms`` terms, with a
        warning where its error estimate is larger than the estimate with the default, fewer terms
        (derive.numeric.diatomic_lambda, cached): past some number of terms the extrapolation's
        fixed working precision loses digits, so more terms give a worse value."""
        est, fewer = numeric.diatomic_lambda(terms=terms), numeric.diatomic_lambda()
        worse = est.terms > fewer.terms and est.error_estimate > fewer.error_estimate
        warnings = [f"the error estimate with {est.terms} terms, {float(est.error_estimate):.2g}, is larger than "
                    f"with {fewer.terms}, {float(fewer.error_estimate):.2g}: the extrapolation's working precision "
                    f"loses digits with more terms; --terms {fewer.terms} is more accurate"] if worse else []
        return {"value": float(est.value), "error_estimate": float(est.error_estimate), "terms": est.terms,
                "digits": mpmath.nstr(est.value, 20), "warnings": warnings}

    def predicted_antiresonances(self, delta_: float, eps_: float, eta_min: float, eta_max: float) -> dict:
        """Zeros of the interference factor: derived phase, and the paper's e:ortho0 phase (+pi/4)."""
        import sympy as sp

        f = numeric.diatomic_amplitude()
        pick = lambda off: contour.anti_resonant_eta(delta_, eps_, eta_min, eta_max,
                                                       sp.nsimplify(off / np.pi) * sp.pi)
        return {"derived": pick(f.offset), "paper_e_ortho0": pick(f.paper_offset)}


DIATOMIC = Diatomic()
