"""The floating frame of reference with the geometric stiffness of the centrifugal tension (model ``ffrf-stiffened``).

The body, basis and options of ``ffrf`` (exudyn_ffrf.py, ffrf_basis.py) plus
-theta'(t)^2 K_G,red q on the modal coordinates: the stress stiffening that linear modes
lack, which keeps the spinning beam bounded where ``ffrf`` diverges.
"""

from __future__ import annotations

from models.beam import BeamParameters
from models.exudyn_ffrf import OPTIONS, simulate_ffrf
from models.hub import HubProfile
from models.result import SimulationResult

__all__ = ["OPTIONS", "simulate"]


def simulate(beam: BeamParameters, hub: HubProfile, end_time: float, output_step: float | None = None,
             **options) -> SimulationResult:
    """Tip response of the stiffened floating-frame body; options as documented on ``models.simulate``."""
    return simulate_ffrf(True, beam, hub, end_time, output_step, **options)
