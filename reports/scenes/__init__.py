"""Scenes: each one figure, table, set of equations or check of the report, one module a chain.

:mod:`.base` holds the declaration and how a scene is built; :mod:`.woodpile` and :mod:`.diatomic`
register their chain's scenes, in the report's order, on import.
"""
from . import woodpile  # noqa: F401, I001  (registers its scenes first: the report's order)
from . import diatomic  # noqa: F401
from . import models  # noqa: F401  (every other shipped model's part, after the paper's)
from . import settled  # noqa: F401  (each part's last: the wave its launches settle into)
from .base import SCENES, Output, Scene, SceneRun, build  # the build folder is base.BUILD, one name

__all__ = ["SCENES", "Output", "Scene", "SceneRun", "build"]
