"""cutting — the shared orthogonal-cutting problem read by both engines.

Units (:mod:`cutting.units`), materials (:mod:`cutting.material`), pointwise laws written once
for both engines (:mod:`cutting.laws`; the contact law, :mod:`cutting.contact`), the tool and
its signed distance (:mod:`cutting.tool`), the effect registry (:mod:`cutting.effects`) and
per-engine effect tables (:mod:`cutting.effect_table`), scenes (:mod:`cutting.scene`; read by
:mod:`cutting.scene_io`, written by :mod:`cutting.scene_toml`), chip measurements
(:mod:`cutting.chip`), the result format (:mod:`cutting.results`), steady-state detection
(:mod:`cutting.steady`), the one run driver both engines' ``run`` adapt to
(:mod:`cutting.driver`), the run-size estimate and its memory check (:mod:`cutting.estimate`)
and closed-form cutting theories (:mod:`cutting.theory`). Imports
neither dolfinx nor the engines.
"""

from .effects import REGISTRY as EFFECTS
from .errors import SceneError
from .material import AL6061_T6, TOOL_STEEL, Material
from .scene import FEMSettings, Outputs, Process, Resolution, Scene, SPHSettings, Workpiece, Zone
from .scene_io import builtin_names, load
from .tool import Tool

__all__ = ["AL6061_T6", "EFFECTS", "FEMSettings", "Material", "Outputs", "Process",
           "Resolution", "SPHSettings", "Scene", "SceneError", "TOOL_STEEL", "Tool", "Workpiece",
           "Zone", "builtin_names", "load"]

__version__ = "0.1.0"
