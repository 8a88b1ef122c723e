"""The paper's two chains written out by hand (1:gov1-1:gov2, e:diatomic1-e:diatomic2): the reference the
models' generated lattice equations are held against (tests/test_models.py)."""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nanoptera.derive.symbols import alpha, delta, eta, k, n, t, u, v

def contact_force(strain: sp.Expr, exponent: sp.Expr = alpha) -> sp.Expr:
    """Power-law contact force ``[strain]^exponent`` (e:potential, with c = 1/(alpha+1)).

    The bracket ``[.]_+`` of (1:gov1) is dropped in the analysis (the chain is assumed to stay in
    contact); the simulator in ``numerics`` keeps it.
    """
    return strain**exponent


@dataclass(frozen=True)
class HandWritten:
    """A singularly perturbed two-species chain in the paper's scaled variables.

    Attributes
    ----------
    name : str
        Short name used on the command line (``woodpile``, ``diatomic``).
    heavy_equation, light_equation : sympy.Eq
        The lattice equations for the heavy displacement ``u(n, t)`` and the light one
        ``v(n, t)``; the light one carries the factor ``eta**2``.
    parameters : tuple of sympy.Symbol
        The free parameters of the lattice.
    spacing : int
        Index distance between neighbouring heavy particles (1 for the woodpile, 2 for the
        diatomic chain, where heavy particles sit on even sites).
    bonds : tuple of (sympy.Expr, sympy.Expr)
        The relative coordinates of the simulator (numerics.chains), one period of the chain: each
        ``(right, left)`` pair of displacements whose difference ``right - left`` is one strain.
    tail : sympy.Expr
        The light particles' tail as the simulator measures it (numerics.chains ``tail_signal``).
    """

    name: str
    heavy_equation: sp.Eq
    light_equation: sp.Eq
    parameters: tuple[sp.Symbol, ...]
    spacing: int
    bonds: tuple[tuple[sp.Expr, sp.Expr], ...]
    tail: sp.Expr


def woodpile() -> HandWritten:
    """The scaled woodpile chain (1:gov1)-(1:gov2).

    ``u'' = [delta + u(n-1) - u(n)]^alpha - [delta + u(n) - u(n+1)]^alpha - k (u - v)`` and
    ``eta^2 v'' = k (u - v)``.
    """
    un = u(n, t)
    heavy = sp.Eq(
        un.diff(t, 2),
        contact_force(delta + u(n - 1, t) - un)
        - contact_force(delta + un - u(n + 1, t))
        - k * (un - v(n, t)),
    )
    light = sp.Eq(eta**2 * v(n, t).diff(t, 2), k * (un - v(n, t)))
    bonds = ((u(n + 1, t), un), (v(n + 1, t), v(n, t)))  # r1 and r2
    return HandWritten("woodpile", heavy, light, (alpha, delta, k, eta), 1, bonds, v(n, t))


def diatomic() -> HandWritten:
    """The scaled diatomic Hertzian chain (e:diatomic1)-(e:diatomic2), alpha = 3/2.

    Heavy particles ``u`` on even sites ``n``, light particles ``v`` on odd sites ``n +- 1``.
    """
    h = sp.Rational(3, 2)
    un, vp, vm = u(n, t), v(n + 1, t), v(n - 1, t)
    heavy = sp.Eq(
        un.diff(t, 2),
        contact_force(delta + vm - un, h) - contact_force(delta + un - vp, h),
    )
    light = sp.Eq(
        eta**2 * vp.diff(t, 2),
        contact_force(delta + un - vp, h) - contact_force(delta + vp - u(n + 2, t), h),
    )
    bonds = ((vp, un), (u(n + 2, t), vp))  # r(2n) and r(2n+1)
    tail = vp - (un + u(n + 2, t)) / 2  # the light displacement against its neighbours' mean
    return HandWritten("diatomic", heavy, light, (delta, eta), 2, bonds, tail)


