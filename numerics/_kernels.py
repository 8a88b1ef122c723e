"""The numba loops behind :mod:`numerics.compiled`, imported by :func:`numerics.compiled.kernels` on
the first run that may take them, not with the package (numba is slow to import). Each repeats a
numpy kernel operation for operation, in the same order; see :mod:`numerics.compiled` for why and
for what calls them. Compiled code is cached on disk (``numba.config.CACHE_DIR``, by default
``numba`` under the workbench's cache root, :mod:`nanoptera.paths`), so a process compiles only
what no earlier one has."""
from __future__ import annotations

from pathlib import Path

import numba
import numpy as np

from nanoptera.paths import cache_root, exclusive

from .chains import Woodpile
from .lawprogram import (ABS, ADD, COS, COSH, DIV, EQUAL, EXP, EXPM1, GREATER, GREATER_EQUAL, LESS, LESS_EQUAL, LOG,
                         LOG1P, MAXIMUM, MINIMUM, MUL, NEG, POW, POW_CONST, PUSH_CONST, PUSH_R, SELECT, SIN, SINH,
                         SQRT, SUB, TAN, TANH)

WOODPILE = Woodpile.kernel_code  # a module constant, as numba compiles it in

if not numba.config.CACHE_DIR:  # unless the user chose one (NUMBA_CACHE_DIR): under the workbench's cache
    # root, not beside the installed sources, where pip would leave the compiled files behind on uninstall
    numba.config.CACHE_DIR = str(cache_root() / "numba")


def _jit(fn):
    return numba.njit(cache=True, nogil=True)(fn)


def ready(kernel, args: tuple) -> None:
    """``kernel`` compiled for the types of ``args``, or loaded from numba's disk cache, where this
    process holds none of it yet: under an exclusive lock on that cache's folder, so that processes
    starting at once (a report's workers) compile each loop once and the others load it."""
    if not kernel.signatures:
        with exclusive(Path(numba.config.CACHE_DIR) / "compile.lock"):
            kernel.compile(tuple(numba.typeof(a) for a in args))


@_jit
def contacts(x, b, row, delta, whole, half, out, c):
    """:func:`numerics.chains.contact` of one row's bonds, ``out[n] = [delta - x[row, b, n]]_+^alpha``
    (``0.0 if c < 0``: a NaN stays a NaN), pass by pass as numpy does it (so the loops vectorise);
    ``c`` a work row."""
    C = x.shape[2]
    for n in range(C):
        compression = delta - x[row, b, n]
        c[n] = 0.0 if compression < 0.0 else compression
    if half:
        for n in range(C):
            out[n] = np.sqrt(c[n])
    else:
        out[:] = 1.0
    for _ in range(whole):
        for n in range(C):
            out[n] *= c[n]


@_jit
def unary(op, v):
    """A unary instruction of :mod:`numerics.lawprogram` on one value."""
    if op == SQRT:
        return np.sqrt(v)
    if op == EXP:
        return np.exp(v)
    if op == EXPM1:
        return np.expm1(v)
    if op == LOG:
        return np.log(v)
    if op == LOG1P:
        return np.log1p(v)
    if op == SIN:
        return np.sin(v)
    if op == COS:
        return np.cos(v)
    if op == TAN:
        return np.tan(v)
    if op == SINH:
        return np.sinh(v)
    if op == COSH:
        return np.cosh(v)
    if op == TANH:
        return np.tanh(v)
    if op == ABS:
        return abs(v)
    return np.arctan(v)  # ARCTAN


@_jit
def binary(op, u, v):
    """An arithmetic, comparison or extremum instruction of :mod:`numerics.lawprogram`
    (``maximum``/``minimum`` propagate a NaN, as numpy's do)."""
    if op == ADD:
        return u + v
    if op == SUB:
        return u - v
    if op == MUL:
        return u * v
    if op == DIV:
        return u / v
    if op == POW:
        return u**v
    if op == MAXIMUM:
        return u if (u != u or u >= v) else v
    if op == MINIMUM:
        return u if (u != u or u <= v) else v
    if op == LESS:
        return 1.0 if u < v else 0.0
    if op == LESS_EQUAL:
        return 1.0 if u <= v else 0.0
    if op == GREATER:
        return 1.0 if u > v else 0.0
    if op == GREATER_EQUAL:
        return 1.0 if u >= v else 0.0
    if op == EQUAL:
        return 1.0 if u == v else 0.0
    return 1.0 if u != v else 0.0  # NOT_EQUAL


@_jit
def scalar_power(u, e):
    """``u**e`` for a constant ``e`` as ``ndarray.__pow__`` takes it (its fast paths)."""
    if e == 2.0:
        return u * u
    if e == 0.5:
        return np.sqrt(u)
    if e == -1.0:
        return 1.0 / u
    if e == 1.0:
        return u
    return u**e


@_jit
def binary_row(op, u, v):
    """``u = u op v`` entry by entry: the arithmetic in loops of their own (the dispatch outside
    them, so that they vectorise), the rest through :func:`binary`."""
    C = u.shape[0]
    if op == ADD:
        for n in range(C):
            u[n] = u[n] + v[n]
    elif op == SUB:
        for n in range(C):
            u[n] = u[n] - v[n]
    elif op == MUL:
        for n in range(C):
            u[n] = u[n] * v[n]
    elif op == DIV:
        for n in range(C):
            u[n] = u[n] / v[n]
    else:
        for n in range(C):
            u[n] = binary(op, u[n], v[n])


@_jit
def unary_row(op, u):
    """``u = op(u)`` entry by entry, the square root and exp in loops of their own."""
    C = u.shape[0]
    if op == SQRT:
        for n in range(C):
            u[n] = np.sqrt(u[n])
    elif op == EXP:
        for n in range(C):
            u[n] = np.exp(u[n])
    else:
        for n in range(C):
            u[n] = unary(op, u[n])


@_jit
def power_row(u, e):
    """``u = u**e`` for a constant ``e`` (:func:`scalar_power`), the square in a loop of its own."""
    C = u.shape[0]
    if e == 2.0:
        for n in range(C):
            u[n] = u[n] * u[n]
    else:
        for n in range(C):
            u[n] = scalar_power(u[n], e)


@_jit
def law_row(code, constants, row, out, stack):
    """``out = F(row)`` for the :mod:`numerics.lawprogram` program ``code``/``constants``, an
    instruction a pass over the cells; ``stack`` holds the program's depth of rows."""
    C = row.shape[0]
    top = -1
    for i in range(code.shape[0]):
        op, arg = code[i, 0], code[i, 1]
        if op == PUSH_R:
            top += 1
            for n in range(C):
                stack[top, n] = row[n]
        elif op == PUSH_CONST:
            top += 1
            value = constants[arg]
            for n in range(C):
                stack[top, n] = value
        elif op == NEG:
            for n in range(C):
                stack[top, n] = -stack[top, n]
        elif op == SELECT:  # select: pairs (condition, value) on top, the first true condition's value, else NaN
            base = top - 2 * arg + 1
            for n in range(C):
                value = np.nan
                for j in range(arg):
                    if stack[base + 2 * j, n] != 0.0:
                        value = stack[base + 2 * j + 1, n]
                        break
                stack[base, n] = value
            top = base
        elif op == POW_CONST:
            power_row(stack[top], constants[arg])
        elif op >= MAXIMUM or ADD <= op <= POW:
            binary_row(op, stack[top - 1], stack[top])
            top -= 1
        else:
            unary_row(op, stack[top])
    for n in range(C):
        out[n] = stack[0, n]


@_jit
def compression(x, b, row, delta, whole, half, out, c, code, constants, stack):
    """The bonds' compressive forces of one row: the Hertzian contact (:func:`contacts`) where
    ``code`` is empty, else the generated law's program (:func:`law_row`)."""
    if code.shape[0] == 0:
        contacts(x, b, row, delta, whole, half, out, c)
    else:
        law_row(code, constants, x[row, b], out, stack)


@_jit
def woodpile_force(x, a, params, whole, half, f, _, c, code, constants, stack):
    """:meth:`numerics.chains.Woodpile.relative`; ``params[b] = (delta, k, eta^2)``; ``f``, ``c`` work rows."""
    _, B, C = x.shape
    for b in range(B):
        delta, k, eta2 = params[b, 0], params[b, 1], params[b, 2]
        compression(x, b, 0, delta, whole, half, f, c, code, constants, stack)
        for n in range(C):
            before, after = f[n - 1 if n > 0 else C - 1], f[n + 1 if n < C - 1 else 0]
            spring = (x[0, b, n] - x[1, b, n]) * k
            a[0, b, n] = ((f[n] * 2.0 - before) - after) - spring
            a[1, b, n] = spring / eta2


@_jit
def diatomic_force(x, a, params, whole, half, fe, fo, c, code, constants, stack):
    """:meth:`numerics.chains.Diatomic.relative`; ``params[b] = (delta, w, 1 + w)``, ``w = eta^-2``;
    ``fe``, ``fo``, ``c`` work rows."""
    _, B, C = x.shape
    for b in range(B):
        delta, w, w1 = params[b, 0], params[b, 1], params[b, 2]
        compression(x, b, 0, delta, whole, half, fe, c, code, constants, stack)
        compression(x, b, 1, delta, whole, half, fo, c, code, constants, stack)
        for n in range(C):
            a[0, b, n] = (w1 * fe[n] - fo[n - 1 if n > 0 else C - 1]) - w * fo[n]
            a[1, b, n] = (w1 * fo[n] - fe[n + 1 if n < C - 1 else 0]) - w * fe[n]


@_jit
def force(chain, x, a, params, whole, half, work, code, constants, stack):
    """The chain's accelerations ``a`` at ``x`` (``chain``: the lattice's ``kernel_code``, see
    :class:`numerics.chains.Woodpile`); ``work`` is three rows of the cells' length; ``code``,
    ``constants``: a generated law's program (empty: the Hertzian contact), ``stack`` its rows."""
    if chain == WOODPILE:
        woodpile_force(x, a, params, whole, half, work[0], work[1], work[2], code, constants, stack)
    else:
        diatomic_force(x, a, params, whole, half, work[0], work[1], work[2], code, constants, stack)


@_jit
def window_weights(x, table, sites, rows, at, w):
    """Each member's window of :class:`~numerics.window.MovingWindow` and ``Simulation._window``
    about its strain minimum (``np.argmin``'s, in site order: strain ``i = rows m + r`` is
    ``x[r, b, m]``), the bond ``j``: ``w[r, b, n] = table[(site - j) mod M]``. ``w[:, b]`` holds
    member ``b``'s window for the bond ``at[b]``, looked up again only when the pulse has moved to
    another bond."""
    R, B, C = x.shape
    M = table.shape[0]
    for b in range(B):
        j, least = 0, x[0, b, 0]
        nan = least != least  # as np.argmin: the first NaN, where there is one, is the minimum
        m = 0
        while m < C and not nan:
            for r in range(rows):
                v = x[r, b, m]
                if v < least:
                    j, least = rows * m + r, v
                elif v != v:
                    j, nan = rows * m + r, True
                    break
            m += 1
        if j != at[b]:
            at[b] = j
            for r in range(R):
                for n in range(C):
                    d = sites[r, n] - j
                    w[r, b, n] = table[d + M if d < 0 else d]


@_jit
def window(x, p, table, sites, rows, at, w):
    """The moving window: every entry of ``x`` and ``p`` multiplied by its member's
    :func:`window_weights`."""
    window_weights(x, table, sites, rows, at, w)
    R, B, C = x.shape
    for r in range(R):
        for b in range(B):
            for n in range(C):
                x[r, b, n] *= w[r, b, n]
                p[r, b, n] *= w[r, b, n]


@_jit
def axpy(y, h, z):
    """``y += h * z`` in place (a kick ``p += h a`` or a drift ``x += h p``)."""
    R, B, C = y.shape
    for r in range(R):
        for b in range(B):
            for n in range(C):
                y[r, b, n] += h * z[r, b, n]


@_jit
def span(chain, x, p, a, params, whole, half, kicks, drifts, joined, steps, table, sites, rows, at, w,
         windowed, code, constants, depth):
    """:func:`numerics.integrators.compose` with the drift, the window and one chain's force."""
    last = drifts.shape[0] - 1
    work = np.empty((3, x.shape[2]))
    stack = np.empty((depth, x.shape[2]))
    axpy(p, kicks[0], a)
    for step in range(steps):
        for i in range(last + 1):
            axpy(x, drifts[i], p)
            force(chain, x, a, params, whole, half, work, code, constants, stack)
            axpy(p, joined if i == last and step < steps - 1 else kicks[i + 1], a)
    if windowed:
        window(x, p, table, sites, rows, at, w)
        force(chain, x, a, params, whole, half, work, code, constants, stack)


@_jit
def record(chain, x, rows, s, signal, least, largest, windows, widths):
    """Sample ``s`` of every member, as ``Sampled.of_state`` reads it from the state: the tail signal
    (the chains' ``tail_signal``), the strain minimum's index in site order (``np.argmin``'s first;
    strain ``i = rows m + r`` is ``x[r, b, m]``), the largest strain (``np.max``'s) and the strains
    ``widths[b]`` either side of the minimum (periodic) that :class:`~numerics.sampling.PulseLocator`
    weighs, centred in ``windows[s, b]``. The state is finite here (checked before)."""
    R, B, C = x.shape
    n = rows * C
    middle = (windows.shape[2] - 1) // 2
    for b in range(B):
        for m in range(C):
            signal[s, b, m] = x[1, b, m] if chain == WOODPILE else 0.5 * (x[0, b, m] - x[1, b, m])
        j, low, high = 0, x[0, b, 0], x[0, b, 0]
        for m in range(C):
            for r in range(rows):
                v = x[r, b, m]
                if v < low:
                    j, low = rows * m + r, v
                if v > high:
                    high = v
        least[s, b], largest[s, b] = j, high
        for o in range(-widths[b], widths[b] + 1):
            i = (j + o) % n
            windows[s, b, middle + o] = x[i % rows, b, i // rows]


@_jit
def finite(x):
    """Whether every entry of the state is finite (``np.all(np.isfinite(x))``)."""
    R, B, C = x.shape
    for r in range(R):
        for b in range(B):
            for n in range(C):
                if not np.isfinite(x[r, b, n]):
                    return False
    return True


@_jit
def samples(chain, x, p, a, params, whole, half, kicks, drifts, joined, steps, table, sites, rows, at, w,
            windowed, code, constants, depth, signal, least, largest, windows, widths):
    """``signal.shape[0]`` samples: each a :func:`span` of ``steps`` steps, then :func:`record` of
    the state; returns how many were recorded, fewer where a span leaves a non-finite state (that
    span's state stays in ``x``, unrecorded, as the numpy run raises on it)."""
    for s in range(signal.shape[0]):
        span(chain, x, p, a, params, whole, half, kicks, drifts, joined, steps, table, sites, rows, at, w,
             windowed, code, constants, depth)
        if not finite(x):
            return s
        record(chain, x, rows, s, signal, least, largest, windows, widths)
    return signal.shape[0]
