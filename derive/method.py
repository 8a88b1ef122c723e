"""The steps every chain shares, in the paper's order: leading order and long-wave reduction,
singularities, and the late-order balance of the order-eta^{2j} recursion."""
from __future__ import annotations

from dataclasses import dataclass

from . import late_order, leading_order, singularities
from .lattice import ChainModel


@dataclass(frozen=True)
class SharedSteps:
    leading: leading_order.LeadingOrder
    singularities: list[singularities.Singularity]
    recursion: late_order.Recursion
    balance: late_order.LateOrderBalance


def shared_steps(model: ChainModel, singularity_names: dict[int, str] | tuple[tuple[int, str], ...]) -> SharedSteps:
    """Sections s:woodLO/s:leading to the singulant and prefactor equations, for any chain model.

    ``singularity_names`` maps the pole family index ``N`` to the paper's label stem (e:xi).
    """
    lo = leading_order.derive_leading_order(model)
    sings = singularities.nearest_singularities(lo.v0, dict(singularity_names))
    rec = late_order.order_j_recursion(model, lo)
    return SharedSteps(lo, sings, rec, late_order.late_order_balance(rec))
