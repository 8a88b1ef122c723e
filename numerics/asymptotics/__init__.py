"""Exponential asymptotics on the exact core: the Stokes jump (3:Seq) as the resonant residue of the
response the exact eta = 0 core, or the outer expansion's core at successive orders in eta^2
(2:govser1-2:govser2), drives (:mod:`.residue`); where the light equations cannot be eliminated
(e:diatomic1), those equations kept (:mod:`.light`) and the light particles' linear response to the
outer core, with the heavy particles' recoil (:mod:`.response`, :mod:`.recoil`; e:chisquare,
e:chiint); the predictors that compose them (:mod:`.predictor`); the core's nearest singularities
(:mod:`.singularities`) and its late-order terms (2:ansatz, :mod:`.late_order`).
"""
from ..spectral import Spectral
from .late_order import outer_terms, simple_pole_terms
from .light import (LightCollocation, LightSystem, heavy_accelerations, light_offset,
                    light_offset_tangent, light_outer_cores)
from .predictor import (LIGHT_ENOUGH, ROUND_OFF_MARGIN, UNCONVERGED, LightResponsePredictor, OuterSeriesPredictor,
                        StokesPredictor, stokes_predictor)
from .recoil import local_recoil, recoil_terms, rest_recoil
from .residue import (MAX_ORDER, Core, Corrections, OuterSystem, StokesTail, Truncation, core_residues, eta0_core,
                      nonlinear_remainder, null_vectors, optimal_truncation, outer_cores, resonant_residue,
                      round_off_floor, solver_grid)
from .response import homogeneous_solution, light_tail
from .singularities import AAASingularity, FourierSingularity, aaa_singularity, fourier_singularity

__all__ = [
    "AAASingularity", "Core", "Corrections", "FourierSingularity", "LIGHT_ENOUGH", "LightCollocation",
    "LightResponsePredictor", "LightSystem", "MAX_ORDER", "OuterSeriesPredictor", "OuterSystem", "ROUND_OFF_MARGIN",
    "Spectral", "StokesPredictor", "StokesTail", "Truncation", "UNCONVERGED", "aaa_singularity", "core_residues",
    "eta0_core", "fourier_singularity", "heavy_accelerations", "homogeneous_solution", "light_offset",
    "light_offset_tangent", "light_outer_cores", "light_tail", "local_recoil", "nonlinear_remainder", "null_vectors",
    "optimal_truncation", "outer_cores", "outer_terms", "recoil_terms", "resonant_residue", "rest_recoil",
    "round_off_floor", "simple_pole_terms", "solver_grid", "stokes_predictor",
]
