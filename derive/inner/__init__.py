"""Inner problems near a singularity and the matching that fixes Lambda (Appendix A).

Near ``xi_s`` the late-order ansatz breaks down where ``eta^2 / chi^2 = O(1)``; there the rescaled
light equation is the inner equation, and matching its series to the late-order terms gives Lambda.
Woodpile (:mod:`.woodpile`): linear inner equation (e:appendix_rescaled), recurrence (recur),
closed-form Lambda (A:Lambda). Diatomic chain (app:local1): non-linear inner equation
(e:innerequation) and its series (e:v_inner) by a J. C. P. Miller recurrence (:mod:`.diatomic`),
Lambda extrapolated in ``1/j`` (e:Lambda, f:Lambda; :mod:`.diatomic_lambda`), the brackets at
``xi_1+`` continued from the real axis (``Lambda_1+ = -i Lambda_1-``). Last, the inner problems at
the turning points of the light response on the exact core (:mod:`.turning_point`). What they share
(the inner variables, the local singulant, Richardson's extrapolation) is :mod:`.local`.
"""
from .diatomic import inner_series_recurrence
from .diatomic_lambda import (DiatomicInnerProblem, _diatomic_leading_order, diatomic_inner, diatomic_partial_lambdas,
                              extrapolate_diatomic_lambda, lambda_matching_factor)
from .local import inner_singulant_squared, jj, vhat, xb
from .turning_point import (F0, TurningPointInner, extrapolate_turning_point_lambda, forcing_branch_inner,
                            gamma_ratio_limit, kappa1, light_stiffness_zero, turning_point_inner)
from .woodpile import InnerProblem, a, partial_lambdas, woodpile_inner_problem

__all__ = [
    "DiatomicInnerProblem", "F0", "InnerProblem", "TurningPointInner", "_diatomic_leading_order", "a",
    "diatomic_inner", "diatomic_partial_lambdas", "extrapolate_diatomic_lambda", "extrapolate_turning_point_lambda",
    "forcing_branch_inner", "gamma_ratio_limit", "inner_series_recurrence", "inner_singulant_squared", "jj",
    "kappa1", "lambda_matching_factor", "light_stiffness_zero", "partial_lambdas", "turning_point_inner", "vhat",
    "woodpile_inner_problem", "xb",
]
