"""Complex singularities of the leading order and the local expansions there (1:u0loc, e:xi, e:v0sing).

The leading orders are sums of ``tanh`` of arguments linear in ``xi``; their poles are where an
argument equals ``i pi (N + 1/2)``. The local behaviour is read off a Laurent series computed by
SymPy at each pole.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .models import xi

N = sp.Symbol("N", integer=True)


@dataclass(frozen=True)
class Singularity:
    """A simple pole ``xi_s`` of a leading-order profile and its residue.

    ``profile ~ residue / (xi - xi_s)`` as ``xi -> xi_s`` (1:u0loc, e:v0sing).
    """

    label: str
    location: sp.Expr
    residue: sp.Expr


def pole_families(profile: sp.Expr) -> list[sp.Expr]:
    """Locations of all poles of ``profile`` as expressions in the integer ``N`` (e:xi).

    Each ``tanh(a xi + b)`` in ``profile`` is singular where ``a xi + b = i pi (N + 1/2)``.
    """
    families = []
    for th in sorted(profile.atoms(sp.tanh), key=sp.default_sort_key):  # a set: sorted, so the order is every process's
        families.append(sp.solve(sp.Eq(th.args[0], sp.I * sp.pi * (N + sp.Rational(1, 2))), xi)[0])
    return families


def residue_at(profile: sp.Expr, location: sp.Expr) -> sp.Expr:
    """Coefficient of ``(xi - location)^-1`` in the Laurent series of ``profile``."""
    s = sp.Symbol("s")
    shifted = profile.subs(xi, location + s).replace(sp.tanh, lambda a: sp.tanh(sp.expand(a)))
    local = sp.series(shifted, s, 0, 1).removeO()
    return sp.simplify(sp.expand(local * s).subs(s, 0))


def nearest_singularities(profile: sp.Expr, names: dict[int, str]) -> list[Singularity]:
    """Poles closest to the real axis (``N = 0`` and ``N = -1``), one per family, with residues.

    Parameters
    ----------
    profile : sympy.Expr
        Leading-order profile in ``xi``.
    names : dict
        Maps ``N`` to the paper's label stem; the family's real offset sign is appended
        (e.g. ``{0: "0", -1: "0"}`` with ``+``/``-`` by the sign of the imaginary part).
    """
    found = []
    for family in pole_families(profile):
        for n_val, stem in names.items():
            loc = sp.simplify(family.subs(N, n_val))
            found.append((stem, loc))
    out = []
    for stem, loc in found:
        re_part = sp.re(loc)
        sign = "+" if (sp.im(loc).is_positive if re_part == 0 else re_part.is_positive) else "-"
        out.append(Singularity(f"xi_{stem}{sign}", loc, residue_at(profile, loc)))
    return out
