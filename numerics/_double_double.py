"""The fixed-step splittings in double-double arithmetic, compiled with numba: the loops behind
:class:`numerics.compiled.DoubleDoubleScheme`, imported with :mod:`numerics._kernels`.

A double-double number is an unevaluated sum ``hi + lo`` of two doubles with ``|lo| <= ulp(hi)/2``,
about 106 bits of mantissa (unit round-off ``2^-104``, Dekker 1971, Numer. Math. 18, 224; Hida, Li
& Bailey 2001, "Algorithms for quad-double precision floating point arithmetic", ARITH-15). Its
operations are built from error-free transformations: :func:`two_sum` (Knuth, TAOCP vol. 2,
4.2.2 Theorem B) gives ``a + b = s + e`` exactly, :func:`two_prod` gives ``a b = p + e`` exactly by
one fused multiply-add (LLVM's ``llvm.fma``: one rounding, in hardware where the CPU has it, else
libm's ``fma``). The loops are those of :mod:`numerics._kernels` (the same kicks, drifts, window and
bond forces in the same order) with each double operation replaced by its double-double one; the
state, the force and the parameters each have a leading and a trailing array. The window's
position and everything a sample records are read from the leading parts (:func:`_kernels.record`):
the double nearest the state.
"""
from __future__ import annotations

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from ._kernels import WOODPILE, _jit, finite, record, window_weights

_inline = numba.njit(cache=True, nogil=True, inline="always")  # a cell's body, inlined into its loop

WORK_ROWS = 6  # the force's work rows: two bond forces and a compression, each a leading and a trailing row


@intrinsic
def fma(typingctx, a, b, c):
    """``a b + c`` with one rounding (``llvm.fma.f64``)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


@_jit
def two_sum(a, b):
    """``s = fl(a + b)`` and its error ``e``: ``a + b = s + e`` exactly (Knuth's TwoSum)."""
    s = a + b
    v = s - a
    return s, (a - (s - v)) + (b - v)


@_jit
def quick_two_sum(a, b):
    """:func:`two_sum` for ``|a| >= |b|`` (Dekker's Fast2Sum): the normalisation of ``a + b``."""
    s = a + b
    return s, b - (s - a)


@_jit
def two_prod(a, b):
    """``p = fl(a b)`` and its error ``e = fma(a, b, -p)``: ``a b = p + e`` exactly."""
    p = a * b
    return p, fma(a, b, -p)


@_jit
def add(ah, al, bh, bl):
    """``a + b``, each a double-double: the leading parts' exact sum, the trailing parts added to
    its error, normalised (Joldes, Muller & Popescu 2017, ACM TOMS 44, art. 15: SloppyDWPlusDW). Its
    error is within a few ``2^-106 (|a| + |b|)``: the size of the operands' own round-off, so a
    difference that cancels is as accurate as its operands allow, if not to ``2^-104`` of itself."""
    s, e = two_sum(ah, bh)
    return quick_two_sum(s, e + (al + bl))


@_jit
def mul(ah, al, bh, bl):
    """``a b``, each a double-double (the term ``al bl`` is below the result's round-off)."""
    p, e = two_prod(ah, bh)
    return quick_two_sum(p, e + (ah * bl + al * bh))


@_jit
def scale(ah, al, b):
    """``a b`` for a double-double ``a`` and a double ``b``."""
    p, e = two_prod(ah, b)
    return quick_two_sum(p, e + al * b)


@_jit
def sqrt(ah, al):
    """``sqrt(a)`` for ``a >= 0``: the double root ``s`` and one Newton correction
    ``(a - s^2) / (2 s)``, with ``s^2`` exact by :func:`two_prod` (Hida, Li & Bailey, sec. 4);
    ``a = 0`` gives 0 and a NaN a NaN (without a branch, so that the loops vectorise)."""
    s = np.sqrt(ah)
    p, e = two_prod(s, s)
    half_inverse = 0.5 / s if s > 0.0 else 0.0
    return quick_two_sum(s, (((ah - p) - e) + al) * half_inverse)


@_jit
def contacts(xh, xl, b, row, dh, dl, whole, half, oh, ol, ch, cl):
    """:func:`numerics._kernels.contacts` in double-double: ``o = [delta - x[row, b]]_+^alpha``,
    ``alpha = whole + half/2`` (a NaN stays a NaN), pass by pass; ``c`` a work row pair."""
    C = xh.shape[2]
    for n in range(C):
        h, l = add(dh, dl, -xh[row, b, n], -xl[row, b, n])
        closed = not h < 0.0  # a normalised double-double has the sign of its leading part
        ch[n], cl[n] = (h, l) if closed else (0.0, 0.0)
    if half:
        for n in range(C):
            oh[n], ol[n] = sqrt(ch[n], cl[n])
    else:
        oh[:], ol[:] = 1.0, 0.0
    for _ in range(whole):
        for n in range(C):
            oh[n], ol[n] = mul(oh[n], ol[n], ch[n], cl[n])


@_jit
def neighbour_difference(fh, fl, th, tl):
    """``t = (2 f_n - f_{n-1}) - f_{n+1}`` (periodic), as :func:`numerics.chains.neighbour_difference`
    with weight 2."""
    C = fh.shape[0]
    for n in range(C):
        i, j = n - 1 if n > 0 else C - 1, n + 1 if n < C - 1 else 0
        uh, ul = add(2.0 * fh[n], 2.0 * fl[n], -fh[i], -fl[i])
        th[n], tl[n] = add(uh, ul, -fh[j], -fl[j])


@_jit
def woodpile_force(xh, xl, ah, al, ph, pl, whole, half, work):
    """:func:`numerics._kernels.woodpile_force` in double-double; ``p[b] = (delta, k, eta^-2)``
    (leading ``ph``, trailing ``pl``); ``work`` four rows. A pass an operation, each over few
    arrays, so that the compiler vectorises it."""
    _, B, C = xh.shape
    fh, fl, th, tl = work[0], work[1], work[2], work[3]
    for b in range(B):
        contacts(xh, xl, b, 0, ph[b, 0], pl[b, 0], whole, half, fh, fl, th, tl)
        neighbour_difference(fh, fl, th, tl)
        x0h, x0l, x1h, x1l = xh[0, b], xl[0, b], xh[1, b], xl[1, b]
        sh, sl, kh, kl, mh, ml = ah[1, b], al[1, b], ph[b, 1], pl[b, 1], ph[b, 2], pl[b, 2]
        for n in range(C):
            uh, ul = add(x0h[n], x0l[n], -x1h[n], -x1l[n])
            sh[n], sl[n] = mul(uh, ul, kh, kl)
        a0h, a0l = ah[0, b], al[0, b]
        for n in range(C):
            a0h[n], a0l[n] = add(th[n], tl[n], -sh[n], -sl[n])
        for n in range(C):
            sh[n], sl[n] = mul(sh[n], sl[n], mh, ml)


@_jit
def shifted_difference(vh, vl, fh, fl, gh, gl, wh, wl, shift, oh, ol):
    """``o_n = (v f_n - g_{n-shift}) - w g_n`` (periodic, ``shift`` +-1): a row of
    :func:`numerics._kernels.diatomic_force`, in two passes over few arrays each (so that the
    compiler vectorises them): ``o = v f`` less the shifted ``g``, then less ``w g``."""
    C = fh.shape[0]
    for n in range(C):
        i = (n - 1 if n > 0 else C - 1) if shift == 1 else (n + 1 if n < C - 1 else 0)
        th, tl = mul(vh, vl, fh[n], fl[n])
        oh[n], ol[n] = add(th, tl, -gh[i], -gl[i])
    for n in range(C):
        uh, ul = mul(wh, wl, gh[n], gl[n])
        oh[n], ol[n] = add(oh[n], ol[n], -uh, -ul)


@_jit
def diatomic_force(xh, xl, ah, al, ph, pl, whole, half, work):
    """:func:`numerics._kernels.diatomic_force` in double-double; ``p[b] = (delta, w, 1 + w)``,
    ``w = eta^-2``; ``work`` six rows (the even and odd bonds' forces, a compression)."""
    _, B, C = xh.shape
    eh, el, oh, ol = work[0], work[1], work[2], work[3]
    for b in range(B):
        contacts(xh, xl, b, 0, ph[b, 0], pl[b, 0], whole, half, eh, el, work[4], work[5])
        contacts(xh, xl, b, 1, ph[b, 0], pl[b, 0], whole, half, oh, ol, work[4], work[5])
        wh, wl, vh, vl = ph[b, 1], pl[b, 1], ph[b, 2], pl[b, 2]
        shifted_difference(vh, vl, eh, el, oh, ol, wh, wl, 1, ah[0, b], al[0, b])
        shifted_difference(vh, vl, oh, ol, eh, el, wh, wl, -1, ah[1, b], al[1, b])


@_jit
def force(chain, xh, xl, ah, al, ph, pl, whole, half, work):
    """The chain's accelerations ``a`` at ``x`` (:func:`numerics._kernels.force`); ``work`` is
    ``WORK_ROWS`` rows of the cells' length."""
    if chain == WOODPILE:
        woodpile_force(xh, xl, ah, al, ph, pl, whole, half, work)
    else:
        diatomic_force(xh, xl, ah, al, ph, pl, whole, half, work)


@_jit
def axpy(yh, yl, h, zh, zl):
    """``y += h z`` in place, ``y``, ``z`` double-double, ``h`` a double (a kick or a drift)."""
    R, B, C = yh.shape
    for r in range(R):
        for b in range(B):
            for n in range(C):
                qh, ql = scale(zh[r, b, n], zl[r, b, n], h)
                yh[r, b, n], yl[r, b, n] = add(yh[r, b, n], yl[r, b, n], qh, ql)


@_jit
def window(xh, xl, vh, vl, table, sites, rows, at, w):
    """The moving window (:func:`numerics._kernels.window`) on the double-double ``x`` and ``v``,
    about the leading parts' strain minimum."""
    window_weights(xh, table, sites, rows, at, w)
    R, B, C = xh.shape
    for r in range(R):
        for b in range(B):
            for n in range(C):
                xh[r, b, n], xl[r, b, n] = scale(xh[r, b, n], xl[r, b, n], w[r, b, n])
                vh[r, b, n], vl[r, b, n] = scale(vh[r, b, n], vl[r, b, n], w[r, b, n])


@_jit
def span(chain, xh, xl, vh, vl, ah, al, ph, pl, whole, half, kicks, drifts, joined, steps, table, sites, rows,
         at, w, windowed):
    """:func:`numerics._kernels.span` in double-double (``v`` the momenta)."""
    last = drifts.shape[0] - 1
    work = np.empty((WORK_ROWS, xh.shape[2]))
    axpy(vh, vl, kicks[0], ah, al)
    for step in range(steps):
        for i in range(last + 1):
            axpy(xh, xl, drifts[i], vh, vl)
            force(chain, xh, xl, ah, al, ph, pl, whole, half, work)
            axpy(vh, vl, joined if i == last and step < steps - 1 else kicks[i + 1], ah, al)
    if windowed:
        window(xh, xl, vh, vl, table, sites, rows, at, w)
        force(chain, xh, xl, ah, al, ph, pl, whole, half, work)


@_jit
def samples(chain, xh, xl, vh, vl, ah, al, ph, pl, whole, half, kicks, drifts, joined, steps, table, sites, rows,
            at, w, windowed, signal, least, largest, windows, widths):
    """:func:`numerics._kernels.samples` in double-double: each sample recorded from the leading
    parts; returns how many were recorded."""
    for s in range(signal.shape[0]):
        span(chain, xh, xl, vh, vl, ah, al, ph, pl, whole, half, kicks, drifts, joined, steps, table, sites, rows,
             at, w, windowed)
        if not finite(xh):
            return s
        record(chain, xh, rows, s, signal, least, largest, windows, widths)
    return signal.shape[0]
