"""The numba loops behind :mod:`numerics.compiled`, imported by :func:`numerics.compiled.kernels` on
the first run that may take them, not with the package (numba is slow to import). Each repeats a
numpy kernel operation for operation, in the same order; see :mod:`numerics.compiled` for why and
for what calls them. Compiled code is cached on disk (``numba.config.CACHE_DIR``, by default
``numba`` under the workbench's cache root, :mod:`nanoptera.paths`), so a process compiles only
what no earlier one has."""
from __future__ import annotations

import numba
import numpy as np

from nanoptera.paths import cache_root

from .chains import Woodpile

WOODPILE = Woodpile.kernel_code  # a module constant, as numba compiles it in

if not numba.config.CACHE_DIR:  # unless the user chose one (NUMBA_CACHE_DIR): under the workbench's cache
    # root, not beside the installed sources, where pip would leave the compiled files behind on uninstall
    numba.config.CACHE_DIR = str(cache_root() / "numba")


def _jit(fn):
    return numba.njit(cache=True, nogil=True)(fn)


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
def woodpile_force(x, a, params, whole, half, f, _, c):
    """:meth:`numerics.chains.Woodpile.relative`; ``params[b] = (delta, k, eta^2)``; ``f``, ``c`` work rows."""
    _, B, C = x.shape
    for b in range(B):
        delta, k, eta2 = params[b, 0], params[b, 1], params[b, 2]
        contacts(x, b, 0, delta, whole, half, f, c)
        for n in range(C):
            before, after = f[n - 1 if n > 0 else C - 1], f[n + 1 if n < C - 1 else 0]
            spring = (x[0, b, n] - x[1, b, n]) * k
            a[0, b, n] = ((f[n] * 2.0 - before) - after) - spring
            a[1, b, n] = spring / eta2


@_jit
def diatomic_force(x, a, params, whole, half, fe, fo, c):
    """:meth:`numerics.chains.Diatomic.relative`; ``params[b] = (delta, w, 1 + w)``, ``w = eta^-2``;
    ``fe``, ``fo``, ``c`` work rows."""
    _, B, C = x.shape
    for b in range(B):
        delta, w, w1 = params[b, 0], params[b, 1], params[b, 2]
        contacts(x, b, 0, delta, whole, half, fe, c)
        contacts(x, b, 1, delta, whole, half, fo, c)
        for n in range(C):
            a[0, b, n] = (w1 * fe[n] - fo[n - 1 if n > 0 else C - 1]) - w * fo[n]
            a[1, b, n] = (w1 * fo[n] - fe[n + 1 if n < C - 1 else 0]) - w * fe[n]


@_jit
def force(chain, x, a, params, whole, half, work):
    """The chain's accelerations ``a`` at ``x`` (``chain``: the lattice's ``kernel_code``, see
    :class:`numerics.chains.Woodpile`); ``work`` is three rows of the cells' length."""
    if chain == WOODPILE:
        woodpile_force(x, a, params, whole, half, work[0], work[1], work[2])
    else:
        diatomic_force(x, a, params, whole, half, work[0], work[1], work[2])


@_jit
def window(x, p, table, sites, rows, at, w):
    """:class:`~numerics.window.MovingWindow` and ``Simulation._window``: each member's strain
    minimum (``np.argmin``'s, in site order: strain ``i = rows m + r`` is ``x[r, b, m]``) is the bond ``j``,
    and every entry is multiplied by ``table[(site - j) mod M]``. ``w[:, b]`` holds member ``b``'s
    window for the bond ``at[b]``, looked up again only when the pulse has moved to another bond."""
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
        for r in range(R):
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
         windowed):
    """:func:`numerics.integrators.compose` with the drift, the window and one chain's force."""
    last = drifts.shape[0] - 1
    work = np.empty((3, x.shape[2]))
    axpy(p, kicks[0], a)
    for step in range(steps):
        for i in range(last + 1):
            axpy(x, drifts[i], p)
            force(chain, x, a, params, whole, half, work)
            axpy(p, joined if i == last and step < steps - 1 else kicks[i + 1], a)
    if windowed:
        window(x, p, table, sites, rows, at, w)
        force(chain, x, a, params, whole, half, work)
