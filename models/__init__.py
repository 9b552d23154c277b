"""Models of the rotating cantilever beam, all built from one segment data source.

``BeamParameters`` (beam.py) -> ``segment_data`` (segments.py) -> models;
hub motions in hub.py; every model returns ``SimulationResult`` (result.py).

Models, by name: ``rsm`` (rsm_linear.py, the paper's linear rigid segment model),
``chain`` (exudyn_chain.py, the same chain as Exudyn rigid bodies, nonlinear),
``ancf`` (exudyn_ancf.py, Exudyn ANCF cable elements, nonlinear).
"""

from __future__ import annotations

import importlib

from models.beam import BeamParameters
from models.hub import HubProfile
from models.result import SimulationResult
from models.segments import SegmentData, segment_data

MODEL_MODULES = {
    "rsm": "models.rsm_linear",
    "chain": "models.exudyn_chain",
    "ancf": "models.exudyn_ancf",
}


def simulate(
    name: str,
    beam: BeamParameters,
    hub: HubProfile,
    end_time: float,
    output_step: float = 0.01,
    **options,
) -> SimulationResult:
    """Run model ``name`` (``rsm``, ``chain`` or ``ancf``) on ``hub`` for ``end_time`` s.

    ``options`` go to that model's ``simulate`` (for example ``method`` for ``rsm``,
    ``elements`` for ``ancf``). Exudyn is imported only when an Exudyn model is asked for.
    """
    if name not in MODEL_MODULES:
        raise ValueError(f"simulate.name = {name!r}: must be one of {', '.join(MODEL_MODULES)}")
    module = importlib.import_module(MODEL_MODULES[name])
    return module.simulate(beam, hub, end_time, output_step, **options)


__all__ = [
    "BeamParameters",
    "HubProfile",
    "MODEL_MODULES",
    "SegmentData",
    "SimulationResult",
    "segment_data",
    "simulate",
]
