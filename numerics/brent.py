"""Brent's root of a bracketed scalar function (Brent 1973, *Algorithms for Minimization without
Derivatives*, ch. 4), step for step as ``scipy.optimize.brentq`` takes it (SciPy's ``brentq.c``):
inverse quadratic interpolation or the secant where it stays inside the bracket and shrinks it fast
enough, else bisection. Written here so that a one-wave command need not import ``scipy.optimize``
(a package of many modules, slow to load, for one function); ``tests/test_brent.py`` checks it
returns SciPy's root bit for bit.
"""
from __future__ import annotations

import math
from typing import Callable

RTOL = 4 * 2.220446049250313e-16  # scipy.optimize.brentq's default relative tolerance: 4 machine epsilons


def brentq(f: Callable[[float], float], a: float, b: float, xtol: float = 2e-12, rtol: float = RTOL,
           maxiter: int = 100) -> float:
    """A root of ``f`` in ``[a, b]``, where ``f(a)`` and ``f(b)`` differ in sign, to within
    ``xtol + rtol |x|``. ValueError where they do not differ in sign; RuntimeError, as SciPy's, where
    ``maxiter`` steps do not converge (a root so flat that interpolation keeps creeping)."""
    xpre, xcur = float(a), float(b)
    fpre, fcur = float(f(xpre)), float(f(xcur))
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    if math.copysign(1, fpre) == math.copysign(1, fcur):
        raise ValueError("f(a) and f(b) must have different signs")
    xblk = fblk = spre = scur = 0.0
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and math.copysign(1, fpre) != math.copysign(1, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):  # the best estimate is kept in xcur
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        spre, scur = _step(xpre, xcur, xblk, fpre, fcur, fblk, spre, scur, sbis, delta)
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur = float(f(xcur))
    raise RuntimeError(f"Brent's method did not converge in {maxiter} steps (last estimate {xcur!r})")


def _step(xpre: float, xcur: float, xblk: float, fpre: float, fcur: float, fblk: float, spre: float,
          scur: float, sbis: float, delta: float) -> tuple[float, float]:
    """The next (previous step, step): interpolation (secant, or inverse quadratic through the
    three points) where the last step was large enough and reduced ``|f|``, and the trial step is
    short enough, else bisection."""
    if abs(spre) > delta and abs(fcur) < abs(fpre):
        if xpre == xblk:  # secant
            stry = -fcur * (xcur - xpre) / (fcur - fpre)
        else:  # inverse quadratic
            dpre = (fpre - fcur) / (xpre - xcur)
            dblk = (fblk - fcur) / (xblk - xcur)
            stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
        if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
            return scur, stry
    return sbis, sbis
