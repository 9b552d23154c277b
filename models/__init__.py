"""Models of the rotating cantilever beam, all built from one segment data source.

``BeamParameters`` (beam.py) -> ``segment_data`` (segments.py) -> models;
hub motions in hub.py; every model returns ``SimulationResult`` (result.py).
"""

from models.beam import BeamParameters
from models.result import SimulationResult
from models.segments import SegmentData, segment_data

__all__ = ["BeamParameters", "SegmentData", "SimulationResult", "segment_data"]
