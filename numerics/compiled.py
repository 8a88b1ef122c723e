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
the reference and the fallback: numba is an optional dependency (``pip install 'nanoptera[fast]'``),
and what it does not cover (the ``resonator`` splittings, ``solve_ivp``, ``longdouble``, contact
exponents that are not half integers) runs in numpy. The double-double state
(:class:`DoubleDoubleScheme`, :mod:`numerics._double_double`) has no numpy twin: it is checked
against exact and 60-digit arithmetic and against numpy's long double (tests/test_double_double.py).
"""
from __future__ import annotations

import importlib.metadata
from fractions import Fraction
from functools import lru_cache

import numpy as np

from nanoptera.errors import ParameterError

from .chains import HALF_INTEGER_MAX, Diatomic, Woodpile, half_integer
from .doubleword import nearest
from .integrators import EXACT_LINEAR, SPLITTINGS, Advanced, Counter, Hook, Splitting
from .lawprogram import double_double_unsupported
from .sampling import Sampled
from .window import MovingWindow

KERNELS = ("auto", "numpy", "compiled")  # SimulationConfig.kernel: auto = compiled where it can be
SCHEMES = tuple(s for s in SPLITTINGS if s not in EXACT_LINEAR)  # the kick-drift ones: verlet, yoshida4, ...
DOUBLE_DOUBLE = "double-double"  # the state as an unevaluated sum of two doubles (numerics._double_double)
COMPILED_PRECISIONS = ("double", DOUBLE_DOUBLE)


@lru_cache(maxsize=1)
def kernels():
    """The numba loops (:mod:`numerics._kernels`), imported on first use (numba is slow to import), or
    None where numba is missing or will not import (a numba too old for this numpy refuses to)."""
    try:
        from . import _kernels
    except ImportError:
        return None
    return _kernels


@lru_cache(maxsize=1)
def double_double_kernels():
    """The double-double loops (:mod:`numerics._double_double`), imported on first use."""
    from . import _double_double
    return _double_double


def available() -> bool:
    """Whether the compiled kernel can run here: numba installed and importable."""
    return kernels() is not None


def describe() -> str:
    """Which kernel the runs of ``kernel="auto"`` take, for a report's provenance."""
    if not available():
        return "numpy (numba is not installed or does not import)"
    return (f"compiled with numba {importlib.metadata.version('numba')} for {', '.join(SCHEMES)} in double "
            "precision (the numpy kernels' numbers bit for bit) and in double-double (compiled only), numpy "
            "otherwise")


def unsupported(chain, integrator: str, precision: str) -> str | None:
    """Why a run cannot take the compiled kernel (None when it can)."""
    if not available():
        return "numba is not installed or does not import (pip install 'nanoptera[fast]')"
    if integrator not in SCHEMES:
        return f"scheme {integrator!r} has no compiled kernel (only {', '.join(SCHEMES)})"
    if precision not in COMPILED_PRECISIONS:
        return (f"precision {precision!r} has no compiled kernel (numba has no long double; "
                f"compiled: {', '.join(COMPILED_PRECISIONS)})")
    if not isinstance(chain, (Woodpile, Diatomic)):
        return f"no compiled kernel for {type(chain).__name__}"
    if chain.law is not None and chain.law.program is None:
        return f"the force law has no compiled program: {chain.law.why}"
    if chain.law is not None:
        return double_double_unsupported(chain.law.program) if precision == DOUBLE_DOUBLE else None
    if half_integer(chain.alpha) is None:
        return f"alpha = {chain.alpha:g} is not a half integer up to {HALF_INTEGER_MAX}"
    return None


def extended_precision(chain, integrator: str, kernel: str = "auto") -> str:
    """The precision of a run that must go past double's round-off: the compiled double-double where
    it runs (numba installed, a kick-drift scheme, a force it has instructions for, a ``kernel``
    other than numpy), else numpy's long double."""
    fits = kernel != "numpy" and unsupported(chain, integrator, DOUBLE_DOUBLE) is None
    return DOUBLE_DOUBLE if fits else "longdouble"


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

    def _ready(self, x: np.ndarray, dt: float) -> np.ndarray:
        """What every span shares, set on the first call or a new step; ``x`` as members."""
        xs = _members(x)
        if self.w is None or self.w.shape != xs.shape:
            self.at, self.w = np.full(xs.shape[1], -1), np.empty_like(xs)
            self.params = self._parameter_values(xs.shape[1])
        if dt != self.dt:
            self.dt = dt
            self.kicks, self.drifts = np.array(self.split.kicks) * dt, np.array(self.split.drifts) * dt
        return xs

    def _parameter_values(self, members: int):
        return _parameters(self.chain, members)

    @staticmethod
    def _run(kernel, *args):
        """``kernel(*args)``, compiled once for every process that starts at once
        (:func:`numerics._kernels.ready`)."""
        kernels().ready(kernel, args)
        return kernel(*args)

    def _prepare(self, x: np.ndarray, dt: float, a: np.ndarray | None) -> tuple[np.ndarray, bool]:
        """:meth:`_ready`, and the force at ``x`` where none is carried in (``a`` None): the force
        and whether it was evaluated here."""
        xs = self._ready(x, dt)
        if a is not None:
            return a, False
        a = np.empty_like(x)
        code, constants, depth = self.program
        self._run(self.kernels.force, self.code, xs, _members(a), self.params, self.whole, self.half,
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
        self._run(self.kernels.span, *self._span_arguments(x, p, a, span, dt, after_span is not None))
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
        done = int(self._run(self.kernels.samples, *self._span_arguments(x, p, a, span, dt, windowed), out.signal,
                             out.least, out.largest, out.windows, out.widths))
        accel.calls += (done + (done < len(out))) * self._evaluations(span, dt, windowed) + int(first)
        return a, done


def _double_double_parameters(chain, members: int) -> tuple[np.ndarray, np.ndarray]:
    """The leading and trailing parts of ``params[b]`` per member, each the double-double nearest
    the exact value from the chain's doubles: ``(delta, k, eta^-2)`` for the woodpile, ``(delta, w,
    1 + w)``, ``w = eta^-2``, for the diatomic chain (:func:`numerics._double_double.force`)."""
    column = lambda v: np.broadcast_to(np.asarray(v, dtype=float).reshape(-1), (members,))
    delta, eta = column(chain.delta), column(chain.eta)
    rows = []
    for b in range(members):
        w = 1 / Fraction(float(eta[b])) ** 2
        middle = Fraction(float(column(chain.k)[b])) if isinstance(chain, Woodpile) else w
        last = w if isinstance(chain, Woodpile) else 1 + w
        rows.append([nearest(v) for v in (Fraction(float(delta[b])), middle, last)])
    parts = np.array(rows)  # (members, 3, 2)
    return np.ascontiguousarray(parts[..., 0]), np.ascontiguousarray(parts[..., 1])


class DoubleDoubleScheme(CompiledScheme):
    """:class:`CompiledScheme` on a double-double state (:mod:`numerics._double_double`): the
    arrays ``x``, ``p`` handed in hold each entry's leading double (what the run and every reader of
    the state see), and the scheme carries their trailing parts (zero for a state it has not seen:
    its doubles are then exact) and the force's between calls."""

    def __init__(self, split: Splitting, chain, window: MovingWindow) -> None:
        super().__init__(split, chain, window)
        self.kernels = double_double_kernels()
        self.state: np.ndarray | None = None  # the leading array whose trailing parts are held
        self.low = self.force_low = np.empty(0)
        self.force_high: np.ndarray | None = None

    def _parameter_values(self, members: int):
        return _double_double_parameters(self.chain, members)

    def _prepare(self, x: np.ndarray, dt: float, a: np.ndarray | None) -> tuple[np.ndarray, bool]:
        xs = self._ready(x, dt)
        if x is not self.state:
            self.state, self.low, self.force_high = x, np.zeros((2, *xs.shape)), None
        if a is not None and a is self.force_high:
            return a, False
        self.force_high, self.force_low = np.empty_like(x), np.empty(xs.shape)
        code, constants, depth = self.program
        stack = np.empty((depth, x.shape[-1]))
        self._run(self.kernels.force, self.code, xs, self.low[0], _members(self.force_high), self.force_low,
                  *self.params, self.whole, self.half, np.empty((self.kernels.WORK_ROWS, x.shape[-1])), code,
                  constants, stack, stack.copy())
        return self.force_high, True

    def _span_arguments(self, x: np.ndarray, p: np.ndarray, a: np.ndarray, span: float, dt: float,
                        windowed: bool) -> tuple:
        steps = max(1, int(round(span / dt)))
        return (self.code, _members(x), self.low[0], _members(p), self.low[1], _members(a), self.force_low,
                *self.params, self.whole, self.half, self.kicks, self.drifts, self.kicks[-1] + self.kicks[0], steps,
                self.window.table, self.sites, self.rows, self.at, self.w, windowed, *self.program)


def _members(y: np.ndarray) -> np.ndarray:
    """A state as ``(2, members, cells)``: one run is a batch of one (a view: in place)."""
    return y.reshape(2, -1, y.shape[-1])


def scheme_for(kernel: str, chain, integrator: str, precision: str, window: MovingWindow) -> CompiledScheme | None:
    """The compiled scheme a run takes under ``kernel`` (see :data:`KERNELS`), or None for numpy;
    ParameterError when ``kernel`` is unknown, or ``compiled`` is asked for and cannot be had, or the
    run is in double-double, which has no numpy kernel, and cannot have the compiled one."""
    if kernel not in KERNELS:
        raise ParameterError(f"unknown kernel {kernel!r}: choose from {', '.join(KERNELS)}")
    if kernel == "numpy" and precision != DOUBLE_DOUBLE:
        return None  # without asking for numba (its import is slow)
    why = "the numpy kernel was asked for" if kernel == "numpy" else unsupported(chain, integrator, precision)
    if why is not None and precision == DOUBLE_DOUBLE:
        raise ParameterError(f"precision {DOUBLE_DOUBLE!r} runs only in the compiled kernel: {why}")
    if kernel == "compiled" and why is not None:
        raise ParameterError(f"no compiled kernel: {why}")
    if why is not None:
        return None
    scheme = DoubleDoubleScheme if precision == DOUBLE_DOUBLE else CompiledScheme
    return scheme(SPLITTINGS[integrator], chain, window)
