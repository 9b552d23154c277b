"""Validation studies, reports and the command line (``python -m validation``, ``rotbeam``).

Python entry points: ``load_scene(name_or_path)`` reads and checks a scene (a bundled
name such as ``fig4-wf2`` or a TOML file), ``run_scene(scene, models=None)`` runs its
models through the results store and returns ``{model_name: SimulationResult}``. They are
imported on first use, so that the command line starts (and takes a Ctrl-C) at once and a
worker process that only needs ``validation.pipeline.execution`` does not import SciPy.
"""

from __future__ import annotations

import importlib

_ENTRY_POINTS = {"load_scene": "validation.pipeline.scene", "run_scene": "validation.pipeline.runner"}

__all__ = list(_ENTRY_POINTS)


def __getattr__(name: str):
    if name in _ENTRY_POINTS:
        return getattr(importlib.import_module(_ENTRY_POINTS[name]), name)
    raise AttributeError(f"module 'validation' has no attribute {name!r}")
