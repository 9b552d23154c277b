"""Validation studies, reports and the command line (``python -m validation``).

Python entry points: ``load_scene(name_or_path)`` reads and checks a scene (a bundled
name such as ``fig4-wf2`` or a TOML file), ``run_scene(scene, models=None)`` runs its
models through the results store and returns ``{model_name: SimulationResult}``.
"""

from validation.pipeline.runner import run_scene
from validation.pipeline.scene import load_scene

__all__ = ["load_scene", "run_scene"]
