"""Helpers shared by the test files: ``from conftest import ...`` (pytest's default ``prepend`` import
mode puts ``tests/`` on ``sys.path``, from any working directory).

* ``same``: SymPy equality of two expressions (derived against printed, ``nanoptera.paper``);
* the leading-order wave of a configuration (``wave``, ``relative_state``), built from the generated
  functions of ``nanoptera.derive`` alone, so that a test of ``numerics`` needs no adapter;
* absolute coordinates (``absolute_state``, ``relative_from_absolute``) and an energy error
  (``energy_drift``), written out here independently of ``reports.bench``, which is under test;
* ``assert_same_run`` (bit for bit), ``line_deviation`` and the short configurations ``SHORT``;
* a numerics-only woodpile controller (``woodpile_controller``) and an in-session memo of the
  adapters' measured runs (``measured``), so two files asking for the same run share it.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
import sympy as sp

from nanoptera import paper
from nanoptera.numerics import compiled
from nanoptera.numerics.chains import Diatomic, Woodpile
from nanoptera.numerics.integrators import SCHEMES
from nanoptera.numerics.simulate import SimulationConfig

# a test that runs the compiled kernel (kernel="compiled") needs numba, the optional 'fast' extra:
# without it (or with a numba that will not import) it is skipped, not failed
needs_numba = pytest.mark.skipif(not compiled.available(), reason="numba (the 'fast' extra) is not installed or does not import")

# f:numerics, the paper's example woodpile: alpha 1.5, delta 5, eps 0.3, eta 0.4 (its k is not stated: 1)
A, D, E, H = (paper.printed("f:numerics", "parameters")[n] for n in ("alpha", "delta", "eps", "eta"))
K = 1.0

# short runs for bit-for-bit comparisons (a few seconds each): the woodpile at eta 0.3 and at a
# half-integer alpha whose contact law takes the products path, and the diatomic chain
SHORT = {"woodpile": SimulationConfig(A, D, E, 0.3, K, sites=64, t_final=20.0),
         "woodpile-alpha-2.5": SimulationConfig(2.5, D, E, 0.3, K, sites=64, t_final=20.0),
         "diatomic": SimulationConfig(1.5, 5.0, 0.5, 0.5, chain="diatomic", sites=64, t_final=20.0)}


def same(a: sp.Expr, b: sp.Expr) -> bool:
    """``a - b`` simplifies to zero (powers combined as if positive: the symbols are declared so)."""
    return sp.simplify(sp.powsimp(sp.expand(a - b), force=True)) == 0


# ---------------------------------------------------------------- the leading-order wave


def wave(cfg: SimulationConfig) -> tuple:
    """``(u0, du0, v0, dv0, c)`` of ``cfg``'s chain at its nominal parameters: the generated leading
    order (1:u0-1:v0, e:leading) and c_eps, as the chains' adapters hand them to a run."""
    from nanoptera.derive import numeric
    if isinstance(cfg.lattice(), Woodpile):
        f, a, d, e = numeric.woodpile(), cfg.alpha, cfg.delta, cfg.eps
        u0, du0 = (lambda x: f.u0(x, a, d, e)), (lambda x: f.du0(x, a, d, e))
        return u0, du0, u0, du0, float(f.c_eps(a, d, e))
    p, d, e = numeric.diatomic_profiles(), cfg.delta, cfg.eps
    return (lambda x: p.u0(x, d, e), lambda x: p.du0(x, d, e), lambda x: p.v0(x, d, e),
            lambda x: p.dv0(x, d, e), float(p.c_eps(d, e)))


def woodpile(eps: float = E, eta: float = H, **change) -> SimulationConfig:
    """The f:numerics woodpile, with ``change``."""
    return SimulationConfig(A, D, eps, eta, K, **change)


def relative_state(cfg: SimulationConfig, sites: int, chain: Woodpile | Diatomic | None = None):
    """Relative state ``(r, dr/dt)`` of ``cfg``'s wave on ``sites`` cells (woodpile) or particles
    (diatomic), centred, on ``chain`` (default: ``cfg``'s own lattice)."""
    return (chain or cfg.lattice()).initial_state(*wave(cfg), sites, sites / 2)


# ---------------------------------------------------------------- absolute coordinates, energy


def absolute_state(chain: Woodpile | Diatomic, r: np.ndarray, pr: np.ndarray, at_rest: bool = True):
    """Absolute ``(x, p, twist)`` of a relative state: each displacement the sum of the strains before
    it (the first particle at 0), ``x(n + M) = x(n) + twist``. The woodpile's rows are ``u`` and ``v``
    with ``r_1 = u(n+1) - u(n)``, ``r_2 = v(n+1) - v(n)``; the diatomic's strains in site order are
    ``r(0), r(1), ...`` between the particles ``u(0), v(1), u(2), ...`` (below e:diatomicamp).
    ``at_rest``: every velocity shifted by one constant, the centre of mass at rest (a boost, so the
    relative state is unchanged)."""
    def cum(y):
        if isinstance(chain, Diatomic):
            steps = np.moveaxis(y, 0, -1).reshape(*y.shape[1:-1], -1)  # r(2n), r(2n+1) interleaved
            disp = np.concatenate([np.zeros((*steps.shape[:-1], 1)), np.cumsum(steps, axis=-1)[..., :-1]], axis=-1)
            return np.stack([disp[..., 0::2], disp[..., 1::2]]), float(np.sum(steps))
        disp = np.concatenate([np.zeros((*y.shape[:-1], 1)), np.cumsum(y, axis=-1)[..., :-1]], axis=-1)
        return disp, float(np.sum(y[0]))
    (x, twist), (p, _) = cum(r), cum(pr)
    if at_rest:
        mass = np.array([[1.0], [chain.eta**2]])
        p = p - np.sum(mass * p) / (np.sum(mass) * p.shape[-1])
    return x, p, twist


def relative_from_absolute(chain: Woodpile | Diatomic, y: np.ndarray, twist: float) -> np.ndarray:
    """The relative rows of an absolute state (the inverse of :func:`absolute_state`; ``twist = 0``
    for velocities and accelerations)."""
    nxt = np.roll(y, -1, axis=-1)
    nxt[..., -1] += twist  # y(n + M) = y(n) + twist
    if isinstance(chain, Diatomic):
        return np.stack([y[1] - y[0], nxt[0] - y[1]])
    return nxt - y


def energy_drift(chain: Woodpile | Diatomic, x: np.ndarray, p: np.ndarray, twist: float, scheme: str,
                 dt: float, t: float = 50.0, accel=None, each=None) -> float:
    """Largest relative error of ``chain.energy_absolute`` over ``t`` time units of ``scheme`` at step
    ``dt`` on the absolute state (no window), sampled every time unit; ``accel`` defaults to the
    absolute kernel; ``each(x, p)`` sees every sample."""
    accel = accel or (lambda y: chain.absolute(y, twist))
    e0, worst = chain.energy_absolute(x, p, twist), 0.0
    x, p = x.copy(), p.copy()
    for _ in range(int(t)):
        x, p, _, _ = SCHEMES[scheme](accel, x, p, 1.0, dt, None)
        worst = max(worst, abs(chain.energy_absolute(x, p, twist) - e0) / e0)
        if each is not None:
            each(x, p)
    return worst


def integrate(scheme: str, accel, x: np.ndarray, p: np.ndarray, t: float, dt: float | None):
    """``scheme`` over ``t`` from copies of ``(x, p)``: the final ``(x, p)``."""
    x, p, _, _ = SCHEMES[scheme](accel, x.copy(), p.copy(), t, dt, None)
    return x, p


# ---------------------------------------------------------------- comparisons


def assert_same_run(a, b) -> None:
    """Two runs (``Simulation`` or ``Batch``) in the same state bit for bit, with the same samples
    (times, tail signal, both pulse tracks, largest strain), steps and force count."""
    for name in ("x", "p", "a", "max_strain"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    for name in ("times", "signal", "pulse", "minimum"):
        assert np.array_equal(np.array(getattr(a, name)), np.array(getattr(b, name))), name
    assert (a.steps, a.counter.calls) == (b.steps, b.counter.calls)


def line_deviation(t: np.ndarray, x: np.ndarray) -> float:
    """rms distance, in sites, of a track from its least-squares straight line."""
    return float(np.sqrt(np.mean((x - np.polyval(np.polyfit(t, x, 1), t)) ** 2)))


# ---------------------------------------------------------------- measured runs


def woodpile_profiles(cfg: SimulationConfig):
    """:class:`numerics.control.Profiles` of the woodpile from the generated leading order alone:
    the wave, the strain model ``u_0(z + 1/2) - u_0(z - 1/2)`` of a bond and the width ``1/eps``."""
    from nanoptera.derive import numeric
    from nanoptera.numerics.control import Profiles
    f, a, d = numeric.woodpile(), cfg.alpha, cfg.delta
    strain = lambda z, e_: f.u0(z + 0.5, a, d, e_) - f.u0(z - 0.5, a, d, e_)
    return Profiles(*wave(cfg), strain, 1 / cfg.eps)


def woodpile_branch(cfg: SimulationConfig):
    """The woodpile tail's :class:`numerics.measure.TailBranch`: sought near the printed wavenumber
    sqrt(k)/(c eta) at the pulse speed c (e:woodpile_sn) and the optical crossing, on the generated
    optical branch of the linear chain."""
    from nanoptera.derive.numeric import woodpile_dispersion
    from nanoptera.numerics.measure import TailBranch, resonant_wavenumber
    a, d, h, k = cfg.alpha, cfg.delta, cfg.eta, cfg.k
    optical = lambda q: woodpile_dispersion()[1](q, a, d, k, h)
    return TailBranch(lambda s: [np.sqrt(k) / (s * h), resonant_wavenumber(optical, s, 4 * np.pi)], optical)


def woodpile_controller(cfg: SimulationConfig):
    """A :class:`numerics.control.RunController` of the woodpile without the report's adapter."""
    from nanoptera.numerics.control import RunController
    return RunController(woodpile_profiles(cfg), woodpile_branch(cfg), progress=False)


def printed_amplitude(cfg: SimulationConfig, c: float | None = None) -> float:
    """The paper's one-sided tail amplitude (e:woodpile_sn) at ``cfg``, at speed ``c`` (default the
    printed c_eps below 1:u00)."""
    from nanoptera.derive.models import alpha, c as c_, delta, eps, eta, k
    vals = {alpha: cfg.alpha, delta: cfg.delta, eps: cfg.eps, eta: cfg.eta, k: cfg.k}
    speed = paper.printed("1:u00", "c_eps").subs(vals) if c is None else c
    return float(paper.printed("e:woodpile_sn", "amplitude").subs(vals | {c_: speed}))


@lru_cache(maxsize=None)
def _measured(cfg: SimulationConfig) -> dict:
    from nanoptera.reports.registry import chain
    return chain(cfg.chain).measure(cfg, progress=False, use_cache=False)


def measured(cfg: SimulationConfig) -> dict:
    """The chain adapter's measured result of ``cfg``, computed once a session (no disk cache), so
    that files asking for the same run share it. A copy: a test may not change another's result."""
    return dict(_measured(cfg))


@pytest.fixture
def without_light_response(monkeypatch, tmp_path):
    """The exact-core predictions a measured run carries (``Chain.exact_check``) without the diatomic
    light response (its outer orders take seconds a run): for tests of the runs and the command line that do not
    read it; the predictions fall back to the rest-state residue, every key present. The runs are
    cached in a folder of the test's own, never where a report would read them as the real ones."""
    from nanoptera.numerics import bind

    monkeypatch.setenv("NANOPTERA_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(bind, "light_system", lambda *args, **kwargs: None)


# ---------------------------------------------------------------- every key an answer holds is explained


@pytest.fixture(autouse=True)
def answers_hold_only_explained_keys(monkeypatch):
    """Every answer any test computes (a command's, printed or returned by the Python API) holds
    only keys ``nanoptera keys`` explains (reports.keys): checked in its ``to_dict``, which both go
    through."""
    from nanoptera.reports import keys, output

    original = output.Answer.to_dict

    def checked(self) -> dict:
        out = original(self)
        missing = keys.keys_of(out) - keys.answer_keys().keys()
        assert not missing, f"{self.command}: keys nanoptera keys does not explain (reports/keys.py): {sorted(missing)}"
        return out

    monkeypatch.setattr(output.Answer, "to_dict", checked)
