"""The fixed-step splittings in double-double arithmetic, compiled with numba: the loops behind
:class:`numerics.compiled.DoubleDoubleScheme`, imported with :mod:`numerics._kernels`.

A double-double number is an unevaluated sum ``hi + lo`` of two doubles with ``|lo| <= ulp(hi)/2``,
about 106 bits of mantissa (its operations within small multiples of ``u^2 = 2^-106``: Dekker 1971,
Numer. Math. 18, 224; Hida, Li & Bailey 2001, "Algorithms for quad-double precision floating point
arithmetic", ARITH-15; Joldes, Muller & Popescu 2017, ACM TOMS 44, art. 15). Its
operations are built from error-free transformations: :func:`two_sum` (Knuth, TAOCP vol. 2,
4.2.2 Theorem B) gives ``a + b = s + e`` exactly, :func:`two_prod` gives ``a b = p + e`` exactly by
one fused multiply-add (LLVM's ``llvm.fma``: one rounding, in hardware where the CPU has it, else
libm's ``fma``). The loops are those of :mod:`numerics._kernels` (the same kicks, drifts, window,
bond forces and law programs) with each double operation replaced by its double-double one, the
forces taken in passes over few arrays each so that the compiler vectorises every pass; the state,
the force and the parameters each have a leading and a trailing array. The window's
position and everything a sample records are read from the leading parts (:func:`_kernels.record`):
the double nearest the state.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from ._kernels import WOODPILE, _jit, finite, record, window_weights
from .doubleword import nearest
from .lawprogram import ADD, DIV, EXP, MUL, NEG, POW_CONST, PUSH_CONST, PUSH_R, SQRT, SUB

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


LN2 = (0.6931471805599453, 2.3190468138462996e-17)  # log 2 as a double-double (Hida, Li & Bailey's constant)
TAYLOR_TERMS = 11  # 1/k!, k < 11: the series of exp(r) - 1 past its last term is under 2^-106 |r| for |r| < 2^-10
INVERSE_FACTORIALS = np.array([nearest(Fraction(1, math.factorial(k))) for k in range(TAYLOR_TERMS)])
HALVINGS = 9  # exp(r) - 1 summed at r / 2^9, then doubled back 9 times
K_MAX = 1100  # |k| of exp's reduction a = k log 2 + r: past the double range either way
POWERS_OF_TWO = np.array([math.ldexp(1.0, j) for j in range(-K_MAX // 2, K_MAX // 2 + 1)])  # 2^j, |j| <= K_MAX/2


@_jit
def divide(ah, al, bh, bl):
    """``a / b``: the double quotient and one correction from the exact remainder (Hida, Li &
    Bailey's sloppy division)."""
    q = ah / bh
    ph, pl = scale(bh, bl, q)
    rh, rl = add(ah, al, -ph, -pl)
    return quick_two_sum(q, rh / bh)


@_jit
def exp_row(h, l, minus_one):
    """``exp(a)`` (``exp(a) - 1`` where ``minus_one``) of every double-double ``a = (h, l)`` of a row,
    in place: ``a = k log 2 + r``, ``|r| <= log(2)/2`` (``k = 0`` for ``exp(a) - 1`` at ``|a| <= 1/2``,
    so that it keeps its accuracy relative to itself), the Taylor series of ``exp(r) - 1`` at
    ``r / 2^HALVINGS`` (exact scaling), then ``HALVINGS`` doublings ``e(2r) = 2 e(r) + e(r)^2``, which
    keep its relative accuracy (Hida, Li & Bailey sec. 5; Muller, Elementary Functions, ch. 11), and
    ``2^k (1 + e)``; 0 and inf past the double range, a NaN a NaN. Pass by pass over the row (each
    pass one step of the series for every entry), so that the compiler vectorises each."""
    C = h.shape[0]
    k, rh, rl, sh, sl = np.empty(C), np.empty(C), np.empty(C), np.empty(C), np.empty(C)
    for n in range(C):
        small = minus_one and abs(h[n]) <= 0.5
        k[n] = 0.0 if small else min(max(np.floor(h[n] / LN2[0] + 0.5), -K_MAX), K_MAX)
        th, tl = scale(LN2[0], LN2[1], k[n])
        uh, ul = add(h[n], l[n], -th, -tl)
        rh[n], rl[n] = uh * 2.0**-HALVINGS, ul * 2.0**-HALVINGS
        sh[n], sl[n] = INVERSE_FACTORIALS[TAYLOR_TERMS - 1, 0], INVERSE_FACTORIALS[TAYLOR_TERMS - 1, 1]
    for j in range(TAYLOR_TERMS - 2, 0, -1):
        ch, cl = INVERSE_FACTORIALS[j, 0], INVERSE_FACTORIALS[j, 1]
        for n in range(C):
            uh, ul = mul(sh[n], sl[n], rh[n], rl[n])
            sh[n], sl[n] = add(uh, ul, ch, cl)
    for n in range(C):
        sh[n], sl[n] = mul(sh[n], sl[n], rh[n], rl[n])
    for _ in range(HALVINGS):
        for n in range(C):
            uh, ul = mul(sh[n], sl[n], sh[n], sl[n])
            sh[n], sl[n] = add(2.0 * sh[n], 2.0 * sl[n], uh, ul)
    for n in range(C):
        a = h[n]
        if minus_one and k[n] == 0.0:
            h[n], l[n] = sh[n], sl[n]
            continue
        eh, el = add(sh[n], sl[n], 1.0, 0.0)
        half = int(k[n]) // 2  # 2^k in two exact factors, each within the double range
        f, g = POWERS_OF_TWO[half + K_MAX // 2], POWERS_OF_TWO[int(k[n]) - half + K_MAX // 2]
        eh, el = (eh * f) * g, (el * f) * g
        if minus_one:
            eh, el = add(eh, el, -1.0, 0.0)
        if a > 709.78:
            eh, el = np.inf, 0.0
        elif a < -745.2:
            eh, el = (-1.0 if minus_one else 0.0), 0.0
        h[n], l[n] = (eh, el) if a == a else (a, a)


@_jit
def power(ah, al, e):
    """``a^e`` for ``e = 1/2`` (:func:`sqrt`) or an integer (binary powering; its reciprocal for
    ``e < 0``): the exponents :func:`numerics.lawprogram.double_double_unsupported` lets through."""
    if e == 0.5:
        return sqrt(ah, al)
    m = int(abs(e))
    ph, pl, bh, bl = 1.0, 0.0, ah, al
    while m > 0:
        if m & 1:
            ph, pl = mul(ph, pl, bh, bl)
        bh, bl = mul(bh, bl, bh, bl)
        m >>= 1
    return divide(1.0, 0.0, ph, pl) if e < 0 else (ph, pl)


@_jit
def binary_row(op, uh, ul, vh, vl):
    """``u = u op v`` entry by entry for the arithmetic instructions, each in a loop of its own."""
    C = uh.shape[0]
    if op == ADD:
        for n in range(C):
            uh[n], ul[n] = add(uh[n], ul[n], vh[n], vl[n])
    elif op == SUB:
        for n in range(C):
            uh[n], ul[n] = add(uh[n], ul[n], -vh[n], -vl[n])
    elif op == MUL:
        for n in range(C):
            uh[n], ul[n] = mul(uh[n], ul[n], vh[n], vl[n])
    else:  # DIV
        for n in range(C):
            uh[n], ul[n] = divide(uh[n], ul[n], vh[n], vl[n])


@_jit
def power_row(h, l, e):
    """``a = a^e`` entry by entry (:func:`power`), the square in a loop of its own."""
    C = h.shape[0]
    if e == 2.0:
        for n in range(C):
            h[n], l[n] = mul(h[n], l[n], h[n], l[n])
    else:
        for n in range(C):
            h[n], l[n] = power(h[n], l[n], e)


@_jit
def law_row(code, constants, rh, rl, oh, ol, sh, sl):
    """:func:`numerics._kernels.law_row` in double-double: ``o = F(r)`` by the program
    ``code``/``constants`` (its constants doubles, exact as double-doubles), an instruction a pass;
    ``sh``, ``sl`` the stack's rows."""
    C = rh.shape[0]
    top = -1
    for i in range(code.shape[0]):
        op, arg = code[i, 0], code[i, 1]
        if op == PUSH_R or op == PUSH_CONST:
            top += 1
            for n in range(C):
                sh[top, n], sl[top, n] = (rh[n], rl[n]) if op == PUSH_R else (constants[arg], 0.0)
        elif op == NEG:
            for n in range(C):
                sh[top, n], sl[top, n] = -sh[top, n], -sl[top, n]
        elif op == POW_CONST:
            power_row(sh[top], sl[top], constants[arg])
        elif ADD <= op <= DIV:
            binary_row(op, sh[top - 1], sl[top - 1], sh[top], sl[top])
            top -= 1
        elif op == SQRT:  # a loop an operation, the dispatch outside it
            for n in range(C):
                sh[top, n], sl[top, n] = sqrt(sh[top, n], sl[top, n])
        else:  # EXP, EXPM1
            exp_row(sh[top], sl[top], op != EXP)
    for n in range(C):
        oh[n], ol[n] = sh[0, n], sl[0, n]


@_jit
def bonds(xh, xl, b, row, ph, pl, whole, half, oh, ol, ch, cl, code, constants, sh, sl):
    """The bonds' compressive forces of one row: the Hertzian contact (:func:`contacts`) where
    ``code`` is empty, else the generated law's program (:func:`law_row`)."""
    if code.shape[0] == 0:
        contacts(xh, xl, b, row, ph[b, 0], pl[b, 0], whole, half, oh, ol, ch, cl)
    else:
        law_row(code, constants, xh[row, b], xl[row, b], oh, ol, sh, sl)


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
def woodpile_force(xh, xl, ah, al, ph, pl, whole, half, work, code, constants, stack_h, stack_l):
    """:func:`numerics._kernels.woodpile_force` in double-double; ``p[b] = (delta, k, eta^-2)``
    (leading ``ph``, trailing ``pl``); ``work`` four rows. A pass an operation, each over few
    arrays, so that the compiler vectorises it."""
    _, B, C = xh.shape
    fh, fl, th, tl = work[0], work[1], work[2], work[3]
    for b in range(B):
        bonds(xh, xl, b, 0, ph, pl, whole, half, fh, fl, th, tl, code, constants, stack_h, stack_l)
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
def diatomic_force(xh, xl, ah, al, ph, pl, whole, half, work, code, constants, stack_h, stack_l):
    """:func:`numerics._kernels.diatomic_force` in double-double; ``p[b] = (delta, w, 1 + w)``,
    ``w = eta^-2``; ``work`` six rows (the even and odd bonds' forces, a compression)."""
    _, B, C = xh.shape
    eh, el, oh, ol = work[0], work[1], work[2], work[3]
    for b in range(B):
        bonds(xh, xl, b, 0, ph, pl, whole, half, eh, el, work[4], work[5], code, constants, stack_h, stack_l)
        bonds(xh, xl, b, 1, ph, pl, whole, half, oh, ol, work[4], work[5], code, constants, stack_h, stack_l)
        wh, wl, vh, vl = ph[b, 1], pl[b, 1], ph[b, 2], pl[b, 2]
        shifted_difference(vh, vl, eh, el, oh, ol, wh, wl, 1, ah[0, b], al[0, b])
        shifted_difference(vh, vl, oh, ol, eh, el, wh, wl, -1, ah[1, b], al[1, b])


@_jit
def force(chain, xh, xl, ah, al, ph, pl, whole, half, work, code, constants, stack_h, stack_l):
    """The chain's accelerations ``a`` at ``x`` (:func:`numerics._kernels.force`); ``work`` is
    ``WORK_ROWS`` rows of the cells' length; ``code``, ``constants``: a generated law's program
    (empty: the Hertzian contact), ``stack_h``, ``stack_l`` its rows."""
    if chain == WOODPILE:
        woodpile_force(xh, xl, ah, al, ph, pl, whole, half, work, code, constants, stack_h, stack_l)
    else:
        diatomic_force(xh, xl, ah, al, ph, pl, whole, half, work, code, constants, stack_h, stack_l)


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
         at, w, windowed, code, constants, depth):
    """:func:`numerics._kernels.span` in double-double (``v`` the momenta)."""
    last = drifts.shape[0] - 1
    work = np.empty((WORK_ROWS, xh.shape[2]))
    stack_h, stack_l = np.empty((depth, xh.shape[2])), np.empty((depth, xh.shape[2]))
    law = (code, constants, stack_h, stack_l)
    axpy(vh, vl, kicks[0], ah, al)
    for step in range(steps):
        for i in range(last + 1):
            axpy(xh, xl, drifts[i], vh, vl)
            force(chain, xh, xl, ah, al, ph, pl, whole, half, work, *law)
            axpy(vh, vl, joined if i == last and step < steps - 1 else kicks[i + 1], ah, al)
    if windowed:
        window(xh, xl, vh, vl, table, sites, rows, at, w)
        force(chain, xh, xl, ah, al, ph, pl, whole, half, work, *law)


@_jit
def samples(chain, xh, xl, vh, vl, ah, al, ph, pl, whole, half, kicks, drifts, joined, steps, table, sites, rows,
            at, w, windowed, code, constants, depth, signal, least, largest, windows, widths):
    """:func:`numerics._kernels.samples` in double-double: each sample recorded from the leading
    parts; returns how many were recorded."""
    for s in range(signal.shape[0]):
        span(chain, xh, xl, vh, vl, ah, al, ph, pl, whole, half, kicks, drifts, joined, steps, table, sites, rows,
             at, w, windowed, code, constants, depth)
        if not finite(xh):
            return s
        record(chain, xh, rows, s, signal, least, largest, windows, widths)
    return signal.shape[0]
