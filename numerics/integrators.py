"""Time integrators, registered in one place.

Every scheme advances ``x'' = a(x)`` from ``(x, p)`` by a span of time and calls ``after_span``
(the moving window) once, at the span's end; it returns ``(x, p, force_evaluations, a)``, ``a``
the force at the returned state (``None`` from ``solve_ivp``). Handed back as ``a`` to the next call,
it saves the fixed-step schemes the force that would start it (one evaluation per sample). Schemes:

``verlet``
    velocity Verlet (the paper's s:woodnum): ``p += a dt/2; x += p dt; p += a(x) dt/2``;
    second order, symplectic, one force evaluation a step.
``yoshida4``
    Yoshida's 4th-order "triple jump" composition of velocity Verlet (Yoshida 1990, Phys. Lett. A
    150, 262; Hairer, Lubich & Wanner, Geometric Numerical Integration, II.4 eq. 4.4): weights ``w1 = 1/(2 - 2^(1/3))``, ``w0 = -2^(1/3) w1``; three
    force evaluations a step.
``blanes_moan4``
    the 6-stage 4th-order symmetric RKN splitting SRKN_6^b of Blanes & Moan 2002 (J. Comput. Appl.
    Math. 142, 313, Table 3), optimised for small error constants; six force evaluations a step.
``resonator``, ``resonator4``
    splittings for a force with a linear part solved exactly (the woodpile's resonator springs,
    :meth:`numerics.chains.Woodpile.resonator_flow`): kick with the nonlinear force, then the exact
    linear flow in place of the drift; ``resonator`` is the Strang splitting (2nd order, one
    evaluation a step), ``resonator4`` its Yoshida composition (4th order, three). They need a
    :class:`Counter` carrying the ``flow`` (see :func:`force_for`).
``dop853``, ``rk45``
    scipy's ``solve_ivp`` on the first-order system, independent references.

All fixed-step schemes are one generic kick-drift composition (:func:`compose`) of a
:class:`Splitting`; :func:`stability_limit` gives, from the coefficients alone, the largest
``omega dt`` for which a scheme is stable on ``x'' = -omega^2 x``.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, Protocol

import numpy as np

from nanoptera.errors import ParameterError

Accel = Callable[[np.ndarray], np.ndarray]
Hook = Callable[[np.ndarray, np.ndarray], None]


Advanced = tuple[np.ndarray, np.ndarray, int, np.ndarray | None]  # x, p, force evaluations, force at x


class Scheme(Protocol):
    def __call__(self, accel: Accel, x: np.ndarray, p: np.ndarray, span: float, dt: float,
                 after_span: Hook | None, a: np.ndarray | None = None) -> Advanced: ...


SCHEMES: dict[str, Scheme] = {}


def register(name: str):
    def deco(fn: Scheme) -> Scheme:
        SCHEMES[name] = fn
        return fn
    return deco


Flow = Callable[[np.ndarray, np.ndarray, float], None]


@dataclass
class Counter:
    """Counts force evaluations. ``flow``, when given, is the exact flow (in place, over a time ``h``)
    of the linear part that ``accel`` leaves out, for the ``resonator`` splittings."""

    accel: Accel
    calls: int = 0
    flow: Flow | None = None

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.calls += 1
        return self.accel(x)


@dataclass(frozen=True)
class Splitting:
    """A symmetric kick-drift composition: ``p += kicks[0] h a(x); x += drifts[0] h p; p += kicks[1] h a(x);
    ...; p += kicks[-1] h a(x)``, with ``len(kicks) = len(drifts) + 1``. The last kick's force is
    the next step's first (first same as last), so a step costs ``len(drifts)`` evaluations."""

    kicks: tuple[float, ...]
    drifts: tuple[float, ...]
    order: int
    source: str

    def __post_init__(self) -> None:
        if len(self.kicks) != len(self.drifts) + 1:
            raise ValueError("a kick-drift composition needs one kick more than drifts")

    @property
    def evaluations(self) -> int:
        return len(self.drifts)


def triple_jump(base: Splitting) -> Splitting:
    """Yoshida's 4th-order composition ``S(w1 h) S(w0 h) S(w1 h)`` of a symmetric 2nd-order ``base``
    with ``w1 = 1/(2 - 2^(1/3))``, ``w0 = 1 - 2 w1`` (Yoshida 1990; Hairer-Lubich-Wanner II.4 eq. 4.4).
    Adjacent kicks of the sub-steps merge."""
    w1 = 1.0 / (2.0 - 2.0 ** (1.0 / 3.0))
    weights = (w1, 1.0 - 2.0 * w1, w1)
    kicks, drifts = [0.0], []
    for w in weights:
        kicks[-1] += w * base.kicks[0]
        kicks.extend(w * b for b in base.kicks[1:])
        drifts.extend(w * a for a in base.drifts)
    return Splitting(tuple(kicks), tuple(drifts), 4, "Yoshida 1990, triple jump of " + base.source)


def _blanes_moan_srkn6b() -> Splitting:
    """SRKN_6^b of Blanes & Moan 2002 (J. Comput. Appl. Math. 142, 313-330, Table 3), BAB form:
    ``b1..b3``, ``a1, a2`` as printed, ``a3 = 1/2 - a1 - a2``, ``b4 = 1 - 2 (b1 + b2 + b3)``."""
    b1, b2, b3 = 0.0829844064174052, 0.396309801498368, -0.0390563049223486
    a1, a2 = 0.245298957184271, 0.604872665711080
    a3, b4 = 0.5 - (a1 + a2), 1.0 - 2.0 * (b1 + b2 + b3)
    return Splitting((b1, b2, b3, b4, b3, b2, b1), (a1, a2, a3, a3, a2, a1), 4, "Blanes & Moan 2002, SRKN_6^b")


STORMER_VERLET = Splitting((0.5, 0.5), (1.0,), 2, "velocity Verlet")
YOSHIDA4 = triple_jump(STORMER_VERLET)
BLANES_MOAN4 = _blanes_moan_srkn6b()
SPLITTINGS: dict[str, Splitting] = {"verlet": STORMER_VERLET, "yoshida4": YOSHIDA4,
                                    "blanes_moan4": BLANES_MOAN4, "resonator": STORMER_VERLET,
                                    "resonator4": YOSHIDA4}
EXACT_LINEAR = ("resonator", "resonator4")  # schemes whose drift is the exact flow of a linear part


def drift(x: np.ndarray, p: np.ndarray, h: float) -> None:
    """The free flow ``x += h p``, in place."""
    x += h * p


def compose(split: Splitting, accel: Accel, x: np.ndarray, p: np.ndarray, span: float, dt: float,
            after_span: Hook | None = None, a: np.ndarray | None = None,
            flow: Flow = drift) -> Advanced:
    """Apply ``split`` over ``round(span/dt)`` steps of ``dt``, in place; ``flow`` replaces the drift.

    ``after_span`` acts once, on the state at the span's end, and the force is then evaluated
    again at what it left (one evaluation a span), so the windowed state's force is handed on as ``a``:
    acting inside a step (on ``x`` before the last kick) would leave that kick with the unwindowed
    force, an error of first order in ``dt``. A step's last kick and the next step's first act on the
    same force and are applied as one (one pass over ``p`` a step fewer); the span ends on a whole
    step. ``a``, when given, is the force at ``x`` (what the previous call returned). Returns
    ``(x, p, force_evaluations, a)``.
    """
    steps = max(1, int(round(span / dt)))
    first = 0 if a is not None else 1
    a = accel(x) if a is None else a
    kicks = [b * dt for b in split.kicks]
    drifts = [d * dt for d in split.drifts]
    last = len(drifts) - 1
    joined = kicks[-1] + kicks[0]
    p += kicks[0] * a
    for step in range(steps):
        for i, h in enumerate(drifts):
            flow(x, p, h)
            a = accel(x)
            p += (joined if i == last and step < steps - 1 else kicks[i + 1]) * a
    if after_span is not None:
        after_span(x, p)
        a = accel(x)
    return x, p, steps * split.evaluations + first + (after_span is not None), a


def _fixed_step(name: str) -> Scheme:
    split = SPLITTINGS[name]

    def scheme(accel, x, p, span, dt, after_span=None, a=None):
        return compose(split, accel, x, p, span, dt, after_span, a)
    scheme.__doc__ = f"{split.source} ({split.order}th order, {split.evaluations} evaluations a step)."
    return scheme


def _exact_linear(name: str) -> Scheme:
    split = SPLITTINGS[name]

    def scheme(accel, x, p, span, dt, after_span=None, a=None):
        flow = getattr(accel, "flow", None)
        if flow is None:
            raise ValueError(f"scheme {name!r} needs a Counter with the exact linear flow (force_for)")
        return compose(split, accel, x, p, span, dt, after_span, a, flow)
    scheme.__doc__ = f"{split.source} with the linear part exact ({split.order}th order)."
    return scheme


for _name in ("verlet", "yoshida4", "blanes_moan4"):
    register(_name)(_fixed_step(_name))
for _name in EXACT_LINEAR:
    register(_name)(_exact_linear(_name))


def force_for(chain, scheme: str) -> Counter:
    """The counted force a ``scheme`` needs from ``chain``: the whole relative kernel, or for the
    ``EXACT_LINEAR`` schemes the chain's ``contact_accel`` with its ``resonator_flow``."""
    if scheme not in EXACT_LINEAR:
        return Counter(chain.relative)
    if not hasattr(chain, "resonator_flow"):
        raise ParameterError(f"scheme {scheme!r} needs a chain with a linear resonator (the woodpile)")
    return Counter(chain.contact_accel, flow=chain.resonator_flow)


def transfer_matrix(split: Splitting, h: float | np.ndarray) -> np.ndarray:
    """One step of ``split`` on ``x'' = -x`` with step ``h`` (= omega dt), as a 2x2 matrix on ``(x, p)``
    (one a step where ``h`` is an array: shape ``(*h.shape, 2, 2)``)."""
    h = np.asarray(h, dtype=float)
    one, zero = np.ones_like(h), np.zeros_like(h)
    kick = lambda b: np.stack([np.stack([one, zero], -1), np.stack([-b * h, one], -1)], -2)
    move = lambda d: np.stack([np.stack([one, d * h], -1), np.stack([zero, one], -1)], -2)
    m = kick(split.kicks[0])
    for d, b in zip(split.drifts, split.kicks[1:]):
        m = kick(b) @ move(d) @ m
    return m


@lru_cache(maxsize=None)
def stability_limit(split: Splitting, resolution: float = 1e-3) -> float:
    """Largest ``omega dt`` below which ``split`` is stable on ``x'' = -omega^2 x``: the step's matrix
    has determinant 1, so it is stable while ``|trace| < 2`` (scanned on a grid of ``resolution``)."""
    grid = np.arange(resolution, 8.0, resolution)
    stable = np.abs(np.trace(transfer_matrix(split, grid), axis1=-2, axis2=-1)) < 2.0
    return float(grid[np.argmin(stable)] - resolution) if not stable.all() else float(grid[-1])


def solve_ivp_scheme(method: str, accel: Accel, x: np.ndarray, p: np.ndarray, span: float,
                     after_span: Hook | None = None, rtol: float = 1e-11, atol: float = 1e-13) -> Advanced:
    """``solve_ivp(method=method)`` on the first-order system over ``span``, then ``after_span``;
    returns ``(x, p, force_evaluations, None)``."""
    from scipy.integrate import solve_ivp  # here, not at import: scipy.integrate is slow to load
    shape, size = x.shape, x.size

    def rhs(_t, y):
        return np.concatenate([y[size:], accel(y[:size].reshape(shape)).ravel()])

    sol = solve_ivp(rhs, (0.0, span), np.concatenate([x.ravel(), p.ravel()]), method=method, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"{method} failed: {sol.message}")
    x[...] = sol.y[:size, -1].reshape(shape)
    p[...] = sol.y[size:, -1].reshape(shape)
    if after_span is not None:
        after_span(x, p)
    return x, p, sol.nfev, None


@register("dop853")
def dop853(accel, x, p, span, dt, after_span=None, a=None, rtol=1e-11, atol=1e-13):
    """``solve_ivp(method='DOP853')`` over the span; ``dt`` and ``a`` are unused."""
    return solve_ivp_scheme("DOP853", accel, x, p, span, after_span, rtol, atol)


@register("rk45")
def rk45(accel, x, p, span, dt, after_span=None, a=None, rtol=1e-8, atol=1e-10):
    """``solve_ivp(method='RK45')`` (Dormand-Prince 5(4)) over the span; ``dt`` and ``a`` are unused."""
    return solve_ivp_scheme("RK45", accel, x, p, span, after_span, rtol, atol)
