"""The fixed-step splittings compiled with numba: a whole span of steps in one call.

A numpy step is ~12 passes over the state (counted in ``nanoptera bench``), each a call with
~1 us of overhead, so a run of a few hundred sites spends most of its time in the calls, and even
a batch spends it streaming arrays through the cache pass after pass. Here one compiled loop does a
span's steps (kick, drift, window, force, kick ...) cell by cell.

The loops repeat the arithmetic of :func:`numerics.integrators.compose`, of the chains' kernels
(:meth:`~numerics.chains.Woodpile.relative`, :meth:`~numerics.chains.Diatomic.relative`,
:func:`~numerics.chains.contact`, or a generated law's program, :mod:`numerics.lawprogram`) and of
the moving window (:class:`~numerics.window.MovingWindow`) operation for operation, in the same
order and without fused multiply-adds (numba's default, no ``fastmath``), so a compiled span gives
the numpy span's numbers bit for bit (tests/test_compiled.py); a generated law's elementary
functions are libm's, not numpy's, and may differ from them in the last bit. The numpy kernels stay
the reference and the fallback: numba is an optional dependency (``pip install 'nanoptera[fast]'``), and what it does not cover (the
``resonator`` splittings, ``solve_ivp``, ``longdouble``, contact exponents that are not half
integers) runs in numpy.
"""
from __future__ import annotations

import importlib.metadata
from functools import lru_cache

import numpy as np

from nanoptera.errors import ParameterError

from .chains import HALF_INTEGER_MAX, Diatomic, Woodpile, half_integer
from .integrators import EXACT_LINEAR, SPLITTINGS, Advanced, Counter, Hook, Splitting
from .sampling import Sampled
from .window import MovingWindow

KERNELS = ("auto", "numpy", "compiled")  # SimulationConfig.kernel: auto = compiled where it can be
SCHEMES = tuple(s for s in SPLITTINGS if s not in EXACT_LINEAR)  # the kick-drift ones: verlet, yoshida4, ...


@lru_cache(maxsize=1)
def kernels():
    """The numba loops (:mod:`numerics._kernels`), imported on first use (numba is slow to import), or
    None where numba is missing or will not import (a numba too old for this numpy refuses to)."""
    try:
        from . import _kernels
    except ImportError:
        return None
    return _kernels


def available() -> bool:
    """Whether the compiled kernel can run here: numba installed and importable."""
    return kernels() is not None


def describe() -> str:
    """Which kernel the runs of ``kernel="auto"`` take, for a report's provenance."""
    if not available():
        return "numpy (numba is not installed or does not import)"
    return (f"compiled with numba {importlib.metadata.version('numba')} for {', '.join(SCHEMES)} in double "
            "precision (the numpy kernels' numbers bit for bit), numpy otherwise")


def unsupported(chain, integrator: str, precision: str) -> str | None:
    """Why a run cannot take the compiled kernel (None when it can)."""
    if not available():
        return "numba is not installed or does not import (pip install 'nanoptera[fast]')"
    if integrator not in SCHEMES:
        return f"scheme {integrator!r} has no compiled kernel (only {', '.join(SCHEMES)})"
    if precision != "double":
        return f"precision {precision!r} has no compiled kernel (double only: numba has no long double)"
    if not isinstance(chain, (Woodpile, Diatomic)):
        return f"no compiled kernel for {type(chain).__name__}"
    if chain.law is not None:
        return None if chain.law.program is not None else f"the force law has no compiled program: {chain.law.why}"
    if half_integer(chain.alpha) is None:
        return f"alpha = {chain.alpha:g} is not a half integer up to {HALF_INTEGER_MAX}"
    return None


def _parameters(chain, members: int) -> np.ndarray:
    """``params[b]`` per member, each computed as the chain's numpy kernel computes it (a batch's
    parameters that differ are columns ``(B, 1)``: :func:`numerics.batch.batched_chain`)."""
    column = lambda v: np.broadcast_to(np.asarray(v, dtype=float).reshape(-1), (members,))
    if isinstance(chain, Woodpile):
        values = (chain.delta, chain.k, chain.eta**2)
    else:
        w = 1.0 / chain.eta**2
        values = (chain.delta, w, 1 + w)
    return np.ascontiguousarray(np.stack([column(v) for v in values], axis=1))


class CompiledScheme:
    """A fixed-step splitting on one chain as a :class:`~numerics.integrators.Scheme`: called like
    the numpy schemes, it counts its force evaluations on the :class:`Counter` it is handed, and
    applies ``window`` where the numpy scheme's ``after_span`` hook would (when one is handed)."""

    def __init__(self, split: Splitting, chain, window: MovingWindow) -> None:
        self.kernels = kernels()
        self.split, self.chain, self.window = split, chain, window
        self.whole, self.half = (0, 0) if chain.law is not None else half_integer(chain.alpha)
        program = chain.law.program if chain.law is not None else None  # a generated law's, else the contact
        self.program = ((program.code, program.constants, program.depth) if program is not None
                        else (np.empty((0, 2), dtype=np.int64), np.empty(0), 1))
        self.rows = 2 if isinstance(chain, Diatomic) else 1
        self.sites = np.ascontiguousarray(window.sites)
        self.code = chain.kernel_code
        # set by the first call: each member's window bond and window (numerics._kernels.window), and
        # the per-member parameters; the kicks and drifts scaled to the step ``dt``
        self.at: np.ndarray | None = None
        self.w: np.ndarray | None = None
        self.params: np.ndarray | None = None
        self.dt: float | None = None
        self.kicks = self.drifts = np.empty(0)

    def _prepare(self, x: np.ndarray, dt: float, a: np.ndarray | None) -> tuple[np.ndarray, bool]:
        """What every span shares, set on the first call or a new step; the force at ``x`` where
        none is carried in (``a`` None): the force and whether it was evaluated here."""
        xs = _members(x)
        if self.w is None or self.w.shape != xs.shape:
            self.at, self.w = np.full(xs.shape[1], -1), np.empty_like(xs)
            self.params = _parameters(self.chain, xs.shape[1])
        if dt != self.dt:
            self.dt = dt
            self.kicks, self.drifts = np.array(self.split.kicks) * dt, np.array(self.split.drifts) * dt
        if a is not None:
            return a, False
        a = np.empty_like(x)
        code, constants, depth = self.program
        self.kernels.force(self.code, xs, _members(a), self.params, self.whole, self.half,
                           np.empty((3, x.shape[-1])), code, constants, np.empty((depth, x.shape[-1])))
        return a, True

    def _span_arguments(self, x: np.ndarray, p: np.ndarray, a: np.ndarray, span: float, dt: float,
                        windowed: bool) -> tuple:
        steps = max(1, int(round(span / dt)))
        return (self.code, _members(x), _members(p), _members(a), self.params, self.whole, self.half, self.kicks,
                self.drifts, self.kicks[-1] + self.kicks[0], steps, self.window.table, self.sites, self.rows,
                self.at, self.w, windowed, *self.program)

    def _evaluations(self, span: float, dt: float, windowed: bool) -> int:
        """Force evaluations of one span: its steps', and the window's re-evaluation."""
        return max(1, int(round(span / dt))) * self.split.evaluations + int(windowed)

    def __call__(self, accel: Counter, x: np.ndarray, p: np.ndarray, span: float, dt: float,
                 after_span: Hook | None = None, a: np.ndarray | None = None) -> Advanced:
        a, first = self._prepare(x, dt, a)
        self.kernels.span(*self._span_arguments(x, p, a, span, dt, after_span is not None))
        evals = self._evaluations(span, dt, after_span is not None) + int(first)
        accel.calls += evals
        return x, p, evals, a

    def samples(self, accel: Counter, x: np.ndarray, p: np.ndarray, span: float, dt: float, windowed: bool,
                a: np.ndarray | None, out: Sampled) -> tuple[np.ndarray, int]:
        """``len(out)`` spans in one call, each followed by the window (where ``windowed``) and the
        sample ``out`` records (:func:`numerics._kernels.samples`); ``x``, ``p`` in place. Returns
        the force at ``x`` and the spans recorded: fewer than asked where a span left a non-finite
        state (that span is counted, and its state left in ``x``)."""
        a, first = self._prepare(x, dt, a)
        done = int(self.kernels.samples(*self._span_arguments(x, p, a, span, dt, windowed), out.signal, out.least,
                                        out.largest, out.windows, out.widths))
        accel.calls += (done + (done < len(out))) * self._evaluations(span, dt, windowed) + int(first)
        return a, done


def _members(y: np.ndarray) -> np.ndarray:
    """A state as ``(2, members, cells)``: one run is a batch of one (a view: in place)."""
    return y.reshape(2, -1, y.shape[-1])


def scheme_for(kernel: str, chain, integrator: str, precision: str, window: MovingWindow) -> CompiledScheme | None:
    """The compiled scheme a run takes under ``kernel`` (see :data:`KERNELS`), or None for numpy;
    ParameterError when ``kernel`` is unknown, or ``compiled`` is asked for and cannot be had."""
    if kernel not in KERNELS:
        raise ParameterError(f"unknown kernel {kernel!r}: choose from {', '.join(KERNELS)}")
    if kernel == "numpy":
        return None  # without asking for numba (its import is slow)
    why = unsupported(chain, integrator, precision)
    if kernel == "compiled" and why is not None:
        raise ParameterError(f"no compiled kernel: {why}")
    if why is not None:
        return None
    return CompiledScheme(SPLITTINGS[integrator], chain, window)
